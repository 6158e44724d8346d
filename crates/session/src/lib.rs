//! An elicitation session: rounds of queries, each chosen for the current belief, answered with an
//! option or "about equal", with undo, and resumable from the beliefs a transcript saved. The
//! command line (`evoi elicit`, `evoi simulate`) drives this one type, and a browser server or
//! language bindings are meant to drive it too, so that rounds, answers, undo and posteriors
//! have one implementation.
//!
//! ```
//! use evoi_methods::{Method, MethodOptions};
//! use evoi_rock::{RewardSetting, RockConfig};
//! use evoi_session::{Reply, Session, SessionOptions, Status};
//! let rock = RockConfig::paper(3, RewardSetting::One).generate(7).unwrap();
//! let options = SessionOptions { k: 2, method: Method::Greedy, seed: 0, methods: MethodOptions::default() };
//! let mut session = Session::new(&rock.model, None, options, rock.model.prior().clone()).unwrap();
//! assert_eq!(session.prepare().unwrap(), Status::Asking);
//! let question = session.question().unwrap().clone();
//! // A simulated operator holding candidate 2's reward answers; the belief is Bayes' rule's.
//! let reply = question.simulated_reply(2, 0).unwrap();
//! let after = session.answer(reply).unwrap().after.clone();
//! let index = match reply { Reply::Option(j) => j, Reply::NoPreference => question.options() };
//! let bayes = evoi_query::posterior(&question.belief, &question.result.responses, index).unwrap();
//! assert_eq!(Some(after), bayes);
//! session.undo();
//! assert_eq!(session.belief(), rock.model.prior());
//! ```

mod question;

pub use question::{Question, Reply, fewer_options_note};

use evoi_mdp::StateDistance;
use evoi_methods::{Method, MethodError, MethodOptions, Runner};
use evoi_query::{Belief, QueryError, QuerySize, RewardUncertainMdp, posterior};

/// What can go wrong in a session.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SessionError {
    /// `k` = 0.
    #[error("a query needs at least one option (k = 0)")]
    NoOptions,
    /// An answer while no question is open.
    #[error("no question is open: prepare the next question before answering")]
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
        "\"about equal\" is not an answer this session's operator model has; start it with a no-preference threshold"
    )]
    NoPreferenceUnavailable,
    /// A method failed.
    #[error(transparent)]
    Method(#[from] MethodError),
    /// The query math refused something (a belief of the wrong length, for example).
    #[error(transparent)]
    Query(#[from] QueryError),
}

/// How the session chooses its questions.
#[derive(Debug, Clone, PartialEq)]
pub struct SessionOptions {
    /// Options asked for per question (fewer when fewer candidates have weight or fewer
    /// distinct options exist; the question says why).
    pub k: usize,
    /// The method choosing each question.
    pub method: Method,
    /// Seed of the methods' draws: round r (1-based) uses [`round_seed`]`(seed, r)`.
    pub seed: u64,
    /// The methods' options, with the operator model the robot assumes (give it a
    /// no-preference threshold to allow "about equal").
    pub methods: MethodOptions,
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
    /// The question, for rounds asked in this process (`None` for rounds restored from a
    /// transcript).
    pub question: Option<Question>,
    /// The answer.
    pub reply: Reply,
    /// The belief the question was asked under.
    pub before: Belief,
    /// The belief after the answer (equal to `before` when no candidate could give it).
    pub after: Belief,
    /// Whether some candidate could give this answer (false leaves the belief unchanged).
    pub informative: bool,
}

/// Whether there is a question to ask.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// A question is open: [`Session::question`].
    Asking,
    /// At most one candidate has weight: nothing is left to ask.
    Certain,
}

/// An elicitation session on one model.
pub struct Session<'a> {
    runner: Runner<'a>,
    options: SessionOptions,
    start: Belief,
    rounds: Vec<Round>,
    open: Option<Question>,
}

