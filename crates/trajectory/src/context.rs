//! The per-model part of trajectory queries: candidate optima, start states, the operator model
//! and the cached state marginals, built once and shared by every query on the model.

use std::borrow::Cow;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};

use evoi_mdp::{PolicyRef, StateDistance, StateId, Trajectory, state_marginals};
use evoi_query::{Belief, CandidateOptima, OperatorModel, ResponseModel, RewardUncertainMdp, epu};

use crate::marginals::{Grouped, decision_states, group};
use crate::{Marginals, StartStates, TrajectoryError, TrajectoryQuery};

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
    /// The model's candidate optima: their distinct policies are read in place (packed), and
    /// `distinct_of[r]` is candidate r's index among them.
    optima: &'a CandidateOptima,
    distinct_of: Vec<usize>,
    length: usize,
    operator: OperatorModel,
    /// States with room for `length` steps.
    eligible: Vec<StateId>,
    /// The start states scored, among `eligible`.
    starts: Vec<StateId>,
    /// Per state, its marginals under every distinct optimal policy, grouped, once computed
    /// (and within the budget).
    cache: Vec<OnceLock<Grouped>>,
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
            optima,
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

    /// The candidates' optimal policies, one per candidate, read in place from the model's
    /// candidate optima (each held once per distinct policy, packed).
    pub fn optimal_policies(&self) -> Vec<PolicyRef<'a>> {
        self.distinct_of.iter().map(|&i| self.optima.distinct_view(i)).collect()
    }

    /// The candidate optima, and each candidate's index among their distinct policies.
    pub(crate) fn distinct_optima(&self) -> (&'a CandidateOptima, &[usize]) {
        (self.optima, &self.distinct_of)
    }

    /// Candidate r's optimal policy (panics for r past the number of candidates, as a slice
    /// index).
    pub fn optimal_policy(&self, r: usize) -> PolicyRef<'a> {
        self.optima.distinct_view(self.distinct_of[r])
    }

    /// The start states scored: among the states with at least `length` steps to every
    /// terminal state, those [`StartStates`] chose, in index order.
    pub fn start_states(&self) -> &[StateId] {
        &self.starts
    }

    /// Per candidate, the distribution of the state at each step from `start`: computed once
    /// per distinct optimal policy, and kept once per distinct sequence of marginals (optima
    /// that differ only where `length` steps from `start` do not reach share one), which the
    /// candidates whose optima have it share.
    pub fn marginals(&self, start: StateId) -> Result<Marginals<'_>, TrajectoryError> {
        self.model.mdp().check_state(start, "trajectory start")?;
        let compute = || self.grouped_marginals(start);
        let of = self.distinct_of.as_slice();
        let shared = |grouped| Marginals { grouped, of };
        let Some(slot) = self.cache.get(start.index()) else {
            return Ok(shared(Cow::Owned(compute()?)));
        };
        if let Some(m) = slot.get() {
            return Ok(shared(Cow::Borrowed(m)));
        }
        let built = compute()?;
        // A group index counts as half an entry (8 bytes against 16).
        let entries = built.unique.iter().flatten().map(Vec::len).sum::<usize>() + built.group.len() / 2;
        let before = self.cached.fetch_add(entries, Ordering::Relaxed);
        if before + entries > MARGINAL_CACHE_ENTRIES {
            self.cached.fetch_sub(entries, Ordering::Relaxed);
            return Ok(shared(Cow::Owned(built)));
        }
        Ok(shared(Cow::Borrowed(slot.get_or_init(|| built))))
    }

    /// The marginals from `start` of every distinct optimum, grouped. Optima that take the same
    /// action at every state where one of the first `length` steps can be taken (the states
    /// within `length - 1` steps of `start` under any actions, terminal states aside) have the
    /// same marginals, computed once for them; equal marginals of optima that differ there are
    /// then merged too.
    fn grouped_marginals(&self, start: StateId) -> Result<Grouped, TrajectoryError> {
        use std::hash::Hasher;
        let mdp = self.model.mdp();
        let decisions = decision_states(mdp, start, self.length);
        // `first[g]`: the first optimum of action group g; `by_hash`: the groups of each hash.
        let mut first: Vec<usize> = Vec::new();
        let mut by_hash: std::collections::HashMap<u64, Vec<usize>> = std::collections::HashMap::new();
        let optima = self.optima;
        let mut action_group = Vec::with_capacity(optima.num_distinct());
        for i in 0..optima.num_distinct() {
            let mut h = std::hash::DefaultHasher::new();
            for &s in &decisions {
                h.write_usize(optima.distinct_action(i, s).index());
            }
            let same = by_hash.entry(h.finish()).or_default();
            let alike = |g: usize| {
                decisions.iter().all(|&s| optima.distinct_action(first[g], s) == optima.distinct_action(i, s))
            };
            let g = match same.iter().copied().find(|&g| alike(g)) {
                Some(g) => g,
                None => {
                    first.push(i);
                    same.push(first.len() - 1);
                    first.len() - 1
                }
            };
            action_group.push(g);
        }
        let each = first
            .iter()
            .map(|&i| Ok(state_marginals(mdp, optima.distinct_view(i), start, self.length)?))
            .collect::<Result<Vec<_>, TrajectoryError>>()?;
        let merged = group(each);
        let group = action_group.iter().map(|&g| merged.group[g]).collect();
        Ok(Grouped { unique: merged.unique, group })
    }

    /// E[d(u, u*)] for every distinct sequence of marginals (rows) and option (columns).
    pub(crate) fn distinct_distances(
        &self,
        marginals: &Marginals<'_>,
        options: &[Trajectory],
    ) -> Vec<Vec<f64>> {
        marginals
            .grouped
            .unique
            .iter()
            .map(|m| options.iter().map(|u| expected_distance(self.distance, m, u)).collect())
            .collect()
    }

    /// E[d(u, u*)] for every candidate (rows) and option (columns), given the marginals: one
    /// computation per distinct sequence of marginals.
    pub fn expected_distances(&self, marginals: &Marginals<'_>, options: &[Trajectory]) -> Vec<Vec<f64>> {
        let distinct = self.distinct_distances(marginals, options);
        (0..marginals.len()).map(|r| distinct[marginals.group_of(r)].clone()).collect()
    }

    /// P(answer j | candidate r) under the context's operator model, for a trajectory query whose
    /// start has these marginals.
    pub fn responses(
        &self,
        marginals: &Marginals<'_>,
        options: &[Trajectory],
    ) -> Result<ResponseModel, TrajectoryError> {
        self.responses_memo(marginals, options, &mut PathDistances::default())
    }

    /// [`TrajectoryContext::responses`] with each path's expected distances kept in `memo`, for
    /// the many queries scored at one start state (a memo serves the marginals of one start
    /// only): the same numbers, each path's computed once.
    pub(crate) fn responses_memo(
        &self,
        marginals: &Marginals<'_>,
        options: &[Trajectory],
        memo: &mut PathDistances,
    ) -> Result<ResponseModel, TrajectoryError> {
        let k = options.len();
        // Rows past the memo's budget are computed for this query alone.
        let mut own: Vec<Option<Vec<f64>>> = Vec::with_capacity(k);
        for u in options {
            if memo.rows.contains_key(u) {
                own.push(None);
                continue;
            }
            let row: Vec<f64> =
                marginals.grouped.unique.iter().map(|m| expected_distance(self.distance, m, u)).collect();
            if memo.held + row.len() <= memo.budget {
                memo.held += row.len();
                memo.rows.insert(u.clone(), row);
                own.push(None);
            } else {
                own.push(Some(row));
            }
        }
        let columns: Vec<&[f64]> = options
            .iter()
            .zip(&own)
            .map(|(u, row)| row.as_deref().or_else(|| memo.rows.get(u).map(Vec::as_slice)).unwrap_or(&[]))
            .collect();
        let mut scores = Vec::with_capacity(marginals.len() * k);
        for r in 0..marginals.len() {
            let g = marginals.group_of(r);
            scores.extend(columns.iter().map(|c| -c[g]));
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

/// Paths' expected distances from the distinct marginals of one start state
/// ([`TrajectoryContext::responses_memo`]), within a budget of numbers.
#[derive(Debug)]
pub(crate) struct PathDistances {
    rows: std::collections::HashMap<Trajectory, Vec<f64>>,
    held: usize,
    budget: usize,
}

impl Default for PathDistances {
    fn default() -> Self {
        Self { rows: std::collections::HashMap::new(), held: 0, budget: PATH_MEMO_NUMBERS }
    }
}

/// The most distances a [`PathDistances`] holds (8 bytes each: 64 MiB a thread); past it a
/// path's are computed again for each query that asks it (the same numbers).
const PATH_MEMO_NUMBERS: usize = 1 << 23;

/// sum_t E[d(u_t, u*_t)] from the marginals of u*; a trajectory that ended early stays at its
/// last state, as in [`StateDistance::trajectory_distance`].
pub fn expected_distance(
    distance: &dyn StateDistance,
    marginals: &[Vec<(StateId, f64)>],
    u: &Trajectory,
) -> f64 {
    // u's state at step t + 1 (its last once it ended): the states after each step.
    let steps = u.steps();
    marginals
        .iter()
        .enumerate()
        .map(|(t, m)| {
            let ut = steps.get(t).or(steps.last()).map_or(u.start(), |&(_, s)| s);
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

#[cfg(test)]
mod tests {
    use evoi_mdp::sample_trajectory;
    use evoi_rock::{RewardSetting, RockConfig};
    use rand::SeedableRng;

    use super::{PathDistances, TrajectoryContext};

    /// Many queries scored at one start through one memo, one that keeps everything and one
    /// with no room, get the responses computed directly from each candidate's expected
    /// distances, bit for bit.
    #[test]
    fn a_memo_gives_the_responses_of_a_direct_computation() {
        let inst = RockConfig::paper(6, RewardSetting::OneFive).generate(3).unwrap();
        let context = TrajectoryContext::new(&inst.model, &inst.geometry, 4).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        for &start in context.start_states().iter().step_by(7) {
            let marginals = context.marginals(start).unwrap();
            let mut kept = PathDistances::default();
            let mut full = PathDistances { budget: 0, ..PathDistances::default() };
            for draw in 0..12 {
                let options: Vec<_> = (0..3)
                    .map(|i| {
                        let p = context.optimal_policy((draw + i) % 6);
                        sample_trajectory(inst.model.mdp(), p, start, 4, &mut rng).unwrap()
                    })
                    .collect();
                let scores: Vec<f64> = context
                    .expected_distances(&marginals, &options)
                    .into_iter()
                    .flatten()
                    .map(|d| -d)
                    .collect();
                let direct = context.operator().responses_from_scores(6, 3, &scores).unwrap();
                assert_eq!(context.responses_memo(&marginals, &options, &mut kept).unwrap(), direct);
                assert_eq!(context.responses_memo(&marginals, &options, &mut full).unwrap(), direct);
            }
            assert!(kept.held > 0 && full.held == 0 && full.rows.is_empty());
        }
    }
}
