//! The method registry: names round-trip, every method runs through one call with the
//! orderings the theory promises, trajectory runs share one context, and trajectory queries are
//! chosen and scored under the same operator model.

use evoi_methods::{
    Fewer, Method, MethodError, MethodOptions, Objective, Operator, QueryKind, Runner, Settings,
};
use evoi_query::{Belief, OperatorModel, score_policy_query};
use evoi_rock::{RewardSetting, RockConfig};
use evoi_trajectory::TrajectoryContext;

#[test]
fn names_round_trip_and_bad_names_are_refused() {
    for m in Method::LISTED {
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
    let k = 2;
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
    let options =
        MethodOptions { operator: Operator::new(Some(1.5), None).unwrap(), ..MethodOptions::default() };
    let runner = Runner::new(model, Some(&inst.geometry), options);
    let k = 3;
    let context = TrajectoryContext::new(model, &inst.geometry, 4).unwrap().with_operator(operator);
    for method in Method::LISTED.into_iter().filter(|m| m.kind() == QueryKind::Trajectory) {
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
    let k = 2;
    let best = runner.run(Method::Optimal, inst.model.prior(), k, 0).unwrap();
    for method in Method::LISTED {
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
    let k = 2;
    let shared = Runner::new(&inst.model, Some(&inst.geometry), MethodOptions::default());
    let fresh = Runner::new(&moved, Some(&inst.geometry), MethodOptions::default());
    for method in Method::LISTED {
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
fn k_is_capped_at_the_candidates_with_weight_and_the_result_says_why() {
    let inst = RockConfig::paper(5, RewardSetting::One).generate(2).unwrap();
    let runner = Runner::new(&inst.model, Some(&inst.geometry), MethodOptions::default());
    let two = Belief::from_weights(vec![1.0, 0.0, 3.0, 0.0, 0.0]).unwrap();
    for method in Method::LISTED {
        let r = runner.run(method, &two, 4, 0).unwrap();
        assert_eq!(r.asked_for, 4, "{method}");
        assert!(r.num_options() <= 2, "{method}");
        let what = if method.kind() == QueryKind::Policy { "plans" } else { "paths" };
        let (expected, note) = if r.num_options() == 2 {
            let note =
                format!("Only 2 candidate rewards have weight, so 2 {what} are asked about rather than 4.");
            (Fewer::Support { support: 2 }, note)
        } else {
            let note = format!(
                "Only 1 distinct {what} are worth asking about: no further one serves any candidate better (4 asked for)."
            );
            (Fewer::Distinct, note)
        };
        assert_eq!(r.fewer, Some(expected), "{method}");
        assert_eq!(r.fewer_note(), Some(note), "{method}");
        // Eight options of five candidates: five at most, and never an error.
        let r = runner.run(method, inst.model.prior(), 8, 0).unwrap();
        assert!(r.num_options() <= 5 && r.fewer.is_some(), "{method}");
        assert_eq!(runner.run(method, inst.model.prior(), 0, 0).unwrap_err(), MethodError::NoOptions);
    }
}

#[test]
fn policy_queries_ask_each_policy_once_and_are_scored_as_asked() {
    // Under a Boltzmann operator a repeated policy would split its answers. On these seeded
    // models the optimal partition's blocks sometimes share a policy (seeds 4 and 102 at k = 4,
    // for example): every policy method's query has distinct policies, and its scores are those
    // of the query as asked.
    use rand::SeedableRng;
    let operator = OperatorModel::boltzmann(2.0).unwrap();
    // (The paper's constructions: the query built for the operator may also ask fewer.)
    let options = MethodOptions {
        operator: Operator::new(Some(2.0), None).unwrap(),
        objective: Objective::Noiseless,
        ..MethodOptions::default()
    };
    let mut merged = 0;
    for seed in 0..120u64 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mdp = evoi_testkit::random_acyclic(&mut rng, 6, 2, 2, 1);
        let rewards: Vec<_> = (0..5).map(|_| evoi_testkit::random_reward(&mut rng, &mdp)).collect();
        let model = evoi_query::RewardUncertainMdp::new(mdp, &rewards, Belief::uniform(5).unwrap()).unwrap();
        let runner = Runner::new(&model, None, options.clone());
        for method in Method::LISTED.into_iter().filter(|m| m.kind() == QueryKind::Policy) {
            for k in [3, 4] {
                let r = runner.run(method, model.prior(), k, seed).unwrap();
                let evoi_methods::Asked::Policies { policies, subsets, .. } = &r.asked else {
                    panic!("{method}")
                };
                for i in 0..policies.len() {
                    for j in i + 1..policies.len() {
                        assert_ne!(policies[i], policies[j], "{method} k = {k} seed {seed}");
                    }
                }
                assert_eq!(subsets.len(), policies.len());
                merged += usize::from(r.fewer == Some(Fewer::Distinct) && method == Method::Optimal);
                let scored = score_policy_query(&model, model.prior(), policies, operator).unwrap();
                assert_eq!(scored.responses, r.responses, "{method}");
                assert_eq!((scored.epu, scored.evoi), (r.epu, r.evoi), "{method} k = {k} seed {seed}");
            }
        }
    }
    assert!(merged > 0, "some optimal query had a repeated policy to merge");
}

#[test]
fn about_equal_is_a_fraction_of_each_query_kinds_own_scale() {
    let inst = RockConfig::paper(5, RewardSetting::One).generate(3).unwrap();
    let settings = Settings { beta: Some(2.0), about_equal: Some(0.1), length: 3, ..Settings::default() };
    let runner = Runner::new(&inst.model, Some(&inst.geometry), settings.validate().unwrap());
    let optima = inst.model.candidate_optima().unwrap();
    let range =
        optima.max_values().iter().zip(optima.min_values()).map(|(hi, lo)| hi - lo).fold(0.0, f64::max);
    let plans = runner.operator_model(QueryKind::Policy).unwrap();
    assert_eq!(plans, OperatorModel::boltzmann(2.0).unwrap().with_no_preference(0.1 * range).unwrap());
    // Paths of 3 steps on the 5 x 30 grid are at most 3 x (5 + 30 - 2) apart.
    let paths = runner.operator_model(QueryKind::Trajectory).unwrap();
    assert_eq!(paths.no_preference(), Some(0.1 * 33.0 * 3.0));
    // Without a distance, states are 1 apart at most.
    let tabular = Runner::new(&inst.model, None, settings.validate().unwrap());
    assert_eq!(tabular.operator_model(QueryKind::Trajectory).unwrap().no_preference(), Some(0.1 * 3.0));
}

#[test]
fn settings_are_checked_once_and_read_back_as_written() {
    assert_eq!(Settings::default().validate().unwrap(), MethodOptions::default());
    let set = Settings {
        beta: Some(0.5),
        about_equal: Some(0.02),
        length: 6,
        samples: 7,
        starts: "sample:30:4".parse().unwrap(),
        backend: "milp".parse().unwrap(),
        time_limit: Some(2.5),
        budget: 3.0,
        objective: Objective::Noiseless,
    };
    let json = serde_json::to_string(&set).unwrap();
    assert!(json.contains("\"backend\":\"milp\"") && json.contains("\"starts\":\"sample:30:4\""), "{json}");
    assert_eq!(serde_json::from_str::<Settings>(&json).unwrap(), set);
    for (bad, name) in [
        (Settings { beta: Some(-1.0), ..Settings::default() }, "beta"),
        (Settings { beta: Some(f64::NAN), ..Settings::default() }, "beta"),
        (Settings { about_equal: Some(1.5), ..Settings::default() }, "about_equal"),
        (Settings { length: 0, ..Settings::default() }, "length"),
        (Settings { samples: 0, ..Settings::default() }, "samples"),
        (Settings { time_limit: Some(0.0), ..Settings::default() }, "time_limit"),
        (Settings { budget: -1.0, ..Settings::default() }, "budget"),
        (Settings { budget: f64::INFINITY, ..Settings::default() }, "budget"),
        (Settings { budget: f64::NAN, ..Settings::default() }, "budget"),
    ] {
        let err = bad.validate().unwrap_err();
        assert!(matches!(err, MethodError::Setting { name: n, .. } if n == name), "{name}: {err}");
    }
    assert!(serde_json::from_str::<Settings>(&json.replace("milp", "fast")).is_err());
    // Settings written before the budget existed read with the default budget.
    let old = json.replace(",\"budget\":3.0", "");
    assert_ne!(old, json);
    assert_eq!(
        serde_json::from_str::<Settings>(&old).unwrap(),
        Settings { budget: Settings::default().budget, ..set.clone() }
    );
    // Those written before the objective existed read as built then: for a noiseless operator.
    let noisy = Settings { objective: Objective::Noisy, ..set };
    let json = serde_json::to_string(&noisy).unwrap();
    assert!(json.contains("\"objective\":\"noisy\""), "{json}");
    let old = json.replace(",\"objective\":\"noisy\"", "");
    assert_ne!(old, json);
    assert_eq!(serde_json::from_str::<Settings>(&old).unwrap().objective, Objective::Noiseless);
    assert!(serde_json::from_str::<Settings>(&json.replace("\"noisy\"", "\"loud\"")).is_err());
    let err = "loud".parse::<Objective>().unwrap_err();
    assert!(matches!(err, MethodError::Setting { name: "objective", .. }), "{err}");
}
