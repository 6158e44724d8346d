//! Every validation error of the crate, triggered by a bad input that names it.

use evoi_mdp::{
    ActionId, Criterion, MdpBuilder, MdpError, Policy, Reward, RewardSet, StateId, StochasticPolicy,
    occupancy, solve, trajectory_distribution,
};

const A0: ActionId = ActionId::new(0);
const A1: ActionId = ActionId::new(1);

fn s(i: u32) -> StateId {
    StateId::new(i)
}

/// A valid two-state model: s0 moves to the terminal s1 under both actions.
fn base() -> MdpBuilder {
    let mut b = MdpBuilder::new(2, 2);
    b.transition(s(0), A0, &[(s(1), 1.0)]).transition(s(0), A1, &[(s(1), 1.0)]).terminal(s(1)).start(s(0));
    b
}

#[test]
fn base_model_is_valid() {
    assert!(base().build().is_ok());
}

#[test]
fn empty_model() {
    assert_eq!(MdpBuilder::new(0, 3).build(), Err(MdpError::Empty { states: 0, actions: 3 }));
    assert!(matches!(MdpBuilder::new(3, 0).build(), Err(MdpError::Empty { .. })));
}

#[test]
fn negative_probability_names_state_action_and_value() {
    let mut b = base();
    b.transition(s(0), A1, &[(s(1), 1.5), (s(0), -0.5)]);
    let err = b.build().unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, MdpError::BadProbability { value, .. } if value == 1.5), "{err:?}");
    assert!(msg.contains("state 0") && msg.contains("action 1"), "{msg}");
}

#[test]
fn probabilities_not_summing_to_one() {
    let mut b = base();
    b.transition(s(0), A0, &[(s(1), 0.6), (s(0), 0.3)]);
    let err = b.build().unwrap_err();
    assert!(matches!(err, MdpError::NotNormalised { sum, .. } if (sum - 0.9).abs() < 1e-12), "{err:?}");
    // Within the 1e-9 tolerance is accepted.
    let mut b = base();
    b.transition(s(0), A0, &[(s(1), 1.0 - 5e-10)]);
    assert!(b.build().is_ok());
}

#[test]
fn nan_and_infinite_probabilities() {
    for bad in [f64::NAN, f64::INFINITY] {
        let mut b = base();
        b.transition(s(0), A0, &[(s(1), bad)]);
        assert!(matches!(b.build(), Err(MdpError::BadProbability { .. })));
    }
}

#[test]
fn indices_out_of_range() {
    let mut b = base();
    b.transition(s(5), A0, &[(s(1), 1.0)]);
    assert!(matches!(b.build(), Err(MdpError::StateOutOfRange { state: 5, .. })));
    let mut b = base();
    b.transition(s(0), ActionId::new(2), &[(s(1), 1.0)]);
    assert!(matches!(b.build(), Err(MdpError::ActionOutOfRange { action: 2, .. })));
    let mut b = base();
    b.transition(s(0), A0, &[(s(9), 1.0)]);
    assert!(matches!(b.build(), Err(MdpError::StateOutOfRange { state: 9, .. })));
    let mut b = base();
    b.terminal(s(4));
    assert!(matches!(b.build(), Err(MdpError::StateOutOfRange { state: 4, .. })));
}

#[test]
fn bad_start() {
    let mut b = base();
    b.start(s(2));
    assert!(matches!(b.build(), Err(MdpError::StateOutOfRange { state: 2, .. })));
    let mut b = base();
    b.start_distribution(&[(s(0), 0.5), (s(1), 0.4)]);
    assert!(matches!(b.build(), Err(MdpError::NotNormalised { .. })));
    let mut b = MdpBuilder::new(2, 2);
    b.transition(s(0), A0, &[(s(1), 1.0)]).transition(s(0), A1, &[(s(1), 1.0)]).terminal(s(1));
    assert_eq!(b.build(), Err(MdpError::MissingStart));
}

