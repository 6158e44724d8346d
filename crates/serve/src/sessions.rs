//! The server's sessions: each an [`evoi_session::Session`], at most a set number of them at
//! once, each dropped after a set idle time. Answers, undo, stopping and transcripts are the
//! session's, as at a terminal; this file only turns them into what the page is told.

use std::collections::HashMap;
use std::sync::{Arc, Mutex, PoisonError, TryLockError};
use std::time::{Duration, Instant};

use evoi_domain::Domain;
use evoi_session::{Answered, Reply, Session, SessionError, Transcript, Undone};

use crate::ServeOptions;
use crate::api::ApiError;
use crate::view::{AnsweredView, BeliefSummaryView, PlanView, QuestionView, StateView, path_view};
use evoi_domain::{likely_path, repeat_note};

/// One browser session.
pub(crate) struct Entry<'a> {
    session: Session<'a>,
}

impl std::fmt::Debug for Entry<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Entry").field("session", &self.session).finish()
    }
}

/// What the operator could not do, as the page is told.
fn session_error(e: SessionError) -> ApiError {
    match e {
        SessionError::OutOfRange { .. }
        | SessionError::NoPreferenceUnavailable
        | SessionError::RankingUnavailable { .. }
        | SessionError::NotARanking { .. } => ApiError::new(422, e.to_string()),
        SessionError::NoQuestion => ApiError::new(409, e.to_string()),
        other => ApiError::internal(other.to_string()),
    }
}

impl<'a> Entry<'a> {
    /// A session from the file's prior (or from the transcript the server resumes), with its
    /// first question chosen.
    pub(crate) fn new(domain: &'a Domain, options: &ServeOptions) -> Result<Self, ApiError> {
        let session = match &options.resume {
            Some(transcript) => {
                let mut session = Session::resume(domain, transcript).map_err(session_error)?;
                let s = &options.settings;
                session.set_limits(s.rounds, s.min_evoi).map_err(session_error)?;
                session
            }
            None => Session::new(domain, options.settings.clone(), domain.model().prior().clone())
                .map_err(session_error)?,
        };
        let mut entry = Self { session };
        entry.advance();
        Ok(entry)
    }

    /// Prepares the next question, or lets the session record why there is none (a method that
    /// fails stops the session with its message, which undo can take back).
    fn advance(&mut self) {
        let _ = self.session.advance();
    }

    fn ended(&self) -> Result<(), ApiError> {
        match self.session.stopped() {
            Some(reason) => Err(ApiError::new(
                409,
                format!("the session has ended ({reason}); undo to change the last answer"),
            )),
            None => Ok(()),
        }
    }

    /// Answers the open question; an answer no candidate with weight would give is not counted
    /// and the notice says so.
    pub(crate) fn answer(&mut self, reply: Reply) -> Result<Option<String>, ApiError> {
        self.ended()?;
        if self.session.answer(reply).map_err(session_error)? == Answered::NotCounted {
            return Ok(Some(Answered::NOT_COUNTED.into()));
        }
        self.advance();
        Ok(None)
    }

    /// The reply ranking the open question's options in `order` (0-based), checked by the
    /// question.
    pub(crate) fn ranking_reply(&self, order: &[usize]) -> Result<Reply, ApiError> {
        let question = self.session.question().ok_or_else(|| session_error(SessionError::NoQuestion))?;
        question.ranking_reply(order).map_err(session_error)
    }

    /// An answer sent to the question of `round`: a 409 unless that question is the one open
    /// (another tab may have answered it meanwhile, or ended the session).
    pub(crate) fn check_round(&self, round: usize) -> Result<(), ApiError> {
        let answered = self.session.rounds().len();
        if round <= answered {
            let now = match self.session.stopped() {
                Some(reason) => format!("the session has ended since ({reason})"),
                None => format!("the question open is round {}", answered + 1),
            };
            return Err(ApiError::new(
                409,
                format!(
                    "this answer is to the question of round {round}, which was answered meanwhile (in another \
                     tab?); {now}: here it is"
                ),
            ));
        }
        self.ended()?;
        if round != answered + 1 {
            return Err(ApiError::new(
                409,
                format!(
                    "no question of round {round} has been asked; the question open is round {}",
                    answered + 1
                ),
            ));
        }
        Ok(())
    }

    /// Takes back the last action: Finish (asking again), or else the last answer, whose
    /// question is asked again.
    pub(crate) fn undo(&mut self) -> Result<Option<String>, ApiError> {
        let notice = match self.session.undo() {
            Some(Undone::Resumed) => "Asking again.".to_string(),
            Some(Undone::Answer(round)) => {
                format!("Took back the answer of round {}; its question again.", round.round)
            }
            None => return Err(ApiError::new(409, "there is no answer to take back yet")),
        };
        self.advance();
        Ok(Some(notice))
    }

    /// Stops asking.
    pub(crate) fn finish(&mut self) {
        self.session.finish();
    }

    /// The transcript so far (schema `evoi-transcript/2`, which `evoi elicit --resume` reads).
    pub(crate) fn transcript(&self) -> Transcript {
        self.session.transcript()
    }

