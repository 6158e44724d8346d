//! The certified EVOI fraction is a guarantee: on the paper's rock instances with n = 10,
//! `evoi / evoi_upper_bound` of greedy is never above the true fraction `evoi / optimal evoi`,
//! over 40 seeds and the three reward settings; with the enumeration backend, whose subset
//! table gives the optimal query's EUS as the bound, the two are equal. At n = 16, past the
//! partition program, the enumeration's dual bound still holds and is nearly tight.

use evoi_methods::{Method, Runner, Settings};
use evoi_policy_query::GreedyBackend;
use evoi_rock::{RewardSetting, RockConfig};

#[test]
fn the_certified_fraction_of_greedy_never_exceeds_its_true_fraction() {
    for backend in [GreedyBackend::Enumeration, GreedyBackend::Ascent] {
        let options = Settings { backend, ..Settings::default() }.validate().unwrap();
        let (mut sum, mut worst, mut count) = (0.0, 0.0f64, 0);
        for seed in 0..40u64 {
            let setting = RewardSetting::ALL[seed as usize % 3];
            let inst = RockConfig::paper(10, setting).generate(seed).unwrap();
            let runner = Runner::new(&inst.model, Some(&inst.geometry), options.clone());
            let belief = inst.model.prior();
            let greedy = runner.run(Method::Greedy, belief, 3, seed).unwrap();
            let optimal = runner.run(Method::Optimal, belief, 3, seed).unwrap();
            let certified = greedy.certified_fraction().expect("greedy has a bound");
            let scale = optimal.evoi.abs().max(optimal.value_without_asking.abs()).max(1e-300);
            let truth =
                if optimal.evoi <= 1e-12 * scale { 1.0 } else { (greedy.evoi / optimal.evoi).min(1.0) };
            assert!(
                certified <= truth + 1e-9,
                "{backend}, seed {seed}: certified {certified} above true {truth}"
            );
            assert!(
                greedy.evoi_upper_bound().unwrap() >= optimal.evoi - 1e-9 * scale,
                "{backend}, seed {seed}"
            );
            if backend == GreedyBackend::Enumeration {
                // The bound is the optimum's own EVOI.
                assert!(
                    (certified - truth).abs() <= 1e-9,
                    "seed {seed}: certified {certified}, true {truth}"
                );
            }
            // The optimal query certifies itself.
            assert!((optimal.certified_fraction().unwrap() - 1.0).abs() <= 1e-9, "seed {seed}");
            sum += truth - certified;
            worst = worst.max(truth - certified);
            count += 1;
        }
        eprintln!(
            "{backend}: true - certified fraction over {count} instances: mean {:.4}, worst {worst:.4}",
            sum / count as f64
        );
    }
}

/// Past the partition program's budget (n = 16), the enumeration backend bounds the optimum by
/// the set-partition dual priced from its subset table: the bound holds, and on these instances
/// it is within 1% of the optimum's EVOI on average (it was 30-34% with the submodular bound).
#[test]
fn the_dual_bound_certifies_exact_greedy_past_the_partition_program() {
    let options = Settings { backend: GreedyBackend::Enumeration, ..Settings::default() }.validate().unwrap();
    for k in [3, 4] {
        assert!(!evoi_policy_query::exact_bound_runs(16, k), "the partition program would run");
        let (mut sum, mut worst, mut count) = (0.0, 0.0f64, 0);
        for seed in 0..6u64 {
            let inst = RockConfig::paper(16, RewardSetting::ALL[seed as usize % 3]).generate(seed).unwrap();
            let runner = Runner::new(&inst.model, Some(&inst.geometry), options.clone());
            let belief = inst.model.prior();
            let greedy = runner.run(Method::Greedy, belief, k, seed).unwrap();
            let optimal = runner.run(Method::Optimal, belief, k, seed).unwrap();
            let scale = optimal.evoi.abs().max(optimal.value_without_asking.abs());
            let bound = greedy.evoi_upper_bound().unwrap();
            assert!(
                bound >= optimal.evoi - 1e-9 * scale,
                "k {k}, seed {seed}: bound {bound} below {}",
                optimal.evoi
            );
            let truth = (greedy.evoi / optimal.evoi).min(1.0);
            let certified = greedy.certified_fraction().unwrap();
            assert!(
                certified <= truth + 1e-9,
                "k {k}, seed {seed}: certified {certified} above true {truth}"
            );
            sum += truth - certified;
            worst = worst.max(truth - certified);
            count += 1;
        }
        eprintln!(
            "n = 16, k = {k}: true - certified fraction over {count} instances: mean {:.4}, worst {worst:.4}",
            sum / count as f64
        );
        assert!(sum / (count as f64) < 0.01, "k {k}: mean gap {}", sum / count as f64);
    }
}
