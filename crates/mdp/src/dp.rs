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

/// Picks the lowest action within tolerance of the best Q-value.
#[inline]
fn best_action(q: impl Iterator<Item = f64> + Clone) -> (usize, f64) {
    let max = q.clone().fold(f64::NEG_INFINITY, f64::max);
    let tol = TIE_TOLERANCE * max.abs().max(1.0);
    q.enumerate().find(|&(_, v)| v >= max - tol).unwrap_or((0, max))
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
    let terminal = mdp.terminal_flags();
    let actions = out.policy.actions_mut();
    for &s in order.iter().rev() {
        let s = s as usize;
        if terminal[s] {
            continue;
        }
        let base = s * a_count;
        let values = &out.values;
        let (a, v) = best_action((0..a_count).map(|a| q_value(mdp, reward, values, base + a)));
        actions[s] = ActionId::from_usize(a);
        out.values[s] = v;
    }
}

/// Howard's policy iteration with exact (dense LU) evaluation; used for discounted models and
/// cyclic episodic models, where every policy is proper and the evaluation system is regular.
fn policy_iteration(mdp: &Mdp, reward: &[f64], out: &mut Solution) -> Result<(), MdpError> {
    let a_count = mdp.num_actions();
    let terminal = mdp.terminal_flags();
    // Each improvement strictly increases the value, so the number of rounds is bounded by the
    // number of policies; the cap only guards against numerical cycling.
    for _round in 0..10_000 {
        out.values = state_values_linear(mdp, reward, (&out.policy).into())?;
        let mut changed = false;
        for s in 0..mdp.num_states() {
            if terminal[s] {
                continue;
            }
            let q = (0..a_count).map(|a| q_value(mdp, reward, &out.values, s * a_count + a));
            let (best, best_q) = best_action(q.clone());
            let current = out.policy.actions()[s].index();
            let current_q = q_value(mdp, reward, &out.values, s * a_count + current);
            // Switch only on a strict improvement, so the iteration cannot cycle among ties.
            if best != current && best_q > current_q + TIE_TOLERANCE * best_q.abs().max(1.0) {
                out.policy.actions_mut()[s] = ActionId::from_usize(best);
                changed = true;
            }
        }
        if !changed {
            // Final pass: among tied actions take the lowest index (values are unchanged).
            let values = out.values.clone();
            for s in (0..mdp.num_states()).filter(|&s| !terminal[s]) {
                let q = (0..a_count).map(|a| q_value(mdp, reward, &values, s * a_count + a));
                out.policy.actions_mut()[s] = ActionId::from_usize(best_action(q).0);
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
    let a_count = mdp.num_actions();
    let actions = mdp
        .states()
        .map(|s: StateId| {
            if mdp.is_terminal(s) {
                return ActionId::new(0);
            }
            let q = (0..a_count).map(|a| q_value(mdp, reward.values(), values, s.index() * a_count + a));
            ActionId::from_usize(best_action(q).0)
        })
        .collect();
    Ok(Policy::from_raw(actions))
}