    /// The state the page shows.
    pub(crate) fn view(&self, id: &str, notice: Option<String>) -> Result<StateView, ApiError> {
        let internal = |e: evoi_query::QueryError| ApiError::internal(e.to_string());
        let domain = self.session.domain();
        let belief = self.session.belief();
        let stopped = self.session.stopped();
        let question = self.session.question().map(|q| QuestionView::new(domain, q));
        let plan = match stopped {
            Some(_) => {
                let model = domain.model();
                let policy = model.optimal_for(belief).map_err(internal)?.policy;
                let values = model.values(&policy).map_err(internal)?;
                let path = likely_path(model.mdp(), &policy);
                let note = repeat_note("The plan", model.mdp(), &path);
                Some(PlanView { path: path_view(domain, &path, Vec::new()), note, values })
            }
            None => None,
        };
        Ok(StateView {
            session: id.to_string(),
            status: if stopped.is_some() { "done" } else { "asking" },
            stopped: stopped.map(ToString::to_string),
            notice,
            answered: self.session.rounds().len(),
            max_rounds: self.session.settings().rounds,
            belief: belief.probabilities().to_vec(),
            belief_summary: BeliefSummaryView::of(belief),
            can_undo: self.session.can_undo(),
            question,
            history: self
                .session
                .rounds()
                .iter()
                .map(|r| AnsweredView {
                    round: r.round,
                    kind: r.record.query.kind,
                    answer: r.record.answer.clone(),
                    posterior: r.record.posterior.clone(),
                })
                .collect(),
            plan,
        })
    }
}

/// A session and when it was last used.
struct Slot<'a> {
    entry: Mutex<Entry<'a>>,
    used: Mutex<Instant>,
}

/// Every open session, bounded in number and idle time.
pub(crate) struct Sessions<'a> {
    slots: Mutex<HashMap<String, Arc<Slot<'a>>>>,
    limit: usize,
    idle: Duration,
}

impl std::fmt::Debug for Sessions<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Sessions")
            .field("limit", &self.limit)
            .field("idle", &self.idle)
            .finish_non_exhaustive()
    }
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

impl<'a> Sessions<'a> {
    pub(crate) fn new(limit: usize, idle: Duration) -> Self {
        Self { slots: Mutex::new(HashMap::new()), limit, idle }
    }

    /// Drops the sessions idle for longer than the idle time (a session busy with a request is
    /// in use, not idle).
    fn expire(&self, slots: &mut HashMap<String, Arc<Slot<'a>>>) {
        let now = Instant::now();
        // A session whose request failed part way (a poisoned lock) is dropped: it may be half
        // updated.
        slots.retain(|_, slot| match slot.entry.try_lock() {
            Err(TryLockError::WouldBlock) => true,
            Err(TryLockError::Poisoned(_)) => false,
            Ok(_) => now.duration_since(*lock(&slot.used)) <= self.idle,
        });
    }

    fn full(&self, slots: &mut HashMap<String, Arc<Slot<'a>>>) -> Result<(), ApiError> {
        self.expire(slots);
        if slots.len() >= self.limit {
            return Err(ApiError::new(
                429,
                format!(
                    "{} sessions are open, the most this server keeps (--max-sessions); finish one or wait for one to expire",
                    slots.len()
                ),
            ));
        }
        Ok(())
    }

    /// Opens a session made by `make` (which chooses its first question, outside the lock) under
    /// a new random id.
    pub(crate) fn open(
        &self,
        make: impl FnOnce() -> Result<Entry<'a>, ApiError>,
    ) -> Result<(String, StateView), ApiError> {
        self.full(&mut lock(&self.slots))?;
        let entry = make()?;
        let id = crate::random_hex(8).map_err(ApiError::internal)?;
        let view = entry.view(&id, None)?;
        let mut slots = lock(&self.slots);
        self.full(&mut slots)?;
        slots.insert(
            id.clone(),
            Arc::new(Slot { entry: Mutex::new(entry), used: Mutex::new(Instant::now()) }),
        );
        Ok((id, view))
    }

    /// Runs `work` on session `id`, which is then used now.
    pub(crate) fn with<T>(
        &self,
        id: &str,
        work: impl FnOnce(&mut Entry<'a>) -> Result<T, ApiError>,
    ) -> Result<T, ApiError> {
        let slot = {
            let mut slots = lock(&self.slots);
            self.expire(&mut slots);
            slots.get(id).cloned().ok_or_else(|| {
                ApiError::new(404, format!("no session {id:?}: it may have expired after {} s idle; reload the page to start a new one", self.idle.as_secs()))
            })?
        };
        let out = match slot.entry.lock() {
            Ok(mut entry) => work(&mut entry),
            Err(_) => {
                lock(&self.slots).remove(id);
                return Err(ApiError::internal(
                    "this session failed on an earlier request; reload the page to start a new one",
                ));
            }
        };
        *lock(&slot.used) = Instant::now();
        out
    }

    /// Closes session `id`.
    pub(crate) fn close(&self, id: &str) -> Result<(), ApiError> {
        match lock(&self.slots).remove(id) {
            Some(_) => Ok(()),
            None => Err(ApiError::new(404, format!("no session {id:?}"))),
        }
    }
}
