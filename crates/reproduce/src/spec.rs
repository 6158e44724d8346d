//! What each figure measures: its cells (domain, setting, n, k) and its methods.

use evoi_rock::RewardSetting;

/// A query method of the evaluation, named as in the CSVs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Method {
    Optimal,
    Greedy,
    GreedyMilp,
    GreedyQi,
    Sampling10,
    Sampling50,
    QueryProjection,
    BeliefChange,
    Disagreement,
    Random,
}

impl Method {
    pub const ALL: [Method; 10] = [
        Method::Optimal,
        Method::Greedy,
        Method::GreedyMilp,
        Method::GreedyQi,
        Method::Sampling10,
        Method::Sampling50,
        Method::QueryProjection,
        Method::BeliefChange,
        Method::Disagreement,
        Method::Random,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Method::Optimal => "optimal",
            Method::Greedy => "greedy",
            Method::GreedyMilp => "greedy-milp",
            Method::GreedyQi => "greedy-qi",
            Method::Sampling10 => "sampling-10",
            Method::Sampling50 => "sampling-50",
            Method::QueryProjection => "query-projection",
            Method::BeliefChange => "belief-change",
            Method::Disagreement => "disagreement",
            Method::Random => "random",
        }
    }

    pub fn from_name(name: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == name)
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Domain {
    Rock,
    Driving,
}

impl Domain {
    pub fn name(self) -> &'static str {
        match self {
            Domain::Rock => "rock",
            Domain::Driving => "driving",
        }
    }
}

/// One data point of a figure, before trials.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Cell {
    pub domain: Domain,
    pub setting: Option<RewardSetting>,
    pub n: usize,
    pub k: usize,
}

impl Cell {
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
        3 => &[Optimal, Greedy, GreedyMilp, GreedyQi, Sampling10, Sampling50],
        5 => &[Optimal, Greedy, GreedyQi, QueryProjection, BeliefChange, Disagreement, Random],
        6 => &[Optimal, Greedy, GreedyMilp, QueryProjection, BeliefChange, Disagreement, Random],
        7 => &[Optimal, Greedy, GreedyQi, QueryProjection, BeliefChange, Disagreement, Random],
        _ => &[],
    }
}

/// The cells of a figure, in the order of its CSVs.
pub fn cells(figure: u8) -> Vec<Cell> {
    let rock = |n, k| RewardSetting::ALL.map(|s| Cell { domain: Domain::Rock, setting: Some(s), n, k });
    match figure {
        3 => rock(10, 2).to_vec(),
        5 | 6 => [(5, 2), (5, 3), (5, 4), (10, 2), (10, 5), (10, 8)]
            .into_iter()
            .flat_map(|(n, k)| rock(n, k))
            .collect(),
        7 => (2..=4).map(|k| Cell { domain: Domain::Driving, setting: None, n: 5, k }).collect(),
        _ => Vec::new(),
    }
}

/// SplitMix64: a seed mixer, so that nearby inputs give unrelated seeds.
pub fn mix(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}

/// The instance seed of a cell's trial: every method of the trial sees this instance.
pub fn instance_seed(base: u64, cell: &Cell, trial: usize) -> u64 {
    let setting = cell.setting.map_or(0, |s| s.number() as u64);
    let domain = cell.domain as u64;
    [domain, setting, cell.n as u64, cell.k as u64, trial as u64]
        .into_iter()
        .fold(mix(base), |acc, v| mix(acc ^ v))
}

/// The seed of a method's own random draws on an instance.
pub fn method_seed(instance: u64, method: Method) -> u64 {
    mix(instance ^ (method as u64 + 1))
}
