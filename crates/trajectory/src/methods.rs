//! The trajectory methods: Query Projection (Eq. 8), Expected Belief Change (Eq. 10), Query by
//! Disagreement (Eq. 11), Random, and three criteria of the responses (information gain,
//! volume removal, IDRL), each for a belief on a shared [`TrajectoryContext`].

use evoi_mdp::{StochasticPolicy, sample_trajectory};
use evoi_policy_query::{Criterion, GreedyQuery, ResponseCriterion, greedy};
use evoi_query::{Belief, OperatorModel, QuerySize};
use rand::RngExt;

use crate::heuristics::{
    BeliefChange, ByBelief, ByCriterion, Disagreement, Heuristic, Projection, choose, stream,
};
use crate::{TrajectoryContext, TrajectoryError, TrajectoryOptions, TrajectoryQuery, TrajectoryResult};

/// The query's size and belief, and a start state to ask at: checked before any work, so that a
/// length no start state has fails at once (not after the policy query at 100,000 candidates).
fn check(context: &TrajectoryContext<'_>, belief: &Belief, k: QuerySize) -> Result<(), TrajectoryError> {
    context.model().check_query(belief, k)?;
    if context.start_states().is_empty() {
        return Err(TrajectoryError::NoStartState { length: context.length() });
    }
    Ok(())
}

/// A heuristic method end to end: score every start state, ask at the best, score the query.
fn run_heuristic<H: Heuristic>(
    context: &TrajectoryContext<'_>,
    belief: &Belief,
    heuristic: &H,
    options: &TrajectoryOptions,
    projected: Option<GreedyQuery>,
) -> Result<TrajectoryResult, TrajectoryError> {
    let (query, h) = choose(context, heuristic, options)?;
    finish(context, belief, query, Some(h), projected)
}

fn finish(
    context: &TrajectoryContext<'_>,
    belief: &Belief,
    query: TrajectoryQuery,
    heuristic: Option<f64>,
    projected: Option<GreedyQuery>,
) -> Result<TrajectoryResult, TrajectoryError> {
    let (responses, epu, evoi) = context.score(belief, &query)?;
    let (policy_query, backend) = match projected {
        Some(g) => (Some(g.query), Some(g.choice)),
        None => (None, None),
    };
    Ok(TrajectoryResult { query, responses, epu, evoi, heuristic, policy_query, backend })
}

/// Query Projection (Eq. 8, h^QP): project the greedy policy query for `belief` onto trajectory
/// queries, minimising the expected conditional entropy of the policy query's answer. The policy
/// query's answer is the noiseless operator's (the target of the projection); the trajectory
/// answers follow the context's operator model.
pub fn query_projection(
    context: &TrajectoryContext<'_>,
    belief: &Belief,
    k: QuerySize,
    options: &TrajectoryOptions,
) -> Result<TrajectoryResult, TrajectoryError> {
    check(context, belief, k)?;
    let model = context.model();
    let projected = greedy(model, belief, k, &options.greedy)?;
    let policy_query = &projected.query;
    let values = model.value_matrix(&policy_query.policies)?;
    let target = OperatorModel::noiseless().responses(&values);
    let blocks: Vec<Vec<usize>> = (0..policy_query.policies.len())
        .map(|j| {
            // Candidates the belief rules out cannot be drawn.
            (0..model.num_candidates())
                .filter(|&r| target.likelihood(r, j) > 0.0 && belief.probabilities()[r] > 0.0)
                .collect::<Vec<_>>()
        })
        .filter(|b| !b.is_empty())
        .collect();
    let heuristic = Projection { blocks, target, belief: belief.clone() };
    run_heuristic(context, belief, &heuristic, options, Some(projected))
}

/// Expected Belief Change (Eq. 10): the state whose sampled queries move the belief most, the
/// answers following the context's operator model.
pub fn belief_change(
    context: &TrajectoryContext<'_>,
    belief: &Belief,
    k: QuerySize,
    options: &TrajectoryOptions,
) -> Result<TrajectoryResult, TrajectoryError> {
    check(context, belief, k)?;
    let heuristic = BeliefChange(ByBelief { k: k.get(), belief: belief.clone() });
    run_heuristic(context, belief, &heuristic, options, None)
}

/// A criterion of the responses for trajectory queries (information gain, volume removal,
/// IDRL's return difference; the others are refused): the Belief Change protocol (k candidates
/// drawn from the belief per sample, each start state scored by its samples' mean) with the
/// criterion as the heuristic.
pub fn criterion_paths(
    context: &TrajectoryContext<'_>,
    belief: &Belief,
    k: QuerySize,
    options: &TrajectoryOptions,
    criterion: Criterion,
) -> Result<TrajectoryResult, TrajectoryError> {
    check(context, belief, k)?;
    let scorer = ResponseCriterion::new(criterion, context.model(), belief)?
        .ok_or(evoi_policy_query::PolicyQueryError::NotOfResponses { criterion: criterion.name() })?;
    let heuristic = ByCriterion(ByBelief { k: k.get(), belief: belief.clone() }, scorer);
    run_heuristic(context, belief, &heuristic, options, None)
}

/// Query by Disagreement (Eq. 11): the state where the candidates' trajectories lie farthest
/// apart. The choice depends only on the distances, not on the operator model.
pub fn disagreement(
    context: &TrajectoryContext<'_>,
    belief: &Belief,
    k: QuerySize,
    options: &TrajectoryOptions,
) -> Result<TrajectoryResult, TrajectoryError> {
    check(context, belief, k)?;
    let heuristic = Disagreement(ByBelief { k: k.get(), belief: belief.clone() });
    run_heuristic(context, belief, &heuristic, options, None)
}

/// Random Query: a uniformly random start state and k trajectories of uniformly random actions
/// (the choice ignores the belief and the operator model; the score uses both).
pub fn random_query(
    context: &TrajectoryContext<'_>,
    belief: &Belief,
    k: QuerySize,
    options: &TrajectoryOptions,
) -> Result<TrajectoryResult, TrajectoryError> {
    check(context, belief, k)?;
    let starts = context.start_states();
    let mdp = context.model().mdp();
    let mut rng = stream(options.seed, 0);
    let state = starts[rng.random_range(0..starts.len())];
    let uniform = StochasticPolicy::uniform(mdp);
    let trajectories = (0..k.get())
        .map(|_| sample_trajectory(mdp, &uniform, state, context.length(), &mut rng))
        .collect::<Result<Vec<_>, _>>()?;
    finish(context, belief, TrajectoryQuery { start: state, trajectories }, None, None)
}
