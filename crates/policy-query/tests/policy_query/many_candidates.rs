//! Candidate sets of any size: every method that can serves 10,000 candidates, and those that
//! enumerate subsets refuse with a typed error that names the method to use instead.

use evoi_mdp::{ActionId, MdpBuilder, Reward, StateId};
use evoi_policy_query::{
    GreedyBackend, GreedyOptions, MAX_ENUMERATED_CANDIDATES, MAX_OPTIMAL_CANDIDATES, PolicyQueryError,
    SubsetTable, best_known, greedy, max_enumerated, optimal, query_iteration, sampling, sampling_pool,
};
use evoi_query::{Belief, QuerySize, RewardUncertainMdp};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// One decision among `actions` actions, then the end; candidate i values action i mod
/// `actions` at 1 + i / n and the others at 0.
fn one_decision(n: usize, actions: usize) -> RewardUncertainMdp {
    let (s0, end) = (StateId::new(0), StateId::new(1));
    let mut b = MdpBuilder::new(2, actions);
    for a in 0..actions {
        b.transition(s0, ActionId::new(a as u32), &[(end, 1.0)]);
    }
    b.terminal(end).start(s0);
    let mdp = b.build().unwrap();
    let rewards: Vec<Reward> = (0..n)
        .map(|i| {
            let mut v = vec![0.0; 2 * actions];
            v[i % actions] = 1.0 + i as f64 / n as f64;
            Reward::new(&mdp, v).unwrap()
        })
        .collect();
    RewardUncertainMdp::new(mdp, &rewards, Belief::uniform(n).unwrap()).unwrap()
}

