//! Greedy built for a noisy operator against the paper's greedy under the same operator
//! (beta 2): n = 100 sampled candidates, d = 20 rock kinds on the 5 x 30 grid, k = 4. The
//! target (docs/CRITERIA.md): the noise-built query within 5x the noiseless-built one's time.

use criterion::{Criterion, criterion_group, criterion_main};
use evoi_methods::{Method, MethodOptions, Objective, Operator, Runner};
use evoi_rock::RockKindsConfig;

fn noisy(c: &mut Criterion) {
    let inst = RockKindsConfig::new(5, 30, 20, 100).generate(1).expect("instance");
    inst.model.candidate_optima().expect("optima");
    let mut group = c.benchmark_group("noisy_5x30_n100_d20_beta2");
    group.sample_size(10);
    for objective in [Objective::Noiseless, Objective::Noisy] {
        let options = MethodOptions {
            operator: Operator::new(Some(2.0), None).expect("operator"),
            objective,
            ..MethodOptions::default()
        };
        // A fresh runner per iteration: nothing is kept between runs but the candidates' optima.
        group.bench_function(format!("greedy_k4_{objective}"), |b| {
            b.iter(|| {
                let runner = Runner::new(&inst.model, Some(&inst.geometry), options.clone());
                runner.run(Method::Greedy, inst.model.prior(), 4, 0).expect("greedy")
            })
        });
    }
    group.finish();
}

criterion_group!(benches, noisy);
criterion_main!(benches);
