//! `evoi.Model`: a reward-uncertain MDP from numpy arrays, a domain file or a generator, and
//! what the robot's plan is worth under each candidate.

use std::sync::Arc;

use evoi_domain_file::LoadedDomain;
use evoi_grid::Geometry;
use evoi_mdp::{
    ActionId, Criterion, Features, Mdp, MdpBuilder, MdpError, Policy, Reward, RewardSet, StateId, check_size,
};
use evoi_query::{Belief, RewardUncertainMdp};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

use crate::arrays::{Array, floats, index, ints, shape, vector};
use crate::error::{invalid, py_err};

/// What a generator placed, for `Model.layout`.
#[derive(Debug, Clone)]
pub(crate) enum Layout {
    None,
    Rock { rocks: Vec<(usize, usize)>, bonus: Vec<Vec<usize>>, positive: Vec<f64>, negative: f64 },
    Driving { cars: Vec<(usize, usize)> },
}

/// A reward-uncertain MDP: states, actions, transitions, n candidate rewards and a prior.
///
/// Model(transitions, rewards=None, *, features=None, weights=None, start=None, terminal=None,
///       gamma=None, horizon=None, prior=None, names=None, grid=None, name=None)
///
/// transitions: a numpy array (S, A, S), or a list with one matrix per action: an array
/// (S, S), a scipy.sparse matrix, or a tuple (rows, cols, probs); rows of terminal states are
/// not read. rewards: (n, S) state
/// rewards or (n, S, A) state-action rewards; or features (S, A, d) or (S, d) with weights
/// (n, d). start: a state (default 0) or a distribution (S,). terminal: states or a mask (S,).
/// gamma: discounted; horizon: H decisions, states unrolled to t * S + s; neither: episodic.
/// prior: (n,) summing to 1 (default uniform). grid: (width, height), for distances between
/// states on a grid (state s is the cell (s % width, s // width)).
#[pyclass(module = "evoi", frozen)]
#[derive(Debug, Clone)]
pub(crate) struct Model {
    pub(crate) domain: Arc<LoadedDomain>,
    layout: Layout,
}

impl Model {
    pub(crate) fn from_domain(domain: LoadedDomain, layout: Layout) -> Self {
        Self { domain: Arc::new(domain), layout }
    }

    pub(crate) fn model(&self) -> &RewardUncertainMdp {
        &self.domain.model
    }

    /// The belief given, or the prior.
    pub(crate) fn belief(&self, belief: Option<&Bound<'_, PyAny>>) -> PyResult<Belief> {
        let Some(belief) = belief else { return Ok(self.model().prior().clone()) };
        let b = belief_from(belief, "belief")?;
        self.model().check_belief(&b).map_err(py_err)?;
        Ok(b)
    }

    /// A deterministic policy from one action per state.
    pub(crate) fn policy(&self, policy: &Bound<'_, PyAny>, what: &str) -> PyResult<Policy> {
        let a = ints(policy, what)?.dims(1, what, "(S,): one action per state")?;
        policy_from(self.model().mdp(), &a.data, what)
    }
}

/// A belief from an array of probabilities summing to one (within 1e-9), used as given.
pub(crate) fn belief_from(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Belief> {
    let b = floats(obj, what)?.dims(1, what, "(n,): one probability per candidate")?;
    Belief::new(b.data).map_err(py_err)
}

pub(crate) fn policy_from(mdp: &Mdp, actions: &[i64], what: &str) -> PyResult<Policy> {
    let a = mdp.num_actions();
    let actions = actions
        .iter()
        .map(|&x| index(x, a, &format!("{what} action")).map(|i| ActionId::new(i as u32)))
        .collect::<PyResult<Vec<_>>>()?;
    Policy::new(mdp, actions).map_err(py_err)
}

/// A policy as an int64 array.
pub(crate) fn policy_array<'py>(py: Python<'py>, policy: &Policy) -> Bound<'py, PyArray1<i64>> {
    PyArray1::from_vec(py, policy.actions().iter().map(|a| a.index() as i64).collect())
}

