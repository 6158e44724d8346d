//! What a user sets for a method, as plain data, checked once: the operator model the robot
//! assumes (Boltzmann rationality, and an "about equal" answer in each query kind's own units),
//! the trajectory methods' length, samples and start states, and the greedy backend with the
//! MILP's time limit, `auto`'s budget for the exact route, and what a constructed query
//! maximises when the operator errs. Every front end (the command
//! line, the browser server, Python, the reproduction) fills a [`Settings`] from its own
//! arguments, starting from the library's defaults, and calls [`Settings::validate`], which
//! gives the checked [`MethodOptions`] a runner takes; transcripts store the settings as they
//! are.

use std::num::NonZeroUsize;

use evoi_policy_query::{DEFAULT_EXACT_BUDGET, ExactBudget, GreedyBackend, GreedyOptions, MAX_EXACT_BUDGET};
use evoi_query::{OperatorModel, significant};
use evoi_trajectory::{DEFAULT_LENGTH, FinalQuery, StartStates, TrajectoryOptions};
use serde::{Deserialize, Serialize};

use crate::{MethodError, QueryKind};

/// Longest trajectory a trajectory method draws, in steps.
pub const MAX_LENGTH: usize = 10_000;
/// Most sampled queries per start state of a trajectory method.
pub const MAX_SAMPLES: usize = 100_000;
/// Longest time limit of one MILP step, in seconds.
pub const MAX_TIME_LIMIT: f64 = 1e9;

/// The options of every method family, checked ([`crate::Settings::validate`] builds them from
/// a user's settings); the defaults are the paper's. Each field's type admits only valid
/// values, so a run never fails on its options.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodOptions {
    /// Greedy steps (greedy, greedy-qi, best-known, and the policy query that query projection
    /// projects). `greedy-milp` always uses the paper's cold MILP.
    pub greedy: GreedyOptions,
    /// Trajectory methods: steps per trajectory (4).
    pub length: NonZeroUsize,
    /// Trajectory methods: sampled queries per start state (20).
    pub samples: NonZeroUsize,
    /// Trajectory methods: how the asked query is drawn at the chosen state.
    pub final_query: FinalQuery,
    /// Trajectory methods: the start states scored (default: all states up to 10,000 of
    /// them, else a seeded sample of 1,000).
    pub starts: StartStates,
    /// How the operator answers. Trajectory methods choose and score their queries under it;
    /// policy methods are scored under it, and greedy, greedy-qi, best-known, optimal and query
    /// projection build their queries for it as `objective` says (the others choose as their
    /// definitions do).
    /// Its "about equal" fraction becomes a threshold in each query kind's own units
    /// ([`crate::Runner::operator_model`]).
    pub operator: Operator,
    /// What greedy, greedy-qi, best-known, optimal and query projection maximise under a
    /// Boltzmann operator.
    pub objective: Objective,
}

impl Default for MethodOptions {
    fn default() -> Self {
        let trajectory = TrajectoryOptions::default();
        Self {
            // As `Settings::validate` builds them: the MILP backend starts from the ascent.
            greedy: GreedyOptions { warm_start: true, ..GreedyOptions::default() },
            length: NonZeroUsize::new(DEFAULT_LENGTH).unwrap_or(NonZeroUsize::MIN),
            samples: trajectory.samples,
            final_query: trajectory.final_query,
            starts: StartStates::default(),
            operator: Operator::NOISELESS,
            objective: Objective::Noisy,
        }
    }
}

