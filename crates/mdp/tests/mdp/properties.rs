//! Cross-checks on seeded random models of every criterion: the LP against dynamic
//! programming, evaluation against the solver, flow constraints, and trajectory distributions
//! against sampling.

use evoi_lp::{SolveStatus, SolverOptions};
use evoi_mdp::{
    Mdp, Occupancy, Reward, RewardSet, StateId, StochasticPolicy, evaluate, occupancy, sample_trajectory,
    solve, solve_lp, state_values, trajectory_distribution,
};
use evoi_testkit::{
    random_acyclic, random_cyclic_episodic, random_discounted, random_finite_horizon, random_reward,
};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A random model of one of the four kinds, chosen by the seed.
fn random_model(seed: u64) -> (Mdp, Reward) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let states = rng.random_range(2..40);
    let actions = rng.random_range(1..5);
    let succ = rng.random_range(1..4);
    let (terminals, gamma, horizon) =
        (rng.random_range(1..3), rng.random_range(0.5..0.99), rng.random_range(1..8));
    let mdp = match seed % 4 {
        0 => random_acyclic(&mut rng, states, actions, succ, terminals),
        1 => random_discounted(&mut rng, states, actions, succ, gamma),
        2 => random_cyclic_episodic(&mut rng, states, actions, succ),
        _ => random_finite_horizon(&mut rng, states.min(12), actions, succ, horizon),
    };
    let reward = random_reward(&mut rng, &mdp);
    (mdp, reward)
}

fn rel_close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1.0)
}

/// Checks `sum_a x(s', a) = mu_0(s') + gamma sum_{s,a} x(s, a) T(s, a, s')` at every
/// non-terminal state.
fn flow_violation(mdp: &Mdp, x: &Occupancy) -> f64 {
    let mut inflow = vec![0.0; mdp.num_states()];
    for (s, p) in mdp.start_distribution() {
        inflow[s.index()] += p;
    }
    for s in mdp.states().filter(|&s| !mdp.is_terminal(s)) {
        for a in mdp.actions() {
            let (succ, probs) = mdp.successors(s, a);
            for (&n, &p) in succ.iter().zip(probs) {
                inflow[n as usize] += mdp.gamma() * x.values()[mdp.pair(s, a)] * p;
            }
        }
    }
    let visits = x.state_visits(mdp);
    mdp.states()
        .filter(|&s| !mdp.is_terminal(s))
        .map(|s| (visits[s.index()] - inflow[s.index()]).abs())
        .fold(0.0, f64::max)
}

proptest! {
    #![proptest_config(evoi_testkit::proptest_config(96))]

    #[test]
    fn lp_optimum_equals_dp_optimum(seed in any::<u64>()) {
        let (mdp, reward) = random_model(seed);
        let dp = solve(&mdp, &reward).unwrap();
        let lp = solve_lp(&mdp, &reward, &SolverOptions::default()).unwrap();
        prop_assert_eq!(&lp.status, &SolveStatus::Optimal);
        let (lp_value, dp_value) = (lp.objective.unwrap(), dp.start_value(&mdp));
        prop_assert!(rel_close(lp_value, dp_value, 1e-6), "LP {} vs DP {}", lp_value, dp_value);
        // The policy read from the LP is optimal too.
        let read = evaluate(&mdp, lp.policy.as_ref().unwrap(), &reward).unwrap();
        prop_assert!(rel_close(read, dp_value, 1e-6), "LP policy {} vs DP {}", read, dp_value);
        prop_assert!(flow_violation(&mdp, lp.occupancy.as_ref().unwrap()) < 1e-6);
    }

    #[test]
    fn evaluating_the_dp_policy_gives_the_dp_value(seed in any::<u64>()) {
        let (mdp, reward) = random_model(seed);
        let dp = solve(&mdp, &reward).unwrap();
        let values = state_values(&mdp, &dp.policy, &reward).unwrap();
        for (v, w) in values.iter().zip(&dp.values) {
            prop_assert!(rel_close(*v, *w, 1e-9), "{} vs {}", v, w);
        }
        let x = occupancy(&mdp, &dp.policy).unwrap();
        prop_assert!(rel_close(x.value(&reward).unwrap(), dp.start_value(&mdp), 1e-9));
        // No stochastic policy beats the optimum.
        let uniform = StochasticPolicy::uniform(&mdp);
        prop_assert!(evaluate(&mdp, &uniform, &reward).unwrap() <= dp.start_value(&mdp) + 1e-9);
    }

    #[test]
    fn occupancy_measures_satisfy_the_flow_constraints(seed in any::<u64>()) {
        let (mdp, reward) = random_model(seed);
        let dp = solve(&mdp, &reward).unwrap();
        prop_assert!(flow_violation(&mdp, &occupancy(&mdp, &dp.policy).unwrap()) < 1e-9);
        let uniform = StochasticPolicy::uniform(&mdp);
        let x = occupancy(&mdp, &uniform).unwrap();
        prop_assert!(flow_violation(&mdp, &x) < 1e-9);
        prop_assert!(x.values().iter().all(|&v| v >= 0.0));
        // Values under a reward set equal one evaluation per reward.
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0xabc);
        let rewards: Vec<Reward> = (0..3).map(|_| random_reward(&mut rng, &mdp)).collect();
        let set = RewardSet::new(&mdp, &rewards).unwrap();
        let values = set.values(&x).unwrap();
        for (r, v) in rewards.iter().zip(values) {
            prop_assert!(rel_close(v, evaluate(&mdp, &uniform, r).unwrap(), 1e-9));
        }
    }

    #[test]
    fn trajectory_distribution_sums_to_one_and_matches_sampling(seed in any::<u64>()) {
        let (mdp, reward) = random_model(seed);
        let policy = solve(&mdp, &reward).unwrap().policy;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let start = StateId::new(rng.random_range(0..mdp.num_states() as u32));
        let len = rng.random_range(1..5);
        let dist = trajectory_distribution(&mdp, &policy, start, len, 100_000).unwrap();
        let total: f64 = dist.iter().map(|(_, p)| p).sum();
        prop_assert!((total - 1.0).abs() < 1e-9, "total {}", total);
        let samples = 4000;
        let mut counts = std::collections::HashMap::new();
        for _ in 0..samples {
            let t = sample_trajectory(&mdp, &policy, start, len, &mut rng).unwrap();
            *counts.entry(t).or_insert(0usize) += 1;
        }
        for (t, p) in &dist {
            let freq = counts.remove(t).unwrap_or(0) as f64 / samples as f64;
            // Five standard deviations of a binomial frequency, plus a little slack.
            let sd = (p * (1.0 - p) / samples as f64).sqrt();
            prop_assert!((freq - p).abs() <= 5.0 * sd + 2e-3, "p {} freq {}", p, freq);
        }
        prop_assert!(counts.is_empty(), "sampled a trajectory outside the distribution");
    }
}
