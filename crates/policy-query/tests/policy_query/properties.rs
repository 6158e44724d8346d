//! Cross-checks on seeded random instances: the MILP against subset enumeration, the partition
//! DP against brute force, the greedy bound, the set-partition dual bound, and the order
//! optimal >= greedy-qi >= greedy.

use evoi_policy_query::{
    GreedyBackend, GreedyOptions, SubsetTable, best_partition, greedy, greedy_bound, optimal,
    query_iteration, sampling, table_dual_bound,
};
use evoi_query::{QuerySize, RewardUncertainMdp, ValueMatrix, eus_noiseless};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::common;

fn random_model(rng: &mut ChaCha8Rng, n: usize, states: usize) -> RewardUncertainMdp {
    common::random_model(rng, n, states, -1.0, false)
}

fn random_model_in(rng: &mut ChaCha8Rng, n: usize, states: usize, low: f64) -> RewardUncertainMdp {
    common::random_model(rng, n, states, low, false)
}

proptest! {
    #![proptest_config(evoi_testkit::proptest_config(24))]

    #[test]
    fn milp_backend_equals_enumeration(seed in any::<u64>()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = rng.random_range(2..=10);
        let states = rng.random_range(4..16);
        let model = random_model(&mut rng, n, states);
        let k = QuerySize::new(rng.random_range(2..=4usize).min(n), n).unwrap();
        let enumeration = greedy(&model, model.prior(), k, &GreedyOptions { backend: GreedyBackend::Enumeration, ..Default::default() }).unwrap();
        let milp = greedy(&model, model.prior(), k, &GreedyOptions { backend: GreedyBackend::Milp, ..Default::default() }).unwrap();
        for (a, b) in enumeration.steps.iter().zip(&milp.steps) {
            prop_assert!((a.gain - b.gain).abs() <= 1e-6 * a.gain.abs().max(1.0), "step gains {} vs {}", a.gain, b.gain);
        }
        prop_assert!((enumeration.query.eus - milp.query.eus).abs() <= 1e-6 * milp.query.eus.abs().max(1.0));
    }
}

