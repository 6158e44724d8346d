//! The validated tabular model: states, actions, sparse transitions, start, terminals, criterion.

use crate::{ActionId, MdpError, StateId};

/// Tolerance on probabilities summing to one.
pub const PROBABILITY_TOLERANCE: f64 = 1e-9;

/// How rewards accumulate over time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Criterion {
    /// Undiscounted sum until a terminal state is reached; every policy must reach one with
    /// probability 1 (checked when the model is built).
    Episodic,
    /// Discounted sum with factor `gamma` in (0, 1]; `gamma = 1` is [`Criterion::Episodic`].
    Discounted(f64),
    /// Undiscounted sum over the first `H` decisions (or until a terminal state).
    ///
    /// The built model is the time-unrolled MDP: state `(t, s)` of layer `t` in `0..=H` has index
    /// `t * S + s`, layer `H` is terminal, and optimal policies are stationary on it (hence
    /// non-stationary on the original states). [`Mdp::layer_of`] maps back.
    FiniteHorizon(usize),
}

/// How a finite-horizon model was unrolled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HorizonLayout {
    /// States of the original model.
    pub base_states: usize,
    /// Number of decisions H.
    pub steps: usize,
}

/// Collects the parts of a model; [`MdpBuilder::build`] validates them all at once.
#[derive(Debug, Clone)]
pub struct MdpBuilder {
    num_states: usize,
    num_actions: usize,
    /// Per state-action pair, the (start, len) of its row in `entries`.
    rows: Vec<Option<(usize, usize)>>,
    entries: Vec<(usize, f64)>,
    terminal: Vec<usize>,
    start: Option<Vec<(usize, f64)>>,
    criterion: Criterion,
    /// Indices given out of range before rows could be stored.
    deferred: Option<MdpError>,
}

impl MdpBuilder {
    /// A model with `num_states` states and `num_actions` actions available in every
    /// non-terminal state; episodic unless [`MdpBuilder::criterion`] says otherwise.
    pub fn new(num_states: usize, num_actions: usize) -> Self {
        Self {
            num_states,
            num_actions,
            rows: vec![None; num_states.saturating_mul(num_actions)],
            entries: Vec::new(),
            terminal: Vec::new(),
            start: None,
            criterion: Criterion::Episodic,
            deferred: None,
        }
    }

    /// Sets T(state, action, .) to the given successors and probabilities (replacing an earlier
    /// row). Successors that repeat are merged; zero-probability ones are dropped.
    pub fn transition(
        &mut self,
        state: StateId,
        action: ActionId,
        successors: &[(StateId, f64)],
    ) -> &mut Self {
        if self.deferred.is_some() {
            return self;
        }
        if let Err(e) = self.check_pair(state, action, "transition") {
            self.deferred = Some(e);
            return self;
        }
        let start = self.entries.len();
        self.entries.extend(successors.iter().map(|&(s, p)| (s.index(), p)));
        self.rows[state.index() * self.num_actions + action.index()] = Some((start, successors.len()));
        self
    }

    /// Marks a state terminal: it has no actions and ends the episode.
    pub fn terminal(&mut self, state: StateId) -> &mut Self {
        self.terminal.push(state.index());
        self
    }

    /// Starts every episode in `state`.
    pub fn start(&mut self, state: StateId) -> &mut Self {
        self.start = Some(vec![(state.index(), 1.0)]);
        self
    }

    /// Starts episodes according to a distribution over states.
    pub fn start_distribution(&mut self, distribution: &[(StateId, f64)]) -> &mut Self {
        self.start = Some(distribution.iter().map(|&(s, p)| (s.index(), p)).collect());
        self
    }

    /// Sets the optimality criterion.
    pub fn criterion(&mut self, criterion: Criterion) -> &mut Self {
        self.criterion = criterion;
        self
    }

    fn check_pair(&self, state: StateId, action: ActionId, context: &str) -> Result<(), MdpError> {
        if state.index() >= self.num_states {
            return Err(MdpError::StateOutOfRange {
                context: context.to_string(),
                state: state.index(),
                states: self.num_states,
            });
        }
        if action.index() >= self.num_actions {
            return Err(MdpError::ActionOutOfRange {
                context: format!("{context} from state {}", state.index()),
                action: action.index(),
                actions: self.num_actions,
            });
        }
        Ok(())
    }