/// The transitions of action `a`: `(state, successor, probability)` entries.
type Entries = Vec<Vec<(usize, usize, f64)>>;

fn transitions_from(
    py: Python<'_>,
    obj: &Bound<'_, PyAny>,
    states: Option<usize>,
) -> PyResult<(usize, usize, Entries)> {
    if obj.cast::<PyList>().is_ok() || obj.cast::<PyTuple>().is_ok() {
        return per_action(py, obj, states);
    }
    // The shape is checked before the array is copied.
    let (s, a) = match shape(obj, "transitions")?[..] {
        [s, a, to] if to == s => (s, a),
        ref other => {
            return Err(invalid(format!(
                "transitions: an array of shape {other:?}, expected a numpy array (S, A, S), or a list of one \
                 matrix per action"
            )));
        }
    };
    if s == 0 || a == 0 {
        return Err(py_err(MdpError::Empty { states: s, actions: a }));
    }
    check_size(s, a, 0, 1).map_err(py_err)?;
    let t = floats(obj, "transitions")?;
    let entries = py.detach(|| {
        let mut entries: Entries = vec![Vec::new(); a];
        for from in 0..s {
            for (action, list) in entries.iter_mut().enumerate() {
                let row = &t.data[(from * a + action) * s..][..s];
                list.extend(row.iter().enumerate().filter(|(_, p)| **p != 0.0).map(|(to, &p)| (from, to, p)));
            }
        }
        entries
    });
    Ok((s, a, entries))
}

/// The number of states a matrix (S, S) says, checked against the number known so far.
fn set_size(size: &mut Option<usize>, got: usize, what: &str) -> PyResult<usize> {
    match *size {
        Some(s) if s != got => Err(invalid(format!("{what}: {got} states, but the model has {s}"))),
        _ => {
            check_size(got, 1, 0, 1).map_err(py_err)?;
            *size = Some(got);
            Ok(got)
        }
    }
}

/// One matrix per action: a `(rows, cols, probs)` tuple, a scipy.sparse matrix, or a dense
/// `(S, S)` array.
fn per_action(
    py: Python<'_>,
    seq: &Bound<'_, PyAny>,
    states: Option<usize>,
) -> PyResult<(usize, usize, Entries)> {
    let mut entries: Entries = Vec::new();
    let mut size = states;
    for (action, item) in seq.try_iter()?.enumerate() {
        let item = item?;
        let what = format!("transitions[{action}]");
        // Entries so far, so that a long list stops at the limit rather than past it.
        let nnz: usize = entries.iter().map(Vec::len).sum();
        let (rows, cols, probs) = if let Ok(t) = item.cast::<PyTuple>() {
            if t.len() != 3 {
                return Err(invalid(format!(
                    "{what}: a tuple of {} arrays, expected (rows, cols, probs)",
                    t.len()
                )));
            }
            (t.get_item(0)?, t.get_item(1)?, t.get_item(2)?)
        } else if item.hasattr("tocoo")? {
            let coo = item.call_method0("tocoo")?;
            let shape: (usize, usize) = coo.getattr("shape")?.extract()?;
            if shape.0 != shape.1 {
                return Err(invalid(format!("{what}: a sparse matrix of shape {shape:?}, expected (S, S)")));
            }
            set_size(&mut size, shape.0, &what)?;
            (coo.getattr("row")?, coo.getattr("col")?, coo.getattr("data")?)
        } else {
            let s = match shape(&item, &what)?[..] {
                [s, to] if s == to => set_size(&mut size, s, &what)?,
                ref other => {
                    return Err(invalid(format!(
                        "{what}: shape {other:?}, expected (S, S), a scipy.sparse matrix, or (rows, cols, probs)"
                    )));
                }
            };
            check_size(s, action + 1, nnz, 1).map_err(py_err)?;
            let m = floats(&item, &what)?;
            entries.push(py.detach(|| {
                m.data
                    .iter()
                    .enumerate()
                    .filter(|(_, p)| **p != 0.0)
                    .map(|(i, &p)| (i / s, i % s, p))
                    .collect()
            }));
            continue;
        };
        if let Some(s) = size {
            check_size(s, action + 1, nnz, 1).map_err(py_err)?;
        }
        let rows = ints(&rows, &format!("{what} rows"))?.dims(1, &what, "1-D rows")?;
        let cols = ints(&cols, &format!("{what} cols"))?.dims(1, &what, "1-D cols")?;
        let probs = floats(&probs, &format!("{what} probs"))?.dims(1, &what, "1-D probs")?;
        if rows.data.len() != cols.data.len() || rows.data.len() != probs.data.len() {
            return Err(invalid(format!(
                "{what}: rows, cols and probs have lengths {}, {} and {}",
                rows.data.len(),
                cols.data.len(),
                probs.data.len()
            )));
        }
        let s = size.ok_or_else(|| {
            invalid(
                "transitions: (rows, cols, probs) do not say how many states there are: give rewards \
                 (n, S) or (n, S, A), or features (S, ...)",
            )
        })?;
        let mut list = Vec::with_capacity(rows.data.len());
        for ((&r, &c), &p) in rows.data.iter().zip(&cols.data).zip(&probs.data) {
            list.push((index(r, s, &format!("{what} row"))?, index(c, s, &format!("{what} col"))?, p));
        }
        entries.push(list);
    }
    let s = size.ok_or_else(|| invalid("transitions: an empty list of actions"))?;
    check_size(s, entries.len(), 0, 1).map_err(py_err)?;
    Ok((s, entries.len(), entries))
}

