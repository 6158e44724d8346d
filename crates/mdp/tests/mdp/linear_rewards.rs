//! The linear reward form (Phi w_j) against the dense form built from the same numbers, on
//! seeded random models of every criterion, plus a hand-computed case.

use evoi_mdp::{
    ActionId, Features, Mdp, MdpBuilder, MdpError, Reward, RewardSet, StateId, StochasticPolicy, occupancy,
    solve,
};
use evoi_testkit::{random_acyclic, random_cyclic_episodic, random_discounted, random_finite_horizon};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_mdp(rng: &mut ChaCha8Rng, kind: u64) -> Mdp {
    let states = rng.random_range(2..30);
    let actions = rng.random_range(1..4);
    let succ = rng.random_range(1..4);
    let horizon = rng.random_range(1..6);
    match kind % 4 {
        0 => random_acyclic(rng, states, actions, succ, 1),
        1 => random_discounted(rng, states, actions, succ, 0.9),
        2 => random_cyclic_episodic(rng, states, actions, succ),
        _ => random_finite_horizon(rng, states.min(10), actions, succ, horizon),
    }
}

/// Relative closeness in units of the larger magnitude (at least `scale`).
fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(scale)
}

proptest! {
    #![proptest_config(evoi_testkit::proptest_config(64))]

    #[test]
    fn linear_equals_dense(seed in any::<u64>()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mdp = random_mdp(&mut rng, seed);
        let per_layer = mdp.horizon().is_some() && rng.random_bool(0.5);
        let rows = match mdp.horizon() {
            Some(h) if per_layer => h.base_states * mdp.num_actions(),
            _ => mdp.num_pairs(),
        };
        let d = rng.random_range(1..6);
        let n = rng.random_range(1..8);
        let entries: Vec<(usize, usize, f64)> = (0..rng.random_range(0..3 * rows))
            .map(|_| (rng.random_range(0..rows), rng.random_range(0..d), rng.random_range(-2.0..2.0)))
            .collect();
        let weights: Vec<Vec<f64>> =
            (0..n).map(|_| (0..d).map(|_| rng.random_range(-3.0..3.0)).collect()).collect();
        // The dense rewards, summed entry by entry.
        let mut phi = vec![vec![0.0; d]; rows];
        for &(p, f, v) in &entries {
            phi[p][f] += v;
        }
        let dense_rewards: Vec<Reward> = weights
            .iter()
            .map(|w| {
                let per_row: Vec<f64> =
                    phi.iter().map(|row| row.iter().zip(w).map(|(a, b)| a * b).sum()).collect();
                Reward::new(&mdp, per_row).unwrap()
            })
            .collect();
        let dense = RewardSet::new(&mdp, &dense_rewards).unwrap();
        let features = Features::new(&mdp, d, per_layer, &entries).unwrap();
        let linear = RewardSet::linear(&mdp, features, &weights).unwrap();
        prop_assert_eq!(linear.len(), n);
        prop_assert_eq!(linear.num_pairs(), mdp.num_pairs());
        let scale = dense_rewards.iter().map(Reward::scale).fold(1.0, f64::max);
        for j in 0..n {
            let (a, b) = (linear.reward(j), dense.reward(j));
            prop_assert!(a.values().iter().zip(b.values()).all(|(x, y)| close(*x, *y, scale)));
        }
        // One reward times a weight, bit for bit the weighted sum with that one weight.
        let mut one = linear.reward(0);
        for set in [&linear, &dense] {
            for (j, w) in [(0, 1.0), (n - 1, -1.0), (n / 2, 0.5)] {
                let mut hot = vec![0.0; n];
                hot[j] = w;
                set.one_into(j, w, &mut one).unwrap();
                let bits = |r: &Reward| r.values().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                prop_assert_eq!(bits(&one), bits(&set.weighted_sum(&hot).unwrap()));
            }
            let past = matches!(set.one_into(n, 1.0, &mut one), Err(MdpError::RewardIndex { .. }));
            prop_assert!(past);
        }
        let c: Vec<f64> = (0..n).map(|_| if rng.random_bool(0.3) { 0.0 } else { rng.random_range(0.0..1.0) }).collect();
        let (a, b) = (linear.weighted_sum(&c).unwrap(), dense.weighted_sum(&c).unwrap());
        prop_assert!(a.values().iter().zip(b.values()).all(|(x, y)| close(*x, *y, scale)));
        // Values of a deterministic and a stochastic policy.
        let policy = solve(&mdp, &a).unwrap().policy;
        // The occupancy-free values of a deterministic policy, bit for bit.
        let x = occupancy(&mdp, &policy).unwrap();
        let mut visits = Vec::new();
        for set in [&linear, &dense] {
            let direct = evoi_mdp::policy_values(&mdp, &policy, set, &mut visits).unwrap();
            let through = set.values_sparse(&x).unwrap();
            prop_assert_eq!(direct.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), through.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
            // The d feature expectations give the same bits through W mu (linear only).
            match evoi_mdp::policy_expectations(&mdp, &policy, set, &mut visits).unwrap() {
                Some(mu) => {
                    prop_assert!(std::ptr::eq(set, &linear));
                    prop_assert_eq!(mu.len(), d);
                    let again = set.values_of_expectations(&mu).unwrap();
                    prop_assert_eq!(direct.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), again.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
                }
                None => prop_assert!(std::ptr::eq(set, &dense)),
            }
        }
        for x in [occupancy(&mdp, &policy).unwrap(), occupancy(&mdp, &StochasticPolicy::uniform(&mdp)).unwrap()] {
            let mass: f64 = x.values().iter().map(|v| v.abs()).sum::<f64>().max(1.0);
            let (va, vb) = (linear.values(&x).unwrap(), dense.values(&x).unwrap());
            let vs = linear.values_sparse(&x).unwrap();
            for j in 0..n {
                prop_assert!(close(va[j], vb[j], scale * mass), "{} vs {}", va[j], vb[j]);
                prop_assert_eq!(va[j], vs[j]);
            }
        }
    }
}

