//! LP and MILP models solved by HiGHS; the only crate in the workspace that touches `highs` types.
//!
//! Build a [`LinearModel`] column by column and row by row, pick [`SolverOptions`], and call
//! [`LinearModel::solve`]. A solver outcome (optimal, infeasible, time limit, ...) is not an
//! error: it is the [`SolveStatus`] of the returned [`Outcome`], together with whatever primal
//! solution HiGHS has. A malformed model (NaN coefficient, crossed bounds, a row naming a column
//! the model does not have) or an option HiGHS rejects is an [`LpError`].
//!
//! ```
//! use evoi_lp::{ColumnKind, LinearModel, Sense, SolverOptions, SolveStatus};
//! let mut model = LinearModel::new(Sense::Maximise);
//! let x = model.add_column(ColumnKind::Continuous, 1.0, 0.0, f64::INFINITY);
//! let y = model.add_column(ColumnKind::Binary, 2.0, 0.0, 1.0);
//! model.add_row(f64::NEG_INFINITY, 1.5, &[(x, 1.0), (y, 1.0)]);
//! let outcome = model.solve(&SolverOptions::default()).unwrap();
//! assert_eq!(outcome.status, SolveStatus::Optimal);
//! assert!((outcome.objective.unwrap() - 2.5).abs() < 1e-9);
//! ```

use std::num::NonZeroU32;
use std::time::Duration;

use highs::{HighsModelStatus, HighsSolutionStatus, RowProblem};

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

/// Optimisation direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sense {
    /// Maximise the objective.
    Maximise,
    /// Minimise the objective.
    Minimise,
}

/// The domain of a column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnKind {
    /// A real value within the bounds.
    Continuous,
    /// 0 or 1 (the bounds must lie within [0, 1]).
    Binary,
    /// An integer within the bounds.
    Integer,
}

/// A column of a [`LinearModel`], created by [`LinearModel::add_column`]. It is the column's
/// position: a row naming a position the model does not have is an error, but an id taken from
/// another model whose position exists here is not detected, so keep ids with their model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ColumnId(usize);

impl ColumnId {
    /// The column's position in the model and in [`Outcome::primal`].
    pub fn index(self) -> usize {
        self.0
    }
}

/// A row of one [`LinearModel`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct RowId(usize);

impl RowId {
    /// The row's position in the model.
    pub fn index(self) -> usize {
        self.0
    }
}

#[derive(Debug, Clone)]
struct Column {
    kind: ColumnKind,
    cost: f64,
    lower: f64,
    upper: f64,
}

#[derive(Debug, Clone)]
struct RowSpec {
    lower: f64,
    upper: f64,
    start: usize,
}

/// A linear (or mixed-integer linear) program: columns with costs and bounds, sparse rows.
#[derive(Debug, Clone)]
pub struct LinearModel {
    sense: Sense,
    columns: Vec<Column>,
    rows: Vec<RowSpec>,
    entries: Vec<(usize, f64)>,
}

impl LinearModel {
    /// An empty model.
    pub fn new(sense: Sense) -> Self {
        Self { sense, columns: Vec::new(), rows: Vec::new(), entries: Vec::new() }
    }

    /// Adds a column with objective coefficient `cost` and bounds `lower..=upper`
    /// (either may be infinite). Checked when the model is solved.
    pub fn add_column(&mut self, kind: ColumnKind, cost: f64, lower: f64, upper: f64) -> ColumnId {
        self.columns.push(Column { kind, cost, lower, upper });
        ColumnId(self.columns.len() - 1)
    }

    /// Adds the row `lower <= sum coefficient * column <= upper`. Checked when the model is solved.
    pub fn add_row(&mut self, lower: f64, upper: f64, terms: &[(ColumnId, f64)]) -> RowId {
        let start = self.entries.len();
        self.entries.extend(terms.iter().map(|&(c, v)| (c.0, v)));
        self.rows.push(RowSpec { lower, upper, start });
        RowId(self.rows.len() - 1)
    }

    /// Changes the objective coefficient of a column.
    pub fn set_cost(&mut self, column: ColumnId, cost: f64) {
        if let Some(c) = self.columns.get_mut(column.0) {
            c.cost = cost;
        }
    }

    /// Number of columns.
    pub fn num_columns(&self) -> usize {
        self.columns.len()
    }

    /// Number of rows.
    pub fn num_rows(&self) -> usize {
        self.rows.len()
    }