/// The terminal states, from indices or a boolean mask.
fn terminal_from(obj: Option<&Bound<'_, PyAny>>, s: usize) -> PyResult<Vec<bool>> {
    let mut terminal = vec![false; s];
    let Some(obj) = obj else { return Ok(terminal) };
    let kind: String = obj
        .py()
        .import("numpy")?
        .call_method1("asarray", (obj,))?
        .getattr("dtype")?
        .getattr("kind")?
        .extract()?;
    if kind == "b" {
        let mask = ints(&obj.py().import("numpy")?.call_method1("asarray", (obj, "int64"))?, "terminal")?
            .dims(1, "terminal", "(S,) booleans or a list of states")?;
        if mask.data.len() != s {
            return Err(invalid(format!("terminal: a mask of {} entries for {s} states", mask.data.len())));
        }
        return Ok(mask.data.iter().map(|&m| m != 0).collect());
    }
    for &t in &ints(obj, "terminal")?.dims(1, "terminal", "(S,) booleans or a list of states")?.data {
        terminal[index(t, s, "terminal state")?] = true;
    }
    Ok(terminal)
}

fn criterion_from(gamma: Option<f64>, horizon: Option<usize>) -> PyResult<Criterion> {
    match (gamma, horizon) {
        (Some(_), Some(_)) => Err(invalid("give gamma (discounted) or horizon (finite horizon), not both")),
        (Some(g), None) => Ok(Criterion::Discounted(g)),
        (None, Some(h)) => Ok(Criterion::FiniteHorizon(h)),
        (None, None) => Ok(Criterion::Episodic),
    }
}

/// Copies of the states a criterion unrolls to: H + 1 layers under a finite horizon.
fn layers(criterion: Criterion) -> usize {
    match criterion {
        Criterion::FiniteHorizon(h) => h.saturating_add(1),
        _ => 1,
    }
}

/// Where episodes start: a state, or a distribution over states.
#[derive(Debug, Clone)]
enum Start {
    State(usize),
    Distribution(Vec<(StateId, f64)>),
}

