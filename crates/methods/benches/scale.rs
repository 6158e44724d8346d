//! The scale targets (docs/REPRODUCTION.md): n = 1,000 sampled candidates on the 5 x 30 grid,
//! and a 10^6-pair grid with n = 100 sampled candidates, d = 20 features (rock kinds).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use evoi_mdp::{Solution, solve_into};
use evoi_methods::{Method, MethodOptions, Runner};
use evoi_query::Planner;
use evoi_rock::RockKindsConfig;

fn small(c: &mut Criterion) {
    let inst = RockKindsConfig::new(5, 30, 20, 1000).generate(1).expect("instance");
    inst.model.candidate_optima().expect("optima");
    let k = 8;
    let mut group = c.benchmark_group("scale_5x30_n1000_d20");
    group.sample_size(10);
    // A fresh runner per iteration: nothing is kept between runs but the candidates' optima.
    group.bench_function("greedy_k8", |b| {
        b.iter(|| {
            let runner = Runner::new(&inst.model, Some(&inst.geometry), MethodOptions::default());
            runner.run(Method::Greedy, inst.model.prior(), k, 0).expect("greedy")
        })
    });
    group.finish();
}

fn large(c: &mut Criterion) {
    // 578 x 577 cells, 3 moves: 1,000,518 state-action pairs.
    let inst = RockKindsConfig::new(578, 577, 20, 100).generate(1).expect("instance");
    let model = &inst.model;
    let mut group = c.benchmark_group("scale_1e6_pairs_n100_d20");
    group.sample_size(10);
    let reward = model.mean_reward(model.prior()).expect("mean reward");
    let mut out = Solution::empty();
    group.bench_function("dp_solve", |b| b.iter(|| solve_into(model.mdp(), black_box(&reward), &mut out)));
    let mut planner = Planner::new(model);
    let weights = model.prior().probabilities().to_vec();
    group.bench_function("dp_solve_of_the_mean_of_linear_rewards", |b| {
        b.iter(|| planner.solve(black_box(&weights)).expect("solve"))
    });
    let policy = planner.solution().policy.clone();
    group.bench_function("values_under_all_candidates", |b| b.iter(|| model.values(black_box(&policy))));
    model.candidate_optima().expect("optima");
    let k = 4;
    group.sample_size(10);
    group.bench_function("greedy_k4", |b| {
        b.iter(|| {
            let runner = Runner::new(model, Some(&inst.geometry), MethodOptions::default());
            runner.run(Method::Greedy, model.prior(), k, 0).expect("greedy")
        })
    });
    // 1,000 sampled start states (the default on models past 10,000 states).
    group.bench_function("query_projection_k4_1000_starts", |b| {
        b.iter(|| {
            let runner = Runner::new(model, Some(&inst.geometry), MethodOptions::default());
            runner.run(Method::QueryProjection, model.prior(), k, 0).expect("query projection")
        })
    });
    group.finish();
}

criterion_group!(benches, small, large);
criterion_main!(benches);
