//! A study's summary at the terminal: each method's regret before and after the rounds with its
//! interval and units, and every two methods' paired comparison after the first and last round.

use std::io::Write;

use evoi_query::CandidateOptima;
use evoi_study::{Interval, PairedPoint, Summary};

/// `x` with 4 decimals, within rounding of 0 as 0 (never "-0.0000").
fn four(optima: &CandidateOptima, x: f64) -> String {
    let text = format!("{:.4}", optima.shown(x));
    if text == "-0.0000" { "0.0000".into() } else { text }
}

/// `mean [lower, upper]`, or `mean` alone with one unit.
fn shown(optima: &CandidateOptima, i: &Interval) -> String {
    let x = |v: f64| four(optima, v);
    match i.bounds {
        Some((lo, hi)) => format!("{} [{}, {}]", x(i.mean), x(lo), x(hi)),
        None => format!("{} (one unit: no interval)", x(i.mean)),
    }
}

fn paired(optima: &CandidateOptima, p: &PairedPoint) -> String {
    let verdict = p.better().map_or_else(|| "cannot tell".to_string(), |m| format!("{} better", m.name()));
    let answers = if p.round == 1 { "answer" } else { "answers" };
    format!(
        "after {} {answers}: {}, p = {:.2e} over {} nonzero of {}, {verdict}",
        p.round,
        shown(optima, &p.difference),
        p.test.p,
        p.test.nonzero,
        p.unit.count(p.difference.units)
    )
}

/// Writes the summary of a study of `rounds` rounds.
pub fn study_summary(
    out: &mut impl Write,
    summary: &Summary,
    optima: &CandidateOptima,
    rounds: usize,
) -> std::io::Result<()> {
    writeln!(
        out,
        "Mean regret with its 95% {} interval over independent units: the truth candidates when no seed \
         changed a method's sessions, else the sessions.",
        summary.kind.name()
    )?;
    writeln!(out, "{:<18} {:>10}   {:<34} over", "method", "at 0", format!("after {rounds}"))?;
    for curve in &summary.curves {
        let (Some(first), Some(last)) = (curve.first(), curve.last()) else { continue };
        writeln!(
            out,
            "{:<18} {:>10}   {:<34} {}",
            first.method.name(),
            four(optima, first.regret.mean),
            shown(optima, &last.regret),
            last.unit.count(last.regret.units)
        )?;
    }
    if !summary.paired.is_empty() {
        writeln!(
            out,
            "Paired: regret of the first method minus the second's, unit by unit (same truth, and same seed \
             where seeds count), Wilcoxon signed-rank test at the 5% level:"
        )?;
    }
    for pair in &summary.paired {
        let Some(p) = pair.first() else { continue };
        writeln!(out, "  {} - {}:", p.first.name(), p.second.name())?;
        let mut shown_rounds = vec![1.min(rounds), rounds];
        shown_rounds.dedup();
        for p in pair.iter().filter(|p| shown_rounds.contains(&p.round)) {
            writeln!(out, "    {}", paired(optima, p))?;
        }
    }
    Ok(())
}