fn start_from(obj: Option<&Bound<'_, PyAny>>, s: usize) -> PyResult<Start> {
    let Some(obj) = obj else { return Ok(Start::State(0)) };
    if let Ok(state) = obj.extract::<i64>() {
        return Ok(Start::State(index(state, s, "start")?));
    }
    let d = floats(obj, "start")?.dims(1, "start", "a state, or (S,) probabilities")?;
    if d.data.len() != s {
        return Err(invalid(format!("start: {} probabilities for {s} states", d.data.len())));
    }
    Ok(Start::Distribution(
        d.data
            .iter()
            .enumerate()
            .filter(|(_, p)| **p != 0.0)
            .map(|(i, &p)| (StateId::new(i as u32), p))
            .collect(),
    ))
}

fn mdp_from(
    (s, a, entries): (usize, usize, Entries),
    start: Start,
    terminal: &[bool],
    criterion: Criterion,
) -> PyResult<Mdp> {
    let nnz: usize = entries.iter().map(Vec::len).sum();
    check_size(s, a, nnz, layers(criterion)).map_err(py_err)?;
    let mut rows: Vec<Vec<(StateId, f64)>> = vec![Vec::new(); s * a];
    for (action, list) in entries.iter().enumerate() {
        for &(from, to, p) in list {
            // Rows of terminal states are not read: a terminal state ends the episode.
            if !terminal[from] {
                rows[from * a + action].push((StateId::new(to as u32), p));
            }
        }
    }
    let mut b = MdpBuilder::new(s, a);
    for (pair, row) in rows.iter().enumerate() {
        if !row.is_empty() {
            b.transition(StateId::new((pair / a) as u32), ActionId::new((pair % a) as u32), row);
        }
    }
    for (state, _) in terminal.iter().enumerate().filter(|(_, t)| **t) {
        b.terminal(StateId::new(state as u32));
    }
    match start {
        Start::State(state) => b.start(StateId::new(state as u32)),
        Start::Distribution(dist) => b.start_distribution(&dist),
    };
    b.criterion(criterion);
    b.build().map_err(py_err)
}

/// The candidates' rewards: `(n, S)` state rewards or `(n, S, A)` pair rewards, over the
/// model's states or (finite horizon) those of one layer.
fn rewards_from(mdp: &Mdp, r: Array<f64>) -> PyResult<RewardSet> {
    let expected = "(n, S) state rewards or (n, S, A) state-action rewards, n >= 1";
    let (states, a) = (mdp.num_states(), mdp.num_actions());
    let base = mdp.horizon().map_or(states, |h| h.base_states);
    let fits = match r.shape[..] {
        [n, s] => n >= 1 && (s == states || s == base),
        [n, s, actions] => n >= 1 && (s == states || s == base) && actions == a,
        _ => false,
    };
    if !fits {
        return Err(invalid(format!(
            "rewards: an array of shape {:?} for {states} states and {a} actions, expected {expected}",
            r.shape
        )));
    }
    let row = r.shape[1..].iter().product::<usize>();
    let rewards: Result<Vec<Reward>, _> = if r.shape.len() == 2 {
        r.data.chunks(row).map(|values| Reward::from_state_values(mdp, values)).collect()
    } else {
        r.data.chunks(row).map(|values| Reward::new(mdp, values.to_vec())).collect()
    };
    RewardSet::new(mdp, &rewards.map_err(py_err)?).map_err(py_err)
}

