//! How greedy steps are found: the backend, the MILP's big-M and solver options, and the
//! ascent's neighbourhood.

use evoi_lp::SolverOptions;
use evoi_query::{RewardUncertainMdp, significant};

use crate::PolicyQueryError;
use crate::ascent::Flips;

/// Seconds one unit of predicted work takes: one state-action pair's update in a solve, or
/// one candidate's evaluation of a solved policy. Measured on 2 cores: the enumeration of the
/// 65,535 subsets of 16 candidates on the paper's 5 x 30 grid (450 pairs, 30.5 million units)
/// took 0.24 to 0.33 s, and of 22 candidates on a 120-cell grid of 4 moves (2.1 billion
/// units) 19 s. Predictions use this constant whatever machine runs them, so that the backend
/// `auto` picks, and so every result, is the same on every machine.
pub const SECONDS_PER_UNIT: f64 = 1e-8;

/// Seconds one step of the partition dynamic program takes ([`super::exact_bound_work`]): the
/// program that makes the enumeration's bound exact took 0.012 s for 7 x 3^14 steps (n = 14,
/// k = 8) on 2 cores, 3.6e-10 s a step, rounded up.
pub const SECONDS_PER_PARTITION_STEP: f64 = 5e-10;

/// [`GreedyBackend::Auto`] runs the exact enumeration when it is predicted to take at most
/// this many seconds (or no longer than the ascent), unless told otherwise
/// ([`GreedyOptions::exact_budget`]): n = 14 on the paper's grid (0.08 to 0.09 s predicted at
/// k = 2 to 8), not 15.
pub const DEFAULT_EXACT_BUDGET: f64 = 0.1;

/// The largest budget for the exact route, in seconds.
pub const MAX_EXACT_BUDGET: f64 = 1e9;

/// A time budget for `auto`'s exact route, in seconds: a number in [0,
/// [`MAX_EXACT_BUDGET`]] (0: the enumeration only where the ascent is predicted to be no
/// faster).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct ExactBudget(f64);

impl ExactBudget {
    /// A budget of `seconds`, checked.
    pub fn new(seconds: f64) -> Result<Self, PolicyQueryError> {
        if (0.0..=MAX_EXACT_BUDGET).contains(&seconds) {
            Ok(Self(seconds))
        } else {
            Err(PolicyQueryError::BadBudget(seconds))
        }
    }

    /// The seconds.
    pub fn seconds(self) -> f64 {
        self.0
    }
}

impl Default for ExactBudget {
    /// [`DEFAULT_EXACT_BUDGET`].
    fn default() -> Self {
        Self(DEFAULT_EXACT_BUDGET)
    }
}

/// Which backend a greedy construction ran, and why, with the seconds `auto` predicted for the
/// enumeration and the ascent (none when a backend was named, or the enumeration cannot run).
#[derive(Debug, Clone, PartialEq)]
pub struct BackendChoice {
    /// The backend that ran.
    pub backend: GreedyBackend,
    /// Predicted seconds of the exact enumeration.
    pub enumeration_seconds: Option<f64>,
    /// Predicted seconds of the ascent.
    pub ascent_seconds: Option<f64>,
    /// Why, in words.
    pub reason: String,
}

/// How each greedy step finds its policy. Named as formats and the command line write it
/// ([`GreedyBackend::name`], [`std::str::FromStr`]); with the `serde` feature it is written by
/// that name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "lowercase"))]
pub enum GreedyBackend {
    /// The exact enumeration when its predicted time is within the budget
    /// ([`GreedyOptions::exact_budget`], [`DEFAULT_EXACT_BUDGET`] by default) or no longer
    /// than the ascent's, the ascent otherwise ([`GreedyBackend::choose`]). Never the MILP.
    Auto,
    /// Subset enumeration: 2^n - 1 exact solves shared by all steps, then a scan per step.
    /// Exact; at most [`crate::MAX_ENUMERATED_CANDIDATES`] candidates.
    Enumeration,
    /// Local ascent over candidate sets from several starts, with one-flip moves: any n, each
    /// step reported with an upper bound on its best gain.
    Ascent,
    /// The paper's MILP (Eq. 7), one per step (see [`GreedyOptions::warm_start`]).
    Milp,
}

impl GreedyBackend {
    /// Every backend, in the order they are listed.
    pub const ALL: [GreedyBackend; 4] =
        [GreedyBackend::Auto, GreedyBackend::Enumeration, GreedyBackend::Ascent, GreedyBackend::Milp];

