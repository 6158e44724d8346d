//! `PolicyPack`: every policy comes back as it was pushed, at any number of actions, reads in
//! place as it was, and policies of another model are refused.

use evoi_mdp::{ActionId, MdpError, Policy, PolicyPack, sample_trajectory, state_marginals};
use evoi_testkit::random_discounted;
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

proptest! {
    #![proptest_config(evoi_testkit::proptest_config(64))]

    #[test]
    fn policies_come_back_as_pushed(seed in any::<u64>()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let actions = [1, 2, 3, 4, 5, 16, 17, 255, 256, 257, 1000][rng.random_range(0..11usize)];
        let states = rng.random_range(1..150);
        let mdp = random_discounted(&mut rng, states, actions, 1, 0.9);
        let mut pack = PolicyPack::new(&mdp);
        let policies: Vec<Policy> = (0..rng.random_range(1..6))
            .map(|_| {
                let a = (0..states).map(|_| ActionId::new(rng.random_range(0..actions as u32))).collect();
                Policy::new(&mdp, a).unwrap()
            })
            .collect();
        for (i, p) in policies.iter().enumerate() {
            let words = pack.pack(p).unwrap();
            prop_assert_eq!(pack.push_packed(&words).unwrap(), i);
            prop_assert_eq!(pack.packed(i), words.as_slice());
        }
        prop_assert_eq!(pack.len(), policies.len());
        for (i, p) in policies.iter().enumerate() {
            prop_assert_eq!(&pack.get(i), p);
            // Read in place, each action is the policy's, and trajectories and marginals are
            // the unpacked policy's bit for bit.
            for s in mdp.states() {
                prop_assert_eq!(pack.action(i, s), p.action(s));
            }
            let start = evoi_mdp::StateId::new(rng.random_range(0..states as u32));
            let (mut a, mut b) = (ChaCha8Rng::seed_from_u64(seed), ChaCha8Rng::seed_from_u64(seed));
            prop_assert_eq!(
                sample_trajectory(&mdp, pack.view(i), start, 5, &mut a).unwrap(),
                sample_trajectory(&mdp, p, start, 5, &mut b).unwrap()
            );
            let bits = |m: Vec<Vec<(evoi_mdp::StateId, f64)>>| -> Vec<Vec<(usize, u64)>> {
                m.into_iter().map(|step| step.into_iter().map(|(s, q)| (s.index(), q.to_bits())).collect()).collect()
            };
            prop_assert_eq!(
                bits(state_marginals(&mdp, pack.view(i), start, 3).unwrap()),
                bits(state_marginals(&mdp, p, start, 3).unwrap())
            );
        }
        // An index past the pack is an error, not a panic.
        prop_assert!(
            matches!(
                state_marginals(&mdp, pack.view(policies.len()), evoi_mdp::StateId::new(0), 2),
                Err(MdpError::PolicyIndex { .. })
            ),
            "an index past the pack"
        );
        // Bits per state: the fewest that hold every action, a power of two.
        prop_assert!(pack.bits().is_power_of_two() && (actions as u64) <= 1u64 << pack.bits());
        prop_assert!(pack.bits() == 1 || (actions as u64) > 1u64 << (pack.bits() / 2));
    }
}

#[test]
fn a_policy_of_another_model_is_refused() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let small = random_discounted(&mut rng, 4, 3, 1, 0.9);
    let large = random_discounted(&mut rng, 5, 8, 1, 0.9);
    let mut pack = PolicyPack::new(&small);
    let wrong_length = Policy::first_action(&large);
    assert!(matches!(pack.pack(&wrong_length), Err(MdpError::Length { .. })));
    // Four states as the small model has, but an action it does not.
    let wide = random_discounted(&mut rng, 4, 8, 1, 0.9);
    let out_of_range = Policy::new(&wide, vec![ActionId::new(7); 4]).unwrap();
    assert!(matches!(pack.pack(&out_of_range), Err(MdpError::ActionOutOfRange { action: 7, .. })));
    let words = pack.pack(&Policy::new(&small, vec![ActionId::new(2); 4]).unwrap()).unwrap();
    assert!(matches!(pack.push_packed(&[words[0], 0]), Err(MdpError::Length { .. })));
    assert!(pack.is_empty());
}
