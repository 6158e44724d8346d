//! `evoi.Session`: the elicitation session of the command line and the browser
//! (`evoi_session::Session`), owning the domain it borrows. Its rules (when it stops, which
//! answers count, undo) and its transcripts are the library's.

use std::path::PathBuf;
use std::sync::Arc;

use evoi_domain::Domain;
use evoi_session::{Answered, Reply, SessionSettings, Status, Transcript, TranscriptFile};
use numpy::PyArray1;
use pyo3::prelude::*;

use crate::error::{invalid, py_err};
use crate::model::Model;
use crate::query::{AboutEqual, QueryResult, SettingsArgs, belief_array, parse_method};

type Inner<'a> = evoi_session::Session<'a>;

/// A round as Python sees it: the answer, the belief before and the belief after.
type RoundTuple<'py> = (PyAnswer, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// An answer as Python sees it: an option's index (the number of options for "about equal"),
/// or a ranking as a list of indices, best first.
#[derive(Debug, IntoPyObject)]
pub(crate) enum PyAnswer {
    /// 0-based; the number of options for "about equal".
    Index(usize),
    /// 0-based, best first.
    Ranking(Vec<usize>),
}

self_cell::self_cell!(
    /// A session and the domain it borrows.
    struct Owned {
        owner: Arc<Domain>,
        #[not_covariant]
        dependent: Inner,
    }
);

/// Rounds of questions, each chosen for the current belief; answers, undo, and the belief.
#[pyclass(module = "evoi")]
pub(crate) struct Session {
    model: Model,
    inner: Owned,
}

impl std::fmt::Debug for Session {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Session").field("model", &self.model).finish_non_exhaustive()
    }
}

/// A reply as Python numbers it: 0-based, the number of options for "about equal", a list for
/// a ranking.
fn answer_index(reply: Reply, options: usize) -> PyAnswer {
    match reply {
        Reply::Option(j) => PyAnswer::Index(j),
        Reply::NoPreference => PyAnswer::Index(options),
        Reply::Ranking(ranking) => PyAnswer::Ranking(ranking.order().collect()),
    }
}

impl Session {
    fn reply(&self, answer: i64) -> PyResult<Reply> {
        let options = self
            .inner
            .with_dependent(|_, s| s.question().map(|q| q.options()))
            .ok_or_else(|| invalid("no question is open: call question() before answering"))?;
        let equal = self.inner.with_dependent(|_, s| s.question().is_some_and(|q| q.allows_no_preference()));
        let range = if equal {
            format!("options 0 to {}, and {options} for \"about equal\"", options - 1)
        } else {
            format!("options 0 to {}", options - 1)
        };
        match usize::try_from(answer) {
            Ok(j) if j < options => Ok(Reply::Option(j)),
            Ok(j) if j == options && equal => Ok(Reply::NoPreference),
            _ => Err(invalid(format!("answer {answer}: the question has {range}"))),
        }
    }

    /// A ranking from a list or tuple of option indices, checked by the question.
    fn ranking(&self, answer: &Bound<'_, PyAny>) -> PyResult<Reply> {
        let bad = || {
            invalid(format!(
                "answer {answer}: a ranking is a list of the options' indices (ints), best first"
            ))
        };
        let mut order = Vec::new();
        // A ranking orders at most MAX_RANKED_OPTIONS options: one more item is enough to refuse
        // a longer sequence (or an endless one) without reading it all.
        for item in answer.try_iter()?.take(evoi_query::MAX_RANKED_OPTIONS + 1) {
            let item = item?;
            if item.is_instance_of::<pyo3::types::PyBool>() {
                return Err(bad());
            }
            // A negative or huge index is no option's: the question refuses it with the rest.
            let index: i64 = item.extract().map_err(|_| bad())?;
            order.push(usize::try_from(index).unwrap_or(usize::MAX));
        }
        self.inner
            .with_dependent(|_, s| s.question().map(|q| q.ranking_reply(&order)))
            .ok_or_else(|| invalid("no question is open: call question() before answering"))?
            .map_err(py_err)
    }

    fn give<'py>(&mut self, py: Python<'py>, reply: Reply) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        let inner = &mut self.inner;
        let answered = py.detach(|| inner.with_dependent_mut(|_, s| s.answer(reply))).map_err(py_err)?;
        Ok(match answered {
            Answered::Counted => Some(self.belief(py)),
            Answered::NotCounted => None,
        })
    }

    fn from_transcript(
        py: Python<'_>,
        model: &Model,
        transcript: Transcript,
        rounds: Option<usize>,
        min_evoi: Option<f64>,
    ) -> PyResult<Self> {
        let domain = Arc::clone(&model.domain);
        let inner = py
            .detach(|| {
                Owned::try_new(domain, |d| {
                    let mut s = evoi_session::Session::resume(d, &transcript)?;
                    let settings = s.settings().clone();
                    s.set_limits(rounds.unwrap_or(settings.rounds), min_evoi.or(settings.min_evoi))?;
                    Ok::<_, evoi_session::SessionError>(s)
                })
            })
            .map_err(py_err)?;
        Ok(Self { model: model.clone(), inner })
    }
}

