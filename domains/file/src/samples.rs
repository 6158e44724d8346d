//! `[samples]`: candidates read from numpy arrays of posterior samples (an (n, d) array of
//! feature weights and an optional (n,) array of log-weights), with repeated samples merged.

use std::borrow::Cow;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::npy::read_npy;
use crate::validate::{MAX_REWARD, Validator};
use crate::{CandidateSection, DomainFile, DomainFileError, MAX_FEATURES, MAX_SAMPLED, MAX_SAMPLED_WEIGHTS};

/// The most samples `[samples]` reads (before repeats are merged); at most [`MAX_SAMPLED`]
/// distinct ones remain.
pub const MAX_SAMPLES_READ: usize = 1_000_000;

/// The most weights (samples x features) `[samples]` reads: 10^8, 800 MB while they are held.
pub const MAX_SAMPLES_READ_WEIGHTS: usize = 100_000_000;

/// `[samples]`: one candidate per distinct row of `weights`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SamplesSection {
    /// A `.npy` file of shape (n, d), float64 or float32: row i is sample i's weight on each of
    /// `features`. A relative path is read from the domain file's folder.
    pub weights: String,
    /// The feature of each column of `weights`, in order: every feature of `[features]` once.
    pub features: Vec<String>,
    /// An optional `.npy` file of shape (n,): sample i's prior probability is proportional to
    /// `exp(log_weights[i])`. Without it, samples are equally likely.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub log_weights: Option<String>,
    /// Candidate names are `"{name_prefix} {i}"`, i the first row of the candidate's weights
    /// (default `sample`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name_prefix: Option<String>,
}

/// The candidates a file gives: its `[[candidates]]`, those `[sampled]` draws, or those
/// `[samples]` reads (each distinct row once, in order of its first row, with the summed
/// probability of its rows as the prior, and the number of rows read).
pub(crate) struct Given<'a> {
    pub(crate) candidates: Cow<'a, [CandidateSection]>,
    pub(crate) prior: Option<Vec<f64>>,
    /// Rows read, before merging (`[samples]` only).
    pub(crate) read: Option<usize>,
}

