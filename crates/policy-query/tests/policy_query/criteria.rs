//! The criterion methods on seeded random models under a noiseless and a Boltzmann operator:
//! each value equals its definition computed directly from the query asked, information gain
//! and volume removal pick the best second option over every candidate optimum, max-regret's
//! pair is the best of all pairs (brute force), and Thompson asks drawn candidates' optima.

use evoi_policy_query::{Criterion, GreedyOptions, criterion_query};
use evoi_query::{OperatorModel, QuerySize, RewardUncertainMdp, information_gain, volume_removal};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::common;

fn responses(
    model: &RewardUncertainMdp,
    policies: &[evoi_mdp::Policy],
    operator: OperatorModel,
) -> evoi_query::ResponseModel {
    operator.responses(&model.value_matrix(policies).unwrap())
}

proptest! {
    #![proptest_config(evoi_testkit::proptest_config(64))]

    #[test]
    fn criterion_values_equal_their_definitions(seed in any::<u64>()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = rng.random_range(2..=6);
        let states = rng.random_range(4..12);
        let model = common::random_model(&mut rng, n, states, -1.0, false);
        let belief = model.prior();
        let operator = if seed % 2 == 0 { OperatorModel::noiseless() } else { OperatorModel::boltzmann(3.0).unwrap() };
        let k = QuerySize::new(2, n).unwrap();
        let options = GreedyOptions::default();
        let optima = model.candidate_optima().unwrap();
        let tol = 1e-12;
        let run = |c: Criterion| criterion_query(&model, belief, k, c, operator, &options, &mut ChaCha8Rng::seed_from_u64(seed)).unwrap();

        type Direct = fn(&evoi_query::Belief, &evoi_query::ResponseModel) -> Result<f64, evoi_query::QueryError>;
        for (criterion, direct) in [
            (Criterion::InformationGain, information_gain as Direct),
            (Criterion::VolumeRemoval, volume_removal as Direct),
        ] {
            let q = run(criterion);
            let value = q.value.unwrap();
            let asked = direct(belief, &responses(&model, &q.query.policies, operator)).unwrap();
            prop_assert!((value - asked).abs() <= tol, "{:?}: {} vs {}", criterion, value, asked);
            // The first option is the belief's optimum; the second is at least as good as
            // every candidate optimum of other values beside it (a query asks no option
            // twice, though a noisy operator's coin flip between two equal ones would "remove
            // volume").
            let first = q.query.policies[0].clone();
            prop_assert_eq!(&first, &model.optimal_for(belief).unwrap().policy);
            let first_values = model.values(&first).unwrap();
            for r in (0..n).filter(|&r| model.values(&optima.policy(r)).unwrap() != first_values) {
                let pair = [first.clone(), optima.policy(r)];
                let other = direct(belief, &responses(&model, &pair, operator)).unwrap();
                prop_assert!(value >= other - tol, "{:?}: {} below {} with candidate {}'s optimum", criterion, value, other, r);
            }
        }

        // Max-regret: the best pair of candidates with distinct optima, by brute force.
        let q = run(Criterion::MaxRegret);
        let w = belief.probabilities();
        let v: Vec<Vec<f64>> = (0..n).map(|i| model.values(&optima.policy(i)).unwrap()).collect();
        let max = optima.max_values();
        let mut best = None::<f64>;
        for i in 0..n {
            for j in i + 1..n {
                if optima.distinct_of(i) != optima.distinct_of(j) {
                    let x = w[i] * w[j] * ((max[j] - v[i][j]) + (max[i] - v[j][i]));
                    best = Some(best.map_or(x, |b: f64| b.max(x)));
                }
            }
        }
        match best {
            Some(b) => {
                prop_assert!((q.value.unwrap() - b).abs() <= tol * b.abs().max(1.0), "max-regret {:?} vs {}", q.value, b);
                prop_assert_eq!(q.query.policies.len(), 2);
            }
            None => prop_assert_eq!(q.query.policies.len(), 1),
        }

        // Thompson: the same draws for the same seed, each option a candidate optimum, none repeated.
        let q = run(Criterion::Thompson);
        prop_assert!(q.value.is_none());
        let again = run(Criterion::Thompson);
        prop_assert_eq!(&q.query.policies, &again.query.policies);
        for p in &q.query.policies {
            prop_assert!((0..n).any(|r| &optima.policy(r) == p));
        }
        let distinct: std::collections::HashSet<_> = q.query.policies.iter().collect();
        prop_assert_eq!(distinct.len(), q.query.policies.len());
    }
}

