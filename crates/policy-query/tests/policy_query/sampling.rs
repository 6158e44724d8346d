//! The authors' Sampling (the best of N random partitions into k blocks) on hand-built
//! instances whose every partition's EUS is known, against brute force over the same drawn
//! partitions on seeded random models, and at several thread counts.
//!
//! The hand-built instance: one decision among n actions, candidate r paying 1 for action r only.
//! A block's mean-reward policy takes the action of its heaviest member, so a partition's EUS is
//! the sum over its blocks of their largest belief weight.

use evoi_mdp::{ActionId, MdpBuilder, Reward, StateId};
use evoi_policy_query::{SubsetTable, optimal, sampling, sampling_pool};
use evoi_query::{Belief, CandidateSet, QuerySize, RewardUncertainMdp, ValueMatrix, eus_noiseless};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::common;

fn one_decision(weights: &[f64]) -> RewardUncertainMdp {
    let n = weights.len();
    let (s0, end) = (StateId::new(0), StateId::new(1));
    let mut b = MdpBuilder::new(2, n);
    for a in 0..n {
        b.transition(s0, ActionId::new(a as u32), &[(end, 1.0)]);
    }
    b.terminal(end).start(s0);
    let mdp = b.build().unwrap();
    let rewards: Vec<Reward> = (0..n)
        .map(|r| {
            let mut v = vec![0.0; 2 * n];
            v[r] = 1.0;
            Reward::new(&mdp, v).unwrap()
        })
        .collect();
    RewardUncertainMdp::new(mdp, &rewards, Belief::from_weights(weights.to_vec()).unwrap()).unwrap()
}

/// The partitions `sampling` draws from `seed`, replayed: block of each candidate.
fn drawn_partitions(seed: u64, samples: usize, n: usize, k: usize) -> Vec<Vec<usize>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..samples).map(|_| (0..n).map(|_| rng.random_range(0..k)).collect()).collect()
}

fn blocks(partition: &[usize], k: usize) -> Vec<CandidateSet> {
    let n = partition.len();
    (0..k).map(|b| CandidateSet::from_fn(n, |r| partition[r] == b)).filter(|z| !z.is_empty()).collect()
}

#[test]
fn the_best_drawn_partition_is_asked_on_a_hand_built_instance() {
    let weights = [0.4, 0.25, 0.2, 0.15];
    let model = one_decision(&weights);
    let belief = model.prior();
    for k in 2..=4 {
        for samples in [1, 2, 3, 10] {
            for seed in 0..25 {
                let q = sampling(
                    &model,
                    belief,
                    QuerySize::new(k, 4).unwrap(),
                    samples,
                    &mut ChaCha8Rng::seed_from_u64(seed),
                )
                .unwrap();
                let by_hand = |p: &Vec<usize>| -> f64 {
                    blocks(p, k).iter().map(|z| z.members().map(|r| weights[r]).fold(0.0, f64::max)).sum()
                };
                let drawn = drawn_partitions(seed, samples, 4, k);
                let best = drawn.iter().map(by_hand).fold(f64::NEG_INFINITY, f64::max);
                assert!(
                    (q.eus - best).abs() <= 1e-12,
                    "k {k}, N {samples}, seed {seed}: {} vs {best}",
                    q.eus
                );
                // The first partition reaching the best is asked: its blocks, in block order.
                let first = drawn.iter().find(|p| (by_hand(p) - best).abs() <= 1e-12).unwrap();
                assert_eq!(q.subsets, blocks(first, k));
                assert_eq!(q.policies.len(), q.subsets.len());
            }
        }
    }
    // With many draws the best partition over all is found: each of the k heaviest candidates
    // in a block of its own, the rest with them.
    let k3 = QuerySize::new(3, 4).unwrap();
    let q = sampling(&model, belief, k3, 200, &mut ChaCha8Rng::seed_from_u64(7)).unwrap();
    assert!((q.eus - 0.85).abs() <= 1e-12, "{}", q.eus);
    let opt = optimal(&model, belief, k3).unwrap();
    assert!((opt.eus - 0.85).abs() <= 1e-12);
}