/// A method's settings as a user gives them; [`Settings::default`] holds the library's
/// defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Settings {
    /// The operator's Boltzmann rationality: P(answer j) proportional to exp(beta x score of
    /// option j), the score being a plan's value or minus a path's expected distance from her
    /// own. `None`: the noiseless operator (the paper's). Default `None`.
    pub beta: Option<f64>,
    /// The "about equal" answer: the operator gives it when her two best options are within
    /// this fraction (in [0, 1]) of the largest difference options can have: of the largest
    /// range of a candidate's plan values for plans, and of the largest distance between two
    /// paths (the length times the largest distance between two states) for paths. `None`: no
    /// such answer. Default `None` (sessions a person answers default to
    /// [`SESSION_ABOUT_EQUAL`]).
    pub about_equal: Option<f64>,
    /// Trajectory methods: steps per trajectory, 1 to [`MAX_LENGTH`] (the paper's 4).
    pub length: usize,
    /// Trajectory methods: sampled queries per start state, 1 to [`MAX_SAMPLES`] (20).
    pub samples: usize,
    /// Trajectory methods: the start states scored (default: all up to 10,000 of them, else
    /// a seeded sample of 1,000).
    pub starts: StartStates,
    /// How greedy steps are found (greedy, greedy-qi, best-known and the policy query that
    /// query projection projects). `milp` runs the paper's MILP from the ascent's answer, so
    /// that a step is never worse than the ascent's; the method `greedy-milp` is the paper's
    /// cold MILP whatever this says. Default `auto`.
    pub backend: GreedyBackend,
    /// Seconds the MILP may spend on one step (`backend = milp` and `greedy-milp`), in (0,
    /// [`MAX_TIME_LIMIT`]]; `None`: no limit.
    pub time_limit: Option<f64>,
    /// `backend = auto`: the most seconds the exact enumeration may be predicted to take for
    /// auto to run it rather than the ascent ([`GreedyBackend::choose`]), in [0,
    /// [`MAX_EXACT_BUDGET`]]. Default [`DEFAULT_EXACT_BUDGET`] (0.1 s); transcripts written
    /// before it existed read as the default (before it, auto enumerated up to about 0.34 s
    /// of predicted work, so such a session resumed at 15 or 16 candidates on the paper's grid
    /// may run the ascent where it ran the enumeration).
    #[serde(default = "default_budget")]
    pub budget: f64,
    /// What greedy, greedy-qi, best-known, optimal and query projection maximise when the
    /// operator errs (a finite beta, with or without "about equal"): `noisy` (the default)
    /// improves the construction's query by a local search on its EPU under the operator
    /// ([`evoi_policy_query::built_for_operator`], [`evoi_trajectory::paths_for_operator`]),
    /// `noiseless` asks the construction's query as it is. A noiseless operator (even one who
    /// may answer "about equal") is asked the construction's query either way. Transcripts written before it existed read as
    /// `noiseless`, as their queries were built.
    #[serde(default = "legacy_objective")]
    pub objective: Objective,
}

fn default_budget() -> f64 {
    DEFAULT_EXACT_BUDGET
}

fn legacy_objective() -> Objective {
    Objective::Noiseless
}

/// What a constructed policy query maximises under an operator who errs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Objective {
    /// The EPU under the operator's model: the noiseless construction, then a local search.
    #[default]
    Noisy,
    /// The noiseless EUS of the paper's constructions, whoever answers.
    Noiseless,
}

impl Objective {
    /// Every objective.
    pub const ALL: [Objective; 2] = [Objective::Noisy, Objective::Noiseless];

    /// Its name, as settings write it.
    pub fn name(&self) -> &'static str {
        match self {
            Objective::Noisy => "noisy",
            Objective::Noiseless => "noiseless",
        }
    }
}

impl std::fmt::Display for Objective {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Objective {
    type Err = MethodError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Objective::ALL.into_iter().find(|o| o.name() == s).ok_or_else(|| MethodError::Setting {
            name: "objective",
            value: s.to_string(),
            expected: "noisy (the EPU under the operator) or noiseless (the paper's constructions)".into(),
        })
    }
}

/// The "about equal" fraction of sessions a person answers (`evoi elicit`, `evoi serve`,
/// Python's `Session`): 2% of the largest difference options can have.
pub const SESSION_ABOUT_EQUAL: f64 = 0.02;

impl Default for Settings {
    fn default() -> Self {
        Self {
            beta: None,
            about_equal: None,
            length: DEFAULT_LENGTH,
            samples: TrajectoryOptions::default().samples.get(),
            starts: StartStates::default(),
            backend: GreedyBackend::Auto,
            time_limit: None,
            budget: DEFAULT_EXACT_BUDGET,
            objective: Objective::Noisy,
        }
    }
}

/// How the robot models the operator's answers, checked: a Boltzmann rationality (or none,
/// noiseless) and an "about equal" fraction (or none). [`crate::Runner`] turns the fraction
/// into each query kind's threshold.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Operator {
    beta: Option<f64>,
    about_equal: Option<f64>,
}

impl Operator {
    /// The paper's noiseless operator, with no "about equal" answer.
    pub const NOISELESS: Operator = Operator { beta: None, about_equal: None };