#[test]
fn missing_and_extra_rows() {
    let mut b = MdpBuilder::new(2, 2);
    b.transition(s(0), A0, &[(s(1), 1.0)]).terminal(s(1)).start(s(0));
    assert_eq!(b.build(), Err(MdpError::MissingTransition { state: s(0), action: A1 }));
    let mut b = base();
    b.transition(s(1), A0, &[(s(1), 1.0)]);
    assert_eq!(b.build(), Err(MdpError::TransitionFromTerminal { state: s(1), action: A0 }));
}

#[test]
fn discount_outside_unit_interval() {
    for gamma in [0.0, -0.5, 1.5, f64::NAN] {
        let mut b = base();
        b.criterion(Criterion::Discounted(gamma));
        assert!(matches!(b.build(), Err(MdpError::BadDiscount { .. })), "gamma {gamma}");
    }
    let mut b = base();
    b.criterion(Criterion::Discounted(1.0));
    assert_eq!(b.build().unwrap().criterion(), Criterion::Episodic);
    let mut b = base();
    b.criterion(Criterion::FiniteHorizon(0));
    assert_eq!(b.build(), Err(MdpError::ZeroHorizon));
}

#[test]
fn undiscounted_model_with_a_non_terminating_policy() {
    // s0 --a1--> s0 forever is possible; a0 terminates.
    let mut b = MdpBuilder::new(3, 2);
    b.transition(s(0), A0, &[(s(2), 1.0)])
        .transition(s(0), A1, &[(s(1), 1.0)])
        .transition(s(1), A0, &[(s(0), 1.0)])
        .transition(s(1), A1, &[(s(2), 1.0)])
        .terminal(s(2))
        .start(s(0));
    assert_eq!(b.build(), Err(MdpError::Improper { state: s(0), action: A1 }));
    // The same model is fine when discounted or with a horizon.
    b.criterion(Criterion::Discounted(0.95));
    assert!(b.build().is_ok());
    b.criterion(Criterion::FiniteHorizon(4));
    assert!(b.build().is_ok());
    // A loop left with positive probability under every action is proper.
    let mut b = MdpBuilder::new(2, 1);
    b.transition(s(0), A0, &[(s(0), 0.9), (s(1), 0.1)]).terminal(s(1)).start(s(0));
    assert!(b.build().is_ok());
}

#[test]
fn rewards_and_policies_of_the_wrong_shape() {
    let mdp = base().build().unwrap();
    assert_eq!(
        Reward::new(&mdp, vec![0.0; 3]),
        Err(MdpError::Length { what: "reward", got: 3, expected: 4 })
    );
    assert!(matches!(Reward::new(&mdp, vec![0.0, f64::NAN, 0.0, 0.0]), Err(MdpError::NotFinite { .. })));
    assert!(matches!(
        Reward::from_state_values(&mdp, &[f64::INFINITY, 0.0]),
        Err(MdpError::NotFinite { .. })
    ));
    assert!(matches!(Policy::new(&mdp, vec![A0]), Err(MdpError::Length { .. })));
    assert!(matches!(Policy::new(&mdp, vec![ActionId::new(3), A0]), Err(MdpError::ActionOutOfRange { .. })));
    assert!(matches!(
        StochasticPolicy::new(&mdp, vec![0.5, 0.6, 0.0, 0.0]),
        Err(MdpError::NotNormalised { .. })
    ));
    assert!(matches!(
        StochasticPolicy::new(&mdp, vec![1.5, -0.5, 0.0, 0.0]),
        Err(MdpError::BadProbability { .. })
    ));
    assert!(matches!(RewardSet::new(&mdp, &[]), Err(MdpError::Length { .. })));
    let other = MdpBuilder::new(3, 2);
    let mut other = other;
    other
        .transition(s(0), A0, &[(s(2), 1.0)])
        .transition(s(0), A1, &[(s(2), 1.0)])
        .transition(s(1), A0, &[(s(2), 1.0)])
        .transition(s(1), A1, &[(s(2), 1.0)])
        .terminal(s(2))
        .start(s(0));
    let other = other.build().unwrap();
    let foreign = Reward::new(&other, vec![0.0; 6]).unwrap();
    assert!(matches!(solve(&mdp, &foreign), Err(MdpError::Length { .. })));
    let foreign_policy = Policy::first_action(&other);
    assert!(matches!(occupancy(&mdp, &foreign_policy), Err(MdpError::Length { .. })));
    let set = RewardSet::new(&mdp, &[Reward::new(&mdp, vec![1.0; 4]).unwrap()]).unwrap();
    assert!(matches!(set.weighted_sum(&[0.5, 0.5]), Err(MdpError::Length { .. })));
    assert!(matches!(set.weighted_sum(&[f64::NAN]), Err(MdpError::NotFinite { .. })));
}

