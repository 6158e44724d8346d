//! How greedy steps are found: the backend, the MILP's big-M and solver options, and the
//! ascent's neighbourhood.

use evoi_lp::SolverOptions;
use evoi_query::RewardUncertainMdp;

use crate::PolicyQueryError;
use crate::ascent::Flips;
use crate::subsets::MAX_ENUMERATED_CANDIDATES;

/// [`GreedyBackend::Auto`] enumerates subsets while that costs at most this many
/// state-action-pair updates ((2^n - 1) solves of the model's pairs): n = 16 on the paper's
/// 5 x 30 grid, about half a second.
pub const AUTO_ENUMERATION_BUDGET: f64 = 65_536.0 * 512.0;

/// How each greedy step finds its policy. Named as formats and the command line write it
/// ([`GreedyBackend::name`], [`std::str::FromStr`]); with the `serde` feature it is written by
/// that name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "lowercase"))]
pub enum GreedyBackend {
    /// The exact enumeration when its estimated cost is within [`AUTO_ENUMERATION_BUDGET`] or
    /// below the ascent's, the ascent otherwise. Never the MILP.
    Auto,
    /// Subset enumeration: 2^n - 1 exact solves shared by all steps, then a scan per step.
    /// Exact; at most [`MAX_ENUMERATED_CANDIDATES`] candidates.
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

    /// The backend `Auto` picks for this model and query size.
    pub fn resolve(self, model: &RewardUncertainMdp, k: usize) -> Self {
        if self != Self::Auto {
            return self;
        }
        let n = model.num_candidates();
        if n > MAX_ENUMERATED_CANDIDATES {
            return Self::Ascent;
        }
        let pairs = model.mdp().num_pairs() as f64;
        let enumeration = ((1u64 << n) - 1) as f64 * (pairs + n as f64);
        // Starts and one flip pass per step, about 3n solves each.
        let ascent = 3.0 * n as f64 * k.saturating_sub(1) as f64 * (pairs + n as f64);
        if enumeration <= AUTO_ENUMERATION_BUDGET.max(ascent) { Self::Enumeration } else { Self::Ascent }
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
}

impl Default for GreedyOptions {
    fn default() -> Self {
        Self {
            backend: GreedyBackend::Auto,
            solver: SolverOptions::default().with_mip_rel_gap(1e-9).expect("valid gap"),
            big_m: BigM::Tight,
            warm_start: false,
            flips: Flips::default(),
        }
    }
}
