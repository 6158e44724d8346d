//! `evoi.Model`: a reward-uncertain MDP from numpy arrays, a domain file or a generator, and
//! what the robot's plan is worth under each candidate.

use std::sync::Arc;

use evoi_domain::Domain;
use evoi_grid::Geometry;
use evoi_mdp::{ActionId, Criterion, Mdp, Policy};
use evoi_query::{Belief, RewardUncertainMdp};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{floats, index, ints, vector};
use crate::build::{
    check_model_size, criterion_from, linear_from, mdp_from, rewards_from, start_from, terminal_from,
    transitions_from,
};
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
///       gamma=None, horizon=None, prior=None, names=None, actions=None, grid=None, name=None)
///
/// transitions: a numpy array (S, A, S), or a list with one matrix per action: an array
/// (S, S), a scipy.sparse matrix, or a tuple (rows, cols, probs); rows of terminal states are
/// not read. rewards: (n, S) state rewards, collected on occupying a non-terminal state and on
/// arriving at a terminal one (which has no actions), as in domain files; or (n, S, A)
/// state-action rewards (zero on terminal states); or features (S, A, d) or (S, d) (collected
/// as state rewards are) with weights (n, d); without names, repeated rows are merged into one
/// candidate (their prior probabilities summed, `samples_note` saying so), as a domain file's
/// samples are. start: a state (default 0) or a distribution
/// (S,). terminal: states or a mask (S,). gamma: discounted; horizon: H decisions, states
/// unrolled to t * S + s; neither: episodic. prior: (n,) summing to 1 (default uniform).
/// names: the candidates' names (unique); actions: the actions' names. grid: (width,
/// height), for distances between states on a grid (state s is the cell (s % width, s //
/// width)).
#[pyclass(module = "evoi", frozen)]
#[derive(Debug, Clone)]
pub(crate) struct Model {
    pub(crate) domain: Arc<Domain>,
    layout: Layout,
}

impl Model {
    pub(crate) fn from_domain(domain: Domain, layout: Layout) -> Self {
        Self { domain: Arc::new(domain), layout }
    }

    pub(crate) fn model(&self) -> &RewardUncertainMdp {
        self.domain.model()
    }

