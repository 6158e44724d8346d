//! The model's fingerprint: linear rewards are hashed as stored (features and weights), so a
//! change of one weight or one feature entry changes it; the fingerprint earlier versions wrote
//! for linear rewards (over every candidate's reward on every pair, the same as for the dense
//! form of the same rewards) is still recognised; another model's is not.

use evoi_mdp::{Features, Mdp, Reward, RewardSet};
use evoi_query::{Belief, RewardUncertainMdp};
use evoi_testkit::random_acyclic;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn linear(mdp: &Mdp, entries: &[(usize, usize, f64)], weights: &[Vec<f64>]) -> RewardUncertainMdp {
    let features = Features::new(mdp, 3, false, entries).unwrap();
    let set = RewardSet::linear(mdp, features, weights).unwrap();
    RewardUncertainMdp::from_set(mdp.clone(), set, Belief::uniform(weights.len()).unwrap()).unwrap()
}

#[test]
fn linear_rewards_are_fingerprinted_as_stored_and_old_fingerprints_still_match() {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let mdp = random_acyclic(&mut rng, 40, 2, 2, 2);
    let entries: Vec<(usize, usize, f64)> = (0..30)
        .map(|_| (rng.random_range(0..mdp.num_pairs()), rng.random_range(0..3), rng.random_range(-1.0..1.0)))
        .collect();
    let weights: Vec<Vec<f64>> =
        (0..4).map(|_| (0..3).map(|_| rng.random_range(-2.0..2.0)).collect()).collect();
    let model = linear(&mdp, &entries, &weights);
    // The same rewards in the dense form: their fingerprint is the one earlier versions wrote
    // for the linear model, which it still accepts.
    let dense_rewards: Vec<Reward> = (0..4).map(|j| model.rewards().reward(j)).collect();
    let dense = RewardUncertainMdp::new(mdp.clone(), &dense_rewards, Belief::uniform(4).unwrap()).unwrap();
    assert_ne!(dense.digest(), model.digest(), "the linear form is hashed as stored");
    assert!(model.has_digest(model.digest()));
    assert!(model.has_digest(dense.digest()), "an earlier version's fingerprint of the same model");
    assert!(dense.has_digest(dense.digest()) && !dense.has_digest(model.digest()));
    assert_eq!(model.digest().len(), 16);
    // One weight one ulp off, one feature entry changed: other models.
    let mut nudged = weights.clone();
    nudged[2][1] = f64::from_bits(nudged[2][1].to_bits() + 1);
    let other = linear(&mdp, &entries, &nudged);
    assert_ne!(other.digest(), model.digest());
    assert!(!model.has_digest(other.digest()));
    let mut moved = entries.clone();
    moved[5].2 += 0.5;
    assert_ne!(linear(&mdp, &moved, &weights).digest(), model.digest());
    // The same model built again: the same fingerprint.
    assert_eq!(linear(&mdp, &entries, &weights).digest(), model.digest());
}
