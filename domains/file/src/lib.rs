//! User domains from TOML files, so that a problem can be brought without writing Rust: a
//! grid-world format (size, start, named moves, noise, terminal rows or cells, candidates as cell
//! values or weighted cell features, prior, criterion) and a general tabular format (states,
//! actions, transitions, rewards per candidate, prior). `docs/DOMAIN-FORMAT.md` documents both.
//!
//! **Invariant: loading never panics; every problem is a [`DomainFileError`] naming the file,
//! the field, the value and what was expected.**
//!
//! ```
//! let domain = evoi_domain_file::load_str(
//!     r#"
//! [tabular]
//! states = 2
//! actions = 2
//! start = 0
//! terminal = [1]
//! criterion = "episodic"
//! transitions = [
//!   { state = 0, action = 0, to = [{ state = 1, p = 1.0 }] },
//!   { state = 0, action = 1, to = [{ state = 1, p = 1.0 }] },
//! ]
//!
//! [[candidates]]
//! name = "left"
//! pairs = [{ state = 0, action = 0, value = 1.0 }]
//!
//! [[candidates]]
//! name = "right"
//! pairs = [{ state = 0, action = 1, value = 1.0 }]
//! "#,
//!     "two.toml",
//! )
//! .unwrap();
//! assert_eq!(domain.candidate_names(), ["left", "right"]);
//! assert_eq!(domain.model().prior().probabilities(), [0.5, 0.5]);
//! ```

mod features;
mod npy;
mod sampled;
mod samples;
mod schema;
mod validate;
mod writer;

use std::path::Path;

pub use evoi_domain::{CellFeature, Domain};

pub use features::{MAX_FEATURE_CELLS, MAX_FEATURE_WORK, MAX_FEATURES};
pub use sampled::{DirichletGroup, MAX_SAMPLED, MAX_SAMPLED_WEIGHTS, SampledSection, WeightDistribution};
pub use samples::{MAX_SAMPLES_READ, MAX_SAMPLES_READ_WEIGHTS, SamplesSection};
pub use schema::{
    CandidateSection, CellValue, CriterionFields, DomainFile, GridSection, MoveSection, Outcome, PairValue,
    TabularSection, TransitionSection,
};
pub use writer::{cell_values, to_toml};

/// Everything that can be wrong with a domain file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DomainFileError {
    /// The file could not be read.
    #[error("{file}: cannot read: {message}")]
    Io {
        /// The file.
        file: String,
        /// The system's message.
        message: String,
    },
    /// Not valid TOML, or a field of the wrong type, a missing or an unknown field.
    #[error("{file}: {message}")]
    Parse {
        /// The file.
        file: String,
        /// The parser's message, with line and column.
        message: String,
    },
    /// A field whose value is out of range or inconsistent with the rest.
    #[error("{file}: field `{field}` = {value}: expected {expected}")]
    Field {
        /// The file.
        file: String,
        /// The field's path, e.g. `candidates[2].cells[0].at`.
        field: String,
        /// The value found.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// The model the fields describe is invalid (for example, a policy that never terminates).
    #[error("{file}: {message}")]
    Model {
        /// The file.
        file: String,
        /// What is wrong.
        message: String,
    },
}

/// Largest domain file read, in bytes (1 GiB; a JSON file of a million transitions is about
/// 60 MB). A longer file, or an endless one such as `/dev/zero`, is an error once this much is
/// read.
pub const MAX_FILE_BYTES: u64 = 1 << 30;

/// Loads a domain file (at most [`MAX_FILE_BYTES`] of it).
pub fn load(path: &Path) -> Result<Domain, DomainFileError> {
    let file = path.display().to_string();
    let text = evoi_io::read_text(path, MAX_FILE_BYTES)
        .map_err(|e| DomainFileError::Io { file: file.clone(), message: e.reason() })?;
    load_str(&text, &file)
}

/// Loads a domain file's text from a reader (standard input, say), `file` naming it in errors;
/// at most [`MAX_FILE_BYTES`] of it.
pub fn load_reader(reader: impl std::io::Read, file: &str) -> Result<Domain, DomainFileError> {
    let text = evoi_io::read_text_from(reader, file, MAX_FILE_BYTES)
        .map_err(|e| DomainFileError::Io { file: file.to_string(), message: e.reason() })?;
    load_str(&text, file)
}

/// Parses and validates the text of a domain file; `file` names it in errors. A file whose
/// name ends in `.json` is read as JSON with the same fields (no comments; it parses in a
/// fraction of TOML's memory, for models of a million transitions); any other as TOML.
pub fn load_str(text: &str, file: &str) -> Result<Domain, DomainFileError> {
    parse_str(text, file)?.validate(file)
}

/// Parses the text of a domain file into its fields, unchecked, to read or change them before
/// [`DomainFile::validate`] or [`to_toml`]; `file` names it in errors, and one ending in `.json`
/// is read as JSON.
pub fn parse_str(text: &str, file: &str) -> Result<DomainFile, DomainFileError> {
    let parse_error = |message: String| DomainFileError::Parse { file: file.to_string(), message };
    if file.ends_with(".json") {
        // serde reads a struct from an array too: `[]` would be an empty domain.
        if !text.trim_start().starts_with('{') {
            return Err(parse_error("a JSON domain file is one object, {...}".into()));
        }
        serde_json::from_str(text).map_err(|e| parse_error(e.to_string()))
    } else {
        toml::from_str(text).map_err(|e| parse_error(e.to_string().trim_end().to_string()))
    }
}

impl DomainFile {
    /// The feature names candidates' weights refer to, in name order: a grid's `[features]`,
    /// or a tabular model's `[tabular.features]`.
    pub(crate) fn feature_names(&self) -> Vec<&str> {
        match &self.tabular {
            Some(t) if self.grid.is_none() => t.features.keys().map(String::as_str).collect(),
            _ => self.features.keys().map(String::as_str).collect(),
        }
    }

    /// Checks the fields and builds the model, as loading does; `file` names it in errors.
    pub fn validate(&self, file: &str) -> Result<Domain, DomainFileError> {
        validate::Validator { file }.domain(self)
    }
}
