//! The joint belief over (candidate, beta): its posterior against Bayes' rule written out, bit
//! for bit; a one-point grid against today's Boltzmann operator, bit for bit; the candidates'
//! marginal after an answer against Bayes' rule under the mixture response model; and a grid
//! whose answers come from one of its betas learning that beta.

use evoi_query::{
    Belief, BetaGrid, JointBelief, OperatorModel, QueryError, Ranking, posterior, weighted_index,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::ranking::plackett_luce;

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn random_case(rng: &mut ChaCha8Rng) -> (usize, usize, Vec<f64>, Belief) {
    let (n, k) = (rng.random_range(2..9), rng.random_range(2..5));
    let scores: Vec<f64> = (0..n * k).map(|_| rng.random_range(-2.0..2.0)).collect();
    let belief = Belief::from_weights((0..n).map(|_| rng.random_range(0.05..1.0)).collect()).unwrap();
    (n, k, scores, belief)
}

#[test]
fn the_joint_posterior_is_bayes_rule_written_out() {
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let mut mixed = 0;
    for case in 0..64 {
        let (n, k, scores, belief) = random_case(&mut rng);
        let grid = BetaGrid::new(vec![0.0, 0.5, 2.0, 10.0], vec![0.1, 0.2, 0.3, 0.4]).unwrap();
        let about_equal = (case % 2 == 1).then_some(0.3);
        let joint = JointBelief::independent(&belief, grid.clone());
        let m = k + usize::from(about_equal.is_some());
        let j = rng.random_range(0..m);
        let likelihood = joint.choice_likelihoods(k, &scores, about_equal, j).unwrap();
        let Some(after) = joint.posterior(&likelihood).unwrap() else { continue };
        // P'(r, g) = psi_r prior_g P_g(j | r) / Z, the products and the sum in the same order.
        let mut weights = Vec::new();
        for r in 0..n {
            for (g, &beta) in grid.betas().iter().enumerate() {
                let operator = OperatorModel::boltzmann(beta).unwrap();
                let operator = about_equal.map_or(operator, |t| operator.with_no_preference(t).unwrap());
                let p = operator.responses_from_scores(n, k, &scores).unwrap().likelihood(r, j);
                weights.push(belief.probabilities()[r] * grid.prior()[g] * p);
            }
        }
        let total: f64 = weights.iter().sum();
        let direct: Vec<f64> = weights.iter().map(|w| w / total).collect();
        assert_eq!(bits(after.probabilities()), bits(&direct), "case {case}");
        // A second answer, once the grid's conditionals differ from candidate to candidate: the
        // candidates' marginal after it is Bayes' rule under the mixture response model.
        let second: Vec<f64> = (0..n * k).map(|_| rng.random_range(-2.0..2.0)).collect();
        let j2 = rng.random_range(0..m);
        let Some(twice) =
            after.posterior(&after.choice_likelihoods(k, &second, about_equal, j2).unwrap()).unwrap()
        else {
            continue;
        };
        let mixture = after.responses(k, &second, about_equal).unwrap();
        let bayes = posterior(&after.candidates(), &mixture, j2).unwrap().unwrap();
        for (a, b) in twice.candidates().probabilities().iter().zip(bayes.probabilities()) {
            assert!((a - b).abs() <= 1e-12 * a.abs().max(*b), "case {case}: {a} vs {b}");
        }
        mixed += 1;
        // A ranking: the pairs' Plackett-Luce likelihoods, grid point by grid point.
        if about_equal.is_none() && k >= 3 {
            let all = Ranking::all(k).unwrap();
            let ranking = all[rng.random_range(0..all.len())];
            let order: Vec<usize> = ranking.order().collect();
            let ranked = joint.ranking_likelihoods(&scores, &ranking, None).unwrap();
            for (i, &l) in ranked.iter().enumerate() {
                let (r, g) = (i / grid.len(), i % grid.len());
                let direct = plackett_luce(&scores[r * k..(r + 1) * k], &order, grid.betas()[g]);
                assert!((l - direct).abs() <= 1e-12 * direct.max(1e-300), "case {case}: {l} vs {direct}");
            }
            assert!(
                joint.ranking_likelihoods(&scores[1..], &ranking, None).is_err(),
                "scores of the wrong length"
            );
        }
    }
    assert!(mixed >= 48, "only {mixed} cases reached the mixture's check");
}

#[test]
fn a_known_beta_is_todays_boltzmann_operator_bit_for_bit() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for case in 0..32 {
        let (n, k, scores, belief) = random_case(&mut rng);
        let beta = [0.5, 2.0, 10.0][case % 3];
        let joint = JointBelief::independent(&belief, BetaGrid::known(beta).unwrap());
        assert_eq!(joint.candidates(), belief);
        let operator = OperatorModel::boltzmann(beta).unwrap();
        let responses = operator.responses_from_scores(n, k, &scores).unwrap();
        assert_eq!(joint.responses(k, &scores, None).unwrap(), responses, "case {case}");
        let j = rng.random_range(0..k);
        let after =
            joint.posterior(&joint.choice_likelihoods(k, &scores, None, j).unwrap()).unwrap().unwrap();
        assert_eq!(after.candidates(), posterior(&belief, &responses, j).unwrap().unwrap(), "case {case}");
        // The grid's marginal is the posterior's total, 1 up to its rounding.
        assert!((after.betas()[0] - 1.0).abs() <= 1e-12, "{:?}", after.betas());
    }
}

