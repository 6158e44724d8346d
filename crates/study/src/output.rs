//! A study's files: the rows as CSV (the csv crate's serde writer, numbers with 9 decimals), and
//! `simulate.csv` and `simulate.svg` written into a folder, never over a file that is not ours.

use std::path::Path;

use crate::{SimulatedRound, StudyError};

/// The CSV header.
pub const SIMULATE_HEADER: &str = "method,truth,seed,round,regret,belief_on_truth";

/// A float as the CSV writes it: 9 decimals.
pub(crate) fn nine_decimals<S: serde::Serializer>(x: &f64, serializer: S) -> Result<S::Ok, S::Error> {
    serializer.collect_str(&format_args!("{x:.9}"))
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

/// The files a study writes, and how each of them begins.
const STUDY_FILES: [(&str, &str); 2] =
    [("simulate.csv", SIMULATE_HEADER), ("simulate.svg", "<!-- written by evoi simulate -->")];

/// Checks, before any work, that `dir` holds no `simulate.csv` or `simulate.svg` that an
/// earlier `evoi simulate` did not write.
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

/// Writes `simulate.csv` and `simulate.svg` into `dir` (checked again, both before either is
/// written), replacing only files an earlier `evoi simulate` wrote.
pub fn write_study(dir: &Path, csv: &str, svg: &str) -> Result<(), StudyError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| StudyError::Write { path: dir.display().to_string(), message: e.to_string() })?;
    check_study_dir(dir)?;
    for ((name, _), text) in STUDY_FILES.iter().zip([csv, svg]) {
        let path = dir.join(name);
        evoi_io::write_atomic(&path, text.as_bytes())
            .map_err(|e| StudyError::Write { path: path.display().to_string(), message: e.to_string() })?;
    }
    Ok(())
}
