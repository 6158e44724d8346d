//! The rock collection domain of the paper (Figures 3, 5, 6), as `docs/PROTOCOL.md`
//! specifies it: a 5 x 30 northward grid with noise 0.05, m = 4n rocks in rows 0..28 partitioned
//! into n groups, and candidate i rewarding its own group and penalising every other rock.
//!
//! ```
//! use evoi_rock::{RewardSetting, RockConfig};
//! // The paper's instance with n = 4 candidates: m = 4n rocks on the 5 x 30 grid.
//! let rock = RockConfig::paper(4, RewardSetting::One).generate(2017).unwrap();
//! assert_eq!(rock.model.num_candidates(), 4);
//! assert_eq!(rock.rocks.len(), 16);
//! assert_eq!(rock.model.mdp().num_states(), 5 * 30);
//! ```

mod kinds;

pub use kinds::{RockKindsConfig, RockKindsInstance};

use evoi_domain::Domain;
use evoi_grid::{Cell, Geometry, GridError, GridSpec, NoiseRule, render_panels};
use evoi_mdp::Reward;
use evoi_query::{Belief, QueryError, RewardUncertainMdp};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Errors in a rock collection configuration.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RockError {
    /// The instance as a domain (it cannot fail for a valid instance).
    #[error(transparent)]
    Domain(#[from] evoi_domain::DomainError),
    /// No candidates.
    #[error("rock collection needs at least one reward candidate")]
    NoCandidates,
    /// Rocks that cannot be split evenly among the candidates.
    #[error("{rocks} rocks cannot be partitioned into {candidates} groups of equal size")]
    UnevenPartition {
        /// Number of rocks.
        rocks: usize,
        /// Number of candidates.
        candidates: usize,
    },
    /// More rocks than cells in the rows that may hold rocks.
    #[error("{rocks} rocks do not fit in the {cells} non-terminal cells")]
    TooManyRocks {
        /// Number of rocks.
        rocks: usize,
        /// Cells available.
        cells: usize,
    },
    /// More bonus rocks per candidate than rocks.
    #[error("{per_candidate} bonus rocks per candidate but only {rocks} rocks")]
    TooManyBonusRocks {
        /// Bonus rocks asked for each candidate.
        per_candidate: usize,
        /// Rocks on the grid.
        rocks: usize,
    },
    /// A positive-value list whose length is not the number of candidates.
    #[error("{got} positive values given for {expected} candidates")]
    PositiveValues {
        /// Values given.
        got: usize,
        /// Candidates.
        expected: usize,
    },
    /// A reward value that is not finite.
    #[error("{what} = {value}: expected a finite number")]
    NotFinite {
        /// Which value.
        what: &'static str,
        /// The value.
        value: f64,
    },
    /// Rock kinds, density or weight spread out of range.
    #[error(
        "rock kinds: expected at least 1 kind (got {kinds}), a density in [0, 1] (got {density}) and sd >= 0 (got {sd})"
    )]
    Kinds {
        /// Kinds asked for.
        kinds: usize,
        /// Density asked for.
        density: f64,
        /// Standard deviation asked for.
        sd: f64,
    },
    /// An invalid grid.
    #[error(transparent)]
    Grid(#[from] GridError),
    /// An invalid reward-uncertain model.
    #[error(transparent)]
    Query(#[from] QueryError),
}

/// The positive reward of each candidate's own rocks (paper, "reward settings").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum RewardSetting {
    /// #1: 1 for every candidate.
    One,
    /// #2: 2 for the first floor(n/2) candidates, 1 for the rest.
    HalfTwo,
    /// #3: 5 for the first candidate, 1 for the rest.
    OneFive,
}

impl RewardSetting {
    /// All three, in the paper's order.
    pub const ALL: [RewardSetting; 3] = [RewardSetting::One, RewardSetting::HalfTwo, RewardSetting::OneFive];

    /// The setting's number in the paper (1, 2 or 3).
    pub fn number(self) -> u8 {
        match self {
            Self::One => 1,
            Self::HalfTwo => 2,
            Self::OneFive => 3,
        }
    }

    /// The setting with the paper's number.
    pub fn from_number(number: u8) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.number() == number)
    }

    /// The positive value of each of `n` candidates.
    pub fn positive_values(self, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| match self {
                Self::One => 1.0,
                Self::HalfTwo if i < n / 2 => 2.0,
                Self::HalfTwo => 1.0,
                Self::OneFive if i == 0 => 5.0,
                Self::OneFive => 1.0,
            })
            .collect()
    }
}

/// Every parameter of the domain; [`RockConfig::default`] is the paper's n = 5 setting #1.
#[derive(Debug, Clone, PartialEq)]
pub struct RockConfig {
    /// Columns (5).
    pub width: usize,
    /// Rows (30); the top row is terminal and holds no rocks.
    pub height: usize,
    /// Start cell ((2, 0)).
    pub start: Cell,
    /// Action noise (0.05).
    pub noise: f64,
    /// How the noise spreads: the paper's text makes a uniformly random move with probability
    /// `noise`; the authors' code gives `noise` to each other reachable cell.
    pub noise_rule: NoiseRule,
    /// Number of candidates n (5).
    pub candidates: usize,
    /// Number of rocks m; `None` is 4n.
    pub rocks: Option<usize>,
    /// Positive values by setting.
    pub setting: RewardSetting,
    /// Overrides the setting's positive values, one per candidate.
    pub positive: Option<Vec<f64>>,
    /// The value of every other candidate's rock (-1).
    pub negative: f64,
    /// How each candidate's own rocks are chosen.
    pub bonus: BonusRocks,
}

