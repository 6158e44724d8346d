//! Deterministic and stochastic stationary policies.

use crate::model::PROBABILITY_TOLERANCE;
use crate::reward::check_len;
use crate::{ActionId, Mdp, MdpError, StateId};

/// A deterministic stationary policy: one action per state (ignored in terminal states).
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Policy {
    actions: Vec<ActionId>,
}

impl Policy {
    /// A policy from one action per state of `mdp`.
    pub fn new(mdp: &Mdp, actions: Vec<ActionId>) -> Result<Self, MdpError> {
        check_len(actions.len(), mdp.num_states(), "policy")?;
        if let Some((s, a)) = actions.iter().enumerate().find(|(_, a)| a.index() >= mdp.num_actions()) {
            return Err(MdpError::ActionOutOfRange {
                context: format!("policy at state {s}"),
                action: a.index(),
                actions: mdp.num_actions(),
            });
        }
        Ok(Self { actions })
    }

    /// The policy that takes action 0 everywhere.
    pub fn first_action(mdp: &Mdp) -> Self {
        Self { actions: vec![ActionId::new(0); mdp.num_states()] }
    }

    pub(crate) fn from_raw(actions: Vec<ActionId>) -> Self {
        Self { actions }
    }

    pub(crate) fn actions_mut(&mut self) -> &mut Vec<ActionId> {
        &mut self.actions
    }

    /// The action taken in `state`.
    #[inline]
    pub fn action(&self, state: StateId) -> ActionId {
        self.actions[state.index()]
    }

    /// The action of every state.
    pub fn actions(&self) -> &[ActionId] {
        &self.actions
    }

    /// Number of states.
    pub fn len(&self) -> usize {
        self.actions.len()
    }

    /// Whether the policy has no states (never, for a policy of a valid model).
    pub fn is_empty(&self) -> bool {
        self.actions.is_empty()
    }
}

/// A stochastic stationary policy: pi(a | s) for every pair (index [`Mdp::pair`]).
#[derive(Debug, Clone, PartialEq)]
pub struct StochasticPolicy {
    probabilities: Vec<f64>,
    num_actions: usize,
}

impl StochasticPolicy {
    /// A policy from pi(a | s) per pair. Each non-terminal state's row must be a distribution
    /// (within 1e-9); terminal states' rows are ignored.
    pub fn new(mdp: &Mdp, probabilities: Vec<f64>) -> Result<Self, MdpError> {
        check_len(probabilities.len(), mdp.num_pairs(), "stochastic policy")?;
        let a_count = mdp.num_actions();
        for s in mdp.states().filter(|&s| !mdp.is_terminal(s)) {
            let row = &probabilities[s.index() * a_count..(s.index() + 1) * a_count];
            if let Some((a, &p)) = row.iter().enumerate().find(|(_, p)| !(p.is_finite() && **p >= 0.0)) {
                return Err(MdpError::BadProbability {
                    context: format!("policy at state {}, action {a}", s.index()),
                    value: p,
                });
            }
            let sum: f64 = row.iter().sum();
            if (sum - 1.0).abs() > PROBABILITY_TOLERANCE {
                return Err(MdpError::NotNormalised {
                    context: format!("policy at state {}", s.index()),
                    sum,
                });
            }
        }
        Ok(Self { probabilities, num_actions: a_count })
    }

    /// The policy choosing every action with equal probability.
    pub fn uniform(mdp: &Mdp) -> Self {
        let a = mdp.num_actions();
        Self { probabilities: vec![1.0 / a as f64; mdp.num_pairs()], num_actions: a }
    }

    /// pi(. | state).
    #[inline]
    pub fn row(&self, state: StateId) -> &[f64] {
        &self.probabilities[state.index() * self.num_actions..(state.index() + 1) * self.num_actions]
    }

    /// pi(a | s) for every pair.
    pub fn probabilities(&self) -> &[f64] {
        &self.probabilities
    }
}

