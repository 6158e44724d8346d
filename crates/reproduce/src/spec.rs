//! What each figure measures: its cells (domain, grid, setting, n, k), its methods, its trials
//! and its files.

use std::fmt;
use std::str::FromStr;

use evoi_methods::GreedyBackend;
use evoi_rock::{RewardSetting, RockProtocol};

pub use crate::seeds::{FIGURE_METHODS, instance_seed, method_seed, mix};
pub use evoi_methods::Method;

/// Sampling with N = 10 and N = 50 partitions, the paper's two baselines as the authors' code
/// runs them.
pub const SAMPLING_10: Method = Method::SAMPLING_10;
pub const SAMPLING_50: Method = Method::SAMPLING_50;
/// Our pool variant of Sampling with N = 10 and 50 subsets.
pub const SAMPLING_POOL_10: Method = Method::SAMPLING_POOL_10;
pub const SAMPLING_POOL_50: Method = Method::SAMPLING_POOL_50;

/// A figure: the paper's Figures 3, 5, 6 and 7, and our scaling figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Figure {
    /// Figure 3: greedy against the optimal query and Sampling (rock, n = 10, k = 2).
    Fig3,
    /// Figure 5: trajectory queries against policy queries, EVOI (rock).
    Fig5,
    /// Figure 6: the same methods' times (rock).
    Fig6,
    /// Figure 7: driving.
    Fig7,
    /// Ours, not the paper's: time and EVOI against n and the model's size.
    Scale,
    /// Ours, not the paper's: the query criteria of the field against EVOI-greedy, over rounds
    /// of simulated answers ([`crate::criteria`], which runs it rather than the cells below).
    Criteria,
}

/// Why a `--figures` entry names no figure.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownFigure(pub String);

impl fmt::Display for UnknownFigure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "unknown figure {:?}: expected some of 3, 5, 6, 7, scale and criteria", self.0)
    }
}

impl std::error::Error for UnknownFigure {}

impl Figure {
    /// The paper's figures, which a run makes unless told otherwise.
    pub const PAPER: [Figure; 4] = [Figure::Fig3, Figure::Fig5, Figure::Fig6, Figure::Fig7];
    /// Every figure.
    pub const ALL: [Figure; 6] =
        [Figure::Fig3, Figure::Fig5, Figure::Fig6, Figure::Fig7, Figure::Scale, Figure::Criteria];
    /// The figures whose quick configuration `--check` compares with `tests/golden`.
    pub const CHECKED: [Figure; 5] =
        [Figure::Fig3, Figure::Fig5, Figure::Fig6, Figure::Fig7, Figure::Criteria];

    /// Its name in `--figures` and in the CSVs' `figure` column.
    pub fn name(self) -> &'static str {
        match self {
            Figure::Fig3 => "3",
            Figure::Fig5 => "5",
            Figure::Fig6 => "6",
            Figure::Fig7 => "7",
            Figure::Scale => "scale",
            Figure::Criteria => "criteria",
        }
    }

    /// Its files are `{stem}_raw.csv`, `{stem}_summary.csv` and `{stem}.svg`.
    pub fn stem(self) -> String {
        match self {
            Figure::Scale => "scale".into(),
            Figure::Criteria => "criteria".into(),
            paper => format!("fig{}", paper.name()),
        }
    }

    /// Whether it is one of the paper's (whose claims go to `claims.md`).
    pub fn is_paper(self) -> bool {
        !matches!(self, Figure::Scale | Figure::Criteria)
    }

    /// Trials per cell unless `--trials` says otherwise (the criteria study: instances of rock
    /// collection and of driving).
    pub fn default_trials(self, quick: bool) -> usize {
        match (self, quick) {
            (Figure::Scale, true) => 1,
            (Figure::Scale, false) => 3,
            (Figure::Criteria, true) => 2,
            (Figure::Criteria, false) => crate::criteria::FULL_INSTANCES,
            (_, true) => 2,
            (_, false) => FULL_TRIALS,
        }
    }

    /// Whether its methods are timed one at a time on an otherwise idle pool, because time is
    /// what it shows against size.
    pub fn timed_alone(self) -> bool {
        self == Figure::Scale
    }

    /// The methods it shows, in legend order.
    pub fn methods(self) -> &'static [Variant] {
        match self {
            Figure::Fig3 => &FIG3_METHODS,
            Figure::Fig5 | Figure::Fig7 => &FIG5_METHODS,
            Figure::Fig6 => &FIG6_METHODS,
            Figure::Scale => &SCALE_METHODS,
            Figure::Criteria => &crate::criteria::VARIANTS,
        }
    }

    /// Whether `variant` runs at `cell` within the figure's time: every method of the paper's
    /// figures everywhere; in the scaling figure, enumeration of 2^n subsets up to n = 16, the
    /// cold MILP up to n = 10 and query projection up to n = 10,000 (about two minutes a query
    /// at 10^5 distinct optima).
    pub fn runs(self, cell: &DataPoint, variant: Variant) -> bool {
        match (self, variant.method, variant.backend) {
            (Figure::Scale, Method::Greedy, GreedyBackend::Enumeration) => cell.n <= 16,
            (Figure::Scale, Method::GreedyMilp, _) => cell.n <= 10,
            (Figure::Scale, Method::QueryProjection, _) => cell.n <= 10_000,
            _ => true,
        }
    }

    /// Its cells in the order of its CSVs, the rock cells under each of `protocols`, as many as
    /// `extent` says (none for the criteria study, whose sessions are not cells of one query).
    pub fn cells(self, protocols: Protocols, extent: Extent) -> Vec<DataPoint> {
        let rock = |n, k| {
            protocols.rock_domains().iter().flat_map(move |&domain| {
                RewardSetting::ALL.map(|s| DataPoint { domain, grid: None, setting: Some(s), n, k })
            })
        };
        match self {
            Figure::Fig3 => rock(10, 2).collect(),
            Figure::Fig5 | Figure::Fig6 => [(5, 2), (5, 3), (5, 4), (10, 2), (10, 5), (10, 8)]
                .into_iter()
                .flat_map(|(n, k)| rock(n, k))
                .collect(),
            Figure::Fig7 => (2..=4)
                .map(|k| DataPoint { domain: Domain::Driving, grid: None, setting: None, n: 5, k })
                .collect(),
            Figure::Scale => scale_cells(extent),
            Figure::Criteria => Vec::new(),
        }
    }
}

