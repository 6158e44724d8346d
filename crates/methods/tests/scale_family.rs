//! The unit of reward changes nothing: every registry method asks the same options of rewards
//! times 10^e (e = -12..=12) and reports EVOI times 10^e; and a candidate whose rewards are a
//! billion times another's does not hide the other's gains (the greedy family once asked one
//! option with EVOI 0 where two give 0.95).

use evoi_mdp::{ActionId, Criterion, MdpBuilder, Reward, StateId};
use evoi_methods::{Asked, Method, MethodOptions, MethodResult, Runner};
use evoi_query::{Belief, RewardUncertainMdp};
use evoi_rock::{RewardSetting, RockConfig};

/// The same model with every reward times `c`.
fn scaled(model: &RewardUncertainMdp, c: f64) -> RewardUncertainMdp {
    let rewards: Vec<Reward> = (0..model.num_candidates())
        .map(|j| {
            let values = model.rewards().reward(j).values().iter().map(|v| v * c).collect();
            Reward::new(model.mdp(), values).unwrap()
        })
        .collect();
    RewardUncertainMdp::new(model.mdp().clone(), &rewards, model.prior().clone()).unwrap()
}

/// What a result asks, comparable across scales: the policies or the trajectories.
fn options(r: &MethodResult) -> String {
    match &r.asked {
        Asked::Policies { policies, .. } => format!("{policies:?}"),
        Asked::Trajectories { query, .. } => format!("{query:?}"),
    }
}

#[test]
fn every_method_asks_the_same_options_in_any_unit_of_reward() {
    let inst = RockConfig::paper(6, RewardSetting::OneFive).generate(5).unwrap();
    let k = 3;
    let base = Runner::new(&inst.model, Some(&inst.geometry), MethodOptions::default());
    let expected: Vec<MethodResult> =
        Method::LISTED.iter().map(|&m| base.run(m, inst.model.prior(), k, 1).unwrap()).collect();
    for e in -12..=12 {
        let c = 10f64.powi(e);
        let model = scaled(&inst.model, c);
        let runner = Runner::new(&model, Some(&inst.geometry), MethodOptions::default());
        for (method, want) in Method::LISTED.into_iter().zip(&expected) {
            let got = runner.run(method, model.prior(), k, 1).unwrap();
            assert_eq!(options(&got), options(want), "{method} at 1e{e}");
            let unit = want.epu.abs().max(want.value_without_asking.abs());
            assert!(
                (got.evoi / c - want.evoi).abs() <= 1e-9 * unit,
                "{method} at 1e{e}: EVOI {} / 1e{e} against {}",
                got.evoi,
                want.evoi
            );
        }
    }
}

/// State 0: action 0 goes to 1, action 1 to 2 (p = 0.9) or the terminal 3 (p = 0.1); states 1
/// and 2 go to 3. Candidates (state rewards): a = [0, -1e9, 1, 0] and b = [0, 1, -1, 0].
fn lopsided(scale_b: f64) -> RewardUncertainMdp {
    let s = StateId::new;
    let mut builder = MdpBuilder::new(4, 2);
    builder.transition(s(0), ActionId::new(0), &[(s(1), 1.0)]).transition(
        s(0),
        ActionId::new(1),
        &[(s(2), 0.9), (s(3), 0.1)],
    );
    for from in [1, 2] {
        for a in 0..2 {
            builder.transition(s(from), ActionId::new(a), &[(s(3), 1.0)]);
        }
    }
    builder.terminal(s(3)).start(s(0)).criterion(Criterion::Episodic);
    let mdp = builder.build().unwrap();
    let a = Reward::from_state_values(&mdp, &[0.0, -1e9, 1.0, 0.0]).unwrap();
    let b = Reward::from_state_values(&mdp, &[0.0, scale_b, -scale_b, 0.0]).unwrap();
    RewardUncertainMdp::new(mdp, &[a, b], Belief::uniform(2).unwrap()).unwrap()
}

#[test]
fn a_candidate_of_huge_rewards_does_not_hide_another_s_gains() {
    for scale_b in [1.0, 1e-3, 1e3] {
        let model = lopsided(scale_b);
        let runner = Runner::new(&model, None, MethodOptions::default());
        let optimal = runner.run(Method::Optimal, model.prior(), 2, 0).unwrap();
        // By hand: the prior's plan takes action 1 (mean 0.45 (1 - b) against about -5e8), worth
        // 0.9 to a and -0.9 b to b; asked, b's operator picks action 0, worth b: EVOI
        // 0.5 (b + 0.9 b) = 0.95 b.
        assert_eq!(optimal.num_options(), 2, "b = {scale_b}");
        assert!((optimal.evoi - 0.95 * scale_b).abs() <= 1e-9 * scale_b, "b = {scale_b}: {}", optimal.evoi);
        for method in [Method::Greedy, Method::GreedyMilp, Method::GreedyQi, Method::BestKnown] {
            let r = runner.run(method, model.prior(), 2, 0).unwrap();
            assert_eq!(r.num_options(), 2, "{method}, b = {scale_b}: {:?}", r.fewer_note());
            assert!(
                (r.evoi - optimal.evoi).abs() <= 1e-9 * optimal.evoi,
                "{method}, b = {scale_b}: EVOI {} against the optimal {}",
                r.evoi,
                optimal.evoi
            );
        }
    }
}
