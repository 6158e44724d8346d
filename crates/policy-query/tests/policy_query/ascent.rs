//! The ascent backend and every reported bound, checked against subset enumeration on seeded
//! random instances: climbs never lose gain and end at fixed points, step and query bounds are
//! never below the exact optimum, and the ascent greedy matches the enumeration greedy.

use evoi_policy_query::{
    CandidateSet, GreedyBackend, GreedyOptions, SubsetTable, best_known, greedy, local_ascent,
    optimal_from_table, subset_policy,
};
use evoi_query::{QuerySize, RewardUncertainMdp};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::common;

/// Rewards uniform in [low, 1), random positive belief weights, some of them zero.
fn random_model(rng: &mut ChaCha8Rng, n: usize, states: usize, low: f64) -> RewardUncertainMdp {
    common::random_model(rng, n, states, low, true)
}

fn gain(values: &[f64], best: &[f64], w: &[f64]) -> f64 {
    values.iter().zip(best).zip(w).map(|((v, b), w)| w * (v - b).max(0.0)).sum()
}

/// The exact best gain of a step against `best`, from the subset table (Theorem 2).
fn exact_step(table: &SubsetTable, best: &[f64]) -> f64 {
    let w = table.weights();
    table
        .sets()
        .map(|z| table.f(&z).unwrap() - z.members().map(|r| w[r] * best[r]).sum::<f64>())
        .fold(0.0, f64::max)
}

proptest! {
    #![proptest_config(evoi_testkit::proptest_config(64))]

    #[test]
    fn climbs_never_lose_gain_and_end_at_fixed_points(seed in any::<u64>()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = rng.random_range(2..=12);
        let states = rng.random_range(4..20);
        let model = random_model(&mut rng, n, states, -1.0);
        let w = model.prior().probabilities().to_vec();
        // A baseline from the values of one or two random subset policies.
        let mut best = vec![f64::NEG_INFINITY; n];
        for _ in 0..rng.random_range(1..=2) {
            let z = CandidateSet::from_fn(n, |_| true);
            let z = CandidateSet::from_members(n, z.members().filter(|_| rng.random_bool(0.5))).unwrap();
            let v = model.values(&subset_policy(&model, &w, &z).unwrap()).unwrap();
            best.iter_mut().zip(&v).for_each(|(b, v)| *b = b.max(*v));
        }
        let start = CandidateSet::from_members(n, (0..n).filter(|_| rng.random_bool(0.5))).unwrap();
        let start_values = model.values(&subset_policy(&model, &w, &start).unwrap()).unwrap();
        let start_gain = gain(&start_values, &best, &w);
        let scale = model.candidate_optima().unwrap().value_scale();
        let tol = 1e-9 * scale;
        match local_ascent(&model, model.prior(), &best, &start).unwrap() {
            Some((z, g)) => {
                prop_assert!(g >= start_gain - 1e-9 * scale * n as f64, "gain fell from {start_gain} to {g}");
                let v = model.values(&subset_policy(&model, &w, &z).unwrap()).unwrap();
                prop_assert!((gain(&v, &best, &w) - g).abs() <= 1e-9 * scale.max(1e-300) * n as f64);
                let again = CandidateSet::from_fn(n, |r| w[r] > 0.0 && v[r] > best[r] + tol);
                prop_assert_eq!(again, z.clone(), "Z(pi_Z) = Z at the end");
                prop_assert!(z.members().all(|r| w[r] > 0.0), "zero-weight candidates never enter Z");
            }
            None => {
                // Only when nobody gains on the start's policy.
                let next = CandidateSet::from_fn(n, |r| w[r] > 0.0 && start_values[r] > best[r] + tol);
                prop_assert!(next.is_empty() || next == start, "the climb cycled");
            }
        }
    }

    #[test]
    fn every_bound_is_at_least_the_exact_optimum(seed in any::<u64>()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = rng.random_range(2..=8);
        let low = if rng.random_bool(0.5) { -1.0 } else { 0.0 };
        let states = rng.random_range(4..16);
        let model = random_model(&mut rng, n, states, low);
        let k = QuerySize::new(rng.random_range(2..=4usize).min(n), n).unwrap();
        let table = SubsetTable::build(&model, model.prior()).unwrap();
        let opt = optimal_from_table(&model, model.prior(), &table, k).unwrap();
        let slack = 1e-9 * model.candidate_optima().unwrap().value_scale().max(1e-300) * n as f64;
        for backend in [GreedyBackend::Enumeration, GreedyBackend::Ascent, GreedyBackend::Milp] {
            let warm = backend == GreedyBackend::Milp && rng.random_bool(0.5);
            let options = GreedyOptions { backend, warm_start: warm, ..GreedyOptions::default() };
            let g = greedy(&model, model.prior(), k, &options).unwrap();
            let mut columns = vec![model.values(&g.steps[0].policy).unwrap()];
            for step in &g.steps[1..] {
                let best: Vec<f64> = (0..n).map(|r| columns.iter().map(|c| c[r]).fold(f64::NEG_INFINITY, f64::max)).collect();
                let exact = exact_step(&table, &best);
                let b = step.bounds.unwrap();
                prop_assert!(b.cheap >= exact - slack && b.best() >= exact - slack, "{backend:?}: {b:?} < {exact}");
                if let Some(lp) = b.lp {
                    prop_assert!(lp >= exact - slack && lp <= b.cheap + slack, "{backend:?}: {b:?} vs {exact}");
                }
                if let Some(e) = b.exact {
                    prop_assert!((e - exact).abs() <= slack, "{backend:?}: {e} vs {exact}");
                }
                if let Some(m) = b.milp {
                    prop_assert!(m >= exact - 1e-6 * exact.abs().max(1.0), "{backend:?}: MILP bound {m} < {exact}");
                }
                prop_assert!(step.gain <= exact + slack, "no step gains more than the optimum");
                if backend == GreedyBackend::Enumeration {
                    prop_assert!((step.gain - exact).abs() <= slack);
                }
                columns.push(model.values(&step.policy).unwrap());
            }
            let bound = g.query.epu_upper_bound.unwrap();
            prop_assert!(bound >= opt.query.epu - slack, "{backend:?}: query bound {bound} < optimum {}", opt.query.epu);
        }
        let b = best_known(&model, model.prior(), k, &GreedyOptions::default()).unwrap();
        prop_assert!(b.upper_bound() >= opt.query.epu - slack);
        prop_assert!(b.query.epu <= opt.query.epu + slack);
    }
}

