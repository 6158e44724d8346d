//! Trajectory queries: "starting here, which of these k short plans is most like what you would
//! do?" The robot picks the start state and the plans by projecting its greedy policy query
//! (Eq. 8, h^QP), or by the Expected Belief Change (Eq. 10), Query by Disagreement (Eq. 11) and
//! Random baselines. Every query is scored exactly by the query math crate.
//!
//! **Response model.** Candidate r answers with the option u minimising E[d(u, u*)] over u*
//! drawn from her optimal policy's l-step trajectories from the same start, ties to the lowest
//! index. Because d sums over steps, that expectation needs only the distribution of the state
//! at each step (exact forward propagation, no enumeration and no cap).
//!
//! **Determinism.** Each start state draws from its own ChaCha stream (seed, state), so one
//! thread and many give identical queries.

use evoi_mdp::{
    MdpError, Policy, StateDistance, StateId, StochasticPolicy, Trajectory, sample_trajectory,
    state_marginals,
};
use evoi_policy_query::{GreedyOptions, PolicyQuery, PolicyQueryError, greedy};
use evoi_query::{
    Belief, OperatorModel, QueryError, QuerySize, ResponseModel, RewardUncertainMdp, conditional_entropy,
    epu, posteriors,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// For one policy and start, the distribution of the state at each step.
pub type StepMarginals = Vec<Vec<(StateId, f64)>>;

/// Errors of trajectory-query construction.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TrajectoryError {
    /// No state has `length` steps before every terminal state.
    #[error("no start state has {length} steps to go before a terminal state")]
    NoStartState {
        /// Trajectory length.
        length: usize,
    },
    /// Zero trajectory length or zero samples.
    #[error("{what} must be at least 1")]
    Zero {
        /// Which parameter.
        what: &'static str,
    },
    /// An error of the policy-query construction.
    #[error(transparent)]
    PolicyQuery(#[from] PolicyQueryError),
    /// An error of the query math.
    #[error(transparent)]
    Query(#[from] QueryError),
    /// An error of the MDP core.
    #[error(transparent)]
    Mdp(#[from] MdpError),
}

/// How the asked query is generated at the chosen start state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FinalQuery {
    /// A fresh draw from U(s), as the paper describes.
    FreshDraw,
    /// The best of the state's sampled queries under the method's own heuristic.
    BestSample,
}

/// Settings shared by the trajectory methods; the defaults are the paper's.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryOptions {
    /// Steps per trajectory l (4).
    pub length: usize,
    /// Sampled queries per start state for the heuristic's expectation (20).
    pub samples: usize,
    /// Seed of every random draw.
    pub seed: u64,
    /// How the asked query is generated.
    pub final_query: FinalQuery,
    /// Options of the greedy policy query that projection starts from.
    pub greedy: GreedyOptions,
}

impl Default for TrajectoryOptions {
    fn default() -> Self {
        Self {
            length: 4,
            samples: 20,
            seed: 0,
            final_query: FinalQuery::FreshDraw,
            greedy: GreedyOptions::default(),
        }
    }
}

/// k trajectories from one start state.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TrajectoryQuery {
    /// The shared start state.
    pub start: StateId,
    /// The options, in response order.
    pub trajectories: Vec<Trajectory>,
}

/// A chosen trajectory query with its exact scores.
#[derive(Debug, Clone)]
pub struct TrajectoryResult {
    /// The query.
    pub query: TrajectoryQuery,
    /// P(option j | candidate r).
    pub responses: ResponseModel,
    /// Expected posterior utility (Eq. 1).
    pub epu: f64,
    /// EPU - V*(psi).
    pub evoi: f64,
    /// Wall-clock seconds spent choosing the query (not scoring it).
    pub seconds: f64,
    /// The heuristic's value at the chosen state (none for Random).
    pub heuristic: Option<f64>,
    /// For query projection, the greedy policy query it projected.
    pub policy_query: Option<PolicyQuery>,
}

/// What trajectory queries need from a model: the candidates' optimal policies, the distance,
/// and the start states that leave room for `length` steps.
pub struct TrajectoryContext<'a> {
    model: &'a RewardUncertainMdp,
    distance: &'a (dyn StateDistance + Sync),
    optimal: Vec<Policy>,
    length: usize,
}

impl std::fmt::Debug for TrajectoryContext<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TrajectoryContext").field("length", &self.length).finish_non_exhaustive()
    }
}

