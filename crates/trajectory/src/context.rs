//! The per-model part of trajectory queries: candidate optima, start states, the operator model
//! and the cached state marginals, built once and shared by every query on the model.

use std::borrow::Cow;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};

use evoi_mdp::{Policy, StateDistance, StateId, Trajectory, state_marginals};
use evoi_query::{Belief, OperatorModel, ResponseModel, RewardUncertainMdp, epu};

use crate::{StartStates, StepMarginals, TrajectoryError, TrajectoryQuery};

/// The cache of marginals holds at most this many (state, probability) entries (16 bytes each:
/// 256 MiB); a start state whose marginals would pass it is recomputed for each query instead.
const MARGINAL_CACHE_ENTRIES: usize = 1 << 24;

/// What trajectory queries need from a model, built once and reused by every query on it: each
/// candidate's optimal policy (from [`RewardUncertainMdp::candidate_optima`]), the distance, the
/// start states that leave room for `length` steps, the operator model, and each start state's
/// step marginals once computed.
///
/// **Operator model.** Candidate r scores option u by -E[d(u, u*)], u* drawn from her optimal
/// policy's trajectories from the same start. A noiseless operator answers with the best score
/// (ties, relative to the scores' scale, to the lowest index); a Boltzmann operator answers j
/// with probability proportional to exp(-beta E[d(u_j, u*)]). Every method chooses and scores its
/// queries under this one model.
pub struct TrajectoryContext<'a> {
    model: &'a RewardUncertainMdp,
    distance: &'a (dyn StateDistance + Sync),
    /// The distinct optimal policies (unpacked from the model's candidate optima), and each
    /// candidate's index among them.
    distinct: Vec<Policy>,
    distinct_of: Vec<usize>,
    length: usize,
    operator: OperatorModel,
    /// States with room for `length` steps.
    eligible: Vec<StateId>,
    /// The start states scored, among `eligible`.
    starts: Vec<StateId>,
    /// Per state, its marginals under every distinct optimal policy, once computed (and within
    /// the budget).
    cache: Vec<OnceLock<Vec<StepMarginals>>>,
    /// Entries the cache holds.
    cached: AtomicUsize,
}

impl std::fmt::Debug for TrajectoryContext<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TrajectoryContext")
            .field("length", &self.length)
            .field("operator", &self.operator)
            .field("starts", &self.starts.len())
            .finish_non_exhaustive()
    }
}

impl<'a> TrajectoryContext<'a> {
    /// The context of `model` for trajectories of `length` >= 1 steps, with the paper's noiseless
    /// operator.
    pub fn new(
        model: &'a RewardUncertainMdp,
        distance: &'a (dyn StateDistance + Sync),
        length: usize,
    ) -> Result<Self, TrajectoryError> {
        if length == 0 {
            return Err(TrajectoryError::Zero { what: "trajectory length" });
        }
        let optima = model.candidate_optima()?;
        let distinct = (0..optima.num_distinct()).map(|i| optima.distinct_policy(i)).collect();
        let distinct_of = (0..model.num_candidates()).map(|r| optima.distinct_of(r)).collect();
        let mdp = model.mdp();
        let steps = steps_to_terminal(mdp);
        let eligible: Vec<StateId> = mdp.states().filter(|s| steps[s.index()] >= length).collect();
        let starts = StartStates::default().select(mdp, eligible.clone());
        let cache = (0..mdp.num_states()).map(|_| OnceLock::new()).collect();
        let operator = OperatorModel::noiseless();
        Ok(Self {
            model,
            distance,
            distinct,
            distinct_of,
            length,
            operator,
            eligible,
            starts,
            cache,
            cached: AtomicUsize::new(0),
        })
    }

    /// The same context scoring only the chosen start states (default [`StartStates::Auto`]:
    /// every state up to 10,000 of them, else a seeded sample of 1,000). The cached marginals
    /// are kept.
    pub fn with_start_states(mut self, starts: StartStates) -> Self {
        let eligible = std::mem::take(&mut self.eligible);
        self.starts = starts.select(self.model.mdp(), eligible.clone());
        self.eligible = eligible;
        self
    }

    /// The same context with another operator model (the cached marginals are kept).
    pub fn with_operator(mut self, operator: OperatorModel) -> Self {
        self.operator = operator;
        self
    }

