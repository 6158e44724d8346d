//! An elicitation session and its rules: rounds of queries, each chosen for the current
//! belief, answered by a person or a simulated operator with an option or "about equal" (and by
//! a person, on 3 to 5 options, with a ranking of them all), with
//! undo; when to stop (the rounds, a certain belief, a question worth too little, the operator,
//! a failed method); which answers count; and the records of every round, written as a
//! transcript and read back to resume. The command line (`evoi elicit`, `evoi simulate`), the
//! browser server and the Python bindings are thin layers over this one type.
//!
//! ```
//! use evoi_methods::Method;
//! use evoi_rock::{RewardSetting, RockConfig};
//! use evoi_session::{Reply, Session, SessionSettings, Status};
//! let (domain, _) = RockConfig::paper(3, RewardSetting::One).domain(7).unwrap();
//! let settings = SessionSettings { method: Method::Greedy, ..SessionSettings::new(&domain) };
//! let mut session = Session::new(&domain, settings, domain.model().prior().clone()).unwrap();
//! assert_eq!(session.advance().unwrap(), Status::Asking);
//! let question = session.question().unwrap().clone();
//! // A simulated operator holding candidate 2's reward answers; the belief is Bayes' rule's.
//! let reply = question.simulated_reply(2, 0, false).unwrap();
//! session.answer(reply).unwrap();
//! let after = session.belief().clone();
//! let index = match reply {
//!     Reply::Option(j) => j,
//!     Reply::NoPreference => question.options(),
//!     Reply::Ranking(_) => unreachable!("a simulated operator picks one option"),
//! };
//! let bayes = evoi_query::posterior(&question.belief, &question.result.responses, index).unwrap();
//! assert_eq!(Some(after), bayes);
//! session.undo();
//! assert_eq!(session.belief(), domain.model().prior());
//! // The transcript reads back into the same session.
//! session.answer(reply).unwrap();
//! let text = session.transcript().to_json();
//! let saved = evoi_session::Transcript::from_json(&text, "t.json").unwrap();
//! let resumed = Session::resume(&domain, &saved).unwrap();
//! assert_eq!(resumed.belief(), session.belief());
//! ```

mod file;
mod question;
mod record;
mod rules;
mod settings;
mod transcript;

pub use file::TranscriptFile;
pub use question::{MIN_RANKED_OPTIONS, Question, Reply, takes_ranking};
pub use record::{BackendRecord, OperatorRecord, OptionRecord, QUERY_SCHEMA, QueryRecord, StepRecord};
pub use rules::{Answered, Status, Stop, Undone};
pub use settings::{DEFAULT_MIN_EVOI, DEFAULT_ROUNDS, MAX_K, MAX_ROUNDS, SessionSettings, default_method};
pub use transcript::{
    AboutEqual, AnswerRecord, MAX_TRANSCRIPT_BYTES, RoundRecord, TRANSCRIPT_SCHEMA, Transcript,
};

use evoi_domain::Domain;
use evoi_methods::{MethodError, Runner};
use evoi_query::{Belief, QueryError};