#[test]
fn trajectory_cap_and_bad_start() {
    let mdp = evoi_testkit::north_grid(5, 30, 0.05);
    let policy = Policy::first_action(&mdp);
    // 3 successors per step in the interior: 3^4 = 81 paths, more than 50.
    assert_eq!(
        trajectory_distribution(&mdp, &policy, s(2), 4, 50),
        Err(MdpError::TrajectoryCap { steps: 4, cap: 50 })
    );
    assert!(trajectory_distribution(&mdp, &policy, s(2), 4, 81).is_ok());
    assert!(matches!(
        trajectory_distribution(&mdp, &policy, s(1000), 4, 100),
        Err(MdpError::StateOutOfRange { state: 1000, .. })
    ));
}

#[test]
fn errors_are_send_and_sync() {
    fn check<T: Send + Sync + std::error::Error + 'static>() {}
    check::<MdpError>();
}

#[test]
fn models_too_large_are_errors_not_aborts() {
    // A horizon whose unrolled model cannot be indexed with u32.
    let mut b = MdpBuilder::new(2, 2);
    b.transition(s(0), A0, &[(s(1), 1.0)])
        .transition(s(0), A1, &[(s(1), 1.0)])
        .transition(s(1), A0, &[(s(0), 1.0)])
        .transition(s(1), A1, &[(s(0), 1.0)])
        .start(s(0))
        .criterion(Criterion::FiniteHorizon(usize::MAX / 4));
    assert!(matches!(b.build(), Err(MdpError::TooLarge { .. })));
    // A cyclic model (a ring) past the budget of cyclic models is refused when built.
    let n = evoi_mdp::MAX_CYCLIC_STATES + 1;
    let mut b = MdpBuilder::new(n, 1);
    for i in 0..n {
        b.transition(s(i as u32), A0, &[(s(((i + 1) % n) as u32), 1.0)]);
    }
    b.start(s(0)).criterion(Criterion::Discounted(0.9));
    assert!(matches!(b.build(), Err(MdpError::TooLargeCyclic { states, .. }) if states == n));
}

#[test]
fn walks_check_the_actions_of_the_states_they_visit() {
    // A policy of a three-action model used on the two-action base: its action 2 at s0 is
    // refused by each walk, which checks the states it visits rather than the whole policy.
    let mut b = MdpBuilder::new(2, 3);
    for a in 0..3 {
        b.transition(s(0), ActionId::new(a), &[(s(1), 1.0)]);
    }
    b.terminal(s(1)).start(s(0));
    let wide = b.build().unwrap();
    let policy = Policy::new(&wide, vec![ActionId::new(2), A0]).unwrap();
    let mdp = base().build().unwrap();
    let out_of_range = |e: MdpError| matches!(e, MdpError::ActionOutOfRange { action: 2, .. });
    assert!(out_of_range(evoi_mdp::state_marginals(&mdp, &policy, s(0), 2).unwrap_err()));
    assert!(out_of_range(trajectory_distribution(&mdp, &policy, s(0), 2, 10).unwrap_err()));
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(0);
    assert!(out_of_range(evoi_mdp::sample_trajectory(&mdp, &policy, s(0), 2, &mut rng).unwrap_err()));
    // From the terminal state nothing is visited that acts.
    assert!(evoi_mdp::state_marginals(&mdp, &policy, s(1), 2).is_ok());
}