    /// Whether any column is binary or integer.
    pub fn is_mip(&self) -> bool {
        self.columns.iter().any(|c| c.kind != ColumnKind::Continuous)
    }

    fn row_terms(&self, row: usize) -> &[(usize, f64)] {
        let end = self.rows.get(row + 1).map_or(self.entries.len(), |r| r.start);
        &self.entries[self.rows[row].start..end]
    }

    /// Checks every number, bound and column reference.
    pub fn validate(&self) -> Result<(), LpError> {
        for (j, c) in self.columns.iter().enumerate() {
            check_finite(|| format!("cost of column {j}"), c.cost)?;
            check_bounds(|| format!("column {j}"), c.lower, c.upper)?;
            if c.kind == ColumnKind::Binary && (c.lower < 0.0 || c.upper > 1.0) {
                return Err(LpError::CrossedBounds {
                    what: format!("binary column {j} (bounds must lie within [0, 1])"),
                    lower: c.lower,
                    upper: c.upper,
                });
            }
        }
        for (i, r) in self.rows.iter().enumerate() {
            check_bounds(|| format!("row {i}"), r.lower, r.upper)?;
            for &(col, v) in self.row_terms(i) {
                if col >= self.columns.len() {
                    return Err(LpError::UnknownColumn { row: i, column: col, columns: self.columns.len() });
                }
                check_finite(|| format!("coefficient of column {col} in row {i}"), v)?;
            }
        }
        Ok(())
    }

    /// Solves the model with HiGHS.
    pub fn solve(&self, options: &SolverOptions) -> Result<Outcome, LpError> {
        self.solve_inner(options, None)
    }

    /// Solves the model with HiGHS, starting from a known point (one value per column): for a
    /// MILP, a feasible `start` is HiGHS's first incumbent, so the result is never worse.
    pub fn solve_from(&self, options: &SolverOptions, start: &[f64]) -> Result<Outcome, LpError> {
        if start.len() != self.columns.len() {
            return Err(LpError::StartLength { got: start.len(), expected: self.columns.len() });
        }
        if let Some(i) = start.iter().position(|v| !v.is_finite()) {
            return Err(LpError::NotFinite { what: format!("start value of column {i}"), value: start[i] });
        }
        self.solve_inner(options, Some(start))
    }

    fn solve_inner(&self, options: &SolverOptions, start: Option<&[f64]>) -> Result<Outcome, LpError> {
        self.validate()?;
        let mut problem = RowProblem::default();
        let cols: Vec<highs::Col> = self
            .columns
            .iter()
            .map(|c| match c.kind {
                ColumnKind::Continuous => problem.add_column(c.cost, c.lower..=c.upper),
                ColumnKind::Binary | ColumnKind::Integer => {
                    problem.add_integer_column(c.cost, c.lower..=c.upper)
                }
            })
            .collect();
        for i in 0..self.rows.len() {
            let r = &self.rows[i];
            problem.add_row(r.lower..=r.upper, self.row_terms(i).iter().map(|&(c, v)| (cols[c], v)));
        }
        let sense = match self.sense {
            Sense::Maximise => highs::Sense::Maximise,
            Sense::Minimise => highs::Sense::Minimise,
        };
        let mut model = problem
            .try_optimise(sense)
            .map_err(|s| LpError::Solver { stage: "loading the model", status: format!("{s:?}") })?;
        options.apply(&mut model)?;
        if let Some(start) = start {
            model.try_set_solution(Some(start), None, None, None).map_err(|s| LpError::Solver {
                stage: "setting the start point",
                status: format!("{s:?}"),
            })?;
        }
        let solved =
            model.try_solve().map_err(|s| LpError::Solver { stage: "solving", status: format!("{s:?}") })?;
        Ok(Outcome::read(&solved, self.is_mip(), self.columns.is_empty()))
    }
}

fn check_finite(what: impl FnOnce() -> String, value: f64) -> Result<(), LpError> {
    if value.is_finite() { Ok(()) } else { Err(LpError::NotFinite { what: what(), value }) }
}

fn check_bounds(what: impl Fn() -> String, lower: f64, upper: f64) -> Result<(), LpError> {
    if lower.is_nan() || lower == f64::INFINITY {
        return Err(LpError::NotFinite { what: format!("lower bound of {}", what()), value: lower });
    }
    if upper.is_nan() || upper == f64::NEG_INFINITY {
        return Err(LpError::NotFinite { what: format!("upper bound of {}", what()), value: upper });
    }
    if lower > upper {
        return Err(LpError::CrossedBounds { what: what(), lower, upper });
    }
    Ok(())
}

