//! Policy queries for reward-uncertain MDPs: the paper's greedy construction (Eq. 6-7) with two
//! exact backends, the exact optimal query (Theorem 2 and a partition dynamic program), query
//! iteration, and the Sampling baseline. Every method returns a [`PolicyQuery`] scored by the
//! query math crate.

mod error;
mod greedy;
mod iteration;
mod optimal;
mod sampling;
mod subsets;

pub use error::PolicyQueryError;
pub use greedy::{
    AUTO_ENUMERATION_MAX_CANDIDATES, BigM, GAIN_TOLERANCE, GreedyBackend, GreedyOptions, GreedyQuery,
    GreedyStep, greedy, greedy_bound, greedy_with_table,
};
pub use iteration::{MAX_ROUNDS, query_iteration};
pub use optimal::{MAX_OPTIMAL_CANDIDATES, OptimalQuery, best_partition, optimal, optimal_from_table};
pub use sampling::{MAX_EXHAUSTIVE_SETS, sampling};
pub use subsets::{
    MAX_ENUMERATED_CANDIDATES, MAX_MASK_CANDIDATES, Subset, SubsetTable, members, subset_policy,
};

use evoi_lp::SolveStatus;
use evoi_mdp::Policy;
use evoi_query::{Belief, OperatorModel, RewardUncertainMdp, score_policy_query};

/// A policy query with its scores under the noiseless operator.
#[derive(Debug, Clone)]
pub struct PolicyQuery {
    /// The policies, in response order.
    pub policies: Vec<Policy>,
    /// For each policy, the subset of candidates whose mean reward it is optimal for.
    pub subsets: Vec<Subset>,
    /// Expected utility of selection (Eq. 2).
    pub eus: f64,
    /// Expected posterior utility (Eq. 1).
    pub epu: f64,
    /// EPU - V*(psi).
    pub evoi: f64,
    /// Wall-clock seconds spent choosing the query (not scoring it).
    pub seconds: f64,
    /// Solver statuses met on the way (MILP steps).
    pub statuses: Vec<SolveStatus>,
    /// For greedy queries, eta = 1 - ((k - 1)/k)^k: EUS >= eta * optimal EUS.
    pub bound: Option<f64>,
}

impl PolicyQuery {
    /// Scores policies chosen in `seconds`.
    pub fn score(
        model: &RewardUncertainMdp,
        belief: &Belief,
        policies: Vec<Policy>,
        subsets: Vec<Subset>,
        seconds: f64,
    ) -> Result<Self, PolicyQueryError> {
        let score = score_policy_query(model, belief, &policies, OperatorModel::noiseless())?;
        Ok(Self {
            policies,
            subsets,
            eus: score.eus,
            epu: score.epu,
            evoi: score.evoi,
            seconds,
            statuses: Vec::new(),
            bound: None,
        })
    }
}
