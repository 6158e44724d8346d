//! A study's files: the rows as CSV (the csv crate's serde writer, numbers with 9 decimals), the
//! summary's curves and paired comparisons as CSV, and the plot, written into a folder, never
//! over a file that is not ours.

use std::path::Path;

use crate::{SimulatedRound, StudyError, Summary, to_svg};

/// The CSV header.
pub const SIMULATE_HEADER: &str = "method,truth,seed,round,regret,belief_on_truth,evoi";
/// The header of the summary's curves: a method's mean regret after `round` answers, its 95%
/// interval (empty with one unit) of kind `interval` over `units` independent units of `unit`.
pub const SUMMARY_HEADER: &str = "method,round,mean_regret,lower,upper,interval,unit,units";
/// The header of the paired comparisons: the regret of `method_a` minus that of `method_b`,
/// unit by unit, its mean and 95% interval, the Wilcoxon signed-rank p-value over the nonzero
/// differences, and the method with the lower regret at the 5% level (or `cannot tell`).
pub const PAIRED_HEADER: &str =
    "method_a,method_b,round,mean_difference,lower,upper,interval,unit,pairs,nonzero,wilcoxon_p,better";

/// A float as the CSVs write it: 9 decimals, and 0 without a sign (a mean of zeros that rounding
/// left at -1e-17 is 0.000000000, not -0.000000000).
fn decimals(x: f64) -> String {
    let shown = format!("{x:.9}");
    match shown.strip_prefix('-') {
        Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_string(),
        _ => shown,
    }
}

/// [`decimals`] for serde.
pub(crate) fn nine_decimals<S: serde::Serializer>(x: &f64, serializer: S) -> Result<S::Ok, S::Error> {
    serializer.collect_str(&decimals(*x))
}

/// [`decimals`] for serde, empty for `None`.
pub(crate) fn nine_decimals_or_empty<S: serde::Serializer>(
    x: &Option<f64>,
    serializer: S,
) -> Result<S::Ok, S::Error> {
    serializer.collect_str(&x.map_or_else(String::new, decimals))
}

/// The rows as CSV, numbers with 9 decimals.
pub fn to_csv(rows: &[SimulatedRound]) -> Result<String, StudyError> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    for r in rows {
        writer
            .serialize(r)
            .map_err(|e| StudyError::Write { path: "simulate.csv".into(), message: e.to_string() })?;
    }
    let bytes = writer
        .into_inner()
        .map_err(|e| StudyError::Write { path: "simulate.csv".into(), message: e.to_string() })?;
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}

fn bounds(b: Option<(f64, f64)>) -> (String, String) {
    b.map_or((String::new(), String::new()), |(lo, hi)| (decimals(lo), decimals(hi)))
}

/// The summary's curves as CSV ([`SUMMARY_HEADER`]).
pub fn summary_csv(summary: &Summary) -> String {
    let mut out = format!("{SUMMARY_HEADER}\n");
    for p in summary.curves.iter().flatten() {
        let (lo, hi) = bounds(p.regret.bounds);
        out += &format!(
            "{},{},{},{lo},{hi},{},{},{}\n",
            p.method.name(),
            p.round,
            decimals(p.regret.mean),
            summary.kind.name(),
            p.unit.name(),
            p.regret.units
        );
    }
    out
}

/// The paired comparisons as CSV ([`PAIRED_HEADER`]).
pub fn paired_csv(summary: &Summary) -> String {
    let mut out = format!("{PAIRED_HEADER}\n");
    for p in summary.paired.iter().flatten() {
        let (lo, hi) = bounds(p.difference.bounds);
        out += &format!(
            "{},{},{},{},{lo},{hi},{},{},{},{},{:.9},{}\n",
            p.first.name(),
            p.second.name(),
            p.round,
            decimals(p.difference.mean),
            summary.kind.name(),
            p.unit.name(),
            p.difference.units,
            p.test.nonzero,
            p.test.p,
            p.better().map_or_else(|| "cannot tell".to_string(), |m| m.name())
        );
    }
    out
}

/// The files a study writes, and how each of them begins (`simulate.csv`: as every version's
/// header does, those written before the `evoi` column too).
const STUDY_FILES: [(&str, &str); 4] = [
    ("simulate.csv", "method,truth,seed,round,regret,belief_on_truth"),
    ("simulate-summary.csv", SUMMARY_HEADER),
    ("simulate-paired.csv", PAIRED_HEADER),
    ("simulate.svg", "<!-- written by evoi simulate -->"),
];

/// Checks, before any work, that `dir` holds none of a study's files (`simulate.csv`,
/// `simulate-summary.csv`, `simulate-paired.csv`, `simulate.svg`) that an earlier
/// `evoi simulate` did not write.
pub fn check_study_dir(dir: &Path) -> Result<(), StudyError> {
    for (name, ours) in STUDY_FILES {
        let path = dir.join(name);
        if std::fs::symlink_metadata(&path).is_ok() {
            let ours =
                path.is_file() && std::fs::read_to_string(&path).is_ok_and(|text| text.starts_with(ours));
            if !ours {
                return Err(StudyError::NotOurs { path: path.display().to_string() });
            }
        }
    }
    Ok(())
}

/// A study's four files as text: the rows, the summary's curves and paired comparisons, and
/// the plot. Every front end writes these, so a study reads the same from each.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StudyFiles {
    /// `simulate.csv`: the rows.
    pub rows: String,
    /// `simulate-summary.csv`: mean regret per method and round with its interval.
    pub summary: String,
    /// `simulate-paired.csv`: every two methods' paired difference and signed-rank test.
    pub paired: String,
    /// `simulate.svg`: regret against rounds.
    pub svg: String,
}

impl StudyFiles {
    /// The files of a study of questions of `k` options on the domain `name`, from its rows
    /// and their summary.
    pub fn new(
        rows: &[SimulatedRound],
        summary: &Summary,
        name: Option<&str>,
        k: usize,
    ) -> Result<Self, StudyError> {
        let title = format!("{}: regret against answers (k = {k})", name.unwrap_or("simulated users"));
        Ok(Self {
            rows: to_csv(rows)?,
            summary: summary_csv(summary),
            paired: paired_csv(summary),
            svg: to_svg(summary, &title)?,
        })
    }

    /// Writes the four files into `dir` (checked again, all before any is written), replacing
    /// only files an earlier `evoi simulate` wrote.
    pub fn write(&self, dir: &Path) -> Result<(), StudyError> {
        std::fs::create_dir_all(dir)
            .map_err(|e| StudyError::Write { path: dir.display().to_string(), message: e.to_string() })?;
        check_study_dir(dir)?;
        for ((name, _), text) in STUDY_FILES.iter().zip([&self.rows, &self.summary, &self.paired, &self.svg])
        {
            let path = dir.join(name);
            evoi_io::write_atomic(&path, text.as_bytes()).map_err(|e| StudyError::Write {
                path: path.display().to_string(),
                message: e.to_string(),
            })?;
        }
        Ok(())
    }
}
