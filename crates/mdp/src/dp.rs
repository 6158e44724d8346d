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
    lowest_within_tolerance(q, q.iter().fold(f64::NEG_INFINITY, |max, &v| larger(max, v)))
}

/// The larger of two finite numbers (Q-values are finite: rewards and probabilities are
/// validated), without the NaN handling of `f64::max`.
#[inline(always)]
fn larger(max: f64, v: f64) -> f64 {
    if v > max { v } else { max }
}

/// The lowest action whose Q-value is within tolerance of `max`, the largest of them.
///
/// Free of data-dependent branches: in backward induction a mispredicted best action would
/// stall the loads of the successor values that follow.
#[inline(always)]
fn lowest_within_tolerance(q: &[f64], max: f64) -> usize {
    let threshold = max - TIE_TOLERANCE * max.abs().max(1.0);
    q.iter().enumerate().rev().fold(0, |best, (a, &v)| if v >= threshold { a } else { best })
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

/// Above this many states the values no longer sit in the first cache levels, and backward
/// induction asks for the values of a state's successors a few states ahead of their use.
const PREFETCH_MIN_STATES: usize = 1 << 15;

/// How many states ahead of their use the successor values are requested.
const PREFETCH_AHEAD: usize = 8;

fn backward_induction(mdp: &Mdp, reward: &[f64], order: &[u32], out: &mut Solution) {
    let kernel = Kernel {
        a_count: mdp.num_actions(),
        gamma: mdp.gamma(),
        terminal: mdp.terminal_flags(),
        arrays: mdp.transition_arrays(),
        reward,
    };
    let actions = out.policy.actions_mut();
    let values = &mut out.values;
    // Q-values of one state; on the stack for the usual handful of actions.
    let (mut q_stack, mut q_heap) = ([0.0; 8], Vec::new());
    let q: &mut [f64] = if kernel.a_count <= q_stack.len() {
        &mut q_stack[..kernel.a_count]
    } else {
        q_heap.resize(kernel.a_count, 0.0);
        &mut q_heap
    };
    let n = mdp.num_states();
    let prefetch = n >= PREFETCH_MIN_STATES;
    // Index order, when it is topological, reads the transition table front to back.
    if mdp.index_order_is_topological() {
        for s in (0..n).rev() {
            if prefetch && s >= PREFETCH_AHEAD {
                kernel.prefetch_successors(s - PREFETCH_AHEAD, values);
            }
            kernel.visit(s, values, actions, q);
        }
    } else {
        for i in (0..order.len()).rev() {
            if prefetch && i >= PREFETCH_AHEAD {
                kernel.prefetch_successors(order[i - PREFETCH_AHEAD] as usize, values);
            }
            kernel.visit(order[i] as usize, values, actions, q);
        }
    }
}

/// What one backward-induction step reads.
struct Kernel<'a> {
    a_count: usize,
    gamma: f64,
    terminal: &'a [bool],
    arrays: (&'a [u32], &'a [u32], &'a [f64]),
    reward: &'a [f64],
}

impl Kernel<'_> {
    /// The hot loop of every query method: Q-values of `s` and its best action.
    #[inline(always)]
    fn visit(&self, s: usize, values: &mut [f64], actions: &mut [ActionId], q: &mut [f64]) {
        if self.terminal[s] {
            return;
        }
        let (offsets, succ, probs) = self.arrays;
        let a_count = self.a_count;
        let base = s * a_count;
        // The rows of one state are contiguous: slice them once.
        let offs = &offsets[base..=base + a_count];
        let first = offs[0] as usize;
        let (succ, probs) = (&succ[first..offs[a_count] as usize], &probs[first..offs[a_count] as usize]);
        let mut max = f64::NEG_INFINITY;
        for ((q_a, bounds), &r) in q.iter_mut().zip(offs.windows(2)).zip(&self.reward[base..base + a_count]) {
            let (b, e) = (bounds[0] as usize - first, bounds[1] as usize - first);
            // Three successors (the intended move and two slips of a grid) is the common row;
            // its sum, unrolled, is added in the same order as the loop's.
            let expected = if let (&[n0, n1, n2], &[p0, p1, p2]) = (&succ[b..e], &probs[b..e]) {
                0.0 + p0 * values[n0 as usize] + p1 * values[n1 as usize] + p2 * values[n2 as usize]
            } else {
                let mut expected = 0.0;
                for (&next, &p) in succ[b..e].iter().zip(&probs[b..e]) {
                    expected += p * values[next as usize];
                }
                expected
            };
            let value = r + self.gamma * expected;
            *q_a = value;
            // The running maximum, rather than a second pass in `best_action`: about 12% faster.
            max = larger(max, value);
        }
        let best = lowest_within_tolerance(q, max);
        actions[s] = ActionId::from_usize(best);
        values[s] = q[best];
    }

    /// Asks the cache for the values of the successors of `s`.
    #[inline(always)]
    fn prefetch_successors(&self, s: usize, values: &[f64]) {
        let (offsets, succ, _) = self.arrays;
        let base = s * self.a_count;
        for &next in &succ[offsets[base] as usize..offsets[base + self.a_count] as usize] {
            prefetch(&values[next as usize]);
        }
    }
}

/// A cache hint: no effect on results.
#[inline(always)]
fn prefetch(value: &f64) {
    #[cfg(all(target_arch = "x86_64", target_feature = "sse"))]
    safe_arch::prefetch_t0(value);
    #[cfg(not(all(target_arch = "x86_64", target_feature = "sse")))]
    let _ = value;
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
