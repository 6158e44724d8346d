//! Backward induction against a plain reference written here, bit for bit: on models large
//! enough for the solver to prefetch successor values (a hint that cannot change results; these
//! cases show that path gives the reference's bits without going out of bounds), in index order
//! and in a stored topological order, with ties, with an underflow to -0.0, and with more actions
//! than fit the solver's stack buffer.

use evoi_mdp::{ActionId, Mdp, MdpBuilder, Reward, StateId, TIE_TOLERANCE, solve, state_values};
use evoi_testkit::{random_acyclic, random_acyclic_local, random_reward};
use rand::seq::SliceRandom;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Backward induction in the most direct form: states in reverse `order`, Q-values summed in
/// stored row order, the lowest action within the documented tolerance of the best.
fn reference(mdp: &Mdp, reward: &Reward, order: &[usize]) -> (Vec<f64>, Vec<ActionId>) {
    let (n, a_count) = (mdp.num_states(), mdp.num_actions());
    let mut values = vec![0.0; n];
    let mut actions = vec![ActionId::new(0); n];
    for &s in order.iter().rev() {
        let state = StateId::new(s as u32);
        if mdp.is_terminal(state) {
            continue;
        }
        let q: Vec<f64> = (0..a_count)
            .map(|a| {
                let action = ActionId::new(a as u32);
                let (succ, probs) = mdp.successors(state, action);
                let mut expected = 0.0;
                for (&next, &p) in succ.iter().zip(probs) {
                    expected += p * values[next as usize];
                }
                reward.values()[mdp.pair(state, action)] + mdp.gamma() * expected
            })
            .collect();
        let max = q.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let best = q.iter().position(|&v| v >= max - TIE_TOLERANCE * max.abs().max(reward.scale())).unwrap();
        actions[s] = ActionId::new(best as u32);
        values[s] = q[best];
    }
    (values, actions)
}

/// The same model with state `s` renamed `rename[s]`, so that index order is not topological.
pub(crate) fn relabelled(mdp: &Mdp, reward: &Reward, rename: &[usize]) -> (Mdp, Reward) {
    let (n, a_count) = (mdp.num_states(), mdp.num_actions());
    let id = |s: usize| StateId::new(rename[s] as u32);
    let mut builder = MdpBuilder::new(n, a_count);
    let mut values = vec![0.0; n * a_count];
    for s in 0..n {
        let state = StateId::new(s as u32);
        if mdp.is_terminal(state) {
            builder.terminal(id(s));
            continue;
        }
        for a in 0..a_count {
            let action = ActionId::new(a as u32);
            let (succ, probs) = mdp.successors(state, action);
            let row: Vec<(StateId, f64)> =
                succ.iter().zip(probs).map(|(&t, &p)| (id(t as usize), p)).collect();
            builder.transition(id(s), action, &row);
            values[rename[s] * a_count + a] = reward.values()[mdp.pair(state, action)];
        }
    }
    let start: Vec<(StateId, f64)> = mdp.start_distribution().map(|(s, p)| (id(s.index()), p)).collect();
    builder.start_distribution(&start);
    let relabelled = builder.build().expect("a relabelled valid model is valid");
    let reward = Reward::new(&relabelled, values).expect("finite reward");
    (relabelled, reward)
}

/// Solves and compares with the reference bit for bit; returns the values.
fn check_against_reference(mdp: &Mdp, reward: &Reward) -> Vec<f64> {
    let order: Vec<usize> = mdp.topological_order().expect("acyclic").iter().map(|&s| s as usize).collect();
    let solution = solve(mdp, reward).unwrap();
    let (values, actions) = reference(mdp, reward, &order);
    assert_eq!(solution.policy.actions(), &actions[..]);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&solution.values), bits(&values));
    // Policy evaluation, a separate code path, agrees.
    let evaluated = state_values(mdp, &solution.policy, reward).unwrap();
    for (e, v) in evaluated.iter().zip(&values) {
        assert!((e - v).abs() <= 1e-9 * v.abs().max(1.0), "evaluated {e}, solved {v}");
    }
    solution.values
}