#[test]
fn blocks_with_one_policy_are_one_option() {
    // Candidates 0 and 1 both pay for action 0: a partition that separates them asks the same
    // policy twice, which is one option for their union.
    let (s0, end) = (StateId::new(0), StateId::new(1));
    let mut b = MdpBuilder::new(2, 2);
    b.transition(s0, ActionId::new(0), &[(end, 1.0)]).transition(s0, ActionId::new(1), &[(end, 1.0)]);
    b.terminal(end).start(s0);
    let mdp = b.build().unwrap();
    let r = |v: [f64; 2]| Reward::new(&mdp, vec![v[0], v[1], 0.0, 0.0]).unwrap();
    let model =
        RewardUncertainMdp::new(mdp.clone(), &[r([1.0, 0.0]), r([1.0, 0.0])], Belief::uniform(2).unwrap())
            .unwrap();
    // Every partition has the same EUS, so the first drawn is asked: take seeds whose first
    // partition separates the two candidates, so that the merge is what is tested.
    let separating: Vec<u64> = (0..40).filter(|&seed| drawn_partitions(seed, 1, 2, 2)[0] == [0, 1]).collect();
    assert!(separating.len() >= 5, "{separating:?}");
    for seed in separating {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let q = sampling(&model, model.prior(), QuerySize::new(2, 2).unwrap(), 20, &mut rng).unwrap();
        assert_eq!(q.policies.len(), 1);
        assert_eq!(q.subsets, vec![CandidateSet::full(2)]);
    }
}

proptest! {
    #![proptest_config(evoi_testkit::proptest_config(48))]

    #[test]
    fn partition_sampling_equals_brute_force_over_its_draws(seed in any::<u64>()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = rng.random_range(1..=7);
        let states = rng.random_range(3..14);
        let model = common::random_model(&mut rng, n, states, -1.0, true);
        let k = rng.random_range(1..=n.min(4));
        let samples = rng.random_range(1..=12);
        let draw_seed = rng.random::<u64>();
        let belief = model.prior();
        let q = sampling(&model, belief, QuerySize::new(k, n).unwrap(), samples, &mut ChaCha8Rng::seed_from_u64(draw_seed)).unwrap();
        // The exact route: every drawn partition scored from the subset table.
        let table = SubsetTable::build(&model, belief).unwrap();
        let scores: Vec<f64> = drawn_partitions(draw_seed, samples, n, k)
            .iter()
            .map(|p| {
                let cols: Vec<Vec<f64>> = blocks(p, k).iter().map(|z| table.values(z).unwrap().to_vec()).collect();
                eus_noiseless(belief, &ValueMatrix::from_columns(n, &cols).unwrap()).unwrap()
            })
            .collect();
        let best = scores.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let scale = best.abs().max(1e-300);
        prop_assert!((q.eus - best).abs() <= 1e-9 * scale, "sampling {} vs brute force {}", q.eus, best);
        // Its subsets are disjoint blocks that cover every candidate.
        let mut covered = CandidateSet::empty(n);
        for z in &q.subsets {
            prop_assert!(z.members().all(|r| !covered.contains(r)));
            z.members().for_each(|r| covered.insert(r));
        }
        prop_assert_eq!(covered, CandidateSet::full(n));
        let opt = optimal(&model, belief, QuerySize::new(k, n).unwrap()).unwrap();
        prop_assert!(q.eus <= opt.eus + 1e-9 * opt.eus.abs().max(1e-300));
        let pool = sampling_pool(&model, belief, QuerySize::new(k, n).unwrap(), samples, &mut ChaCha8Rng::seed_from_u64(draw_seed)).unwrap();
        prop_assert!(pool.eus <= opt.eus + 1e-9 * opt.eus.abs().max(1e-300));
    }
}

#[test]
fn the_draws_and_the_query_do_not_depend_on_the_thread_count() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let model = common::random_model(&mut rng, 9, 30, -1.0, false);
    let k = QuerySize::new(3, 9).unwrap();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| sampling(&model, model.prior(), k, 50, &mut ChaCha8Rng::seed_from_u64(5)).unwrap())
    };
    let one = run(1);
    for threads in [2, 4] {
        let other = run(threads);
        assert_eq!(one.policies, other.policies);
        assert_eq!(one.subsets, other.subsets);
        assert_eq!(one.eus.to_bits(), other.eus.to_bits());
        assert_eq!(one.epu.to_bits(), other.epu.to_bits());
    }
}