    /// An operator of rationality `beta` (finite, >= 0; `None`: noiseless) who may answer
    /// "about equal" within `about_equal` (a fraction in [0, 1]; `None`: never).
    pub fn new(beta: Option<f64>, about_equal: Option<f64>) -> Result<Self, MethodError> {
        if let Some(b) = beta
            && !(b.is_finite() && b >= 0.0)
        {
            return Err(MethodError::Setting {
                name: "beta",
                value: format!("{b:?}"),
                expected: "a finite rationality >= 0 (none: the noiseless operator)".into(),
            });
        }
        if let Some(f) = about_equal
            && !(f.is_finite() && (0.0..=1.0).contains(&f))
        {
            return Err(MethodError::Setting {
                name: "about_equal",
                value: format!("{f:?}"),
                expected: "a fraction in [0, 1] of the largest difference options can have (none: off)"
                    .into(),
            });
        }
        Ok(Self { beta, about_equal })
    }

    /// The rationality, `None` for the noiseless operator.
    pub fn beta(&self) -> Option<f64> {
        self.beta
    }

    /// The "about equal" fraction, if the operator has that answer.
    pub fn about_equal(&self) -> Option<f64> {
        self.about_equal
    }

    /// The operator model with "about equal" within `scale` x the fraction, for a query kind
    /// whose options differ by at most `scale` ([`crate::Runner::operator_model`]).
    pub(crate) fn model(&self, scale: f64) -> Result<OperatorModel, MethodError> {
        let base = match self.beta {
            None => OperatorModel::noiseless(),
            Some(b) => OperatorModel::boltzmann(b)?,
        };
        Ok(match self.about_equal {
            None => base,
            Some(f) => base.with_no_preference(f * scale)?,
        })
    }
}

/// The operator model in words, for a person: what the numbers are computed for.
pub fn describe_operator(model: &OperatorModel, kind: QueryKind) -> String {
    let score = match kind {
        QueryKind::Policy => "its value",
        QueryKind::Trajectory => "minus its expected distance from her own path",
    };
    let who = match model.rationality() {
        evoi_query::Rationality::Noiseless => {
            "a noiseless operator, who always picks her best option".to_string()
        }
        evoi_query::Rationality::Boltzmann { beta } => format!(
            "a Boltzmann-rational operator with beta {beta}, who picks an option with probability proportional to \
             exp({beta} x {score})"
        ),
    };
    let between = match kind {
        QueryKind::Policy => "plans differ in value",
        QueryKind::Trajectory => "paths differ in expected distance",
    };
    match model.no_preference() {
        None => format!("{who} and never answers \"about equal\""),
        Some(t) => format!(
            "{who}, or answers \"about equal\" when her two best {between} by at most {}",
            significant(t)
        ),
    }
}

fn check_count(name: &'static str, value: usize, max: usize) -> Result<NonZeroUsize, MethodError> {
    NonZeroUsize::new(value).filter(|v| v.get() <= max).ok_or_else(|| MethodError::Setting {
        name,
        value: value.to_string(),
        expected: format!("a whole number from 1 to {max}"),
    })
}

impl Settings {
    /// The settings checked, as the options a [`crate::Runner`] takes.
    pub fn validate(&self) -> Result<MethodOptions, MethodError> {
        let operator = Operator::new(self.beta, self.about_equal)?;
        self.backend.check_built()?;
        let length = check_count("length", self.length, MAX_LENGTH)?;
        let samples = check_count("samples", self.samples, MAX_SAMPLES)?;
        let exact_budget = ExactBudget::new(self.budget).map_err(|_| MethodError::Setting {
            name: "budget",
            value: format!("{:?}", self.budget),
            expected: format!("a number of seconds in [0, {MAX_EXACT_BUDGET:e}]"),
        })?;
        let mut greedy = GreedyOptions {
            backend: self.backend,
            exact_budget,
            // The MILP backend certifies or improves the ascent's step; `greedy-milp` is cold.
            warm_start: true,
            ..GreedyOptions::default()
        };
        if let Some(seconds) = self.time_limit {
            if !(seconds.is_finite() && seconds > 0.0 && seconds <= MAX_TIME_LIMIT) {
                return Err(MethodError::Setting {
                    name: "time_limit",
                    value: format!("{seconds:?}"),
                    expected: format!("a number of seconds in (0, {MAX_TIME_LIMIT:e}]"),
                });
            }
            greedy.solver = greedy
                .solver
                .with_time_limit(std::time::Duration::from_secs_f64(seconds))
                .map_err(evoi_policy_query::PolicyQueryError::from)?;
        }
        Ok(MethodOptions {
            greedy,
            length,
            samples,
            final_query: TrajectoryOptions::default().final_query,
            starts: self.starts,
            operator,
            objective: self.objective,
        })
    }
}
