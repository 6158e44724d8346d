//! Queries built for a noisy operator, through the registry, on 64 seeded rock instances (n 4
//! to 6, k 2 and 3, the three reward settings) under Boltzmann operators of beta 0.5, 2 and 10
//! per unit of value: greedy's noise-built query never has a lower EPU under the operator than
//! the noiseless-built one, and its EVOI comes within 1% of the best EVOI of every query of at
//! most k pool policies (brute force) in at least 95% of the cases; the search gives the same
//! query on one thread as on two. The gains are printed
//! (`cargo test -p evoi-methods --test noisy -- --nocapture`).

use evoi_mdp::Policy;
use evoi_methods::{Asked, Method, MethodOptions, MethodResult, Objective, Operator, Runner};
use evoi_query::{Belief, OperatorModel, RewardUncertainMdp, score_policy_query};
use evoi_rock::{RewardSetting, RockConfig};

const BETAS: [f64; 3] = [0.5, 2.0, 10.0];

fn run(runner: &Runner<'_>, model: &RewardUncertainMdp, k: usize) -> MethodResult {
    runner.run(Method::Greedy, model.prior(), k, 0).unwrap()
}

fn policies(r: &MethodResult) -> Vec<Policy> {
    match &r.asked {
        Asked::Policies { policies, .. } => policies.clone(),
        Asked::Trajectories { .. } => panic!("greedy asks policies"),
    }
}

/// The pool as the library documents it: the construction's policies, then every candidate's
/// distinct optimum, each vector of values once.
fn pool(model: &RewardUncertainMdp, start: &[Policy]) -> Vec<Policy> {
    let optima = model.candidate_optima().unwrap();
    let mut out: Vec<(Policy, Vec<f64>)> = Vec::new();
    let all = start.iter().cloned().chain((0..optima.num_distinct()).map(|i| optima.distinct_policy(i)));
    for p in all {
        let v = model.values(&p).unwrap();
        if !out.iter().any(|(_, w)| *w == v) {
            out.push((p, v));
        }
    }
    out.into_iter().map(|(p, _)| p).collect()
}

/// The best EPU under `operator` of any query of 1 to k pool policies.
fn brute_force(
    model: &RewardUncertainMdp,
    belief: &Belief,
    pool: &[Policy],
    k: usize,
    operator: OperatorModel,
) -> f64 {
    let mut best = f64::NEG_INFINITY;
    for mask in 1_u32..(1 << pool.len()) {
        if mask.count_ones() as usize <= k {
            let chosen: Vec<Policy> =
                (0..pool.len()).filter(|i| mask >> i & 1 == 1).map(|i| pool[i].clone()).collect();
            best = best.max(score_policy_query(model, belief, &chosen, operator).unwrap().epu);
        }
    }
    best
}

#[test]
fn noise_built_greedy_is_never_worse_and_nearly_the_best_of_its_pool() {
    let (mut cases, mut near) = (0, 0);
    let mut gains = [(0.0_f64, 0.0_f64); 3];
    for seed in 0..64_u64 {
        let n = 4 + seed as usize % 3;
        let k = 2 + (seed as usize / 3) % 2;
        let inst = RockConfig::paper(n, RewardSetting::ALL[(seed as usize / 6) % 3]).generate(seed).unwrap();
        let model = &inst.model;
        for (b, &beta) in BETAS.iter().enumerate() {
            let options = |objective| MethodOptions {
                operator: Operator::new(Some(beta), None).unwrap(),
                objective,
                ..MethodOptions::default()
            };
            let noisy = run(&Runner::new(model, None, options(Objective::Noisy)), model, k);
            let plain = run(&Runner::new(model, None, options(Objective::Noiseless)), model, k);
            let scale = model.candidate_optima().unwrap().value_scale();
            assert_eq!(noisy.noiseless_built_epu, Some(plain.epu), "seed {seed} beta {beta}");
            assert!(plain.noiseless_built_epu.is_none());
            assert!(
                noisy.epu >= plain.epu - 1e-12 * scale,
                "seed {seed} beta {beta}: {} < {}",
                noisy.epu,
                plain.epu
            );
            let best = brute_force(model, model.prior(), &pool(model, &policies(&plain)), k, noisy.operator);
            assert!(noisy.epu <= best + 1e-12 * scale, "seed {seed} beta {beta}: above the pool's best");
            let best_evoi = best - noisy.value_without_asking;
            cases += 1;
            if noisy.evoi >= 0.99 * best_evoi - 1e-12 * scale {
                near += 1;
            }
            gains[b].0 += noisy.epu - plain.epu;
            gains[b].1 += if best_evoi > 1e-12 * scale { (noisy.evoi - plain.evoi) / best_evoi } else { 0.0 };
        }
    }
    for (b, &beta) in BETAS.iter().enumerate() {
        println!(
            "beta {beta}: mean EPU gain over the noiseless-built query {:.6} ({:.2}% of the pool's best EVOI), over 64 instances",
            gains[b].0 / 64.0,
            100.0 * gains[b].1 / 64.0
        );
    }
    println!("within 1% of the pool's best EVOI: {near} of {cases}");
    assert!(near * 100 >= 95 * cases, "only {near} of {cases} within 1% of the pool's best");
}

#[test]
fn a_noiseless_operator_is_asked_the_query_as_built() {
    let inst = RockConfig::paper(6, RewardSetting::OneFive).generate(5).unwrap();
    let model = &inst.model;
    for method in [Method::Greedy, Method::BestKnown, Method::Optimal, Method::GreedyQi] {
        let plain =
            Runner::new(model, None, MethodOptions::default()).run(method, model.prior(), 3, 0).unwrap();
        assert!(plain.noiseless_built_epu.is_none(), "{method}");
        // A noiseless operator who may answer "about equal" is asked the construction's query.
        let options =
            MethodOptions { operator: Operator::new(None, Some(0.1)).unwrap(), ..MethodOptions::default() };
        let asked = Runner::new(model, None, options).run(method, model.prior(), 3, 0).unwrap();
        assert!(asked.noiseless_built_epu.is_none(), "{method}");
        // A Boltzmann one who may is asked a query built for her.
        let options = MethodOptions {
            operator: Operator::new(Some(1.0), Some(0.1)).unwrap(),
            ..MethodOptions::default()
        };
        let built = Runner::new(model, None, options).run(method, model.prior(), 3, 0).unwrap();
        let start = built.noiseless_built_epu.expect("built for the Boltzmann operator");
        assert!(built.epu >= start, "{method}: {} < {start}", built.epu);
    }
}

#[test]
fn the_noise_built_query_is_the_same_at_any_thread_count() {
    let inst = evoi_rock::RockKindsConfig::new(5, 30, 6, 40).generate(2).unwrap();
    let model = &inst.model;
    let options =
        MethodOptions { operator: Operator::new(Some(2.0), None).unwrap(), ..MethodOptions::default() };
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| run(&Runner::new(model, None, options.clone()), model, 4))
    };
    let (one, two) = (on(1), on(2));
    assert_eq!(policies(&one), policies(&two));
    assert_eq!((one.epu, one.noiseless_built_epu), (two.epu, two.noiseless_built_epu));
    // The search moved here, so the pass scoring ran on both pools.
    assert!(one.epu > one.noiseless_built_epu.unwrap());
}
