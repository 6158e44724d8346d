//! Choosing a query with any method of the registry (`Model.query`), and the query math on a
//! query you give: its responses, EUS, EPU and EVOI, and the posterior of an answer.

use evoi_mdp::{ActionId, Policy, StateId, Trajectory};
use evoi_methods::{Asked, Method, MethodResult, QueryKind, Runner, Settings, describe_operator};
use evoi_query::{Belief, OperatorModel, ResponseModel, score_policy_query};
use evoi_trajectory::{TrajectoryContext, TrajectoryQuery};
use pyo3::prelude::*;

use crate::arrays::{Array, floats, index, ints, matrix, vector};
use crate::error::{invalid, py_err};
use crate::model::{Model, belief_from, policy_array, policy_from};

/// An "about equal" fraction as Python gives it: a number, or `"off"`.
#[derive(Debug, Clone, PartialEq, FromPyObject)]
pub(crate) enum AboutEqual {
    /// A fraction of the largest difference options can have.
    Fraction(f64),
    /// `"off"`, or any other word (refused).
    Word(String),
}

/// The settings of `base` with the keyword arguments given (None: `base`'s).
pub(crate) struct SettingsArgs {
    pub(crate) beta: Option<f64>,
    pub(crate) about_equal: Option<AboutEqual>,
    pub(crate) length: Option<usize>,
    pub(crate) samples: Option<usize>,
    pub(crate) starts: Option<String>,
    pub(crate) backend: Option<String>,
    pub(crate) time_limit: Option<f64>,
    pub(crate) budget: Option<f64>,
    pub(crate) objective: Option<String>,
}

impl SettingsArgs {
    /// `base` with the arguments given.
    pub(crate) fn apply(self, mut base: Settings) -> PyResult<Settings> {
        if let Some(b) = self.beta {
            base.beta = Some(b);
        }
        match self.about_equal {
            None => {}
            Some(AboutEqual::Fraction(f)) => base.about_equal = Some(f),
            Some(AboutEqual::Word(w)) if w == "off" => base.about_equal = None,
            Some(AboutEqual::Word(w)) => {
                return Err(invalid(format!("about_equal: {w:?}, expected a fraction in [0, 1] or \"off\"")));
            }
        }
        base.length = self.length.unwrap_or(base.length);
        base.samples = self.samples.unwrap_or(base.samples);
        if let Some(s) = self.starts {
            base.starts =
                s.parse().map_err(|e: evoi_trajectory::TrajectoryError| invalid(format!("starts: {e}")))?;
        }
        if let Some(b) = self.backend {
            base.backend = b
                .parse()
                .map_err(|e: evoi_policy_query::PolicyQueryError| invalid(format!("backend: {e}")))?;
        }
        base.time_limit = self.time_limit.or(base.time_limit);
        base.budget = self.budget.unwrap_or(base.budget);
        if let Some(o) = self.objective {
            base.objective = o.parse().map_err(py_err)?;
        }
        Ok(base)
    }
}

pub(crate) fn parse_method(method: &str) -> PyResult<Method> {
    method.parse().map_err(py_err)
}

