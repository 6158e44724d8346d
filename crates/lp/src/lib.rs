//! LP and MILP models, solved by HiGHS behind the `highs` feature; the only crate in the
//! workspace that touches `highs` types.
//!
//! Build a [`LinearModel`] column by column and row by row, pick [`SolverOptions`], and call
//! `LinearModel::solve` (with the `highs` feature). A solver outcome (optimal, infeasible, time
//! limit, ...) is not an error: it is the [`SolveStatus`] of the returned [`Outcome`], together
//! with whatever primal solution HiGHS has. A malformed model (NaN coefficient, crossed bounds, a
//! row naming a column the model does not have) or an option HiGHS rejects is an [`LpError`].
//! Without the feature the crate builds no C++ at all: the model types, the options and the
//! statuses are there for the crates that name them, and nothing solves.
//!
//! ```
//! use evoi_lp::{ColumnKind, LinearModel, Sense, SolverOptions, SolveStatus};
//! let mut model = LinearModel::new(Sense::Maximise);
//! let x = model.add_column(ColumnKind::Continuous, 1.0, 0.0, f64::INFINITY);
//! let y = model.add_column(ColumnKind::Binary, 2.0, 0.0, 1.0);
//! model.add_row(f64::NEG_INFINITY, 1.5, &[(x, 1.0), (y, 1.0)]);
//! assert!(model.validate().is_ok() && model.is_mip());
//! # #[cfg(feature = "highs")]
//! # {
//! let outcome = model.solve(&SolverOptions::default()).unwrap();
//! assert_eq!(outcome.status, SolveStatus::Optimal);
//! assert!((outcome.objective.unwrap() - 2.5).abs() < 1e-9);
//! # }
//! ```

mod model;
mod options;
mod outcome;
#[cfg(feature = "highs")]
mod solve;

pub use model::{ColumnId, ColumnKind, LinearModel, RowId, Sense};
pub use options::SolverOptions;
pub use outcome::{Outcome, SolveStatus};

/// Errors of this crate: a malformed model or options HiGHS would not take.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LpError {
    /// A number in the model is NaN, or infinite where only a bound may be infinite.
    #[error("{what} is {value}, expected a finite number")]
    NotFinite {
        /// Which number, e.g. "cost of column 3".
        what: String,
        /// The offending value.
        value: f64,
    },
    /// A column or row whose lower bound exceeds its upper bound.
    #[error("{what} has lower bound {lower} above upper bound {upper}")]
    CrossedBounds {
        /// Which column or row.
        what: String,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// A row refers to a column this model does not have.
    #[error("row {row} refers to column {column}, but the model has {columns} columns")]
    UnknownColumn {
        /// Row index.
        row: usize,
        /// Column index given.
        column: usize,
        /// Number of columns of the model.
        columns: usize,
    },
    /// A start point whose length is not the number of columns.
    #[error("a start point of {got} values for a model of {expected} columns")]
    StartLength {
        /// Values given.
        got: usize,
        /// Columns of the model.
        expected: usize,
    },
    /// A solver option outside its valid range.
    #[error("option {option} = {value}: {expected}")]
    InvalidOption {
        /// Option name.
        option: &'static str,
        /// The value given, printed.
        value: String,
        /// What is expected.
        expected: &'static str,
    },
    /// HiGHS refused the model or an option, or failed while solving.
    #[error("HiGHS failed while {stage}: {status}")]
    Solver {
        /// What was being done.
        stage: &'static str,
        /// HiGHS's status, printed.
        status: String,
    },
}
