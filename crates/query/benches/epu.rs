//! EPU of a k = 8 policy query with n = 10 candidates on the 5 x 30 rock collection grid:
//! k posteriors and k replanning solves.

use criterion::{Criterion, criterion_group, criterion_main};
use evoi_query::{Belief, OperatorModel, epu, eus_noiseless};
use evoi_rock::{RewardSetting, RockConfig};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let inst = RockConfig::paper(10, RewardSetting::One).generate(1).unwrap();
    let model = &inst.model;
    // The query: the optimal policies of candidates 0..8.
    let policies: Vec<_> = (0..8)
        .map(|r| {
            let mut w = vec![0.0; 10];
            w[r] = 1.0;
            model.optimal_for(&Belief::new(w).unwrap()).unwrap().policy
        })
        .collect();
    let values = model.value_matrix(&policies).unwrap();
    let responses = OperatorModel::noiseless().responses(&values);
    c.bench_function("epu_n10_k8_rock", |b| {
        b.iter(|| epu(model, model.prior(), black_box(&responses)).unwrap())
    });
    c.bench_function("eus_closed_form_n10_k8", |b| {
        b.iter(|| eus_noiseless(model.prior(), black_box(&values)).unwrap())
    });
    c.bench_function("value_matrix_n10_k8", |b| b.iter(|| model.value_matrix(black_box(&policies)).unwrap()));
}

criterion_group!(benches, bench);
criterion_main!(benches);
