//! The driving illustration of the paper (Figure 7's text) on a small hand-built road: with a
//! nice (left-lane), a nasty and a dangerous driver, a good binary query holds the middle
//! trajectory (hitting the car) and one side; Query Projection finds one, while Query by
//! Disagreement picks the two extremes.

use evoi_grid::{Cell, Geometry, GridSpec};
use evoi_mdp::{Reward, StateDistance, Trajectory, sample_trajectory};
use evoi_query::{Belief, QuerySize, RewardUncertainMdp};
use evoi_trajectory::{FinalQuery, TrajectoryContext, TrajectoryOptions, disagreement, query_projection};
use rand::SeedableRng;

/// 3 lanes by 6 rows, deterministic, start (1, 0), one car at (1, 3).
fn road() -> (RewardUncertainMdp, Geometry) {
    let world = GridSpec::northward(3, 6, Cell::new(1, 0), 0.0).build().unwrap();
    let (mdp, g) = world.into_parts();
    let car = Cell::new(1, 3);
    let mut nice_left = vec![0.0; mdp.num_states()];
    let mut nasty = vec![0.0; mdp.num_states()];
    let mut dangerous = vec![0.0; mdp.num_states()];
    nice_left[g.state(car).index()] = -10.0;
    for y in 0..5 {
        nice_left[g.state(Cell::new(0, y)).index()] += 0.01;
    }
    nasty[g.state(car).index()] = 1.0;
    dangerous[g.state(car).index()] = -10.0;
    dangerous[g.state(Cell::new(1, 2)).index()] = 1.0;
    let rewards: Vec<Reward> =
        [nice_left, nasty, dangerous].iter().map(|v| Reward::from_state_values(&mdp, v).unwrap()).collect();
    (RewardUncertainMdp::new(mdp, &rewards, Belief::uniform(3).unwrap()).unwrap(), g)
}

/// Each driver's (deterministic) 4-step trajectory from `start`.
fn driver_trajectories(
    model: &RewardUncertainMdp,
    g: &Geometry,
    start: evoi_mdp::StateId,
) -> Vec<Trajectory> {
    let context = TrajectoryContext::new(model, g, 4).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    context
        .optimal_policies()
        .iter()
        .map(|&p| sample_trajectory(model.mdp(), p, start, 4, &mut rng).unwrap())
        .collect()
}

#[test]
fn drivers_take_the_left_middle_and_right_paths() {
    let (model, g) = road();
    let from_start = driver_trajectories(&model, &g, g.state(Cell::new(1, 0)));
    let cells = |t: &Trajectory| t.states().map(|s| g.cell(s)).collect::<Vec<_>>();
    assert_eq!(cells(&from_start[0]), [(0, 1), (0, 2), (0, 3), (0, 4)].map(|(x, y)| Cell::new(x, y)));
    assert_eq!(cells(&from_start[1]), [(1, 1), (1, 2), (1, 3), (1, 4)].map(|(x, y)| Cell::new(x, y)));
    assert_eq!(cells(&from_start[2]), [(1, 1), (1, 2), (2, 3), (2, 4)].map(|(x, y)| Cell::new(x, y)));
}

#[test]
fn projection_asks_middle_and_a_side_and_disagreement_the_extremes() {
    let (model, g) = road();
    let k = QuerySize::new(2, 3).unwrap();
    let options = TrajectoryOptions { seed: 3, ..TrajectoryOptions::default() };

    let context = TrajectoryContext::new(&model, &g, 4).unwrap();
    let qp = query_projection(&context, model.prior(), k, &options).unwrap();
    let at = driver_trajectories(&model, &g, qp.query.start);
    let asked = &qp.query.trajectories;
    assert_eq!(asked.len(), 2);
    assert!(asked.contains(&at[1]), "the nasty driver's (middle) trajectory is asked: {asked:?}");
    assert!(asked.contains(&at[0]) || asked.contains(&at[2]), "and one side");
    assert_ne!(asked[0], asked[1]);
    assert!(qp.evoi > 0.0);

    let best = TrajectoryOptions { final_query: FinalQuery::BestSample, ..options };
    let d = disagreement(&context, model.prior(), k, &best).unwrap();
    let at = driver_trajectories(&model, &g, d.query.start);
    let farthest = [(0, 1), (0, 2), (1, 2)]
        .into_iter()
        .max_by(|a, b| {
            let da = g.trajectory_distance(&at[a.0], &at[a.1]);
            let db = g.trajectory_distance(&at[b.0], &at[b.1]);
            da.total_cmp(&db)
        })
        .unwrap();
    let mut asked = d.query.trajectories.clone();
    asked.sort();
    let mut extremes = vec![at[farthest.0].clone(), at[farthest.1].clone()];
    extremes.sort();
    assert_eq!(asked, extremes, "disagreement asks the two trajectories farthest apart");
    // On this road the extremes group the drivers as well as middle-and-side does (nearest
    // trajectories put the nasty driver with the dangerous one either way), so projection is at
    // least as good, not better.
    assert!(qp.evoi >= d.evoi - 1e-12, "projection {} vs disagreement {}", qp.evoi, d.evoi);
}
