//! The scaling figure (not one of the paper's): time and EVOI against the number of candidates
//! n on the 5 x 30 rock grid, and time against the model's size at n = 100, for rock
//! collection with rocks of d = 20 kinds and candidates sampled from a weight prior
//! ([`RockKindsConfig`]). Raw rows are rewritten atomically after every point, and a rerun of
//! the same code and settings resumes them.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context as _;
use evoi_domain::Domain;
use evoi_methods::{GreedyBackend, Method, Runner, Settings};
use evoi_rock::RockKindsConfig;

use crate::manifest::Manifest;
use crate::output::{MeanCi, RAW_HEADER, SUMMARY_HEADER, write_atomic};
use crate::spec::mix;

/// Trials per point of a full run (1 with `--quick`).
pub const FULL_TRIALS: usize = 3;

/// Rock kinds (features) of every scaling instance.
pub const FEATURES: usize = 20;

/// One way of choosing a query, as the scaling figure names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ScaleMethod {
    /// Greedy with each step by enumerating every subset (n <= 16 here).
    GreedyEnumeration,
    /// Greedy with each step by the ascent.
    GreedyAscent,
    /// Greedy with each step by the cold MILP (n <= 10 here).
    GreedyMilp,
    /// Best-known (greedy, query iteration, and the better of the two).
    BestKnown,
    /// Query projection of the greedy query onto trajectories.
    QueryProjection,
}

impl ScaleMethod {
    const ALL: [ScaleMethod; 5] = [
        ScaleMethod::GreedyEnumeration,
        ScaleMethod::GreedyAscent,
        ScaleMethod::GreedyMilp,
        ScaleMethod::BestKnown,
        ScaleMethod::QueryProjection,
    ];

    pub fn name(self) -> &'static str {
        match self {
            ScaleMethod::GreedyEnumeration => "greedy-enumeration",
            ScaleMethod::GreedyAscent => "greedy-ascent",
            ScaleMethod::GreedyMilp => "greedy-milp",
            ScaleMethod::BestKnown => "best-known",
            ScaleMethod::QueryProjection => "query-projection",
        }
    }

    /// Whether the method runs at this n within the figure's time (every backend where it
    /// finishes: enumeration of 2^n subsets up to n = 16, the cold MILP up to n = 10).
    fn runs_at(self, n: usize) -> bool {
        match self {
            ScaleMethod::GreedyEnumeration => n <= 16,
            ScaleMethod::GreedyMilp => n <= 10,
            _ => true,
        }
    }

    fn run(self, domain: &Domain, k: usize, seed: u64) -> anyhow::Result<(f64, f64, Option<f64>)> {
        let (method, backend) = match self {
            ScaleMethod::GreedyEnumeration => (Method::Greedy, GreedyBackend::Enumeration),
            ScaleMethod::GreedyAscent => (Method::Greedy, GreedyBackend::Ascent),
            // The paper's cold MILP whatever the backend; best-known and projection as a user
            // runs them.
            ScaleMethod::GreedyMilp => (Method::GreedyMilp, GreedyBackend::Auto),
            ScaleMethod::BestKnown => (Method::BestKnown, GreedyBackend::Auto),
            ScaleMethod::QueryProjection => (Method::QueryProjection, GreedyBackend::Auto),
        };
        let options = Settings { backend, ..Settings::default() }.validate()?;
        let model = domain.model();
        let runner = Runner::new(model, Some(domain.distance()), options);
        let r = runner.run(method, model.prior(), k, seed)?;
        Ok((r.evoi, r.epu, r.eus))
    }
}

/// The two series of the figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Series {
    /// n varies on the 5 x 30 grid.
    Candidates,
    /// The grid grows at n = 100, k = 4.
    Size,
}

impl Series {
    fn name(self) -> &'static str {
        match self {
            Series::Candidates => "candidates",
            Series::Size => "size",
        }
    }
}

/// One data point: a series, a grid, n and k.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Point {
    pub series: Series,
    pub width: usize,
    pub height: usize,
    pub n: usize,
    pub k: usize,
}

impl Point {
    /// State-action pairs of the grid (3 moves per cell).
    pub fn pairs(&self) -> usize {
        3 * self.width * self.height
    }

    fn config(&self) -> RockKindsConfig {
        RockKindsConfig::new(self.width, self.height, FEATURES, self.n)
    }

    fn seed(&self, base: u64, trial: usize) -> u64 {
        [
            self.series as u64,
            self.width as u64,
            self.height as u64,
            self.n as u64,
            self.k as u64,
            trial as u64,
        ]
        .into_iter()
        .fold(mix(base ^ 0x5ca1e), |acc, v| mix(acc ^ v))
    }
}

