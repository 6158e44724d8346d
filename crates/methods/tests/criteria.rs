//! The criterion methods through the registry, policy and trajectory kinds, on rock instances
//! under a noiseless and a Boltzmann operator: each result's `criterion_value` is its
//! criterion computed directly (Kullback-Leibler form of the information; volume removal as
//! sum_j p_j (1 - p_j); IDRL's information about its return-difference groups) from the
//! responses it reports.

use evoi_methods::{Asked, Method, MethodOptions, Operator, QueryKind, Runner};
use evoi_policy_query::Criterion;
use evoi_query::{Belief, ResponseModel};
use evoi_rock::{RewardSetting, RockConfig};

fn information(belief: &Belief, responses: &ResponseModel, group: &[usize]) -> f64 {
    let psi = belief.probabilities();
    let (n, m) = (psi.len(), responses.num_responses());
    let p: Vec<f64> = (0..m).map(|j| (0..n).map(|r| psi[r] * responses.likelihood(r, j)).sum()).collect();
    let groups = group.iter().max().map_or(0, |g| g + 1);
    let mut total = 0.0;
    for g in 0..groups {
        let mass: f64 = (0..n).filter(|&r| group[r] == g).map(|r| psi[r]).sum();
        for j in 0..m {
            let joint: f64 =
                (0..n).filter(|&r| group[r] == g).map(|r| psi[r] * responses.likelihood(r, j)).sum();
            if joint > 0.0 {
                total += joint * (joint / (mass * p[j])).ln();
            }
        }
    }
    total.max(0.0)
}

/// IDRL's groups, as docs/CRITERIA.md defines them: G(r) = V_r(pi_1) - V_r(pi_2) for the two
/// distinct optima of largest belief mass (ties to the first), candidates sorted by G, a new
/// group wherever G rises by more than 1e-9 of the value scale.
fn return_difference_groups(model: &evoi_query::RewardUncertainMdp, belief: &Belief) -> Vec<usize> {
    let optima = model.candidate_optima().unwrap();
    let n = belief.len();
    let mut mass = vec![0.0; optima.num_distinct()];
    for (r, w) in belief.probabilities().iter().enumerate() {
        mass[optima.distinct_of(r)] += w;
    }
    let mut order: Vec<usize> = (0..mass.len()).filter(|&i| mass[i] > 0.0).collect();
    order.sort_by(|&a, &b| mass[b].total_cmp(&mass[a]).then(a.cmp(&b)));
    if order.len() < 2 {
        return vec![0; n];
    }
    let (a, b) = (
        model.values(&optima.distinct_policy(order[0])).unwrap(),
        model.values(&optima.distinct_policy(order[1])).unwrap(),
    );
    let g: Vec<f64> = (0..n).map(|r| a[r] - b[r]).collect();
    let mut by_g: Vec<usize> = (0..n).collect();
    by_g.sort_by(|&x, &y| g[x].total_cmp(&g[y]).then(x.cmp(&y)));
    let mut group = vec![0; n];
    let mut label = 0;
    for i in 1..n {
        if g[by_g[i]] - g[by_g[i - 1]] > 1e-9 * optima.value_scale() {
            label += 1;
        }
        group[by_g[i]] = label;
    }
    group
}

#[test]
fn criterion_values_are_their_criteria_of_the_responses_asked() {
    let criteria = [
        Method::InfoGain,
        Method::VolumeRemoval,
        Method::Idrl,
        Method::InfoGainPaths,
        Method::VolumeRemovalPaths,
        Method::IdrlPaths,
    ];
    for seed in 0..4u64 {
        let inst = RockConfig::paper(6, RewardSetting::ALL[seed as usize % 3]).generate(seed).unwrap();
        let model = &inst.model;
        let belief = model.prior();
        let n = belief.len();
        for beta in [None, Some(2.0)] {
            let options =
                MethodOptions { operator: Operator::new(beta, None).unwrap(), ..MethodOptions::default() };
            let runner = Runner::new(model, Some(&inst.geometry), options);
            for method in criteria {
                let r = runner.run(method, belief, 3, seed).unwrap();
                let value = r.criterion_value.unwrap_or_else(|| panic!("{method}: no criterion value"));
                let expected = match method.criterion() {
                    Some(Criterion::VolumeRemoval) => {
                        let psi = belief.probabilities();
                        (0..r.responses.num_responses())
                            .map(|j| (0..n).map(|c| psi[c] * r.responses.likelihood(c, j)).sum::<f64>())
                            .map(|p| p * (1.0 - p))
                            .sum()
                    }
                    Some(Criterion::InformationGain) => {
                        information(belief, &r.responses, &(0..n).collect::<Vec<_>>())
                    }
                    _ => information(belief, &r.responses, &return_difference_groups(model, belief)),
                };
                assert!(
                    (value - expected).abs() <= 1e-12,
                    "{method}, beta {beta:?}, seed {seed}: {value} vs {expected}"
                );
                assert_eq!(
                    method.kind() == QueryKind::Trajectory,
                    matches!(r.asked, Asked::Trajectories { .. })
                );
                if let Asked::Trajectories { heuristic, .. } = &r.asked {
                    assert!(heuristic.is_some_and(f64::is_finite), "{method}");
                }
            }
        }
    }
}

#[test]
fn thompson_draws_by_its_seed_and_has_no_value() {
    let inst = RockConfig::paper(5, RewardSetting::One).generate(1).unwrap();
    let runner = Runner::new(&inst.model, Some(&inst.geometry), MethodOptions::default());
    let r = runner.run(Method::Thompson, inst.model.prior(), 2, 7).unwrap();
    assert!(r.criterion_value.is_none());
    assert_eq!(r.method.kind(), QueryKind::Policy);
    let again = runner.run(Method::Thompson, inst.model.prior(), 2, 7).unwrap();
    let (Asked::Policies { policies: a, .. }, Asked::Policies { policies: b, .. }) = (&r.asked, &again.asked)
    else {
        panic!("policy queries")
    };
    assert_eq!(a, b, "the same seed draws the same candidates");
    assert!(runner.run(Method::MaxRegret, inst.model.prior(), 2, 0).unwrap().criterion_value.unwrap() >= 0.0);
}

#[test]
fn no_criterion_asks_a_better_question_than_the_optimal_query() {
    // The optimal query (Theorem 2) has the highest EVOI of every policy query of at most k
    // options under the noiseless operator: no criterion's question may beat it, on seeded
    // rock instances of 4 to 10 candidates, k = 2 and 3.
    let criteria =
        [Method::InfoGain, Method::VolumeRemoval, Method::MaxRegret, Method::Thompson, Method::Idrl];
    for seed in 0..24u64 {
        let n = 4 + (seed % 7) as usize;
        let k = 2 + (seed % 2) as usize;
        let inst = RockConfig::paper(n, RewardSetting::ALL[seed as usize % 3]).generate(seed).unwrap();
        let runner = Runner::new(&inst.model, Some(&inst.geometry), MethodOptions::default());
        let belief = inst.model.prior();
        let optimal = runner.run(Method::Optimal, belief, k, seed).unwrap();
        let scale = optimal.epu.abs().max(optimal.value_without_asking.abs());
        for method in criteria {
            let r = runner.run(method, belief, k, seed).unwrap();
            assert!(
                r.evoi <= optimal.evoi + 1e-9 * scale,
                "{method}, n = {n}, k = {k}, seed {seed}: EVOI {} above the optimal query's {}",
                r.evoi,
                optimal.evoi
            );
        }
    }
}