impl std::fmt::Debug for Session<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Session")
            .field("options", &self.options)
            .field("rounds", &self.rounds.len())
            .field("open", &self.open.is_some())
            .finish_non_exhaustive()
    }
}

impl<'a> Session<'a> {
    /// A session on `model` (trajectory methods need `distance`) starting from `belief`.
    pub fn new(
        model: &'a RewardUncertainMdp,
        distance: Option<&'a (dyn StateDistance + Sync)>,
        options: SessionOptions,
        belief: Belief,
    ) -> Result<Self, SessionError> {
        if options.k == 0 {
            return Err(SessionError::NoOptions);
        }
        model.check_belief(&belief)?;
        let runner = Runner::new(model, distance, options.methods.clone());
        Ok(Self { runner, options, start: belief, rounds: Vec::new(), open: None })
    }

    /// Restores answered rounds (from a transcript): each as its reply and the beliefs before
    /// and after it, in order. The session continues from the last belief, with round numbers
    /// (and so seeds) after the restored ones; undo steps back through them too.
    pub fn restore(&mut self, rounds: Vec<(Reply, Belief, Belief)>) -> Result<(), SessionError> {
        for (reply, before, after) in rounds {
            self.runner.model().check_belief(&before)?;
            self.runner.model().check_belief(&after)?;
            let informative = before != after;
            let round = self.rounds.len() + 1;
            self.rounds.push(Round { round, question: None, reply, before, after, informative });
        }
        self.open = None;
        Ok(())
    }

    /// The model.
    pub fn model(&self) -> &'a RewardUncertainMdp {
        self.runner.model()
    }

    /// The options.
    pub fn options(&self) -> &SessionOptions {
        &self.options
    }

    /// The method runner (its trajectory context is shared by every round).
    pub fn runner(&self) -> &Runner<'a> {
        &self.runner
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
        self.open.as_ref()
    }

    /// Chooses the next question for the current belief (once; later calls keep it), unless at
    /// most one candidate has weight. Round r's question depends only on the belief, the
    /// options and r, so an undone round asks its question again.
    pub fn prepare(&mut self) -> Result<Status, SessionError> {
        if self.open.is_some() {
            return Ok(Status::Asking);
        }
        let belief = self.belief().clone();
        let support = belief.support().count();
        if support < 2 {
            return Ok(Status::Certain);
        }
        let n = self.model().num_candidates();
        let k = self.options.k.min(support).min(n);
        let round = self.rounds.len() + 1;
        let seed = round_seed(self.options.seed, round);
        let start = std::time::Instant::now();
        let result = self.runner.run(self.options.method, &belief, QuerySize::new(k, n)?, seed)?;
        let seconds = start.elapsed().as_secs_f64();
        let question = Question::new(self, round, belief, result, seconds, support)?;
        self.open = Some(question);
        Ok(Status::Asking)
    }

    /// Answers the open question and updates the belief by Bayes' rule under the question's
    /// response model. An answer that no candidate with weight could give leaves the belief
    /// unchanged (the round says so).
    pub fn answer(&mut self, reply: Reply) -> Result<&Round, SessionError> {
        let question = self.open.as_ref().ok_or(SessionError::NoQuestion)?;
        let index = question.response_index(reply)?;
        let before = question.belief.clone();
        let (after, informative) = match posterior(&before, &question.result.responses, index)? {
            Some(post) => (post, true),
            None => (before.clone(), false),
        };
        let question = self.open.take();
        let round = self.rounds.len() + 1;
        self.rounds.push(Round { round, question, reply, before, after, informative });
        Ok(&self.rounds[self.rounds.len() - 1])
    }

    /// Takes back the last answer: the belief before it is restored exactly, and its question
    /// is asked again. `None` when no round has been answered.
    pub fn undo(&mut self) -> Option<Round> {
        let last = self.rounds.pop()?;
        self.open = last.question.clone();
        Some(last)
    }
}
