//! The criteria study: a resumed run, on another number of threads, writes the files of an
//! uninterrupted one byte for byte; greedy, which every difference is against, cannot be left
//! out.

use evoi_methods::Method;
use evoi_reproduce::criteria::{self, Plan};

use super::root;

/// One instance of rock collection and driving, one truth of each gymnasium file, one session
/// per truth: the smallest study that has every cell and operator.
const PLAN: Plan = Plan { instances: 1, noisy_seeds: 1, gym_truths: Some(1) };
const METHODS: [Method; 2] = [Method::Greedy, Method::InfoGain];
const FILES: [&str; 4] =
    ["criteria_raw.csv", "criteria_agreement.csv", "criteria_summary.csv", "criteria.svg"];

#[test]
fn a_resumed_study_on_other_threads_writes_the_same_files() {
    let whole = tempfile::tempdir().unwrap();
    let done = criteria::produce(&root(), whole.path(), 2017, PLAN, &METHODS, false, 2).unwrap();
    assert!(!done.agreement.is_empty() && done.agreement.iter().all(|a| a.same <= a.rounds && a.rounds > 0));
    // Every cell and operator has a curve of each method over the rounds.
    assert_eq!(done.summary.rows.len(), criteria::CELLS.len() * 3 * METHODS.len() * (criteria::ROUNDS + 1));
    // An interruption: half the raw rows written, no comparison of questions yet.
    let cut = tempfile::tempdir().unwrap();
    let raw = std::fs::read_to_string(whole.path().join(FILES[0])).unwrap();
    let lines: Vec<&str> = raw.lines().collect();
    let half = lines[..lines.len() / 2].join("\n") + "\n";
    std::fs::write(cut.path().join(FILES[0]), half).unwrap();
    let again = criteria::produce(&root(), cut.path(), 2017, PLAN, &METHODS, true, 1).unwrap();
    for f in FILES {
        let (a, b) = (whole.path().join(f), cut.path().join(f));
        assert!(std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap(), "{f} differs after resuming");
    }
    assert_eq!(done.agreement, again.agreement);
}

#[test]
fn greedy_cannot_be_left_out() {
    let out = tempfile::tempdir().unwrap();
    let e = criteria::produce(&root(), out.path(), 2017, PLAN, &[Method::InfoGain], false, 1).unwrap_err();
    assert!(e.to_string().contains("greedy cannot be left out"), "{e}");
    assert!(!out.path().join(FILES[0]).exists());
}
