//! The Sampling baselines: the authors' (N random partitions of the candidates into k blocks,
//! each block asking its mean-reward policy) and our pool variant (the best k of N sampled
//! subsets' policies).

use std::collections::BTreeMap;

use evoi_mdp::Policy;
use evoi_query::{Belief, CandidateSet, QuerySize, RewardUncertainMdp, ValueMatrix, eus_noiseless};
use rand::RngExt;
use rayon::prelude::*;

use crate::subsets::subset_policy;
use crate::{PolicyQuery, PolicyQueryError};

/// Most samples either Sampling baseline draws (partitions or subsets): about 30 MB of
/// partitions, and one solve per distinct block or subset.
pub const MAX_SAMPLING_SAMPLES: usize = 100_000;

/// 1 to [`MAX_SAMPLING_SAMPLES`] samples: the count either Sampling baseline accepts.
pub fn check_samples(samples: usize) -> Result<(), PolicyQueryError> {
    match samples {
        0 => Err(PolicyQueryError::NoSamples),
        s if s > MAX_SAMPLING_SAMPLES => {
            Err(PolicyQueryError::TooManySamples { samples, max: MAX_SAMPLING_SAMPLES })
        }
        _ => Ok(()),
    }
}

/// The authors' Sampling baseline (APRIL-like), generalised from 2 to k blocks. It draws
/// `samples` partitions of the candidates: for each partition in turn, candidate 0, 1, ..., n - 1
/// each goes to one of the k blocks uniformly (one `random_range(0..k)` draw each). Every
/// non-empty block is solved for its (belief-weighted) mean reward, and the partition whose
/// policies have the largest EUS is asked; ties (equal EUS to the last bit) go to the earliest
/// partition drawn. Blocks whose
/// policies coincide are asked as one option, with the union of the blocks as its subset (a
/// policy optimal for two disjoint blocks is optimal for their union), so the query can have
/// fewer than k options.
///
/// Every draw happens before any solve, and each distinct block is solved once, in parallel:
/// the query does not depend on the thread count.
pub fn sampling<R: rand::Rng>(
    model: &RewardUncertainMdp,
    belief: &Belief,
    k: QuerySize,
    samples: usize,
    rng: &mut R,
) -> Result<PolicyQuery, PolicyQueryError> {
    check_samples(samples)?;
    model.check_query(belief, k)?;
    let (n, blocks) = (model.num_candidates(), k.get());
    let partitions: Vec<Vec<usize>> =
        (0..samples).map(|_| (0..n).map(|_| rng.random_range(0..blocks)).collect()).collect();
    // The non-empty blocks of each partition, in block order.
    let partition_sets: Vec<Vec<CandidateSet>> = partitions
        .iter()
        .map(|block_of| {
            (0..blocks)
                .map(|b| CandidateSet::from_fn(n, |r| block_of[r] == b))
                .filter(|z| !z.is_empty())
                .collect()
        })
        .collect();
    let mut distinct: BTreeMap<CandidateSet, usize> = BTreeMap::new();
    for z in partition_sets.iter().flatten() {
        let next = distinct.len();
        distinct.entry(z.clone()).or_insert(next);
    }
    let mut order: Vec<(&CandidateSet, usize)> = distinct.iter().map(|(z, &i)| (z, i)).collect();
    order.sort_by_key(|&(_, i)| i);
    let solved: Vec<(Policy, Vec<f64>)> = order
        .par_iter()
        .map(|&(z, _)| -> Result<(Policy, Vec<f64>), PolicyQueryError> {
            let policy = subset_policy(model, belief.probabilities(), z)?;
            let values = model.values(&policy)?;
            Ok((policy, values))
        })
        .collect::<Result<_, _>>()?;
    let mut best: Option<(f64, usize)> = None;
    for (p, sets) in partition_sets.iter().enumerate() {
        let cols: Vec<Vec<f64>> = sets.iter().map(|z| solved[distinct[z]].1.clone()).collect();
        let eus = eus_noiseless(belief, &ValueMatrix::from_columns(n, &cols)?)?;
        if best.is_none_or(|(e, _)| eus > e) {
            best = Some((eus, p));
        }
    }
    let Some((_, chosen)) = best else { return Err(PolicyQueryError::NoSamples) };
    let chosen_sets = &partition_sets[chosen];
    let policies: Vec<Policy> = chosen_sets.iter().map(|z| solved[distinct[z]].0.clone()).collect();
    PolicyQuery::score(model, belief, policies, chosen_sets.clone())?.distinct(model, belief)
}

/// Above this many k-sets of sampled policies, the best set is chosen greedily instead of
/// exhaustively.
pub const MAX_EXHAUSTIVE_SETS: u64 = 200_000;

/// Our pool variant of Sampling (`sampling-pool-N`), a search over C(N, k) sets of policies
/// where the authors' covers N (on the rock instances it still does worse, its subsets' policies
/// being less complementary than a partition's blocks'):
/// samples `samples` subsets uniformly among the 2^n - 1 non-empty ones (seeded: one draw of a
/// mask for n <= 63, one fair coin per candidate, redrawn while empty, above), solves each,
/// and returns the k-set of distinct sampled policies of largest EUS (exhaustively when there are
/// at most [`MAX_EXHAUSTIVE_SETS`] sets, else greedily).
pub fn sampling_pool<R: rand::Rng>(
    model: &RewardUncertainMdp,
    belief: &Belief,
    k: QuerySize,
    samples: usize,
    rng: &mut R,
) -> Result<PolicyQuery, PolicyQueryError> {
    check_samples(samples)?;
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
