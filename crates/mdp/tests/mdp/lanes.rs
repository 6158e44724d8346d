//! Several rewards solved in one pass ([`LaneSolver`]) against one [`solve`] each, bit for bit:
//! values and actions, for 1 to 9 rewards (whole and partial passes), on acyclic models in index
//! and in stored order, with exact ties, with more actions than the solver keeps on its stack,
//! with near ties that only a lane's own scale resolves (each lane has its own tie tolerance), and on a cyclic model (one
//! solve each).

use evoi_mdp::{LANES, LaneSolver, Mdp, Reward, Solution, solve};
use evoi_testkit::{random_acyclic, random_acyclic_local, random_discounted, random_reward};
use rand::seq::SliceRandom;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::backward_induction::relabelled;

fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

/// Solves `rewards` in passes and one at a time, and asserts the same bits.
fn check(mdp: &Mdp, rewards: &[Reward]) {
    let mut solver = LaneSolver::new();
    let mut out = vec![Solution::empty(); 2];
    let starts = solver.solve_into(mdp, rewards, &mut out).unwrap();
    assert_eq!(out.len(), rewards.len());
    for (i, reward) in rewards.iter().enumerate() {
        let alone = solve(mdp, reward).unwrap();
        assert_eq!(out[i].policy.actions(), alone.policy.actions(), "reward {i} of {}", rewards.len());
        assert_eq!(bits(&out[i].values), bits(&alone.values), "reward {i} of {}", rewards.len());
        assert_eq!(starts[i].to_bits(), alone.start_value(mdp).to_bits());
    }
}

/// Rewards in {-1, -0.5, 0, 0.5, 1} times `scale`: on deterministic moves many Q-values tie.
fn halves(rng: &mut ChaCha8Rng, mdp: &Mdp, scale: f64) -> Reward {
    let values = (0..mdp.num_pairs()).map(|_| scale * f64::from(rng.random_range(-2i32..=2)) / 2.0).collect();
    Reward::new(mdp, values).unwrap()
}

/// Halves plus perturbations of at most 1e-8, with a reward of 1e3 at the start state's first
/// pair (no state leads back to the start): ties within this reward's tolerance (1e-9 of its
/// scale, 1e3) that a reward of scale 1 would tell apart.
fn near_halves(rng: &mut ChaCha8Rng, mdp: &Mdp) -> Reward {
    let mut values: Vec<f64> = halves(rng, mdp, 1.0).values().to_vec();
    for v in &mut values {
        *v += 1e-8 * rng.random_range(-1.0..1.0);
    }
    values[0] = 1e3;
    Reward::new(mdp, values).unwrap()
}

#[test]
fn passes_equal_single_solves_bit_for_bit() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let mut models: Vec<Mdp> = vec![
        random_acyclic(&mut rng, 300, 3, 3, 4),
        random_acyclic_local(&mut rng, 2_000, 3, 3, 16),
        random_acyclic(&mut rng, 120, 9, 4, 2),
        random_acyclic(&mut rng, 500, 4, 1, 4),
        random_discounted(&mut rng, 60, 3, 3, 0.9),
    ];
    let base = random_acyclic(&mut rng, 400, 3, 2, 3);
    let mut rename: Vec<usize> = (0..base.num_states()).collect();
    rename.shuffle(&mut rng);
    let (shuffled, _) = relabelled(&base, &random_reward(&mut rng, &base), &rename);
    assert!(!shuffled.index_order_is_topological() && shuffled.topological_order().is_some());
    models.push(shuffled);
    for (m, mdp) in models.iter().enumerate() {
        for count in 1..=2 * LANES + 1 {
            let rewards: Vec<Reward> = (0..count)
                .map(|i| match (m + i) % 4 {
                    0 => random_reward(&mut rng, mdp),
                    // Ties at two scales a thousand apart, in one pass.
                    1 => halves(&mut rng, mdp, 1.0),
                    2 => halves(&mut rng, mdp, 1e3),
                    _ => near_halves(&mut rng, mdp),
                })
                .collect();
            check(mdp, &rewards);
        }
    }
}

#[test]
fn no_rewards_give_no_solutions() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mdp = random_acyclic(&mut rng, 20, 2, 2, 2);
    let mut out = vec![Solution::empty(); 3];
    assert!(LaneSolver::new().solve_into(&mdp, &[], &mut out).unwrap().is_empty());
    assert!(out.is_empty());
}

#[test]
fn a_reward_of_another_model_is_a_typed_error() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let (small, large) = (random_acyclic(&mut rng, 20, 2, 2, 2), random_acyclic(&mut rng, 30, 2, 2, 2));
    let rewards = [random_reward(&mut rng, &small), random_reward(&mut rng, &large)];
    let mut out = Vec::new();
    assert!(LaneSolver::new().solve_into(&small, &rewards, &mut out).is_err());
}