/// A chosen query and its exact scores.
#[pyclass(module = "evoi", frozen, get_all)]
#[derive(Debug)]
pub(crate) struct QueryResult {
    /// The method's registry name.
    method: String,
    /// `"policy"` or `"trajectory"`.
    kind: &'static str,
    /// The seed of the method's draws.
    seed: u64,
    /// Options asked for (the query may have fewer: see `fewer_note`).
    asked_for: usize,
    /// Why the query asks fewer options than asked for, in words.
    fewer_note: Option<String>,
    /// The operator model the numbers are for, in words.
    operator: String,
    /// Boltzmann rationality of that model (None: noiseless).
    beta: Option<f64>,
    /// Its "about equal" threshold in the options' units (None: no such answer).
    about_equal_threshold: Option<f64>,
    /// Policy queries: the k policies, (k, S) actions.
    policies: Option<Py<PyAny>>,
    /// Policy queries: the candidates whose mean reward each policy is optimal for.
    subsets: Option<Vec<Vec<usize>>>,
    /// Policy queries: each option's value under each candidate, (n, k).
    values: Option<Py<PyAny>>,
    /// Trajectory queries: the shared start state.
    start: Option<usize>,
    /// Trajectory queries: the states after the start, (k, l), -1 after an early end.
    trajectories: Option<Py<PyAny>>,
    /// Trajectory queries: the actions taken, (k, l), -1 after an early end.
    actions: Option<Py<PyAny>>,
    /// P(answer j | candidate r), (n, k), or (n, k + 1) with "about equal" last.
    responses: Py<PyAny>,
    /// Expected utility of selection (policy queries).
    eus: Option<f64>,
    /// Expected posterior utility.
    epu: f64,
    /// EPU minus the value without asking.
    evoi: f64,
    /// V*(belief): what the robot gets without asking.
    value_without_asking: f64,
    /// optimal, greedy, greedy-milp and best-known: an upper bound on the EPU of every policy
    /// query of at most k options.
    epu_upper_bound: Option<f64>,
    /// (epu_upper_bound - epu) / max(|epu_upper_bound|, |epu|).
    relative_gap: Option<f64>,
    /// epu_upper_bound - value_without_asking (at least evoi): no policy query of at most k
    /// options has a higher EVOI.
    evoi_upper_bound: Option<f64>,
    /// evoi / evoi_upper_bound: the certified fraction of the best achievable EVOI (1 when no
    /// query is worth asking); never above the true fraction.
    certified_fraction: Option<f64>,
    /// Criterion methods: the criterion's value of the query (information in nats).
    criterion_value: Option<f64>,
    /// Greedy, greedy-qi, best-known, optimal and query projection built for a noisy operator:
    /// the EPU under the operator of the construction's query (never above `epu`).
    noiseless_built_epu: Option<f64>,
    /// Greedy with every step exact: EUS >= greedy_bound * optimal EUS.
    greedy_bound: Option<f64>,
    /// Methods that build a greedy query: the backend its steps ran ("enumeration", "ascent"
    /// or "milp").
    backend: Option<String>,
    /// Why that backend ran, in words (with auto's predicted seconds).
    backend_reason: Option<String>,
    /// Trajectory methods: the heuristic's value at the chosen start state.
    heuristic: Option<f64>,
    /// MILP statuses met on the way.
    statuses: Vec<String>,
    /// Query projection: the greedy policy query it projected, (k, S).
    projected: Option<Py<PyAny>>,
    /// Session questions: the 1-based round (None for `Model.query`).
    round: Option<usize>,
    /// Options asked (distinct; possibly fewer than k).
    num_options: usize,
}

fn policies_array(py: Python<'_>, policies: &[Policy], states: usize) -> PyResult<Py<PyAny>> {
    let flat: Vec<i64> = policies.iter().flat_map(|p| p.actions().iter().map(|a| a.index() as i64)).collect();
    Ok(matrix(py, policies.len(), states, flat)?.unbind())
}

fn responses_array(py: Python<'_>, r: &ResponseModel) -> PyResult<Py<PyAny>> {
    let (n, m) = (r.num_candidates(), r.num_responses());
    let flat: Vec<f64> = (0..n).flat_map(|i| r.row(i).to_vec()).collect();
    Ok(matrix(py, n, m, flat)?.unbind())
}

