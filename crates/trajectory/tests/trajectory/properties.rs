//! Trajectory queries on seeded random rock instances: EVOI between 0 and the optimal policy
//! query's (Theorem 1), thread-count independence, and exact expected distances against
//! enumeration and Monte Carlo.

use evoi_mdp::{StateDistance, sample_trajectory, trajectory_distribution};
use evoi_policy_query::optimal;
use evoi_query::QuerySize;
use evoi_rock::{RewardSetting, RockConfig};
use evoi_trajectory::{
    TrajectoryContext, TrajectoryOptions, TrajectoryResult, belief_change, disagreement, expected_distance,
    query_projection, random_query,
};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn small_rock(seed: u64) -> (evoi_rock::RockInstance, usize) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = rng.random_range(2..=5);
    let setting = RewardSetting::ALL[rng.random_range(0..3)];
    let config = RockConfig { height: rng.random_range(6..12), ..RockConfig::paper(n, setting) };
    let k = rng.random_range(2..=n);
    (config.generate(seed).unwrap(), k)
}

type Method = fn(
    &TrajectoryContext<'_>,
    &evoi_query::Belief,
    QuerySize,
    &TrajectoryOptions,
) -> Result<TrajectoryResult, evoi_trajectory::TrajectoryError>;

const METHODS: [(&str, Method); 4] = [
    ("query-projection", query_projection),
    ("belief-change", belief_change),
    ("disagreement", disagreement),
    ("random", random_query),
];

proptest! {
    #![proptest_config(evoi_testkit::proptest_config(16))]

    #[test]
    fn evoi_lies_between_zero_and_the_optimal_policy_query(seed in any::<u64>()) {
        let (inst, k) = small_rock(seed);
        let n = inst.model.num_candidates();
        let size = QuerySize::new(k, n).unwrap();
        let best = optimal(&inst.model, inst.model.prior(), size).unwrap().query.evoi;
        let options = TrajectoryOptions { seed, ..TrajectoryOptions::default() };
        let context = TrajectoryContext::new(&inst.model, &inst.geometry, 4).unwrap();
        for (name, method) in METHODS {
            let r = method(&context, inst.model.prior(), size, &options).unwrap();
            prop_assert!(r.evoi >= -1e-9, "{} EVOI {} < 0", name, r.evoi);
            prop_assert!(r.evoi <= best + 1e-9, "{} EVOI {} above the optimal policy query's {}", name, r.evoi, best);
            prop_assert!(r.query.trajectories.len() <= k && !r.query.trajectories.is_empty());
            prop_assert!(r.query.trajectories.iter().all(|t| t.start() == r.query.start && t.len() == context.length()));
        }
    }
}

#[test]
fn one_thread_and_two_give_identical_queries() {
    let inst = RockConfig::paper(5, RewardSetting::HalfTwo).generate(17).unwrap();
    let size = QuerySize::new(3, 5).unwrap();
    let options = TrajectoryOptions { seed: 9, ..TrajectoryOptions::default() };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            METHODS
                .iter()
                .map(|(_, m)| {
                    let context = TrajectoryContext::new(&inst.model, &inst.geometry, 4).unwrap();
                    let r = m(&context, inst.model.prior(), size, &options).unwrap();
                    (r.query, r.evoi.to_bits(), r.heuristic.map(f64::to_bits))
                })
                .collect::<Vec<_>>()
        })
    };
    assert_eq!(run(1), run(2));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]

    /// The marginals a context keeps once per distinct sequence (optima that act alike near the
    /// start share theirs) are each candidate's own, bit for bit, at every start state.
    #[test]
    fn grouped_marginals_are_each_candidates_own(seed in any::<u64>()) {
        let (inst, _) = small_rock(seed);
        let model = &inst.model;
        let context = TrajectoryContext::new(model, &inst.geometry, 3).unwrap();
        for &start in context.start_states() {
            let marginals = context.marginals(start).unwrap();
            for (r, &policy) in context.optimal_policies().iter().enumerate() {
                let own = evoi_mdp::state_marginals(model.mdp(), policy, start, 3).unwrap();
                let bits = |m: &Vec<Vec<(evoi_mdp::StateId, f64)>>| -> Vec<Vec<(usize, u64)>> {
                    m.iter().map(|step| step.iter().map(|&(s, p)| (s.index(), p.to_bits())).collect()).collect()
                };
                prop_assert_eq!(bits(marginals.of(r)), bits(&own), "start {} candidate {}", start.index(), r);
            }
        }
    }
}

/// Optima that act alike near a start share their marginals: on the paper's rock instance some
/// start state keeps fewer sequences than there are distinct optima.
#[test]
fn optima_that_act_alike_near_a_start_share_marginals() {
    let inst = RockConfig::paper(6, RewardSetting::OneFive).generate(3).unwrap();
    let context = TrajectoryContext::new(&inst.model, &inst.geometry, 3).unwrap();
    let distinct = inst.model.candidate_optima().unwrap().num_distinct();
    let shared = context
        .start_states()
        .iter()
        .filter(|&&s| context.marginals(s).unwrap().num_distinct() < distinct)
        .count();
    assert!(distinct > 1 && shared > 0, "{distinct} distinct optima, shared at {shared} starts");
    // A start state the model does not have is an error, not a panic.
    let past = evoi_mdp::StateId::new(inst.model.mdp().num_states() as u32);
    assert!(context.marginals(past).is_err());
}

#[test]
fn expected_distances_match_enumeration_and_monte_carlo() {
    let inst = RockConfig::paper(5, RewardSetting::One).generate(4).unwrap();
    let (model, g) = (&inst.model, &inst.geometry);
    let context = TrajectoryContext::new(model, g, 4).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for &start in context.start_states().iter().step_by(17) {
        let marginals = context.marginals(start).unwrap();
        for (r, &policy) in context.optimal_policies().iter().enumerate() {
            let u =
                sample_trajectory(model.mdp(), context.optimal_policies()[(r + 1) % 5], start, 4, &mut rng)
                    .unwrap();
            let exact = expected_distance(g, marginals.of(r), &u);
            let paths = trajectory_distribution(model.mdp(), policy, start, 4, 81).unwrap();
            let enumerated: f64 = paths.iter().map(|(t, p)| p * g.trajectory_distance(&u, t)).sum();
            assert!((exact - enumerated).abs() < 1e-12, "{exact} vs {enumerated}");
            let samples = 20_000;
            let draws: Vec<f64> = (0..samples)
                .map(|_| {
                    g.trajectory_distance(
                        &u,
                        &sample_trajectory(model.mdp(), policy, start, 4, &mut rng).unwrap(),
                    )
                })
                .collect();
            let mean = draws.iter().sum::<f64>() / samples as f64;
            let sd = (draws.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / samples as f64).sqrt();
            assert!(
                (mean - exact).abs() <= 5.0 * sd / (samples as f64).sqrt() + 1e-9,
                "MC {mean} vs exact {exact}"
            );
        }
        // The response model is a 0/1 matrix with one answer per candidate.
        let options: Vec<_> = context.optimal_policies()[..3]
            .iter()
            .map(|&p| sample_trajectory(model.mdp(), p, start, 4, &mut rng).unwrap())
            .collect();
        let responses = context.responses(&marginals, &options).unwrap();
        for r in 0..5 {
            assert_eq!(responses.row(r).iter().filter(|&&p| p == 1.0).count(), 1);
        }
    }
}
