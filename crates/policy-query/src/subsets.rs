//! The subset table of Theorem 2: for every non-empty subset Z of candidates, the policy optimal
//! for Z's (psi-weighted) mean reward and its value under every candidate.

use evoi_mdp::{Occupancy, Policy, occupancy_into};
use evoi_query::{Belief, CandidateSet, Planner, RewardUncertainMdp};
use rayon::prelude::*;

use crate::PolicyQueryError;

/// Above this many candidates, the 2^n subsets are not enumerated (greedy's ascent backend and
/// the best-known query serve any n).
pub const MAX_ENUMERATED_CANDIDATES: usize = 24;

/// The most work the table may take: (2^n - 1) x (state-action pairs + n), one exact solve
/// and one evaluation per subset; about a minute on 2 cores (n = 22 on a 120-cell grid of 4
/// moves took 19 s). Above it, fewer candidates are enumerated on that model.
pub const MAX_ENUMERATION_WORK: f64 = 4_294_967_296.0;

/// The work of the subset table of n candidates on a model of `pairs` state-action pairs, in
/// units of one pair's update: (2^n - 1) x (pairs + n), one exact solve and one evaluation per
/// subset (n at most 63).
pub fn enumeration_work(n: usize, pairs: usize) -> f64 {
    ((1u64 << n.min(63)) - 1) as f64 * (pairs + n) as f64
}

/// The most candidates whose subsets may be enumerated on a model of `pairs` state-action
/// pairs: at most [`MAX_ENUMERATED_CANDIDATES`], and within [`MAX_ENUMERATION_WORK`].
pub fn max_enumerated(pairs: usize) -> usize {
    (1..=MAX_ENUMERATED_CANDIDATES)
        .take_while(|&n| enumeration_work(n, pairs) <= MAX_ENUMERATION_WORK)
        .last()
        .unwrap_or(0)
}

/// Every non-empty subset Z of the n candidates with V_r^{pi_Z} for all r, where pi_Z is the
/// exact DP policy of sum_{r in Z} psi_r r. Built with one DP solve, one forward pass and one
/// matrix-vector product per subset, in parallel (each subset is independent, so the table does
/// not depend on the thread count).
#[derive(Debug, Clone)]
pub struct SubsetTable {
    n: usize,
    weights: Vec<f64>,
    /// `values[mask * n + r]`; row 0 (the empty set) is unused.
    values: Vec<f64>,
    /// f(Z) = sum_{r in Z} psi_r V_r^{pi_Z} = max_pi sum_{r in Z} psi_r V_r^pi.
    f: Vec<f64>,
}

impl SubsetTable {
    /// Solves all 2^n - 1 subsets under `belief`.
    pub fn build(model: &RewardUncertainMdp, belief: &Belief) -> Result<Self, PolicyQueryError> {
        let n = model.num_candidates();
        let max = max_enumerated(model.mdp().num_pairs());
        if n > max {
            return Err(PolicyQueryError::TooManyCandidates {
                method: "subset enumeration",
                n,
                max,
                instead: "the greedy ascent backend (on this model, (2^n - 1) solves of its pairs stay within a minute up to that n)",
            });
        }
        let weights = belief.probabilities().to_vec();
        if weights.len() != n {
            return Err(evoi_query::QueryError::Dimension {
                what: "belief length",
                got: weights.len(),
                expected: n,
            }
            .into());
        }
        let count = 1usize << n;
        let mut values = vec![0.0; count * n];
        values.par_chunks_mut(n).enumerate().skip(1).try_for_each_init(
            || (Planner::new(model), Occupancy::empty(), vec![0.0; n]),
            |(planner, occupancy, w), (mask, out)| -> Result<(), PolicyQueryError> {
                for (r, wr) in w.iter_mut().enumerate() {
                    *wr = if mask >> r & 1 == 1 { weights[r] } else { 0.0 };
                }
                planner.solve(w)?;
                occupancy_into(model.mdp(), &planner.solution().policy, occupancy)?;
                out.copy_from_slice(&model.rewards().values(occupancy)?);
                Ok(())
            },
        )?;
        let f = (0..count)
            .map(|mask| {
                (0..n).filter(|r| mask >> r & 1 == 1).map(|r| weights[r] * values[mask * n + r]).sum()
            })
            .collect();
        Ok(Self { n, weights, values, f })
    }

    /// Number of candidates n.
    pub fn num_candidates(&self) -> usize {
        self.n
    }

