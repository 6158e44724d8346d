//! The candidate optima's values: for linear rewards they are kept as feature expectations and
//! recomputed when asked for, and must be the same bits as evaluating each optimum directly.

use evoi_mdp::{Features, RewardSet};
use evoi_query::{Belief, Planner, RewardUncertainMdp};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

proptest! {
    #![proptest_config(evoi_testkit::proptest_config(48))]

    #[test]
    fn distinct_optima_values_are_the_bits_of_evaluating_them(seed in any::<u64>()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (states, actions) = (rng.random_range(3..20), rng.random_range(2..4));
        let mdp = evoi_testkit::random_acyclic(&mut rng, states, actions, 2, 1);
        let (d, n) = (rng.random_range(1..6), rng.random_range(1..30));
        let entries: Vec<(usize, usize, f64)> = (0..rng.random_range(1..3 * mdp.num_pairs()))
            .map(|_| (rng.random_range(0..mdp.num_pairs()), rng.random_range(0..d), rng.random_range(-2.0..2.0)))
            .collect();
        let weights: Vec<Vec<f64>> = (0..n).map(|_| (0..d).map(|_| rng.random_range(-3.0..3.0)).collect()).collect();
        let features = Features::new(&mdp, d, false, &entries).unwrap();
        let rewards = RewardSet::linear(&mdp, features, &weights).unwrap();
        let model = RewardUncertainMdp::from_set(mdp, rewards, Belief::uniform(n).unwrap()).unwrap();
        let optima = model.candidate_optima().unwrap();
        for i in 0..optima.num_distinct() {
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            let policy = optima.distinct_policy(i);
            prop_assert_eq!(bits(&optima.values_of_distinct(i).unwrap()), bits(&model.values(&policy).unwrap()));
        }
        let mut planner = Planner::new(&model);
        for r in 0..n {
            prop_assert_eq!(optima.policy(r), optima.distinct_policy(optima.distinct_of(r)));
            // The policy unpacked is the one candidate r's own solve gives.
            planner.solve_one(r, 1.0).unwrap();
            prop_assert_eq!(&optima.policy(r), &planner.solution().policy);
        }
    }
}
