//! Query projection with a state distance of your own: on a corridor of seven cells, "which of
//! these two-step paths is most like yours?", where paths are compared by how far apart their
//! cells are. Run: `cargo run -p evoi-trajectory --example custom_distance`.

use evoi_mdp::{ActionId, Criterion, MdpBuilder, Reward, StateDistance, StateId};
use evoi_query::{Belief, QuerySize, RewardUncertainMdp};
use evoi_trajectory::{TrajectoryContext, TrajectoryOptions, query_projection};

/// Cells 0-6 of the corridor, |a - b| apart.
struct Corridor;

impl StateDistance for Corridor {
    fn distance(&self, a: StateId, b: StateId) -> f64 {
        (a.index() as f64 - b.index() as f64).abs()
    }

    fn diameter(&self) -> f64 {
        6.0
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // Actions: 0 left, 1 right, 2 stay; the ends are terminal; rewards are discounted by 0.9.
    let n = 7;
    let mut b = MdpBuilder::new(n, 3);
    for s in 1..n - 1 {
        let at = StateId::new(s as u32);
        b.transition(at, ActionId::new(0), &[(StateId::new(s as u32 - 1), 1.0)])
            .transition(at, ActionId::new(1), &[(StateId::new(s as u32 + 1), 1.0)])
            .transition(at, ActionId::new(2), &[(at, 1.0)]);
    }
    b.terminal(StateId::new(0))
        .terminal(StateId::new(n as u32 - 1))
        .start(StateId::new(3))
        .criterion(Criterion::Discounted(0.9));
    let mdp = b.build()?;
    // Candidate 0 wants the west end, 1 the east end, 2 to stay in the middle.
    let pair = |s: usize, a: usize| s * 3 + a;
    let mut west = vec![0.0; n * 3];
    west[pair(1, 0)] = 1.0;
    let mut east = vec![0.0; n * 3];
    east[pair(5, 1)] = 1.0;
    let mut middle = vec![0.0; n * 3];
    middle[pair(3, 2)] = 0.2;
    let rewards = [Reward::new(&mdp, west)?, Reward::new(&mdp, east)?, Reward::new(&mdp, middle)?];
    let model = RewardUncertainMdp::new(mdp, &rewards, Belief::uniform(3)?)?;

    let context = TrajectoryContext::new(&model, &Corridor, 2)?;
    let k = QuerySize::new(2, 3)?;
    let result = query_projection(&context, model.prior(), k, &TrajectoryOptions::default())?;
    println!("from cell {}:", result.query.start.index());
    for (j, t) in result.query.trajectories.iter().enumerate() {
        println!("  path {}: cells {:?}", j + 1, t.states().map(|s| s.index()).collect::<Vec<_>>());
    }
    println!("EPU {:.4}, EVOI {:.4}", result.epu, result.evoi);

    // Asking helps, though no query beats knowing the reward; each candidate answers
    // something.
    let scale = model.candidate_optima()?.value_scale();
    let perfect: f64 = model.candidate_optima()?.max_values().iter().map(|v| v / 3.0).sum();
    assert!(result.evoi > 0.0 && result.epu <= perfect + 1e-12 * scale);
    for r in 0..3 {
        let total: f64 = result.responses.row(r).iter().sum();
        assert!((total - 1.0).abs() < 1e-12, "candidate {r}'s answers sum to {total}");
    }
    Ok(())
}
