//! Backward induction for several rewards in one pass over an acyclic model, bit for bit as one
//! [`solve_into`] per reward: the transition table is read once for up to [`LANES`] rewards.

use crate::dp::{larger, tolerance};
use crate::{ActionId, Mdp, MdpError, Reward, Solution, solve_into};

/// The most rewards one pass of [`LaneSolver`] solves together. Each lane's values sit beside
/// the others' (`values[s * L + l]`), so a successor's values for every lane are one load; four
/// lanes keep them in the second cache level on a 10,000-state grid.
pub const LANES: usize = 4;

/// Buffers for solving several rewards per pass ([`LaneSolver::solve_into`]).
#[derive(Debug, Default, Clone)]
pub struct LaneSolver {
    /// `values[s * L + l]`.
    values: Vec<f64>,
}

impl LaneSolver {
    /// Empty buffers, sized by the first solve.
    pub fn new() -> Self {
        Self::default()
    }

    /// Solves `mdp` for each of `rewards` into the matching solution of `out` (resized to
    /// `rewards.len()`), and returns the start values. Every solution is the one [`solve_into`]
    /// gives, to the bit: on an acyclic model up to [`LANES`] rewards share one backward pass,
    /// with each lane's arithmetic in the same order as a single solve; otherwise (a cyclic
    /// model, or a single reward left over after the passes of four) each is solved on its own.
    pub fn solve_into(
        &mut self,
        mdp: &Mdp,
        rewards: &[Reward],
        out: &mut Vec<Solution>,
    ) -> Result<Vec<f64>, MdpError> {
        for reward in rewards {
            reward.check_len(mdp)?;
        }
        out.resize_with(rewards.len(), Solution::empty);
        let mut starts = Vec::with_capacity(rewards.len());
        let Some(order) = mdp.topological_order() else {
            for (reward, solution) in rewards.iter().zip(out.iter_mut()) {
                starts.push(solve_into(mdp, reward, solution)?);
            }
            return Ok(starts);
        };
        for (rewards, out) in rewards.chunks(LANES).zip(out.chunks_mut(LANES)) {
            match rewards.len() {
                4 => self.pass::<4>(mdp, order, rewards, out),
                3 => self.pass::<3>(mdp, order, rewards, out),
                2 => self.pass::<2>(mdp, order, rewards, out),
                _ => {
                    solve_into(mdp, &rewards[0], &mut out[0])?;
                }
            }
            starts.extend(out.iter().map(|solution| solution.start_value(mdp)));
        }
        Ok(starts)
    }

    /// One backward pass for exactly `L` rewards, states in reverse topological `order` (or
    /// index order, when that is topological).
    fn pass<const L: usize>(&mut self, mdp: &Mdp, order: &[u32], rewards: &[Reward], out: &mut [Solution]) {
        let num_states = mdp.num_states();
        self.values.clear();
        self.values.resize(num_states * L, 0.0);
        let mut scales = [0.0; L];
        for (scale, reward) in scales.iter_mut().zip(rewards) {
            *scale = reward.scale();
        }
        let (offsets, successors, probabilities) = mdp.transition_arrays();
        let kernel = Kernel::<L> {
            num_actions: mdp.num_actions(),
            gamma: mdp.gamma(),
            terminal: mdp.terminal_flags(),
            offsets,
            successors,
            probabilities,
            rewards: std::array::from_fn(|l| rewards[l].values()),
            scales,
        };
        for solution in out.iter_mut() {
            let actions = solution.policy.actions_mut();
            actions.clear();
            actions.resize(num_states, ActionId::new(0));
        }
        let mut lanes = out.iter_mut();
        let mut actions: [&mut [ActionId]; L] = std::array::from_fn(|_| {
            lanes.next().map_or(&mut [][..], |s| s.policy.actions_mut().as_mut_slice())
        });
        let mut q = vec![[0.0; L]; kernel.num_actions];
        if mdp.index_order_is_topological() {
            for s in (0..num_states).rev() {
                kernel.visit(s, &mut self.values, &mut actions, &mut q);
            }
        } else {
            for &s in order.iter().rev() {
                kernel.visit(s as usize, &mut self.values, &mut actions, &mut q);
            }
        }
        for (l, solution) in out.iter_mut().enumerate() {
            solution.values.clear();
            solution.values.extend((0..num_states).map(|s| self.values[s * L + l]));
        }
    }
}

/// What one backward-induction step of `L` lanes reads.
struct Kernel<'a, const L: usize> {
    num_actions: usize,
    gamma: f64,
    terminal: &'a [bool],
    offsets: &'a [u32],
    successors: &'a [u32],
    probabilities: &'a [f64],
    /// Each lane's reward.
    rewards: [&'a [f64]; L],
    scales: [f64; L],
}

impl<const L: usize> Kernel<'_, L> {
    /// Every lane's Q-values at `s` and its best action, each lane summed as `dp` sums one
    /// reward: `r + gamma * (0 + p_1 v_1 + p_2 v_2 + ...)` in row order, then the tie rule.
    #[inline(always)]
    fn visit(&self, s: usize, values: &mut [f64], actions: &mut [&mut [ActionId]; L], q: &mut [[f64; L]]) {
        if self.terminal[s] {
            return;
        }
        let base = s * self.num_actions;
        let mut max = [f64::NEG_INFINITY; L];
        for (a, q_a) in q.iter_mut().enumerate() {
            let rows = self.offsets[base + a] as usize..self.offsets[base + a + 1] as usize;
            let mut expected = [0.0; L];
            for (&next, &p) in self.successors[rows.clone()].iter().zip(&self.probabilities[rows]) {
                let next = &values[next as usize * L..][..L];
                for l in 0..L {
                    expected[l] += p * next[l];
                }
            }
            for l in 0..L {
                let value = self.rewards[l][base + a] + self.gamma * expected[l];
                q_a[l] = value;
                max[l] = larger(max[l], value);
            }
        }
        // The tie rule of `dp::lowest_within_tolerance` for every lane at once: the lowest action
        // whose Q-value reaches the lane's threshold (the action 0 when none does, as there).
        let mut threshold = [0.0; L];
        for l in 0..L {
            threshold[l] = max[l] - tolerance(max[l], self.scales[l]);
        }
        let (mut best, mut value) = ([0_u32; L], q[0]);
        for (a, q_a) in q.iter().enumerate().rev() {
            for l in 0..L {
                let reaches = q_a[l] >= threshold[l];
                best[l] = if reaches { a as u32 } else { best[l] };
                value[l] = if reaches { q_a[l] } else { value[l] };
            }
        }
        for l in 0..L {
            actions[l][s] = ActionId::new(best[l]);
        }
        values[s * L..][..L].copy_from_slice(&value);
    }
}
