//! The sampled-query heuristics of Query Projection, Belief Change and Disagreement, and the
//! search that scores every start state with one of them.

use evoi_mdp::{StateId, Trajectory, sample_trajectory};
use evoi_policy_query::ResponseCriterion;
use evoi_query::{
    Belief, ResponseModel, conditional_entropy, posteriors, weighted_sample_without_replacement,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::context::PathDistances;
use crate::{FinalQuery, TrajectoryContext, TrajectoryError, TrajectoryOptions, TrajectoryQuery};

/// What distinguishes the three heuristic methods.
pub(crate) trait Heuristic: Sync {
    /// Whether smaller heuristic values are better.
    const MINIMISE: bool;
    /// The candidates whose optimal policies make up U(s) for one sample.
    fn draw_candidates(&self, rng: &mut ChaCha8Rng) -> Vec<usize>;
    /// The heuristic of one sampled query.
    fn score(
        &self,
        context: &TrajectoryContext<'_>,
        options: &[Trajectory],
        responses: &ResponseModel,
    ) -> Result<f64, TrajectoryError>;
}

/// h^QP: the expected conditional entropy of the policy query's answer given the trajectory
/// query's (Eq. 8).
pub(crate) struct Projection {
    /// Candidates served best by each policy of the greedy query (non-empty blocks only).
    pub(crate) blocks: Vec<Vec<usize>>,
    /// The policy query's responses.
    pub(crate) target: ResponseModel,
    pub(crate) belief: Belief,
}

impl Heuristic for Projection {
    const MINIMISE: bool = true;
    fn draw_candidates(&self, rng: &mut ChaCha8Rng) -> Vec<usize> {
        let weights = self.belief.probabilities();
        self.blocks
            .iter()
            .map(|block| {
                let w: Vec<f64> = block.iter().map(|&r| weights[r]).collect();
                let pick = weighted_sample_without_replacement(&w, 1, rng);
                block[pick.first().copied().unwrap_or(0)]
            })
            .collect()
    }
    fn score(
        &self,
        _: &TrajectoryContext<'_>,
        _: &[Trajectory],
        responses: &ResponseModel,
    ) -> Result<f64, TrajectoryError> {
        Ok(conditional_entropy(&self.belief, &self.target, responses)?)
    }
}

/// U(s) for Belief Change and Disagreement: the optimal policies of k distinct candidates
/// drawn in proportion to the belief, without replacement.
pub(crate) struct ByBelief {
    pub(crate) k: usize,
    pub(crate) belief: Belief,
}

impl ByBelief {
    fn draw(&self, rng: &mut ChaCha8Rng) -> Vec<usize> {
        weighted_sample_without_replacement(self.belief.probabilities(), self.k, rng)
    }
}

/// Expected Belief Change (Eq. 10): the expected L1 distance between posterior and belief.
pub(crate) struct BeliefChange(pub(crate) ByBelief);

impl Heuristic for BeliefChange {
    const MINIMISE: bool = false;
    fn draw_candidates(&self, rng: &mut ChaCha8Rng) -> Vec<usize> {
        self.0.draw(rng)
    }
    fn score(
        &self,
        _: &TrajectoryContext<'_>,
        _: &[Trajectory],
        responses: &ResponseModel,
    ) -> Result<f64, TrajectoryError> {
        let belief = &self.0.belief;
        let psi = belief.probabilities();
        Ok(posteriors(belief, responses)?
            .into_iter()
            .filter_map(|(p, post)| {
                post.map(|post| {
                    p * post.probabilities().iter().zip(psi).map(|(a, b)| (a - b).abs()).sum::<f64>()
                })
            })
            .sum())
    }
}

/// Query by Disagreement (Eq. 11): the summed pairwise distance of the options.
pub(crate) struct Disagreement(pub(crate) ByBelief);

impl Heuristic for Disagreement {
    const MINIMISE: bool = false;
    fn draw_candidates(&self, rng: &mut ChaCha8Rng) -> Vec<usize> {
        self.0.draw(rng)
    }
    fn score(
        &self,
        context: &TrajectoryContext<'_>,
        options: &[Trajectory],
        _: &ResponseModel,
    ) -> Result<f64, TrajectoryError> {
        let distance = context.distance();
        let mut total = 0.0;
        for i in 0..options.len() {
            for j in i + 1..options.len() {
                total += distance.trajectory_distance(&options[i], &options[j]);
            }
        }
        Ok(total)
    }
}

/// A criterion of the responses (information gain, volume removal, IDRL's information about
/// the return difference) as the heuristic, U(s) drawn as for Belief Change.
pub(crate) struct ByCriterion(pub(crate) ByBelief, pub(crate) ResponseCriterion);

impl Heuristic for ByCriterion {
    const MINIMISE: bool = false;
    fn draw_candidates(&self, rng: &mut ChaCha8Rng) -> Vec<usize> {
        self.0.draw(rng)
    }
    fn score(
        &self,
        _: &TrajectoryContext<'_>,
        _: &[Trajectory],
        responses: &ResponseModel,
    ) -> Result<f64, TrajectoryError> {
        Ok(self.1.value(&self.0.belief, responses)?)
    }
}

/// The random stream of one start state.
pub(crate) fn stream(seed: u64, index: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index);
    rng
}

