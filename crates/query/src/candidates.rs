//! Sets of candidates of any size: the one type every method uses to name a subset Z.

use crate::QueryError;

/// A subset of the n candidates 0..n, stored as a bitset (64 candidates a word).
///
/// Sets are ordered as the binary numbers their members spell (candidate r is bit r), so for
/// n <= 64 the order is that of the old `u64` masks: ties broken "by the lowest set" mean the
/// same thing at every size. Two sets compare equal only over the same number of candidates.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct CandidateSet {
    n: usize,
    words: Vec<u64>,
}

impl CandidateSet {
    /// The empty set over n candidates.
    pub fn empty(n: usize) -> Self {
        Self { n, words: vec![0; n.div_ceil(64)] }
    }

    /// All n candidates.
    pub fn full(n: usize) -> Self {
        let mut set = Self::empty(n);
        for (i, w) in set.words.iter_mut().enumerate() {
            let bits = (n - 64 * i).min(64);
            *w = if bits == 64 { u64::MAX } else { (1u64 << bits) - 1 };
        }
        set
    }

    /// The set of the listed candidates; fails on an index >= n.
    pub fn from_members(n: usize, members: impl IntoIterator<Item = usize>) -> Result<Self, QueryError> {
        let mut set = Self::empty(n);
        for r in members {
            if r >= n {
                return Err(QueryError::CandidateIndex { index: r, n });
            }
            set.insert(r);
        }
        Ok(set)
    }

    /// The candidates r < n for which `keep(r)` holds.
    pub fn from_fn(n: usize, keep: impl Fn(usize) -> bool) -> Self {
        let mut set = Self::empty(n);
        for r in (0..n).filter(|&r| keep(r)) {
            set.insert(r);
        }
        set
    }

    /// The set of a bit mask (bit r for candidate r) over n <= 64 candidates; fails when a bit
    /// at or above n is set.
    pub fn from_mask(n: usize, mask: u64) -> Result<Self, QueryError> {
        let high = if n >= 64 { 0 } else { mask >> n };
        if high != 0 {
            return Err(QueryError::CandidateIndex { index: 63 - mask.leading_zeros() as usize, n });
        }
        let mut set = Self::empty(n);
        if let Some(w) = set.words.first_mut() {
            *w = mask;
        }
        Ok(set)
    }

    /// The bit mask of the set when n <= 64.
    pub fn to_mask(&self) -> Option<u64> {
        match self.words.len() {
            0 => Some(0),
            1 => Some(self.words[0]),
            _ => None,
        }
    }

    /// Number of candidates n the set is drawn from.
    pub fn universe(&self) -> usize {
        self.n
    }

    /// Whether candidate r is in the set (false for r >= n).
    #[inline]
    pub fn contains(&self, r: usize) -> bool {
        r < self.n && self.words[r / 64] >> (r % 64) & 1 == 1
    }

    /// Adds candidate r < n.
    ///
    /// # Panics
    /// If r >= n (an index the caller has not checked is a bug, not an input error).
    pub fn insert(&mut self, r: usize) {
        assert!(r < self.n, "candidate {r} of {}", self.n);
        self.words[r / 64] |= 1 << (r % 64);
    }

    /// Removes candidate r (no-op for r >= n).
    pub fn remove(&mut self, r: usize) {
        if r < self.n {
            self.words[r / 64] &= !(1 << (r % 64));
        }
    }

    /// The set with candidate r < n added if absent, removed if present.
    pub fn toggled(&self, r: usize) -> Self {
        let mut set = self.clone();
        if set.contains(r) {
            set.remove(r);
        } else {
            set.insert(r);
        }
        set
    }

    /// Number of members.
    pub fn len(&self) -> usize {
        self.words.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// Whether the set has no member.
    pub fn is_empty(&self) -> bool {
        self.words.iter().all(|&w| w == 0)
    }

    /// The members in increasing order.
    pub fn members(&self) -> impl Iterator<Item = usize> + '_ {
        self.words.iter().enumerate().flat_map(|(i, &w)| {
            let mut bits = w;
            std::iter::from_fn(move || {
                (bits != 0).then(|| {
                    let b = bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    64 * i + b
                })
            })
        })
    }

    /// The members as a list.
    pub fn to_vec(&self) -> Vec<usize> {
        self.members().collect()
    }

    /// `weights[r]` for members and 0 elsewhere (the weights of Z's mean reward).
    pub fn mask_weights(&self, weights: &[f64]) -> Vec<f64> {
        weights.iter().enumerate().map(|(r, &w)| if self.contains(r) { w } else { 0.0 }).collect()
    }
}

impl PartialOrd for CandidateSet {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for CandidateSet {
    /// By n, then as binary numbers (highest candidate most significant).
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.n.cmp(&other.n).then_with(|| self.words.iter().rev().cmp(other.words.iter().rev()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn masks_round_trip_and_order_as_numbers() {
        for n in [1, 5, 63, 64] {
            let full = CandidateSet::full(n);
            assert_eq!(full.len(), n);
            assert_eq!(full.to_mask(), Some(if n == 64 { u64::MAX } else { (1 << n) - 1 }));
        }
        let a = CandidateSet::from_mask(10, 0b0110).unwrap();
        let b = CandidateSet::from_mask(10, 0b1001).unwrap();
        assert!(a < b);
        assert_eq!(a.to_vec(), vec![1, 2]);
        assert!(CandidateSet::from_mask(3, 0b1000).is_err());
        assert!(CandidateSet::from_members(3, [3]).is_err());
    }

    #[test]
    fn large_sets() {
        let n = 10_000;
        let set = CandidateSet::from_fn(n, |r| r % 3 == 0);
        assert_eq!(set.len(), 3334);
        assert_eq!(set.members().last(), Some(9999));
        assert!(set.to_mask().is_none());
        let high = CandidateSet::from_members(n, [9000]).unwrap();
        let low = CandidateSet::from_members(n, [0, 1, 2, 3, 8999]).unwrap();
        assert!(low < high, "the highest member decides");
        let t = set.toggled(1).toggled(0);
        assert!(t.contains(1) && !t.contains(0));
        assert!(!CandidateSet::full(n).contains(n));
        assert_eq!(CandidateSet::full(130).to_vec(), (0..130).collect::<Vec<_>>());
        assert!(CandidateSet::empty(0).is_empty());
    }
}
