//! One small figure end to end through the library: Figure 7 (driving) with 2 trials, on one
//! thread and on two, gives the same CSVs but for the timings; a second run resumes every row,
//! a run with more trials keeps them, another seed recomputes them; the files hold what the
//! figure specifies. Figure 3 under both rock protocols, both Sampling
//! variants included, is the same on one thread and two.

use std::path::Path;

use evoi_reproduce::output::compare_ignoring_timings;
use evoi_reproduce::spec::{Figure, Protocols};

fn run(out: &Path, extra: &[&str]) {
    run_figure(out, &["--figures", "7", "--trials", "2"], extra);
}

fn run_figure(out: &Path, figure: &[&str], extra: &[&str]) {
    super::reproduce(out, &[figure, extra].concat());
}

#[test]
fn figure_3_under_both_protocols_does_not_depend_on_the_thread_count() {
    let base = std::env::temp_dir().join(format!("evoi-reproduce-e2e3-{}", std::process::id()));
    let (one, two) = (base.join("one"), base.join("two"));
    let figure = ["--figures", "3", "--trials", "1", "--protocol", "both", "--skip", "greedy-milp"];
    run_figure(&one, &figure, &["--threads", "1"]);
    run_figure(&two, &figure, &["--threads", "2"]);
    for file in ["fig3_raw.csv", "fig3_summary.csv"] {
        let diff = compare_ignoring_timings(&one.join(file), &two.join(file)).unwrap();
        assert_eq!(diff, None, "{file}: one thread and two differ");
    }
    let raw = std::fs::read_to_string(one.join("fig3_raw.csv")).unwrap();
    // 2 protocols x 3 settings x 7 methods (greedy-milp skipped) x 1 trial.
    assert_eq!(raw.lines().count(), 1 + 2 * 3 * 7);
    for domain in ["rock", "rock-authors"] {
        for method in ["sampling-10", "sampling-50", "sampling-pool-10", "sampling-pool-50"] {
            assert!(raw.contains(&format!("3,{domain},1,10,2,{method},0,")), "{domain} {method}:\n{raw}");
        }
    }
    let claims = std::fs::read_to_string(one.join("claims.md")).unwrap();
    assert!(claims.contains("| 3 (authors' code) |") && claims.contains("by Sampling variant"), "{claims}");
    std::fs::remove_dir_all(&base).unwrap();
}

#[test]
fn figure_7_end_to_end_is_deterministic_and_resumes() {
    let base = std::env::temp_dir().join(format!("evoi-reproduce-e2e-{}", std::process::id()));
    let (one, two) = (base.join("one"), base.join("two"));
    run(&one, &["--threads", "1"]);
    run(&two, &["--threads", "2"]);
    for file in ["fig7_raw.csv", "fig7_summary.csv"] {
        let diff = compare_ignoring_timings(&one.join(file), &two.join(file)).unwrap();
        assert_eq!(diff, None, "{file}: one thread and two differ");
    }
    let raw = std::fs::read_to_string(one.join("fig7_raw.csv")).unwrap();
    let (cells, methods) = (
        Figure::Fig7.cells(Protocols::Paper, evoi_reproduce::spec::Extent::Standard),
        Figure::Fig7.methods(),
    );
    let expected_rows = cells.len() * methods.len() * 2;
    assert_eq!(raw.lines().count(), 1 + expected_rows, "header and one row per cell, method and trial");
    for m in methods {
        assert!(raw.contains(&format!(",{},", m.name())), "{m} has rows");
    }
    let summary = std::fs::read_to_string(one.join("fig7_summary.csv")).unwrap();
    assert_eq!(summary.lines().count(), 1 + cells.len() * methods.len());
    let claims = std::fs::read_to_string(one.join("claims.md")).unwrap();
    assert!(claims.contains("| 7 |") && claims.contains("(2 trials: indicative)"), "{claims}");
    assert!(one.join("fig7.svg").exists() && one.join("manifest.txt").exists());
    // A second run keeps every row: the raw CSV is unchanged, timings included.
    run(&one, &["--threads", "2"]);
    assert_eq!(std::fs::read_to_string(one.join("fig7_raw.csv")).unwrap(), raw);
    // A run with a third trial keeps the first two trials' rows as they were.
    run_figure(&one, &["--figures", "7", "--trials", "3"], &[]);
    let more = std::fs::read_to_string(one.join("fig7_raw.csv")).unwrap();
    assert_eq!(more.lines().count(), 1 + cells.len() * methods.len() * 3);
    assert!(raw.lines().all(|line| more.lines().any(|l| l == line)), "rows of the first run were recomputed");
    // Another seed resumes nothing.
    run(&one, &["--seed", "7"]);
    let other = std::fs::read_to_string(one.join("fig7_raw.csv")).unwrap();
    assert_eq!(other.lines().count(), raw.lines().count());
    assert!(
        !raw.lines().skip(1).any(|line| other.lines().any(|l| l == line)),
        "rows of seed 2017 kept under seed 7"
    );
    std::fs::remove_dir_all(&base).unwrap();
}