#[pymethods]
impl Session {
    /// A session on `model` from `belief` (default: the prior), asking questions of k options
    /// chosen by `method`. Options left out take the library's defaults for a session a person
    /// answers (as `evoi elicit` does): k 2, the method query-projection on grid worlds and
    /// greedy otherwise, 5 rounds, stopping below an EVOI of 1e-9, "about equal" within 2%
    /// (`about_equal="off"` removes it). With `truth`, a simulated operator holding that
    /// candidate's reward answers `answer_simulated()`, ranking every option of questions of 3
    /// to 5 options with `ranked_answers=True`.
    #[new]
    #[pyo3(signature = (model, k=None, method=None, belief=None, *, beta=None, about_equal=None, seed=None,
        length=None, samples=None, starts=None, backend=None, time_limit=None, budget=None, objective=None, rounds=None, min_evoi=None,
        truth=None, ranked_answers=false))]
    fn new(
        py: Python<'_>,
        model: &Model,
        k: Option<usize>,
        method: Option<&str>,
        belief: Option<&Bound<'_, PyAny>>,
        beta: Option<f64>,
        about_equal: Option<AboutEqual>,
        seed: Option<u64>,
        length: Option<usize>,
        samples: Option<usize>,
        starts: Option<String>,
        backend: Option<String>,
        time_limit: Option<f64>,
        budget: Option<f64>,
        objective: Option<String>,
        rounds: Option<usize>,
        min_evoi: Option<f64>,
        truth: Option<usize>,
        ranked_answers: bool,
    ) -> PyResult<Self> {
        let base = SessionSettings::new(&model.domain);
        let args = SettingsArgs {
            beta,
            about_equal,
            length,
            samples,
            starts,
            backend,
            time_limit,
            budget,
            objective,
        };
        let settings = SessionSettings {
            method: method.map(parse_method).transpose()?.unwrap_or(base.method),
            k: k.unwrap_or(base.k),
            seed: seed.unwrap_or(base.seed),
            rounds: rounds.unwrap_or(base.rounds),
            min_evoi: min_evoi.or(base.min_evoi),
            options: args.apply(base.options)?,
            ranked_answers,
        };
        let belief = model.belief(belief)?;
        let domain = Arc::clone(&model.domain);
        let inner = py
            .detach(|| {
                Owned::try_new(domain, |d| {
                    let s = evoi_session::Session::new(d, settings, belief)?;
                    match truth {
                        Some(t) => s.with_simulated_operator(t),
                        None => Ok(s),
                    }
                })
            })
            .map_err(py_err)?;
        Ok(Self { model: model.clone(), inner })
    }

    /// The session a transcript saved (a file written by `save`, `evoi elicit --transcript`
    /// or the browser page), continuing after its last round with its settings; `rounds` and
    /// `min_evoi` may change.
    #[staticmethod]
    #[pyo3(signature = (model, path, *, rounds=None, min_evoi=None))]
    fn resume(
        py: Python<'_>,
        model: &Model,
        path: PathBuf,
        rounds: Option<usize>,
        min_evoi: Option<f64>,
    ) -> PyResult<Self> {
        let transcript = py.detach(|| TranscriptFile::read(&path)).map_err(py_err)?;
        Self::from_transcript(py, model, transcript, rounds, min_evoi)
    }

    /// As `resume`, from a transcript's JSON text.
    #[staticmethod]
    #[pyo3(signature = (model, text, *, rounds=None, min_evoi=None))]
    fn from_json(
        py: Python<'_>,
        model: &Model,
        text: &str,
        rounds: Option<usize>,
        min_evoi: Option<f64>,
    ) -> PyResult<Self> {
        let transcript = Transcript::from_json(text, "<string>").map_err(py_err)?;
        Self::from_transcript(py, model, transcript, rounds, min_evoi)
    }

    /// The open question, chosen now if none is open; None when the session has stopped
    /// (`stopped` says why: its rounds, a certain belief, a question worth less than
    /// `min_evoi`, or `finish()`).
    fn question(&mut self, py: Python<'_>) -> PyResult<Option<QueryResult>> {
        let inner = &mut self.inner;
        let status = py.detach(|| inner.with_dependent_mut(|_, s| s.advance())).map_err(py_err)?;
        if status == Status::Stopped {
            return Ok(None);
        }
        let model = &self.model;
        self.inner
            .with_dependent(|_, s| {
                s.question().map(|q| QueryResult::new(py, model, &q.result, Some(q.round)))
            })
            .transpose()
    }

    /// Why the session stopped, in words; None while it goes on.
    #[getter]
    fn stopped(&self) -> Option<String> {
        self.inner.with_dependent(|_, s| s.stopped().map(ToString::to_string))
    }

    /// Answers the open question with option `answer` (0-based), with "about equal" when
    /// `answer` equals the number of options, or with a ranking of every option (a list of
    /// indices, best first; questions of 3 to 5 options); returns the belief after it, or None
    /// when no candidate with weight gives that answer (then it is not counted, and the question
    /// stays open).
    fn answer<'py>(
        &mut self,
        py: Python<'py>,
        answer: &Bound<'py, PyAny>,
    ) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        // True and False are ints to Python, but no option's number.
        if answer.is_instance_of::<pyo3::types::PyBool>() {
            return Err(invalid(format!("answer {answer}: expected an option's index (an int), not a bool")));
        }
        // An index (a Python or numpy int), else any sequence of them: a ranking.
        let reply = match answer.extract::<i64>() {
            Ok(index) => self.reply(index)?,
            Err(_) if answer.try_iter().is_ok() && !answer.is_instance_of::<pyo3::types::PyString>() => {
                self.ranking(answer)?
            }
            Err(_) => {
                return Err(invalid(format!(
                    "answer {answer}: expected an option's index (an int) or a ranking (a list of them)"
                )));
            }
        };
        self.give(py, reply)
    }

    /// Answers the open question with "about equal" (a session with `about_equal` only).
    fn about_equal<'py>(&mut self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        self.give(py, Reply::NoPreference)
    }

    /// The simulated operator (`truth`) answers the open question, as `evoi simulate` draws it;
    /// returns her answer, numbered as in `answer()`. It always counts.
    fn answer_simulated(&mut self, py: Python<'_>) -> PyResult<PyAnswer> {
        let inner = &mut self.inner;
        py.detach(|| {
            inner.with_dependent_mut(|_, s| {
                let options = s.question().map_or(0, |q| q.options());
                s.answer_simulated().map(|r| answer_index(r, options))
            })
        })
        .map_err(py_err)
    }

    /// Takes back the last answer (its question is open again), or a stop that undo may take
    /// back (after `finish()`); False when there is nothing to take back.
    fn undo(&mut self) -> bool {
        self.inner.with_dependent_mut(|_, s| s.undo().is_some())
    }

    /// Stops asking (undo takes it back).
    fn finish(&mut self) {
        self.inner.with_dependent_mut(|_, s| s.finish());
    }

    /// The answer a simulated operator holding candidate `truth`'s reward would give to the
    /// open question, drawn from its response model with the round's seed (as `evoi simulate`
    /// does), without answering: an option, or the number of options for "about equal"; None
    /// when it can give none.
    fn simulated_answer(&self, truth: i64) -> PyResult<Option<PyAnswer>> {
        let n = self.model.model().num_candidates();
        let truth = crate::arrays::index(truth, n, "truth")?;
        self.inner.with_dependent(|_, s| {
            let q = s.question().ok_or_else(|| invalid("no question is open: call question() first"))?;
            let seed = s.settings().seed;
            Ok(q.simulated_reply(truth, seed, s.settings().ranked_answers)
                .map(|r| answer_index(r, q.options())))
        })
    }

    /// The transcript so far as JSON (schema `evoi-transcript/2`), which `Session.from_json`,
    /// `evoi elicit --resume` and `evoi serve --resume` read.
    fn transcript(&self) -> String {
        self.inner.with_dependent(|_, s| s.transcript().to_json())
    }

    /// Writes the transcript to `path`, whole. An existing file is replaced only when it is
    /// this session's earlier transcript (or one without answered rounds); another session's
    /// answered rounds only with `overwrite=True`, and a file that is not a transcript never.
    #[pyo3(signature = (path, overwrite = false))]
    fn save(&self, py: Python<'_>, path: PathBuf, overwrite: bool) -> PyResult<()> {
        let transcript = self.inner.with_dependent(|_, s| s.transcript());
        py.detach(|| TranscriptFile::new(&path, &transcript, overwrite)?.write(&transcript)).map_err(py_err)
    }

    /// The current belief, (n,).
    #[getter]
    fn belief<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.with_dependent(|_, s| belief_array(py, s.belief()))
    }

    /// The answered rounds: `(answer, belief before, belief after)` each, the answer as in
    /// `answer()`.
    #[getter]
    fn rounds<'py>(&self, py: Python<'py>) -> Vec<RoundTuple<'py>> {
        self.inner.with_dependent(|_, s| {
            s.rounds()
                .iter()
                .map(|r| {
                    let options = r.record.query.options.len();
                    (answer_index(r.reply, options), belief_array(py, &r.before), belief_array(py, &r.after))
                })
                .collect()
        })
    }

    /// The model.
    #[getter]
    fn model(&self) -> Model {
        self.model.clone()
    }

    /// The plan for the current belief: `(policy (S,), expected value)`.
    fn plan<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyArray1<i64>>, f64)> {
        let belief = self.inner.with_dependent(|_, s| s.belief().clone());
        let model = self.model.model();
        let (solution, value) = py
            .detach(|| {
                Ok::<_, evoi_query::QueryError>((model.optimal_for(&belief)?, model.best_value(&belief)?))
            })
            .map_err(py_err)?;
        Ok((crate::model::policy_array(py, &solution.policy), value))
    }
}
