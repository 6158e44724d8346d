//! The paper's Sampling baseline (APRIL-like): the policies optimal for the mean rewards of N
//! random subsets of candidates, and the k of them with the largest EUS.

use evoi_query::{Belief, CandidateSet, QuerySize, RewardUncertainMdp, ValueMatrix, eus_noiseless};
use rand::RngExt;

use crate::subsets::subset_policy;
use crate::{PolicyQuery, PolicyQueryError};

/// Above this many k-sets of sampled policies, the best set is chosen greedily instead of
/// exhaustively.
pub const MAX_EXHAUSTIVE_SETS: u64 = 200_000;

/// Samples `samples` subsets uniformly among the 2^n - 1 non-empty ones (seeded: one draw of a
/// mask for n <= 63, one fair coin per candidate, redrawn while empty, above), solves each,
/// and returns the k-set of distinct sampled policies of largest EUS (exhaustively when there are
/// at most [`MAX_EXHAUSTIVE_SETS`] sets, else greedily).
pub fn sampling<R: rand::Rng>(
    model: &RewardUncertainMdp,
    belief: &Belief,
    k: QuerySize,
    samples: usize,
    rng: &mut R,
) -> Result<PolicyQuery, PolicyQueryError> {
    if samples == 0 {
        return Err(PolicyQueryError::NoSamples);
    }
    model.check_query(belief, k)?;
    let n = model.num_candidates();
    let mut pool: Vec<(CandidateSet, evoi_mdp::Policy, Vec<f64>)> = Vec::new();
    for _ in 0..samples {
        let z = if n <= 63 {
            CandidateSet::from_mask(n, rng.random_range(1..(1u64 << n)))?
        } else {
            loop {
                let members: Vec<usize> = (0..n).filter(|_| rng.random::<bool>()).collect();
                if !members.is_empty() {
                    break CandidateSet::from_members(n, members)?;
                }
            }
        };
        let policy = subset_policy(model, belief.probabilities(), &z)?;
        if pool.iter().any(|(_, p, _)| *p == policy) {
            continue;
        }
        let values = model.values(&policy)?;
        pool.push((z, policy, values));
    }
    let size = k.get().min(pool.len());
    let eus_of = |set: &[usize]| -> Result<f64, PolicyQueryError> {
        let cols: Vec<Vec<f64>> = set.iter().map(|&i| pool[i].2.clone()).collect();
        Ok(eus_noiseless(belief, &ValueMatrix::from_columns(n, &cols)?)?)
    };
    let chosen = if binomial(pool.len() as u64, size as u64) <= MAX_EXHAUSTIVE_SETS {
        let mut best: (f64, Vec<usize>) = (f64::NEG_INFINITY, Vec::new());
        let mut set: Vec<usize> = (0..size).collect();
        loop {
            let e = eus_of(&set)?;
            if e > best.0 {
                best = (e, set.clone());
            }
            if !next_combination(&mut set, pool.len()) {
                break;
            }
        }
        best.1
    } else {
        let mut set: Vec<usize> = Vec::new();
        while set.len() < size {
            let mut best = (f64::NEG_INFINITY, 0);
            for i in (0..pool.len()).filter(|i| !set.contains(i)) {
                let mut trial = set.clone();
                trial.push(i);
                let e = eus_of(&trial)?;
                if e > best.0 {
                    best = (e, i);
                }
            }
            set.push(best.1);
        }
        set
    };
    let policies = chosen.iter().map(|&i| pool[i].1.clone()).collect();
    let subsets = chosen.iter().map(|&i| pool[i].0.clone()).collect();
    PolicyQuery::score(model, belief, policies, subsets)
}

fn binomial(n: u64, k: u64) -> u64 {
    (0..k).fold(1u64, |acc, i| acc.saturating_mul(n - i) / (i + 1))
}

/// Advances a sorted k-combination of 0..n in lexicographic order; false after the last.
fn next_combination(set: &mut [usize], n: usize) -> bool {
    let k = set.len();
    for i in (0..k).rev() {
        if set[i] < n - k + i {
            set[i] += 1;
            for j in i + 1..k {
                set[j] = set[j - 1] + 1;
            }
            return true;
        }
    }
    false
}