/// Answers drawn from the operator of one grid point (beta 2), to 300 random three-option
/// questions between four candidates whose truth is candidate 0: the grid's marginal ends with
/// most of its mass on beta 2, from a uniform prior over 0.25, 0.5, 1, 2, 4 and 8.
#[test]
fn answers_of_one_beta_teach_the_grid_that_beta() {
    let grid = BetaGrid::log_spaced(0.25, 8.0, 6).unwrap();
    assert_eq!(grid.betas()[0], 0.25);
    assert_eq!(grid.betas()[5], 8.0);
    assert!((grid.betas()[3] - 2.0).abs() < 1e-12);
    let true_beta = grid.betas()[3];
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let (n, k) = (4, 3);
    let mut joint = JointBelief::independent(&Belief::uniform(n).unwrap(), grid);
    let operator = OperatorModel::boltzmann(true_beta).unwrap();
    for _ in 0..300 {
        let scores: Vec<f64> = (0..n * k).map(|_| rng.random_range(-1.0..1.0)).collect();
        let truth = operator.responses_from_scores(n, k, &scores).unwrap();
        let j = weighted_index(truth.row(0), &mut rng).unwrap();
        joint = joint.posterior(&joint.choice_likelihoods(k, &scores, None, j).unwrap()).unwrap().unwrap();
    }
    let betas = joint.betas();
    let best = (0..betas.len()).max_by(|&a, &b| betas[a].total_cmp(&betas[b])).unwrap();
    assert_eq!(best, 3, "{betas:?}");
    assert!(betas[3] > 0.5, "{betas:?}");
}

#[test]
fn bad_grids_are_typed_errors() {
    assert!(matches!(BetaGrid::new(vec![], vec![]), Err(QueryError::GridPoints { got: 0, max: 64 })));
    assert!(matches!(BetaGrid::new(vec![1.0, 1.0], vec![0.5, 0.5]), Err(QueryError::BadParameter { .. })));
    assert!(matches!(BetaGrid::new(vec![2.0, 1.0], vec![0.5, 0.5]), Err(QueryError::BadParameter { .. })));
    assert!(matches!(BetaGrid::new(vec![-1.0], vec![1.0]), Err(QueryError::BadParameter { .. })));
    assert!(matches!(BetaGrid::new(vec![f64::NAN], vec![1.0]), Err(QueryError::BadParameter { .. })));
    assert!(matches!(BetaGrid::new(vec![1.0, 2.0], vec![0.5, 0.6]), Err(QueryError::NotNormalised { .. })));
    assert!(matches!(BetaGrid::new(vec![1.0], vec![0.5, 0.5]), Err(QueryError::Dimension { .. })));
    assert!(BetaGrid::log_spaced(0.0, 1.0, 3).is_err());
    assert!(BetaGrid::log_spaced(1.0, 1.0, 3).is_err());
    assert!(BetaGrid::log_spaced(1.0, 2.0, 0).is_err());
    assert!(BetaGrid::log_spaced(1.0, 2.0, 65).is_err());
    assert_eq!(BetaGrid::log_spaced(3.0, 3.0, 1).unwrap(), BetaGrid::known(3.0).unwrap());
    assert!(BetaGrid::scale_free(1.0, 10.0, 3, 0.0).is_err());
    let scaled = BetaGrid::scale_free(1.0, 100.0, 3, 10.0).unwrap();
    assert!(scaled.betas().iter().zip([0.1, 1.0, 10.0]).all(|(a, b)| (a - b).abs() <= 1e-12 * b));
    let joint = JointBelief::independent(&Belief::uniform(2).unwrap(), BetaGrid::known(1.0).unwrap());
    assert!(joint.posterior(&[0.5]).is_err());
    assert!(joint.posterior(&[0.5, f64::NAN]).is_err());
    assert_eq!(joint.posterior(&[0.0, 0.0]).unwrap(), None);
}
