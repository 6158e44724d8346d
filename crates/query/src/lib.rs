//! Query math for planning under reward uncertainty: beliefs over n candidate rewards, response
//! models, posteriors (Eq. 4), EUS (Eq. 2), EPU (Eq. 1), EVOI and the conditional entropy used
//! by query projection (Eq. 8). Every query method, policy or trajectory, is scored here.
//!
//! ```
//! use evoi_mdp::{ActionId, MdpBuilder, Policy, Reward, StateId};
//! use evoi_query::{Belief, OperatorModel, RewardUncertainMdp, score_policy_query};
//! // One decision: action 0 or 1, then the episode ends. Candidate 0 likes action 0, 1 likes 1.
//! let mut b = MdpBuilder::new(2, 2);
//! b.transition(StateId::new(0), ActionId::new(0), &[(StateId::new(1), 1.0)])
//!     .transition(StateId::new(0), ActionId::new(1), &[(StateId::new(1), 1.0)])
//!     .terminal(StateId::new(1))
//!     .start(StateId::new(0));
//! let mdp = b.build().unwrap();
//! let rewards = [
//!     Reward::new(&mdp, vec![1.0, 0.0, 0.0, 0.0]).unwrap(),
//!     Reward::new(&mdp, vec![0.0, 1.0, 0.0, 0.0]).unwrap(),
//! ];
//! let model = RewardUncertainMdp::new(mdp, &rewards, Belief::uniform(2).unwrap()).unwrap();
//! let query = [0, 1].map(|a| Policy::new(model.mdp(), vec![ActionId::new(a); 2]).unwrap());
//! let score = score_policy_query(&model, model.prior(), &query, OperatorModel::noiseless()).unwrap();
//! // Without asking the robot gets 0.5; asking tells it which action to take.
//! assert_eq!((score.epu, score.evoi), (1.0, 0.5));
//! ```

mod belief;
mod candidates;
mod criteria;
mod digest;
mod draw;
mod error;
mod joint;
mod metrics;
mod optima;
mod ranking;
mod response;
mod shown;
mod uncertain;

pub use belief::{BELIEF_TOLERANCE, Belief, BeliefSummary};
pub use candidates::CandidateSet;
pub use criteria::{information_about, information_gain, volume_removal};
pub use draw::{derived_seed, splitmix, weighted_sample_without_replacement};
pub use error::QueryError;
pub use evoi_mdp::weighted_index;
pub use joint::{BetaGrid, JointBelief, MAX_BETA_POINTS};
pub use metrics::{
    conditional_entropy, epu, epu_with, eus, eus_noiseless, evoi, posterior, posterior_from, posteriors,
    response_probabilities,
};
pub use optima::CandidateOptima;
pub use ranking::{MAX_RANKED_OPTIONS, Ranking};
pub use response::{OperatorModel, Rationality, ResponseModel, best_option, boltzmann_row};
pub use shown::significant;
pub use uncertain::{Planner, RewardUncertainMdp, ValueMatrix};

use evoi_mdp::Policy;

/// A query size k, checked against the number of candidates: 1 <= k <= n.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct QuerySize(usize);

impl QuerySize {
    /// Checks 1 <= k <= n.
    pub fn new(k: usize, n: usize) -> Result<Self, QueryError> {
        match k {
            0 => Err(QueryError::EmptyQuery),
            k if k > n => Err(QueryError::QueryTooLarge { k, n }),
            k => Ok(Self(k)),
        }
    }

    /// k.
    pub fn get(self) -> usize {
        self.0
    }
}

/// Everything the query math says about one policy query.
#[derive(Debug, Clone, PartialEq)]
pub struct PolicyQueryScore {
    /// V_r^{pi_j}, n by k.
    pub values: ValueMatrix,
    /// P(j | r).
    pub responses: ResponseModel,
    /// Expected utility of selection (Eq. 2).
    pub eus: f64,
    /// Expected posterior utility (Eq. 1).
    pub epu: f64,
    /// EPU - V*(psi).
    pub evoi: f64,
}

/// EPU >= EUS for every response model (each answer's posterior-optimal policy is at least as
/// good as the query's own option for it), but the two are summed in different orders: an EPU
/// that round-off puts below EUS by at most 1e-12 of their magnitude is reported as EUS, so that
/// the order holds in every output. A larger shortfall is reported as computed.
fn at_least(epu: f64, eus: f64) -> f64 {
    if epu < eus && eus - epu <= 1e-12 * eus.abs().max(epu.abs()) { eus } else { epu }
}

/// Scores a policy query under a belief and an operator model.
pub fn score_policy_query(
    model: &RewardUncertainMdp,
    belief: &Belief,
    policies: &[Policy],
    operator: OperatorModel,
) -> Result<PolicyQueryScore, QueryError> {
    let values = model.value_matrix(policies)?;
    let responses = operator.responses(&values);
    let eus = eus(belief, &responses, &values)?;
    let epu = at_least(epu(model, belief, &responses)?, eus);
    let evoi = epu - model.best_value(belief)?;
    Ok(PolicyQueryScore { values, responses, eus, epu, evoi })
}
