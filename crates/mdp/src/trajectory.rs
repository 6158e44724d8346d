//! l-step trajectories of a policy: seeded sampling and the exact distribution.

use rand::{Rng, RngExt};

use crate::{ActionId, Mdp, MdpError, PolicyRef, StateId};

/// A trajectory from `start`: the action taken and the state reached at each step. It stops
/// early if it reaches a terminal state.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Trajectory {
    start: StateId,
    steps: Vec<(ActionId, StateId)>,
}

impl Trajectory {
    /// A trajectory from explicit steps (not checked against a model).
    pub fn new(start: StateId, steps: Vec<(ActionId, StateId)>) -> Self {
        Self { start, steps }
    }

    /// The state it starts from.
    pub fn start(&self) -> StateId {
        self.start
    }

    /// (action taken, state reached) at each step.
    pub fn steps(&self) -> &[(ActionId, StateId)] {
        &self.steps
    }

    /// The states after the start, one per step.
    pub fn states(&self) -> impl Iterator<Item = StateId> + '_ {
        self.steps.iter().map(|&(_, s)| s)
    }

    /// The (state, action) pairs: the state each action was taken in.
    pub fn pairs(&self) -> impl Iterator<Item = (StateId, ActionId)> + '_ {
        let from = std::iter::once(self.start).chain(self.states());
        from.zip(self.steps.iter().map(|&(a, _)| a))
    }

    /// Number of steps.
    pub fn len(&self) -> usize {
        self.steps.len()
    }

    /// Whether it has no steps (it started in a terminal state).
    pub fn is_empty(&self) -> bool {
        self.steps.is_empty()
    }
}

/// Samples a `len`-step trajectory of `policy` from `start`.
pub fn sample_trajectory<'a, R: Rng + ?Sized>(
    mdp: &Mdp,
    policy: impl Into<PolicyRef<'a>>,
    start: StateId,
    len: usize,
    rng: &mut R,
) -> Result<Trajectory, MdpError> {
    let policy = policy.into();
    policy.check_shape(mdp)?;
    mdp.check_state(start, "trajectory start")?;
    let mut steps = Vec::with_capacity(len);
    let mut state = start;
    for _ in 0..len {
        if mdp.is_terminal(state) {
            break;
        }
        policy.check_at(mdp, state)?;
        let action = match policy {
            PolicyRef::Deterministic(p) => p.action(state),
            PolicyRef::Packed { pack, index } => pack.action(index, state),
            PolicyRef::Stochastic(p) => ActionId::from_usize(draw(p.row(state), rng)),
        };
        let (succ, probs) = mdp.successors(state, action);
        state = StateId::new(succ[draw(probs, rng)]);
        steps.push((action, state));
    }
    Ok(Trajectory { start, steps })
}

/// Draws an index with probability proportional to `weights` (each >= 0), from one uniform
/// number of `rng`; `None` when no weight is positive. Zero weights are never drawn, and round-off
/// at the end of the scan falls on the last positive weight.
pub fn weighted_index<R: Rng + ?Sized>(weights: &[f64], rng: &mut R) -> Option<usize> {
    let last = weights.iter().rposition(|&w| w > 0.0)?;
    let total: f64 = weights.iter().filter(|&&w| w > 0.0).sum();
    let mut u = rng.random::<f64>() * total;
    for (i, &w) in weights.iter().enumerate() {
        if w > 0.0 {
            if u < w {
                return Some(i);
            }
            u -= w;
        }
    }
    Some(last)
}

/// Index drawn from a distribution with a positive entry.
fn draw<R: Rng + ?Sized>(probs: &[f64], rng: &mut R) -> usize {
    weighted_index(probs, rng).unwrap_or(0)
}

/// The exact distribution of `len`-step trajectories of `policy` from `start`, in a
/// deterministic order (depth first, actions and successors by index). Fails if it has more
/// than `cap` outcomes.
pub fn trajectory_distribution<'a>(
    mdp: &Mdp,
    policy: impl Into<PolicyRef<'a>>,
    start: StateId,
    len: usize,
    cap: usize,
) -> Result<Vec<(Trajectory, f64)>, MdpError> {
    let policy = policy.into();
    policy.check_shape(mdp)?;
    mdp.check_state(start, "trajectory start")?;
    let mut out = Vec::new();
    let mut path = Vec::with_capacity(len);
    expand(mdp, policy, start, len, 1.0, &mut path, &mut out, cap, start)?;
    Ok(out)
}