impl fmt::Display for Figure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Figure {
    type Err = UnknownFigure;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Figure::ALL.into_iter().find(|f| f.name() == s).ok_or_else(|| UnknownFigure(s.to_string()))
    }
}

/// Trials per cell of a full run of the paper's figures, as in the paper.
pub const FULL_TRIALS: usize = 40;

/// A method as a figure runs it: a registry method and the greedy backend it is given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Variant {
    pub method: Method,
    pub backend: GreedyBackend,
}

impl Variant {
    /// The method with the default backend, as a user runs it.
    pub const fn of(method: Method) -> Self {
        Self { method, backend: GreedyBackend::Auto }
    }

    /// Its name in the CSVs: the method's, followed by the backend when it is not `auto`
    /// (`greedy-ascent`).
    pub fn name(&self) -> String {
        match self.backend {
            GreedyBackend::Auto => self.method.name(),
            other => format!("{}-{}", self.method.name(), other.name()),
        }
    }
}

impl fmt::Display for Variant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

const fn of(m: Method) -> Variant {
    Variant::of(m)
}

/// Figure 3's methods: the policy queries and both variants of Sampling.
const FIG3_METHODS: [Variant; 8] = [
    of(Method::Optimal),
    of(Method::Greedy),
    of(Method::GreedyMilp),
    of(Method::GreedyQi),
    of(SAMPLING_10),
    of(SAMPLING_50),
    of(SAMPLING_POOL_10),
    of(SAMPLING_POOL_50),
];

/// Figures 5 and 7's methods: policy queries, query projection and the trajectory baselines.
const FIG5_METHODS: [Variant; 7] = [
    of(Method::Optimal),
    of(Method::Greedy),
    of(Method::GreedyQi),
    of(Method::QueryProjection),
    of(Method::BeliefChange),
    of(Method::Disagreement),
    of(Method::Random),
];

/// Figure 6's methods: Figure 5's with the paper's MILP greedy in place of greedy-qi.
const FIG6_METHODS: [Variant; 7] = {
    let mut methods = FIG5_METHODS;
    methods[2] = of(Method::GreedyMilp);
    methods
};

/// The scaling figure's methods: greedy with each step by enumeration and by the ascent, the
/// paper's cold MILP (whatever the backend), and best-known and query projection as a user
/// runs them.
const SCALE_METHODS: [Variant; 5] = [
    Variant { method: Method::Greedy, backend: GreedyBackend::Enumeration },
    Variant { method: Method::Greedy, backend: GreedyBackend::Ascent },
    of(Method::GreedyMilp),
    of(Method::BestKnown),
    of(Method::QueryProjection),
];

