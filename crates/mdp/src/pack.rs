//! Many deterministic policies of one model, packed at a few bits per state.
//!
//! A [`Policy`] keeps a 4-byte action per state. A model with 10^4 states and 10^5 distinct
//! candidate optima would hold 4 GB of them; packed at the fewest bits per state that hold
//! every action (a power of two: 2 bits for 4 actions, 4 for 5 to 16) they take 250 MB.
//! Policies are packed into whole 64-bit words, so a packed policy can be compared and hashed
//! without unpacking it.

use crate::reward::check_len;
use crate::{ActionId, Mdp, MdpError, Policy};

/// Deterministic policies of one model, `bits` per state: push one, get it back as a
/// [`Policy`] equal to the one pushed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PolicyPack {
    states: usize,
    actions: usize,
    bits: usize,
    words_per: usize,
    words: Vec<u64>,
}

impl PolicyPack {
    /// An empty pack for the policies of `mdp`.
    pub fn new(mdp: &Mdp) -> Self {
        let actions = mdp.num_actions();
        // The fewest bits that number every action, rounded up to a power of two (so no action
        // straddles two words).
        let needed = usize::BITS - actions.saturating_sub(1).leading_zeros();
        let bits = (needed.max(1) as usize).next_power_of_two();
        let per_word = 64 / bits;
        Self {
            states: mdp.num_states(),
            actions,
            bits,
            // At least one word per policy, so that the count is always words / words_per.
            words_per: mdp.num_states().div_ceil(per_word).max(1),
            words: Vec::new(),
        }
    }

    /// `policy` packed into this pack's words: fails when it is not a policy of the pack's
    /// model (another number of states, or an action out of range).
    pub fn pack(&self, policy: &Policy) -> Result<Vec<u64>, MdpError> {
        check_len(policy.len(), self.states, "policy")?;
        let per_word = 64 / self.bits;
        let mut words = vec![0u64; self.words_per];
        for (s, a) in policy.actions().iter().enumerate() {
            if a.index() >= self.actions {
                return Err(MdpError::ActionOutOfRange {
                    context: format!("policy at state {s}"),
                    action: a.index(),
                    actions: self.actions,
                });
            }
            words[s / per_word] |= (a.index() as u64) << ((s % per_word) * self.bits);
        }
        Ok(words)
    }

    /// Appends a policy packed by [`PolicyPack::pack`] and returns its index; fails on words of
    /// another length.
    pub fn push_packed(&mut self, words: &[u64]) -> Result<usize, MdpError> {
        check_len(words.len(), self.words_per, "packed policy")?;
        self.words.extend_from_slice(words);
        Ok(self.len() - 1)
    }

    /// The packed words of policy `i` (panics past [`PolicyPack::len`], as a slice index).
    pub fn packed(&self, i: usize) -> &[u64] {
        &self.words[i * self.words_per..(i + 1) * self.words_per]
    }

    /// Policy `i`, unpacked.
    pub fn get(&self, i: usize) -> Policy {
        let per_word = 64 / self.bits;
        let mask = if self.bits == 64 { u64::MAX } else { (1u64 << self.bits) - 1 };
        let words = self.packed(i);
        let actions = (0..self.states)
            .map(|s| {
                ActionId::from_usize((words[s / per_word] >> ((s % per_word) * self.bits) & mask) as usize)
            })
            .collect();
        Policy::from_raw(actions)
    }

    /// Policy `i`'s action at state `s`, read from its words: `s` must be a state of the pack's
    /// model, as [`crate::PolicyRef`]'s checks make it (for i past [`PolicyPack::len`] it
    /// panics, as a slice index).
    #[inline]
    pub fn action(&self, i: usize, s: crate::StateId) -> ActionId {
        debug_assert!(s.index() < self.states, "state {} of a pack of {} states", s.index(), self.states);
        let per_word = 64 / self.bits;
        let mask = if self.bits == 64 { u64::MAX } else { (1u64 << self.bits) - 1 };
        let s = s.index();
        let word = self.words[i * self.words_per + s / per_word];
        ActionId::from_usize((word >> ((s % per_word) * self.bits) & mask) as usize)
    }

    /// Policy `i` read in place, without unpacking it ([`crate::PolicyRef::Packed`]).
    pub fn view(&self, i: usize) -> crate::PolicyRef<'_> {
        crate::PolicyRef::Packed { pack: self, index: i }
    }

    /// The number of states of each policy.
    pub fn num_states(&self) -> usize {
        self.states
    }

    /// The number of actions the pack numbers.
    pub fn num_actions(&self) -> usize {
        self.actions
    }

    /// The number of policies held.
    pub fn len(&self) -> usize {
        self.words.len() / self.words_per
    }

    /// Whether no policy is held.
    pub fn is_empty(&self) -> bool {
        self.words.is_empty()
    }

    /// Bits per state.
    pub fn bits(&self) -> usize {
        self.bits
    }
}