fn expand(
    mdp: &Mdp,
    policy: PolicyRef<'_>,
    state: StateId,
    remaining: usize,
    prob: f64,
    path: &mut Vec<(ActionId, StateId)>,
    out: &mut Vec<(Trajectory, f64)>,
    cap: usize,
    start: StateId,
) -> Result<(), MdpError> {
    if remaining == 0 || mdp.is_terminal(state) {
        if out.len() == cap {
            return Err(MdpError::TrajectoryCap { steps: path.len() + remaining, cap });
        }
        out.push((Trajectory { start, steps: path.clone() }, prob));
        return Ok(());
    }
    policy.check_at(mdp, state)?;
    let mut actions = Vec::new();
    policy.for_each_action(state, |a, p| actions.push((a, p)));
    for (a, pa) in actions {
        let (succ, probs) = mdp.successors(state, a);
        for (&next, &p) in succ.iter().zip(probs) {
            path.push((a, StateId::new(next)));
            expand(mdp, policy, StateId::new(next), remaining - 1, prob * pa * p, path, out, cap, start)?;
            path.pop();
        }
    }
    Ok(())
}

/// A distance between states, summed over steps to compare trajectories (Manhattan on grids).
pub trait StateDistance {
    /// d(a, b) >= 0.
    fn distance(&self, a: StateId, b: StateId) -> f64;

    /// The largest distance between two states (an upper bound will do): the unit in which an
    /// operator's "about equal" between two paths is a fraction (a path of l steps is at most
    /// l times this from another).
    fn diameter(&self) -> f64;

    /// d(u, v) = sum over steps t of d(u_t, v_t), over the states after the start. Trajectories
    /// of different lengths (one stopped at a terminal state) are compared over the longer one,
    /// the shorter standing still at its last state.
    fn trajectory_distance(&self, u: &Trajectory, v: &Trajectory) -> f64 {
        let steps = u.len().max(v.len());
        let at = |t: &Trajectory, i: usize| t.steps.get(i).or(t.steps.last()).map_or(t.start, |&(_, s)| s);
        (0..steps).map(|i| self.distance(at(u, i), at(v, i))).sum()
    }
}

/// The distance of models without geometry: 0 between a state and itself, 1 between any two
/// others, so that the distance of two trajectories counts the steps at which they differ.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DiscreteDistance;

impl StateDistance for DiscreteDistance {
    fn distance(&self, a: StateId, b: StateId) -> f64 {
        if a == b { 0.0 } else { 1.0 }
    }

    fn diameter(&self) -> f64 {
        1.0
    }
}

/// The distribution of the state reached after each of `steps` steps of `policy` from `start`
/// (terminal states absorb: a trajectory that ends early stays at its last state). Exact, by
/// forward propagation; each step's states are sorted by index. Expected step-summed distances
/// to the trajectories of a policy need only these marginals.
pub fn state_marginals<'a>(
    mdp: &Mdp,
    policy: impl Into<PolicyRef<'a>>,
    start: StateId,
    steps: usize,
) -> Result<Vec<Vec<(StateId, f64)>>, MdpError> {
    let policy = policy.into();
    policy.check_shape(mdp)?;
    mdp.check_state(start, "trajectory start")?;
    let mut current = vec![(start, 1.0)];
    let mut out = Vec::with_capacity(steps);
    for _ in 0..steps {
        let mut next: Vec<(StateId, f64)> = Vec::new();
        for &(s, p) in &current {
            if mdp.is_terminal(s) {
                next.push((s, p));
                continue;
            }
            policy.check_at(mdp, s)?;
            policy.for_each_action(s, |a, pa| {
                let (succ, probs) = mdp.successors(s, a);
                next.extend(succ.iter().zip(probs).map(|(&n, &q)| (StateId::new(n), p * pa * q)));
            });
        }
        crate::model::merge_by_key(&mut next);
        out.push(next.clone());
        current = next;
    }
    Ok(out)
}
