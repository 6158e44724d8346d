//! The study's statistics: hand-computed intervals and signed-rank tests, the exact test against
//! every sign flip, and whole studies: units that do not grow with copied seeds, intervals that
//! narrow with seeds that count, and paired verdicts.

use evoi_domain::Domain;
use evoi_methods::{Method, Settings};
use evoi_session::SessionSettings;
use evoi_study::{
    IntervalKind, SimulateOptions, SimulatedRound, Summary, Unit, interval, signed_rank, simulate, summarise,
};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(f64::MIN_POSITIVE)
}

#[test]
fn the_t_interval_of_one_to_five_is_hand_computed() {
    // mean 3, sd sqrt(2.5), t(0.975, 4) = 2.7764451052.
    let i = interval(&[1.0, 2.0, 3.0, 4.0, 5.0], IntervalKind::StudentT, 0);
    let half = 2.776_445_105_2 * 2.5f64.sqrt() / 5f64.sqrt();
    let (lo, hi) = i.bounds.expect("5 units give an interval");
    assert!(i.mean == 3.0 && i.units == 5);
    assert!(close(lo, 3.0 - half, 1e-9) && close(hi, 3.0 + half, 1e-9), "{lo} {hi}");
    // One unit: a mean and no interval; a constant: an interval of width 0.
    assert_eq!(interval(&[2.0], IntervalKind::StudentT, 0).bounds, None);
    assert_eq!(interval(&[2.0; 7], IntervalKind::Bootstrap, 0).bounds, Some((2.0, 2.0)));
}

#[test]
fn the_bootstrap_is_seeded_and_agrees_with_t_on_many_units() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let xs: Vec<f64> = (0..2000).map(|_| rng.random_range(0.0..1.0)).collect();
    let b = interval(&xs, IntervalKind::Bootstrap, 7);
    assert_eq!(b, interval(&xs, IntervalKind::Bootstrap, 7), "the same seed, the same interval");
    let (t, b) = (interval(&xs, IntervalKind::StudentT, 0).bounds.unwrap(), b.bounds.unwrap());
    let width = t.1 - t.0;
    assert!((t.0 - b.0).abs() < 0.1 * width && (t.1 - b.1).abs() < 0.1 * width, "{t:?} {b:?}");
}

#[test]
fn signed_ranks_are_hand_computed() {
    // Five positive differences: the most extreme of 32 sign patterns, on both sides.
    let t = signed_rank(&[1.0, 2.0, 3.0, 4.0, 5.0], 0.0);
    assert!(t.nonzero == 5 && t.lean == 15.0 && close(t.p, 2.0 / 32.0, 1e-12), "{t:?}");
    // -2 among them: W+ = 13; sums of at least 13 are 3 of 32 patterns.
    let t = signed_rank(&[1.0, -2.0, 3.0, 4.0, 5.0], 0.0);
    assert!(t.lean == 11.0 && close(t.p, 6.0 / 32.0, 1e-12), "{t:?}");
    // Zeros are dropped; all zeros: nothing to tell.
    let t = signed_rank(&[0.0, 1e-15, 0.0], 1e-12);
    assert!(t.nonzero == 0 && t.p == 1.0 && t.lean == 0.0, "{t:?}");
}

proptest! {
    #![proptest_config(evoi_testkit::proptest_config(64))]

    /// The exact p-value is the share of the 2^u sign patterns at least as extreme, counted one
    /// by one, ties (midranks) included.
    #[test]
    fn the_exact_signed_rank_test_counts_every_sign_flip(seed in any::<u64>()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let u = rng.random_range(1..=12usize);
        let d: Vec<f64> = (0..u)
            .map(|_| {
                let m = rng.random_range(1..=4) as f64;
                if rng.random_bool(0.5) { m } else { -m }
            })
            .collect();
        let t = signed_rank(&d, 0.0);
        // Midranks of |d|.
        let rank = |x: f64| {
            let below = d.iter().filter(|y| y.abs() < x.abs()).count() as f64;
            let equal = d.iter().filter(|y| y.abs() == x.abs()).count() as f64;
            below + (equal + 1.0) / 2.0
        };
        let ranks: Vec<f64> = d.iter().map(|&x| rank(x)).collect();
        let observed: f64 = d.iter().zip(&ranks).filter(|(x, _)| **x > 0.0).map(|(_, r)| r).sum();
        let (mut low, mut high) = (0u64, 0u64);
        for pattern in 0..1u64 << u {
            let w: f64 = ranks.iter().enumerate().filter(|(i, _)| pattern >> i & 1 == 1).map(|(_, r)| r).sum();
            low += u64::from(w <= observed + 1e-9);
            high += u64::from(w >= observed - 1e-9);
        }
        let p = (2.0 * low.min(high) as f64 / (1u64 << u) as f64).min(1.0);
        prop_assert!(close(t.p, p, 1e-12), "{} against {p} for {d:?}", t.p);
    }
}

