//! The seeds of the figures' instances and of each method's own draws: a function of the base
//! seed, the cell, the trial and the method only, so that any thread count, resume or subset
//! of figures gives the same rows.

use crate::spec::{
    DataPoint, Figure, Method, SAMPLING_10, SAMPLING_50, SAMPLING_POOL_10, SAMPLING_POOL_50, Variant,
};

/// SplitMix64: a seed mixer, so that nearby inputs give unrelated seeds.
pub use evoi_query::splitmix as mix;

/// Every method the paper's figures show, in the order of the plots' colours. New methods go
/// at the end: a method's place fixes its seed ([`method_seed`]), except the pool variants',
/// which draw from the seeds of `sampling-10` and `sampling-50`.
pub const FIGURE_METHODS: [Method; 12] = [
    Method::Optimal,
    Method::Greedy,
    Method::GreedyMilp,
    Method::GreedyQi,
    SAMPLING_10,
    SAMPLING_50,
    Method::QueryProjection,
    Method::BeliefChange,
    Method::Disagreement,
    Method::Random,
    SAMPLING_POOL_10,
    SAMPLING_POOL_50,
];

/// The instance seed of a cell's trial: every method of the trial sees this instance.
pub fn instance_seed(base: u64, cell: &DataPoint, trial: usize) -> u64 {
    match cell.grid {
        None => {
            let setting = cell.setting.map_or(0, |s| s.number() as u64);
            [cell.domain as u64, setting, cell.n as u64, cell.k as u64, trial as u64]
                .into_iter()
                .fold(mix(base), |acc, v| mix(acc ^ v))
        }
        // The scaling figure's cells, seeded as they were when the figure had its own code.
        Some(g) => {
            [g.series as u64, g.width as u64, g.height as u64, cell.n as u64, cell.k as u64, trial as u64]
                .into_iter()
                .fold(mix(base ^ 0x5ca1e), |acc, v| mix(acc ^ v))
        }
    }
}

/// The seed of a method's own random draws on an instance. In the scaling figure, fixed by
/// the method's place in that figure's legend. Elsewhere, fixed by the method's place in
/// [`FIGURE_METHODS`] and distinct per method for the others; `sampling-pool-N` draws from
/// the seed of `sampling-N`, the name it had before the authors' partition Sampling took that
/// name, so that its rows are those of the earlier runs.
pub fn method_seed(instance: u64, cell: &DataPoint, variant: Variant) -> u64 {
    if cell.grid.is_some()
        && let Some(i) = Figure::Scale.methods().iter().position(|&v| v == variant)
    {
        return mix(instance ^ i as u64);
    }
    let method = match variant.method {
        Method::SamplingPool(n) => Method::Sampling(n),
        other => other,
    };
    let index = match FIGURE_METHODS.iter().position(|&m| m == method) {
        Some(i) => i as u64,
        None => match method {
            Method::Sampling(n) => 1000 + n.get() as u64,
            other => {
                100 + other.name().bytes().fold(0u64, |h, b| h.wrapping_mul(31).wrapping_add(u64::from(b)))
            }
        },
    };
    mix(instance ^ (index + 1))
}
