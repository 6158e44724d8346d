//! Trajectory queries built for a noisy operator, through the registry, on 64 seeded rock
//! instances (n 4 to 6, k 2 and 3, the three reward settings) under Boltzmann operators of beta
//! 0.5, 2 and 10 per unit of value: query projection's noise-built paths never have a lower EPU
//! under the operator than the paths it projected, and come within 1% of the best EVOI of every
//! query of at most k pool paths (brute force) in at least 95% of the cases, and the same
//! paths on one thread as on two. The gains are printed (`cargo test -p evoi-methods --test noisy_paths -- --nocapture`).

use evoi_methods::{Asked, Method, MethodOptions, MethodResult, Objective, Operator, Runner};
use evoi_query::Belief;
use evoi_rock::{RewardSetting, RockConfig};
use evoi_trajectory::{TrajectoryContext, TrajectoryQuery, path_pool};

const BETAS: [f64; 3] = [0.5, 2.0, 10.0];

fn paths(r: &MethodResult) -> TrajectoryQuery {
    match &r.asked {
        Asked::Trajectories { query, .. } => query.clone(),
        Asked::Policies { .. } => panic!("query projection asks paths"),
    }
}

/// The best EPU under the context's operator of any query of 1 to k pool paths.
fn brute_force(context: &TrajectoryContext<'_>, belief: &Belief, start: &TrajectoryQuery, k: usize) -> f64 {
    let (pool, _) = path_pool(context, belief, start, 0).unwrap();
    assert!(pool.len() <= 12, "a pool of {} paths", pool.len());
    let mut best = f64::NEG_INFINITY;
    for mask in 1_u32..(1 << pool.len()) {
        if mask.count_ones() as usize <= k {
            let trajectories =
                (0..pool.len()).filter(|i| mask >> i & 1 == 1).map(|i| pool[i].clone()).collect();
            let query = TrajectoryQuery { start: start.start, trajectories };
            best = best.max(context.score(belief, &query).unwrap().1);
        }
    }
    best
}

#[test]
fn noise_built_paths_are_never_worse_and_nearly_the_best_of_their_pool() {
    let (mut cases, mut near, mut moved) = (0, 0, 0);
    let mut gains = [(0.0_f64, 0.0_f64); 3];
    const INSTANCES: u64 = 64;
    for seed in 0..INSTANCES {
        let n = 4 + seed as usize % 3;
        let k = 2 + (seed as usize / 3) % 2;
        let inst = RockConfig::paper(n, RewardSetting::ALL[(seed as usize / 6) % 3]).generate(seed).unwrap();
        let model = &inst.model;
        let scale = model.candidate_optima().unwrap().value_scale();
        for (b, &beta) in BETAS.iter().enumerate() {
            let options = |objective| MethodOptions {
                operator: Operator::new(Some(beta), None).unwrap(),
                objective,
                ..MethodOptions::default()
            };
            let noisy_runner = Runner::new(model, Some(&inst.geometry), options(Objective::Noisy));
            let plain_runner = Runner::new(model, Some(&inst.geometry), options(Objective::Noiseless));
            let noisy = noisy_runner.run(Method::QueryProjection, model.prior(), k, 0).unwrap();
            let plain = plain_runner.run(Method::QueryProjection, model.prior(), k, 0).unwrap();
            assert_eq!(noisy.noiseless_built_epu, Some(plain.epu), "seed {seed} beta {beta}");
            assert!(plain.noiseless_built_epu.is_none());
            let (start, asked) = (paths(&plain), paths(&noisy));
            assert_eq!(start.start, asked.start, "the search keeps the start state");
            assert!(
                noisy.epu >= plain.epu - 1e-12 * scale,
                "seed {seed} beta {beta}: {} < {}",
                noisy.epu,
                plain.epu
            );
            let context = noisy_runner.trajectory_context(Method::QueryProjection).unwrap();
            // The asked query's EPU is its score under the operator, not the search's own number.
            assert_eq!(context.score(model.prior(), &asked).unwrap().1, noisy.epu);
            let best = brute_force(context, model.prior(), &start, k);
            assert!(noisy.epu <= best + 1e-12 * scale, "seed {seed} beta {beta}: above the pool's best");
            let best_evoi = best - noisy.value_without_asking;
            cases += 1;
            if noisy.evoi >= 0.99 * best_evoi - 1e-12 * scale {
                near += 1;
            }
            if asked != start {
                moved += 1;
            }
            gains[b].0 += noisy.epu - plain.epu;
            gains[b].1 += if best_evoi > 1e-12 * scale { (noisy.evoi - plain.evoi) / best_evoi } else { 0.0 };
        }
    }
    for (b, &beta) in BETAS.iter().enumerate() {
        println!(
            "beta {beta}: mean EPU gain over the projected paths {:.6} ({:.2}% of the pool's best EVOI), over {INSTANCES} instances",
            gains[b].0 / INSTANCES as f64,
            100.0 * gains[b].1 / INSTANCES as f64
        );
    }
    println!("within 1% of the pool's best EVOI: {near} of {cases}; the search moved in {moved}");
    assert!(near * 100 >= 95 * cases, "only {near} of {cases} within 1% of the pool's best");
    // The search is exercised: it moves on some instances.
    assert!(moved > 0, "the search never moved");
}

#[test]
fn the_noise_built_paths_are_the_same_at_any_thread_count() {
    let inst = RockConfig::paper(6, RewardSetting::OneFive).generate(11).unwrap();
    let model = &inst.model;
    let options =
        MethodOptions { operator: Operator::new(Some(2.0), None).unwrap(), ..MethodOptions::default() };
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let runner = Runner::new(model, Some(&inst.geometry), options.clone());
            runner.run(Method::QueryProjection, model.prior(), 3, 7).unwrap()
        })
    };
    let (one, two) = (on(1), on(2));
    assert_eq!(paths(&one), paths(&two));
    assert_eq!((one.epu, one.noiseless_built_epu), (two.epu, two.noiseless_built_epu));
    // The search moved here, so the pass scoring ran on both pools.
    assert!(one.epu > one.noiseless_built_epu.unwrap(), "{} against {:?}", one.epu, one.noiseless_built_epu);
}
