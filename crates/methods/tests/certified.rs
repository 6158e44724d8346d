//! The certified EVOI fraction is a guarantee: on the paper's rock instances with n = 10,
//! `evoi / evoi_upper_bound` of greedy is never above the true fraction `evoi / optimal evoi`,
//! over 40 seeds and the three reward settings; with the enumeration backend, whose subset
//! table gives the optimal query's EUS as the bound, the two are equal.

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
