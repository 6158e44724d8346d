//! The query math on seeded random reward-uncertain MDPs: closed form against definition, EPU
//! against EUS, Bayes consistency, EPU = EUS at the EUS optimum, and the Boltzmann limit.

use evoi_mdp::{Policy, Reward};
use evoi_query::{
    Belief, OperatorModel, ResponseModel, RewardUncertainMdp, epu, eus, eus_noiseless, posteriors,
    score_policy_query,
};
use proptest::prelude::*;
use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A random acyclic model with `n` candidates and a random (not uniform) prior.
fn random_model(rng: &mut ChaCha8Rng, n: usize) -> RewardUncertainMdp {
    let states = rng.random_range(3..25);
    let actions = rng.random_range(2..4);
    let mdp = evoi_testkit::random_acyclic(rng, states, actions, 2, 1);
    let rewards: Vec<Reward> = (0..n).map(|_| evoi_testkit::random_reward(rng, &mdp)).collect();
    let weights = (0..n).map(|_| rng.random_range(0.0..1.0)).collect();
    RewardUncertainMdp::new(mdp, &rewards, Belief::from_weights(weights).unwrap()).unwrap()
}

/// The policy optimal for the mean of a random non-empty subset of candidates.
fn subset_policy<R: Rng>(rng: &mut R, model: &RewardUncertainMdp) -> Policy {
    let n = model.num_candidates();
    let mask = rng.random_range(1..(1u32 << n));
    subset_optimal(model, mask)
}

fn subset_optimal(model: &RewardUncertainMdp, mask: u32) -> Policy {
    let weights: Vec<f64> = (0..model.num_candidates())
        .map(|r| if mask >> r & 1 == 1 { model.prior().probabilities()[r] } else { 0.0 })
        .collect();
    let belief = Belief::from_weights(weights).unwrap_or_else(|_| model.prior().clone());
    model.optimal_for(&belief).unwrap().policy
}

fn random_query(rng: &mut ChaCha8Rng, model: &RewardUncertainMdp, k: usize) -> Vec<Policy> {
    (0..k).map(|_| subset_policy(rng, model)).collect()
}