    /// Validates everything and builds the model.
    pub fn build(&self) -> Result<Mdp, MdpError> {
        if let Some(e) = &self.deferred {
            return Err(e.clone());
        }
        let (s_count, a_count) = (self.num_states, self.num_actions);
        if s_count == 0 || a_count == 0 {
            return Err(MdpError::Empty { states: s_count, actions: a_count });
        }
        let mut terminal = vec![false; s_count];
        for &t in &self.terminal {
            if t >= s_count {
                return Err(MdpError::StateOutOfRange {
                    context: "terminal state".into(),
                    state: t,
                    states: s_count,
                });
            }
            terminal[t] = true;
        }
        let start = self.start.as_ref().ok_or(MdpError::MissingStart)?;
        let start = normalised_distribution(start, s_count, || "start distribution".to_string())?;

        let mut offsets = Vec::with_capacity(s_count * a_count + 1);
        offsets.push(0u32);
        let mut succ_states: Vec<u32> = Vec::new();
        let mut succ_probs: Vec<f64> = Vec::new();
        for s in 0..s_count {
            for a in 0..a_count {
                let state = StateId::from_usize(s);
                let action = ActionId::from_usize(a);
                let row = self.rows[s * a_count + a];
                match (terminal[s], row) {
                    (true, Some(_)) => return Err(MdpError::TransitionFromTerminal { state, action }),
                    (false, None) => return Err(MdpError::MissingTransition { state, action }),
                    (true, None) => {}
                    (false, Some((begin, len))) => {
                        let context = || format!("transition from state {s}, action {a}");
                        for (succ, p) in
                            normalised_distribution(&self.entries[begin..begin + len], s_count, context)?
                        {
                            succ_states.push(succ as u32);
                            succ_probs.push(p);
                        }
                    }
                }
                let end = u32::try_from(succ_states.len()).map_err(|_| MdpError::Length {
                    what: "transition table",
                    got: succ_states.len(),
                    expected: u32::MAX as usize,
                })?;
                offsets.push(end);
            }
        }
        check_size(s_count, a_count, succ_states.len(), 1)?;
        let flat = Mdp {
            num_states: s_count,
            num_actions: a_count,
            offsets,
            succ_states,
            succ_probs,
            start,
            terminal,
            criterion: self.criterion,
            gamma: 1.0,
            topological_order: None,
            index_order: false,
            horizon: None,
        };
        match self.criterion {
            Criterion::Discounted(gamma) if !(gamma > 0.0 && gamma <= 1.0) => {
                Err(MdpError::BadDiscount { gamma })
            }
            Criterion::Discounted(gamma) if gamma < 1.0 => flat.with_order(gamma).checked_cyclic_size(),
            Criterion::Episodic | Criterion::Discounted(_) => {
                let mdp =
                    Mdp { criterion: Criterion::Episodic, ..flat }.with_order(1.0).checked_cyclic_size()?;
                if mdp.topological_order.is_none() {
                    mdp.check_proper()?;
                }
                Ok(mdp)
            }
            Criterion::FiniteHorizon(0) => Err(MdpError::ZeroHorizon),
            Criterion::FiniteHorizon(steps) => {
                check_size(s_count, a_count, flat.succ_states.len(), steps.saturating_add(1))?;
                Ok(flat.unroll(steps).with_order(1.0))
            }
        }
    }
}

/// The most state-action pairs a model may have (after unrolling a finite horizon): 2^25, about
/// 33.5 million. With [`MAX_TRANSITIONS`] it bounds a model to about 2 GB and one exact solve of
/// an acyclic model to about a second on one core.
pub const MAX_PAIRS: usize = 1 << 25;

/// The most transition entries (successor, probability) a model may have after unrolling: 2^27,
/// about 134 million (12 bytes each).
pub const MAX_TRANSITIONS: usize = 1 << 27;

