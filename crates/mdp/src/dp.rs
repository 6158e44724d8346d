//! Exact dynamic programming: backward induction on acyclic models, policy iteration otherwise.
//!
//! **Invariant:** the optimal action of a state is the lowest-indexed action whose Q-value lies
//! within [`TIE_TOLERANCE`] of the best, relative to the larger of the best Q-value's magnitude
//! and the reward's scale ([`Reward::scale`]), so results never depend on float noise and do not
//! change when the reward is scaled by a positive factor.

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
        Some(order) => backward_induction(mdp, reward.values(), reward.scale(), order, out),
        None => policy_iteration(mdp, reward.values(), reward.scale(), out)?,
    }
    Ok(out.start_value(mdp))
}

/// The lowest action whose Q-value is within tolerance of the best.
#[inline]
fn best_action(q: &[f64], scale: f64) -> usize {
    lowest_within_tolerance(q, q.iter().fold(f64::NEG_INFINITY, |max, &v| larger(max, v)), scale)
}

/// The one tie rule of the workspace: the lowest index whose value is within
/// [`TIE_TOLERANCE`] x max(|largest value|, `scale`) of the largest, for finite values. Actions
/// of a solve, answers of a noiseless operator and actions read from occupancies all use it, so
/// every choice is unchanged when the numbers are scaled together.
pub fn lowest_near_max(values: &[f64], scale: f64) -> usize {
    best_action(values, scale)
}

/// The tie tolerance at a best Q-value `max` for a reward of scale `scale`.
#[inline(always)]
pub(crate) fn tolerance(max: f64, scale: f64) -> f64 {
    TIE_TOLERANCE * max.abs().max(scale)
}

/// The larger of two finite numbers (Q-values are finite: rewards and probabilities are
/// validated), without the NaN handling of `f64::max`.
#[inline(always)]
pub(crate) fn larger(max: f64, v: f64) -> f64 {
    if v > max { v } else { max }
}

/// The lowest action whose Q-value is within tolerance of `max`, the largest of them.
///
/// Written as selects, not branches: in backward induction a mispredicted best action would
/// flush the loads of the successor values that follow.
#[inline(always)]
fn lowest_within_tolerance(q: &[f64], max: f64, scale: f64) -> usize {
    let threshold = max - tolerance(max, scale);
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
    reward[pair] + mdp.gamma() * expectation(succ, probs, values)
}

/// sum_i probs[i] * values[succ[i]], added in row order from +0.0, so every caller gets the
/// same bits.
#[inline(always)]
fn expectation(succ: &[u32], probs: &[f64], values: &[f64]) -> f64 {
    // Three successors (N, NE, NW of the grids, fewer only at their edges) is the common row;
    // unrolled, it is about 10% faster. The leading `0.0 +` is the loop's starting value: it
    // turns a -0.0 first product (an underflow) into +0.0, as the loop does.
    if let (&[n0, n1, n2], &[p0, p1, p2]) = (succ, probs) {
        return 0.0 + p0 * values[n0 as usize] + p1 * values[n1 as usize] + p2 * values[n2 as usize];
    }
    let mut expected = 0.0;
    for (&next, &p) in succ.iter().zip(probs) {
        expected += p * values[next as usize];
    }
    expected
}

/// Above this many states the values no longer sit in the first cache levels, and backward
/// induction asks for the values of a state's successors a few states ahead of their use.
const PREFETCH_MIN_STATES: usize = 1 << 15;

// `crates/mdp/tests/mdp/backward_induction.rs` reaches the prefetching pass with models of 35,000 states.
const _: () = assert!(PREFETCH_MIN_STATES <= 35_000);

/// How many states ahead of their use the successor values are requested.
const PREFETCH_AHEAD: usize = 8;

/// Up to this many actions, the Q-values of a state live on the stack.
const STACK_ACTIONS: usize = 8;

fn backward_induction(mdp: &Mdp, reward: &[f64], scale: f64, order: &[u32], out: &mut Solution) {
    let (offsets, successors, probabilities) = mdp.transition_arrays();
    let kernel = Kernel {
        num_actions: mdp.num_actions(),
        gamma: mdp.gamma(),
        terminal: mdp.terminal_flags(),
        offsets,
        successors,
        probabilities,
        reward,
        scale,
    };
    let actions = out.policy.actions_mut();
    let values = &mut out.values;
    let (mut q_stack, mut q_heap) = ([0.0; STACK_ACTIONS], Vec::new());
    let q: &mut [f64] = if kernel.num_actions <= STACK_ACTIONS {
        &mut q_stack[..kernel.num_actions]
    } else {
        q_heap.resize(kernel.num_actions, 0.0);
        &mut q_heap
    };
    let n = mdp.num_states();
    let prefetch = n >= PREFETCH_MIN_STATES;
    // Index order, when it is topological, reads the transition table front to back. Two loops
    // rather than one generic over the order: the generic one measured 5-10% slower.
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
    num_actions: usize,
    gamma: f64,
    terminal: &'a [bool],
    /// The CSR transition table of the model.
    offsets: &'a [u32],
    successors: &'a [u32],
    probabilities: &'a [f64],
    reward: &'a [f64],
    /// The reward's scale (tie tolerance).
    scale: f64,
}