/// The points of the figure: n in 5..=1000 at k = 2, 4, 8 on 5 x 30, and grids of 150 to
/// 10^6 state-action pairs at n = 100, k = 4. `--quick` keeps n <= 50, k <= 4 and grids up to
/// 10^4 pairs.
pub fn points(quick: bool) -> Vec<Point> {
    let ns: &[usize] = if quick { &[5, 10, 20, 50] } else { &[5, 10, 16, 20, 30, 50, 100, 300, 1000] };
    let ks: &[usize] = if quick { &[2, 4] } else { &[2, 4, 8] };
    let grids: &[(usize, usize)] = if quick {
        &[(5, 10), (18, 19), (58, 58)]
    } else {
        &[(5, 10), (18, 19), (58, 58), (183, 183), (578, 577)]
    };
    let mut out = Vec::new();
    for &n in ns {
        for &k in ks.iter().filter(|&&k| k <= n) {
            out.push(Point { series: Series::Candidates, width: 5, height: 30, n, k });
        }
    }
    for &(width, height) in grids {
        out.push(Point { series: Series::Size, width, height, n: 100, k: 4 });
    }
    out
}

/// One measured row.
#[derive(Debug, Clone, PartialEq)]
pub struct ScaleRow {
    pub evoi: f64,
    pub epu: f64,
    pub eus: Option<f64>,
    pub seconds: f64,
}

type Key = (Point, ScaleMethod, usize);

/// Columns the scaling CSVs add to the figures' columns.
const EXTRA_COLUMNS: [&str; 3] = ["series", "states", "features"];

fn header(columns: &[&'static str]) -> Vec<&'static str> {
    columns.iter().chain(&EXTRA_COLUMNS).copied().collect()
}

fn method_by_name(name: &str) -> Option<ScaleMethod> {
    ScaleMethod::ALL.into_iter().find(|m| m.name() == name)
}

fn point_by(points: &[Point], series: &str, states: usize, n: usize, k: usize) -> Option<Point> {
    points
        .iter()
        .copied()
        .find(|p| p.series.name() == series && p.width * p.height == states && p.n == n && p.k == k)
}

fn write_raw(out: &Path, rows: &BTreeMap<Key, ScaleRow>, base: u64) -> anyhow::Result<()> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header(&RAW_HEADER))?;
    for ((p, m, trial), r) in rows {
        w.write_record([
            "scale".to_string(),
            "rock-kinds".to_string(),
            "-".to_string(),
            p.n.to_string(),
            p.k.to_string(),
            m.name().to_string(),
            trial.to_string(),
            p.seed(base, *trial).to_string(),
            format!("{:.9}", r.evoi),
            format!("{:.9}", r.epu),
            r.eus.map(|e| format!("{e:.9}")).unwrap_or_default(),
            format!("{:.6}", r.seconds),
            p.series.name().to_string(),
            (p.width * p.height).to_string(),
            FEATURES.to_string(),
        ])?;
    }
    let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("csv: {e}"))?;
    Ok(write_atomic(&out.join("scale_raw.csv"), &bytes)?)
}

fn read_raw(out: &Path, points: &[Point]) -> anyhow::Result<BTreeMap<Key, ScaleRow>> {
    let path = out.join("scale_raw.csv");
    let mut rows = BTreeMap::new();
    if !path.exists() {
        return Ok(rows);
    }
    let mut reader = csv::Reader::from_path(&path)?;
    for record in reader.records() {
        let r = record?;
        let get = |i: usize| r.get(i).with_context(|| format!("{}: short row", path.display()));
        let number = |i: usize| -> anyhow::Result<f64> { Ok(get(i)?.parse()?) };
        let (Some(method), Some(point)) = (
            method_by_name(get(5)?),
            point_by(points, get(12)?, get(13)?.parse()?, get(3)?.parse()?, get(4)?.parse()?),
        ) else {
            continue;
        };
        let eus = if get(10)?.is_empty() { None } else { Some(number(10)?) };
        let row = ScaleRow { evoi: number(8)?, epu: number(9)?, eus, seconds: number(11)? };
        rows.insert((point, method, get(6)?.parse()?), row);
    }
    Ok(rows)
}