/// Checks a model of `states` x `actions` pairs and `transitions` entries, repeated over `layers`
/// time steps, against [`MAX_PAIRS`] and [`MAX_TRANSITIONS`] before anything that size is built.
pub fn check_size(states: usize, actions: usize, transitions: usize, layers: usize) -> Result<(), MdpError> {
    let pairs = states as u128 * actions as u128 * layers as u128;
    let entries = transitions as u128 * layers as u128;
    if pairs > MAX_PAIRS as u128 {
        return Err(MdpError::TooLarge { what: "state-action pairs", count: pairs, max: MAX_PAIRS as u128 });
    }
    if entries > MAX_TRANSITIONS as u128 {
        return Err(MdpError::TooLarge {
            what: "transition entries",
            count: entries,
            max: MAX_TRANSITIONS as u128,
        });
    }
    Ok(())
}

/// Checks a sparse distribution over `0..n`, merges repeated entries, drops zeros, sorts by index.
fn normalised_distribution(
    entries: &[(usize, f64)],
    n: usize,
    context: impl Fn() -> String,
) -> Result<Vec<(usize, f64)>, MdpError> {
    let mut sum = 0.0;
    for &(s, p) in entries {
        if s >= n {
            return Err(MdpError::StateOutOfRange { context: context(), state: s, states: n });
        }
        if !(p.is_finite() && (0.0..=1.0 + PROBABILITY_TOLERANCE).contains(&p)) {
            return Err(MdpError::BadProbability {
                context: format!("{}, to state {s}", context()),
                value: p,
            });
        }
        sum += p;
    }
    if (sum - 1.0).abs() > PROBABILITY_TOLERANCE {
        return Err(MdpError::NotNormalised { context: context(), sum });
    }
    let mut merged: Vec<(usize, f64)> = entries.iter().copied().filter(|&(_, p)| p > 0.0).collect();
    merge_by_key(&mut merged);
    Ok(merged)
}

/// Sorts (key, weight) pairs by key and sums the weights of equal keys.
pub(crate) fn merge_by_key<K: Ord + Copy>(entries: &mut Vec<(K, f64)>) {
    entries.sort_by_key(|&(k, _)| k);
    entries.dedup_by(|later, kept| {
        if later.0 == kept.0 {
            kept.1 += later.1;
            true
        } else {
            false
        }
    });
}

/// A validated finite MDP with sparse transitions.
///
/// **Invariant:** every non-terminal state has a transition row for every action, each row is a
/// probability distribution (within 1e-9) with successors sorted and distinct, terminal states
/// have no rows, and under the episodic criterion every policy terminates with probability 1.
#[derive(Debug, Clone, PartialEq)]
pub struct Mdp {
    num_states: usize,
    num_actions: usize,
    /// Row of pair `p = s * A + a` is `offsets[p]..offsets[p + 1]`.
    offsets: Vec<u32>,
    succ_states: Vec<u32>,
    succ_probs: Vec<f64>,
    start: Vec<(usize, f64)>,
    terminal: Vec<bool>,
    criterion: Criterion,
    gamma: f64,
    topological_order: Option<Vec<u32>>,
    /// Whether every transition goes to a higher index, so `0..n` is a topological order.
    index_order: bool,
    horizon: Option<HorizonLayout>,
}

impl Mdp {
    /// Number of states.
    pub fn num_states(&self) -> usize {
        self.num_states
    }

    /// Number of actions (the same in every non-terminal state).
    pub fn num_actions(&self) -> usize {
        self.num_actions
    }

    /// Number of state-action pairs, the length of rewards and occupancy measures.
    pub fn num_pairs(&self) -> usize {
        self.num_states * self.num_actions
    }

    /// Index of the pair (state, action) in reward and occupancy vectors.
    #[inline]
    pub fn pair(&self, state: StateId, action: ActionId) -> usize {
        state.index() * self.num_actions + action.index()
    }

    /// The successors of (state, action) and their probabilities, sorted by state.
    #[inline]
    pub fn successors(&self, state: StateId, action: ActionId) -> (&[u32], &[f64]) {
        self.row(self.pair(state, action))
    }

    #[inline]
    pub(crate) fn row(&self, pair: usize) -> (&[u32], &[f64]) {
        let (b, e) = (self.offsets[pair] as usize, self.offsets[pair + 1] as usize);
        (&self.succ_states[b..e], &self.succ_probs[b..e])
    }