#[test]
fn large_index_ordered_models_match_the_reference() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    // 40,000 and 35,000 states: above the 2^15 states from which the solver prefetches.
    let uniform = random_acyclic(&mut rng, 40_000, 3, 3, 5);
    let reward = random_reward(&mut rng, &uniform);
    assert!(uniform.index_order_is_topological());
    check_against_reference(&uniform, &reward);
    let local = random_acyclic_local(&mut rng, 40_000, 3, 3, 64);
    check_against_reference(&local, &random_reward(&mut rng, &local));
}

#[test]
fn relabelled_model_uses_the_stored_order_and_gives_the_same_values() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mdp = random_acyclic(&mut rng, 35_000, 2, 3, 3);
    let reward = random_reward(&mut rng, &mdp);
    let values = check_against_reference(&mdp, &reward);
    let mut rename: Vec<usize> = (0..mdp.num_states()).collect();
    rename.shuffle(&mut rng);
    let (shuffled, shuffled_reward) = relabelled(&mdp, &reward, &rename);
    assert!(!shuffled.index_order_is_topological());
    let shuffled_values = check_against_reference(&shuffled, &shuffled_reward);
    // Rows may be stored in another successor order, so sums may differ in the last bits.
    for (s, &v) in values.iter().enumerate() {
        let w = shuffled_values[rename[s]];
        assert!((v - w).abs() <= 1e-12 * v.abs().max(1.0), "state {s}: {v} vs {w}");
    }
}

#[test]
fn many_actions_match_the_reference() {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    for actions in [1, 8, 9, 17] {
        let states = rng.random_range(50..200);
        let mdp = random_acyclic(&mut rng, states, actions, 4, 2);
        check_against_reference(&mdp, &random_reward(&mut rng, &mdp));
    }
}

#[test]
fn ties_at_scale_go_to_the_lowest_action() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    // Deterministic moves and rewards in {-1, -0.5, 0, 0.5, 1}: values are exact sums of halves,
    // so many Q-values tie exactly.
    let mdp = random_acyclic(&mut rng, 40_000, 4, 1, 4);
    let values = (0..mdp.num_pairs()).map(|_| f64::from(rng.random_range(-2i32..=2)) / 2.0).collect();
    let reward = Reward::new(&mdp, values).unwrap();
    let solution = solve(&mdp, &reward).unwrap();
    check_against_reference(&mdp, &reward);
    // The check above is only as strong as the ties it meets: count the states with one.
    let tied = (0..mdp.num_states())
        .filter(|&s| {
            let state = StateId::new(s as u32);
            let q = |a: usize| {
                let action = ActionId::new(a as u32);
                let (succ, probs) = mdp.successors(state, action);
                let expected: f64 =
                    succ.iter().zip(probs).map(|(&t, &p)| p * solution.values[t as usize]).sum();
                reward.values()[mdp.pair(state, action)] + expected
            };
            !mdp.is_terminal(state) && (1..4).any(|a| (q(a) - q(0)).abs() < 1e-12)
        })
        .count();
    assert!(tied > 1_000, "only {tied} states with a tie");
}

#[test]
fn a_negative_zero_product_sums_to_positive_zero_as_the_loop_does() {
    // State 0 moves to 1, 2, 3 with probability 1/3 each; they reach the terminal state 4 with
    // the smallest negative reward, so each product (1/3) * V underflows to -0.0. Summed from
    // +0.0, as the loop does, the expectation is +0.0; summed from the first product it is -0.0.
    let s = |i: u32| StateId::new(i);
    let mut builder = MdpBuilder::new(5, 1);
    let third = 1.0 / 3.0;
    builder.transition(s(0), ActionId::new(0), &[(s(1), third), (s(2), third), (s(3), 1.0 - 2.0 * third)]);
    for i in 1..4 {
        builder.transition(s(i), ActionId::new(0), &[(s(4), 1.0)]);
    }
    let mdp = builder.terminal(s(4)).start(s(0)).build().unwrap();
    let tiny = -f64::from_bits(1);
    let reward = Reward::new(&mdp, vec![-0.0, tiny, tiny, tiny, 0.0]).unwrap();
    let values = check_against_reference(&mdp, &reward);
    assert_eq!(values[1].to_bits(), tiny.to_bits());
    assert_eq!(values[0].to_bits(), 0.0f64.to_bits(), "V(0) = {:e}", values[0]);
}