proptest! {
    #![proptest_config(evoi_testkit::proptest_config(128))]

    #[test]
    fn closed_form_eus_equals_the_definition(seed in any::<u64>()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = rng.random_range(1..7);
        let model = random_model(&mut rng, n);
        let k = rng.random_range(1..5);
        let q = random_query(&mut rng, &model, k);
        let values = model.value_matrix(&q).unwrap();
        let responses = OperatorModel::noiseless().responses(&values);
        let by_definition = eus(model.prior(), &responses, &values).unwrap();
        let closed = eus_noiseless(model.prior(), &values).unwrap();
        prop_assert!((by_definition - closed).abs() < 1e-9, "{} vs {}", by_definition, closed);
    }

    #[test]
    fn epu_is_at_least_eus_and_evoi_is_non_negative(seed in any::<u64>(), beta in prop_oneof![Just(f64::INFINITY), 0.0..20.0]) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = rng.random_range(1..7);
        let model = random_model(&mut rng, n);
        let k = rng.random_range(1..5);
        let q = random_query(&mut rng, &model, k);
        let operator = if beta.is_infinite() { OperatorModel::noiseless() } else { OperatorModel::boltzmann(beta).unwrap() };
        let score = score_policy_query(&model, model.prior(), &q, operator).unwrap();
        prop_assert!(score.epu >= score.eus - 1e-9, "EPU {} < EUS {}", score.epu, score.eus);
        prop_assert!(score.evoi >= -1e-9, "EVOI {}", score.evoi);
    }

    #[test]
    fn posteriors_average_back_to_the_prior(seed in any::<u64>()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = rng.random_range(1..8);
        let m = rng.random_range(1..6);
        let prior = Belief::from_weights((0..n).map(|_| rng.random_range(0.0..1.0)).collect()).unwrap();
        // Arbitrary likelihoods, with some exact zeros.
        let mut likelihood = Vec::new();
        for _ in 0..n {
            let row: Vec<f64> = (0..m).map(|_| if rng.random_bool(0.3) { 0.0 } else { rng.random_range(0.0..1.0) }).collect();
            let total: f64 = row.iter().sum();
            if total == 0.0 {
                likelihood.extend((0..m).map(|j| if j == 0 { 1.0 } else { 0.0 }));
            } else {
                likelihood.extend(row.iter().map(|x| x / total));
            }
        }
        let model = ResponseModel::from_likelihoods(n, m, likelihood).unwrap();
        let mut mixed = vec![0.0; n];
        let mut total = 0.0;
        for (p, post) in posteriors(&prior, &model).unwrap() {
            total += p;
            match post {
                Some(post) => for (x, q) in mixed.iter_mut().zip(post.probabilities()) { *x += p * q },
                None => prop_assert_eq!(p, 0.0),
            }
        }
        prop_assert!((total - 1.0).abs() < 1e-12);
        for (x, psi) in mixed.iter().zip(prior.probabilities()) {
            prop_assert!((x - psi).abs() < 1e-12, "{} vs {}", x, psi);
        }
    }

    #[test]
    fn the_eus_optimal_query_has_epu_equal_to_eus(seed in any::<u64>()) {
        // Brute force over pairs of subset-optimal policies (Theorem 2: they contain an optimum).
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = rng.random_range(2..5);
        let model = random_model(&mut rng, n);
        let pool: Vec<Policy> = (1..(1u32 << n)).map(|mask| subset_optimal(&model, mask)).collect();
        let mut best: Option<(f64, Vec<Policy>)> = None;
        for i in 0..pool.len() {
            for j in i..pool.len() {
                let q = vec![pool[i].clone(), pool[j].clone()];
                let e = eus_noiseless(model.prior(), &model.value_matrix(&q).unwrap()).unwrap();
                if best.as_ref().is_none_or(|(b, _)| e > *b + 1e-12) {
                    best = Some((e, q));
                }
            }
        }
        let (best_eus, q) = best.unwrap();
        let responses = OperatorModel::noiseless().responses(&model.value_matrix(&q).unwrap());
        let best_epu = epu(&model, model.prior(), &responses).unwrap();
        prop_assert!((best_epu - best_eus).abs() < 1e-9 * best_eus.abs().max(1.0), "EPU {} vs EUS {}", best_epu, best_eus);
    }

    #[test]
    fn boltzmann_tends_to_the_noiseless_model(seed in any::<u64>()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = rng.random_range(1..6);
        let model = random_model(&mut rng, n);
        let q = random_query(&mut rng, &model, 3);
        let values = model.value_matrix(&q).unwrap();
        // Only candidates whose best option is clear of the second by delta.
        let mut delta = f64::INFINITY;
        for r in 0..n {
            let mut row = values.row(r).to_vec();
            row.sort_by(|a, b| b.total_cmp(a));
            delta = delta.min(row[0] - row[1]);
        }
        prop_assume!(delta > 1e-3);
        let noiseless = OperatorModel::noiseless().responses(&values);
        let mut last_gap = f64::INFINITY;
        for beta in [1.0, 10.0, 100.0, 1e4, 1e6] {
            let noisy = OperatorModel::boltzmann(beta).unwrap().responses(&values);
            let gap = (0..n).flat_map(|r| (0..3).map(move |j| (r, j)))
                .map(|(r, j)| (noisy.likelihood(r, j) - noiseless.likelihood(r, j)).abs())
                .fold(0.0, f64::max);
            // The error bound (k - 1) exp(-beta delta), and monotone decrease.
            prop_assert!(gap <= 2.0 * (-beta * delta).exp() + 1e-15, "beta {} gap {}", beta, gap);
            prop_assert!(gap <= last_gap + 1e-15);
            last_gap = gap;
        }
        let noisy = OperatorModel::boltzmann(1e6 / delta).unwrap().responses(&values);
        let (a, b) = (epu(&model, model.prior(), &noisy).unwrap(), epu(&model, model.prior(), &noiseless).unwrap());
        prop_assert!((a - b).abs() < 1e-9 * b.abs().max(1.0));
    }
}