impl Validator<'_> {
    /// The candidates of `d`, from whichever section gives them.
    pub(crate) fn given<'a>(&self, d: &'a DomainFile) -> Result<Given<'a>, DomainFileError> {
        match (&d.samples, &d.sampled) {
            (Some(s), _) => self.read_samples(d, s),
            (None, Some(s)) => {
                Ok(Given { candidates: Cow::Owned(self.draw(d, s)?), prior: None, read: None })
            }
            (None, None) => Ok(Given { candidates: Cow::Borrowed(&d.candidates), prior: None, read: None }),
        }
    }

    fn sample_path(&self, name: &str) -> PathBuf {
        let given = Path::new(name);
        match Path::new(self.file).parent() {
            Some(dir) if given.is_relative() => dir.join(given),
            _ => given.to_path_buf(),
        }
    }

    /// Reads and merges `[samples]`.
    fn read_samples<'a>(&self, d: &DomainFile, s: &SamplesSection) -> Result<Given<'a>, DomainFileError> {
        for (present, what) in [
            (!d.candidates.is_empty(), "[[candidates]]"),
            (d.sampled.is_some(), "[sampled]"),
            (d.prior.is_some(), "prior (give log_weights)"),
        ] {
            if present {
                return Err(self.field("samples", what, format!("no {what} with [samples]")));
            }
        }
        let names = d.feature_names();
        if names.is_empty() {
            return Err(self.field(
                "samples",
                "no features",
                "[samples] with the features of a [grid]'s [features] or of [tabular.features]",
            ));
        }
        if s.features.is_empty() || s.features.len() > MAX_FEATURES {
            return Err(self.field(
                "samples.features",
                format!("{} features", s.features.len()),
                format!("1 to {MAX_FEATURES} features, the columns of samples.weights"),
            ));
        }
        let mut seen = std::collections::BTreeSet::new();
        for (i, name) in s.features.iter().enumerate() {
            if !names.contains(&name.as_str()) {
                return Err(self.field(
                    format!("samples.features[{i}]"),
                    name,
                    "the name of a feature of [features]",
                ));
            }
            if !seen.insert(name.as_str()) {
                return Err(self.field(
                    format!("samples.features[{i}]"),
                    name,
                    "a feature not listed before",
                ));
            }
        }
        if let Some(missing) = names.iter().find(|k| !seen.contains(**k)) {
            return Err(self.field("samples.features", missing, "every feature of [features], once each"));
        }
        let prefix = match &s.name_prefix {
            Some(p) if p.trim().is_empty() => {
                return Err(self.field("samples.name_prefix", p, "a prefix that is not empty"));
            }
            Some(p) => p.clone(),
            None => "sample".to_string(),
        };
        let read = |field: &str, name: &str, max: usize| {
            let path = self.sample_path(name);
            read_npy(&path, max).map_err(|e| self.field(field, path.display(), e))
        };
        let max = MAX_SAMPLES_READ.saturating_mul(s.features.len()).min(MAX_SAMPLES_READ_WEIGHTS);
        let w = read("samples.weights", &s.weights, max)?;
        let (n, cols) = w.shape;
        if w.one_dimensional || cols != s.features.len() {
            return Err(self.field(
                "samples.weights",
                format!("an array of shape {}", w.shape_text()),
                format!("an (n, {}) array: one column per feature of samples.features", s.features.len()),
            ));
        }
        if n == 0 || n > MAX_SAMPLES_READ {
            return Err(self.field(
                "samples.weights",
                format!("{n} rows"),
                format!("1 to {MAX_SAMPLES_READ} samples"),
            ));
        }
        // The field of a bad weight is named only when there is one.
        if let Some(j) = w.data.iter().position(|x| !(x.is_finite() && x.abs() <= MAX_REWARD)) {
            self.reward(&format!("samples.weights[{}][{}]", j / cols, j % cols), w.data[j])?;
        }
        let log = match &s.log_weights {
            None => vec![0.0; n],
            Some(name) => {
                let l = read("samples.log_weights", name, MAX_SAMPLES_READ)?;
                if !l.one_dimensional || l.shape.0 != n {
                    return Err(self.field(
                        "samples.log_weights",
                        format!("an array of shape {}", l.shape_text()),
                        format!("an ({n},) array: one log-weight per sample"),
                    ));
                }
                if let Some(i) = l.data.iter().position(|x| !x.is_finite()) {
                    return Err(self.field(
                        format!("samples.log_weights[{i}]"),
                        l.data[i],
                        "a finite number",
                    ));
                }
                l.data
            }
        };
        let top = log.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let mass: Vec<f64> = log.iter().map(|l| (l - top).exp()).collect();
        let total: f64 = mass.iter().sum();
        let most = (MAX_SAMPLED as usize).min(MAX_SAMPLED_WEIGHTS / cols);
        let share: Vec<f64> = mass.iter().map(|m| m / total).collect();
        let (rows, prior) = evoi_domain::merge_repeated_rows(&w.data, cols, &share, most).map_err(|i| {
            self.field(
                "samples.weights",
                format!("more than {most} distinct samples of {cols} features (row {i})"),
                format!("at most {MAX_SAMPLED} distinct samples and {MAX_SAMPLED_WEIGHTS} weights in all"),
            )
        })?;
        let candidates = rows
            .iter()
            .map(|&i| CandidateSection {
                name: Some(format!("{prefix} {i}")),
                weights: s
                    .features
                    .iter()
                    .cloned()
                    .zip(w.data[i * cols..(i + 1) * cols].iter().copied())
                    .collect(),
                ..CandidateSection::default()
            })
            .collect();
        Ok(Given { candidates: Cow::Owned(candidates), prior: Some(prior), read: Some(n) })
    }
}
