//! Policy queries for reward-uncertain MDPs: the paper's greedy construction (Eq. 6-7) with
//! exact backends (subset enumeration, the MILP) and a scalable one (local ascent with certified
//! bounds), the exact optimal query (Theorem 2 and a partition dynamic program), the best-known
//! query with its gap where the optimum is out of reach, query iteration, and the Sampling
//! baselines. Every method returns a [`PolicyQuery`] scored by the query math crate.
//!
//! Subsets of candidates are [`CandidateSet`]s at every size.
//!
//! ```
//! use evoi_mdp::{ActionId, MdpBuilder, Reward, StateId};
//! use evoi_policy_query::{GreedyOptions, greedy, optimal};
//! use evoi_query::{Belief, QuerySize, RewardUncertainMdp};
//! // One decision among three actions; candidate r rewards action r.
//! let mut b = MdpBuilder::new(2, 3);
//! for a in 0..3 {
//!     b.transition(StateId::new(0), ActionId::new(a), &[(StateId::new(1), 1.0)]);
//! }
//! b.terminal(StateId::new(1)).start(StateId::new(0));
//! let mdp = b.build().unwrap();
//! let rewards: Vec<Reward> = (0..3)
//!     .map(|r| { let mut v = vec![0.0; 6]; v[r] = 1.0; Reward::new(&mdp, v).unwrap() })
//!     .collect();
//! let model = RewardUncertainMdp::new(mdp, &rewards, Belief::new(vec![0.5, 0.3, 0.2]).unwrap()).unwrap();
//! let k = QuerySize::new(2, 3).unwrap();
//! let g = greedy(&model, model.prior(), k, &GreedyOptions::default()).unwrap();
//! let o = optimal(&model, model.prior(), k).unwrap();
//! // Greedy asks "action 0, or action 1?", as good as the optimal query here: EUS 0.5 + 0.3.
//! let asked: Vec<usize> = g.query.policies.iter().map(|p| p.action(StateId::new(0)).index()).collect();
//! assert_eq!(asked, [0, 1]);
//! assert!((o.query.eus - 0.8).abs() < 1e-12 && (g.query.eus - 0.8).abs() < 1e-12);
//! // The optimal query's subsets (candidate indices) split the candidates among its plans.
//! let mut split: Vec<usize> = o.query.subsets.iter().flat_map(|z| z.to_vec()).collect();
//! split.sort();
//! assert_eq!(split, [0, 1, 2]);
//! ```

mod ascent;
mod best_known;
mod bounds;
mod criteria;
mod dual;
mod error;
mod greedy;
mod iteration;
mod milp;
mod noisy;
mod optimal;
mod sampling;
mod subsets;
mod tolerance;

pub use ascent::{Flips, local_ascent};
pub use best_known::{BestKnownQuery, best_known};
pub use bounds::{StepBounds, relative_gap, submodular_bound};
pub use criteria::{Criterion, CriterionQuery, MAX_CRITERION_POOL, ResponseCriterion, criterion_query};
pub use dual::table_dual_bound;
pub use error::PolicyQueryError;
pub use evoi_query::CandidateSet;
pub use greedy::{
    BackendChoice, BigM, DEFAULT_EXACT_BUDGET, EXACT_BOUND_WORK, ExactBudget, GAIN_TOLERANCE, GreedyBackend,
    GreedyOptions, GreedyQuery, GreedyStep, MAX_ASCENT_STARTS, MAX_EXACT_BUDGET, SECONDS_PER_PARTITION_STEP,
    SECONDS_PER_UNIT, UniformBigM, exact_bound_runs, exact_bound_work, greedy, greedy_bound,
    greedy_with_table,
};
pub use iteration::{MAX_ROUNDS, query_iteration};
pub use milp::relaxed_step_bound;
pub use noisy::{Ascended, MAX_NOISY_PASSES, NoisyQuery, Start, ascend_options, built_for_operator};
pub use optimal::{MAX_OPTIMAL_CANDIDATES, OptimalQuery, best_partition, optimal, optimal_from_table};
pub use sampling::{MAX_EXHAUSTIVE_SETS, MAX_SAMPLING_SAMPLES, check_samples, sampling, sampling_pool};
pub use subsets::{
    MAX_ENUMERATED_CANDIDATES, MAX_ENUMERATION_WORK, SubsetTable, enumeration_work, max_enumerated,
    subset_policy,
};

