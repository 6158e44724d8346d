//! The backend `auto` picks, and the reason it gives: the exact enumeration while its
//! predicted time is within the budget (or no longer than the ascent's), the ascent beyond it
//! and beyond the candidates whose subsets can be enumerated.

use evoi_policy_query::{
    DEFAULT_EXACT_BUDGET, EXACT_BOUND_WORK, ExactBudget, GreedyBackend, GreedyOptions, PolicyQueryError,
    SECONDS_PER_PARTITION_STEP, SECONDS_PER_UNIT, enumeration_work, greedy, max_enumerated,
};
use evoi_query::QuerySize;
use evoi_rock::{RewardSetting, RockConfig};

fn budget(seconds: f64) -> ExactBudget {
    ExactBudget::new(seconds).unwrap()
}

#[test]
fn auto_runs_the_enumeration_within_its_budget_and_the_ascent_beyond_it() {
    // The paper's 5 x 30 grid: 450 state-action pairs.
    for (n, k, seconds, expected) in [
        (10, 4, DEFAULT_EXACT_BUDGET, GreedyBackend::Enumeration),
        (14, 4, DEFAULT_EXACT_BUDGET, GreedyBackend::Enumeration),
        (15, 4, DEFAULT_EXACT_BUDGET, GreedyBackend::Ascent),
        (16, 4, DEFAULT_EXACT_BUDGET, GreedyBackend::Ascent),
        (16, 4, 1.0, GreedyBackend::Enumeration),
        // The partition program counts: 0.076 s of solves fit 0.08 s, with its 0.017 s they
        // do not.
        (14, 8, 0.08, GreedyBackend::Ascent),
        (14, 8, 0.1, GreedyBackend::Enumeration),
        // No budget: the enumeration only where it is no slower than the ascent.
        (16, 4, 0.0, GreedyBackend::Ascent),
        (3, 2, 0.0, GreedyBackend::Enumeration),
    ] {
        let m = RockConfig::paper(n, RewardSetting::One).generate(1).unwrap().model;
        let choice = GreedyBackend::Auto.choose(&m, k, budget(seconds));
        assert_eq!(choice.backend, expected, "n = {n}, budget {seconds}: {}", choice.reason);
        // The predictions are the documented unit counts, whatever machine runs this: the
        // subsets' solves, with the partition program that makes the bound exact where it runs.
        let per_solve = (m.mdp().num_pairs() + n) as f64 * SECONDS_PER_UNIT;
        let steps = (k - 1) as f64 * 3f64.powi(n as i32);
        let partition = if steps <= EXACT_BOUND_WORK { steps * SECONDS_PER_PARTITION_STEP } else { 0.0 };
        let pairs = m.mdp().num_pairs();
        assert_eq!(enumeration_work(n, pairs), ((1u64 << n) - 1) as f64 * (pairs + n) as f64);
        assert_eq!(
            choice.enumeration_seconds,
            Some(enumeration_work(n, pairs) * SECONDS_PER_UNIT + partition)
        );
        assert_eq!(choice.ascent_seconds, Some(3.0 * n as f64 * (k - 1) as f64 * per_solve));
        let word = if expected == GreedyBackend::Enumeration {
            "auto: the exact enumeration"
        } else {
            "auto: the ascent"
        };
        assert!(choice.reason.starts_with(word), "{}", choice.reason);
        let b = format!("{seconds}");
        if seconds > 0.0 {
            assert!(choice.reason.contains(&format!("budget of {b} s")), "{}", choice.reason);
        }
        // What greedy reports is that choice.
        let options = GreedyOptions { exact_budget: budget(seconds), ..GreedyOptions::default() };
        let g = greedy(&m, m.prior(), QuerySize::new(k, n).unwrap(), &options).unwrap();
        assert_eq!(g.choice, choice);
    }
}

#[test]
fn a_named_backend_runs_as_named_and_past_the_enumeration_limit_auto_says_why() {
    let m = RockConfig::paper(12, RewardSetting::One).generate(2).unwrap().model;
    let named = GreedyBackend::Ascent.choose(&m, 2, ExactBudget::default());
    assert_eq!(
        (named.backend, named.enumeration_seconds, named.reason.as_str()),
        (GreedyBackend::Ascent, None, "ascent, as asked")
    );
    let big = RockConfig::scaling(30, RewardSetting::One).generate(2).unwrap().model;
    let limit = max_enumerated(big.mdp().num_pairs());
    let choice = GreedyBackend::Auto.choose(&big, 4, budget(1e9));
    assert_eq!((choice.backend, choice.enumeration_seconds), (GreedyBackend::Ascent, None));
    assert!(choice.reason.contains(&format!("30 candidates are more than the {limit}")), "{}", choice.reason);
    for bad in [-1.0, f64::NAN, f64::INFINITY, 2e9] {
        assert!(matches!(ExactBudget::new(bad), Err(PolicyQueryError::BadBudget(_))), "{bad}");
    }
}
