//! A belief's summary: its most likely candidates in order, its support, effective sample size
//! and entropy, by hand and against a full sort on seeded random beliefs.

use evoi_query::Belief;
use proptest::prelude::*;

#[test]
fn a_small_belief_summarised_by_hand() {
    let b = Belief::new(vec![0.25, 0.5, 0.25, 0.0]).unwrap();
    let s = b.summary(2);
    // Ties by index: candidate 0 before candidate 2.
    assert_eq!(s.top, vec![(1, 0.5), (0, 0.25)]);
    assert_eq!(s.support, 3);
    assert!((s.effective_size - 1.0 / 0.375).abs() <= 1e-12 * s.effective_size);
    let entropy = -(0.5 * 0.5f64.ln() + 2.0 * 0.25 * 0.25f64.ln());
    assert!((s.entropy - entropy).abs() <= 1e-12 * entropy);
    assert_eq!(b.summary(0).top, Vec::new());
    assert_eq!(b.summary(10).top.len(), 3, "only candidates with weight are listed");
    // Certain and uniform beliefs.
    let certain = Belief::new(vec![0.0, 1.0]).unwrap().summary(5);
    assert_eq!((certain.support, certain.effective_size, certain.entropy), (1, 1.0, 0.0));
    let n = 1000;
    let uniform = Belief::uniform(n).unwrap().summary(3);
    assert!((uniform.effective_size - n as f64).abs() <= 1e-9 * n as f64);
    assert!((uniform.entropy - (n as f64).ln()).abs() <= 1e-12 * (n as f64).ln());
    assert_eq!(uniform.top, vec![(0, 1.0 / n as f64), (1, 1.0 / n as f64), (2, 1.0 / n as f64)]);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn the_most_likely_are_a_full_sorts_first(
        weights in prop::collection::vec(prop_oneof![Just(0.0), 0.0..1.0f64, Just(0.5)], 1..60),
        top in 0usize..70,
    ) {
        prop_assume!(weights.iter().any(|w| *w > 0.0));
        let b = Belief::from_weights(weights).unwrap();
        let p = b.probabilities();
        let mut sorted: Vec<usize> = b.support().collect();
        sorted.sort_by(|x, y| p[*y].total_cmp(&p[*x]).then(x.cmp(y)));
        let s = b.summary(top);
        let expected: Vec<(usize, f64)> = sorted.iter().take(top).map(|&r| (r, p[r])).collect();
        prop_assert_eq!(s.top, expected);
        prop_assert_eq!(s.support, sorted.len());
        prop_assert!(s.effective_size >= 1.0 - 1e-12 && s.effective_size <= sorted.len() as f64 * (1.0 + 1e-12));
        prop_assert!(s.entropy >= 0.0 && s.entropy <= (sorted.len() as f64).ln() * (1.0 + 1e-12) + 1e-15);
    }
}