/// How the rocks a candidate rewards are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BonusRocks {
    /// The paper's text: the m rocks are split into n disjoint groups of m / n.
    Partition,
    /// Each candidate draws its own `per_candidate` rocks uniformly without replacement, so
    /// the sets may overlap: any n fits on any grid (the scaling runs use it).
    Independent {
        /// Rocks each candidate rewards.
        per_candidate: usize,
    },
}

impl Default for RockConfig {
    fn default() -> Self {
        Self {
            width: 5,
            height: 30,
            start: Cell::new(2, 0),
            noise: 0.05,
            noise_rule: NoiseRule::UniformMove,
            candidates: 5,
            rocks: None,
            setting: RewardSetting::One,
            positive: None,
            negative: -1.0,
            bonus: BonusRocks::Partition,
        }
    }
}

/// Which description of the rock domain to follow.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub enum RockProtocol {
    /// The paper's text (`docs/PROTOCOL.md`): start at (2, 0), a uniformly random move with
    /// probability 0.05, the rocks partitioned into n disjoint groups.
    #[default]
    Paper,
    /// The paper authors' published code: start at (0, 0), noise 0.05 to each other reachable
    /// cell (0.9 / 0.05 / 0.05 inside, 0.95 / 0.05 on the border columns), and each candidate
    /// drawing its own m / n bonus rocks independently, so that bonus sets overlap.
    Authors,
}

/// A generated instance: the model, its grid, the rocks and which candidate owns each.
#[derive(Debug, Clone)]
pub struct RockInstance {
    /// The reward-uncertain MDP with a uniform prior.
    pub model: RewardUncertainMdp,
    /// Cells and distances.
    pub geometry: Geometry,
    /// Rock cells.
    pub rocks: Vec<Cell>,
    /// `owner[i]` is the candidate that rewards rock i (with [`BonusRocks::Partition`]; with
    /// independent bonus sets, the lowest candidate that rewards it, or `usize::MAX`).
    pub owner: Vec<usize>,
    /// `bonus[i]`: the rocks candidate i rewards, in increasing order.
    pub bonus: Vec<Vec<usize>>,
    /// Each candidate's positive value.
    pub positive: Vec<f64>,
    /// The value of other candidates' rocks.
    pub negative: f64,
}

/// What a rock instance placed besides its model: the rocks and who values them.
#[derive(Debug, Clone, PartialEq)]
pub struct RockLayout {
    /// Rock cells.
    pub rocks: Vec<Cell>,
    /// `owner[i]`: as [`RockInstance::owner`].
    pub owner: Vec<usize>,
    /// `bonus[i]`: the rocks candidate i rewards, in increasing order.
    pub bonus: Vec<Vec<usize>>,
    /// Each candidate's positive value.
    pub positive: Vec<f64>,
    /// The value of other candidates' rocks.
    pub negative: f64,
}

impl RockConfig {
    /// The paper's configuration for n candidates and a setting.
    pub fn paper(candidates: usize, setting: RewardSetting) -> Self {
        Self { candidates, setting, ..Self::default() }
    }

    /// The paper authors' code's configuration for n candidates and a setting
    /// ([`RockProtocol::Authors`]): m = 4n rocks anywhere below the top row, as in the paper's
    /// configuration, and 4 = m / n bonus rocks per candidate drawn independently.
    pub fn authors(candidates: usize, setting: RewardSetting) -> Self {
        Self {
            start: Cell::new(0, 0),
            noise_rule: NoiseRule::PerReachableCell,
            bonus: BonusRocks::Independent { per_candidate: 4 },
            ..Self::paper(candidates, setting)
        }
    }

    /// The configuration of a protocol.
    pub fn with_protocol(protocol: RockProtocol, candidates: usize, setting: RewardSetting) -> Self {
        match protocol {
            RockProtocol::Paper => Self::paper(candidates, setting),
            RockProtocol::Authors => Self::authors(candidates, setting),
        }
    }

    /// The scaling runs' configuration for n candidates on the paper's grid: the paper's
    /// partition of m = 4n rocks while they fit in the 145 rock cells (n <= 36), and above that
    /// a rock on every one of those cells with 4 bonus rocks drawn independently per candidate.
    pub fn scaling(candidates: usize, setting: RewardSetting) -> Self {
        let paper = Self::paper(candidates, setting);
        let cells = paper.width * (paper.height - 1);
        if 4 * candidates <= cells {
            paper
        } else {
            Self { rocks: Some(cells), bonus: BonusRocks::Independent { per_candidate: 4 }, ..paper }
        }
    }

