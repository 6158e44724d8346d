//! The server's sessions: each an [`evoi_session::Session`] with its transcript records, at
//! most a set number of them at once, each dropped after a set idle time. Answers, undo and
//! stopping go through the session type and [`crate::elicit`]'s stopping rule, as at a terminal.

use std::collections::HashMap;
use std::sync::{Arc, Mutex, PoisonError, TryLockError};
use std::time::{Duration, Instant};

use evoi_domain_file::LoadedDomain;
use evoi_session::{Reply, Session, SessionError};

use super::ServeOptions;
use super::api::ApiError;
use super::view::{AnsweredView, PlanView, QuestionView, StateView, path_view};
use crate::elicit::{CERTAIN, FINISHED, stop_reason};
use crate::render::likely_path;
use crate::transcript::{RoundRecord, Transcript, TranscriptHead};

/// One browser session.
pub(crate) struct Entry<'a> {
    domain: &'a LoadedDomain,
    session: Session<'a>,
    head: TranscriptHead,
    records: Vec<RoundRecord>,
    stopped: Option<String>,
    rounds: usize,
    min_evoi: f64,
}

impl std::fmt::Debug for Entry<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Entry").field("rounds", &self.records.len()).field("stopped", &self.stopped).finish()
    }
}

/// What the operator could not do, as the page is told.
fn session_error(e: SessionError) -> ApiError {
    match e {
        SessionError::OutOfRange { .. } | SessionError::NoPreferenceUnavailable => {
            ApiError::new(422, e.to_string())
        }
        SessionError::NoQuestion => ApiError::new(409, e.to_string()),
        other => ApiError::internal(other.to_string()),
    }
}

impl<'a> Entry<'a> {
    /// A session from the file's prior, with its first question chosen.
    pub(crate) fn new(domain: &'a LoadedDomain, options: &ServeOptions) -> Result<Self, ApiError> {
        let prior = domain.model.prior().clone();
        let session =
            Session::new(&domain.model, Some(domain.distance()), options.session.clone(), prior.clone())
                .map_err(session_error)?;
        let head = TranscriptHead::new(domain, session.options(), &prior, None);
        let mut entry = Self {
            domain,
            session,
            head,
            records: Vec::new(),
            stopped: None,
            rounds: options.rounds,
            min_evoi: options.min_evoi,
        };
        entry.advance();
        Ok(entry)
    }

    /// Prepares the next question, or records why there is none (a method that fails ends the
    /// session with its message, which undo can take back).
    fn advance(&mut self) {
        self.stopped = match stop_reason(&mut self.session, self.rounds, self.min_evoi, |s| s.prepare()) {
            Ok(reason) => reason,
            Err(e) => Some(format!("choosing the next question failed: {e:#}")),
        };
    }

    fn ended(&self) -> Result<(), ApiError> {
        match &self.stopped {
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
        let question =
            self.session.question().cloned().ok_or_else(|| session_error(SessionError::NoQuestion))?;
        let round = self.session.answer(reply).map_err(session_error)?.clone();
        if !round.informative {
            self.session.undo();
            return Ok(Some(
                "No candidate with weight would give that answer, so it tells the robot nothing; please answer again (this round is not counted).".into(),
            ));
        }
        match RoundRecord::new(self.domain, &question, &round, None) {
            Ok(record) => self.records.push(record),
            Err(e) => {
                // The session and its records stay in step: the answer is not kept.
                self.session.undo();
                return Err(ApiError::internal(format!("{e:#}")));
            }
        }
        self.advance();
        Ok(None)
    }

    /// Whether undo resumes asking rather than takes back an answer: after Finish, or when a
    /// session stopped before its first answer for a reason other than a certain belief.
    fn resumes(&self) -> bool {
        match self.stopped.as_deref() {
            Some(FINISHED) => true,
            Some(CERTAIN) | None => false,
            Some(_) => self.session.rounds().is_empty(),
        }
    }

    /// Takes back the last action: Finish (asking again), or else the last answer, whose
    /// question is asked again.
    pub(crate) fn undo(&mut self) -> Result<Option<String>, ApiError> {
        if self.resumes() {
            self.advance();
            return Ok(Some("Asking again.".into()));
        }
        let Some(undone) = self.session.undo() else {
            return Err(ApiError::new(409, "there is no answer to take back yet"));
        };
        self.records.pop();
        self.advance();
        Ok(Some(format!("Took back the answer of round {}; its question again.", undone.round)))
    }

    /// Whether undo has something to do.
    fn can_undo(&self) -> bool {
        self.resumes() || !self.session.rounds().is_empty()
    }

    /// Stops asking.
    pub(crate) fn finish(&mut self) {
        if self.stopped.is_none() {
            self.stopped = Some(FINISHED.into());
        }
    }

    /// The transcript so far (schema `evoi-transcript/1`, which `evoi elicit --resume` reads).
    pub(crate) fn transcript(&self) -> Transcript {
        let stopped = self.stopped.clone().unwrap_or_else(|| {
            format!("in progress: {} of at most {} rounds answered", self.records.len(), self.rounds)
        });
        self.head.transcript(&self.records, self.session.belief(), stopped)
    }

    /// The state the page shows.
    pub(crate) fn view(&self, id: &str, notice: Option<String>) -> Result<StateView, ApiError> {
        let internal = |e: evoi_query::QueryError| ApiError::internal(e.to_string());
        let belief = self.session.belief();
        let question = match (&self.stopped, self.session.question()) {
            (None, Some(q)) => Some(QuestionView::new(self.domain, q)),
            _ => None,
        };
        let plan = match &self.stopped {
            Some(_) => {
                let model = &self.domain.model;
                let policy = model.optimal_for(belief).map_err(internal)?.policy;
                let values = model.values(&policy).map_err(internal)?;
                let path = likely_path(model.mdp(), &policy);
                Some(PlanView { path: path_view(self.domain, &path, Vec::new()), values })
            }
            None => None,
        };
        Ok(StateView {
            session: id.to_string(),
            status: if self.stopped.is_some() { "done" } else { "asking" },
            stopped: self.stopped.clone(),
            notice,
            answered: self.records.len(),
            max_rounds: self.rounds,
            belief: belief.probabilities().to_vec(),
            can_undo: self.can_undo(),
            question,
            history: self
                .records
                .iter()
                .map(|r| AnsweredView {
                    round: r.round,
                    kind: r.query["kind"].as_str().unwrap_or("policy").to_string(),
                    answer: r.answer,
                    posterior: r.posterior.clone(),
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
        let id = super::random_hex(8).map_err(ApiError::internal)?;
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
