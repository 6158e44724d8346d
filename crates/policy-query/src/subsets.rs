//! The subset table of Theorem 2: for every non-empty subset Z of candidates, the policy optimal
//! for Z's (psi-weighted) mean reward and its value under every candidate.

use evoi_mdp::{Occupancy, Policy, occupancy_into};
use evoi_query::{Belief, Planner, RewardUncertainMdp};
use rayon::prelude::*;

use crate::PolicyQueryError;

/// Above this many candidates, the 2^n subsets are not enumerated.
pub const MAX_ENUMERATED_CANDIDATES: usize = 24;

/// A set of candidates as a bit mask (bit r set when candidate r is in it).
pub type Subset = u64;

/// Methods that name subsets by a [`Subset`] mask take at most this many candidates.
pub const MAX_MASK_CANDIDATES: usize = 64;

/// Checks that `n` candidates fit a [`Subset`] mask.
pub(crate) fn check_mask_size(method: &'static str, n: usize) -> Result<(), PolicyQueryError> {
    if n > MAX_MASK_CANDIDATES {
        return Err(PolicyQueryError::TooManyCandidates { method, n, max: MAX_MASK_CANDIDATES });
    }
    Ok(())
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
        if n > MAX_ENUMERATED_CANDIDATES {
            return Err(PolicyQueryError::TooManyCandidates {
                method: "subset enumeration",
                n,
                max: MAX_ENUMERATED_CANDIDATES,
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
        if self.weights != belief.probabilities() {
            return Err(evoi_query::QueryError::BadParameter {
                what: "subset table built for another belief; first weight",
                value: self.weights[0],
            }
            .into());
        }
        Ok(())
    }

    /// The belief weights the table was built with.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// The mask of all candidates.
    pub fn full(&self) -> Subset {
        (1u64 << self.n) - 1
    }

    /// V_r^{pi_Z} for every candidate r.
    pub fn values(&self, z: Subset) -> &[f64] {
        let z = z as usize;
        &self.values[z * self.n..(z + 1) * self.n]
    }

    /// f(Z) = max_pi sum_{r in Z} psi_r V_r^pi (0 for the empty set).
    pub fn f(&self, z: Subset) -> f64 {
        self.f[z as usize]
    }

    /// All of f, indexed by mask.
    pub fn f_all(&self) -> &[f64] {
        &self.f
    }

    /// pi_Z, re-solved by exact DP.
    pub fn policy(&self, model: &RewardUncertainMdp, z: Subset) -> Result<Policy, PolicyQueryError> {
        subset_policy(model, &self.weights, z)
    }
}

/// The exact DP policy of sum_{r in Z} w_r r.
pub fn subset_policy(
    model: &RewardUncertainMdp,
    weights: &[f64],
    z: Subset,
) -> Result<Policy, PolicyQueryError> {
    let w: Vec<f64> =
        weights.iter().enumerate().map(|(r, &w)| if z >> r & 1 == 1 { w } else { 0.0 }).collect();
    let mut planner = Planner::new(model);
    planner.solve(&w)?;
    Ok(planner.solution().policy.clone())
}

/// The candidates of a subset, in increasing order.
pub fn members(z: Subset) -> Vec<usize> {
    (0..64).filter(|r| z >> r & 1 == 1).collect()
}
