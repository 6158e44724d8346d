//! A session's settings: the method and its settings, k, the seed, and when to stop; the
//! defaults of a session a person answers, and their checks.

use evoi_domain::Domain;
use evoi_methods::{Method, MethodOptions, SESSION_ABOUT_EQUAL, Settings};
use serde::{Deserialize, Serialize};

use crate::SessionError;

/// The rounds a session asks at most, by default.
pub const DEFAULT_ROUNDS: usize = 5;
/// A session stops when its next question's EVOI is below this, by default.
pub const DEFAULT_MIN_EVOI: f64 = 1e-9;
/// The most rounds a session may ask.
pub const MAX_ROUNDS: usize = 1_000_000;
/// The most options a question may ask for.
pub const MAX_K: usize = 1_000;

/// How a session chooses its questions and when it stops.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SessionSettings {
    /// The method choosing each question.
    pub method: Method,
    /// Options asked for per question: fewer when fewer candidates have weight or fewer
    /// distinct options exist (the question says why).
    pub k: usize,
    /// Seed of the methods' draws: round r (1-based) uses [`crate::round_seed`]`(seed, r)`.
    pub seed: u64,
    /// At most this many rounds.
    pub rounds: usize,
    /// Stop when the next question's EVOI is below this (`None`: never for that reason).
    pub min_evoi: Option<f64>,
    /// The method's settings, with the operator model the robot assumes.
    pub options: Settings,
    /// Whether a simulated operator ranks every option of a question of 3 to 5 options
    /// (drawn by the Plackett-Luce rule over the operator model) rather than picking one. A
    /// person may rank or pick either way. Absent (false) in transcripts written before it.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub ranked_answers: bool,
}

/// The method of a session when none is given: query projection (short paths, which a person
/// compares at a glance) on grid worlds, greedy elsewhere.
pub fn default_method(domain: &Domain) -> Method {
    if domain.geometry().is_some() { Method::QueryProjection } else { Method::Greedy }
}

impl SessionSettings {
    /// The defaults of a session a person answers on `domain`: [`default_method`], k = 2,
    /// seed 0, [`DEFAULT_ROUNDS`] rounds, stopping below an EVOI of [`DEFAULT_MIN_EVOI`], and
    /// an "about equal" answer within [`SESSION_ABOUT_EQUAL`] of the largest difference
    /// options can have.
    pub fn new(domain: &Domain) -> Self {
        Self::with_method(default_method(domain))
    }

    /// The defaults of [`SessionSettings::new`] with this method.
    pub fn with_method(method: Method) -> Self {
        Self {
            method,
            k: 2,
            seed: 0,
            rounds: DEFAULT_ROUNDS,
            min_evoi: Some(DEFAULT_MIN_EVOI),
            options: Settings { about_equal: Some(SESSION_ABOUT_EQUAL), ..Settings::default() },
            ranked_answers: false,
        }
    }

    /// The settings checked for `domain`, as the options of the session's runner.
    pub(crate) fn check(&self, domain: &Domain) -> Result<MethodOptions, SessionError> {
        let setting =
            |name, value: String, expected: String| Err(SessionError::Setting { name, value, expected });
        if !(1..=MAX_K).contains(&self.k) {
            return setting("k", self.k.to_string(), format!("a number of options from 1 to {MAX_K}"));
        }
        if self.rounds > MAX_ROUNDS {
            return setting("rounds", self.rounds.to_string(), format!("at most {MAX_ROUNDS}"));
        }
        if let Some(m) = self.min_evoi
            && !m.is_finite()
        {
            return setting("min_evoi", m.to_string(), "a finite number".into());
        }
        self.method.check_built()?;
        self.method.check_candidates(domain.model().num_candidates())?;
        Ok(self.options.validate()?)
    }
}
