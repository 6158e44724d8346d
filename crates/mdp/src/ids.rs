//! Typed indices for states and actions.

/// A state of an [`crate::Mdp`]: an index in `0..mdp.num_states()`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct StateId(u32);

impl StateId {
    /// The state with this index (checked against a model where it is used).
    pub const fn new(index: u32) -> Self {
        Self(index)
    }

    /// The index as a `usize`.
    pub const fn index(self) -> usize {
        self.0 as usize
    }

    pub(crate) fn from_usize(index: usize) -> Self {
        Self(index as u32)
    }
}

/// An action of an [`crate::Mdp`]: an index in `0..mdp.num_actions()`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ActionId(u32);

impl ActionId {
    /// The action with this index (checked against a model where it is used).
    pub const fn new(index: u32) -> Self {
        Self(index)
    }

    /// The index as a `usize`.
    pub const fn index(self) -> usize {
        self.0 as usize
    }

    pub(crate) fn from_usize(index: usize) -> Self {
        Self(index as u32)
    }
}
