//! Ranked answers: orders and their indices, the Plackett-Luce likelihood against a direct
//! product of exponentials, the noiseless order, a two-option ranking as a choice, and a
//! three-option ranking at least as informative as a choice on seeded rock instances.

use evoi_query::{
    Belief, MAX_RANKED_OPTIONS, OperatorModel, QueryError, Ranking, epu, posterior, posterior_from,
};
use evoi_rock::{RewardSetting, RockConfig};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
}

#[test]
fn orders_are_numbered_lexicographically_and_checked() {
    for k in 0..=MAX_RANKED_OPTIONS {
        let all = Ranking::all(k).unwrap();
        assert_eq!(all.len(), (1..=k).product::<usize>());
        for (i, ranking) in all.iter().enumerate() {
            assert_eq!(ranking.index(), i);
            assert_eq!(ranking.len(), k);
            let order: Vec<usize> = ranking.order().collect();
            assert_eq!(Ranking::new(&order, k).unwrap(), *ranking);
        }
        // Lexicographic: each order is below the next.
        let orders: Vec<Vec<usize>> = all.iter().map(|r| r.order().collect()).collect();
        assert!(orders.windows(2).all(|w| w[0] < w[1]));
    }
    for (order, k) in [(vec![0, 0, 1], 3), (vec![0, 1], 3), (vec![0, 1, 3], 3), (vec![1, 0, 2, 3], 3)] {
        assert!(matches!(Ranking::new(&order, k), Err(QueryError::NotARanking { .. })), "{order:?}");
    }
    assert!(matches!(Ranking::new(&[0, 1, 2, 3, 4, 5], 6), Err(QueryError::TooManyToRank { k: 6, max: 5 })));
    assert!(matches!(Ranking::all(6), Err(QueryError::TooManyToRank { .. })));
}

/// With "about equal": a candidate who would say it gives no ranking, the others rank as
/// without it, and the ranked model ends with the choice model's "about equal" column.
#[test]
fn an_operator_who_may_say_about_equal_ranks_only_when_she_would_not() {
    for rationality in [OperatorModel::noiseless(), OperatorModel::boltzmann(2.0).unwrap()] {
        let operator = rationality.with_no_preference(0.1).unwrap();
        // Candidate 0's two best are 0.05 apart; candidate 1's are 1 apart.
        let scores = [1.0, 0.95, -1.0, 2.0, 0.0, 1.0];
        let ranked = operator.ranked_responses(2, 3, &scores).unwrap();
        assert_eq!(ranked.num_responses(), 7);
        let choice = operator.responses_from_scores(2, 3, &scores).unwrap();
        for ranking in Ranking::all(3).unwrap() {
            assert_eq!(operator.ranking_likelihood(&scores[..3], &ranking).unwrap(), 0.0);
            assert_eq!(
                operator.ranking_likelihood(&scores[3..], &ranking).unwrap(),
                rationality.ranking_likelihood(&scores[3..], &ranking).unwrap()
            );
        }
        for r in 0..2 {
            assert_eq!(ranked.likelihood(r, 6), choice.likelihood(r, 3));
        }
    }
}

/// P(order | r) = prod_i exp(beta s_(i)) / sum_{l >= i} exp(beta s_(l)), written out.
pub(crate) fn plackett_luce(scores: &[f64], order: &[usize], beta: f64) -> f64 {
    (0..order.len())
        .map(|i| {
            let numerator = (beta * scores[order[i]]).exp();
            let denominator: f64 = order[i..].iter().map(|&j| (beta * scores[j]).exp()).sum();
            numerator / denominator
        })
        .product()
}

#[test]
fn the_posterior_after_a_ranking_is_the_plackett_luce_product() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut checked = 0;
    for case in 0..64 {
        let (n, k) = (rng.random_range(2..8), rng.random_range(2..=MAX_RANKED_OPTIONS));
        let beta = [0.5, 2.0, 10.0][case % 3];
        let scores: Vec<f64> = (0..n * k).map(|_| rng.random_range(-1.0..1.0)).collect();
        let weights: Vec<f64> = (0..n).map(|_| rng.random_range(0.1..1.0)).collect();
        let belief = Belief::from_weights(weights).unwrap();
        let operator = OperatorModel::boltzmann(beta).unwrap();
        let all = Ranking::all(k).unwrap();
        let ranking = all[rng.random_range(0..all.len())];
        let order: Vec<usize> = ranking.order().collect();
        let likelihoods = operator.ranking_likelihoods(n, &scores, &ranking).unwrap();
        let after = posterior_from(&belief, &likelihoods).unwrap().unwrap();
        let direct: Vec<f64> = (0..n)
            .map(|r| belief.probabilities()[r] * plackett_luce(&scores[r * k..(r + 1) * k], &order, beta))
            .collect();
        let total: f64 = direct.iter().sum();
        for (got, want) in after.probabilities().iter().zip(&direct) {
            assert!(close(*got, want / total), "case {case}: {got} vs {}", want / total);
        }
        // The model over all k! orders: its rows are distributions, its response at the
        // ranking's index gives the same posterior bit for bit, and its first position is the
        // choice model.
        let ranked = operator.ranked_responses(n, k, &scores).unwrap();
        assert_eq!(posterior(&belief, &ranked, ranking.index()).unwrap().unwrap(), after);
        let choice = operator.responses_from_scores(n, k, &scores).unwrap();
        for r in 0..n {
            for j in 0..k {
                let first: f64 = all
                    .iter()
                    .filter(|s| s.order().next() == Some(j))
                    .map(|s| ranked.likelihood(r, s.index()))
                    .sum();
                assert!(
                    close(first, choice.likelihood(r, j)),
                    "case {case}: {first} vs {}",
                    choice.likelihood(r, j)
                );
            }
        }
        checked += 1;
    }
    assert_eq!(checked, 64);
}