/// Two states and two actions: Phi has features "a" (pair (0,0): 1, pair (0,1): 2) and "b"
/// (pair (0,1): 1, given as two entries 0.25 + 0.75), w_0 = (1, 0) and w_1 = (-1, 3).
#[test]
fn hand_computed() {
    let (s0, end) = (StateId::new(0), StateId::new(1));
    let mut b = MdpBuilder::new(2, 2);
    b.transition(s0, ActionId::new(0), &[(end, 1.0)])
        .transition(s0, ActionId::new(1), &[(end, 1.0)])
        .terminal(end)
        .start(s0);
    let mdp = b.build().unwrap();
    let features =
        Features::new(&mdp, 2, false, &[(0, 0, 1.0), (1, 0, 2.0), (1, 1, 0.25), (1, 1, 0.75)]).unwrap();
    assert_eq!(features.num_entries(), 3);
    let set = RewardSet::linear(&mdp, features, &[vec![1.0, 0.0], vec![-1.0, 3.0]]).unwrap();
    assert_eq!(set.reward(0).values(), &[1.0, 2.0, 0.0, 0.0]);
    assert_eq!(set.reward(1).values(), &[-1.0, 1.0, 0.0, 0.0]);
    assert_eq!(set.weighted_sum(&[0.5, 0.5]).unwrap().values(), &[0.0, 1.5, 0.0, 0.0]);
    // The policy taking action 1 collects r(s0, 1): 2 and 1.
    let x = occupancy(&mdp, &solve(&mdp, &set.reward(0)).unwrap().policy).unwrap();
    assert_eq!(set.values(&x).unwrap(), vec![2.0, 1.0]);
}

#[test]
fn bad_linear_input_is_refused() {
    let mut b = MdpBuilder::new(2, 1);
    b.transition(StateId::new(0), ActionId::new(0), &[(StateId::new(1), 1.0)])
        .terminal(StateId::new(1))
        .start(StateId::new(0));
    let mdp = b.build().unwrap();
    assert!(matches!(Features::new(&mdp, 0, false, &[]), Err(MdpError::Length { .. })));
    assert!(matches!(Features::new(&mdp, 1, false, &[(2, 0, 1.0)]), Err(MdpError::Length { .. })));
    assert!(matches!(Features::new(&mdp, 1, false, &[(0, 1, 1.0)]), Err(MdpError::Length { .. })));
    assert!(matches!(Features::new(&mdp, 1, false, &[(0, 0, f64::NAN)]), Err(MdpError::NotFinite { .. })));
    let f = Features::new(&mdp, 2, false, &[(0, 0, 1.0)]).unwrap();
    assert!(matches!(RewardSet::linear(&mdp, f.clone(), &[]), Err(MdpError::Length { .. })));
    assert!(matches!(RewardSet::linear(&mdp, f.clone(), &[vec![1.0]]), Err(MdpError::Length { .. })));
    assert!(matches!(
        RewardSet::linear(&mdp, f, &[vec![1.0, f64::INFINITY]]),
        Err(MdpError::NotFinite { .. })
    ));
}

