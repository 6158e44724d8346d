//! The crate's one error type.

/// What can be wrong with a belief, a query or a response model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum QueryError {
    /// A belief over no candidates.
    #[error("a belief needs at least one candidate")]
    EmptyBelief,
    /// A probability or weight that is NaN, infinite or negative.
    #[error("{context}: {value:?} is not a finite non-negative number")]
    BadProbability {
        /// Where it was found.
        context: String,
        /// The value.
        value: f64,
    },
    /// Probabilities that do not sum to 1 within 1e-9.
    #[error("{context}: probabilities sum to {sum:?}, expected 1 (tolerance 1e-9)")]
    NotNormalised {
        /// Which distribution.
        context: String,
        /// Their sum.
        sum: f64,
    },
    /// Weights that are all zero cannot be normalised.
    #[error("belief weights are all zero")]
    ZeroBelief,
    /// A query with no responses.
    #[error("a query needs at least one response (k = 0)")]
    EmptyQuery,
    /// A query with more responses than allowed.
    #[error("a query of k = {k} responses over n = {n} candidates: expected 1 <= k <= n")]
    QueryTooLarge {
        /// Responses asked for.
        k: usize,
        /// Candidates.
        n: usize,
    },
    /// Dimensions that do not agree.
    #[error("{what}: got {got}, expected {expected}")]
    Dimension {
        /// What was measured.
        what: &'static str,
        /// What was given.
        got: usize,
        /// What was expected.
        expected: usize,
    },
    /// A rationality parameter outside [0, inf) or a negative threshold.
    #[error("{what} = {value:?}: expected a finite number >= 0")]
    BadParameter {
        /// Which parameter.
        what: &'static str,
        /// The value.
        value: f64,
    },
    /// A number that must be finite (of any sign) is NaN or infinite.
    #[error("{what} = {value:?}: expected a finite number")]
    NotFinite {
        /// Which number.
        what: &'static str,
        /// The value.
        value: f64,
    },
    /// A precomputed table used with another belief than the one it was built for.
    #[error("{what} was built for another belief (candidate {candidate}: {built} there, {given} here)")]
    BeliefMismatch {
        /// What was precomputed.
        what: &'static str,
        /// The first candidate whose probability differs.
        candidate: usize,
        /// Its probability in the table's belief.
        built: f64,
        /// Its probability in the belief given.
        given: f64,
    },
    /// A candidate index outside 0..n.
    #[error("candidate {index} does not exist: there are {n} candidates (0-based)")]
    CandidateIndex {
        /// The index given.
        index: usize,
        /// Candidates.
        n: usize,
    },
    /// An answer that is not an order of the question's options.
    #[error("a ranking orders each of the {k} options once, best first (got {} entries)", given.len())]
    NotARanking {
        /// Options of the question.
        k: usize,
        /// The order given.
        given: Vec<usize>,
    },
    /// A ranking of more options than rankings are scored for.
    #[error("rankings of at most {max} options are scored exactly; this question has {k}")]
    TooManyToRank {
        /// Options of the question.
        k: usize,
        /// The most a ranking may order.
        max: usize,
    },
    /// A grid of beta values of no points or of too many.
    #[error("a grid of beta values needs 1 to {max} points; got {got}")]
    GridPoints {
        /// Points given.
        got: usize,
        /// The most allowed.
        max: usize,
    },
    /// An error of the underlying MDP.
    #[error(transparent)]
    Mdp(#[from] evoi_mdp::MdpError),
}
