//! Score a query you give: two plans for a robot unsure which of three rewards its operator
//! holds, their EUS, EPU and EVOI, and the belief after each answer, under the noiseless and a
//! Boltzmann operator. Run: `cargo run -p evoi-query --example score_query`.

use evoi_mdp::{ActionId, MdpBuilder, Policy, Reward, StateId};
use evoi_query::{Belief, OperatorModel, RewardUncertainMdp, posteriors, score_policy_query};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // One decision among three actions, then the episode ends. Candidate r rewards action r
    // with 1; candidate 2 also gives 0.6 for action 1.
    let (start, end) = (StateId::new(0), StateId::new(1));
    let mut b = MdpBuilder::new(2, 3);
    for a in 0..3 {
        b.transition(start, ActionId::new(a), &[(end, 1.0)]);
    }
    b.terminal(end).start(start);
    let mdp = b.build()?;
    let reward = |r: [f64; 3]| Reward::new(&mdp, vec![r[0], r[1], r[2], 0.0, 0.0, 0.0]);
    let rewards = [reward([1.0, 0.0, 0.0])?, reward([0.0, 1.0, 0.0])?, reward([0.0, 0.6, 1.0])?];
    let model = RewardUncertainMdp::new(mdp, &rewards, Belief::new(vec![0.5, 0.3, 0.2])?)?;

    // The query: "action 0, or action 1?"
    let plan = |a: u32| Policy::new(model.mdp(), vec![ActionId::new(a); 2]);
    let query = [plan(0)?, plan(1)?];
    for (name, operator) in
        [("noiseless", OperatorModel::noiseless()), ("Boltzmann, beta 5", OperatorModel::boltzmann(5.0)?)]
    {
        let score = score_policy_query(&model, model.prior(), &query, operator)?;
        println!("{name}: EUS {:.4}, EPU {:.4}, EVOI {:.4}", score.eus, score.epu, score.evoi);
        for (j, (p, after)) in posteriors(model.prior(), &score.responses)?.into_iter().enumerate() {
            let shown = after.map(|b| format!("{:.3?}", b.probabilities())).unwrap_or_else(|| "-".into());
            println!("  answer {} (probability {p:.3}): belief {shown}", j + 1);
        }
        assert!(score.evoi >= 0.0 && score.eus <= score.epu + 1e-12);
    }
    // Noiseless: candidate 0 answers 1, candidates 1 and 2 answer 2. After answer 2 the robot
    // plans for {1, 2} (belief 0.6 / 0.4) and picks action 1 (0.6 x 1 + 0.4 x 0.6 = 0.84), so
    // EPU = 0.5 x 1 + 0.5 x 0.84 = 0.92, against 0.5 (action 0) without asking.
    let score = score_policy_query(&model, model.prior(), &query, OperatorModel::noiseless())?;
    assert!((score.epu - 0.92).abs() < 1e-12 && (score.evoi - 0.42).abs() < 1e-12, "{}", score.epu);
    Ok(())
}