/// What can go wrong in a session.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SessionError {
    /// An answer while no question is open.
    #[error("no question is open: ask for the next question before answering")]
    NoQuestion,
    /// An option number out of range.
    #[error("answer {given}: the question has options 1 to {options}")]
    OutOfRange {
        /// The option given (1-based).
        given: usize,
        /// Options shown.
        options: usize,
    },
    /// "About equal" under an operator model without that answer.
    #[error(
        "\"about equal\" is not an answer of this question: the session has no \"about equal\" fraction, or the question has one option"
    )]
    NoPreferenceUnavailable,
    /// A ranking of a question that does not take one.
    #[error("{}", ranking_unavailable(*.options))]
    RankingUnavailable {
        /// Options shown.
        options: usize,
    },
    /// A ranking that does not order every option once.
    #[error("a ranking orders each of the question's {options} options once, best first")]
    NotARanking {
        /// Options shown.
        options: usize,
    },
    /// A simulated answer in a session without a simulated operator.
    #[error("no simulated operator answers this session: give the candidate she holds when it starts")]
    NotSimulated,
    /// A setting out of range.
    #[error("{name} = {value}: expected {expected}")]
    Setting {
        /// The setting.
        name: &'static str,
        /// The value given.
        value: String,
        /// What is expected.
        expected: String,
    },
    /// A transcript that cannot be read.
    #[error("{from}: {message}")]
    Transcript {
        /// Where it came from.
        from: String,
        /// What is wrong.
        message: String,
    },
    /// A path that cannot take a transcript.
    #[error("{path}: {message}")]
    TranscriptFile {
        /// The path given.
        path: String,
        /// Why.
        message: String,
    },
    /// A transcript made on another domain.
    #[error("this transcript was made on another model: {message}")]
    OtherDomain {
        /// How the two differ.
        message: String,
    },
    /// A round of a transcript that does not follow from the rounds before it.
    #[error("round {round} of the transcript: {message}")]
    Round {
        /// The 1-based round (0: the starting belief).
        round: usize,
        /// What is wrong.
        message: String,
    },
    /// A method failed.
    #[error(transparent)]
    Method(#[from] MethodError),
    /// The query math refused something (a belief of the wrong length, for example).
    #[error(transparent)]
    Query(#[from] QueryError),
}

fn ranking_unavailable(options: usize) -> String {
    let (low, high) = (MIN_RANKED_OPTIONS, evoi_query::MAX_RANKED_OPTIONS);
    let has = if options == 1 { "1 option".to_string() } else { format!("{options} options") };
    format!(
        "this question has {has}: a ranking answers questions of {low} to {high} options (with fewer, pick one)"
    )
}

/// The seed of round `round`'s draws (the method's, and a simulated operator's) in a session
/// seeded with `seed`: unrelated for every (seed, round), so that sessions of nearby seeds do not
/// share rounds.
pub fn round_seed(seed: u64, round: usize) -> u64 {
    evoi_query::derived_seed(seed, round as u64)
}

/// One answered round.
#[derive(Debug, Clone)]
pub struct Round {
    /// 1-based round number.
    pub round: usize,
    /// The question, for rounds asked in this process (`None` for rounds resumed from a
    /// transcript).
    pub question: Option<Question>,
    /// The answer.
    pub reply: Reply,
    /// The belief the question was asked under.
    pub before: Belief,
    /// The belief after the answer (equal to `before` when no candidate with weight could give
    /// it, which only a simulated operator's answer may be).
    pub after: Belief,
    /// Whether some candidate with weight could give this answer.
    pub informative: bool,
    /// The round as its transcript keeps it.
    pub record: RoundRecord,
}

/// An elicitation session on one domain.
pub struct Session<'a> {
    domain: &'a Domain,
    runner: Runner<'a>,
    settings: SessionSettings,
    start: Belief,
    truth: Option<usize>,
    initial_regret: Option<f64>,
    rounds: Vec<Round>,
    open: Option<Question>,
    stopped: Option<Stop>,
}

impl std::fmt::Debug for Session<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Session")
            .field("settings", &self.settings)
            .field("rounds", &self.rounds.len())
            .field("open", &self.open.is_some())
            .field("stopped", &self.stopped)
            .finish_non_exhaustive()
    }
}

impl<'a> Session<'a> {
    /// A session on `domain` with these settings (checked here), starting from `belief`.
    pub fn new(domain: &'a Domain, settings: SessionSettings, belief: Belief) -> Result<Self, SessionError> {
        let options = settings.check(domain)?;
        domain.model().check_belief(&belief)?;
        let runner = Runner::new(domain.model(), Some(domain.distance()), options);
        Ok(Self {
            domain,
            runner,
            settings,
            start: belief,
            truth: None,
            initial_regret: None,
            rounds: Vec::new(),
            open: None,
            stopped: None,
        })
    }

    /// The same session answered by a simulated operator holding candidate `truth`'s reward:
    /// [`Session::answer_simulated`] draws her answers, and every round records the regret of
    /// the robot's plan under her reward.
    pub fn with_simulated_operator(mut self, truth: usize) -> Result<Self, SessionError> {
        let model = self.domain.model();
        let n = model.num_candidates();
        if truth >= n {
            return Err(SessionError::Setting {
                name: "simulated operator",
                value: truth.to_string(),
                expected: format!("a candidate from 0 to {}", n - 1),
            });
        }
        self.initial_regret = Some(model.regret(&self.start, truth)?);
        self.truth = Some(truth);
        Ok(self)
    }