/// HiGHS options. Output is off and HiGHS runs on one thread unless asked otherwise.
///
/// HiGHS keeps one thread scheduler per OS thread, sized by the first solve on it: keep
/// `threads` the same for every solve on a thread, and parallelise across models instead.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverOptions {
    time_limit: Option<Duration>,
    mip_rel_gap: Option<f64>,
    threads: NonZeroU32,
    seed: Option<u32>,
    output: bool,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self { time_limit: None, mip_rel_gap: None, threads: NonZeroU32::MIN, seed: None, output: false }
    }
}

impl SolverOptions {
    /// Stops the solve after `limit` wall-clock time; the outcome then has status
    /// [`SolveStatus::TimeLimit`] and the incumbent, if any. Makes results run-dependent.
    pub fn with_time_limit(mut self, limit: Duration) -> Result<Self, LpError> {
        if limit.is_zero() {
            return Err(LpError::InvalidOption {
                option: "time_limit",
                value: format!("{limit:?}"),
                expected: "expected a positive duration",
            });
        }
        self.time_limit = Some(limit);
        Ok(self)
    }

    /// Relative MIP gap at which branch and bound stops (HiGHS's default is 1e-4).
    pub fn with_mip_rel_gap(mut self, gap: f64) -> Result<Self, LpError> {
        if !(gap.is_finite() && gap >= 0.0) {
            return Err(LpError::InvalidOption {
                option: "mip_rel_gap",
                value: gap.to_string(),
                expected: "expected a finite number >= 0",
            });
        }
        self.mip_rel_gap = Some(gap);
        Ok(self)
    }

    /// Number of HiGHS threads (default 1).
    pub fn with_threads(mut self, threads: NonZeroU32) -> Self {
        self.threads = threads;
        self
    }

    /// HiGHS's random seed.
    pub fn with_seed(mut self, seed: u32) -> Self {
        self.seed = Some(seed);
        self
    }

    /// Whether HiGHS prints its log (default: no).
    pub fn with_output(mut self, output: bool) -> Self {
        self.output = output;
        self
    }

    /// The time limit, if any.
    pub fn time_limit(&self) -> Option<Duration> {
        self.time_limit
    }

    fn apply(&self, model: &mut highs::Model) -> Result<(), LpError> {
        let fail = |option: &'static str| {
            move |s: highs::TrySetOptionError| LpError::Solver { stage: option, status: format!("{s:?}") }
        };
        let threads = i32::try_from(self.threads.get()).unwrap_or(i32::MAX);
        model.try_set_option("threads", threads).map_err(fail("setting threads"))?;
        if let Some(limit) = self.time_limit {
            model.try_set_option("time_limit", limit.as_secs_f64()).map_err(fail("setting time_limit"))?;
        }
        if let Some(gap) = self.mip_rel_gap {
            model.try_set_option("mip_rel_gap", gap).map_err(fail("setting mip_rel_gap"))?;
        }
        if let Some(seed) = self.seed {
            let seed = i32::try_from(seed % (i32::MAX as u32)).unwrap_or(0);
            model.try_set_option("random_seed", seed).map_err(fail("setting random_seed"))?;
        }
        if self.output {
            model.try_set_option("output_flag", true).map_err(fail("setting output_flag"))?;
            model.try_set_option("log_to_console", true).map_err(fail("setting log_to_console"))?;
        }
        Ok(())
    }
}

/// How a solve ended. Not an error: every outcome carries what HiGHS found. With the `serde`
/// feature it is written by its variant's name (`"Optimal"`, `"TimeLimit"`, ...).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum SolveStatus {
    /// Proven optimal (within the MIP gap for MILPs).
    Optimal,
    /// No feasible point exists.
    Infeasible,
    /// The objective is unbounded.
    Unbounded,
    /// HiGHS proved that the model is unbounded or infeasible, but not which.
    UnboundedOrInfeasible,
    /// The time limit was reached; [`Outcome::primal`] holds the incumbent if there is one.
    TimeLimit,
    /// The iteration limit was reached first.
    IterationLimit,
    /// Another limit stopped the search: an objective bound or target, a solution count, an
    /// interrupt, or memory.
    OtherLimit,
    /// HiGHS could not solve the model (a load, model, presolve, solve or postsolve error, or
    /// a status it does not name).
    SolverError,
}

