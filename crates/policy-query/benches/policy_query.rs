//! Policy-query construction on the 5 x 30 rock collection grid: greedy (automatic backend),
//! the exact optimal query, single MILP steps with the paper's uniform big-M and with ours, and
//! greedy and best-known queries for 20 to 1,000 candidates (`RockConfig::scaling`).
//!
//! A model keeps its candidates' optima once solved, so every greedy iteration gets a fresh
//! model (built outside the timing) and pays for them.

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use evoi_policy_query::{BigM, GreedyBackend, GreedyOptions, best_known, greedy, optimal};
use evoi_query::{QuerySize, RewardUncertainMdp};
use evoi_rock::{RewardSetting, RockConfig};
use std::hint::black_box;

fn instance(n: usize) -> RewardUncertainMdp {
    RockConfig::paper(n, RewardSetting::One).generate(3).unwrap().model
}

/// The same model without its solved candidate optima.
fn fresh(m: &RewardUncertainMdp) -> RewardUncertainMdp {
    let rewards: Vec<_> = (0..m.num_candidates()).map(|r| m.rewards().reward(r)).collect();
    RewardUncertainMdp::new(m.mdp().clone(), &rewards, m.prior().clone()).unwrap()
}

fn bench(c: &mut Criterion) {
    let auto = GreedyOptions::default();
    for (n, k) in [(5, 2), (10, 8)] {
        let m = instance(n);
        let size = QuerySize::new(k, n).unwrap();
        c.bench_function(&format!("greedy_auto_n{n}_k{k}"), |b| {
            b.iter_batched(
                || fresh(&m),
                |m| greedy(&m, m.prior(), black_box(size), &auto).unwrap(),
                BatchSize::LargeInput,
            )
        });
    }
    let mut scale = c.benchmark_group("scale");
    scale.sample_size(10);
    for (n, k) in [(20, 3), (100, 4), (1000, 8)] {
        let m = RockConfig::scaling(n, RewardSetting::One).generate(1).unwrap().model;
        let size = QuerySize::new(k, n).unwrap();
        scale.bench_function(format!("greedy_auto_n{n}_k{k}"), |b| {
            b.iter_batched(
                || fresh(&m),
                |m| greedy(&m, m.prior(), black_box(size), &auto).unwrap(),
                BatchSize::LargeInput,
            )
        });
        if n == 100 {
            scale.bench_function(format!("best_known_n{n}_k{k}"), |b| {
                b.iter_batched(
                    || fresh(&m),
                    |m| best_known(&m, m.prior(), black_box(size), &auto).unwrap(),
                    BatchSize::LargeInput,
                )
            });
        }
    }
    scale.finish();
    let m = instance(10);
    let size = QuerySize::new(8, 10).unwrap();
    c.bench_function("optimal_n10_k8", |b| b.iter(|| optimal(&m, m.prior(), black_box(size)).unwrap()));
    let mut slow = c.benchmark_group("slow");
    slow.sample_size(10);
    let m = instance(16);
    let size = QuerySize::new(8, 16).unwrap();
    slow.bench_function("optimal_n16_k8", |b| b.iter(|| optimal(&m, m.prior(), black_box(size)).unwrap()));
    // One greedy MILP step: k = 2 is the prior's policy (one DP solve) plus one MILP.
    for n in [5, 10] {
        let m = instance(n);
        let size = QuerySize::new(2, n).unwrap();
        for (name, big_m) in [("uniform_m1e4", BigM::uniform(1e4).unwrap()), ("tight", BigM::Tight)] {
            let options = GreedyOptions { backend: GreedyBackend::Milp, big_m, ..GreedyOptions::default() };
            slow.bench_function(format!("milp_step_n{n}_{name}"), |b| {
                b.iter_batched(
                    || fresh(&m),
                    |m| greedy(&m, m.prior(), black_box(size), &options).unwrap(),
                    BatchSize::LargeInput,
                )
            });
        }
    }
    slow.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