    /// The model.
    pub fn model(&self) -> &'a RewardUncertainMdp {
        self.model
    }

    /// The distance between states.
    pub fn distance(&self) -> &'a (dyn StateDistance + Sync) {
        self.distance
    }

    /// Steps per trajectory.
    pub fn length(&self) -> usize {
        self.length
    }

    /// The operator model the queries are chosen and scored under.
    pub fn operator(&self) -> OperatorModel {
        self.operator
    }

    /// The candidates' optimal policies, one per candidate (each held once per distinct
    /// policy).
    pub fn optimal_policies(&self) -> Vec<&Policy> {
        self.distinct_of.iter().map(|&i| &self.distinct[i]).collect()
    }

    /// The distinct optimal policies, and each candidate's index among them.
    pub(crate) fn distinct_optima(&self) -> (&[Policy], &[usize]) {
        (&self.distinct, &self.distinct_of)
    }

    /// Candidate r's optimal policy (panics for r past the number of candidates, as a slice
    /// index).
    pub fn optimal_policy(&self, r: usize) -> &Policy {
        &self.distinct[self.distinct_of[r]]
    }

    /// The start states scored: among the states with at least `length` steps to every
    /// terminal state, those [`StartStates`] chose, in index order.
    pub fn start_states(&self) -> &[StateId] {
        &self.starts
    }

    /// Per candidate, the distribution of the state at each step from `start`: computed once
    /// per distinct optimal policy, shared by the candidates whose optimum it is.
    pub fn marginals(&self, start: StateId) -> Result<Marginals<'_>, TrajectoryError> {
        let compute = || -> Result<Vec<StepMarginals>, TrajectoryError> {
            self.distinct
                .iter()
                .map(|p| Ok(state_marginals(self.model.mdp(), p, start, self.length)?))
                .collect()
        };
        let shared = |distinct| Marginals { distinct, of: &self.distinct_of };
        let Some(slot) = self.cache.get(start.index()) else {
            return Ok(shared(Cow::Owned(compute()?)));
        };
        if let Some(m) = slot.get() {
            return Ok(shared(Cow::Borrowed(m)));
        }
        let built = compute()?;
        let entries: usize = built.iter().flatten().map(Vec::len).sum();
        let before = self.cached.fetch_add(entries, Ordering::Relaxed);
        if before + entries > MARGINAL_CACHE_ENTRIES {
            self.cached.fetch_sub(entries, Ordering::Relaxed);
            return Ok(shared(Cow::Owned(built)));
        }
        Ok(shared(Cow::Borrowed(slot.get_or_init(|| built))))
    }

    /// E[d(u, u*)] for every distinct optimal policy (rows) and option (columns).
    fn distinct_distances(&self, marginals: &Marginals<'_>, options: &[Trajectory]) -> Vec<Vec<f64>> {
        marginals
            .distinct
            .iter()
            .map(|m| options.iter().map(|u| expected_distance(self.distance, m, u)).collect())
            .collect()
    }

    /// E[d(u, u*)] for every candidate (rows) and option (columns), given the marginals: one
    /// computation per distinct optimal policy.
    pub fn expected_distances(&self, marginals: &Marginals<'_>, options: &[Trajectory]) -> Vec<Vec<f64>> {
        let distinct = self.distinct_distances(marginals, options);
        marginals.of.iter().map(|&i| distinct[i].clone()).collect()
    }

    /// P(answer j | candidate r) under the context's operator model, for a trajectory query whose
    /// start has these marginals.
    pub fn responses(
        &self,
        marginals: &Marginals<'_>,
        options: &[Trajectory],
    ) -> Result<ResponseModel, TrajectoryError> {
        let k = options.len();
        let distinct = self.distinct_distances(marginals, options);
        let mut scores = Vec::with_capacity(marginals.len() * k);
        for &i in marginals.of {
            scores.extend(distinct[i].iter().map(|d| -d));
        }
        Ok(self.operator.responses_from_scores(marginals.len(), k, &scores)?)
    }

    /// The exact response model, EPU and EVOI of a trajectory query under `belief`.
    pub fn score(
        &self,
        belief: &Belief,
        query: &TrajectoryQuery,
    ) -> Result<(ResponseModel, f64, f64), TrajectoryError> {
        let marginals = self.marginals(query.start)?;
        let responses = self.responses(&marginals, &query.trajectories)?;
        let e = epu(self.model, belief, &responses)?;
        Ok((responses, e, e - self.model.best_value(belief)?))
    }
}

/// Every candidate's step marginals from one start state ([`TrajectoryContext::marginals`]),
/// stored once per distinct optimal policy.
#[derive(Debug, Clone)]
pub struct Marginals<'c> {
    distinct: Cow<'c, [StepMarginals]>,
    of: &'c [usize],
}

impl Marginals<'_> {
    /// Candidate r's marginals: the state distribution at each step under its optimal policy.
    pub fn of(&self, r: usize) -> &StepMarginals {
        &self.distinct[self.of[r]]
    }

    /// The number of candidates.
    pub fn len(&self) -> usize {
        self.of.len()
    }

    /// Whether there are no candidates (never, for a context of a model).
    pub fn is_empty(&self) -> bool {
        self.of.is_empty()
    }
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