impl SolveStatus {
    /// The status's name, as formats write it: `Optimal`, `Infeasible`, `Unbounded`,
    /// `UnboundedOrInfeasible`, `TimeLimit`, `IterationLimit`, `OtherLimit`, `SolverError`.
    pub fn name(&self) -> &'static str {
        match self {
            SolveStatus::Optimal => "Optimal",
            SolveStatus::Infeasible => "Infeasible",
            SolveStatus::Unbounded => "Unbounded",
            SolveStatus::UnboundedOrInfeasible => "UnboundedOrInfeasible",
            SolveStatus::TimeLimit => "TimeLimit",
            SolveStatus::IterationLimit => "IterationLimit",
            SolveStatus::OtherLimit => "OtherLimit",
            SolveStatus::SolverError => "SolverError",
        }
    }
}

impl std::fmt::Display for SolveStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The result of a solve.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// How the solve ended.
    pub status: SolveStatus,
    /// Column values, indexed by [`ColumnId::index`], when HiGHS has a feasible point.
    pub primal: Option<Vec<f64>>,
    /// Objective value of [`Outcome::primal`].
    pub objective: Option<f64>,
    /// Relative MIP gap of the incumbent (MILPs only).
    pub mip_gap: Option<f64>,
    /// The best bound on the objective that HiGHS proved (MILPs only): no feasible point is
    /// better than it.
    pub dual_bound: Option<f64>,
}

impl Outcome {
    fn read(solved: &highs::SolvedModel, is_mip: bool, empty: bool) -> Self {
        let status = match solved.status() {
            HighsModelStatus::Optimal => SolveStatus::Optimal,
            // An empty model is trivially optimal with objective 0.
            HighsModelStatus::ModelEmpty => SolveStatus::Optimal,
            HighsModelStatus::Infeasible => SolveStatus::Infeasible,
            HighsModelStatus::Unbounded => SolveStatus::Unbounded,
            HighsModelStatus::UnboundedOrInfeasible => SolveStatus::UnboundedOrInfeasible,
            HighsModelStatus::ReachedTimeLimit => SolveStatus::TimeLimit,
            HighsModelStatus::ReachedIterationLimit => SolveStatus::IterationLimit,
            HighsModelStatus::ObjectiveBound
            | HighsModelStatus::ObjectiveTarget
            | HighsModelStatus::ReachedSolutionLimit
            | HighsModelStatus::ReachedInterrupt
            | HighsModelStatus::ReachedMemoryLimit => SolveStatus::OtherLimit,
            HighsModelStatus::NotSet
            | HighsModelStatus::LoadError
            | HighsModelStatus::ModelError
            | HighsModelStatus::PresolveError
            | HighsModelStatus::SolveError
            | HighsModelStatus::PostsolveError
            | HighsModelStatus::Unknown => SolveStatus::SolverError,
            // The enum is non-exhaustive: a status of a later HiGHS is not understood.
            _ => SolveStatus::SolverError,
        };
        let feasible = empty || solved.primal_solution_status() == HighsSolutionStatus::Feasible;
        let has_point = feasible && !matches!(status, SolveStatus::Infeasible | SolveStatus::Unbounded);
        let primal = has_point.then(|| solved.get_solution().columns().to_vec());
        let objective = has_point.then(|| solved.objective_value());
        let mip_gap = (has_point && is_mip).then(|| solved.mip_gap());
        let dual_bound = if is_mip {
            solved.double_info_value(c"mip_dual_bound").ok().filter(|b| b.is_finite())
        } else {
            None
        };
        Self { status, primal, objective, mip_gap, dual_bound }
    }