use evoi_lp::SolveStatus;
use evoi_mdp::Policy;
use evoi_query::{Belief, OperatorModel, RewardUncertainMdp, score_policy_query};

/// A policy query with its scores under the noiseless operator.
///
/// A query may hold fewer than the k policies asked for: greedy stops when no further policy
/// serves any candidate better, and the optimal query uses fewer blocks when more do not raise
/// EUS. Its policies are then all distinct in value.
#[derive(Debug, Clone)]
pub struct PolicyQuery {
    /// The policies, in response order.
    pub policies: Vec<Policy>,
    /// For each policy, the subset of candidates whose mean reward it is optimal for.
    pub subsets: Vec<CandidateSet>,
    /// Expected utility of selection (Eq. 2).
    pub eus: f64,
    /// Expected posterior utility (Eq. 1).
    pub epu: f64,
    /// EPU - V*(psi).
    pub evoi: f64,
    /// Solver statuses met on the way (MILP steps).
    pub statuses: Vec<SolveStatus>,
    /// For greedy queries whose every step is exact, eta = 1 - ((k - 1)/k)^k: EUS >= eta *
    /// optimal EUS.
    pub bound: Option<f64>,
    /// An upper bound on the EPU of every query of at most k policies (for greedy and
    /// best-known queries; for the optimal query it is its own EPU).
    pub epu_upper_bound: Option<f64>,
}

impl PolicyQuery {
    /// Scores chosen policies under the noiseless operator.
    pub fn score(
        model: &RewardUncertainMdp,
        belief: &Belief,
        policies: Vec<Policy>,
        subsets: Vec<CandidateSet>,
    ) -> Result<Self, PolicyQueryError> {
        let score = score_policy_query(model, belief, &policies, OperatorModel::noiseless())?;
        Ok(Self {
            policies,
            subsets,
            eus: score.eus,
            epu: score.epu,
            evoi: score.evoi,
            statuses: Vec::new(),
            bound: None,
            epu_upper_bound: None,
        })
    }

    /// The query with each policy asked once: a repeated policy keeps its first position, with
    /// the union of its copies' subsets, and the query is rescored (under the noiseless
    /// operator, a repeat takes no answer, so EUS and EPU do not move; a noisy operator's
    /// answers would split between the copies). Its bounds still hold. Unchanged when no policy
    /// repeats; every method's query passes through here before it is asked.
    pub fn distinct(self, model: &RewardUncertainMdp, belief: &Belief) -> Result<Self, PolicyQueryError> {
        let mut keep: Vec<usize> = Vec::with_capacity(self.policies.len());
        let mut first_of: Vec<usize> = Vec::with_capacity(self.policies.len());
        for j in 0..self.policies.len() {
            match keep.iter().position(|&i| self.policies[i] == self.policies[j]) {
                Some(at) => first_of.push(at),
                None => {
                    first_of.push(keep.len());
                    keep.push(j);
                }
            }
        }
        if keep.len() == self.policies.len() {
            return Ok(self);
        }
        let policies: Vec<Policy> = keep.iter().map(|&j| self.policies[j].clone()).collect();
        let subsets = if self.subsets.len() == self.policies.len() {
            let mut merged: Vec<CandidateSet> = keep.iter().map(|&j| self.subsets[j].clone()).collect();
            for (j, &at) in first_of.iter().enumerate() {
                self.subsets[j].members().for_each(|r| merged[at].insert(r));
            }
            merged
        } else {
            self.subsets
        };
        let scored = Self::score(model, belief, policies, subsets)?;
        Ok(Self {
            statuses: self.statuses,
            bound: self.bound,
            epu_upper_bound: self.epu_upper_bound,
            ..scored
        })
    }

    /// (upper bound - EPU) / upper bound, when the query has a bound: how far its EPU may lie
    /// below the optimal query's.
    pub fn relative_gap(&self) -> Option<f64> {
        self.epu_upper_bound.map(|b| relative_gap(b, self.epu))
    }
}
