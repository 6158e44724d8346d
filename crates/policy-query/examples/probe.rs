//! Times greedy backends on the scaling rock instances: `cargo run --release -p evoi-policy-query --example probe -- N K [backend]`.
use evoi_policy_query::{GreedyBackend, GreedyOptions, best_known, greedy};
use evoi_query::QuerySize;
use evoi_rock::{RewardSetting, RockConfig};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args[1].parse().unwrap();
    let k: usize = args[2].parse().unwrap();
    let which = args.get(3).map_or("ascent", String::as_str);
    let inst = RockConfig::scaling(n, RewardSetting::One).generate(1).unwrap();
    let m = &inst.model;
    let size = QuerySize::new(k, n).unwrap();
    let t = std::time::Instant::now();
    m.candidate_optima().unwrap();
    println!(
        "optima {:.3} s, distinct {}",
        t.elapsed().as_secs_f64(),
        m.candidate_optima().unwrap().distinct_policies().len()
    );
    let backend = match which {
        "enum" => GreedyBackend::Enumeration,
        "milp" => GreedyBackend::Milp,
        _ => GreedyBackend::Ascent,
    };
    let options = GreedyOptions { backend, warm_start: true, ..GreedyOptions::default() };
    let t = std::time::Instant::now();
    if which == "best" {
        let b = best_known(m, m.prior(), size, &options).unwrap();
        println!(
            "best-known {:.3} s evoi {:.6} epu {:.6} bound {:.6} gap {:.3e}",
            t.elapsed().as_secs_f64(),
            b.query.evoi,
            b.query.epu,
            b.upper_bound(),
            b.query.relative_gap().unwrap()
        );
        return;
    }
    let g = greedy(m, m.prior(), size, &options).unwrap();
    println!(
        "{which} {:.3} s evoi {:.6} solves {} bound {:?} gap {:?}",
        t.elapsed().as_secs_f64(),
        g.query.evoi,
        g.ascent_solves,
        g.query.epu_upper_bound,
        g.query.relative_gap()
    );
    for s in &g.steps[1..] {
        println!("  gain {:.6} bounds {:?} gap {:?} {:?}", s.gain, s.bounds, s.relative_gap(), s.status);
    }
}