    /// Whether a state is terminal.
    #[inline]
    pub fn is_terminal(&self, state: StateId) -> bool {
        self.terminal[state.index()]
    }

    /// Row offsets (per pair), successor states and probabilities: the raw CSR arrays.
    #[inline]
    pub(crate) fn transition_arrays(&self) -> (&[u32], &[u32], &[f64]) {
        (&self.offsets, &self.succ_states, &self.succ_probs)
    }

    pub(crate) fn terminal_flags(&self) -> &[bool] {
        &self.terminal
    }

    /// The start distribution, sorted by state.
    pub fn start_distribution(&self) -> impl Iterator<Item = (StateId, f64)> + '_ {
        self.start.iter().map(|&(s, p)| (StateId::from_usize(s), p))
    }

    /// The criterion the model was built with (`Discounted(1.0)` reads as `Episodic`).
    pub fn criterion(&self) -> Criterion {
        self.criterion
    }

    /// The discount factor: 1 unless the criterion is discounted.
    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    /// A topological order of all states (each before its successors) if the transition graph
    /// is acyclic; solvers then use a single backward or forward pass.
    pub fn topological_order(&self) -> Option<&[u32]> {
        self.topological_order.as_deref()
    }

    /// For finite-horizon models, how the model was unrolled.
    pub fn horizon(&self) -> Option<HorizonLayout> {
        self.horizon
    }

    /// For finite-horizon models, the layer (time step) and original state of a state.
    pub fn layer_of(&self, state: StateId) -> Option<(usize, StateId)> {
        self.horizon
            .map(|h| (state.index() / h.base_states, StateId::from_usize(state.index() % h.base_states)))
    }

    /// All states, in index order.
    pub fn states(&self) -> impl Iterator<Item = StateId> + use<> {
        (0..self.num_states).map(StateId::from_usize)
    }

    /// All actions, in index order.
    pub fn actions(&self) -> impl Iterator<Item = ActionId> + use<> {
        (0..self.num_actions).map(ActionId::from_usize)
    }

    /// Checks that `state` is a state of this model.
    pub fn check_state(&self, state: StateId, context: &str) -> Result<(), MdpError> {
        if state.index() < self.num_states {
            Ok(())
        } else {
            Err(MdpError::StateOutOfRange {
                context: context.to_string(),
                state: state.index(),
                states: self.num_states,
            })
        }
    }

    /// A cyclic model over [`crate::MAX_CYCLIC_STATES`] is refused when built, not when solved.
    fn checked_cyclic_size(self) -> Result<Self, MdpError> {
        if self.topological_order.is_none() && self.num_states > crate::MAX_CYCLIC_STATES {
            return Err(MdpError::TooLargeCyclic { states: self.num_states, max: crate::MAX_CYCLIC_STATES });
        }
        Ok(self)
    }

    fn with_order(mut self, gamma: f64) -> Self {
        self.gamma = gamma;
        if gamma < 1.0 {
            self.criterion = Criterion::Discounted(gamma);
        }
        self.index_order = (0..self.num_states).all(|s| {
            let (b, e) = (
                self.offsets[s * self.num_actions] as usize,
                self.offsets[(s + 1) * self.num_actions] as usize,
            );
            self.succ_states[b..e].iter().all(|&n| n as usize > s)
        });
        self.topological_order = if self.index_order {
            Some((0..self.num_states as u32).collect())
        } else {
            self.compute_topological_order()
        };
        self
    }

    /// Whether every transition leads to a higher state index (then index order is topological
    /// and passes over the model read it sequentially).
    pub fn index_order_is_topological(&self) -> bool {
        self.index_order
    }

    /// Kahn's algorithm over the graph of positive-probability transitions.
    fn compute_topological_order(&self) -> Option<Vec<u32>> {
        let mut indegree = vec![0u32; self.num_states];
        for &s in &self.succ_states {
            indegree[s as usize] += 1;
        }
        let mut order: Vec<u32> =
            (0..self.num_states as u32).filter(|&s| indegree[s as usize] == 0).collect();
        let mut head = 0;
        while head < order.len() {
            let s = order[head] as usize;
            head += 1;
            let (b, e) = (
                self.offsets[s * self.num_actions] as usize,
                self.offsets[(s + 1) * self.num_actions] as usize,
            );
            for &succ in &self.succ_states[b..e] {
                indegree[succ as usize] -= 1;
                if indegree[succ as usize] == 0 {
                    order.push(succ);
                }
            }
        }
        (order.len() == self.num_states).then_some(order)
    }

    /// Finds the largest set of non-terminal states closed under some action in each of them;
    /// a policy that stays inside it never terminates.
    fn check_proper(&self) -> Result<(), MdpError> {
        let (s_count, a_count) = (self.num_states, self.num_actions);
        let mut inside: Vec<bool> = self.terminal.iter().map(|&t| !t).collect();
        // Number of successors of each pair that lie outside the set.
        let mut outside_succ = vec![0u32; s_count * a_count];
        // Number of actions of each state whose successors all lie inside.
        let mut closed_actions = vec![0u32; s_count];
        let mut predecessors: Vec<Vec<u32>> = vec![Vec::new(); s_count];
        for p in 0..s_count * a_count {
            let s = p / a_count;
            if self.terminal[s] {
                continue;
            }
            for &succ in self.row(p).0 {
                predecessors[succ as usize].push(p as u32);
                if !inside[succ as usize] {
                    outside_succ[p] += 1;
                }
            }
            if outside_succ[p] == 0 {
                closed_actions[s] += 1;
            }
        }
        let mut removed: Vec<usize> = (0..s_count).filter(|&s| inside[s] && closed_actions[s] == 0).collect();
        for &s in &removed {
            inside[s] = false;
        }
        while let Some(s) = removed.pop() {
            for &p in &predecessors[s] {
                let p = p as usize;
                outside_succ[p] += 1;
                let owner = p / a_count;
                if outside_succ[p] == 1 && inside[owner] {
                    closed_actions[owner] -= 1;
                    if closed_actions[owner] == 0 {
                        inside[owner] = false;
                        removed.push(owner);
                    }
                }
            }
        }
        match inside.iter().position(|&i| i) {
            Some(first) => {
                // Every state left has an action whose successors all stay inside; following
                // those actions must come back to a state: report that state of the loop.
                let staying =
                    |s: usize| (0..a_count).find(|&a| outside_succ[s * a_count + a] == 0).unwrap_or(0);
                let mut seen = vec![false; s_count];
                let mut s = first;
                while !seen[s] {
                    seen[s] = true;
                    s = self.row(s * a_count + staying(s)).0.first().map_or(s, |&next| next as usize);
                }
                Err(MdpError::Improper {
                    state: StateId::from_usize(s),
                    action: ActionId::from_usize(staying(s)),
                })
            }
            None => Ok(()),
        }
    }

    /// The time-unrolled model of a finite horizon (see [`Criterion::FiniteHorizon`]).
    fn unroll(self, steps: usize) -> Self {
        let (s_count, a_count) = (self.num_states, self.num_actions);
        let layers = steps + 1;
        let mut offsets = Vec::with_capacity(layers * s_count * a_count + 1);
        offsets.push(0u32);
        let mut succ_states = Vec::with_capacity(self.succ_states.len() * steps);
        let mut succ_probs = Vec::with_capacity(self.succ_probs.len() * steps);
        let mut terminal = Vec::with_capacity(layers * s_count);
        for t in 0..layers {
            for s in 0..s_count {
                let is_terminal = t == steps || self.terminal[s];
                terminal.push(is_terminal);
                for a in 0..a_count {
                    if !is_terminal {
                        let (succ, probs) = self.row(s * a_count + a);
                        succ_states.extend(succ.iter().map(|&x| ((t + 1) * s_count) as u32 + x));
                        succ_probs.extend_from_slice(probs);
                    }
                    offsets.push(succ_states.len() as u32);
                }
            }
        }
        Mdp {
            num_states: layers * s_count,
            num_actions: a_count,
            offsets,
            succ_states,
            succ_probs,
            start: self.start,
            terminal,
            criterion: Criterion::FiniteHorizon(steps),
            gamma: 1.0,
            topological_order: None,
            index_order: false,
            horizon: Some(HorizonLayout { base_states: s_count, steps }),
        }
    }
}
