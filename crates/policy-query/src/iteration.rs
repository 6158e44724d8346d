//! Query iteration (Viappiani and Boutilier): replace each policy of a query by the policy
//! optimal for the posterior of its own answer, until nothing changes. EUS never decreases, and
//! at the fixed point EPU equals EUS. Policies that converge to one are asked once.

use evoi_mdp::Policy;
use evoi_query::{Belief, CandidateSet, OperatorModel, RewardUncertainMdp, posterior};

use crate::{PolicyQuery, PolicyQueryError};

/// Rounds after which iteration stops even if policies still change (numerical cycling).
pub const MAX_ROUNDS: usize = 100;

/// Improves a policy query by query iteration.
pub fn query_iteration(
    model: &RewardUncertainMdp,
    belief: &Belief,
    initial: &PolicyQuery,
) -> Result<PolicyQuery, PolicyQueryError> {
    let mut policies: Vec<Policy> = initial.policies.clone();
    let mut subsets = initial.subsets.clone();
    let mut eus = initial.eus;
    for _ in 0..MAX_ROUNDS {
        let values = model.value_matrix(&policies)?;
        let responses = OperatorModel::noiseless().responses(&values);
        let mut next = policies.clone();
        let mut next_subsets = subsets.clone();
        for (j, policy) in next.iter_mut().enumerate() {
            if let Some(post) = posterior(belief, &responses, j)? {
                *policy = model.optimal_for(&post)?.policy;
                // A noiseless answer's posterior is the prior on the candidates that give it.
                next_subsets[j] =
                    CandidateSet::from_fn(model.num_candidates(), |r| responses.likelihood(r, j) > 0.0);
            }
        }
        let next_values = model.value_matrix(&next)?;
        let next_eus = evoi_query::eus_noiseless(belief, &next_values)?;
        // Stop at the fixed point, or if round-off would make EUS fall.
        if next == policies || next_eus < eus {
            break;
        }
        policies = next;
        subsets = next_subsets;
        eus = next_eus;
    }
    // Two policies may converge to one: it is asked once.
    PolicyQuery::score(model, belief, policies, subsets)?.distinct(model, belief)
}
