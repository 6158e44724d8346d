//! A session's rules: when it stops, which answers count, and what undo takes back. Every front
//! end follows them by calling [`Session::advance`], [`Session::answer`],
//! [`Session::answer_simulated`], [`Session::undo`] and [`Session::finish`].

use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::{AnswerRecord, QueryRecord};
use crate::{Question, Reply, Round, RoundRecord, Session, SessionError, round_seed};

/// Why a session stopped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "reason", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Stop {
    /// It asked as many rounds as it may.
    AllRounds {
        /// The rounds.
        rounds: usize,
    },
    /// At most one candidate has weight: nothing is left to ask.
    Certain,
    /// The next question's EVOI is below the session's minimum.
    LowEvoi {
        /// The question's EVOI.
        evoi: f64,
        /// The minimum.
        min_evoi: f64,
    },
    /// The operator stopped it.
    Finished,
    /// Choosing the next question failed.
    Failed {
        /// The method's error.
        message: String,
    },
}

impl std::fmt::Display for Stop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Stop::AllRounds { rounds: 1 } => write!(f, "asked its one round"),
            Stop::AllRounds { rounds } => write!(f, "asked all {rounds} rounds"),
            Stop::Certain => f.write_str("the belief is certain"),
            Stop::LowEvoi { evoi, min_evoi } if *min_evoi != 0.0 && min_evoi.abs() < 1e-3 => {
                write!(f, "the next query's EVOI {evoi:.6} is below {min_evoi:e}")
            }
            Stop::LowEvoi { evoi, min_evoi } => {
                write!(f, "the next query's EVOI {evoi:.6} is below {min_evoi}")
            }
            Stop::Finished => f.write_str("the operator stopped"),
            Stop::Failed { message } => write!(f, "choosing the next question failed: {message}"),
        }
    }
}

impl Answered {
    /// What a person is told of an answer that is not counted.
    pub const NOT_COUNTED: &'static str = "No candidate with weight would give that answer, so it tells the robot nothing; please answer again (this round is not counted).";
}

/// Whether a question is open.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// A question is open: [`Session::question`].
    Asking,
    /// The session stopped: [`Session::stopped`] says why.
    Stopped,
}

/// What an answer did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Answered {
    /// It is a round now: [`Session::rounds`]' last.
    Counted,
    /// No candidate with weight would give it, so it tells the robot nothing: the belief is
    /// unchanged, no round is counted, and the question stays open to be answered again.
    NotCounted,
}

/// What undo took back.
#[derive(Debug, Clone)]
pub enum Undone {
    /// The session had stopped (the operator finished, or a stop before any answer): it asks
    /// again.
    Resumed,
    /// The last answer: its question is open again.
    Answer(Box<Round>),
}

