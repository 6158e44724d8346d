//! The set-partition dual bound on the optimal query's EUS, minimised over baselines by column
//! generation.
//!
//! For any baseline b (one value per candidate), every query O of at most k policies has
//! EUS(O) <= L(b) = sum_r psi_r b_r + k U(b), where U(b) = max_x sum_r psi_r max(V_r(x) - b_r, 0)
//! is the best gain of one greedy step against b: the candidates choosing each option form a
//! block Z, and the block's share of EUS exceeds sum_{r in Z} psi_r b_r by at most U(b). L is
//! convex in b; its minimum is the LP relaxation of the set partitioning whose optimum is
//! Theorem 2's optimal query, and at b = a query's own values it is the submodular bound.
//!
//! The search keeps a pool of policies' value vectors, minimises L over the pool (U replaced by
//! the pool's best gain, which can only lower it) by projected subgradient descent, and prices
//! the baseline reached: the pricer bounds U there, so L(b) with that bound is an upper bound
//! on the optimum whatever the pool, and the policy the pricer found joins the pool.

use evoi_query::{QueryError, QuerySize};

use crate::ascent::gain_of;
use crate::tolerance::Tolerances;
use crate::{PolicyQueryError, SubsetTable};

/// The most rounds (pricings) of the search.
pub(crate) const DUAL_ROUNDS: usize = 64;

/// The most subgradient steps per round, and the most pool-gain terms (one per candidate and
/// pool policy) they may evaluate in all.
const DESCENT_STEPS: usize = 2_000;
const DESCENT_WORK: usize = 50_000_000;

/// A pricing of a baseline b.
pub(crate) struct Priced {
    /// An upper bound on U(b).
    pub upper: f64,
    /// The gain of the best policy the pricer found, with its values.
    pub found: Option<(f64, Vec<f64>)>,
}

/// What the query's construction knows when the search starts.
pub(crate) struct DualStart<'a> {
    /// The belief's weights psi.
    pub weights: &'a [f64],
    /// The options asked at most.
    pub k: usize,
    /// The EUS of the query found: a lower bound on the optimum, and the descent's target.
    pub eus: f64,
    /// The query's best value for each candidate: the first baseline.
    pub best: &'a [f64],
    /// Each candidate's best value over all policies: no baseline above it can help.
    pub max: &'a [f64],
    /// Value vectors of policies known (the query's options first).
    pub pool: Vec<Vec<f64>>,
}

/// min over the baselines priced of sum_r psi_r b_r + k U(b): an upper bound on the EUS of
/// every query of at most k options. The first baseline is the query's own values, so the
/// bound is never above the submodular bound at the query when the pricer is exact.
pub(crate) fn partition_dual_bound(
    start: DualStart<'_>,
    tol: &Tolerances,
    mut price: impl FnMut(&[f64]) -> Result<Priced, PolicyQueryError>,
) -> Result<f64, PolicyQueryError> {
    let DualStart { weights: w, k, eus, best, max, mut pool } = start;
    let n = w.len();
    // Below every pooled policy's value a baseline only costs (each unit lower adds k units
    // of gain for one unit less of sum psi_r b_r), so the descent stays above it.
    let mut lo: Vec<f64> = (0..n).map(|r| pool.iter().map(|p| p[r]).fold(max[r], f64::min)).collect();
    let mut b: Vec<f64> = best.to_vec();
    let mut bound = f64::INFINITY;
    for round in 0..DUAL_ROUNDS {
        if round > 0 {
            b = descend(&pool, w, k, eus, &lo, max, b);
        }
        let priced = price(&b)?;
        let at_b = w.iter().zip(&b).map(|(w, b)| w * b).sum::<f64>() + k as f64 * priced.upper;
        bound = bound.min(at_b);
        let pooled = pool.iter().map(|p| gain_of(p, &b, w)).fold(0.0, f64::max);
        match priced.found {
            // A policy better than the pool's at b: the descent will leave b.
            Some((gain, values)) if gain > pooled + tol.gain(pooled) => {
                for (l, v) in lo.iter_mut().zip(&values) {
                    *l = l.min(*v);
                }
                pool.push(values);
            }
            _ if round > 0 => break,
            _ => {}
        }
        if bound <= eus + tol.gain(eus) {
            break;
        }
    }
    Ok(bound)
}

