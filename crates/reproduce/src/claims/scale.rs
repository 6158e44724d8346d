//! Our claims about scaling (not the paper's), each judged from the scaling figure's summary.

use std::fmt::Write as _;

use super::{Claims, Gap, Judged};
use crate::output::SummaryRow;
use crate::spec::{Figure, Method, Series, Variant};
use evoi_methods::GreedyBackend;

const ASCENT: Variant = Variant { method: Method::Greedy, backend: GreedyBackend::Ascent };
const ENUMERATION: Variant = Variant { method: Method::Greedy, backend: GreedyBackend::Enumeration };

/// Least-squares slope of log(y) against log(x).
pub fn log_slope(points: &[(f64, f64)]) -> Option<f64> {
    let pts: Vec<(f64, f64)> =
        points.iter().filter(|(x, y)| *x > 0.0 && *y > 0.0).map(|(x, y)| (x.ln(), y.ln())).collect();
    if pts.len() < 2 {
        return None;
    }
    let m = pts.len() as f64;
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / m, pts.iter().map(|p| p.1).sum::<f64>() / m);
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// Whether the summary has rows of `variant`; `Gap::NotRun` if not.
fn ran(rows: &[SummaryRow], variant: Variant) -> Result<(), Gap> {
    if rows.iter().any(|r| r.variant == variant) { Ok(()) } else { Err(Gap::NotRun(variant)) }
}

/// Mean seconds of `variant` against n (candidates series) or pairs (size series) at k.
fn series(rows: &[SummaryRow], s: Series, variant: Variant, k: usize) -> Vec<(f64, f64)> {
    rows.iter()
        .filter_map(|r| Some((r, r.cell.grid?)))
        .filter(|(r, g)| g.series == s && r.variant == variant && r.cell.k == k)
        .map(|(r, g)| ((if s == Series::Size { g.pairs() } else { r.cell.n }) as f64, r.seconds.mean))
        .collect()
}

/// A slope claim: the slope and whether it is at most `limit`.
fn slope_claim(rows: &[SummaryRow], s: Series, limit: f64) -> Judged {
    ran(rows, ASCENT)?;
    Ok(match log_slope(&series(rows, s, ASCENT, 4)) {
        Some(slope) => (format!("slope {slope:.2}"), Some(slope <= limit)),
        None => ("fewer than two points with a positive time".into(), None),
    })
}

/// (ascent, enumeration) mean EVOI at every cell where enumeration runs.
fn ascent_against_enumeration(rows: &[SummaryRow]) -> Result<Vec<(f64, f64)>, Gap> {
    ran(rows, ASCENT)?;
    ran(rows, ENUMERATION)?;
    let mut pairs = Vec::new();
    for e in rows.iter().filter(|r| r.variant == ENUMERATION) {
        let a = rows.iter().find(|a| a.variant == ASCENT && a.cell == e.cell).ok_or_else(|| {
            Gap::Absent(format!("figure {} has no row for {ASCENT} at {:?}", Figure::Scale, e.cell))
        })?;
        pairs.push((a.evoi.mean, e.evoi.mean));
    }
    Ok(pairs)
}

/// The markdown table of our claims about scaling, from the scaling figure's summary.
pub fn claims_table(rows: &[SummaryRow], trials: usize) -> anyhow::Result<String> {
    let mut claims = Claims::default();
    let text = "Greedy (ascent) time grows about linearly with the model's size at n = 100 (log-log slope at most 1.25)";
    claims.add("scale", text, || slope_claim(rows, Series::Size, 1.25));
    let text = "Greedy (ascent) time grows at most quadratically with n on 5 x 30 at k = 4 (log-log slope at most 2)";
    claims.add("scale", text, || slope_claim(rows, Series::Candidates, 2.0));
    // Where enumeration runs, the ascent's EVOI against the exact greedy step's.
    let pairs = ascent_against_enumeration(rows);
    let text = "The ascent's greedy EVOI is within 1% of exact-step greedy wherever both run";
    let text = match &pairs {
        Ok(p) => format!("{text} ({} points)", p.len()),
        Err(_) => text.to_string(),
    };
    claims.add("scale", text, || {
        let pairs = pairs?;
        let worst =
            pairs.iter().map(|(a, e)| if *e > 0.0 { a / e } else { 1.0 }).fold(f64::INFINITY, f64::min);
        Ok((format!("worst ratio {worst:.4}"), Some(worst >= 0.99)))
    });
    let mut out = String::from("| claim (ours, not the paper's) | measured | verdict |\n|---|---|---|\n");
    let verdict = |h: bool| if h { "holds" } else { "fails" }.to_string();
    claims.rows(verdict, |_, text, ours, holds| {
        let _ = writeln!(out, "| {text} | {ours} | {holds} |");
    })?;
    let _ = write!(
        out,
        "\n{trials} trials per point; times are wall-clock seconds on the machine that ran them.\n"
    );
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::MeanCi;
    use crate::spec::{DataPoint, Domain, Grid};

    fn summary(
        series: Series,
        width: usize,
        n: usize,
        variant: Variant,
        evoi: f64,
        seconds: f64,
    ) -> SummaryRow {
        let grid = Some(Grid { series, width, height: 30 });
        let cell = DataPoint { domain: Domain::RockKinds, grid, setting: None, n, k: 4 };
        let one = |x| MeanCi { mean: x, ci95: 0.0 };
        SummaryRow { cell, variant, trials: 1, evoi: one(evoi), seconds: one(seconds), certified: None }
    }

    fn world(times: [(usize, f64); 3], ascent: f64) -> Vec<SummaryRow> {
        times
            .iter()
            .flat_map(|&(w, t)| {
                [
                    summary(Series::Size, w, 100, ASCENT, ascent, t),
                    summary(Series::Candidates, 5, w, ASCENT, ascent, t),
                    summary(Series::Candidates, 5, w, ENUMERATION, 1.0, t),
                ]
            })
            .collect()
    }

    #[test]
    fn slopes_and_verdicts() {
        assert!((log_slope(&[(1.0, 1.0), (10.0, 100.0), (100.0, 10_000.0)]).unwrap() - 2.0).abs() < 1e-12);
        assert_eq!(log_slope(&[(1.0, 1.0)]), None);
        // Time linear in size and in n, ascent equal to enumeration: every claim holds.
        let text = claims_table(&world([(5, 1.0), (50, 10.0), (500, 100.0)], 1.0), 3).unwrap();
        assert_eq!(text.matches("| holds |").count(), 3, "{text}");
        // Cubic time and an ascent 5% short: every claim fails.
        let text = claims_table(&world([(5, 1.0), (50, 1e3), (500, 1e6)], 0.95), 3).unwrap();
        assert_eq!(text.matches("| fails |").count(), 3, "{text}");
    }

    #[test]
    fn a_method_left_out_is_said_and_a_missing_cell_is_an_error() {
        let mut rows = world([(5, 1.0), (50, 10.0), (500, 100.0)], 1.0);
        let enumeration_only: Vec<SummaryRow> =
            rows.iter().filter(|r| r.variant == ENUMERATION).cloned().collect();
        let text = claims_table(&enumeration_only, 1).unwrap();
        assert_eq!(text.matches("not measured: this run left out greedy-ascent").count(), 3, "{text}");
        // Enumeration at a cell where the ascent has no row.
        rows.retain(|r| {
            !(r.variant == ASCENT && r.cell.n == 50 && r.cell.grid.unwrap().series == Series::Candidates)
        });
        let err = claims_table(&rows, 1).unwrap_err().to_string();
        assert!(err.contains("no row for greedy-ascent"), "{err}");
    }
}
