//! Exact dynamic programming: backward induction on acyclic models, policy iteration otherwise.
//!
//! **Invariant:** the optimal action of a state is the lowest-indexed action whose Q-value lies
//! within [`TIE_TOLERANCE`] (relative) of the best, so results never depend on float noise.

use crate::evaluate::state_values_linear;
use crate::{ActionId, Mdp, MdpError, Policy, Reward, StateId};

/// Relative tolerance under which two Q-values count as tied.
pub const TIE_TOLERANCE: f64 = 1e-9;

/// An optimal policy and its value at every state.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// The deterministic optimal policy (ties to the lowest action index).
    pub policy: Policy,
    /// V*(s) for every state (0 at terminal states).
    pub values: Vec<f64>,
}

impl Solution {
    /// An empty solution to pass to [`solve_into`], which sizes it.
    pub fn empty() -> Self {
        Self { policy: Policy::from_raw(Vec::new()), values: Vec::new() }
    }

    /// The expected value from the start distribution.
    pub fn start_value(&self, mdp: &Mdp) -> f64 {
        mdp.start_distribution().map(|(s, p)| p * self.values[s.index()]).sum()
    }
}

/// Solves the MDP exactly for `reward`.
pub fn solve(mdp: &Mdp, reward: &Reward) -> Result<Solution, MdpError> {
    let mut out = Solution::empty();
    solve_into(mdp, reward, &mut out)?;
    Ok(out)
}

/// [`solve`] into an existing solution, reusing its buffers (for many solves on one model).
/// Returns the start value.
pub fn solve_into(mdp: &Mdp, reward: &Reward, out: &mut Solution) -> Result<f64, MdpError> {
    reward.check_len(mdp)?;
    out.values.clear();
    out.values.resize(mdp.num_states(), 0.0);
    let actions = out.policy.actions_mut();
    actions.clear();
    actions.resize(mdp.num_states(), ActionId::new(0));
    match mdp.topological_order() {
        Some(order) => backward_induction(mdp, reward.values(), order, out),
        None => policy_iteration(mdp, reward.values(), out)?,
    }
    Ok(out.start_value(mdp))
}

/// The lowest action whose Q-value is within tolerance of the best.
#[inline]
fn best_action(q: &[f64]) -> usize {
    // Q-values are finite (rewards and probabilities are validated), so plain comparisons do.
    let mut max = f64::NEG_INFINITY;
    for &v in q {
        if v > max {
            max = v;
        }
    }
    let tol = TIE_TOLERANCE * max.abs().max(1.0);
    q.iter().position(|&v| v >= max - tol).unwrap_or(0)
}

/// Q(s, a) for every action of `s`, into `q`.
#[inline]
fn fill_q(mdp: &Mdp, reward: &[f64], values: &[f64], s: usize, q: &mut [f64]) {
    let base = s * q.len();
    for (a, q_a) in q.iter_mut().enumerate() {
        *q_a = q_value(mdp, reward, values, base + a);
    }
}

#[inline]
fn q_value(mdp: &Mdp, reward: &[f64], values: &[f64], pair: usize) -> f64 {
    let (succ, probs) = mdp.row(pair);
    let mut expected = 0.0;
    for (&s, &p) in succ.iter().zip(probs) {
        expected += p * values[s as usize];
    }
    reward[pair] + mdp.gamma() * expected
}

fn backward_induction(mdp: &Mdp, reward: &[f64], order: &[u32], out: &mut Solution) {
    let a_count = mdp.num_actions();
    let gamma = mdp.gamma();
    let terminal = mdp.terminal_flags();
    let (offsets, succ, probs) = mdp.transition_arrays();
    let actions = out.policy.actions_mut();
    let values = &mut out.values;
    let mut q = vec![0.0; a_count];
    // The hot loop of every query method: one pass over the transition table.
    let mut visit = |s: usize| {
        if terminal[s] {
            return;
        }
        let base = s * a_count;
        // The rows of one state are contiguous: slice them once.
        let offs = &offsets[base..=base + a_count];
        let first = offs[0] as usize;
        let (succ, probs) = (&succ[first..offs[a_count] as usize], &probs[first..offs[a_count] as usize]);
        for ((q_a, bounds), &r) in q.iter_mut().zip(offs.windows(2)).zip(&reward[base..base + a_count]) {
            let (b, e) = (bounds[0] as usize - first, bounds[1] as usize - first);
            let mut expected = 0.0;
            for (&next, &p) in succ[b..e].iter().zip(&probs[b..e]) {
                expected += p * values[next as usize];
            }
            *q_a = r + gamma * expected;
        }
        let a = best_action(&q);
        actions[s] = ActionId::from_usize(a);
        values[s] = q[a];
    };
    // Index order, when it is topological, reads the transition table front to back.
    if mdp.index_order_is_topological() {
        (0..mdp.num_states()).rev().for_each(&mut visit);
    } else {
        order.iter().rev().for_each(|&s| visit(s as usize));
    }
}

/// Howard's policy iteration with exact (dense LU) evaluation; used for discounted models and
/// cyclic episodic models, where every policy is proper and the evaluation system is regular.
fn policy_iteration(mdp: &Mdp, reward: &[f64], out: &mut Solution) -> Result<(), MdpError> {
    let terminal = mdp.terminal_flags();
    let mut q = vec![0.0; mdp.num_actions()];
    // Each improvement strictly increases the value, so the number of rounds is bounded by the
    // number of policies; the cap only guards against numerical cycling.
    for _round in 0..10_000 {
        out.values = state_values_linear(mdp, reward, (&out.policy).into())?;
        let mut changed = false;
        for s in 0..mdp.num_states() {
            if terminal[s] {
                continue;
            }
            fill_q(mdp, reward, &out.values, s, &mut q);
            let (best, current) = (best_action(&q), out.policy.actions()[s].index());
            // Switch only on a strict improvement, so the iteration cannot cycle among ties.
            if q[best] > q[current] + TIE_TOLERANCE * q[best].abs().max(1.0) {
                out.policy.actions_mut()[s] = ActionId::from_usize(best);
                changed = true;
            }
        }
        if !changed {
            // Final pass: among tied actions take the lowest index (values are unchanged).
            for s in (0..mdp.num_states()).filter(|&s| !terminal[s]) {
                fill_q(mdp, reward, &out.values, s, &mut q);
                out.policy.actions_mut()[s] = ActionId::from_usize(best_action(&q));
            }
            out.values = state_values_linear(mdp, reward, (&out.policy).into())?;
            return Ok(());
        }
    }
    // Unreachable in exact arithmetic; report as a numerical failure rather than loop forever.
    Err(MdpError::Singular)
}

/// The greedy policy with respect to given state values (ties to the lowest action).
pub fn greedy_policy(mdp: &Mdp, reward: &Reward, values: &[f64]) -> Result<Policy, MdpError> {
    reward.check_len(mdp)?;
    crate::reward::check_len(values.len(), mdp.num_states(), "state values")?;
    let mut q = vec![0.0; mdp.num_actions()];
    let actions = mdp
        .states()
        .map(|s: StateId| {
            if mdp.is_terminal(s) {
                return ActionId::new(0);
            }
            fill_q(mdp, reward.values(), values, s.index(), &mut q);
            ActionId::from_usize(best_action(&q))
        })
        .collect();
    Ok(Policy::from_raw(actions))
}
