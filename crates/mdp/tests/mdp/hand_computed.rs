//! Small models whose optimal values, policies and occupancy measures were worked out by hand.

use evoi_lp::{SolveStatus, SolverOptions};
use evoi_mdp::{
    ActionId, Criterion, Mdp, MdpBuilder, Policy, Reward, StateId, StochasticPolicy, evaluate, occupancy,
    solve, solve_lp, state_values,
};

const A0: ActionId = ActionId::new(0);
const A1: ActionId = ActionId::new(1);
const A2: ActionId = ActionId::new(2);

fn s(i: u32) -> StateId {
    StateId::new(i)
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * b.abs().max(1.0)
}

/// s0 --a0 (r 1)--> s1 --a0 (r 2.5)--> end; s0 --a1 (r `quit`)--> end; s1 --a1 (r 0)--> end.
fn chain(quit: f64) -> (Mdp, Reward) {
    let mut b = MdpBuilder::new(3, 2);
    b.transition(s(0), A0, &[(s(1), 1.0)])
        .transition(s(0), A1, &[(s(2), 1.0)])
        .transition(s(1), A0, &[(s(2), 1.0)])
        .transition(s(1), A1, &[(s(2), 1.0)])
        .terminal(s(2))
        .start(s(0));
    let mdp = b.build().unwrap();
    let reward = Reward::new(&mdp, vec![1.0, quit, 2.5, 0.0, 0.0, 0.0]).unwrap();
    (mdp, reward)
}

