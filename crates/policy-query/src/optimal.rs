//! The exact optimal policy query: EUS of the best k-query is the maximum, over partitions of
//! the candidates into at most k blocks, of sum_blocks f(block) (Theorem 2 and the closed form
//! of EUS), found by a dynamic program over subsets in O(k 3^n) after the 2^n - 1 DP solves.

use evoi_query::{Belief, CandidateSet, QuerySize, RewardUncertainMdp};
use rayon::prelude::*;

use crate::subsets::SubsetTable;
use crate::{PolicyQuery, PolicyQueryError};

/// The partition dynamic program is run up to this many candidates (3^18 / 2 steps per level).
/// Above it, [`crate::best_known`] gives a query with a certified upper bound on the optimum.
pub const MAX_OPTIMAL_CANDIDATES: usize = 18;

/// The optimal query, its blocks and how long it took.
#[derive(Debug, Clone)]
pub struct OptimalQuery {
    /// The query (one policy per block) and its scores; EPU = EUS here.
    pub query: PolicyQuery,
    /// max over partitions of sum f(block).
    pub eus: f64,
}

/// The optimal k-response policy query under `belief`. It has fewer than k policies when no
/// further split of the candidates raises EUS.
pub fn optimal(
    model: &RewardUncertainMdp,
    belief: &Belief,
    k: QuerySize,
) -> Result<OptimalQuery, PolicyQueryError> {
    check_size(model.num_candidates())?;
    model.check_query(belief, k)?;
    let table = SubsetTable::build(model, belief)?;
    optimal_from_table(model, belief, &table, k)
}

/// [`optimal`] from a prebuilt subset table.
pub fn optimal_from_table(
    model: &RewardUncertainMdp,
    belief: &Belief,
    table: &SubsetTable,
    k: QuerySize,
) -> Result<OptimalQuery, PolicyQueryError> {
    check_size(table.num_candidates())?;
    table.check_matches(model, belief)?;
    let (eus, blocks) = best_partition(table, k.get());
    let policies = blocks.iter().map(|b| table.policy(model, b)).collect::<Result<Vec<_>, _>>()?;
    // Blocks whose mean rewards share an optimal policy ask it once.
    let mut query = PolicyQuery::score(model, belief, policies, blocks)?.distinct(model, belief)?;
    query.epu_upper_bound = Some(query.epu);
    Ok(OptimalQuery { query, eus })
}

fn check_size(n: usize) -> Result<(), PolicyQueryError> {
    if n > MAX_OPTIMAL_CANDIDATES {
        return Err(PolicyQueryError::TooManyCandidates {
            method: "the optimal query",
            n,
            max: MAX_OPTIMAL_CANDIDATES,
            instead: "the best-known query (greedy, then query iteration, with an upper bound)",
        });
    }
    Ok(())
}

/// max over partitions of all candidates into at most `k` blocks of sum f(block), and the
/// blocks in increasing order.
pub fn best_partition(table: &SubsetTable, k: usize) -> (f64, Vec<CandidateSet>) {
    let (total, blocks) = partition_masks(table.f_all(), table.full_mask(), k);
    (total, blocks.into_iter().map(|b| table.set_of(b)).collect())
}

/// The partition DP over masks.
///
/// g_1(S) = f(S); g_j(S) = max(g_{j-1}(S), max over T in S holding S's lowest member, T != S,
/// of f(T) + g_{j-1}(S \ T)). Ties keep the first candidate in a fixed order, so the result does
/// not depend on the thread count.
fn partition_masks(f: &[f64], full: u64, k: usize) -> (f64, Vec<u64>) {
    let count = full as usize + 1;
    let mut g = f.to_vec();
    // choice[j][S]: the block holding S's lowest member at level j + 2 (0: fewer blocks).
    let mut choice: Vec<Vec<u64>> = Vec::new();
    for level in 2..=k {
        let previous = &g;
        let last = level == k;
        let step = |s: usize| -> (f64, u64) {
            if s == 0 || (last && s != count - 1) {
                return (previous[s], 0);
            }
            let low = s & s.wrapping_neg();
            let rest = s ^ low;
            let (mut best, mut arg) = (previous[s], 0);
            // Proper subsets `sub` of `rest`, so that T = sub | low != S.
            let mut sub = (rest.wrapping_sub(1)) & rest;
            loop {
                if rest == 0 {
                    break;
                }
                let t = sub | low;
                let v = f[t] + previous[s ^ t];
                if v > best {
                    best = v;
                    arg = t as u64;
                }
                if sub == 0 {
                    break;
                }
                sub = (sub - 1) & rest;
            }
            (best, arg)
        };
        let (values, args): (Vec<f64>, Vec<u64>) = (0..count).into_par_iter().map(step).unzip();
        g = values;
        choice.push(args);
    }
    let total = g[count - 1];
    let mut blocks = Vec::new();
    let mut s = full;
    for level in (2..=k).rev() {
        let t = choice[level - 2][s as usize];
        if t != 0 {
            blocks.push(t);
            s ^= t;
        }
    }
    if s != 0 {
        blocks.push(s);
    }
    blocks.sort_unstable();
    (total, blocks)
}