impl<'a> TrajectoryContext<'a> {
    /// Solves every candidate's optimal policy.
    pub fn new(
        model: &'a RewardUncertainMdp,
        distance: &'a (dyn StateDistance + Sync),
        length: usize,
    ) -> Result<Self, TrajectoryError> {
        if length == 0 {
            return Err(TrajectoryError::Zero { what: "trajectory length" });
        }
        let n = model.num_candidates();
        let optimal = (0..n)
            .map(|r| Ok(evoi_mdp::solve(model.mdp(), &model.rewards().reward(r))?.policy))
            .collect::<Result<Vec<_>, MdpError>>()?;
        Ok(Self { model, distance, optimal, length })
    }

    /// The candidates' optimal policies.
    pub fn optimal_policies(&self) -> &[Policy] {
        &self.optimal
    }

    /// States with at least `length` steps to every terminal state, in index order.
    pub fn start_states(&self) -> Vec<StateId> {
        let mdp = self.model.mdp();
        let steps = steps_to_terminal(mdp);
        mdp.states().filter(|s| steps[s.index()] >= self.length).collect()
    }

    /// Per candidate, the distribution of the state at each step from `start`.
    pub fn marginals(&self, start: StateId) -> Result<Vec<StepMarginals>, TrajectoryError> {
        self.optimal.iter().map(|p| Ok(state_marginals(self.model.mdp(), p, start, self.length)?)).collect()
    }

    /// E[d(u, u*)] for every candidate (rows) and option (columns), given the marginals.
    pub fn expected_distances(&self, marginals: &[StepMarginals], options: &[Trajectory]) -> Vec<Vec<f64>> {
        marginals
            .iter()
            .map(|m| options.iter().map(|u| expected_distance(self.distance, m, u)).collect())
            .collect()
    }

    /// P(option j | candidate r) for a trajectory query whose start has these marginals.
    pub fn responses(
        &self,
        marginals: &[StepMarginals],
        options: &[Trajectory],
    ) -> Result<ResponseModel, TrajectoryError> {
        let k = options.len();
        let mut likelihood = Vec::with_capacity(marginals.len() * k);
        for row in self.expected_distances(marginals, options) {
            let choice = closest(&row);
            likelihood.extend((0..k).map(|j| if j == choice { 1.0 } else { 0.0 }));
        }
        Ok(ResponseModel::from_likelihoods(marginals.len(), k, likelihood)?)
    }

    /// The exact response model, EPU and EVOI of a trajectory query.
    pub fn score(&self, query: &TrajectoryQuery) -> Result<(ResponseModel, f64, f64), TrajectoryError> {
        let marginals = self.marginals(query.start)?;
        let responses = self.responses(&marginals, &query.trajectories)?;
        let prior = self.model.prior();
        let e = epu(self.model, prior, &responses)?;
        Ok((responses, e, e - self.model.prior_value()?))
    }
}

/// Index of the smallest expected distance, ties (relative 1e-9) to the lowest index.
fn closest(distances: &[f64]) -> usize {
    let min = distances.iter().copied().fold(f64::INFINITY, f64::min);
    let tol = 1e-9 * min.abs().max(1.0);
    distances.iter().position(|&d| d <= min + tol).unwrap_or(0)
}

/// sum_t E[d(u_t, u*_t)] from the marginals of u*; a trajectory that ended early stays at its
/// last state, as in [`StateDistance::trajectory_distance`].
pub fn expected_distance(
    distance: &dyn StateDistance,
    marginals: &[Vec<(StateId, f64)>],
    u: &Trajectory,
) -> f64 {
    let states: Vec<StateId> = u.states().collect();
    marginals
        .iter()
        .enumerate()
        .map(|(t, m)| {
            let ut = states.get(t).or(states.last()).copied().unwrap_or(u.start());
            m.iter().map(|&(s, p)| p * distance.distance(ut, s)).sum::<f64>()
        })
        .sum()
}

/// Fewest steps from each state to a terminal state under any actions and outcomes
/// (`usize::MAX` where none is reachable).
fn steps_to_terminal(mdp: &evoi_mdp::Mdp) -> Vec<usize> {
    let n = mdp.num_states();
    let mut predecessors: Vec<Vec<u32>> = vec![Vec::new(); n];
    for s in mdp.states().filter(|&s| !mdp.is_terminal(s)) {
        for a in mdp.actions() {
            for &next in mdp.successors(s, a).0 {
                predecessors[next as usize].push(s.index() as u32);
            }
        }
    }
    let mut steps = vec![usize::MAX; n];
    let mut queue: std::collections::VecDeque<usize> =
        mdp.states().filter(|&s| mdp.is_terminal(s)).map(|s| s.index()).collect();
    for &t in &queue {
        steps[t] = 0;
    }
    while let Some(s) = queue.pop_front() {
        for &p in &predecessors[s] {
            if steps[p as usize] == usize::MAX {
                steps[p as usize] = steps[s] + 1;
                queue.push_back(p as usize);
            }
        }
    }
    steps
}

