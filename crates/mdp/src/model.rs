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

mod builder;

pub(crate) use builder::merge_by_key;
pub use builder::{MAX_PAIRS, MAX_TRANSITIONS, MdpBuilder, check_size};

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