/// Linear rewards: features `(S, A, d)` or `(S, d)` (over the model's states, or those of one
/// layer under a finite horizon) and weights `(n, d)`.
fn linear_from(mdp: &Mdp, features: Array<f64>, weights: Array<f64>) -> PyResult<RewardSet> {
    let weights = weights.dims(2, "weights", "(n, d)")?;
    let (states, a) = (mdp.num_states(), mdp.num_actions());
    let base = mdp.horizon().map_or(states, |h| h.base_states);
    let fits = match features.shape[..] {
        [s, d] => (s == states || s == base) && d >= 1,
        [s, actions, d] => (s == states || s == base) && actions == a && d >= 1,
        _ => false,
    };
    if !fits {
        return Err(invalid(format!(
            "features: an array of shape {:?} for {states} states and {a} actions, expected (S, A, d) or (S, d)",
            features.shape
        )));
    }
    let d = features.shape[features.shape.len() - 1];
    let per_layer = features.shape[0] == base && base != states;
    let entries: Vec<(usize, usize, f64)> = features
        .data
        .iter()
        .enumerate()
        .filter(|(_, v)| **v != 0.0)
        .map(|(i, &v)| (i / d, i % d, v))
        .collect();
    let phi = if features.shape.len() == 3 {
        Features::new(mdp, d, per_layer, &entries)
    } else {
        Features::from_states(mdp, d, per_layer, &entries)
    }
    .map_err(py_err)?;
    if weights.shape[1] != d {
        return Err(invalid(format!(
            "weights: shape {:?}, expected (n, {d}) for {d} features",
            weights.shape
        )));
    }
    let w: Vec<Vec<f64>> = weights.data.chunks(d).map(<[f64]>::to_vec).collect();
    RewardSet::linear(mdp, phi, &w).map_err(py_err)
}