    /// The backend's name: `auto`, `enumeration`, `ascent` or `milp`.
    pub fn name(&self) -> &'static str {
        match self {
            GreedyBackend::Auto => "auto",
            GreedyBackend::Enumeration => "enumeration",
            GreedyBackend::Ascent => "ascent",
            GreedyBackend::Milp => "milp",
        }
    }

    /// Whether this build runs the backend: the MILP needs the cargo feature `milp`.
    pub fn check_built(self) -> Result<(), crate::PolicyQueryError> {
        if self == Self::Milp && !cfg!(feature = "milp") {
            return Err(crate::PolicyQueryError::FeatureOff { what: "the MILP backend", feature: "milp" });
        }
        Ok(())
    }

    /// The backend that runs for this model and query size, and why: this one when it is not
    /// `Auto`; else the enumeration when the model's candidates can be enumerated
    /// ([`crate::max_enumerated`]) and its predicted time is within `budget` or no longer than
    /// the ascent's, the ascent otherwise. Predictions count units of work
    /// ([`SECONDS_PER_UNIT`] each): [`crate::enumeration_work`] for the enumeration (a solve
    /// and an evaluation per subset) plus, where it runs, the partition program that makes its
    /// bound exact ([`SECONDS_PER_PARTITION_STEP`] a step), and 3 n (k - 1) (pairs + n) for the
    /// ascent (its starts and one flip pass per step). Past the partition program's budget the
    /// enumeration's bound is the set-partition dual ([`crate::table_dual_bound`]), not counted:
    /// it took 0.05 to 0.13 s at n = 20 on the paper's grid, where the table took 4 s.
    pub fn choose(self, model: &RewardUncertainMdp, k: usize, budget: ExactBudget) -> BackendChoice {
        let named = |backend: GreedyBackend| BackendChoice {
            backend,
            enumeration_seconds: None,
            ascent_seconds: None,
            reason: format!("{backend}, as asked"),
        };
        if self != Self::Auto {
            return named(self);
        }
        let n = model.num_candidates();
        let pairs = model.mdp().num_pairs();
        let per_solve = (pairs + n) as f64 * SECONDS_PER_UNIT;
        let ascent = 3.0 * n as f64 * k.saturating_sub(1) as f64 * per_solve;
        let limit = crate::max_enumerated(pairs);
        if n > limit {
            return BackendChoice {
                backend: Self::Ascent,
                enumeration_seconds: None,
                ascent_seconds: Some(ascent),
                reason: format!(
                    "auto: the ascent, as {n} candidates are more than the {limit} whose subsets are enumerated on a model of {pairs} state-action pairs"
                ),
            };
        }
        let partition = if super::exact_bound_runs(n, k) {
            super::exact_bound_work(n, k) * SECONDS_PER_PARTITION_STEP
        } else {
            0.0
        };
        let enumeration = crate::enumeration_work(n, pairs) * SECONDS_PER_UNIT + partition;
        // The budget as it was given (0.1, not 0.1000).
        let (e, a, b) = (significant(enumeration), significant(ascent), budget.seconds());
        let (backend, reason) = if enumeration <= budget.seconds() {
            (
                Self::Enumeration,
                format!("auto: the exact enumeration, predicted {e} s, is within the budget of {b} s"),
            )
        } else if enumeration <= ascent {
            (
                Self::Enumeration,
                format!("auto: the exact enumeration, predicted {e} s, is no slower than the ascent ({a} s)"),
            )
        } else {
            (
                Self::Ascent,
                format!(
                    "auto: the ascent, predicted {a} s, as the exact enumeration, predicted {e} s, is over the budget of {b} s"
                ),
            )
        };
        BackendChoice {
            backend,
            enumeration_seconds: Some(enumeration),
            ascent_seconds: Some(ascent),
            reason,
        }
    }
}

/// How big-M is chosen in the MILP.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BigM {
    /// One M for every constraint, as in the paper (build it with [`BigM::uniform`]).
    Uniform(UniformBigM),
    /// Per candidate and per constraint from bounds on V_r (see `milp.rs`).
    Tight,
}

/// A finite positive big-M.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UniformBigM(f64);

impl UniformBigM {
    /// The value.
    pub fn get(self) -> f64 {
        self.0
    }
}

impl BigM {
    /// One M for every constraint: a finite number > 0.
    pub fn uniform(m: f64) -> Result<Self, PolicyQueryError> {
        if m.is_finite() && m > 0.0 {
            Ok(Self::Uniform(UniformBigM(m)))
        } else {
            Err(PolicyQueryError::BadBigM(m))
        }
    }
}

impl std::fmt::Display for GreedyBackend {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for GreedyBackend {
    type Err = crate::PolicyQueryError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        GreedyBackend::ALL
            .into_iter()
            .find(|b| b.name() == s)
            .ok_or_else(|| crate::PolicyQueryError::UnknownBackend { name: s.to_string() })
    }
}

/// Options of the greedy construction.
#[derive(Debug, Clone, PartialEq)]
pub struct GreedyOptions {
    /// Which backend finds each step's policy.
    pub backend: GreedyBackend,
    /// HiGHS options for the MILP backend (default: one thread, relative gap 1e-9, no time
    /// limit).
    pub solver: SolverOptions,
    /// The big-M of the MILP backend.
    pub big_m: BigM,
    /// MILP backend: run the ascent first and hand its policy to HiGHS as the first incumbent,
    /// so that the step is never worse than the ascent's, even when the time limit cuts the
    /// search short (certification). Off by default: the paper's cold MILP.
    pub warm_start: bool,
    /// Ascent backend: how much of the one-flip neighbourhood is searched.
    pub flips: Flips,
    /// `Auto`: the most seconds the exact enumeration is predicted to take for it to be
    /// chosen ([`GreedyBackend::choose`]).
    pub exact_budget: ExactBudget,
}

impl Default for GreedyOptions {
    fn default() -> Self {
        Self {
            backend: GreedyBackend::Auto,
            solver: SolverOptions::default().with_mip_rel_gap(1e-9).expect("valid gap"),
            big_m: BigM::Tight,
            warm_start: false,
            flips: Flips::default(),
            exact_budget: ExactBudget::default(),
        }
    }
}