/// One sampled query of a state: trajectories of the drawn candidates' optimal policies.
fn sample_query(
    context: &TrajectoryContext<'_>,
    candidates: &[usize],
    start: StateId,
    rng: &mut ChaCha8Rng,
) -> Result<Vec<Trajectory>, TrajectoryError> {
    candidates
        .iter()
        .map(|&r| {
            Ok(sample_trajectory(
                context.model().mdp(),
                context.optimal_policy(r),
                start,
                context.length(),
                rng,
            )?)
        })
        .collect()
}

struct StateScore {
    state: StateId,
    mean: f64,
    best: Vec<Trajectory>,
}

fn better(minimise: bool, a: f64, b: f64) -> bool {
    if minimise { a < b } else { a > b }
}

/// Scores every start state in parallel, picks the best (ties to the lowest state), and
/// generates the query there; returns it with the heuristic's mean at that state.
pub(crate) fn choose<H: Heuristic>(
    context: &TrajectoryContext<'_>,
    heuristic: &H,
    options: &TrajectoryOptions,
) -> Result<(TrajectoryQuery, f64), TrajectoryError> {
    let starts = context.start_states();
    if starts.is_empty() {
        return Err(TrajectoryError::NoStartState { length: context.length() });
    }
    let samples = options.samples.get();
    let scores = starts
        .par_iter()
        .map(|&state| -> Result<StateScore, TrajectoryError> {
            let mut rng = stream(options.seed, state.index() as u64);
            let marginals = context.marginals(state)?;
            let mut memo = PathDistances::default();
            let mut total = 0.0;
            let mut best: Option<(f64, Vec<Trajectory>)> = None;
            for _ in 0..samples {
                let candidates = heuristic.draw_candidates(&mut rng);
                let query = sample_query(context, &candidates, state, &mut rng)?;
                let responses = context.responses_memo(&marginals, &query, &mut memo)?;
                let value = heuristic.score(context, &query, &responses)?;
                total += value;
                if best.as_ref().is_none_or(|(b, _)| better(H::MINIMISE, value, *b)) {
                    best = Some((value, query));
                }
            }
            let best = best.map(|(_, q)| q).unwrap_or_default();
            Ok(StateScore { state, mean: total / samples as f64, best })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut chosen = &scores[0];
    for s in &scores[1..] {
        if better(H::MINIMISE, s.mean, chosen.mean) {
            chosen = s;
        }
    }
    let trajectories = match options.final_query {
        FinalQuery::BestSample => chosen.best.clone(),
        FinalQuery::FreshDraw => {
            // A stream no start state uses.
            let mut rng = stream(options.seed, u64::MAX - chosen.state.index() as u64);
            let candidates = heuristic.draw_candidates(&mut rng);
            sample_query(context, &candidates, chosen.state, &mut rng)?
        }
    };
    Ok((TrajectoryQuery { start: chosen.state, trajectories }, chosen.mean))
}