/// An upper bound on the EUS of every query of at most `k` options under the table's belief:
/// the set-partition dual, priced exactly by the table (U(b) is the best score
/// f(Z) - sum_{r in Z} psi_r b_r over the sets Z), starting from a query whose options have the
/// values `columns` (each a value per candidate; none stands for the belief's optimal policy
/// alone). The bound holds whatever the columns; with at most k of them it is never above the
/// submodular bound at that query. On the paper's rock instances with n = 16 and 10 seeds,
/// the certified fraction it gives exact greedy was within 0.0012 of the true fraction at
/// k = 3 and equal to it at k = 4 (`crates/methods/tests/certified.rs` asserts a mean gap
/// below 0.01 over 6 seeds).
pub fn table_dual_bound(
    table: &SubsetTable,
    k: QuerySize,
    columns: &[Vec<f64>],
) -> Result<f64, PolicyQueryError> {
    let w = table.weights();
    let n = table.num_candidates();
    if let Some(c) = columns.iter().find(|c| c.len() != n) {
        return Err(QueryError::Dimension { what: "option values", got: c.len(), expected: n }.into());
    }
    let (max, scales) = table.ranges();
    table_dual_bound_with(table, k, columns, &max, &Tolerances::new(&scales, w))
}

/// [`table_dual_bound`] given the table's V*_r (`max`) and tolerances, which greedy has
/// already read from it.
pub(crate) fn table_dual_bound_with(
    table: &SubsetTable,
    k: QuerySize,
    columns: &[Vec<f64>],
    max: &[f64],
    tol: &Tolerances,
) -> Result<f64, PolicyQueryError> {
    let w = table.weights();
    let n = table.num_candidates();
    let pool = if columns.is_empty() {
        vec![table.values_of_mask(table.full_mask()).to_vec()]
    } else {
        columns.to_vec()
    };
    let best: Vec<f64> =
        (0..n).map(|r| pool.iter().map(|c| c[r]).fold(f64::NEG_INFINITY, f64::max)).collect();
    let eus: f64 = w.iter().zip(&best).map(|(w, b)| w * b).sum();
    let start = DualStart { weights: w, k: k.get(), eus, best: &best, max, pool };
    partition_dual_bound(start, tol, |b| {
        let scores = table.scores(b);
        let (z, top) =
            scores.iter().enumerate().fold((0, 0.0), |acc, (i, &v)| if v > acc.1 { (i + 1, v) } else { acc });
        let found = (z > 0).then(|| {
            let values = table.values_of_mask(z as u64).to_vec();
            (gain_of(&values, b, w), values)
        });
        Ok(Priced { upper: top, found })
    })
}

/// Projected subgradient descent on L_pool(b) = sum_r psi_r b_r + k max_{p in pool} g_p(b)
/// over the box [lo, hi], from `b`, in the variables psi_r b_r: Polyak steps towards `target`
/// (at most the minimum), halved whenever 20 steps pass without a new best. Returns the best
/// baseline met.
fn descend(
    pool: &[Vec<f64>],
    w: &[f64],
    k: usize,
    target: f64,
    lo: &[f64],
    hi: &[f64],
    mut b: Vec<f64>,
) -> Vec<f64> {
    let n = w.len();
    let k = k as f64;
    let steps = DESCENT_STEPS.min(DESCENT_WORK / (pool.len() * n).max(1));
    let mut best = (f64::INFINITY, b.clone());
    let (mut scale, mut stale) = (1.0, 0);
    for _ in 0..steps {
        let (top, arg) = pool
            .iter()
            .enumerate()
            .map(|(i, p)| (gain_of(p, &b, w), i))
            .fold((0.0, None), |acc, (g, i)| if g > acc.0 { (g, Some(i)) } else { acc });
        let value: f64 = w.iter().zip(&b).map(|(w, b)| w * b).sum::<f64>() + k * top;
        if value < best.0 {
            (best.0, stale) = (value, 0);
            best.1.clone_from(&b);
        } else {
            stale += 1;
            if stale == 20 {
                (scale, stale) = (scale / 2.0, 0);
            }
        }
        // The subgradient in lambda_r = psi_r b_r: 1 - k [r gains under the pool's best].
        let grad: Vec<f64> = (0..n)
            .map(|r| match arg {
                _ if w[r] <= 0.0 => 0.0,
                Some(i) if pool[i][r] > b[r] => 1.0 - k,
                _ => 1.0,
            })
            .collect();
        let norm: f64 = grad.iter().map(|g| g * g).sum();
        if norm == 0.0 || value <= target || scale < 1e-12 {
            break;
        }
        let step = scale * (value - target) / norm;
        for r in (0..n).filter(|&r| w[r] > 0.0) {
            b[r] = (b[r] - step * grad[r] / w[r]).clamp(lo[r], hi[r]);
        }
    }
    best.1
}