#[test]
fn two_state_chain() {
    let (mdp, reward) = chain(3.0);
    assert!(mdp.topological_order().is_some());
    let sol = solve(&mdp, &reward).unwrap();
    // V(s1) = 2.5; Q(s0, a0) = 1 + 2.5 = 3.5 > Q(s0, a1) = 3.
    assert_eq!(sol.values, vec![3.5, 2.5, 0.0]);
    assert_eq!(sol.policy.actions()[..2], [A0, A0]);
    let x = occupancy(&mdp, &sol.policy).unwrap();
    assert_eq!(x.values(), &[1.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    let lp = solve_lp(&mdp, &reward, &SolverOptions::default()).unwrap();
    assert_eq!(lp.status, SolveStatus::Optimal);
    assert!(close(lp.objective.unwrap(), 3.5));
    assert_eq!(lp.policy.unwrap().actions()[..2], [A0, A0]);
}

#[test]
fn exact_tie_goes_to_the_lowest_action() {
    // Q(s0, a0) = 3.5 = Q(s0, a1).
    let (mdp, reward) = chain(3.5);
    assert_eq!(solve(&mdp, &reward).unwrap().policy.action(s(0)), A0);
    // A tie up to float noise is still a tie: 3.5 * (1 + 1e-13).
    let (mdp, reward) = chain(3.5 * (1.0 + 1e-13));
    assert_eq!(solve(&mdp, &reward).unwrap().policy.action(s(0)), A0);
    // A clear improvement wins.
    let (mdp, reward) = chain(3.6);
    assert_eq!(solve(&mdp, &reward).unwrap().policy.action(s(0)), A1);
}

#[test]
fn three_by_three_noisy_grid() {
    // Start (1, 0) with reward 0.5; row 1 rewards 5, 1, 3; row 2 terminal. With noise 0.3 each
    // of the three moves happens with 0.1 extra: Q(NW) = 0.5 + 0.7 * 5 + 0.1 * 9 = 4.9,
    // Q(N) = 0.5 + 0.7 + 0.9 = 2.1, Q(NE) = 0.5 + 2.1 + 0.9 = 3.5.
    let mdp = evoi_testkit::north_grid(3, 3, 0.3);
    let mut cells = vec![0.0; 9];
    cells[1] = 0.5;
    cells[3..6].copy_from_slice(&[5.0, 1.0, 3.0]);
    let reward = Reward::from_state_values(&mdp, &cells).unwrap();
    let sol = solve(&mdp, &reward).unwrap();
    assert_eq!(sol.policy.action(s(1)), A2);
    assert!(close(sol.start_value(&mdp), 4.9));
    // Every policy visits the start once and exactly one cell of row 1.
    let x = occupancy(&mdp, &sol.policy).unwrap();
    let visits = x.state_visits(&mdp);
    assert!(close(visits[1], 1.0));
    assert!(close(visits[3], 0.8) && close(visits[4], 0.1) && close(visits[5], 0.1), "{visits:?}");
    let n = Policy::new(&mdp, vec![A0; 9]).unwrap();
    assert!(close(evaluate(&mdp, &n, &reward).unwrap(), 2.1));
    let uniform = StochasticPolicy::uniform(&mdp);
    assert!(close(evaluate(&mdp, &uniform, &reward).unwrap(), 0.5 + 3.0));
    let lp = solve_lp(&mdp, &reward, &SolverOptions::default()).unwrap();
    assert!(close(lp.objective.unwrap(), 4.9));
    assert_eq!(lp.policy.unwrap().action(s(1)), A2);
}

#[test]
fn discounted_loop() {
    // s0: a0 stays with reward 1, a1 moves to s1 with reward 0; s1 stays with reward 2.
    // gamma 0.9: V(s1) = 20, Q(s0, a1) = 18 > 1 / (1 - 0.9) = 10.
    let mut b = MdpBuilder::new(2, 2);
    b.transition(s(0), A0, &[(s(0), 1.0)])
        .transition(s(0), A1, &[(s(1), 1.0)])
        .transition(s(1), A0, &[(s(1), 1.0)])
        .transition(s(1), A1, &[(s(1), 1.0)])
        .start(s(0))
        .criterion(Criterion::Discounted(0.9));
    let mdp = b.build().unwrap();
    assert!(mdp.topological_order().is_none());
    let reward = Reward::new(&mdp, vec![1.0, 0.0, 2.0, 2.0]).unwrap();
    let sol = solve(&mdp, &reward).unwrap();
    assert!(close(sol.values[0], 18.0) && close(sol.values[1], 20.0), "{:?}", sol.values);
    assert_eq!(sol.policy.actions(), &[A1, A0]);
    let x = occupancy(&mdp, &sol.policy).unwrap();
    // x(s1, a0) = sum_{t >= 1} 0.9^t = 9.
    assert!(close(x.values()[1], 1.0) && close(x.values()[2], 9.0), "{:?}", x.values());
    let stay = Policy::new(&mdp, vec![A0, A0]).unwrap();
    assert!(close(state_values(&mdp, &stay, &reward).unwrap()[0], 10.0));
    let lp = solve_lp(&mdp, &reward, &SolverOptions::default()).unwrap();
    assert!(close(lp.objective.unwrap(), 18.0));
}

#[test]
fn cyclic_episodic_self_loop() {
    // s0: a0 earns 1 and ends with probability 0.5 (else stays), a1 earns 1.5 and ends.
    // V = 1 + 0.5 V gives 2 > 1.5.
    let mut b = MdpBuilder::new(2, 2);
    b.transition(s(0), A0, &[(s(0), 0.5), (s(1), 0.5)])
        .transition(s(0), A1, &[(s(1), 1.0)])
        .terminal(s(1))
        .start(s(0));
    let mdp = b.build().unwrap();
    assert!(mdp.topological_order().is_none());
    let reward = Reward::new(&mdp, vec![1.0, 1.5, 0.0, 0.0]).unwrap();
    let sol = solve(&mdp, &reward).unwrap();
    assert!(close(sol.values[0], 2.0));
    assert_eq!(sol.policy.action(s(0)), A0);
    assert!(close(occupancy(&mdp, &sol.policy).unwrap().values()[0], 2.0));
    let lp = solve_lp(&mdp, &reward, &SolverOptions::default()).unwrap();
    assert!(close(lp.objective.unwrap(), 2.0));
}

#[test]
fn finite_horizon_is_non_stationary() {
    // s0 --a0 (r 1)--> s0, s0 --a1 (r 0)--> s1, s1 --any (r 3)--> s1. Horizon 1: a0 (value 1);
    // horizon 2: a1 then 3 (value 3); horizon 3: a1 then 3 + 3 (value 6).
    let build = |h| {
        let mut b = MdpBuilder::new(2, 2);
        b.transition(s(0), A0, &[(s(0), 1.0)])
            .transition(s(0), A1, &[(s(1), 1.0)])
            .transition(s(1), A0, &[(s(1), 1.0)])
            .transition(s(1), A1, &[(s(1), 1.0)])
            .start(s(0))
            .criterion(Criterion::FiniteHorizon(h));
        b.build().unwrap()
    };
    for (h, expected, first) in [(1, 1.0, A0), (2, 3.0, A1), (3, 6.0, A1)] {
        let mdp = build(h);
        assert_eq!(mdp.num_states(), 2 * (h + 1));
        let reward = Reward::new(&mdp, vec![1.0, 0.0, 3.0, 3.0]).unwrap();
        let sol = solve(&mdp, &reward).unwrap();
        assert!(close(sol.start_value(&mdp), expected), "h = {h}: {}", sol.start_value(&mdp));
        assert_eq!(sol.policy.action(s(0)), first);
        // The last decision of state s0 (layer h - 1) is a0: one more reward of 1 beats 0.
        assert_eq!(sol.policy.action(s(2 * (h as u32 - 1))), A0);
        assert_eq!(mdp.layer_of(s(2 * h as u32 + 1)), Some((h, s(1))));
        let lp = solve_lp(&mdp, &reward, &SolverOptions::default()).unwrap();
        assert!(close(lp.objective.unwrap(), expected));
    }
}

/// Ties are relative to the reward's scale: a reward scaled by 1e-12 (or 1e12) gives the same
/// policy and values scaled by the same factor, where an absolute tolerance would call every
/// action of the tiny reward tied.
#[test]
fn solutions_scale_with_the_reward() {
    // One decision between two actions worth 1.0 and 1.5, then a terminal state.
    let mut b = MdpBuilder::new(2, 2);
    b.transition(StateId::new(0), ActionId::new(0), &[(StateId::new(1), 1.0)])
        .transition(StateId::new(0), ActionId::new(1), &[(StateId::new(1), 1.0)])
        .terminal(StateId::new(1))
        .start(StateId::new(0));
    let mdp = b.build().unwrap();
    // Rewards past 1e150 are refused: sums of them would overflow.
    let e = Reward::new(&mdp, vec![1e300, 0.0, 0.0, 0.0]).unwrap_err();
    assert!(matches!(e, evoi_mdp::MdpError::RewardTooLarge { .. }), "{e}");
    for scale in [1e-300, 1e-12, 1.0, 1e12, 1e150 / 1.5] {
        let reward = Reward::new(&mdp, vec![1.0 * scale, 1.5 * scale, 0.0, 0.0]).unwrap();
        assert_eq!(reward.scale(), 1.5 * scale);
        let solution = solve(&mdp, &reward).unwrap();
        assert_eq!(solution.policy.action(StateId::new(0)), ActionId::new(1), "scale {scale}");
        assert_eq!(solution.values[0], 1.5 * scale);
    }
}