impl QueryResult {
    pub(crate) fn new(
        py: Python<'_>,
        model: &Model,
        r: &MethodResult,
        round: Option<usize>,
    ) -> PyResult<Self> {
        let m = model.model();
        let states = m.mdp().num_states();
        let mut out = Self {
            method: r.method.name(),
            kind: "policy",
            seed: r.seed,
            asked_for: r.asked_for,
            fewer_note: r.fewer_note(),
            operator: describe_operator(&r.operator, r.method.kind()),
            beta: match r.operator.rationality() {
                evoi_query::Rationality::Noiseless => None,
                evoi_query::Rationality::Boltzmann { beta } => Some(beta),
            },
            about_equal_threshold: r.operator.no_preference(),
            policies: None,
            subsets: None,
            values: None,
            start: None,
            trajectories: None,
            actions: None,
            responses: responses_array(py, &r.responses)?,
            eus: r.eus,
            epu: r.epu,
            evoi: r.evoi,
            value_without_asking: r.value_without_asking,
            epu_upper_bound: r.epu_upper_bound,
            relative_gap: r.relative_gap(),
            evoi_upper_bound: r.evoi_upper_bound(),
            certified_fraction: r.certified_fraction(),
            criterion_value: r.criterion_value,
            noiseless_built_epu: r.noiseless_built_epu,
            greedy_bound: r.greedy_bound,
            backend: r.backend.as_ref().map(|c| c.backend.name().to_string()),
            backend_reason: r.backend.as_ref().map(|c| c.reason.clone()),
            heuristic: None,
            statuses: r.statuses.iter().map(|s| s.name().to_string()).collect(),
            projected: r.projected.as_ref().map(|q| policies_array(py, &q.policies, states)).transpose()?,
            round,
            num_options: r.num_options(),
        };
        match &r.asked {
            Asked::Policies { policies, subsets, .. } => {
                let values = py.detach(|| m.value_matrix(policies)).map_err(py_err)?;
                let (n, k) = (values.num_candidates(), values.num_options());
                let flat: Vec<f64> = (0..n).flat_map(|i| values.row(i).to_vec()).collect();
                out.values = Some(matrix(py, n, k, flat)?.unbind());
                out.policies = Some(policies_array(py, policies, states)?);
                out.subsets = Some(subsets.iter().map(|s| s.to_vec()).collect());
            }
            Asked::Trajectories { query, heuristic } => {
                out.kind = "trajectory";
                out.heuristic = *heuristic;
                out.start = Some(query.start.index());
                let l = query.trajectories.iter().map(Trajectory::len).max().unwrap_or(0);
                let k = query.trajectories.len();
                let (mut states, mut actions) = (vec![-1_i64; k * l], vec![-1_i64; k * l]);
                for (j, t) in query.trajectories.iter().enumerate() {
                    for (i, &(a, s)) in t.steps().iter().enumerate() {
                        states[j * l + i] = s.index() as i64;
                        actions[j * l + i] = a.index() as i64;
                    }
                }
                out.trajectories = Some(matrix(py, k, l, states)?.unbind());
                out.actions = Some(matrix(py, k, l, actions)?.unbind());
            }
        }
        Ok(out)
    }
}

#[pymethods]
impl QueryResult {
    fn __repr__(&self) -> String {
        let eus = self.eus.map_or_else(|| "None".to_string(), |e| format!("{e}"));
        format!(
            "QueryResult(method={:?}, kind={:?}, eus={eus}, epu={}, evoi={})",
            self.method, self.kind, self.epu, self.evoi
        )
    }
}

/// The exact scores of a query you give.
#[pyclass(module = "evoi", frozen, get_all)]
#[derive(Debug)]
pub(crate) struct Score {
    /// P(answer j | candidate r), (n, k) or (n, k + 1).
    responses: Py<PyAny>,
    /// Policy queries: each option's value under each candidate, (n, k).
    values: Option<Py<PyAny>>,
    /// Policy queries: the expected utility of selection.
    eus: Option<f64>,
    /// Expected posterior utility.
    epu: f64,
    /// EPU minus the value without asking.
    evoi: f64,
    /// V*(belief).
    value_without_asking: f64,
}

#[pymethods]
impl Score {
    fn __repr__(&self) -> String {
        let eus = self.eus.map_or_else(|| "None".to_string(), |e| format!("{e}"));
        format!("Score(eus={eus}, epu={}, evoi={})", self.epu, self.evoi)
    }
}

fn responses_from(obj: &Bound<'_, PyAny>, n: usize) -> PyResult<ResponseModel> {
    let r = floats(obj, "responses")?.dims(2, "responses", "(n, m): P(answer j | candidate r)")?;
    if r.shape[0] != n {
        return Err(invalid(format!("responses: {} rows for {n} candidates", r.shape[0])));
    }
    ResponseModel::from_likelihoods(r.shape[0], r.shape[1], r.data).map_err(py_err)
}

fn policies_from(model: &Model, obj: &Bound<'_, PyAny>) -> PyResult<Vec<Policy>> {
    let p: Array<i64> =
        ints(obj, "policies")?.dims(2, "policies", "(k, S): one action per state per option")?;
    let s = p.shape[1].max(1);
    p.data
        .chunks(s)
        .enumerate()
        .map(|(j, row)| policy_from(model.model().mdp(), row, &format!("policies[{j}]")))
        .collect()
}

