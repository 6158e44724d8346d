//! Trajectory-query selection on the 5 x 30 rock collection grid, the greedy policy query that
//! projection starts from included. The context (candidate optima, marginals) is built once
//! and shared, as in a sequence of queries; the scale group builds it inside each iteration.

use criterion::{Criterion, criterion_group, criterion_main};
use evoi_query::QuerySize;
use evoi_rock::{RewardSetting, RockConfig};
use evoi_trajectory::{
    TrajectoryContext, TrajectoryOptions, belief_change, disagreement, query_projection, random_query,
};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let options = TrajectoryOptions::default();
    let mut group = c.benchmark_group("trajectory");
    group.sample_size(20);
    for (n, k) in [(5, 2), (10, 8)] {
        let inst = RockConfig::paper(n, RewardSetting::One).generate(5).unwrap();
        let (m, g) = (&inst.model, &inst.geometry);
        let context = TrajectoryContext::new(m, g, 4).unwrap();
        let (cx, psi) = (&context, m.prior());
        let size = QuerySize::new(k, n).unwrap();
        group.bench_function(format!("query_projection_n{n}_k{k}"), |b| {
            b.iter(|| query_projection(cx, psi, black_box(size), &options).unwrap())
        });
        group.bench_function(format!("belief_change_n{n}_k{k}"), |b| {
            b.iter(|| belief_change(cx, psi, black_box(size), &options).unwrap())
        });
        group.bench_function(format!("disagreement_n{n}_k{k}"), |b| {
            b.iter(|| disagreement(cx, psi, black_box(size), &options).unwrap())
        });
        group.bench_function(format!("random_n{n}_k{k}"), |b| {
            b.iter(|| random_query(cx, psi, black_box(size), &options).unwrap())
        });
    }
    group.finish();
    // Projection of the greedy query for 100 candidates (`RockConfig::scaling`); each iteration
    // gets a model without solved candidate optima.
    let mut scale = c.benchmark_group("scale");
    scale.sample_size(10);
    let inst = RockConfig::scaling(100, RewardSetting::One).generate(1).unwrap();
    let size = QuerySize::new(4, 100).unwrap();
    let fresh = || {
        let m = &inst.model;
        let rewards: Vec<_> = (0..m.num_candidates()).map(|r| m.rewards().reward(r)).collect();
        evoi_query::RewardUncertainMdp::new(m.mdp().clone(), &rewards, m.prior().clone()).unwrap()
    };
    scale.bench_function("query_projection_n100_k4", |b| {
        b.iter_batched(
            fresh,
            |m| {
                let context = TrajectoryContext::new(&m, &inst.geometry, 4).unwrap();
                query_projection(&context, m.prior(), black_box(size), &options).unwrap()
            },
            criterion::BatchSize::LargeInput,
        )
    });
    scale.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
