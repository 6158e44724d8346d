//! `evoi.study`'s engine: the simulated-user study `evoi simulate` runs (`evoi_study`), whole,
//! one shard of it, or merged from its shards' text, with the four files it writes.

use std::path::PathBuf;

use evoi_methods::Settings;
use evoi_study::{IntervalKind, Shard, SimulateOptions, StudyFiles};
use pyo3::prelude::*;
use pyo3::types::PyString;

use crate::error::{invalid, py_err};
use crate::model::Model;
use crate::query::{AboutEqual, SettingsArgs, parse_method};

/// A simulated-user study's results: the four files `evoi simulate --out DIR` writes, as text,
/// byte for byte.
#[pyclass(module = "evoi", frozen, get_all)]
#[derive(Debug)]
pub(crate) struct Study {
    /// `simulate.csv`: one row per method, truth, seed and round (regret, belief on the truth, the
    /// EVOI of the question answered).
    rows: String,
    /// `simulate-summary.csv`: mean regret per method and round with its 95% interval and what
    /// it is over (the independent units and how many).
    summary: String,
    /// `simulate-paired.csv`: every two methods' paired regret difference per round, its
    /// interval and Wilcoxon signed-rank test.
    paired: String,
    /// `simulate.svg`: regret against rounds.
    svg: String,
    /// The sessions run: methods x truths x seeds.
    sessions: u64,
    /// What shards of this study share: evoi's version, the model's fingerprint and the
    /// options' (a shard of another study is refused on merging).
    key: String,
}

#[pymethods]
impl Study {
    /// Writes the four files into the folder `path` (created if need be), replacing only files
    /// an earlier study wrote there, as `evoi simulate --out` does.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let files = StudyFiles {
            rows: self.rows.clone(),
            summary: self.summary.clone(),
            paired: self.paired.clone(),
            svg: self.svg.clone(),
        };
        py.detach(|| files.write(&path)).map_err(py_err)
    }

    fn __repr__(&self) -> String {
        format!("Study({} sessions, {} rows)", self.sessions, self.rows.lines().count().saturating_sub(1))
    }
}

/// The study of `model` (see `evoi.study`): whole; with `shard=(i, n)`, shard i of n only, as
/// the text of the file `evoi simulate --shard i/n` writes; with `merge=[texts]`, the study
/// merged from all its shards' texts; with `check=True`, only checks the options (and the
/// shard) and returns None.
#[pyfunction]
#[pyo3(name = "_study", signature = (model, k, methods=None, *, rounds=None, seeds=None, seed=None, truths=None,
    beta=None, about_equal=None, length=None, samples=None, starts=None, backend=None, time_limit=None,
    budget=None, objective=None, interval=None, threads=None, shard=None, merge=None, check=false,
    ranked_answers=false))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn run_study<'py>(
    py: Python<'py>,
    model: &Model,
    k: usize,
    methods: Option<Vec<String>>,
    rounds: Option<usize>,
    seeds: Option<usize>,
    seed: Option<u64>,
    truths: Option<Vec<usize>>,
    beta: Option<f64>,
    about_equal: Option<AboutEqual>,
    length: Option<usize>,
    samples: Option<usize>,
    starts: Option<String>,
    backend: Option<String>,
    time_limit: Option<f64>,
    budget: Option<f64>,
    objective: Option<String>,
    interval: Option<&str>,
    threads: Option<usize>,
    shard: Option<(usize, usize)>,
    merge: Option<Vec<String>>,
    check: bool,
    ranked_answers: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let args =
        SettingsArgs { beta, about_equal, length, samples, starts, backend, time_limit, budget, objective };
    // Python's keywords over the library's defaults (those of `evoi simulate`).
    let mut options =
        SimulateOptions::defaults(k, args.apply(Settings::default())?, model.model().num_candidates());
    if let Some(methods) = methods {
        options.methods = methods.iter().map(|m| parse_method(m)).collect::<PyResult<_>>()?;
    }
    options.session.rounds = rounds.unwrap_or(options.session.rounds);
    options.seeds = seeds.unwrap_or(options.seeds);
    options.seed = seed.unwrap_or(options.seed);
    options.truths = truths.unwrap_or(options.truths);
    options.session.ranked_answers = ranked_answers;
    options.session.options.validate().map_err(py_err)?;
    let kind: IntervalKind =
        interval.unwrap_or("t").parse().map_err(|e: String| invalid(format!("interval: {e}")))?;
    let threads = threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |t| t.get()));
    let domain = &model.domain;
    let key = evoi_study::study_key(domain.model().digest(), &options);
    if shard.is_some() && merge.is_some() {
        return Err(invalid("shard and merge: one or the other"));
    }
    let shard = shard.map(|(i, n)| Shard::new(i, n)).transpose().map_err(py_err)?;
    if check {
        options.check(domain.model().num_candidates(), threads).map_err(py_err)?;
        return Ok(py.None().into_bound(py));
    }
    if let Some(shard) = shard {
        let rows = py
            .detach(|| evoi_study::simulate_shard(domain, &options, shard, threads, &|| ()))
            .map_err(py_err)?;
        return Ok(PyString::new(py, &evoi_study::shard_csv(shard, &key, &rows)).into_any());
    }
    let files = py
        .detach(|| {
            let rows = match &merge {
                Some(texts) => {
                    let labels: Vec<String> = (0..texts.len()).map(|i| format!("shard text {i}")).collect();
                    let labelled: Vec<(&str, &str)> =
                        labels.iter().zip(texts).map(|(l, t)| (l.as_str(), t.as_str())).collect();
                    evoi_study::merge_shard_texts(&labelled, &key, &options, domain.model().num_candidates())?
                }
                None => evoi_study::simulate(domain, &options, threads, &|| ())?,
            };
            let summary = evoi_study::summarise(&rows, &options, kind);
            StudyFiles::new(&rows, &summary, domain.name(), k)
        })
        .map_err(py_err)?;
    let sessions = u64::try_from(options.sessions()).unwrap_or(u64::MAX);
    let study = Study {
        rows: files.rows,
        summary: files.summary,
        paired: files.paired,
        svg: files.svg,
        sessions,
        key,
    };
    Ok(Bound::new(py, study)?.into_any())
}