    /// Checks that the table was built for this model's candidates and this belief.
    pub fn check_matches(&self, model: &RewardUncertainMdp, belief: &Belief) -> Result<(), PolicyQueryError> {
        if self.n != model.num_candidates() {
            return Err(evoi_query::QueryError::Dimension {
                what: "subset table candidates",
                got: self.n,
                expected: model.num_candidates(),
            }
            .into());
        }
        let given = belief.probabilities();
        if given.len() != self.n {
            return Err(evoi_query::QueryError::Dimension {
                what: "belief length",
                got: given.len(),
                expected: self.n,
            }
            .into());
        }
        if let Some(candidate) = (0..self.n).find(|&r| self.weights[r].to_bits() != given[r].to_bits()) {
            return Err(evoi_query::QueryError::BeliefMismatch {
                what: "the subset table",
                candidate,
                built: self.weights[candidate],
                given: given[candidate],
            }
            .into());
        }
        Ok(())
    }

    /// The belief weights the table was built with.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// The set of all candidates.
    pub fn full(&self) -> CandidateSet {
        CandidateSet::full(self.n)
    }

    /// Every non-empty set of the table, in increasing order.
    pub fn sets(&self) -> impl Iterator<Item = CandidateSet> + '_ {
        (1..=self.full_mask()).map(|z| self.set_of(z))
    }

    /// The mask of all candidates (the table's own indexing).
    pub(crate) fn full_mask(&self) -> u64 {
        (1u64 << self.n) - 1
    }

    /// The table index of a set; fails for a set over another number of candidates.
    fn index(&self, z: &CandidateSet) -> Result<usize, PolicyQueryError> {
        match z.to_mask() {
            Some(mask) if z.universe() == self.n => Ok(mask as usize),
            _ => Err(evoi_query::QueryError::Dimension {
                what: "candidate set size",
                got: z.universe(),
                expected: self.n,
            }
            .into()),
        }
    }

    /// V_r^{pi_Z} for every candidate r.
    pub fn values(&self, z: &CandidateSet) -> Result<&[f64], PolicyQueryError> {
        Ok(self.values_of_mask(self.index(z)? as u64))
    }

    pub(crate) fn values_of_mask(&self, z: u64) -> &[f64] {
        let z = z as usize;
        &self.values[z * self.n..(z + 1) * self.n]
    }

    /// f(Z) = max_pi sum_{r in Z} psi_r V_r^pi (0 for the empty set).
    pub fn f(&self, z: &CandidateSet) -> Result<f64, PolicyQueryError> {
        Ok(self.f[self.index(z)?])
    }

    /// All of f, indexed by the mask of Z (bit r for candidate r).
    pub fn f_all(&self) -> &[f64] {
        &self.f
    }

    /// f(Z) - sum_{r in Z} psi_r b_r for every non-empty Z (by mask - 1), against the baseline
    /// `best`: the gain of pi_Z's block over b. In O(2^n): each sum is that of Z without its
    /// highest member plus that member's term (so the terms add in increasing order of r, as
    /// a plain sum over Z would add them, from the -0.0 a float sum starts at: the same bits).
    pub(crate) fn scores(&self, best: &[f64]) -> Vec<f64> {
        let w = &self.weights;
        let full = self.full_mask() as usize;
        let mut sums = vec![-0.0; full + 1];
        for z in 1..=full {
            let high = z.ilog2() as usize;
            sums[z] = sums[z ^ 1 << high] + w[high] * best[high];
        }
        (1..=full).map(|z| self.f[z] - sums[z]).collect()
    }

    /// V*_r (the singletons' values) and each candidate's value scale (max over the table's
    /// policies of |V_r|).
    pub(crate) fn ranges(&self) -> (Vec<f64>, Vec<f64>) {
        let mut scales = vec![0.0_f64; self.n];
        for z in 1..=self.full_mask() {
            for (m, v) in scales.iter_mut().zip(self.values_of_mask(z)) {
                *m = m.max(v.abs());
            }
        }
        ((0..self.n).map(|r| self.values_of_mask(1 << r)[r]).collect(), scales)
    }

    /// The set of a table mask.
    pub(crate) fn set_of(&self, mask: u64) -> CandidateSet {
        CandidateSet::from_fn(self.n, |r| mask >> r & 1 == 1)
    }

    /// pi_Z, re-solved by exact DP.
    pub fn policy(&self, model: &RewardUncertainMdp, z: &CandidateSet) -> Result<Policy, PolicyQueryError> {
        subset_policy(model, &self.weights, z)
    }
}

/// The exact DP policy of sum_{r in Z} w_r r.
pub fn subset_policy(
    model: &RewardUncertainMdp,
    weights: &[f64],
    z: &CandidateSet,
) -> Result<Policy, PolicyQueryError> {
    let mut planner = Planner::new(model);
    planner.solve(&z.mask_weights(weights))?;
    Ok(planner.solution().policy.clone())
}