impl Session<'_> {
    /// Decides whether the session goes on, and if it does opens the next question (chosen for
    /// the current belief; round r's question depends only on the belief, the settings and r,
    /// so an undone round asks its question again). It stops, in this order, after its last
    /// round, when at most one candidate has weight, and when the question's EVOI is below the
    /// minimum. A method that fails stops the session with its message (undo takes that back)
    /// and returns the error.
    pub fn advance(&mut self) -> Result<crate::Status, SessionError> {
        if self.stopped.is_some() {
            return Ok(Status::Stopped);
        }
        if self.rounds.len() >= self.settings.rounds {
            return Ok(self.stop(Stop::AllRounds { rounds: self.settings.rounds }));
        }
        if self.open.is_none() {
            let belief = self.belief().clone();
            let support = belief.support().count();
            if support < 2 {
                return Ok(self.stop(Stop::Certain));
            }
            let round = self.rounds.len() + 1;
            let seed = round_seed(self.settings.seed, round);
            let clock = Instant::now();
            let result = match self.runner.run(self.settings.method, &belief, self.settings.k, seed) {
                Ok(result) => result,
                Err(e) => {
                    self.stop(Stop::Failed { message: e.to_string() });
                    return Err(e.into());
                }
            };
            let seconds = clock.elapsed().as_secs_f64();
            self.open = Some(Question::new(self, round, belief, result, seconds)?);
        }
        let evoi = self.open.as_ref().map_or(0.0, |q| q.result.evoi);
        if let Some(min_evoi) = self.settings.min_evoi
            && evoi < min_evoi
        {
            let evoi = self.domain.model().candidate_optima()?.shown(evoi);
            return Ok(self.stop(Stop::LowEvoi { evoi, min_evoi }));
        }
        Ok(Status::Asking)
    }

    fn stop(&mut self, stop: Stop) -> Status {
        self.stopped = Some(stop);
        Status::Stopped
    }

    /// Answers the open question (a person's answer) and updates the belief by Bayes' rule
    /// under the question's response model. An answer no candidate with weight could give is
    /// not counted ([`Answered::NotCounted`]).
    pub fn answer(&mut self, reply: Reply) -> Result<Answered, SessionError> {
        let question = self.question().ok_or(SessionError::NoQuestion)?;
        let likelihoods = question.likelihoods(reply)?;
        match evoi_query::posterior_from(&question.belief, &likelihoods)? {
            Some(after) => {
                let regret = self.truth.map(|t| self.domain.model().regret(&after, t)).transpose()?;
                self.record(reply, after, true, regret, likelihoods)?;
                Ok(Answered::Counted)
            }
            None => Ok(Answered::NotCounted),
        }
    }

    /// The simulated operator answers the open question, drawing from its response model with
    /// the round's seed (so a resumed session draws what an uninterrupted one would, and every
    /// method of a study meets the same draws). Her answer always counts: one no candidate with
    /// weight gives leaves the belief unchanged (asking again would draw it again).
    pub fn answer_simulated(&mut self) -> Result<Reply, SessionError> {
        let truth = self.truth.ok_or(SessionError::NotSimulated)?;
        let question = self.question().ok_or(SessionError::NoQuestion)?;
        let reply = question
            .simulated_reply(truth, self.settings.seed, self.settings.ranked_answers)
            .ok_or(SessionError::NoQuestion)?;
        let likelihoods = question.likelihoods(reply)?;
        let posterior = evoi_query::posterior_from(&question.belief, &likelihoods)?;
        let informative = posterior.is_some();
        let after = posterior.unwrap_or_else(|| question.belief.clone());
        let regret = self.domain.model().regret(&after, truth)?;
        self.record(reply, after, informative, Some(regret), likelihoods)?;
        Ok(reply)
    }

    fn record(
        &mut self,
        reply: Reply,
        after: evoi_query::Belief,
        informative: bool,
        regret: Option<f64>,
        likelihoods: Vec<f64>,
    ) -> Result<(), SessionError> {
        let question = self.open.take().ok_or(SessionError::NoQuestion)?;
        let round = self.rounds.len() + 1;
        let query = match QueryRecord::new(self.domain, &question.belief, &question.result, question.seconds)
        {
            Ok(q) => q,
            Err(e) => {
                self.open = Some(question);
                return Err(e);
            }
        };
        let record = RoundRecord {
            round,
            query,
            answer: AnswerRecord::of(reply),
            before: question.belief.probabilities().to_vec(),
            posterior: after.probabilities().to_vec(),
            regret,
            // A choice's likelihoods are its query's responses, which the record holds already.
            ranking_likelihoods: matches!(reply, Reply::Ranking(_)).then_some(likelihoods),
        };
        let before = question.belief.clone();
        self.rounds.push(Round {
            round,
            question: Some(question),
            reply,
            before,
            after,
            informative,
            record,
        });
        Ok(())
    }

    /// Whether [`Session::undo`] resumes asking rather than takes back an answer: after the
    /// operator finished. (Any other stop would come again at once: undo takes back the answer
    /// before it, if there is one.)
    fn resumes(&self) -> bool {
        matches!(self.stopped, Some(Stop::Finished))
    }

    /// Whether undo has something to do.
    pub fn can_undo(&self) -> bool {
        self.resumes() || !self.rounds.is_empty()
    }

    /// Takes back the last action: the operator's finish (the session asks again), or else the
    /// last answer (the belief before it is restored exactly and its question is open again).
    /// `None` when there is nothing to take back.
    pub fn undo(&mut self) -> Option<Undone> {
        if self.resumes() {
            self.stopped = None;
            return Some(Undone::Resumed);
        }
        let last = self.rounds.pop()?;
        self.stopped = None;
        self.open = last.question.clone();
        Some(Undone::Answer(Box::new(last)))
    }

    /// Stops asking (the operator finished); undo takes it back.
    pub fn finish(&mut self) {
        if self.stopped.is_none() {
            self.stopped = Some(Stop::Finished);
        }
    }
}
