//! Quality of the ascent greedy and the best-known query against exact answers on the paper's
//! rock instances (40 seeds a cell, settings #1-#3).
//!
//! `cargo run --release -p evoi-policy-query --example ascent_quality -- exact` compares, for
//! n = 5, 10, 16 and k = 2, 4, 8, the ascent greedy with the enumeration greedy and the
//! best-known query with the exact optimum. `... -- milp SECONDS SEEDS` compares the ascent
//! greedy with the warm-started MILP backend (time limit SECONDS a step) for n = 20, 30 and
//! k = 2, 3 on the first SEEDS seeds.

use std::time::{Duration, Instant};

use evoi_lp::SolveStatus;
use evoi_policy_query::{
    GreedyBackend, GreedyOptions, SubsetTable, best_known, greedy, greedy_with_table, optimal_from_table,
};
use evoi_query::QuerySize;
use evoi_rock::{RewardSetting, RockConfig};

/// Tally of one cell: how often the fast answer equals the reference, their mean ratio and the
/// worst case.
#[derive(Default)]
struct Tally {
    count: usize,
    equal: usize,
    ratio_sum: f64,
    worst: Option<(f64, u64, f64, f64)>,
}

impl Tally {
    fn add(&mut self, seed: u64, fast: f64, reference: f64) {
        self.count += 1;
        let ratio = if reference.abs() <= 1e-12 { 1.0 } else { fast / reference };
        if (fast - reference).abs() <= 1e-9 * reference.abs().max(1e-300) || ratio == 1.0 {
            self.equal += 1;
        }
        self.ratio_sum += ratio;
        if self.worst.is_none_or(|w| ratio < w.0) {
            self.worst = Some((ratio, seed, fast, reference));
        }
    }

    fn line(&self) -> String {
        let (r, seed, fast, reference) = self.worst.unwrap_or_default();
        format!(
            "{:>3}/{:<3} equal, mean ratio {:.6}, worst {:.6} (seed {seed}: {fast:.6} vs {reference:.6})",
            self.equal,
            self.count,
            self.ratio_sum / self.count.max(1) as f64,
            r
        )
    }
}

const SEEDS: u64 = 40;

fn exact() {
    let ascent = GreedyOptions { backend: GreedyBackend::Ascent, ..GreedyOptions::default() };
    let mut all = Tally::default();
    println!(
        "| setting | n | k | ascent greedy vs enumeration greedy (EVOI) | best-known vs optimal (EVOI) |"
    );
    println!("|---|---|---|---|---|");
    for setting in RewardSetting::ALL {
        for n in [5, 10, 16] {
            let ks: Vec<usize> = [2, 4, 8].into_iter().filter(|&k| k <= n).collect();
            let mut greedy_tallies: Vec<Tally> = ks.iter().map(|_| Tally::default()).collect();
            let mut best_tallies: Vec<Tally> = ks.iter().map(|_| Tally::default()).collect();
            for seed in 0..SEEDS {
                let inst = RockConfig::paper(n, setting).generate(seed).expect("instance");
                let m = &inst.model;
                let table = SubsetTable::build(m, m.prior()).expect("table");
                for (i, &k) in ks.iter().enumerate() {
                    let size = QuerySize::new(k, n).expect("k <= n");
                    let reference = greedy_with_table(m, m.prior(), &table, size).expect("enumeration");
                    let fast = greedy(m, m.prior(), size, &ascent).expect("ascent");
                    greedy_tallies[i].add(seed, fast.query.evoi, reference.query.evoi);
                    all.add(seed, fast.query.evoi, reference.query.evoi);
                    if n >= 10 {
                        let opt = optimal_from_table(m, m.prior(), &table, size).expect("optimal");
                        let b =
                            best_known(m, m.prior(), size, &GreedyOptions::default()).expect("best-known");
                        assert!(b.upper_bound() >= opt.query.epu - 1e-9 * opt.query.epu.abs().max(1.0));
                        best_tallies[i].add(seed, b.query.evoi, opt.query.evoi);
                    }
                }
            }
            for (i, &k) in ks.iter().enumerate() {
                let best = if n >= 10 { best_tallies[i].line() } else { "-".into() };
                println!("| #{} | {n} | {k} | {} | {best} |", setting.number(), greedy_tallies[i].line());
            }
        }
    }
    println!("\nall cells, ascent vs enumeration: {}", all.line());
}

fn milp(seconds: f64, seeds: u64) {
    let ascent = GreedyOptions { backend: GreedyBackend::Ascent, ..GreedyOptions::default() };
    let mut certified =
        GreedyOptions { backend: GreedyBackend::Milp, warm_start: true, ..GreedyOptions::default() };
    certified.solver = certified.solver.with_time_limit(Duration::from_secs_f64(seconds)).expect("limit");
    println!(
        "| setting | n | k | ascent vs warm-started MILP (EVOI) | MILP steps proven optimal | MILP time |"
    );
    println!("|---|---|---|---|---|---|");
    for setting in RewardSetting::ALL {
        for n in [20, 30] {
            for k in [2, 3] {
                let mut tally = Tally::default();
                let (mut proven, mut steps, mut time) = (0, 0, 0.0);
                for seed in 0..seeds {
                    let inst = RockConfig::paper(n, setting).generate(seed).expect("instance");
                    let m = &inst.model;
                    let size = QuerySize::new(k, n).expect("k <= n");
                    let fast = greedy(m, m.prior(), size, &ascent).expect("ascent");
                    let start = Instant::now();
                    let reference = greedy(m, m.prior(), size, &certified).expect("milp");
                    time += start.elapsed().as_secs_f64();
                    for st in &reference.steps[1..] {
                        steps += 1;
                        proven += usize::from(st.status == Some(SolveStatus::Optimal));
                    }
                    tally.add(seed, fast.query.evoi, reference.query.evoi);
                }
                println!(
                    "| #{} | {n} | {k} | {} | {proven}/{steps} | {:.1} s |",
                    setting.number(),
                    tally.line(),
                    time
                );
            }
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    match args.get(1).map(String::as_str) {
        Some("milp") => {
            let seconds = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(120.0);
            let seeds = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(SEEDS);
            milp(seconds, seeds);
        }
        _ => exact(),
    }
}
