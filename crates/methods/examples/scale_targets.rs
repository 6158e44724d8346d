//! Runs each scale target of docs/REPRODUCTION.md once and prints its wall time, for a whole-run
//! peak-memory measurement (for example with `/usr/bin/time -v`). `cargo run --release -p
//! evoi-methods --example scale_targets -- [small|large|all]`.

use std::time::Instant;

use evoi_mdp::{Solution, occupancy, solve_into};
use evoi_methods::{Method, MethodOptions, Runner};
use evoi_query::Planner;
use evoi_rock::RockKindsConfig;

fn timed<T>(what: &str, f: impl FnOnce() -> T) -> T {
    let start = Instant::now();
    let out = f();
    println!("{what}: {:.3} s", start.elapsed().as_secs_f64());
    out
}

fn main() {
    let which = std::env::args().nth(1).unwrap_or_else(|| "all".into());
    if which == "small" || which == "all" {
        let inst = timed("5 x 30, n = 1000, d = 20: generate", || {
            RockKindsConfig::new(5, 30, 20, 1000).generate(1).expect("instance")
        });
        let runner = Runner::new(&inst.model, Some(&inst.geometry), MethodOptions::default());
        let k = 8;
        let r = timed("5 x 30, n = 1000, d = 20: greedy k = 8 (with the candidate optima)", || {
            runner.run(Method::Greedy, inst.model.prior(), k, 0).expect("greedy")
        });
        println!("  EVOI {:.6}, relative gap {:?}", r.evoi, r.relative_gap());
    }
    if which == "large" || which == "all" {
        // 578 x 577 cells, 3 moves: 1,000,518 state-action pairs.
        let inst = timed("10^6 pairs, n = 100, d = 20: generate", || {
            RockKindsConfig::new(578, 577, 20, 100).generate(1).expect("instance")
        });
        let model = &inst.model;
        println!("  pairs {}", model.mdp().num_pairs());
        let mut planner = Planner::new(model);
        let weights = model.prior().probabilities().to_vec();
        timed("one DP solve of the mean reward", || planner.solve(&weights).expect("solve"));
        let mut out = Solution::empty();
        let reward = model.mean_reward(model.prior()).expect("mean");
        timed("one DP solve (reward given)", || solve_into(model.mdp(), &reward, &mut out).expect("solve"));
        let policy = planner.solution().policy.clone();
        let x = timed("occupancy of a policy", || occupancy(model.mdp(), &policy).expect("occupancy"));
        timed("values under all candidates from the occupancy", || {
            model.rewards().values(&x).expect("values")
        });
        timed("values of a policy under all candidates", || model.values(&policy).expect("values"));
        timed("candidate optima", || model.candidate_optima().map(|_| ()).expect("optima"));
        println!("  distinct optima {}", model.candidate_optima().expect("optima").num_distinct());
        let runner = Runner::new(model, Some(&inst.geometry), MethodOptions::default());
        let k = 4;
        let r = timed("greedy k = 4", || runner.run(Method::Greedy, model.prior(), k, 0).expect("greedy"));
        println!("  EVOI {:.6}, relative gap {:?}", r.evoi, r.relative_gap());
        let r = timed("query projection k = 4", || {
            runner.run(Method::QueryProjection, model.prior(), k, 0).expect("query projection")
        });
        println!("  EVOI {:.6}", r.evoi);
    }
}
