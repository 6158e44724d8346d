//! `evoi.Session`: the elicitation session of the command line and the browser
//! (`evoi_session::Session`), owning the model it borrows.

use std::sync::Arc;

use evoi_domain_file::LoadedDomain;
use evoi_session::{Reply, SessionOptions, Status};
use numpy::PyArray1;
use pyo3::prelude::*;

use crate::error::{invalid, py_err};
use crate::model::Model;
use crate::query::{QueryResult, belief_array, method_options, parse_method};

type Inner<'a> = evoi_session::Session<'a>;

/// A round as Python sees it: the answer, the belief before and the belief after.
type RoundTuple<'py> = (Option<usize>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

self_cell::self_cell!(
    /// A session and the domain it borrows.
    struct Owned {
        owner: Arc<LoadedDomain>,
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

impl Session {
    fn reply(&self, answer: usize) -> PyResult<Reply> {
        let options = self
            .inner
            .with_dependent(|_, s| s.question().map(|q| q.options()))
            .ok_or_else(|| invalid("no question is open: call question() before answering"))?;
        match answer {
            j if j < options => Ok(Reply::Option(j)),
            j if j == options => Ok(Reply::NoPreference),
            j => Err(invalid(format!(
                "answer {j}: the question has options 0 to {}, and {options} for \"about equal\" where the \
                 session allows it",
                options - 1
            ))),
        }
    }

    fn give<'py>(&mut self, py: Python<'py>, reply: Reply) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let after =
            self.inner.with_dependent_mut(|_, s| s.answer(reply).map(|r| r.after.clone())).map_err(py_err)?;
        Ok(belief_array(py, &after))
    }
}

#[pymethods]
impl Session {
    /// A session on `model` from `belief` (default: the prior), asking k-option questions
    /// chosen by `method`.
    #[new]
    #[pyo3(signature = (model, k=2, method="greedy", belief=None, *, beta=None, no_preference=None, seed=0,
        length=4, samples=20))]
    fn new(
        model: &Model,
        k: usize,
        method: &str,
        belief: Option<&Bound<'_, PyAny>>,
        beta: Option<f64>,
        no_preference: Option<f64>,
        seed: u64,
        length: usize,
        samples: usize,
    ) -> PyResult<Self> {
        let options = SessionOptions {
            k,
            method: parse_method(method)?,
            seed,
            methods: method_options(beta, no_preference, length, samples)?,
        };
        let belief = model.belief(belief)?;
        let inner = Owned::try_new(Arc::clone(&model.domain), |d| {
            evoi_session::Session::new(&d.model, Some(d.distance()), options, belief)
        })
        .map_err(py_err)?;
        Ok(Self { model: model.clone(), inner })
    }

    /// The open question, chosen now if none is open; None when at most one candidate has
    /// weight (nothing is left to ask).
    fn question(&mut self, py: Python<'_>) -> PyResult<Option<QueryResult>> {
        let inner = &mut self.inner;
        let status = py.detach(|| inner.with_dependent_mut(|_, s| s.prepare())).map_err(py_err)?;
        if status == Status::Certain {
            return Ok(None);
        }
        let model = &self.model;
        self.inner
            .with_dependent(|_, s| {
                s.question().map(|q| QueryResult::new(py, model, &q.result, Some(q.round)))
            })
            .transpose()
    }

    /// Answers the open question with option `answer` (0-based), or with "about equal" when
    /// `answer` equals the number of options; returns the belief after it.
    fn answer<'py>(&mut self, py: Python<'py>, answer: usize) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let reply = self.reply(answer)?;
        self.give(py, reply)
    }

    /// Answers the open question with "about equal" (a session with `no_preference` only).
    fn about_equal<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.give(py, Reply::NoPreference)
    }

    /// Takes back the last answer (its question is open again); False when none was given.
    fn undo(&mut self) -> bool {
        self.inner.with_dependent_mut(|_, s| s.undo().is_some())
    }

    /// The answer a simulated operator holding candidate `truth`'s reward gives to the open
    /// question, drawn from its response model with the round's seed (as `evoi simulate` does):
    /// an option, or the number of options for "about equal"; None when it can give none.
    fn simulated_answer(&self, truth: i64) -> PyResult<Option<usize>> {
        let n = self.model.model().num_candidates();
        let truth = crate::arrays::index(truth, n, "truth")?;
        self.inner.with_dependent(|_, s| {
            let q = s.question().ok_or_else(|| invalid("no question is open: call question() first"))?;
            let seed = s.options().seed;
            Ok(q.simulated_reply(truth, seed).map(|r| match r {
                Reply::Option(j) => j,
                Reply::NoPreference => q.options(),
            }))
        })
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
                    let answer = match r.reply {
                        Reply::Option(j) => Some(j),
                        Reply::NoPreference => r.question.as_ref().map(|q| q.options()),
                    };
                    (answer, belief_array(py, &r.before), belief_array(py, &r.after))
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
        let belief = self.belief(py);
        self.model.solve(py, Some(belief.as_any()))
    }
}