    /// The session a transcript saved, continuing after its last round: its settings, starting
    /// belief, simulated operator and rounds (each checked against Bayes' rule); undo steps back
    /// through them too.
    pub fn resume(domain: &'a Domain, transcript: &Transcript) -> Result<Self, SessionError> {
        if transcript.candidates.as_slice() != domain.candidate_names() {
            let (given, here) = (transcript.candidates.len(), domain.candidate_names().len());
            let message = if given == here {
                "its candidates have other names".to_string()
            } else {
                format!("it has {given} candidates, this domain {here}")
            };
            return Err(SessionError::OtherDomain { message });
        }
        let here = domain.model().digest();
        if let Some(saved) = transcript.model_digest.as_deref().filter(|&d| !domain.model().has_digest(d)) {
            return Err(SessionError::OtherDomain {
                message: format!(
                    "its model's fingerprint is {saved}, this domain's {here}: the same candidates' names, but \
                     other transitions, rewards or prior (a changed file, or another file)"
                ),
            });
        }
        let checked = transcript.checked_rounds()?;
        let start = Belief::new(transcript.start_belief.clone())?;
        let last = checked.last().map_or(&start, |(_, _, after, _)| after);
        if transcript.final_belief.as_slice() != last.probabilities() {
            let round = checked.len();
            let message = "the final belief is not the belief after the last round".to_string();
            return Err(SessionError::Round { round, message });
        }
        // A person's answer that tells nothing is not counted, so her transcript has none.
        if transcript.simulated_operator.is_none()
            && let Some(i) = checked.iter().position(|(_, _, _, informative)| !informative)
        {
            let message =
                "no candidate with weight gives its answer, which a person's session does not count".into();
            return Err(SessionError::Round { round: i + 1, message });
        }
        let mut session = Session::new(domain, transcript.settings.clone(), start)?;
        if let Some(truth) = transcript.simulated_operator {
            session = session.with_simulated_operator(truth)?;
        }
        for ((reply, before, after, informative), record) in checked.into_iter().zip(&transcript.rounds) {
            let round = session.rounds.len() + 1;
            session.rounds.push(Round {
                round,
                question: None,
                reply,
                before,
                after,
                informative,
                record: record.clone(),
            });
        }
        Ok(session)
    }

    /// The domain.
    pub fn domain(&self) -> &'a Domain {
        self.domain
    }

    /// The settings.
    pub fn settings(&self) -> &SessionSettings {
        &self.settings
    }

    /// Changes how many rounds the session asks at most and the EVOI below which it stops (a
    /// resumed session may go on for longer); the questions do not change.
    pub fn set_limits(&mut self, rounds: usize, min_evoi: Option<f64>) -> Result<(), SessionError> {
        let settings = SessionSettings { rounds, min_evoi, ..self.settings.clone() };
        settings.check(self.domain)?;
        self.settings = settings;
        Ok(())
    }

    /// The method runner (its trajectory context is shared by every round).
    pub fn runner(&self) -> &Runner<'a> {
        &self.runner
    }

    /// The regret of the starting belief's plan under the simulated operator's reward, if one
    /// answers.
    pub fn initial_regret(&self) -> Option<f64> {
        self.initial_regret
    }

    /// The simulated operator's candidate, if one answers.
    pub fn simulated_operator(&self) -> Option<usize> {
        self.truth
    }

    /// The current belief.
    pub fn belief(&self) -> &Belief {
        self.rounds.last().map_or(&self.start, |r| &r.after)
    }

    /// The belief the session started from.
    pub fn start_belief(&self) -> &Belief {
        &self.start
    }

    /// The answered rounds, in order.
    pub fn rounds(&self) -> &[Round] {
        &self.rounds
    }

    /// The open question, if one is prepared.
    pub fn question(&self) -> Option<&Question> {
        self.open.as_ref().filter(|_| self.stopped.is_none())
    }

    /// Why the session stopped, if it has.
    pub fn stopped(&self) -> Option<&Stop> {
        self.stopped.as_ref()
    }

    /// The transcript so far.
    pub fn transcript(&self) -> Transcript {
        let status = match &self.stopped {
            Some(stop) => stop.to_string(),
            None => format!(
                "in progress: {} of at most {} rounds answered",
                self.rounds.len(),
                self.settings.rounds
            ),
        };
        Transcript {
            schema: TRANSCRIPT_SCHEMA.to_string(),
            settings: self.settings.clone(),
            domain: self.domain.name().map(str::to_string),
            candidates: self.domain.candidate_names().to_vec(),
            model_digest: Some(self.domain.model().digest().to_string()),
            start_belief: self.start.probabilities().to_vec(),
            simulated_operator: self.truth,
            initial_regret: self.initial_regret,
            rounds: self.rounds.iter().map(|r| r.record.clone()).collect(),
            final_belief: self.belief().probabilities().to_vec(),
            stopped: self.stopped.clone(),
            status,
        }
    }
}
