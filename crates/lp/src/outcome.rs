//! How a solve ended: a status (never an error) with whatever solution the solver found.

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
    /// Column values, indexed by [`crate::ColumnId::index`], when HiGHS has a feasible point.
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
    /// The primal solution if the status is [`SolveStatus::Optimal`].
    pub fn optimal(&self) -> Option<&[f64]> {
        match self.status {
            SolveStatus::Optimal => self.primal.as_deref(),
            _ => None,
        }
    }
}