#[test]
fn a_noiseless_operator_ranks_by_score_with_ties_to_the_lower_option() {
    let operator = OperatorModel::noiseless();
    // Options 0 and 2 tie exactly: the order is 1, then 0, then 2. Options 1 and 2 of the
    // second row are 1e-7 apart, within the tolerance of the row's scale (1e-9 of 1000) though
    // not of their own (1e-9 of 1): they tie, at the second position as at the first.
    for (scores, order) in
        [(vec![0.5, 2.0, 0.5, -1.0], [1, 0, 2, 3]), (vec![1000.0, 1.0, 1.0 + 1e-7, -5.0], [0, 1, 2, 3])]
    {
        for ranking in Ranking::all(4).unwrap() {
            let p = operator.ranking_likelihood(&scores, &ranking).unwrap();
            let expected = if ranking.order().eq(order) { 1.0 } else { 0.0 };
            assert_eq!(p, expected, "{scores:?}: {:?}", ranking.order().collect::<Vec<_>>());
        }
    }
}

#[test]
fn a_two_option_ranking_is_the_choice_bit_for_bit() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for operator in [OperatorModel::noiseless(), OperatorModel::boltzmann(3.0).unwrap()] {
        let n = 6;
        let scores: Vec<f64> = (0..2 * n).map(|_| rng.random_range(-2.0..2.0)).collect();
        let belief = Belief::uniform(n).unwrap();
        let choice = operator.responses_from_scores(n, 2, &scores).unwrap();
        for j in 0..2 {
            let ranking = Ranking::new(&[j, 1 - j], 2).unwrap();
            let likelihoods = operator.ranking_likelihoods(n, &scores, &ranking).unwrap();
            assert_eq!(
                posterior_from(&belief, &likelihoods).unwrap(),
                posterior(&belief, &choice, j).unwrap()
            );
        }
    }
}

/// On 64 seeded rock instances (n = 4 to 8), a query of three candidates' optimal plans: its
/// EPU when the operator ranks the three is at least its EPU when she picks one (a ranking
/// refines the choice), under the noiseless operator, beta 0.5, 2 and 10, and beta 2 with
/// "about equal".
#[test]
fn a_three_option_ranking_is_at_least_as_informative_as_a_choice() {
    let mut gains = [0.0; 5];
    let mut more = [0; 5];
    for seed in 0..64_u64 {
        let n = 4 + (seed % 5) as usize;
        let inst = RockConfig::paper(n, RewardSetting::ALL[seed as usize % 3]).generate(seed).unwrap();
        let model = &inst.model;
        let optima = model.candidate_optima().unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut picked: Vec<usize> = Vec::new();
        while picked.len() < 3 {
            let r = rng.random_range(0..n);
            if !picked.contains(&r) {
                picked.push(r);
            }
        }
        let policies: Vec<_> = picked.iter().map(|&r| optima.policy(r)).collect();
        let values = model.value_matrix(&policies).unwrap();
        let scores: Vec<f64> = (0..n).flat_map(|r| values.row(r).to_vec()).collect();
        let spread = scores.iter().fold(f64::NEG_INFINITY, |m, &v| m.max(v))
            - scores.iter().fold(f64::INFINITY, |m, &v| m.min(v));
        let operators = [
            OperatorModel::noiseless(),
            OperatorModel::boltzmann(0.5).unwrap(),
            OperatorModel::boltzmann(2.0).unwrap(),
            OperatorModel::boltzmann(10.0).unwrap(),
            // "About equal" within 5% of the values' spread.
            OperatorModel::boltzmann(2.0).unwrap().with_no_preference(0.05 * spread).unwrap(),
        ];
        // Sums over other posteriors in another order: equal up to rounding at the values' scale.
        let tolerance = 1e-10 * scores.iter().fold(1e-300_f64, |m, v| m.max(v.abs()));
        for (o, operator) in operators.iter().enumerate() {
            let choice = epu(model, model.prior(), &operator.responses(&values)).unwrap();
            let ranked =
                epu(model, model.prior(), &operator.ranked_responses(n, 3, &scores).unwrap()).unwrap();
            assert!(ranked >= choice - tolerance, "seed {seed}, operator {o}: {ranked} < {choice}");
            gains[o] += (ranked - choice) / 64.0;
            more[o] += usize::from(ranked > choice + tolerance);
        }
    }
    // The refinement is strict somewhere under noise: the second choice carries information.
    assert!(more[1] > 0 && more[3] > 0, "{more:?}");
    println!(
        "mean EPU gain of ranking over choosing (noiseless, beta 0.5, 2, 10, 2 with about equal): {gains:?}; strictly more in {more:?} of 64"
    );
}