proptest! {
    #![proptest_config(evoi_testkit::proptest_config(64))]

    /// Features per state are collected as state rewards are: each feature's column of Phi is,
    /// to the last bit, `arrival_values` of the feature's values per state, terminal states
    /// (collected on arrival) included, on models of every criterion.
    #[test]
    fn state_features_are_state_rewards_column_by_column(seed in any::<u64>()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mdp = random_mdp(&mut rng, seed);
        let per_layer = mdp.horizon().is_some() && rng.random_bool(0.5);
        let states = match mdp.horizon() {
            Some(h) if per_layer => h.base_states,
            _ => mdp.num_states(),
        };
        let d = rng.random_range(1..4);
        // Sparse entries, some repeated (they add up), some on terminal states.
        let entries: Vec<(usize, usize, f64)> = (0..rng.random_range(1..3 * states))
            .map(|_| (rng.random_range(0..states), rng.random_range(0..d), rng.random_range(-2.0..2.0)))
            .collect();
        let phi = Features::from_states(&mdp, d, per_layer, &entries).unwrap();
        let a = mdp.num_actions();
        for f in 0..d {
            let mut column = vec![0.0; states];
            for &(s, g, v) in &entries {
                if g == f {
                    column[s] += v;
                }
            }
            let dense = evoi_mdp::arrival_values(&mdp, &column).unwrap();
            prop_assert_eq!(dense.len(), states * a);
            for (p, &want) in dense.iter().enumerate() {
                let got = phi.row(p).find(|&(g, _)| g == f).map_or(0.0, |(_, v)| v);
                prop_assert_eq!(got.to_bits() == want.to_bits() || (got == 0.0 && want == 0.0), true,
                    "pair {} feature {}: {} vs {}", p, f, got, want);
            }
        }
    }
}

/// W mu (`RewardSet::values_of_expectations`) against each candidate's plain sum, feature by
/// feature from -0.0, bit for bit: 1 to 13 candidates, with zero and negative-zero weights and
/// expectations (the signs of zeros show the order and the starting value).
#[test]
fn values_of_expectations_equal_plain_sums() {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let mut builder = MdpBuilder::new(2, 1);
    builder
        .transition(StateId::new(0), ActionId::new(0), &[(StateId::new(1), 1.0)])
        .terminal(StateId::new(1));
    let mdp = builder.start(StateId::new(0)).build().unwrap();
    let number = |rng: &mut ChaCha8Rng| match rng.random_range(0..4) {
        0 => 0.0,
        1 => -0.0,
        _ => rng.random_range(-3.0..3.0),
    };
    for n in 1..=13 {
        let d = rng.random_range(1..6);
        let weights: Vec<Vec<f64>> = (0..n).map(|_| (0..d).map(|_| number(&mut rng)).collect()).collect();
        let features = Features::new(&mdp, d, false, &[(0, 0, 1.0)]).unwrap();
        let set = RewardSet::linear(&mdp, features, &weights).unwrap();
        let mu: Vec<f64> = (0..d).map(|_| number(&mut rng)).collect();
        let got = set.values_of_expectations(&mu).unwrap();
        let plain: Vec<f64> =
            weights.iter().map(|w| w.iter().zip(&mu).fold(-0.0, |s, (w, m)| s + w * m)).collect();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&got), bits(&plain), "{n} candidates, {d} features");
    }
}

/// The weight -1 reward of a candidate equals the negation of its weight 1 reward bit for bit
/// (`Reward::negated_into`, which the candidates' minima use), in the linear and dense forms,
/// with zero entries and weights.
#[test]
fn a_negated_reward_equals_the_weight_minus_one_reward() {
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    for seed in 0..24_u64 {
        let mdp = random_mdp(&mut rng, seed);
        let d = rng.random_range(1..5);
        let rows = mdp.num_pairs();
        let entries: Vec<(usize, usize, f64)> = (0..rng.random_range(0..2 * rows))
            .map(|_| (rng.random_range(0..rows), rng.random_range(0..d), rng.random_range(-2.0..2.0)))
            .collect();
        let weights: Vec<Vec<f64>> = (0..3)
            .map(|_| {
                (0..d)
                    .map(|_| if rng.random_bool(0.3) { -0.0 } else { rng.random_range(-3.0..3.0) })
                    .collect()
            })
            .collect();
        let linear =
            RewardSet::linear(&mdp, Features::new(&mdp, d, false, &entries).unwrap(), &weights).unwrap();
        let dense_rewards: Vec<Reward> = (0..3)
            .map(|j| {
                let mut r = Reward::buffer();
                linear.one_into(j, 1.0, &mut r).unwrap();
                let mut values = r.values().to_vec();
                values.iter_mut().step_by(3).for_each(|v| *v = -0.0);
                Reward::new(&mdp, values).unwrap()
            })
            .collect();
        let dense = RewardSet::new(&mdp, &dense_rewards).unwrap();
        for set in [&linear, &dense] {
            for j in 0..3 {
                let (mut plus, mut minus, mut negated) =
                    (Reward::buffer(), Reward::buffer(), Reward::buffer());
                set.one_into(j, 1.0, &mut plus).unwrap();
                set.one_into(j, -1.0, &mut minus).unwrap();
                plus.negated_into(&mut negated);
                let bits = |r: &Reward| r.values().iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&negated), bits(&minus), "model {seed}, candidate {j}");
                assert_eq!(negated.scale().to_bits(), minus.scale().to_bits());
            }
        }
    }
}
