//! The crate's one error type.

use evoi_lp::SolveStatus;

/// What can go wrong while constructing a policy query.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PolicyQueryError {
    /// Too many candidates for a method that enumerates subsets of them.
    #[error(
        "{method} enumerates the 2^n subsets of candidates: n = {n} is above its limit of {max}; use {instead}"
    )]
    TooManyCandidates {
        /// Which method.
        method: &'static str,
        /// Candidates.
        n: usize,
        /// The limit.
        max: usize,
        /// The method that serves this n instead.
        instead: &'static str,
    },
    /// The MILP of a greedy step ended without an optimal solution.
    #[error("greedy step {step}: the MILP ended with status {status}")]
    Milp {
        /// Step index (0-based).
        step: usize,
        /// HiGHS's status.
        status: SolveStatus,
    },
    /// A uniform big-M that is not a finite positive number.
    #[error("big-M = {0:?}: expected a finite number > 0")]
    BadBigM(f64),
    /// A budget for `auto`'s exact route that is not a number of seconds in [0,
    /// [`crate::MAX_EXACT_BUDGET`]].
    #[error("budget = {0:?}: expected a number of seconds in [0, {max:e}]", max = crate::MAX_EXACT_BUDGET)]
    BadBudget(f64),
    /// A greedy backend's name that is none of them.
    #[error("unknown greedy backend {name:?}: expected auto, enumeration, ascent or milp")]
    UnknownBackend {
        /// The name given.
        name: String,
    },
    /// Something this build leaves out: HiGHS is built only with a cargo feature.
    #[error(
        "{what} needs HiGHS, which this build of evoi leaves out: build it with the cargo feature `{feature}` (the command line has it; for Python, `pip install ./python` with MATURIN_PEP517_ARGS=\"--features {feature}\")"
    )]
    FeatureOff {
        /// What was asked for.
        what: &'static str,
        /// The cargo feature that builds it.
        feature: &'static str,
    },
    /// A criterion that is not a function of the answers' probabilities (max-regret, Thompson
    /// sampling) asked to score responses.
    #[error("{criterion} is not a function of the answers' probabilities, so it cannot score this query")]
    NotOfResponses {
        /// The criterion's name.
        criterion: &'static str,
    },
    /// A sample count of zero.
    #[error("sampling needs at least one sample")]
    NoSamples,
    /// More samples than [`crate::MAX_SAMPLING_SAMPLES`].
    #[error("sampling with {samples} samples: at most {max} (each sample is a query to solve and score)")]
    TooManySamples {
        /// The samples asked for.
        samples: usize,
        /// The limit.
        max: usize,
    },
    /// An error of the query math.
    #[error(transparent)]
    Query(#[from] evoi_query::QueryError),
    /// An error of the MDP core.
    #[error(transparent)]
    Mdp(#[from] evoi_mdp::MdpError),
    /// An error of the LP layer.
    #[error(transparent)]
    Lp(#[from] evoi_lp::LpError),
}