/// On 64 seeded random models the ascent greedy gives the enumeration greedy's EVOI (to 1e-9) in
/// at least 90% of them, and never more EUS than the enumeration query's certified bound.
#[test]
fn ascent_greedy_matches_enumeration_greedy() {
    let mut equal = 0;
    for seed in 0..64 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = rng.random_range(2..=9);
        let states = rng.random_range(4..16);
        let model = random_model(&mut rng, n, states, 0.0);
        let k = QuerySize::new(rng.random_range(2..=4usize).min(n), n).unwrap();
        let run = |backend| {
            greedy(&model, model.prior(), k, &GreedyOptions { backend, ..Default::default() }).unwrap()
        };
        let (enumeration, ascent) = (run(GreedyBackend::Enumeration), run(GreedyBackend::Ascent));
        assert!(ascent.query.eus <= enumeration.query.epu_upper_bound.unwrap() + 1e-9);
        if (ascent.query.evoi - enumeration.query.evoi).abs()
            <= 1e-9 * enumeration.query.evoi.abs().max(1e-300)
        {
            equal += 1;
        }
    }
    assert!(equal >= 58, "{equal} of 64 equal");
}

/// The closed-form LP bound equals HiGHS's LP relaxation of the step MILP.
#[test]
fn lp_bound_equals_the_relaxed_milp() {
    for seed in 0..12 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = rng.random_range(2..=7);
        let states = rng.random_range(4..12);
        let model = random_model(&mut rng, n, states, -1.0);
        let k = QuerySize::new(2, n).unwrap();
        let g = greedy(
            &model,
            model.prior(),
            k,
            &GreedyOptions { backend: GreedyBackend::Ascent, ..Default::default() },
        )
        .unwrap();
        let Some(step) = g.steps.get(1) else { continue };
        let relaxed = evoi_policy_query::relaxed_step_bound(
            &model,
            model.prior(),
            &model.values(&g.steps[0].policy).unwrap(),
        )
        .unwrap();
        let lp = step.bounds.unwrap().lp.unwrap();
        assert!(
            (relaxed - lp).abs() <= 1e-7 * lp.abs().max(1.0),
            "seed {seed}: HiGHS {relaxed} vs closed form {lp}"
        );
    }
}