/// A belief on candidates that share one optimum, late in the order: max-regret asks that
/// optimum alone (its candidate, not the one of the same position among all candidates).
#[test]
fn max_regret_on_a_belief_whose_candidates_share_an_optimum() {
    for seed in 0..8u64 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = 6;
        let model = common::random_model(&mut rng, n, 8, -1.0, false);
        let optima = model.candidate_optima().unwrap();
        let last = n - 1;
        let mut weights = vec![0.0; n];
        weights[last] = 1.0;
        let belief = evoi_query::Belief::from_weights(weights).unwrap();
        let k = QuerySize::new(1, n).unwrap();
        let q = criterion_query(
            &model,
            &belief,
            k,
            Criterion::MaxRegret,
            OperatorModel::noiseless(),
            &GreedyOptions::default(),
            &mut ChaCha8Rng::seed_from_u64(0),
        )
        .unwrap();
        assert_eq!(q.query.policies, vec![optima.policy(last)], "seed {seed}");
        assert_eq!(q.value, Some(0.0));
    }
}

/// IDRL's value is the information about G(r) = V_r(pi_1) - V_r(pi_2), computed here in its
/// Kullback-Leibler form from the two optima of largest belief mass.
#[test]
fn idrl_informs_about_the_return_difference() {
    for seed in 0..16u64 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = rng.random_range(3..=6);
        let model = common::random_model(&mut rng, n, 8, -1.0, false);
        let belief = model.prior();
        let operator =
            if seed % 2 == 0 { OperatorModel::noiseless() } else { OperatorModel::boltzmann(3.0).unwrap() };
        let k = QuerySize::new(3, n).unwrap();
        let q = criterion_query(
            &model,
            belief,
            k,
            Criterion::ReturnDifference,
            operator,
            &GreedyOptions::default(),
            &mut ChaCha8Rng::seed_from_u64(0),
        )
        .unwrap();
        let optima = model.candidate_optima().unwrap();
        let w = belief.probabilities();
        let mut mass = vec![0.0; optima.num_distinct()];
        for r in 0..n {
            mass[optima.distinct_of(r)] += w[r];
        }
        let mut order: Vec<usize> = (0..mass.len()).collect();
        order.sort_by(|&a, &b| mass[b].total_cmp(&mass[a]).then(a.cmp(&b)));
        let expected = if order.len() < 2 {
            0.0
        } else {
            let (a, b) = (optima.distinct_policy(order[0]), optima.distinct_policy(order[1]));
            let (va, vb) = (model.values(&a).unwrap(), model.values(&b).unwrap());
            let g: Vec<f64> = (0..n).map(|r| va[r] - vb[r]).collect();
            let resp = responses(&model, &q.query.policies, operator);
            let m = resp.num_responses();
            let p: Vec<f64> = (0..m).map(|j| (0..n).map(|r| w[r] * resp.likelihood(r, j)).sum()).collect();
            // Groups: candidates sorted by G, a new one wherever G rises by more than 1e-9 of
            // the value scale (docs/CRITERIA.md).
            let mut by_g: Vec<usize> = (0..n).collect();
            by_g.sort_by(|&x, &y| g[x].total_cmp(&g[y]).then(x.cmp(&y)));
            let mut group = vec![0usize; n];
            for i in 1..n {
                let rise = g[by_g[i]] - g[by_g[i - 1]] > 1e-9 * optima.value_scale();
                group[by_g[i]] = group[by_g[i - 1]] + usize::from(rise);
            }
            let mut info = 0.0;
            for label in 0..n {
                let members: Vec<usize> = (0..n).filter(|&s| group[s] == label).collect();
                let pg: f64 = members.iter().map(|&s| w[s]).sum();
                for j in 0..m {
                    let joint: f64 = members.iter().map(|&s| w[s] * resp.likelihood(s, j)).sum();
                    if joint > 0.0 {
                        info += joint * (joint / (pg * p[j])).ln();
                    }
                }
            }
            info.max(0.0)
        };
        let value = q.value.unwrap();
        assert!((value - expected).abs() <= 1e-12, "seed {seed}: {value} vs {expected}");
    }
}
