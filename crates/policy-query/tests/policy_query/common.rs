//! Seeded random reward-uncertain models shared by the property tests.

use evoi_mdp::Reward;
use evoi_query::{Belief, RewardUncertainMdp};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// An acyclic model of `states` states and 2-3 actions with n rewards uniform in [low, 1) and
/// belief weights uniform in [0.05, 1); with `zeros`, each candidate but the first gets weight
/// 0 with probability 0.15.
pub(crate) fn random_model(
    rng: &mut ChaCha8Rng,
    n: usize,
    states: usize,
    low: f64,
    zeros: bool,
) -> RewardUncertainMdp {
    let actions = rng.random_range(2..4);
    let mdp = evoi_testkit::random_acyclic(rng, states, actions, 2, 1);
    let rewards: Vec<Reward> = (0..n)
        .map(|_| {
            Reward::new(&mdp, (0..mdp.num_pairs()).map(|_| rng.random_range(low..1.0)).collect()).unwrap()
        })
        .collect();
    let weights: Vec<f64> = (0..n)
        .map(|r| if zeros && r > 0 && rng.random_bool(0.15) { 0.0 } else { rng.random_range(0.05..1.0) })
        .collect();
    RewardUncertainMdp::new(mdp, &rewards, Belief::from_weights(weights).unwrap()).unwrap()
}