impl Model {
    /// The operator model of `beta` and `about_equal` for queries of `kind` on this model.
    fn operator_model(
        &self,
        py: Python<'_>,
        kind: QueryKind,
        beta: Option<f64>,
        about_equal: Option<AboutEqual>,
        length: usize,
    ) -> PyResult<OperatorModel> {
        let args = SettingsArgs {
            beta,
            about_equal,
            length: Some(length),
            samples: None,
            starts: None,
            backend: None,
            time_limit: None,
            budget: None,
            objective: None,
        };
        let options = args.apply(Settings::default())?.validate().map_err(py_err)?;
        let runner = Runner::new(self.model(), Some(self.domain.distance()), options);
        py.detach(|| runner.operator_model(kind)).map_err(py_err)
    }
    /// A response model of this model's candidates, and the belief given or the prior.
    fn response_args(
        &self,
        responses: &Bound<'_, PyAny>,
        belief: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<(ResponseModel, Belief)> {
        Ok((responses_from(responses, self.model().num_candidates())?, self.belief(belief)?))
    }
}

/// The posterior after answer `answer` (0-based; the "about equal" answer is the last column),
/// or None when no candidate gives that answer.
#[pyfunction]
pub(crate) fn posterior<'py>(
    py: Python<'py>,
    belief: &Bound<'py, PyAny>,
    responses: &Bound<'py, PyAny>,
    answer: usize,
) -> PyResult<Option<Bound<'py, numpy::PyArray1<f64>>>> {
    let belief = belief_from(belief, "belief")?;
    let responses = responses_from(responses, belief.len())?;
    let after = evoi_query::posterior(&belief, &responses, answer).map_err(py_err)?;
    Ok(after.map(|b| vector(py, b.probabilities().to_vec())))
}