/// The random stream of one start state.
fn stream(seed: u64, index: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index);
    rng
}

/// Draws `count` distinct candidates with probability proportional to `weights`, without
/// replacement (fewer if fewer have positive weight).
fn draw_without_replacement(weights: &[f64], count: usize, rng: &mut ChaCha8Rng) -> Vec<usize> {
    let mut w = weights.to_vec();
    let mut out = Vec::with_capacity(count);
    while out.len() < count {
        let total: f64 = w.iter().sum();
        if total <= 0.0 {
            break;
        }
        let mut u = rng.random::<f64>() * total;
        let mut pick = w.iter().rposition(|&x| x > 0.0).unwrap_or(0);
        for (i, &x) in w.iter().enumerate() {
            if x > 0.0 {
                if u < x {
                    pick = i;
                    break;
                }
                u -= x;
            }
        }
        out.push(pick);
        w[pick] = 0.0;
    }
    out
}

/// What distinguishes the three heuristic methods.
trait Heuristic: Sync {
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

struct Projection {
    /// Candidates served best by each policy of the greedy query (non-empty blocks only).
    blocks: Vec<Vec<usize>>,
    weights: Vec<f64>,
    target: ResponseModel,
    prior: Belief,
}

impl Heuristic for Projection {
    const MINIMISE: bool = true;
    fn draw_candidates(&self, rng: &mut ChaCha8Rng) -> Vec<usize> {
        self.blocks
            .iter()
            .map(|block| {
                let w: Vec<f64> = block.iter().map(|&r| self.weights[r]).collect();
                let pick = draw_without_replacement(&w, 1, rng);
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
        Ok(conditional_entropy(&self.prior, &self.target, responses)?)
    }
}

/// U(s) for Belief Change and Disagreement: the optimal policies of k distinct candidates
/// drawn in proportion to the belief, without replacement.
struct ByPrior {
    k: usize,
    prior: Belief,
}

impl ByPrior {
    fn draw(&self, rng: &mut ChaCha8Rng) -> Vec<usize> {
        draw_without_replacement(self.prior.probabilities(), self.k, rng)
    }
}

struct BeliefChange(ByPrior);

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
        let prior = &self.0.prior;
        let psi = prior.probabilities();
        Ok(posteriors(prior, responses)?
            .into_iter()
            .filter_map(|(p, post)| {
                post.map(|post| {
                    p * post.probabilities().iter().zip(psi).map(|(a, b)| (a - b).abs()).sum::<f64>()
                })
            })
            .sum())
    }
}

struct Disagreement(ByPrior);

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
        let mut total = 0.0;
        for i in 0..options.len() {
            for j in i + 1..options.len() {
                total += context.distance.trajectory_distance(&options[i], &options[j]);
            }
        }
        Ok(total)
    }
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
            Ok(sample_trajectory(context.model.mdp(), &context.optimal[r], start, context.length, rng)?)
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
/// generates the query there.
fn choose<H: Heuristic>(
    context: &TrajectoryContext<'_>,
    heuristic: &H,
    options: &TrajectoryOptions,
) -> Result<(TrajectoryQuery, f64), TrajectoryError> {
    if options.samples == 0 {
        return Err(TrajectoryError::Zero { what: "samples per state" });
    }
    let starts = context.start_states();
    if starts.is_empty() {
        return Err(TrajectoryError::NoStartState { length: context.length });
    }
    let scores = starts
        .par_iter()
        .map(|&state| -> Result<StateScore, TrajectoryError> {
            let mut rng = stream(options.seed, state.index() as u64);
            let marginals = context.marginals(state)?;
            let mut total = 0.0;
            let mut best: Option<(f64, Vec<Trajectory>)> = None;
            for _ in 0..options.samples {
                let candidates = heuristic.draw_candidates(&mut rng);
                let query = sample_query(context, &candidates, state, &mut rng)?;
                let responses = context.responses(&marginals, &query)?;
                let value = heuristic.score(context, &query, &responses)?;
                total += value;
                if best.as_ref().is_none_or(|(b, _)| better(H::MINIMISE, value, *b)) {
                    best = Some((value, query));
                }
            }
            let best = best.map(|(_, q)| q).unwrap_or_default();
            Ok(StateScore { state, mean: total / options.samples as f64, best })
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

/// A heuristic method end to end: score every start state, ask at the best, score the query.
fn run_heuristic<H: Heuristic>(
    context: &TrajectoryContext<'_>,
    heuristic: &H,
    options: &TrajectoryOptions,
    policy_query: Option<PolicyQuery>,
    start: std::time::Instant,
) -> Result<TrajectoryResult, TrajectoryError> {
    let (query, h) = choose(context, heuristic, options)?;
    finish(context, query, Some(h), policy_query, start)
}

fn finish(
    context: &TrajectoryContext<'_>,
    query: TrajectoryQuery,
    heuristic: Option<f64>,
    policy_query: Option<PolicyQuery>,
    start: std::time::Instant,
) -> Result<TrajectoryResult, TrajectoryError> {
    let seconds = start.elapsed().as_secs_f64();
    let (responses, epu, evoi) = context.score(&query)?;
    Ok(TrajectoryResult { query, responses, epu, evoi, seconds, heuristic, policy_query })
}

/// Query Projection (Eq. 8, h^QP): project the greedy policy query onto trajectory queries,
/// minimising the expected conditional entropy of the policy query's answer.
pub fn query_projection(
    model: &RewardUncertainMdp,
    distance: &(dyn StateDistance + Sync),
    k: QuerySize,
    options: &TrajectoryOptions,
) -> Result<TrajectoryResult, TrajectoryError> {
    let start = std::time::Instant::now();
    let context = TrajectoryContext::new(model, distance, options.length)?;
    let prior = model.prior().clone();
    let policy_query = greedy(model, &prior, k, &options.greedy)?.query;
    let values = model.value_matrix(&policy_query.policies)?;
    let target = OperatorModel::noiseless().responses(&values);
    let blocks: Vec<Vec<usize>> = (0..policy_query.policies.len())
        .map(|j| (0..model.num_candidates()).filter(|&r| target.likelihood(r, j) > 0.0).collect::<Vec<_>>())
        .filter(|b| !b.is_empty())
        .collect();
    let heuristic = Projection { blocks, weights: prior.probabilities().to_vec(), target, prior };
    run_heuristic(&context, &heuristic, options, Some(policy_query), start)
}

/// Expected Belief Change (Eq. 10): the state whose sampled queries move the belief most.
pub fn belief_change(
    model: &RewardUncertainMdp,
    distance: &(dyn StateDistance + Sync),
    k: QuerySize,
    options: &TrajectoryOptions,
) -> Result<TrajectoryResult, TrajectoryError> {
    let start = std::time::Instant::now();
    let context = TrajectoryContext::new(model, distance, options.length)?;
    let heuristic = BeliefChange(ByPrior { k: k.get(), prior: model.prior().clone() });
    run_heuristic(&context, &heuristic, options, None, start)
}

/// Query by Disagreement (Eq. 11): the state where the candidates' trajectories lie farthest
/// apart.
pub fn disagreement(
    model: &RewardUncertainMdp,
    distance: &(dyn StateDistance + Sync),
    k: QuerySize,
    options: &TrajectoryOptions,
) -> Result<TrajectoryResult, TrajectoryError> {
    let start = std::time::Instant::now();
    let context = TrajectoryContext::new(model, distance, options.length)?;
    let heuristic = Disagreement(ByPrior { k: k.get(), prior: model.prior().clone() });
    run_heuristic(&context, &heuristic, options, None, start)
}

/// Random Query: a uniformly random start state and k trajectories of uniformly random actions.
pub fn random_query(
    model: &RewardUncertainMdp,
    distance: &(dyn StateDistance + Sync),
    k: QuerySize,
    options: &TrajectoryOptions,
) -> Result<TrajectoryResult, TrajectoryError> {
    let start = std::time::Instant::now();
    let context = TrajectoryContext::new(model, distance, options.length)?;
    let starts = context.start_states();
    if starts.is_empty() {
        return Err(TrajectoryError::NoStartState { length: options.length });
    }
    let mut rng = stream(options.seed, 0);
    let state = starts[rng.random_range(0..starts.len())];
    let uniform = StochasticPolicy::uniform(model.mdp());
    let trajectories = (0..k.get())
        .map(|_| sample_trajectory(model.mdp(), &uniform, state, options.length, &mut rng))
        .collect::<Result<Vec<_>, _>>()?;
    finish(&context, TrajectoryQuery { start: state, trajectories }, None, None, start)
}