#[test]
fn ten_thousand_candidates() {
    let n = 10_000;
    let m = one_decision(n, 4);
    let k = QuerySize::new(4, n).unwrap();
    let g = greedy(&m, m.prior(), k, &GreedyOptions::default()).unwrap();
    assert_eq!(g.choice.backend, GreedyBackend::Ascent);
    // Four actions, each best for a quarter of the candidates: asking all four tells the robot
    // everything, and the bound certifies it.
    assert_eq!(g.query.policies.len(), 4);
    let perfect: f64 = (0..n).map(|i| (1.0 + i as f64 / n as f64) / n as f64).sum();
    assert!((g.query.epu - perfect).abs() <= 1e-12 * perfect, "{} vs {perfect}", g.query.epu);
    assert!(g.query.relative_gap().unwrap() <= 1e-9);
    for (j, z) in g.query.subsets.iter().enumerate().skip(1) {
        assert_eq!(z.universe(), n);
        assert!(z.members().all(|r| r % 4 == g.query.policies[j].action(StateId::new(0)).index()));
    }
    let b = best_known(&m, m.prior(), k, &GreedyOptions::default()).unwrap();
    assert!(b.query.eus >= g.query.eus - 1e-12 && b.upper_bound() >= b.query.epu);
    let qi = query_iteration(&m, m.prior(), &g.query).unwrap();
    assert!(qi.eus >= g.query.eus - 1e-12);
    let s = sampling(&m, m.prior(), k, 20, &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
    assert!(s.evoi >= 0.0 && s.subsets.iter().all(|z| z.universe() == n && !z.is_empty()));
    // The pool variant above 63 candidates draws a coin per candidate.
    let pool = sampling_pool(&m, m.prior(), k, 20, &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
    assert!(pool.evoi >= 0.0 && pool.subsets.iter().all(|z| z.universe() == n && !z.is_empty()));
}

#[test]
fn enumerating_methods_name_their_limit_and_the_alternative() {
    let n = MAX_OPTIMAL_CANDIDATES + 1;
    let m = one_decision(n, 3);
    let k = QuerySize::new(2, n).unwrap();
    match optimal(&m, m.prior(), k).unwrap_err() {
        PolicyQueryError::TooManyCandidates { n: got, max, instead, .. } => {
            assert_eq!((got, max), (n, MAX_OPTIMAL_CANDIDATES));
            assert!(instead.contains("best-known"), "{instead}");
        }
        other => panic!("{other}"),
    }
    let m = one_decision(MAX_ENUMERATED_CANDIDATES + 1, 3);
    let err = SubsetTable::build(&m, m.prior()).unwrap_err();
    assert!(err.to_string().contains("ascent"), "{err}");
    let options = GreedyOptions { backend: GreedyBackend::Enumeration, ..GreedyOptions::default() };
    let k = QuerySize::new(2, m.num_candidates()).unwrap();
    assert!(matches!(greedy(&m, m.prior(), k, &options), Err(PolicyQueryError::TooManyCandidates { .. })));
    // Within the count but past a minute of work: 2^20 solves of 10,000 pairs are refused
    // before any is made, naming the n this model allows.
    let m = one_decision(20, 5000);
    assert_eq!(max_enumerated(m.mdp().num_pairs()), 18);
    match SubsetTable::build(&m, m.prior()).unwrap_err() {
        PolicyQueryError::TooManyCandidates { n, max, .. } => assert_eq!((n, max), (20, 18)),
        other => panic!("{other}"),
    }
}

#[test]
fn identical_candidates_give_one_option_and_no_evoi() {
    let (s0, end) = (StateId::new(0), StateId::new(1));
    let mut b = MdpBuilder::new(2, 2);
    b.transition(s0, ActionId::new(0), &[(end, 1.0)]).transition(s0, ActionId::new(1), &[(end, 1.0)]);
    b.terminal(end).start(s0);
    let mdp = b.build().unwrap();
    let r = Reward::new(&mdp, vec![1.0, 2.0, 0.0, 0.0]).unwrap();
    let m = RewardUncertainMdp::new(mdp, &[r.clone(), r.clone(), r], Belief::uniform(3).unwrap()).unwrap();
    let k = QuerySize::new(3, 3).unwrap();
    for backend in [GreedyBackend::Enumeration, GreedyBackend::Ascent, GreedyBackend::Milp] {
        let options = GreedyOptions { backend, ..GreedyOptions::default() };
        let g = greedy(&m, m.prior(), k, &options).unwrap();
        assert_eq!(g.query.policies.len(), 1, "{backend:?}: no second plan is worth asking about");
        assert_eq!(g.query.evoi, 0.0);
    }
    let b = best_known(&m, m.prior(), k, &GreedyOptions::default()).unwrap();
    assert_eq!((b.query.policies.len(), b.query.evoi), (1, 0.0));
}

#[test]
fn zero_weight_candidates_never_enter_a_subset() {
    let n = 40;
    let m = one_decision(n, 5);
    // Only candidates 0..10 have weight: the others' actions are never worth asking about.
    let belief = Belief::from_weights((0..n).map(|i| if i < 10 { 1.0 } else { 0.0 }).collect()).unwrap();
    let k = QuerySize::new(5, n).unwrap();
    let g =
        greedy(&m, &belief, k, &GreedyOptions { backend: GreedyBackend::Ascent, ..GreedyOptions::default() })
            .unwrap();
    for z in g.query.subsets.iter().skip(1) {
        assert!(z.members().all(|r| r < 10), "{:?}", z.to_vec());
    }
    assert_eq!(g.query.policies.len(), 5);
}

#[test]
fn results_scale_with_the_rewards() {
    // Every reward scaled by the same factor gives the same query, EVOI scaled by it.
    let base = one_decision(12, 3);
    let k = QuerySize::new(3, 12).unwrap();
    let reference = greedy(&base, base.prior(), k, &GreedyOptions::default()).unwrap().query;
    for scale in [1e-12, 1e-6, 1e6, 1e12] {
        let rewards: Vec<Reward> = (0..12)
            .map(|r| {
                let v = base.rewards().reward(r).values().iter().map(|v| v * scale).collect();
                Reward::new(base.mdp(), v).unwrap()
            })
            .collect();
        let m = RewardUncertainMdp::new(base.mdp().clone(), &rewards, Belief::uniform(12).unwrap()).unwrap();
        for backend in [GreedyBackend::Enumeration, GreedyBackend::Ascent] {
            let options = GreedyOptions { backend, ..GreedyOptions::default() };
            let q = greedy(&m, m.prior(), k, &options).unwrap().query;
            assert_eq!(q.policies, reference.policies, "scale {scale}, {backend:?}");
            let ratio = q.evoi / scale;
            assert!((ratio - reference.evoi).abs() <= 1e-9 * reference.evoi, "scale {scale}: {ratio}");
        }
        let o = optimal(&m, m.prior(), k).unwrap().query;
        assert_eq!(o.policies.len(), 3, "scale {scale}");
    }
}