#[pymethods]
impl Model {
    /// Chooses a query asking for k options with a method of the registry (at most one per
    /// candidate with weight: `fewer_note` says why when the query has fewer).
    #[pyo3(signature = (method, k, belief=None, *, beta=None, about_equal=None, seed=0, length=None, samples=None,
        starts=None, backend=None, time_limit=None, budget=None, objective=None))]
    fn query(
        &self,
        py: Python<'_>,
        method: &str,
        k: usize,
        belief: Option<&Bound<'_, PyAny>>,
        beta: Option<f64>,
        about_equal: Option<AboutEqual>,
        seed: u64,
        length: Option<usize>,
        samples: Option<usize>,
        starts: Option<String>,
        backend: Option<String>,
        time_limit: Option<f64>,
        budget: Option<f64>,
        objective: Option<String>,
    ) -> PyResult<QueryResult> {
        let method = parse_method(method)?;
        let belief = self.belief(belief)?;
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
        let options = args.apply(Settings::default())?.validate().map_err(py_err)?;
        let runner = Runner::new(self.model(), Some(self.domain.distance()), options);
        let result = py.detach(|| runner.run(method, &belief, k, seed)).map_err(py_err)?;
        QueryResult::new(py, self, &result, None)
    }

    /// Scores a policy query you give, (k, S) actions, under the operator model (`about_equal`
    /// as for `query`).
    #[pyo3(signature = (policies, belief=None, *, beta=None, about_equal=None))]
    fn score_policies(
        &self,
        py: Python<'_>,
        policies: &Bound<'_, PyAny>,
        belief: Option<&Bound<'_, PyAny>>,
        beta: Option<f64>,
        about_equal: Option<AboutEqual>,
    ) -> PyResult<Score> {
        let policies = policies_from(self, policies)?;
        let belief = self.belief(belief)?;
        let op = self.operator_model(py, QueryKind::Policy, beta, about_equal, Settings::default().length)?;
        let m = self.model();
        let (s, best) = py
            .detach(|| {
                Ok::<_, evoi_query::QueryError>((
                    score_policy_query(m, &belief, &policies, op)?,
                    m.best_value(&belief)?,
                ))
            })
            .map_err(py_err)?;
        let (n, k) = (s.values.num_candidates(), s.values.num_options());
        let flat: Vec<f64> = (0..n).flat_map(|i| s.values.row(i).to_vec()).collect();
        Ok(Score {
            responses: responses_array(py, &s.responses)?,
            values: Some(matrix(py, n, k, flat)?.unbind()),
            eus: Some(s.eus),
            epu: s.epu,
            evoi: s.evoi,
            value_without_asking: best,
        })
    }

    /// Scores a trajectory query you give: the start state and the states after it, (k, l)
    /// (`about_equal` as for `query`, in units of paths of l steps).
    #[pyo3(signature = (start, trajectories, belief=None, *, beta=None, about_equal=None))]
    fn score_trajectories(
        &self,
        py: Python<'_>,
        start: i64,
        trajectories: &Bound<'_, PyAny>,
        belief: Option<&Bound<'_, PyAny>>,
        beta: Option<f64>,
        about_equal: Option<AboutEqual>,
    ) -> PyResult<Score> {
        let s = self.model().mdp().num_states();
        let start = StateId::new(index(start, s, "start")? as u32);
        let t = ints(trajectories, "trajectories")?.dims(
            2,
            "trajectories",
            "(k, l): the states after the start",
        )?;
        let l = t.shape[1];
        let mut options = Vec::with_capacity(t.shape[0]);
        for (j, row) in t.data.chunks(l.max(1)).enumerate() {
            let ended = row.iter().position(|&x| x == -1).unwrap_or(row.len());
            if row[ended..].iter().any(|&x| x != -1) {
                return Err(invalid(format!(
                    "trajectories[{j}]: a state after -1 (the end of the trajectory)"
                )));
            }
            let mut steps = Vec::with_capacity(l);
            for &state in &row[..ended] {
                // The score compares states only; the action is not read.
                steps.push((
                    ActionId::new(0),
                    StateId::new(index(state, s, &format!("trajectories[{j}]"))? as u32),
                ));
            }
            options.push(Trajectory::new(start, steps));
        }
        let belief = self.belief(belief)?;
        let op = self.operator_model(py, QueryKind::Trajectory, beta, about_equal, l.max(1))?;
        let m = self.model();
        let query = TrajectoryQuery { start, trajectories: options };
        let ((responses, epu, evoi), best) = py
            .detach(|| {
                let scored = TrajectoryContext::new(m, self.domain.distance(), l)?
                    .with_operator(op)
                    .score(&belief, &query)?;
                Ok::<_, evoi_trajectory::TrajectoryError>((scored, m.best_value(&belief)?))
            })
            .map_err(py_err)?;
        Ok(Score {
            responses: responses_array(py, &responses)?,
            values: None,
            eus: None,
            epu,
            evoi,
            value_without_asking: best,
        })
    }

    /// EUS (Eq. 2) of policies (k, S) answered by a response model (n, k) or (n, k + 1).
    #[pyo3(signature = (policies, responses, belief=None))]
    fn eus(
        &self,
        py: Python<'_>,
        policies: &Bound<'_, PyAny>,
        responses: &Bound<'_, PyAny>,
        belief: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<f64> {
        let policies = policies_from(self, policies)?;
        let (responses, belief) = self.response_args(responses, belief)?;
        let m = self.model();
        py.detach(|| evoi_query::eus(&belief, &responses, &m.value_matrix(&policies)?)).map_err(py_err)
    }

    /// EPU (Eq. 1) of any query, given as its response model (n, m).
    #[pyo3(signature = (responses, belief=None))]
    fn epu(
        &self,
        py: Python<'_>,
        responses: &Bound<'_, PyAny>,
        belief: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<f64> {
        let (responses, belief) = self.response_args(responses, belief)?;
        py.detach(|| evoi_query::epu(self.model(), &belief, &responses)).map_err(py_err)
    }

    /// EVOI of any query, given as its response model (n, m).
    #[pyo3(signature = (responses, belief=None))]
    fn evoi(
        &self,
        py: Python<'_>,
        responses: &Bound<'_, PyAny>,
        belief: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<f64> {
        let (responses, belief) = self.response_args(responses, belief)?;
        py.detach(|| evoi_query::evoi(self.model(), &belief, &responses)).map_err(py_err)
    }

    /// The optimal policy of candidate r.
    fn candidate_policy<'py>(&self, py: Python<'py>, r: i64) -> PyResult<Bound<'py, numpy::PyArray1<i64>>> {
        let m = self.model();
        let r = index(r, m.num_candidates(), "candidate")?;
        let optima = py.detach(|| m.candidate_optima()).map_err(py_err)?;
        Ok(policy_array(py, &optima.policy(r)))
    }
}

/// Belief-free helper for sessions: the belief as an array.
pub(crate) fn belief_array<'py>(py: Python<'py>, b: &Belief) -> Bound<'py, numpy::PyArray1<f64>> {
    vector(py, b.probabilities().to_vec())
}
