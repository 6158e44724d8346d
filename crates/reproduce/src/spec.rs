//! What each figure measures: its cells (domain, setting, n, k) and its methods.

use evoi_rock::{RewardSetting, RockProtocol};

pub use evoi_methods::Method;

/// Sampling with N = 10 and N = 50 partitions, the paper's two baselines as the authors' code
/// runs them.
pub const SAMPLING_10: Method = Method::SAMPLING_10;
pub const SAMPLING_50: Method = Method::SAMPLING_50;
/// Our pool variant of Sampling with N = 10 and 50 subsets.
pub const SAMPLING_POOL_10: Method = Method::SAMPLING_POOL_10;
pub const SAMPLING_POOL_50: Method = Method::SAMPLING_POOL_50;

/// Every method a figure shows, in the order of the plots' colours. New methods go at the end:
/// a method's place fixes its seed ([`method_seed`]), except the pool variants', which draw
/// from the seeds of `sampling-10` and `sampling-50`.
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

/// A figure's domain, as the CSVs' `domain` column names it. The discriminants enter the
/// instance seeds, so a new domain goes at the end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Domain {
    /// Rock collection as the paper's text describes it (`rock`).
    Rock = 0,
    /// Driving (`driving`).
    Driving = 1,
    /// Rock collection as the paper authors' code builds it (`rock-authors`).
    RockAuthors = 2,
}

impl Domain {
    pub fn name(self) -> &'static str {
        match self {
            Domain::Rock => "rock",
            Domain::Driving => "driving",
            Domain::RockAuthors => "rock-authors",
        }
    }

    /// The rock protocol of a rock domain.
    pub fn rock_protocol(self) -> Option<RockProtocol> {
        match self {
            Domain::Rock => Some(RockProtocol::Paper),
            Domain::RockAuthors => Some(RockProtocol::Authors),
            Domain::Driving => None,
        }
    }
}

/// Which rock protocols the rock figures (3, 5, 6) are run under (`--protocol`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, clap::ValueEnum)]
pub enum Protocols {
    /// The paper's text (`docs/PROTOCOL.md`), the default.
    #[default]
    Paper,
    /// The paper authors' published code.
    Authors,
    /// Both, side by side.
    Both,
}

impl Protocols {
    /// The rock domains it runs, in order.
    pub fn rock_domains(self) -> &'static [Domain] {
        match self {
            Protocols::Paper => &[Domain::Rock],
            Protocols::Authors => &[Domain::RockAuthors],
            Protocols::Both => &[Domain::Rock, Domain::RockAuthors],
        }
    }

    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Protocols::Paper => "paper",
            Protocols::Authors => "authors",
            Protocols::Both => "both",
        }
    }
}

/// One data point of a figure, before trials.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct DataPoint {
    pub domain: Domain,
    pub setting: Option<RewardSetting>,
    pub n: usize,
    pub k: usize,
}

impl DataPoint {
    /// The setting as written in the CSVs: 1-3 for rock collection, `-` for driving.
    pub fn setting_label(&self) -> String {
        self.setting.map_or_else(|| "-".to_string(), |s| s.number().to_string())
    }
}

pub const FIGURES: [u8; 4] = [3, 5, 6, 7];

/// The methods a figure shows, in legend order.
pub fn methods(figure: u8) -> &'static [Method] {
    use Method::*;
    match figure {
        3 => &[
            Optimal,
            Greedy,
            GreedyMilp,
            GreedyQi,
            SAMPLING_10,
            SAMPLING_50,
            SAMPLING_POOL_10,
            SAMPLING_POOL_50,
        ],
        5 => &[Optimal, Greedy, GreedyQi, QueryProjection, BeliefChange, Disagreement, Random],
        6 => &[Optimal, Greedy, GreedyMilp, QueryProjection, BeliefChange, Disagreement, Random],
        7 => &[Optimal, Greedy, GreedyQi, QueryProjection, BeliefChange, Disagreement, Random],
        _ => &[],
    }
}

/// The cells of a figure under the paper's protocol, in the order of its CSVs.
pub fn cells(figure: u8) -> Vec<DataPoint> {
    cells_under(figure, Protocols::Paper)
}

/// The cells of a figure, its rock cells under each of `protocols`, in the order of its CSVs.
pub fn cells_under(figure: u8, protocols: Protocols) -> Vec<DataPoint> {
    let rock = |n, k| {
        protocols
            .rock_domains()
            .iter()
            .flat_map(move |&domain| RewardSetting::ALL.map(|s| DataPoint { domain, setting: Some(s), n, k }))
    };
    match figure {
        3 => rock(10, 2).collect(),
        5 | 6 => [(5, 2), (5, 3), (5, 4), (10, 2), (10, 5), (10, 8)]
            .into_iter()
            .flat_map(|(n, k)| rock(n, k))
            .collect(),
        7 => (2..=4).map(|k| DataPoint { domain: Domain::Driving, setting: None, n: 5, k }).collect(),
        _ => Vec::new(),
    }
}

/// SplitMix64: a seed mixer, so that nearby inputs give unrelated seeds.
pub use evoi_query::splitmix as mix;

/// The instance seed of a cell's trial: every method of the trial sees this instance.
pub fn instance_seed(base: u64, cell: &DataPoint, trial: usize) -> u64 {
    let setting = cell.setting.map_or(0, |s| s.number() as u64);
    let domain = cell.domain as u64;
    [domain, setting, cell.n as u64, cell.k as u64, trial as u64]
        .into_iter()
        .fold(mix(base), |acc, v| mix(acc ^ v))
}

/// The seed of a method's own random draws on an instance: for the figures' methods fixed by
/// their place in [`FIGURE_METHODS`], distinct per method otherwise. The one exception:
/// `sampling-pool-N` draws from the seed of `sampling-N`, the name it had before the authors'
/// partition Sampling took that name, so its rows are those of the earlier runs.
pub fn method_seed(instance: u64, method: Method) -> u64 {
    let method = match method {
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
