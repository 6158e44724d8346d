//! A one-decision instance where the greedy query is provably suboptimal, two subsets tie for
//! the greedy step with different EPU, and query iteration reaches the optimum.
//!
//! Actions (= policies) x, u, b, v, a with values under candidates A, B, C (uniform prior):
//!   x = (0.7, 0.7, 0.7), u = (0, 1, 1), b = (1, 1, 0), v = (1.2, 0, 0), a = (0, 0, 1).
//! q_1 = x (mean 0.7). Step 2: Z = {A, B} gives b and Z = {B, C} gives u, both gaining 0.2;
//! EPU({x, u}) = (1.2 + 2) / 3 = 1.0667 > EPU({x, b}) = (1 + 2) / 3 = 1, so greedy takes u.
//! Greedy EUS = 0.9; the optimum {v, u} has EUS = EPU = 3.2 / 3.

use evoi_mdp::{ActionId, MdpBuilder, Policy, Reward, StateId};
use evoi_policy_query::{GreedyBackend, GreedyOptions, greedy, greedy_bound, optimal, query_iteration};
use evoi_query::{Belief, QuerySize, RewardUncertainMdp};

fn instance() -> RewardUncertainMdp {
    let (s0, end) = (StateId::new(0), StateId::new(1));
    let mut b = MdpBuilder::new(2, 5);
    for a in 0..5 {
        b.transition(s0, ActionId::new(a), &[(end, 1.0)]);
    }
    b.terminal(end).start(s0);
    let mdp = b.build().unwrap();
    let reward = |v: [f64; 5]| {
        let mut values = v.to_vec();
        values.extend([0.0; 5]);
        Reward::new(&mdp, values).unwrap()
    };
    let rewards = [
        reward([0.7, 0.0, 1.0, 1.2, 0.0]),
        reward([0.7, 1.0, 1.0, 0.0, 0.0]),
        reward([0.7, 1.0, 0.0, 0.0, 1.0]),
    ];
    RewardUncertainMdp::new(mdp, &rewards, Belief::uniform(3).unwrap()).unwrap()
}

fn action(p: &Policy) -> u32 {
    p.action(StateId::new(0)).index() as u32
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

#[test]
fn greedy_is_suboptimal_and_breaks_the_tie_by_epu() {
    let m = instance();
    let k = QuerySize::new(2, 3).unwrap();
    let g = greedy(&m, m.prior(), k, &GreedyOptions::default()).unwrap();
    assert_eq!(g.choice.backend, GreedyBackend::Enumeration);
    assert_eq!(g.query.policies.iter().map(action).collect::<Vec<_>>(), vec![0, 1], "x, then u");
    assert_eq!(g.query.subsets.iter().map(|z| z.to_mask().unwrap()).collect::<Vec<_>>(), vec![0b111, 0b110]);
    assert!(close(g.steps[0].gain, 0.7) && close(g.steps[1].gain, 0.2));
    assert!(close(g.query.eus, 0.9), "{}", g.query.eus);
    assert!(close(g.query.epu, 3.2 / 3.0), "{}", g.query.epu);
    assert!(close(g.query.evoi, 3.2 / 3.0 - 0.7));
    assert_eq!(g.query.bound, Some(greedy_bound(2)));
    assert!(close(greedy_bound(2), 0.75));

    let opt = optimal(&m, m.prior(), k).unwrap();
    assert!(close(opt.eus, 3.2 / 3.0) && close(opt.query.eus, 3.2 / 3.0) && close(opt.query.epu, 3.2 / 3.0));
    let mut actions: Vec<u32> = opt.query.policies.iter().map(action).collect();
    actions.sort();
    assert_eq!(actions, vec![1, 3], "the optimum is {{u, v}}");
    assert!(g.query.eus < opt.eus - 0.1 && g.query.eus >= greedy_bound(2) * opt.eus);

    let qi = query_iteration(&m, m.prior(), &g.query).unwrap();
    assert_eq!(qi.policies.iter().map(action).collect::<Vec<_>>(), vec![3, 1], "x is replaced by v");
    assert!(close(qi.eus, 3.2 / 3.0) && close(qi.epu, qi.eus));
}

#[test]
fn milp_backend_finds_a_step_of_the_same_gain() {
    let m = instance();
    let k = QuerySize::new(3, 3).unwrap();
    let options = GreedyOptions { backend: GreedyBackend::Milp, ..GreedyOptions::default() };
    let milp = greedy(&m, m.prior(), k, &options).unwrap();
    assert_eq!(milp.choice.backend, GreedyBackend::Milp);
    assert!(close(milp.steps[1].gain, 0.2), "{:?}", milp.steps[1]);
    assert!(milp.steps.iter().skip(1).all(|s| s.status == Some(evoi_lp::SolveStatus::Optimal)));
}
