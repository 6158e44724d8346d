//! The crate's one error type: what is wrong with a model, a reward, a policy or a request.

use crate::{ActionId, StateId};

/// Everything that can be wrong with the input of this crate. Each variant names the offending
/// state, action and value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MdpError {
    /// The model has no states or no actions.
    #[error("a model needs at least one state and one action (got {states} states, {actions} actions)")]
    Empty {
        /// Number of states.
        states: usize,
        /// Number of actions.
        actions: usize,
    },
    /// A state index at or past the number of states.
    #[error("{context}: state {state} is out of range (the model has {states} states)")]
    StateOutOfRange {
        /// Where it was found.
        context: String,
        /// The index given.
        state: usize,
        /// Number of states.
        states: usize,
    },
    /// An action index at or past the number of actions.
    #[error("{context}: action {action} is out of range (the model has {actions} actions)")]
    ActionOutOfRange {
        /// Where it was found.
        context: String,
        /// The index given.
        action: usize,
        /// Number of actions.
        actions: usize,
    },
    /// A probability that is NaN, infinite, negative or above 1.
    #[error("{context}: probability {value:?} is not in [0, 1]")]
    BadProbability {
        /// Where it was found.
        context: String,
        /// The value given.
        value: f64,
    },
    /// A distribution whose probabilities do not sum to 1 within 1e-9.
    #[error("{context}: probabilities sum to {sum:?}, expected 1 (tolerance 1e-9)")]
    NotNormalised {
        /// Which distribution.
        context: String,
        /// Their sum.
        sum: f64,
    },
    /// A non-terminal state without a transition row for one of its actions.
    #[error("state {}, action {}: no transition given for a non-terminal state", state.index(), action.index())]
    MissingTransition {
        /// The state.
        state: StateId,
        /// The action.
        action: ActionId,
    },
    /// A transition row given for a terminal state, which has no actions.
    #[error("state {}, action {}: a transition was given for a terminal state", state.index(), action.index())]
    TransitionFromTerminal {
        /// The state.
        state: StateId,
        /// The action.
        action: ActionId,
    },
    /// No start state or start distribution was given.
    #[error("no start state given")]
    MissingStart,
    /// A discount factor outside (0, 1].
    #[error("discount factor {gamma:?} is outside (0, 1]")]
    BadDiscount {
        /// The value given.
        gamma: f64,
    },
    /// A finite horizon of zero steps.
    #[error("a finite horizon must have at least one step")]
    ZeroHorizon,
    /// An undiscounted model in which some policy never reaches a terminal state.
    #[error(
        "undiscounted model: at state {}, action {} (and so on from where it leads) keeps the \
         process among non-terminal states forever (use a discount < 1, a finite horizon, or make \
         every policy reach a terminal state)",
        state.index(),
        action.index()
    )]
    Improper {
        /// A state of a closed set of non-terminal states.
        state: StateId,
        /// An action of `state` whose every successor stays in that set.
        action: crate::ActionId,
    },
    /// Policy evaluation met a linear system that is singular to working precision.
    #[error(
        "policy evaluation: the linear system is singular to working precision: some policy \
         almost never ends (look for a probability of leaving a loop too small to matter, such \
         as 1e-300, or use a discount < 1)"
    )]
    NearlySingular,
    /// A number (reward, weight) that is NaN or infinite.
    #[error("{context}: {value:?} is not a finite number")]
    NotFinite {
        /// Where it was found.
        context: String,
        /// The value given.
        value: f64,
    },
    /// A reward beyond [`crate::MAX_REWARD`] in magnitude.
    #[error(
        "{context}: {value:e} is larger in magnitude than the largest reward accepted, 1e150 (sums of such rewards overflow)"
    )]
    RewardTooLarge {
        /// Where it was found.
        context: String,
        /// The value given.
        value: f64,
    },
    /// A vector of the wrong length for this model.
    #[error("{what} has length {got}, expected {expected}")]
    Length {
        /// Which vector.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The length the model needs.
        expected: usize,
    },
    /// A policy index at or past the number of policies in a pack.
    #[error("packed policy {index} is out of range (the pack holds {len} policies)")]
    PolicyIndex {
        /// The index given.
        index: usize,
        /// Policies held.
        len: usize,
    },
    /// A reward index at or past the number of rewards in a set.
    #[error("reward {index} is out of range (the set has {len} rewards)")]
    RewardIndex {
        /// The index given.
        index: usize,
        /// Rewards in the set.
        len: usize,
    },
    /// The exact trajectory distribution has more outcomes than allowed.
    #[error("the {steps}-step trajectory distribution has more than {cap} outcomes")]
    TrajectoryCap {
        /// Trajectory length asked for.
        steps: usize,
        /// The cap.
        cap: usize,
    },
    /// A cyclic model too large for the linear solves of policy evaluation.
    #[error(
        "a cyclic model (one where some state can be revisited) with {states} states is over the budget of {max} states for cyclic models; make it smaller, or acyclic (for example with a finite horizon)"
    )]
    TooLargeCyclic {
        /// States of the model.
        states: usize,
        /// The limit.
        max: usize,
    },
    /// A model (after unrolling a finite horizon) over the size budget, or rewards over theirs.
    #[error(
        "the model would have {count} {what}, more than the {max} supported (see the size budget in docs/DOMAIN-FORMAT.md); make it smaller or shorten the horizon"
    )]
    TooLarge {
        /// What is counted: state-action pairs, transition entries, reward entries.
        what: &'static str,
        /// How many it would have.
        count: u128,
        /// The limit.
        max: u128,
    },
    /// Policy iteration still improved after its round limit (numerical cycling among
    /// near-equal policies; exact arithmetic ends far sooner).
    #[error("policy iteration did not converge within {rounds} rounds")]
    NoConvergence {
        /// The limit.
        rounds: usize,
    },
    /// The LP solver rejected the occupancy LP.
    #[error("occupancy LP: {0}")]
    Lp(#[from] evoi_lp::LpError),
}
