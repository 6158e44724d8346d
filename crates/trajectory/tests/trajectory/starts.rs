//! The start-state choices of trajectory queries: what each selects, and that a selection
//! holding every state gives the queries of `All`, bit for bit.

use std::num::NonZeroUsize;

use evoi_query::QuerySize;
use evoi_rock::{RewardSetting, RockConfig, RockKindsConfig};
use evoi_trajectory::{StartStates, TrajectoryContext, TrajectoryOptions, query_projection};

#[test]
fn each_choice_selects_what_it_says() {
    let inst = RockConfig::paper(5, RewardSetting::One).generate(3).unwrap();
    let all = TrajectoryContext::new(&inst.model, &inst.geometry, 4).unwrap();
    let every: Vec<_> = all.start_states().to_vec();
    // 5 x 30 grid, top row terminal: rows 0..=25 have 4 steps of room.
    assert_eq!(every.len(), 5 * 26);
    let with =
        |starts| TrajectoryContext::new(&inst.model, &inst.geometry, 4).unwrap().with_start_states(starts);
    assert_eq!(with(StartStates::All).start_states(), every.as_slice());
    assert_eq!(with(StartStates::Auto).start_states(), every.as_slice(), "small models score every state");
    // From (2, 0), northward moves with noise reach rows 0..=h within h steps.
    let reachable = with(StartStates::Reachable { steps: 0 });
    assert_eq!(reachable.start_states(), &[inst.geometry.state(evoi_grid::Cell::new(2, 0))]);
    let two = with(StartStates::Reachable { steps: 2 });
    assert!(two.start_states().iter().all(|&s| inst.geometry.cell(s).y <= 2));
    assert_eq!(two.start_states().len(), 1 + 3 + 5);
    let count = NonZeroUsize::new(17).unwrap();
    let sample = with(StartStates::Sample { count, seed: 4 });
    let states = sample.start_states();
    assert_eq!(states.len(), 17);
    assert!(states.windows(2).all(|w| w[0] < w[1]) && states.iter().all(|s| every.contains(s)));
    assert_eq!(states, with(StartStates::Sample { count, seed: 4 }).start_states());
    assert_ne!(states, with(StartStates::Sample { count, seed: 5 }).start_states());
}

#[test]
fn a_sample_holding_the_best_start_asks_what_all_asks() {
    // Each start state scores its queries from its own random stream, so a proper subset of the
    // states that holds the state All chooses gives the same query, bit for bit.
    let inst = RockConfig::paper(5, RewardSetting::HalfTwo).generate(8).unwrap();
    let k = QuerySize::new(3, 5).unwrap();
    let options = TrajectoryOptions { seed: 2, ..TrajectoryOptions::default() };
    let all =
        TrajectoryContext::new(&inst.model, &inst.geometry, 4).unwrap().with_start_states(StartStates::All);
    let a = query_projection(&all, inst.model.prior(), k, &options).unwrap();
    let count = NonZeroUsize::new(40).unwrap();
    let (sample, seed) = (0..200)
        .map(|seed| {
            let c = TrajectoryContext::new(&inst.model, &inst.geometry, 4)
                .unwrap()
                .with_start_states(StartStates::Sample { count, seed });
            (c, seed)
        })
        .find(|(c, _)| c.start_states().contains(&a.query.start))
        .expect("some sample of 40 of 130 states holds the chosen one");
    assert_eq!(sample.start_states().len(), 40, "seed {seed}");
    let b = query_projection(&sample, inst.model.prior(), k, &options).unwrap();
    assert_eq!(a.query, b.query);
    assert_eq!(a.evoi.to_bits(), b.evoi.to_bits());
}

#[test]
fn large_models_sample_their_starts_by_default() {
    // 120 x 100 cells: more than 10,000 states with room for 4 steps.
    let inst = RockKindsConfig::new(120, 100, 4, 6).generate(1).unwrap();
    let context = TrajectoryContext::new(&inst.model, &inst.geometry, 4).unwrap();
    assert_eq!(context.start_states().len(), evoi_trajectory::AUTO_SAMPLE);
    let k = QuerySize::new(2, 6).unwrap();
    let r = query_projection(&context, inst.model.prior(), k, &TrajectoryOptions::default()).unwrap();
    assert!(context.start_states().contains(&r.query.start));
    assert!(r.evoi >= -1e-9 * inst.model.candidate_optima().unwrap().value_scale());
}
