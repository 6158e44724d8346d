//! Greedy, optimal and best-known policy queries on a model of your own: four candidate rewards
//! over five one-step plans, with each query's EUS, EPU, EVOI, bound or gap, and the candidates
//! who would pick each plan. Run: `cargo run -p evoi-policy-query --example own_model`.

use evoi_mdp::{ActionId, MdpBuilder, Reward, StateId};
use evoi_policy_query::{GreedyOptions, PolicyQuery, best_known, greedy, greedy_bound, optimal};
use evoi_query::{Belief, OperatorModel, QuerySize, RewardUncertainMdp, score_policy_query};

/// A query's scores, and who would pick each plan (the noiseless operator's answers).
fn show(name: &str, model: &RewardUncertainMdp, q: &PolicyQuery) -> Result<(), Box<dyn std::error::Error>> {
    let answers =
        score_policy_query(model, model.prior(), &q.policies, OperatorModel::noiseless())?.responses;
    let pickers: Vec<Vec<usize>> = (0..q.policies.len())
        .map(|j| (0..model.num_candidates()).filter(|&r| answers.likelihood(r, j) == 1.0).collect())
        .collect();
    let optimal_for: Vec<Vec<usize>> = q.subsets.iter().map(|z| z.to_vec()).collect();
    println!(
        "{name}: EUS {:.4}, EPU {:.4}, EVOI {:.4}; plan j is picked by candidates {pickers:?} \
         (and optimal for the mean reward of {optimal_for:?})",
        q.eus, q.epu, q.evoi
    );
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // One decision among five actions, then the episode ends. Candidate r (0-3) gets 1 from
    // action r; action 4 is a compromise worth 0.7 to candidates 0 and 1.
    let (start, end) = (StateId::new(0), StateId::new(1));
    let mut b = MdpBuilder::new(2, 5);
    for a in 0..5 {
        b.transition(start, ActionId::new(a), &[(end, 1.0)]);
    }
    b.terminal(end).start(start);
    let mdp = b.build()?;
    let rewards = (0..4)
        .map(|r| {
            let mut values = vec![0.0; 10];
            values[r] = 1.0;
            if r < 2 {
                values[4] = 0.7;
            }
            Reward::new(&mdp, values)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let model = RewardUncertainMdp::new(mdp, &rewards, Belief::new(vec![0.3, 0.3, 0.2, 0.2])?)?;
    let k = QuerySize::new(2, model.num_candidates())?;
    let belief = model.prior();

    let g = greedy(&model, belief, k, &GreedyOptions::default())?;
    show("greedy", &model, &g.query)?;
    let o = optimal(&model, belief, k)?;
    show("optimal", &model, &o.query)?;
    let best = best_known(&model, belief, k, &GreedyOptions::default())?;
    show("best-known", &model, &best.query)?;
    println!(
        "best-known: no 2-plan query has EPU above {:.4} (relative gap {:.2e})",
        best.upper_bound(),
        evoi_policy_query::relative_gap(best.upper_bound(), best.query.epu)
    );

    // The guarantees, checked: greedy reaches at least 1 - ((k - 1)/k)^k of the optimal EUS,
    // and best-known's bound holds above the optimum.
    let scale = o.query.eus.abs().max(1.0);
    assert!(g.query.eus >= greedy_bound(2) * o.query.eus - 1e-12 * scale);
    assert!(o.query.eus >= g.query.eus - 1e-12 * scale && o.query.eus >= best.query.eus - 1e-12 * scale);
    assert!(best.upper_bound() >= o.query.epu - 1e-12 * scale);
    // Here a best 2-plan query offers the compromise (for candidates 0 and 1, 0.6 x 0.7) and
    // action 2 or 3 (0.2): EUS 0.62.
    assert!((o.query.eus - (0.6 * 0.7 + 0.2)).abs() < 1e-12, "{}", o.query.eus);
    Ok(())
}
