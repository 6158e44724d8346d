//! The method registry: names round-trip, every method runs through one call with the
//! orderings the theory promises, trajectory runs share one context, and trajectory queries are
//! chosen and scored under the same operator model.

use evoi_methods::{Method, MethodError, MethodOptions, QueryKind, Runner};
use evoi_query::{Belief, OperatorModel, QuerySize};
use evoi_rock::{RewardSetting, RockConfig};
use evoi_trajectory::TrajectoryContext;

#[test]
fn names_round_trip_and_bad_names_are_refused() {
    for m in Method::EXAMPLES {
        assert_eq!(m.name().parse::<Method>(), Ok(m), "{m}");
    }
    assert_eq!("sampling-7".parse::<Method>().unwrap(), Method::sampling(7).unwrap());
    assert_eq!("sampling-pool-7".parse::<Method>().unwrap(), Method::sampling_pool(7).unwrap());
    assert_ne!(Method::sampling(7), Method::sampling_pool(7));
    for bad in [
        "sampling",
        "sampling-0",
        "sampling-010",
        "sampling--1",
        "Greedy",
        "",
        "sampling-x",
        "sampling-pool",
        "sampling-pool-",
        "sampling-pool-01",
        "sampling-pool-pool-1",
    ] {
        let err = bad.parse::<Method>().unwrap_err();
        assert!(matches!(err, MethodError::Unknown { .. } | MethodError::NoSamples), "{bad}: {err}");
    }
    assert_eq!("sampling-0".parse::<Method>(), Err(MethodError::NoSamples));
    assert_eq!("sampling-pool-0".parse::<Method>(), Err(MethodError::NoSamples));
}

#[test]
fn five_trajectory_queries_under_changing_beliefs_solve_each_candidate_once() {
    let inst = RockConfig::paper(10, RewardSetting::OneFive).generate(3).unwrap();
    let model = &inst.model;
    assert_eq!(model.candidate_solves(), 0);
    let runner = Runner::new(model, Some(&inst.geometry), MethodOptions::default());
    let k = QuerySize::new(2, 10).unwrap();
    let methods = [
        Method::QueryProjection,
        Method::BeliefChange,
        Method::Disagreement,
        Method::Random,
        Method::QueryProjection,
    ];
    for (round, method) in methods.into_iter().enumerate() {
        let weights: Vec<f64> = (0..10).map(|r| 1.0 + ((r + round) % 4) as f64).collect();
        let belief = Belief::from_weights(weights).unwrap();
        let r = runner.run(method, &belief, k, round as u64).unwrap();
        assert!(r.evoi >= -1e-9 * r.value_without_asking.abs(), "{method}");
    }
    assert_eq!(model.candidate_solves(), 10, "each of the 10 candidates is solved once");
}

#[test]
fn trajectory_queries_are_chosen_and_scored_under_the_same_boltzmann_operator() {
    let inst = RockConfig::paper(5, RewardSetting::HalfTwo).generate(11).unwrap();
    let model = &inst.model;
    let operator = OperatorModel::boltzmann(1.5).unwrap();
    let options = MethodOptions { operator, ..MethodOptions::default() };
    let runner = Runner::new(model, Some(&inst.geometry), options);
    let k = QuerySize::new(3, 5).unwrap();
    let context = TrajectoryContext::new(model, &inst.geometry, 4).unwrap().with_operator(operator);
    for method in Method::EXAMPLES.into_iter().filter(|m| m.kind() == QueryKind::Trajectory) {
        let r = runner.run(method, model.prior(), k, 2).unwrap();
        let evoi_methods::Asked::Trajectories { query, .. } = &r.asked else {
            panic!("{method}: not a trajectory")
        };
        let (responses, epu, _) = context.score(model.prior(), query).unwrap();
        assert_eq!(responses, r.responses, "{method}");
        assert_eq!(epu, r.epu, "{method}");
        // A Boltzmann operator never rules an option out.
        for c in 0..5 {
            assert!(r.responses.row(c).iter().all(|&p| p > 0.0), "{method}");
        }
    }
}

#[test]
fn policy_methods_on_a_tabular_model_and_trajectory_methods_need_a_distance() {
    let inst = RockConfig::paper(5, RewardSetting::One).generate(1).unwrap();
    let runner = Runner::new(&inst.model, None, MethodOptions::default());
    let k = QuerySize::new(2, 5).unwrap();
    let best = runner.run(Method::Optimal, inst.model.prior(), k, 0).unwrap();
    for method in Method::EXAMPLES {
        let r = runner.run(method, inst.model.prior(), k, 0);
        match method.kind() {
            QueryKind::Policy => {
                let r = r.unwrap();
                let tol = 1e-9 * best.epu.abs();
                assert!(r.evoi <= best.evoi + tol && r.evoi >= -tol, "{method}");
                assert!(r.eus.is_some());
                assert_eq!(r.epu_upper_bound.is_some(), method.has_bound(), "{method}");
            }
            QueryKind::Trajectory => assert!(matches!(r, Err(MethodError::NoDistance { .. })), "{method}"),
        }
    }
}

#[test]
fn a_query_under_a_belief_is_the_query_of_the_model_with_that_prior() {
    let inst = RockConfig::paper(5, RewardSetting::OneFive).generate(8).unwrap();
    let belief = Belief::from_weights(vec![0.0, 3.0, 1.0, 2.0, 0.5]).unwrap();
    let moved = inst.model.clone().with_prior(belief.clone()).unwrap();
    let k = QuerySize::new(2, 5).unwrap();
    let shared = Runner::new(&inst.model, Some(&inst.geometry), MethodOptions::default());
    let fresh = Runner::new(&moved, Some(&inst.geometry), MethodOptions::default());
    for method in Method::EXAMPLES {
        let a = shared.run(method, &belief, k, 4).unwrap();
        let b = fresh.run(method, moved.prior(), k, 4).unwrap();
        assert_eq!(a.responses, b.responses, "{method}");
        assert_eq!((a.epu, a.evoi), (b.epu, b.evoi), "{method}");
        if let (
            evoi_methods::Asked::Trajectories { query: qa, .. },
            evoi_methods::Asked::Trajectories { query: qb, .. },
        ) = (&a.asked, &b.asked)
        {
            assert_eq!(qa, qb, "{method}");
        }
    }
}

#[test]
fn a_size_checked_for_another_n_is_refused_by_every_method() {
    let inst = RockConfig::paper(5, RewardSetting::One).generate(2).unwrap();
    let runner = Runner::new(&inst.model, Some(&inst.geometry), MethodOptions::default());
    let k = QuerySize::new(8, 10).unwrap();
    for method in Method::EXAMPLES {
        let err = runner.run(method, inst.model.prior(), k, 0).unwrap_err();
        assert!(
            matches!(err, MethodError::Query(evoi_query::QueryError::QueryTooLarge { k: 8, n: 5 })),
            "{method}: {err}"
        );
    }
}