    /// The belief given (weights, kept when they sum to 1, else normalised, as the command
    /// line's `--belief` is), or the prior.
    pub(crate) fn belief(&self, belief: Option<&Bound<'_, PyAny>>) -> PyResult<Belief> {
        let Some(belief) = belief else { return Ok(self.model().prior().clone()) };
        let b = floats(belief, "belief")?.dims(1, "belief", "(n,): one weight per candidate")?;
        let b = Belief::given(b.data).map_err(py_err)?;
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

#[pymethods]
impl Model {
    #[new]
    #[pyo3(signature = (transitions, rewards=None, *, features=None, weights=None, start=None, terminal=None,
        gamma=None, horizon=None, prior=None, names=None, actions=None, grid=None, name=None))]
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
        actions: Option<Vec<String>>,
        grid: Option<(usize, usize)>,
        name: Option<String>,
    ) -> PyResult<Self> {
        let rewards = rewards.map(|r| floats(r, "rewards")).transpose()?;
        let features = features.map(|f| floats(f, "features")).transpose()?;
        let weights = weights.map(|w| floats(w, "weights")).transpose()?;
        let prior = prior.map(|p| belief_from(p, "prior")).transpose()?;
        // Repeated weight vectors (posterior samples) are merged, their probabilities summed, as
        // a domain file's [samples] merges them: (the rows kept, the rows given).
        // Only rows the model can take (finite, one weight per feature) and that are not named:
        // named rows are candidates as given, and errors name the rows as given.
        let d = features.as_ref().and_then(|f| f.shape.last().copied());
        let mergeable = |w: &crate::arrays::Array<f64>| {
            names.is_none()
                && w.shape.len() == 2
                && w.shape[0] >= 1
                && Some(w.shape[1]) == d
                && w.data.iter().all(|x| x.is_finite())
        };
        let (weights, prior, merged) = match (weights, prior) {
            (Some(w), p) if mergeable(&w) => {
                let (rows, d) = (w.shape[0], w.shape[1]);
                let mass = match &p {
                    Some(b) if b.len() != rows => {
                        return Err(invalid(format!(
                            "prior: {} probabilities for {rows} rows of weights, expected one per row",
                            b.len()
                        )));
                    }
                    Some(b) => b.probabilities().to_vec(),
                    None => vec![1.0 / rows as f64; rows],
                };
                let (kept, summed) = evoi_domain::merge_repeated_rows(&w.data, d, &mass, usize::MAX)
                    .map_err(|i| invalid(format!("weights: row {i}")))?;
                if kept.len() == rows {
                    (Some(w), p, None)
                } else {
                    let data =
                        kept.iter().flat_map(|&i| w.data[i * d..(i + 1) * d].iter().copied()).collect();
                    let w = crate::arrays::Array { shape: vec![kept.len(), d], data };
                    (Some(w), Some(Belief::new(summed).map_err(py_err)?), Some((kept, rows)))
                }
            }
            (w, p) => (w, p, None),
        };
        let states = rewards
            .as_ref()
            .and_then(|r| r.shape.get(1).copied())
            .or_else(|| features.as_ref().and_then(|f| f.shape.first().copied()));
        let parts = transitions_from(py, transitions, states)?;
        let (s, a) = (parts.0, parts.1);
        let criterion = criterion_from(gamma, horizon)?;
        // Before anything the size of S or A is allocated.
        check_model_size(s, a, criterion)?;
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
            Some(p) => p,
            None => Belief::uniform(n).map_err(py_err)?,
        };
        let model = RewardUncertainMdp::from_set(mdp, set, prior).map_err(py_err)?;
        let mut domain = Domain::new(model).with_name(name);
        let names = match &merged {
            Some((kept, _)) => Some(kept.iter().map(|i| format!("candidate {i}")).collect()),
            None => names,
        };
        if let Some(names) = names {
            domain = domain.with_candidate_names(names).map_err(|e| invalid(format!("names: {e}")))?;
        }
        if let Some((_, rows)) = merged {
            domain = domain.with_samples_read(rows);
        }
        if let Some(actions) = actions {
            domain = domain.with_action_names(actions).map_err(|e| invalid(format!("actions: {e}")))?;
        }
        if let Some((width, height)) = grid {
            let moves = domain.action_names().to_vec();
            domain = domain
                .with_grid(Geometry { width, height }, moves)
                .map_err(|e| invalid(format!("grid: {e}")))?;
        }
        let domain = py.detach(|| domain.check_plan_lengths()).map_err(|e| invalid(e.to_string()))?;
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

    /// How many posterior samples a domain file's `[samples]` read before repeats were merged
    /// into the candidates (None when the candidates did not come from samples).
    #[getter]
    fn samples_read(&self) -> Option<usize> {
        self.domain.samples_read()
    }

    /// The sentence saying how many samples were read and how many distinct candidates remain.
    #[getter]
    fn samples_note(&self) -> Option<String> {
        self.domain.samples_note()
    }

    /// The prior belief, (n,).
    #[getter]
    fn prior<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, self.model().prior().probabilities().to_vec())
    }

    /// The candidates' names.
    #[getter]
    fn candidate_names(&self) -> Vec<String> {
        self.domain.candidate_names().to_vec()
    }

    /// The model's name, if it has one.
    #[getter]
    fn name(&self) -> Option<String> {
        self.domain.name().map(str::to_string)
    }

    /// `(width, height)` of a grid world (state s is cell (s % width, s // width)), else None.
    #[getter]
    fn grid(&self) -> Option<(usize, usize)> {
        self.domain.geometry().map(|g| (g.width, g.height))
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
            self.domain.name().map_or(String::new(), |n| format!("{n:?}, ")),
            m.mdp().num_states(),
            m.mdp().num_actions(),
            m.num_candidates(),
            self.criterion()
        )
    }
}
