//! The query criteria against their definitions: hand-computed cases, and on seeded random
//! beliefs and response models, the mutual information in its Kullback-Leibler form
//! sum_{r,j} psi_r P(j | r) ln(P(j | r) / p_j) and volume removal as sum_j p_j (1 - p_j).

use evoi_query::{Belief, ResponseModel, information_about, information_gain, volume_removal};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0)
}

#[test]
fn two_candidates_each_answering_their_own_option() {
    let belief = Belief::from_weights(vec![0.5, 0.5]).unwrap();
    let responses = ResponseModel::from_likelihoods(2, 2, vec![1.0, 0.0, 0.0, 1.0]).unwrap();
    assert!(close(information_gain(&belief, &responses).unwrap(), 2f64.ln()));
    assert!(close(volume_removal(&belief, &responses).unwrap(), 0.5));
    // About a function that tells them apart: all of it; about one that does not: nothing.
    assert!(close(information_about(&belief, &responses, &[0, 1]).unwrap(), 2f64.ln()));
    assert_eq!(information_about(&belief, &responses, &[0, 0]).unwrap(), 0.0);
}

#[test]
fn a_noisy_answer_by_hand() {
    // psi = (0.6, 0.4), P(. | 0) = (0.8, 0.2), P(. | 1) = (0.3, 0.7): p = (0.6, 0.4).
    let belief = Belief::from_weights(vec![0.6, 0.4]).unwrap();
    let responses = ResponseModel::from_likelihoods(2, 2, vec![0.8, 0.2, 0.3, 0.7]).unwrap();
    let h = |p: &[f64]| -p.iter().map(|x: &f64| x * x.ln()).sum::<f64>();
    let expected = h(&[0.6, 0.4]) - 0.6 * h(&[0.8, 0.2]) - 0.4 * h(&[0.3, 0.7]);
    assert!(close(information_gain(&belief, &responses).unwrap(), expected));
    assert!(close(volume_removal(&belief, &responses).unwrap(), 1.0 - 0.36 - 0.16));
    // A mismatched number of groups is refused.
    assert!(information_about(&belief, &responses, &[0]).is_err());
}

proptest! {
    #![proptest_config(evoi_testkit::proptest_config(64))]

    #[test]
    fn criteria_equal_their_definitions(seed in any::<u64>()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = rng.random_range(1..8);
        let m = rng.random_range(1..5);
        let belief = Belief::from_weights((0..n).map(|_| rng.random_range(0.0..1.0) + 1e-3).collect()).unwrap();
        // Rows with some zeros (a noiseless operator's) and some spread (a Boltzmann one's).
        let mut likelihood = Vec::new();
        for _ in 0..n {
            let row: Vec<f64> = (0..m).map(|_| if rng.random_bool(0.3) { 0.0 } else { rng.random_range(0.01..1.0) }).collect();
            let row = if row.iter().sum::<f64>() == 0.0 { (0..m).map(|j| if j == 0 { 1.0 } else { 0.0 }).collect() } else { row };
            let total: f64 = row.iter().sum();
            likelihood.extend(row.iter().map(|x| x / total));
        }
        let responses = ResponseModel::from_likelihoods(n, m, likelihood).unwrap();
        let psi = belief.probabilities();
        let p: Vec<f64> = (0..m).map(|j| (0..n).map(|r| psi[r] * responses.likelihood(r, j)).sum()).collect();
        let mut kl = 0.0;
        for r in 0..n {
            for j in 0..m {
                let l = responses.likelihood(r, j);
                if l > 0.0 {
                    kl += psi[r] * l * (l / p[j]).ln();
                }
            }
        }
        let gain = information_gain(&belief, &responses).unwrap();
        prop_assert!((gain - kl.max(0.0)).abs() <= 1e-12, "{} vs {}", gain, kl);
        let removal: f64 = p.iter().map(|x| x * (1.0 - x)).sum();
        prop_assert!((volume_removal(&belief, &responses).unwrap() - removal).abs() <= 1e-12);
        // Information about a grouping: the same Kullback-Leibler form over (group, answer).
        let groups = rng.random_range(1..=n);
        let group: Vec<usize> = (0..n).map(|_| rng.random_range(0..groups)).collect();
        let mut about = 0.0;
        for g in 0..groups {
            let mass: f64 = (0..n).filter(|&r| group[r] == g).map(|r| psi[r]).sum();
            for j in 0..m {
                let joint: f64 = (0..n).filter(|&r| group[r] == g).map(|r| psi[r] * responses.likelihood(r, j)).sum();
                if joint > 0.0 {
                    about += joint * (joint / (mass * p[j])).ln();
                }
            }
        }
        let got = information_about(&belief, &responses, &group).unwrap();
        prop_assert!((got - about.max(0.0)).abs() <= 1e-12, "{} vs {}", got, about);
        // Each candidate its own group: the information about the candidate.
        let own: Vec<usize> = (0..n).collect();
        prop_assert!((information_about(&belief, &responses, &own).unwrap() - gain).abs() <= 1e-12);
    }
}