    /// The grid: northward moves, a move off a side becomes north, the top row terminal.
    pub fn grid_spec(&self) -> GridSpec {
        GridSpec {
            noise_rule: self.noise_rule,
            ..GridSpec::northward(self.width, self.height, self.start, self.noise)
        }
    }

    /// Number of rocks m.
    pub fn num_rocks(&self) -> usize {
        self.rocks.unwrap_or(4 * self.candidates)
    }

    /// The instance of a seed (ChaCha8).
    pub fn generate(&self, seed: u64) -> Result<RockInstance, RockError> {
        self.generate_with(&mut ChaCha8Rng::seed_from_u64(seed))
    }

    /// The instance of a seed as a [`Domain`], named by its configuration and seed, with the
    /// grid's moves and candidates `candidate 0`, `candidate 1`, ...; and what was placed.
    pub fn domain(&self, seed: u64) -> Result<(Domain, RockLayout), RockError> {
        let inst = self.generate(seed)?;
        let moves = self.grid_spec().moves.iter().map(|m| m.name.clone()).collect();
        let name = format!(
            "rock collection: n = {}, setting #{}, seed {seed}",
            self.candidates,
            self.setting.number()
        );
        let domain = Domain::new(inst.model).with_name(Some(name)).with_grid(inst.geometry, moves)?;
        let layout = RockLayout {
            rocks: inst.rocks,
            owner: inst.owner,
            bonus: inst.bonus,
            positive: inst.positive,
            negative: inst.negative,
        };
        Ok((domain, layout))
    }

    /// The instance drawn from `rng`: rock cells uniformly without replacement from rows
    /// 0..height-1, then a uniformly random partition into n equal groups.
    pub fn generate_with<R: Rng>(&self, rng: &mut R) -> Result<RockInstance, RockError> {
        let n = self.candidates;
        if n == 0 {
            return Err(RockError::NoCandidates);
        }
        let m = self.num_rocks();
        match self.bonus {
            BonusRocks::Partition if !m.is_multiple_of(n) => {
                return Err(RockError::UnevenPartition { rocks: m, candidates: n });
            }
            BonusRocks::Independent { per_candidate } if per_candidate > m => {
                return Err(RockError::TooManyBonusRocks { per_candidate, rocks: m });
            }
            _ => {}
        }
        let positive = self.positive.clone().unwrap_or_else(|| self.setting.positive_values(n));
        if positive.len() != n {
            return Err(RockError::PositiveValues { got: positive.len(), expected: n });
        }
        if let Some(&v) = positive.iter().find(|v| !v.is_finite()) {
            return Err(RockError::NotFinite { what: "positive value", value: v });
        }
        if !self.negative.is_finite() {
            return Err(RockError::NotFinite { what: "negative value", value: self.negative });
        }
        let world = self.grid_spec().build()?;
        let (mdp, geometry) = world.into_parts();
        let rocks = geometry
            .draw_cells_below(self.height.saturating_sub(1), m, rng)
            .map_err(|cells| RockError::TooManyRocks { rocks: m, cells })?;
        let mut owner = vec![usize::MAX; m];
        let mut bonus = vec![Vec::new(); n];
        match self.bonus {
            BonusRocks::Partition => {
                let mut order: Vec<usize> = (0..m).collect();
                order.shuffle(rng);
                for (position, &rock) in order.iter().enumerate() {
                    owner[rock] = position / (m / n);
                    bonus[position / (m / n)].push(rock);
                }
            }
            BonusRocks::Independent { per_candidate } => {
                for (i, own) in bonus.iter_mut().enumerate() {
                    *own = rand::seq::index::sample(rng, m, per_candidate).into_vec();
                    for &rock in own.iter() {
                        owner[rock] = owner[rock].min(i);
                    }
                }
            }
        }
        for own in &mut bonus {
            own.sort_unstable();
        }
        let rewards = (0..n)
            .map(|i| {
                let mut cells = vec![0.0; mdp.num_states()];
                for (rock, &cell) in rocks.iter().enumerate() {
                    cells[geometry.state(cell).index()] =
                        if bonus[i].binary_search(&rock).is_ok() { positive[i] } else { self.negative };
                }
                Reward::from_state_values(&mdp, &cells)
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(QueryError::from)?;
        let model = RewardUncertainMdp::new(mdp, &rewards, Belief::uniform(n)?)?;
        Ok(RockInstance { model, geometry, rocks, owner, bonus, positive, negative: self.negative })
    }
}

impl RockInstance {
    /// The grid as text with rocks as the owning candidate's number (0-9, then letters), the
    /// start as `S`, and each path marked with its panel's character.
    pub fn render(&self, panels: &[(String, Vec<Cell>, char)]) -> String {
        let start = self.model.mdp().start_distribution().next().map(|(s, _)| self.geometry.cell(s));
        let background = |c: Cell| {
            if Some(c) == start {
                return 'S';
            }
            match self.rocks.iter().position(|&r| r == c) {
                Some(i) if self.owner[i] == usize::MAX => '-',
                Some(i) => char::from_digit(self.owner[i] as u32 % 36, 36).unwrap_or('#'),
                None => '.',
            }
        };
        render_panels(self.geometry, &background, panels)
    }
}