/// Runs the scaling figure into `out`: `scale_raw.csv`, `scale_summary.csv`, `scale.svg` and
/// `scale_claims.md`. Returns the files written.
pub fn run(
    root: &Path,
    out: &Path,
    quick: bool,
    trials: usize,
    base: u64,
    fresh: bool,
) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let points = points(quick);
    let settings = vec![format!("scale quick {quick}"), format!("trials {trials}"), format!("seed {base}")];
    let current = Manifest::current(root, settings)?;
    let manifest = out.join("scale_manifest.txt");
    let earlier = Manifest::read_file(&manifest);
    let resume = !fresh && out.join("scale_raw.csv").exists() && current.mismatch(earlier.as_ref()).is_none();
    if !resume && out.join("scale_raw.csv").exists() {
        eprintln!(
            "reproduce-figures: scale: recomputing every row, not resuming an earlier run of other code or settings"
        );
        std::fs::remove_file(out.join("scale_raw.csv"))?;
    }
    write_atomic(&manifest, current.to_text(root).as_bytes())?;
    let mut rows = if resume { read_raw(out, &points)? } else { BTreeMap::new() };
    for (i, p) in points.iter().enumerate() {
        for trial in 0..trials {
            let todo: Vec<ScaleMethod> = ScaleMethod::ALL
                .into_iter()
                .filter(|m| m.runs_at(p.n) && !rows.contains_key(&(*p, *m, trial)))
                .collect();
            if todo.is_empty() {
                continue;
            }
            let seed = p.seed(base, trial);
            let (domain, _) = p.config().domain(seed)?;
            domain.model().candidate_optima()?;
            for m in todo {
                let start = Instant::now();
                let (evoi, epu, eus) = m
                    .run(&domain, p.k, mix(seed ^ m as u64))
                    .with_context(|| format!("{p:?} {}", m.name()))?;
                let seconds = start.elapsed().as_secs_f64();
                let stored = |x: f64| format!("{x:.9}").parse().unwrap_or(x);
                let row = ScaleRow {
                    evoi: stored(evoi),
                    epu: stored(epu),
                    eus: eus.map(stored),
                    seconds: format!("{seconds:.6}").parse().unwrap_or(seconds),
                };
                rows.insert((*p, m, trial), row);
            }
            write_raw(out, &rows, base)?;
        }
        eprintln!(
            "reproduce-figures: scale: point {}/{} done ({} n = {}, k = {}, {} pairs)",
            i + 1,
            points.len(),
            p.series.name(),
            p.n,
            p.k,
            p.pairs()
        );
    }
    write_raw(out, &rows, base)?;
    let summary = summarise(&rows);
    write_summary(out, &summary)?;
    crate::scale_plot::plot(out, &summary)?;
    let claims = claims(&summary, trials);
    write_atomic(&out.join("scale_claims.md"), claims.as_bytes())?;
    Ok(["scale_manifest.txt", "scale_raw.csv", "scale_summary.csv", "scale.svg", "scale_claims.md"]
        .iter()
        .map(|f| out.join(f))
        .collect())
}

/// A summary row: a point and a method over its trials.
#[derive(Debug, Clone)]
pub struct ScaleSummary {
    pub point: Point,
    pub method: ScaleMethod,
    pub trials: usize,
    pub evoi: MeanCi,
    pub seconds: MeanCi,
}

fn summarise(rows: &BTreeMap<Key, ScaleRow>) -> Vec<ScaleSummary> {
    let mut groups: BTreeMap<(Point, ScaleMethod), Vec<&ScaleRow>> = BTreeMap::new();
    for ((p, m, _), r) in rows {
        groups.entry((*p, *m)).or_default().push(r);
    }
    groups
        .into_iter()
        .map(|((point, method), rs)| ScaleSummary {
            point,
            method,
            trials: rs.len(),
            evoi: MeanCi::of(&rs.iter().map(|r| r.evoi).collect::<Vec<_>>()),
            seconds: MeanCi::of(&rs.iter().map(|r| r.seconds).collect::<Vec<_>>()),
        })
        .collect()
}

fn write_summary(out: &Path, rows: &[ScaleSummary]) -> anyhow::Result<()> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header(&SUMMARY_HEADER))?;
    for r in rows {
        w.write_record([
            "scale".to_string(),
            "rock-kinds".to_string(),
            "-".to_string(),
            r.point.n.to_string(),
            r.point.k.to_string(),
            r.method.name().to_string(),
            r.trials.to_string(),
            format!("{:.9}", r.evoi.mean),
            format!("{:.9}", r.evoi.ci95),
            format!("{:.6}", r.seconds.mean),
            format!("{:.6}", r.seconds.ci95),
            r.point.series.name().to_string(),
            (r.point.width * r.point.height).to_string(),
            FEATURES.to_string(),
        ])?;
    }
    let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("csv: {e}"))?;
    Ok(write_atomic(&out.join("scale_summary.csv"), &bytes)?)
}