impl Kernel<'_> {
    /// The hot loop of every query method: the Q-values of `s` and its best action.
    #[inline(always)]
    fn visit(&self, s: usize, values: &mut [f64], actions: &mut [ActionId], q: &mut [f64]) {
        if self.terminal[s] {
            return;
        }
        let base = s * self.num_actions;
        // The rows of one state are contiguous: slice them once.
        let offs = &self.offsets[base..=base + self.num_actions];
        let (first, last) = (offs[0] as usize, offs[self.num_actions] as usize);
        let (succ, probs) = (&self.successors[first..last], &self.probabilities[first..last]);
        let mut max = f64::NEG_INFINITY;
        for ((q_a, bounds), &r) in
            q.iter_mut().zip(offs.windows(2)).zip(&self.reward[base..base + self.num_actions])
        {
            let (b, e) = (bounds[0] as usize - first, bounds[1] as usize - first);
            let value = r + self.gamma * expectation(&succ[b..e], &probs[b..e], values);
            *q_a = value;
            // A running maximum spares `best_action` its second pass over q.
            max = larger(max, value);
        }
        let best = lowest_within_tolerance(q, max, self.scale);
        actions[s] = ActionId::from_usize(best);
        values[s] = q[best];
    }

    /// Asks the cache for the values of the successors of `s`.
    #[inline(always)]
    fn prefetch_successors(&self, s: usize, values: &[f64]) {
        let base = s * self.num_actions;
        let rows = self.offsets[base] as usize..self.offsets[base + self.num_actions] as usize;
        for &next in &self.successors[rows] {
            prefetch(&values[next as usize]);
        }
    }
}

/// A cache hint (x86_64 only; a no-op elsewhere): no effect on results.
#[inline(always)]
fn prefetch(value: &f64) {
    #[cfg(all(target_arch = "x86_64", target_feature = "sse"))]
    safe_arch::prefetch_t0(value);
    #[cfg(not(all(target_arch = "x86_64", target_feature = "sse")))]
    let _ = value;
}

/// Sweeps of value iteration that may precede policy iteration.
const WARM_START_SWEEPS: usize = 1000;

/// Starts policy iteration from the greedy policy of Gauss-Seidel value iteration (until the
/// values move by at most 1e-6 of the reward's scale, or [`WARM_START_SWEEPS`] sweeps), so that
/// few exact evaluations follow. Only the speed depends on it: policy iteration still ends at an
/// optimal policy, with its own final tie-breaking pass.
fn warm_start(mdp: &Mdp, reward: &[f64], scale: f64, out: &mut Solution) {
    let terminal = mdp.terminal_flags();
    let mut q = vec![0.0; mdp.num_actions()];
    let values = &mut out.values;
    values.iter_mut().for_each(|v| *v = 0.0);
    for _ in 0..WARM_START_SWEEPS {
        let mut moved = 0.0_f64;
        for s in (0..mdp.num_states()).filter(|&s| !terminal[s]) {
            fill_q(mdp, reward, values, s, &mut q);
            let best = q.iter().copied().fold(f64::NEG_INFINITY, larger);
            moved = moved.max((best - values[s]).abs());
            values[s] = best;
        }
        if moved <= 1e-6 * scale {
            break;
        }
    }
    for s in (0..mdp.num_states()).filter(|&s| !terminal[s]) {
        fill_q(mdp, reward, values, s, &mut q);
        out.policy.actions_mut()[s] = ActionId::from_usize(best_action(&q, scale));
    }
}

/// The round limit of policy iteration.
const POLICY_ITERATION_ROUNDS: usize = 10_000;

/// Howard's policy iteration with exact (dense LU) evaluation; used for discounted models and
/// cyclic episodic models, where every policy is proper and the evaluation system is regular.
fn policy_iteration(mdp: &Mdp, reward: &[f64], scale: f64, out: &mut Solution) -> Result<(), MdpError> {
    let terminal = mdp.terminal_flags();
    let mut q = vec![0.0; mdp.num_actions()];
    warm_start(mdp, reward, scale, out);
    // Each improvement strictly increases the value, so the number of rounds is bounded by the
    // number of policies; the cap only guards against numerical cycling.
    for _round in 0..POLICY_ITERATION_ROUNDS {
        out.values = state_values_linear(mdp, reward, (&out.policy).into())?;
        let mut changed = false;
        for s in 0..mdp.num_states() {
            if terminal[s] {
                continue;
            }
            fill_q(mdp, reward, &out.values, s, &mut q);
            let (best, current) = (best_action(&q, scale), out.policy.actions()[s].index());
            // Switch only on a strict improvement, so the iteration cannot cycle among ties.
            if q[best] > q[current] + tolerance(q[best], scale) {
                out.policy.actions_mut()[s] = ActionId::from_usize(best);
                changed = true;
            }
        }
        if !changed {
            // Final pass: among tied actions take the lowest index (values are unchanged).
            for s in (0..mdp.num_states()).filter(|&s| !terminal[s]) {
                fill_q(mdp, reward, &out.values, s, &mut q);
                out.policy.actions_mut()[s] = ActionId::from_usize(best_action(&q, scale));
            }
            out.values = state_values_linear(mdp, reward, (&out.policy).into())?;
            return Ok(());
        }
    }
    // Unreachable in exact arithmetic; report it rather than loop forever.
    Err(MdpError::NoConvergence { rounds: POLICY_ITERATION_ROUNDS })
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
            ActionId::from_usize(best_action(&q, reward.scale()))
        })
        .collect();
    Ok(Policy::from_raw(actions))
}
