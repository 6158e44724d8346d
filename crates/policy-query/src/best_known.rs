//! The best-known query where the exact optimum is out of reach: greedy, then query iteration,
//! with an upper bound on the optimal query's EPU and the gap to it.

use evoi_query::{Belief, Planner, QuerySize, RewardUncertainMdp};

use crate::bounds::{step_bounds, submodular_bound};
use crate::greedy::best_values;
use crate::{GreedyOptions, GreedyQuery, PolicyQuery, PolicyQueryError, greedy, query_iteration};

/// A best-known query, the greedy query it started from, and the certificate.
#[derive(Debug, Clone)]
pub struct BestKnownQuery {
    /// The query (distinct policies) with `epu_upper_bound` set.
    pub query: PolicyQuery,
    /// The greedy query that query iteration started from.
    pub greedy: GreedyQuery,
}

impl BestKnownQuery {
    /// The upper bound on every k-query's EPU.
    pub fn upper_bound(&self) -> f64 {
        self.query.epu_upper_bound.unwrap_or(f64::INFINITY)
    }
}

/// Greedy (with `options`), then query iteration: each candidate goes to its best policy in the
/// query, each block is re-solved for its mean reward, until the blocks stop changing (EUS never
/// drops). The bound on the optimal EPU is the least of the perfect-information value
/// sum_r psi_r V*_r and EUS(S) + k U(S) over the greedy prefixes S and the final query, where
/// U(S) bounds the best gain of one more policy (the LP relaxation of the step MILP).
pub fn best_known(
    model: &RewardUncertainMdp,
    belief: &Belief,
    k: QuerySize,
    options: &GreedyOptions,
) -> Result<BestKnownQuery, PolicyQueryError> {
    let g = greedy(model, belief, k, options)?;
    // Query iteration asks a policy that two options converge to once.
    let mut query = query_iteration(model, belief, &g.query)?;
    let n = model.num_candidates();
    let columns = query.policies.iter().map(|p| model.values(p)).collect::<Result<Vec<_>, _>>()?;
    let optima = model.candidate_optima()?;
    let (bounds, _) =
        step_bounds(belief.probabilities(), optima, &best_values(&columns, n), &mut Planner::new(model))?;
    let greedy_bound = g.query.epu_upper_bound.unwrap_or(f64::INFINITY);
    let bound = greedy_bound.min(submodular_bound(query.eus, k.get(), bounds.best()));
    query.epu_upper_bound = Some(bound.max(query.epu));
    Ok(BestKnownQuery { query, greedy: g })
}
