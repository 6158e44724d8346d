//! DP and LP solves on the paper's 5x30 grid, and backward induction on a random sparse acyclic
//! model with 10^6 state-action pairs, next to a plain read of the same number of bytes, and
//! four rewards solved one by one or in one pass on a 100 x 100 grid.

use criterion::{Criterion, criterion_group, criterion_main};
use evoi_lp::SolverOptions;
use evoi_mdp::{LANES, LaneSolver, Reward, Solution, solve_into, solve_lp};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

fn grid_reward(mdp: &evoi_mdp::Mdp, seed: u64) -> Reward {
    // 20 rocks worth +1 or -1 in rows 0..28, as in the rock collection domain.
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut cells = vec![0.0; mdp.num_states()];
    for _ in 0..20 {
        let cell = rng.random_range(0..5 * 29);
        cells[cell] = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
    }
    Reward::from_state_values(mdp, &cells).unwrap()
}

fn grid(c: &mut Criterion) {
    let mdp = evoi_testkit::north_grid(5, 30, 0.05);
    let reward = grid_reward(&mdp, 7);
    let mut out = Solution::empty();
    c.bench_function("dp_5x30", |b| b.iter(|| solve_into(&mdp, black_box(&reward), &mut out).unwrap()));
    let options = SolverOptions::default();
    c.bench_function("lp_5x30", |b| b.iter(|| solve_lp(&mdp, black_box(&reward), &options).unwrap()));
}

fn large(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let states = 333_334;
    let mdp = evoi_testkit::random_acyclic(&mut rng, states, 3, 3, 1);
    let reward = evoi_testkit::random_reward(&mut rng, &mdp);
    let mut out = Solution::empty();
    let mut group = c.benchmark_group("large");
    group.sample_size(20);
    // Successors uniform over all later states: every read of V(s') is a cache miss.
    group.bench_function("dp_acyclic_1e6_pairs_uniform", |b| {
        b.iter(|| solve_into(&mdp, black_box(&reward), &mut out).unwrap())
    });
    // Successors within 64 states: the layered locality of grids.
    let local = evoi_testkit::random_acyclic_local(&mut rng, states, 3, 3, 64);
    group.bench_function("dp_acyclic_1e6_pairs_local", |b| {
        b.iter(|| solve_into(&local, black_box(&reward), &mut out).unwrap())
    });
    // The bytes backward induction must read: successor indices (u32) and probabilities (f64)
    // of about 3e6 transitions, row offsets (u32) and rewards (f64) of 1e6 pairs.
    let transitions = 3 * 1_000_000;
    let bytes = transitions * 12 + 1_000_000 * 12;
    let words: Vec<u64> = (0..bytes / 8).map(|i| i as u64).collect();
    group.bench_function("stream_read_same_bytes", |b| {
        b.iter(|| black_box(&words).iter().fold(0u64, |acc, &w| acc.wrapping_add(w)))
    });
    group.finish();
}

/// Four rewards on a 100 x 100 grid (30,000 pairs): one solve each, and one shared pass
/// ([`LaneSolver`], the same bits), per four solves.
fn lanes(c: &mut Criterion) {
    let mdp = evoi_testkit::north_grid(100, 100, 0.05);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let rewards: Vec<Reward> = (0..LANES).map(|_| evoi_testkit::random_reward(&mut rng, &mdp)).collect();
    let mut group = c.benchmark_group("grid_100x100_four_rewards");
    let mut one = Solution::empty();
    group.bench_function("one_solve_each", |b| {
        b.iter(|| rewards.iter().map(|r| solve_into(&mdp, black_box(r), &mut one).unwrap()).sum::<f64>())
    });
    let (mut solver, mut out) = (LaneSolver::new(), Vec::new());
    group.bench_function("one_pass", |b| {
        b.iter(|| solver.solve_into(&mdp, black_box(&rewards), &mut out).unwrap())
    });
    group.finish();
}

criterion_group!(benches, grid, large, lanes);
criterion_main!(benches);