/// Least-squares slope of log(y) against log(x).
fn log_slope(points: &[(f64, f64)]) -> Option<f64> {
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

/// Our own claims about scaling, each judged from the summary.
fn claims(rows: &[ScaleSummary], trials: usize) -> String {
    let mut text = String::from("| claim (ours, not the paper's) | measured | verdict |\n|---|---|---|\n");
    let series = |s: Series, m: ScaleMethod, k: usize| -> Vec<(f64, f64)> {
        rows.iter()
            .filter(|r| r.point.series == s && r.method == m && r.point.k == k)
            .map(|r| ((if s == Series::Size { r.point.pairs() } else { r.point.n }) as f64, r.seconds.mean))
            .collect()
    };
    let verdict = |ok: bool| if ok { "holds" } else { "fails" };
    if let Some(slope) = log_slope(&series(Series::Size, ScaleMethod::GreedyAscent, 4)) {
        text.push_str(&format!(
            "| Greedy (ascent) time grows about linearly with the model's size at n = 100 (log-log slope at most 1.25) | slope {slope:.2} | {} |\n",
            verdict(slope <= 1.25)
        ));
    }
    if let Some(slope) = log_slope(&series(Series::Candidates, ScaleMethod::GreedyAscent, 4)) {
        text.push_str(&format!(
            "| Greedy (ascent) time grows at most quadratically with n on 5 x 30 at k = 4 (log-log slope at most 2) | slope {slope:.2} | {} |\n",
            verdict(slope <= 2.0)
        ));
    }
    // Where enumeration runs, the ascent's EVOI against the exact greedy step's.
    let pairs: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.method == ScaleMethod::GreedyAscent)
        .filter_map(|a| {
            rows.iter()
                .find(|e| e.method == ScaleMethod::GreedyEnumeration && e.point == a.point)
                .map(|e| (a.evoi.mean, e.evoi.mean))
        })
        .collect();
    if !pairs.is_empty() {
        let worst =
            pairs.iter().map(|(a, e)| if *e > 0.0 { a / e } else { 1.0 }).fold(f64::INFINITY, f64::min);
        text.push_str(&format!(
            "| The ascent's greedy EVOI is within 1% of exact-step greedy wherever both run ({} points) | worst ratio {worst:.4} | {} |\n",
            pairs.len(),
            verdict(worst >= 0.99)
        ));
    }
    text.push_str(&format!(
        "\n{trials} trials per point; times are wall-clock seconds on the machine that ran them.\n"
    ));
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(
        series: Series,
        width: usize,
        n: usize,
        method: ScaleMethod,
        evoi: f64,
        seconds: f64,
    ) -> ScaleSummary {
        let point = Point { series, width, height: 30, n, k: 4 };
        let one = |x| MeanCi { mean: x, ci95: 0.0 };
        ScaleSummary { point, method, trials: 1, evoi: one(evoi), seconds: one(seconds) }
    }

    #[test]
    fn slopes_and_verdicts() {
        assert!((log_slope(&[(1.0, 1.0), (10.0, 100.0), (100.0, 10_000.0)]).unwrap() - 2.0).abs() < 1e-12);
        assert_eq!(log_slope(&[(1.0, 1.0)]), None);
        // Time linear in size and in n, ascent equal to enumeration: every claim holds.
        let good: Vec<ScaleSummary> = [(5, 1.0), (50, 10.0), (500, 100.0)]
            .iter()
            .flat_map(|&(w, t)| {
                [
                    summary(Series::Size, w, 100, ScaleMethod::GreedyAscent, 1.0, t),
                    summary(Series::Candidates, 5, w, ScaleMethod::GreedyAscent, 1.0, t),
                    summary(Series::Candidates, 5, w, ScaleMethod::GreedyEnumeration, 1.0, t),
                ]
            })
            .collect();
        let text = claims(&good, 3);
        assert_eq!(text.matches("| holds |").count(), 3, "{text}");
        // Cubic time and an ascent 5% short: every claim fails.
        let bad: Vec<ScaleSummary> = [(5, 1.0), (50, 1e3), (500, 1e6)]
            .iter()
            .flat_map(|&(w, t)| {
                [
                    summary(Series::Size, w, 100, ScaleMethod::GreedyAscent, 0.95, t),
                    summary(Series::Candidates, 5, w, ScaleMethod::GreedyAscent, 0.95, t),
                    summary(Series::Candidates, 5, w, ScaleMethod::GreedyEnumeration, 1.0, t),
                ]
            })
            .collect();
        let text = claims(&bad, 3);
        assert_eq!(text.matches("| fails |").count(), 3, "{text}");
    }
}