/// A figure's domain, as the CSVs' `domain` column names it. The discriminants enter the
/// paper's instance seeds, so a new domain goes at the end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Domain {
    /// Rock collection as the paper's text describes it (`rock`).
    Rock = 0,
    /// Driving (`driving`).
    Driving = 1,
    /// Rock collection as the paper authors' code builds it (`rock-authors`).
    RockAuthors = 2,
    /// Rock collection with rocks of [`FEATURES`] kinds and candidates sampled from a weight
    /// prior, on a grid of the cell's size (`rock-kinds`, the scaling figure).
    RockKinds = 3,
}

/// Rock kinds (features) of every scaling instance.
pub const FEATURES: usize = 20;

impl Domain {
    const ALL: [Domain; 4] = [Domain::Rock, Domain::Driving, Domain::RockAuthors, Domain::RockKinds];

    pub fn name(self) -> &'static str {
        match self {
            Domain::Rock => "rock",
            Domain::Driving => "driving",
            Domain::RockAuthors => "rock-authors",
            Domain::RockKinds => "rock-kinds",
        }
    }

    /// The domain of a name, as the CSVs write it.
    pub fn by_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|d| d.name() == name)
    }

    /// The rock protocol of one of the paper's rock domains.
    pub fn rock_protocol(self) -> Option<RockProtocol> {
        match self {
            Domain::Rock => Some(RockProtocol::Paper),
            Domain::RockAuthors => Some(RockProtocol::Authors),
            Domain::Driving | Domain::RockKinds => None,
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

/// The two series of the scaling figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Series {
    /// n varies on the 5 x 30 grid.
    Candidates,
    /// The grid grows at n = 100, k = 4.
    Size,
}

impl Series {
    pub fn name(self) -> &'static str {
        match self {
            Series::Candidates => "candidates",
            Series::Size => "size",
        }
    }
}

/// The grid of a scaling cell and the series it belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Grid {
    pub series: Series,
    pub width: usize,
    pub height: usize,
}

impl Grid {
    /// Cells of the grid.
    pub fn states(&self) -> usize {
        self.width * self.height
    }

    /// State-action pairs of the grid (3 moves per cell).
    pub fn pairs(&self) -> usize {
        3 * self.states()
    }
}

/// One data point of a figure, before trials.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct DataPoint {
    pub domain: Domain,
    /// The grid of a scaling cell; `None` where the domain fixes its grid.
    pub grid: Option<Grid>,
    pub setting: Option<RewardSetting>,
    pub n: usize,
    pub k: usize,
}

impl DataPoint {
    /// The setting as written in the CSVs: 1-3 for rock collection, `-` otherwise.
    pub fn setting_label(&self) -> String {
        self.setting.map_or_else(|| "-".to_string(), |s| s.number().to_string())
    }
}

/// How much of a figure a run computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Extent {
    /// CI's configuration: the scaling figure's small points only (n <= 50, k <= 4, grids up
    /// to 10^4 pairs).
    Quick,
    /// Every point of the committed figures.
    Standard,
    /// The standard points and the scaling figure's n = 10^6.
    Full,
}

/// The scaling figure's points: n in 5..=100,000 at k = 2, 4, 8 on 5 x 30 (and 10^6 in a full
/// run), and grids of 150 to 10^6 state-action pairs at n = 100, k = 4.
fn scale_cells(extent: Extent) -> Vec<DataPoint> {
    let quick = extent == Extent::Quick;
    let ns: &[usize] = match extent {
        Extent::Quick => &[5, 10, 20, 50],
        Extent::Standard => &[5, 10, 16, 20, 30, 50, 100, 300, 1000, 10_000, 100_000],
        Extent::Full => &[5, 10, 16, 20, 30, 50, 100, 300, 1000, 10_000, 100_000, 1_000_000],
    };
    let ks: &[usize] = if quick { &[2, 4] } else { &[2, 4, 8] };
    let grids: &[(usize, usize)] = if quick {
        &[(5, 10), (18, 19), (58, 58)]
    } else {
        &[(5, 10), (18, 19), (58, 58), (183, 183), (578, 577)]
    };
    let cell = |series, width, height, n, k| DataPoint {
        domain: Domain::RockKinds,
        grid: Some(Grid { series, width, height }),
        setting: None,
        n,
        k,
    };
    let mut out = Vec::new();
    for &n in ns {
        for &k in ks.iter().filter(|&&k| k <= n) {
            out.push(cell(Series::Candidates, 5, 30, n, k));
        }
    }
    for &(width, height) in grids {
        out.push(cell(Series::Size, width, height, 100, 4));
    }
    out
}