impl StochasticPolicy {
    /// The deterministic policy as a stochastic one over `num_actions` actions.
    pub fn from_deterministic(policy: &Policy, num_actions: usize) -> Self {
        let mut probabilities = vec![0.0; policy.len() * num_actions];
        for (s, a) in policy.actions.iter().enumerate() {
            probabilities[s * num_actions + a.index()] = 1.0;
        }
        Self { probabilities, num_actions }
    }
}

/// Either kind of policy, for functions that accept both.
#[derive(Debug, Clone, Copy)]
pub enum PolicyRef<'a> {
    /// A deterministic policy.
    Deterministic(&'a Policy),
    /// A stochastic policy.
    Stochastic(&'a StochasticPolicy),
    /// A deterministic policy read in place from a [`crate::PolicyPack`] (its actions were
    /// checked when packed).
    Packed {
        /// The pack.
        pack: &'a crate::PolicyPack,
        /// The policy's index in it.
        index: usize,
    },
}

impl<'a> From<&'a Policy> for PolicyRef<'a> {
    fn from(p: &'a Policy) -> Self {
        Self::Deterministic(p)
    }
}

impl<'a> From<&'a StochasticPolicy> for PolicyRef<'a> {
    fn from(p: &'a StochasticPolicy) -> Self {
        Self::Stochastic(p)
    }
}

impl PolicyRef<'_> {
    /// The sizes only, O(1): for walks that check each visited state with
    /// [`PolicyRef::check_at`] rather than the whole policy.
    pub(crate) fn check_shape(&self, mdp: &Mdp) -> Result<(), MdpError> {
        match self {
            Self::Deterministic(p) => check_len(p.len(), mdp.num_states(), "policy"),
            Self::Stochastic(_) | Self::Packed { .. } => self.check(mdp),
        }
    }

    /// The action at one state is in range (after [`PolicyRef::check_shape`]).
    #[inline]
    pub(crate) fn check_at(&self, mdp: &Mdp, s: StateId) -> Result<(), MdpError> {
        match self {
            Self::Deterministic(p) if p.actions[s.index()].index() >= mdp.num_actions() => {
                Err(MdpError::ActionOutOfRange {
                    context: format!("policy at state {}", s.index()),
                    action: p.actions[s.index()].index(),
                    actions: mdp.num_actions(),
                })
            }
            _ => Ok(()),
        }
    }

    pub(crate) fn check(&self, mdp: &Mdp) -> Result<(), MdpError> {
        match self {
            Self::Deterministic(p) => {
                check_len(p.len(), mdp.num_states(), "policy")?;
                match p.actions.iter().position(|a| a.index() >= mdp.num_actions()) {
                    Some(s) => Err(MdpError::ActionOutOfRange {
                        context: format!("policy at state {s}"),
                        action: p.actions[s].index(),
                        actions: mdp.num_actions(),
                    }),
                    None => Ok(()),
                }
            }
            Self::Stochastic(p) => {
                check_len(p.probabilities.len(), mdp.num_pairs(), "stochastic policy")?;
                check_len(p.num_actions, mdp.num_actions(), "stochastic policy row")
            }
            Self::Packed { pack, index } => {
                check_len(pack.num_states(), mdp.num_states(), "packed policy")?;
                check_len(pack.num_actions(), mdp.num_actions(), "packed policy's actions")?;
                if *index >= pack.len() {
                    return Err(MdpError::PolicyIndex { index: *index, len: pack.len() });
                }
                Ok(())
            }
        }
    }

    /// Calls `f(action, probability)` for each action with positive probability in `state`.
    #[inline]
    pub(crate) fn for_each_action(&self, state: StateId, mut f: impl FnMut(ActionId, f64)) {
        match self {
            Self::Deterministic(p) => f(p.action(state), 1.0),
            Self::Packed { pack, index } => f(pack.action(*index, state), 1.0),
            Self::Stochastic(p) => {
                for (a, &prob) in p.row(state).iter().enumerate() {
                    if prob > 0.0 {
                        f(ActionId::from_usize(a), prob);
                    }
                }
            }
        }
    }
}