#[test]
fn past_the_exact_range_the_normal_approximation_is_close() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let d: Vec<f64> = (0..evoi_study::EXACT_RANKS + 1).map(|_| rng.random_range(-0.8..1.0)).collect();
    let approx = signed_rank(&d, 0.0).p;
    let exact = signed_rank(&d[..evoi_study::EXACT_RANKS], 0.0).p;
    assert!(approx < 1.0 && exact < 1.0 && close(approx, exact, 0.5), "{approx} {exact}");
}

fn rock() -> Domain {
    evoi_domain_file::load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/domains/rock-collection.toml"),
    )
    .expect("the example")
}

fn study(
    domain: &Domain,
    methods: &[Method],
    seeds: usize,
    beta: Option<f64>,
) -> (Vec<SimulatedRound>, SimulateOptions) {
    let session = SessionSettings {
        k: 2,
        rounds: 2,
        options: Settings { beta, ..Settings::default() },
        ..SessionSettings::with_method(Method::Greedy)
    };
    let truths = (0..domain.model().num_candidates()).collect();
    let options = SimulateOptions { session, methods: methods.to_vec(), seeds, seed: 0, truths };
    (simulate(domain, &options, 2, &|| ()).expect("the study runs"), options)
}

fn summary(domain: &Domain, methods: &[Method], seeds: usize, beta: Option<f64>) -> Summary {
    let (rows, options) = study(domain, methods, seeds, beta);
    summarise(&rows, &options, IntervalKind::StudentT)
}

#[test]
fn sessions_every_seed_repeats_give_the_same_interval_for_1_5_and_50_seeds() {
    let domain = rock();
    let n = domain.model().num_candidates();
    let one = summary(&domain, &[Method::Greedy], 1, None);
    for seeds in [5, 50] {
        let more = summary(&domain, &[Method::Greedy], seeds, None);
        assert_eq!(more.curves, one.curves, "{seeds} seeds");
    }
    assert!(one.curves[0].iter().all(|p| p.unit == Unit::Truth && p.regret.units == n));
    assert!(one.curves[0][1].regret.bounds.is_some());
}

#[test]
fn a_boltzmann_studys_interval_narrows_with_seeds() {
    let domain = rock();
    let width = |seeds| {
        let s = summary(&domain, &[Method::Greedy], seeds, Some(0.1));
        let p = &s.curves[0][2];
        assert_eq!((p.unit, p.regret.units), (Unit::Session, seeds * domain.model().num_candidates()));
        let (lo, hi) = p.regret.bounds.unwrap();
        hi - lo
    };
    let (five, fifty) = (width(5), width(50));
    assert!(fifty < 0.6 * five, "5 seeds: {five}, 50 seeds: {fifty}");
}

#[test]
fn the_paired_test_cannot_tell_a_method_from_itself_and_finds_greedy_better_than_random() {
    let domain = rock();
    // A method against a copy of itself: every difference 0.
    let (rows, mut options) = study(&domain, &[Method::Greedy], 3, Some(1.0));
    let copy: Vec<SimulatedRound> =
        rows.iter().map(|r| SimulatedRound { method: Method::BestKnown, ..r.clone() }).collect();
    let both: Vec<SimulatedRound> = rows.iter().cloned().chain(copy).collect();
    options.methods = vec![Method::Greedy, Method::BestKnown];
    let s = summarise(&both, &options, IntervalKind::StudentT);
    for p in &s.paired[0] {
        assert!(p.better().is_none() && p.test.nonzero == 0 && p.difference.mean == 0.0, "{p:?}");
    }
    // Greedy against random after one answer.
    let s = summary(&domain, &[Method::Greedy, Method::Random], 100, None);
    let p = &s.paired[0][1];
    assert_eq!(p.unit, Unit::Session, "random's seeds count");
    assert_eq!(p.better(), Some(Method::Greedy), "{p:?}");
    assert!(p.difference.bounds.unwrap().1 < 0.0, "{p:?}");
}

#[test]
fn a_study_without_truths_is_refused_and_an_empty_summary_is_empty() {
    let domain = rock();
    let (_, mut options) = study(&domain, &[Method::Greedy], 1, None);
    options.truths.clear();
    let e = simulate(&domain, &options, 1, &|| ()).expect_err("no truth").to_string();
    assert!(e.contains("at least one method, one truth"), "{e}");
    let s = summarise(&[], &options, IntervalKind::StudentT);
    assert!(s.curves.is_empty() && s.paired.is_empty());
}
