//! A model's parts from numpy arrays: transitions (dense, or one matrix per action), terminal
//! states, the start, the criterion, and the candidates' rewards or features; every shape is
//! checked against the model, and every size against the library's limits before it is
//! allocated.

use evoi_mdp::{
    ActionId, Criterion, Features, Mdp, MdpBuilder, MdpError, Reward, RewardSet, StateId, check_size,
};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};

use crate::arrays::{Array, floats, index, ints, shape};
use crate::error::{invalid, py_err};

/// The transitions of action `a`: `(state, successor, probability)` entries.
pub(crate) type Entries = Vec<Vec<(usize, usize, f64)>>;

pub(crate) fn transitions_from(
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
pub(crate) fn terminal_from(obj: Option<&Bound<'_, PyAny>>, s: usize) -> PyResult<Vec<bool>> {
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

pub(crate) fn criterion_from(gamma: Option<f64>, horizon: Option<usize>) -> PyResult<Criterion> {
    match (gamma, horizon) {
        (Some(_), Some(_)) => Err(invalid("give gamma (discounted) or horizon (finite horizon), not both")),
        (Some(g), None) => Ok(Criterion::Discounted(g)),
        (None, Some(h)) => Ok(Criterion::FiniteHorizon(h)),
        (None, None) => Ok(Criterion::Episodic),
    }
}

/// Refuses a model of S states and A actions, unrolled by its criterion, past the size limits.
pub(crate) fn check_model_size(s: usize, a: usize, criterion: Criterion) -> PyResult<()> {
    check_size(s, a, 0, layers(criterion)).map_err(py_err)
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
pub(crate) enum Start {
    State(usize),
    Distribution(Vec<(StateId, f64)>),
}

pub(crate) fn start_from(obj: Option<&Bound<'_, PyAny>>, s: usize) -> PyResult<Start> {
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

pub(crate) fn mdp_from(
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
pub(crate) fn rewards_from(mdp: &Mdp, r: Array<f64>) -> PyResult<RewardSet> {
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
    if r.shape.len() == 3 {
        // A terminal state has no actions: its reward is a state reward, collected on arrival.
        let per = r.shape[2];
        for (i, values) in r.data.chunks(row).enumerate() {
            for s in (0..r.shape[1]).filter(|&s| mdp.is_terminal(evoi_mdp::StateId::new(s as u32))) {
                if values[s * per..(s + 1) * per].iter().any(|&v| v != 0.0) {
                    return Err(invalid(format!(
                        "rewards[{i}, {s}, :]: state {s} is terminal and has no actions; give its reward as a \
                         state reward (an (n, S) array), collected on arriving there"
                    )));
                }
            }
        }
    }
    let rewards: Result<Vec<Reward>, _> = if r.shape.len() == 2 {
        r.data.chunks(row).map(|values| Reward::from_state_values(mdp, values)).collect()
    } else {
        r.data.chunks(row).map(|values| Reward::new(mdp, values.to_vec())).collect()
    };
    RewardSet::new(mdp, &rewards.map_err(py_err)?).map_err(py_err)
}

/// Linear rewards: features `(S, A, d)` or `(S, d)` (over the model's states, or those of one
/// layer under a finite horizon) and weights `(n, d)`.
pub(crate) fn linear_from(mdp: &Mdp, features: Array<f64>, weights: Array<f64>) -> PyResult<RewardSet> {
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
    if features.shape.len() == 3 {
        // As for pair rewards: a terminal state has no actions.
        let per = a * d;
        for s in (0..features.shape[0]).filter(|&s| mdp.is_terminal(evoi_mdp::StateId::new(s as u32))) {
            if features.data[s * per..(s + 1) * per].iter().any(|&v| v != 0.0) {
                return Err(invalid(format!(
                    "features[{s}, :, :]: state {s} is terminal and has no actions; give its features per \
                     state (an (S, d) array), collected on arriving there"
                )));
            }
        }
    }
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