proptest! {
    #![proptest_config(evoi_testkit::proptest_config(64))]

    #[test]
    fn partition_dp_equals_brute_force(seed in any::<u64>()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = rng.random_range(1..=5);
        let states = rng.random_range(3..12);
        let model = random_model(&mut rng, n, states);
        let k = rng.random_range(1..=3usize).min(n);
        let table = SubsetTable::build(&model, model.prior()).unwrap();
        let pool: Vec<Vec<f64>> = table.sets().map(|z| table.values(&z).unwrap().to_vec()).collect();
        // Every k-multiset of subset-optimal policies.
        let mut best = f64::NEG_INFINITY;
        let mut idx = vec![0usize; k];
        loop {
            let cols: Vec<Vec<f64>> = idx.iter().map(|&i| pool[i].clone()).collect();
            best = best.max(eus_noiseless(model.prior(), &ValueMatrix::from_columns(n, &cols).unwrap()).unwrap());
            let Some(i) = (0..k).rev().find(|&i| idx[i] + 1 < pool.len()) else { break };
            idx[i] += 1;
            for j in i + 1..k { idx[j] = idx[i]; }
        }
        let opt = optimal(&model, model.prior(), QuerySize::new(k, n).unwrap()).unwrap();
        prop_assert!((opt.eus - best).abs() < 1e-9 * best.abs().max(1.0), "DP {} vs brute force {}", opt.eus, best);
        prop_assert!((opt.query.eus - opt.eus).abs() < 1e-9 * best.abs().max(1.0));
        prop_assert!((opt.query.epu - opt.query.eus).abs() < 1e-9 * best.abs().max(1.0), "EPU = EUS at the optimum");
    }

    #[test]
    fn the_table_dual_bound_lies_between_the_optimum_and_the_submodular_bound(seed in any::<u64>()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = rng.random_range(2..=8);
        let states = rng.random_range(4..16);
        let model = random_model(&mut rng, n, states);
        let k = QuerySize::new(rng.random_range(2..=4usize).min(n), n).unwrap();
        let table = SubsetTable::build(&model, model.prior()).unwrap();
        let optimum = best_partition(&table, k.get()).0;
        let g = greedy(&model, model.prior(), k, &GreedyOptions { backend: GreedyBackend::Enumeration, ..Default::default() }).unwrap();
        let columns: Vec<Vec<f64>> = g.query.policies.iter().map(|p| model.values(p).unwrap()).collect();
        // The submodular bound at the greedy query, from its exact step gain U (brute force
        // over the table's sets, each pi_Z's gain over the query's best values).
        let w = table.weights();
        let best: Vec<f64> = (0..n).map(|r| columns.iter().map(|c| c[r]).fold(f64::NEG_INFINITY, f64::max)).collect();
        let gain = |v: &[f64]| -> f64 { (0..n).map(|r| w[r] * (v[r] - best[r]).max(0.0)).sum() };
        let step = table.sets().map(|z| gain(table.values(&z).unwrap())).fold(0.0, f64::max);
        let submodular = g.query.eus + k.get() as f64 * step;
        let dual = table_dual_bound(&table, k, &columns).unwrap();
        let tol = 1e-9 * optimum.abs().max(submodular.abs()).max(1.0);
        prop_assert!(dual >= optimum - tol, "dual {} below the optimum {}", dual, optimum);
        prop_assert!(dual <= submodular + tol, "dual {} above the submodular bound {}", dual, submodular);
        // From no query at all the bound still holds.
        prop_assert!(table_dual_bound(&table, k, &[]).unwrap() >= optimum - tol);
    }

    #[test]
    fn optimal_dominates_and_greedy_keeps_its_bound(seed in any::<u64>()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = rng.random_range(2..=8);
        // The greedy bound holds for non-negative utilities: rewards in [0, 1).
        let states = rng.random_range(4..20);
        let model = random_model_in(&mut rng, n, states, 0.0);
        let k = QuerySize::new(rng.random_range(2..=n.min(5)), n).unwrap();
        let opt = optimal(&model, model.prior(), k).unwrap();
        let g = greedy(&model, model.prior(), k, &GreedyOptions::default()).unwrap();
        let qi = query_iteration(&model, model.prior(), &g.query).unwrap();
        let s = sampling(&model, model.prior(), k, 10, &mut rng).unwrap();
        let tol = 1e-9 * opt.eus.abs().max(1.0);
        prop_assert!(g.query.eus >= greedy_bound(k.get()) * opt.eus - tol, "greedy {} < eta * optimal {}", g.query.eus, opt.eus);
        prop_assert!(qi.eus >= g.query.eus - tol, "query iteration lowered EUS");
        prop_assert!((qi.epu - qi.eus).abs() <= tol || qi.epu > qi.eus, "EPU >= EUS");
        for (name, other) in [("greedy", &g.query), ("greedy-qi", &qi), ("sampling", &s)] {
            prop_assert!(opt.eus >= other.eus - tol, "{} EUS above the optimum", name);
            prop_assert!(opt.query.evoi >= other.evoi - tol, "{} EVOI above the optimum", name);
        }
    }
}

#[test]
fn greedy_to_optimal_ratio_over_many_instances() {
    // Reports the mean observed ratio greedy EUS / optimal EUS (non-negative rewards, so that
    // the ratio is meaningful) and checks the bound on each instance.
    let mut ratios = Vec::new();
    for seed in 0..60u64 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = rng.random_range(3..=8);
        let model = random_model_in(&mut rng, n, 12, 0.0);
        let k = QuerySize::new(2 + (seed as usize % 3).min(n - 2), n).unwrap();
        let opt = optimal(&model, model.prior(), k).unwrap();
        let g = greedy(&model, model.prior(), k, &GreedyOptions::default()).unwrap();
        assert!(g.query.eus >= greedy_bound(k.get()) * opt.eus - 1e-9);
        ratios.push(g.query.eus / opt.eus);
    }
    let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
    let worst = ratios.iter().copied().fold(f64::INFINITY, f64::min);
    println!("greedy / optimal EUS over {} instances: mean {mean:.6}, worst {worst:.6}", ratios.len());
    assert!(mean <= 1.0 + 1e-12 && worst >= greedy_bound(4));
}

#[test]
fn thread_count_does_not_change_the_table_or_the_optimum() {
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let model = random_model(&mut rng, 9, 20);
    let k = QuerySize::new(4, 9).unwrap();
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let t = SubsetTable::build(&model, model.prior()).unwrap();
            let o = optimal(&model, model.prior(), k).unwrap();
            (
                t.sets().flat_map(|z| t.values(&z).unwrap().to_vec()).collect::<Vec<f64>>(),
                o.query.subsets,
                o.eus,
            )
        })
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one.0, two.0);
    assert_eq!(one.1, two.1);
    assert_eq!(one.2.to_bits(), two.2.to_bits());
}