    /// The primal solution if the status is [`SolveStatus::Optimal`].
    pub fn optimal(&self) -> Option<&[f64]> {
        match self.status {
            SolveStatus::Optimal => self.primal.as_deref(),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lp_max(costs: &[f64]) -> (LinearModel, Vec<ColumnId>) {
        let mut m = LinearModel::new(Sense::Maximise);
        let cols =
            costs.iter().map(|&c| m.add_column(ColumnKind::Continuous, c, 0.0, f64::INFINITY)).collect();
        (m, cols)
    }

    #[test]
    fn optimal_lp_matches_hand_solution() {
        // max 3x + 2y s.t. x + y <= 4, x + 3y <= 6, x <= 3: optimum x = 3, y = 1, value 11.
        let (mut m, c) = lp_max(&[3.0, 2.0]);
        m.add_row(f64::NEG_INFINITY, 4.0, &[(c[0], 1.0), (c[1], 1.0)]);
        m.add_row(f64::NEG_INFINITY, 6.0, &[(c[0], 1.0), (c[1], 3.0)]);
        m.add_row(f64::NEG_INFINITY, 3.0, &[(c[0], 1.0)]);
        let out = m.solve(&SolverOptions::default()).unwrap();
        assert_eq!(out.status, SolveStatus::Optimal);
        let x = out.optimal().unwrap();
        assert!((x[0] - 3.0).abs() < 1e-9 && (x[1] - 1.0).abs() < 1e-9, "{x:?}");
        assert!((out.objective.unwrap() - 11.0).abs() < 1e-9);
        assert_eq!(out.mip_gap, None);
    }

    /// Items (value, weight): (10, 5), (7, 4), (6, 3), capacity 7.
    fn knapsack() -> LinearModel {
        let mut m = LinearModel::new(Sense::Maximise);
        let items = [(10.0, 5.0), (7.0, 4.0), (6.0, 3.0)];
        let cols: Vec<_> =
            items.iter().map(|&(v, _)| m.add_column(ColumnKind::Binary, v, 0.0, 1.0)).collect();
        let terms: Vec<_> = cols.iter().zip(&items).map(|(&c, &(_, w))| (c, w)).collect();
        m.add_row(f64::NEG_INFINITY, 7.0, &terms);
        m
    }

    #[test]
    fn binary_knapsack_is_solved_exactly() {
        // Items (value, weight): (10, 5), (7, 4), (6, 3), capacity 7: best is items 2 and 3 = 13.
        let m = knapsack();
        let out = m.solve(&SolverOptions::default().with_mip_rel_gap(0.0).unwrap()).unwrap();
        assert_eq!(out.status, SolveStatus::Optimal);
        assert!((out.objective.unwrap() - 13.0).abs() < 1e-9);
        let x = out.primal.unwrap();
        assert!(x[0] < 0.5 && x[1] > 0.5 && x[2] > 0.5);
        assert!(out.mip_gap.unwrap() <= 1e-9);
        assert!((out.dual_bound.unwrap() - 13.0).abs() < 1e-6, "{:?}", out.dual_bound);
    }

    #[test]
    fn a_start_point_is_kept_when_the_time_runs_out() {
        // The knapsack again, from the start point {item 1} (value 10), with no time to search:
        // HiGHS keeps the start as its incumbent, and the proven bound is at least the optimum.
        let m = knapsack();
        let options = SolverOptions::default().with_mip_rel_gap(0.0).unwrap();
        let out = m.solve_from(&options, &[1.0, 0.0, 0.0]).unwrap();
        assert!(out.objective.unwrap() >= 10.0 - 1e-9);
        assert!(out.dual_bound.unwrap() >= 13.0 - 1e-6);
        assert_eq!(m.solve_from(&options, &[1.0]).unwrap_err(), LpError::StartLength { got: 1, expected: 3 });
        assert!(matches!(m.solve_from(&options, &[f64::NAN, 0.0, 0.0]), Err(LpError::NotFinite { .. })));
    }

    #[test]
    fn integer_column_is_integral() {
        // max x s.t. 2x <= 7, x integer: 3.
        let mut m = LinearModel::new(Sense::Maximise);
        let x = m.add_column(ColumnKind::Integer, 1.0, 0.0, 100.0);
        m.add_row(f64::NEG_INFINITY, 7.0, &[(x, 2.0)]);
        let out = m.solve(&SolverOptions::default()).unwrap();
        assert!((out.objective.unwrap() - 3.0).abs() < 1e-9);
    }

    #[test]
    fn minimise_is_respected() {
        let mut m = LinearModel::new(Sense::Minimise);
        let x = m.add_column(ColumnKind::Continuous, 1.0, 2.0, 5.0);
        let out = m.solve(&SolverOptions::default()).unwrap();
        assert!((out.primal.unwrap()[x.index()] - 2.0).abs() < 1e-12);
    }

    #[test]
    fn infeasible_is_a_status_not_an_error() {
        let (mut m, c) = lp_max(&[1.0]);
        m.add_row(f64::NEG_INFINITY, -1.0, &[(c[0], 1.0)]);
        let out = m.solve(&SolverOptions::default()).unwrap();
        assert_eq!(out.status, SolveStatus::Infeasible);
        assert_eq!(out.primal, None);
    }

    #[test]
    fn unbounded_is_kept_apart_from_infeasible() {
        let (m, _) = lp_max(&[1.0]);
        let out = m.solve(&SolverOptions::default()).unwrap();
        assert!(
            matches!(out.status, SolveStatus::Unbounded | SolveStatus::UnboundedOrInfeasible),
            "{:?}",
            out.status
        );
        assert_ne!(out.status, SolveStatus::Infeasible);
        assert_eq!(out.objective, None);
    }

    #[test]
    fn empty_model_is_optimal_with_zero_objective() {
        let m = LinearModel::new(Sense::Maximise);
        let out = m.solve(&SolverOptions::default()).unwrap();
        assert_eq!(out.status, SolveStatus::Optimal);
        assert_eq!(out.objective, Some(0.0));
    }

    #[test]
    fn malformed_models_are_errors() {
        let (mut m, c) = lp_max(&[f64::NAN]);
        assert!(matches!(m.solve(&SolverOptions::default()), Err(LpError::NotFinite { .. })));
        m.set_cost(c[0], 1.0);
        m.add_row(0.0, 1.0, &[(ColumnId(7), 1.0)]);
        assert_eq!(
            m.solve(&SolverOptions::default()),
            Err(LpError::UnknownColumn { row: 0, column: 7, columns: 1 })
        );
        let mut m = LinearModel::new(Sense::Maximise);
        m.add_column(ColumnKind::Continuous, 1.0, 2.0, 1.0);
        assert!(matches!(m.solve(&SolverOptions::default()), Err(LpError::CrossedBounds { .. })));
        let mut m = LinearModel::new(Sense::Maximise);
        m.add_column(ColumnKind::Binary, 1.0, 0.0, 2.0);
        assert!(matches!(m.validate(), Err(LpError::CrossedBounds { .. })));
        let mut m = LinearModel::new(Sense::Maximise);
        let x = m.add_column(ColumnKind::Continuous, 1.0, 0.0, 1.0);
        m.add_row(0.0, 1.0, &[(x, f64::INFINITY)]);
        assert!(matches!(m.validate(), Err(LpError::NotFinite { .. })));
        let mut m = LinearModel::new(Sense::Maximise);
        m.add_column(ColumnKind::Continuous, 1.0, f64::INFINITY, f64::INFINITY);
        assert!(matches!(m.validate(), Err(LpError::NotFinite { .. })));
    }

    #[test]
    fn invalid_options_are_errors() {
        assert!(SolverOptions::default().with_mip_rel_gap(-1.0).is_err());
        assert!(SolverOptions::default().with_mip_rel_gap(f64::NAN).is_err());
        assert!(SolverOptions::default().with_time_limit(Duration::ZERO).is_err());
    }

    #[test]
    fn time_limit_returns_status_with_incumbent_or_none() {
        // A MILP large enough not to finish in a millisecond: 40 binary knapsack items.
        let mut m = LinearModel::new(Sense::Maximise);
        let mut terms = Vec::new();
        for i in 0..60 {
            let w = 1000.0 + ((i * 7919) % 613) as f64;
            let c = m.add_column(ColumnKind::Binary, w + ((i * 31) % 17) as f64, 0.0, 1.0);
            terms.push((c, w));
        }
        for k in 0..30 {
            let row: Vec<_> =
                terms.iter().enumerate().map(|(i, &(c, w))| (c, w + ((i * k) % 11) as f64)).collect();
            m.add_row(f64::NEG_INFINITY, 20_000.5 + k as f64, &row);
        }
        let opts = SolverOptions::default()
            .with_time_limit(Duration::from_micros(1))
            .unwrap()
            .with_mip_rel_gap(0.0)
            .unwrap();
        let out = m.solve(&opts).unwrap();
        assert_eq!(out.status, SolveStatus::TimeLimit);
        // Whatever incumbent there is must be feasible for the knapsack rows.
        if let Some(x) = &out.primal {
            let load: f64 = terms.iter().map(|&(c, w)| w * x[c.index()]).sum();
            assert!(load <= 20_000.5 + 1e-6);
        }
    }

    #[test]
    fn errors_are_send_and_sync() {
        fn check<T: Send + Sync + std::error::Error>() {}
        check::<LpError>();
    }
}