#[pymethods]
impl Model {
    #[new]
    #[pyo3(signature = (transitions, rewards=None, *, features=None, weights=None, start=None, terminal=None,
        gamma=None, horizon=None, prior=None, names=None, grid=None, name=None))]
    fn new(
        py: Python<'_>,
        transitions: &Bound<'_, PyAny>,
        rewards: Option<&Bound<'_, PyAny>>,
        features: Option<&Bound<'_, PyAny>>,
        weights: Option<&Bound<'_, PyAny>>,
        start: Option<&Bound<'_, PyAny>>,
        terminal: Option<&Bound<'_, PyAny>>,
        gamma: Option<f64>,
        horizon: Option<usize>,
        prior: Option<&Bound<'_, PyAny>>,
        names: Option<Vec<String>>,
        grid: Option<(usize, usize)>,
        name: Option<String>,
    ) -> PyResult<Self> {
        let rewards = rewards.map(|r| floats(r, "rewards")).transpose()?;
        let features = features.map(|f| floats(f, "features")).transpose()?;
        let weights = weights.map(|w| floats(w, "weights")).transpose()?;
        let states = rewards
            .as_ref()
            .and_then(|r| r.shape.get(1).copied())
            .or_else(|| features.as_ref().and_then(|f| f.shape.first().copied()));
        let parts = transitions_from(py, transitions, states)?;
        let (s, a) = (parts.0, parts.1);
        let criterion = criterion_from(gamma, horizon)?;
        // Before anything the size of S or A is allocated.
        check_size(s, a, 0, layers(criterion)).map_err(py_err)?;
        let (start, terminal) = (start_from(start, s)?, terminal_from(terminal, s)?);
        let (mdp, set) = py.detach(|| {
            let mdp = mdp_from(parts, start, &terminal, criterion)?;
            let set = match (rewards, features, weights) {
                (Some(r), None, None) => rewards_from(&mdp, r),
                (None, Some(f), Some(w)) => linear_from(&mdp, f, w),
                _ => Err(invalid("give rewards, or features with weights (not both)")),
            }?;
            Ok::<_, PyErr>((mdp, set))
        })?;
        let n = set.len();
        let prior = match prior {
            Some(p) => belief_from(p, "prior")?,
            None => Belief::uniform(n).map_err(py_err)?,
        };
        let candidate_names = match names {
            Some(names) if names.len() == n => names,
            Some(names) => return Err(invalid(format!("names: {} names for {n} candidates", names.len()))),
            None => (0..n).map(|i| format!("candidate {i}")).collect(),
        };
        let base = mdp.horizon().map_or(mdp.num_states(), |h| h.base_states);
        let geometry = match grid {
            Some((width, height)) if width.checked_mul(height) == Some(base) => {
                Some(Geometry { width, height })
            }
            Some((width, height)) => {
                return Err(invalid(format!("grid: {width} x {height} cells for {base} states")));
            }
            None => None,
        };
        let model = RewardUncertainMdp::from_set(mdp, set, prior).map_err(py_err)?;
        let domain = LoadedDomain {
            name,
            model,
            candidate_names,
            geometry,
            moves: Vec::new(),
            cell_values: Vec::new(),
            features: Vec::new(),
        };
        Ok(Self::from_domain(domain, Layout::None))
    }

    /// Number of states (after unrolling, for a finite horizon).
    #[getter]
    fn num_states(&self) -> usize {
        self.model().mdp().num_states()
    }

    /// Number of actions.
    #[getter]
    fn num_actions(&self) -> usize {
        self.model().mdp().num_actions()
    }

    /// Number of candidate rewards n.
    #[getter]
    fn num_candidates(&self) -> usize {
        self.model().num_candidates()
    }

    /// The prior belief, (n,).
    #[getter]
    fn prior<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, self.model().prior().probabilities().to_vec())
    }

    /// The candidates' names.
    #[getter]
    fn candidate_names(&self) -> Vec<String> {
        self.domain.candidate_names.clone()
    }

    /// The model's name, if it has one.
    #[getter]
    fn name(&self) -> Option<String> {
        self.domain.name.clone()
    }

    /// `(width, height)` of a grid world (state s is cell (s % width, s // width)), else None.
    #[getter]
    fn grid(&self) -> Option<(usize, usize)> {
        self.domain.geometry.map(|g| (g.width, g.height))
    }

    /// `"episodic"`, `"discounted"` or `"finite-horizon"`.
    #[getter]
    fn criterion(&self) -> &'static str {
        match self.model().mdp().criterion() {
            Criterion::Episodic => "episodic",
            Criterion::Discounted(_) => "discounted",
            Criterion::FiniteHorizon(_) => "finite-horizon",
        }
    }

    /// The discount factor (1 when episodic or finite-horizon).
    #[getter]
    fn gamma(&self) -> f64 {
        self.model().mdp().gamma()
    }

    /// The number of decisions H of a finite-horizon model (states are then `t * S + s`).
    #[getter]
    fn horizon(&self) -> Option<usize> {
        self.model().mdp().horizon().map(|h| h.steps)
    }

    /// Where a generator put things: rocks (cells, each candidate's bonus rocks, values) or cars.
    #[getter]
    fn layout<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let d = PyDict::new(py);
        match &self.layout {
            Layout::None => return Ok(None),
            Layout::Rock { rocks, bonus, positive, negative } => {
                d.set_item("rocks", rocks.clone())?;
                d.set_item("bonus", bonus.clone())?;
                d.set_item("positive", positive.clone())?;
                d.set_item("negative", *negative)?;
            }
            Layout::Driving { cars } => d.set_item("cars", cars.clone())?,
        }
        Ok(Some(d))
    }

    /// The optimal policy for the belief's mean reward (default: the prior) and its expected
    /// value: `(policy (S,), value)`.
    #[pyo3(signature = (belief=None))]
    pub(crate) fn solve<'py>(
        &self,
        py: Python<'py>,
        belief: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(Bound<'py, PyArray1<i64>>, f64)> {
        let belief = self.belief(belief)?;
        let model = self.model();
        let (solution, value) = py
            .detach(|| {
                Ok::<_, evoi_query::QueryError>((model.optimal_for(&belief)?, model.best_value(&belief)?))
            })
            .map_err(py_err)?;
        Ok((policy_array(py, &solution.policy), value))
    }

    /// The value of a policy (S,) under every candidate: (n,).
    fn values<'py>(
        &self,
        py: Python<'py>,
        policy: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let policy = self.policy(policy, "policy")?;
        let model = self.model();
        let values = py.detach(|| model.values(&policy)).map_err(py_err)?;
        Ok(vector(py, values))
    }

    fn __repr__(&self) -> String {
        let m = self.model();
        format!(
            "Model({}states={}, actions={}, candidates={}, criterion={:?})",
            self.domain.name.as_ref().map_or(String::new(), |n| format!("{n:?}, ")),
            m.mdp().num_states(),
            m.mdp().num_actions(),
            m.num_candidates(),
            self.criterion()
        )
    }
}
