//! The claims table on synthetic summaries: from one set of numbers where every claim of the
//! paper holds, each case changes a few numbers so that exactly its claim fails, and the table
//! must say so. Claims that only report are marked as such, and short runs only indicate. With
//! both rock protocols, each protocol's claims are judged on its own numbers. A cell the spec
//! has and the numbers lack is an error; a method left out says so in its claims' rows.

use std::collections::BTreeMap;

use evoi_reproduce::claims::{AUTHORS_OPTIMAL_N5_K2, claims_table};
use evoi_reproduce::compute::Measurement;
use evoi_reproduce::output::{MeanCi, RowKey, Rows, SummaryRow};
use evoi_reproduce::spec::{
    DataPoint, Domain, Figure, Method, SAMPLING_10, SAMPLING_50, SAMPLING_POOL_10, SAMPLING_POOL_50, Variant,
};
use evoi_rock::RewardSetting;

use Method::*;

/// (figure, setting 1-3 or 0 for driving, n, k, method) -> (EVOI, seconds).
type World = BTreeMap<(u8, u8, usize, usize, Method), (f64, f64)>;

const FIG5_CELLS: [(usize, usize); 6] = [(5, 2), (5, 3), (5, 4), (10, 2), (10, 5), (10, 8)];

/// Numbers under which every judged claim holds.
fn holding() -> World {
    let mut w = World::new();
    for s in 1..=3 {
        for (m, e, t) in [
            (Optimal, 1.0, 0.1),
            (Greedy, 1.0, 0.01),
            (GreedyMilp, 1.0, 0.02),
            (GreedyQi, 1.0, 0.01),
            (SAMPLING_10, 0.5, 0.001),
            (SAMPLING_50, 0.8, 0.005),
            (SAMPLING_POOL_10, 0.7, 0.001),
            (SAMPLING_POOL_50, 0.9, 0.005),
        ] {
            w.insert((3, s, 10, 2, m), (e, t));
        }
        for (n, k) in FIG5_CELLS {
            // QP's advantage over the best of BC and D: larger at k = 2, growing with the setting.
            let advantage = if k == 2 { 0.1 * f64::from(s) } else { 0.05 };
            for (m, e) in [
                (Optimal, 2.0),
                (Greedy, 2.0),
                (GreedyQi, 2.0),
                (QueryProjection, 1.0 + advantage),
                (BeliefChange, 1.0),
                (Disagreement, 1.0),
                (Random, 0.1),
            ] {
                w.insert((5, s, n, k, m), (e, 0.0));
            }
            for (m, t) in [
                (Optimal, 1.0),
                (Greedy, 0.1),
                (GreedyMilp, 2.0),
                (QueryProjection, 0.5),
                (BeliefChange, 0.01),
                (Disagreement, 0.01),
                (Random, 0.001),
            ] {
                w.insert((6, s, n, k, m), (1.0, t));
            }
        }
    }
    for (k, bc) in [(2, 0.5), (3, 0.8), (4, 0.9)] {
        for (m, e) in
            [(Optimal, 1.2), (Greedy, 1.0), (GreedyQi, 1.0), (QueryProjection, 1.0), (BeliefChange, bc)]
        {
            w.insert((7, 0, 5, k, m), (e, 0.0));
        }
    }
    w
}

fn figure(f: u8) -> Figure {
    f.to_string().parse().unwrap()
}

fn summaries(w: &World) -> Vec<(Figure, Vec<SummaryRow>)> {
    let mut by_figure: BTreeMap<Figure, Vec<SummaryRow>> = BTreeMap::new();
    for (&(figure, s, n, k, method), &(evoi, seconds)) in w {
        let cell = if s == 0 {
            DataPoint { domain: Domain::Driving, grid: None, setting: None, n, k }
        } else {
            let setting = Some(RewardSetting::ALL[usize::from(s) - 1]);
            DataPoint { domain: Domain::Rock, grid: None, setting, n, k }
        };
        let at = |mean| MeanCi { mean, ci95: 0.0 };
        by_figure.entry(self::figure(figure)).or_default().push(SummaryRow {
            cell,
            variant: Variant::of(method),
            trials: 40,
            evoi: at(evoi),
            seconds: at(seconds),
            certified: None,
        });
    }
    by_figure.into_iter().collect()
}

/// The last column of the row whose claim contains `text`.
fn verdict(table: &str, text: &str) -> String {
    let line =
        table.lines().find(|l| l.contains(text)).unwrap_or_else(|| panic!("no row for {text:?}:\n{table}"));
    line.trim_end_matches(" |").rsplit(" | ").next().unwrap_or_default().to_string()
}

type Change = fn(&mut World);

/// Each judged claim, and a change of the numbers that makes it fail.
const CASES: [(&str, Change); 14] = [
    ("Greedy's EVOI is comparable to the optimal", |w| set(w, (3, 1, 10, 2, Greedy), 0.5)),
    ("Greedy always outperforms Sampling with N = 10", |w| set(w, (3, 2, 10, 2, SAMPLING_10), 1.0)),
    ("In setting #3 greedy outperforms Sampling with N = 50", |w| set(w, (3, 3, 10, 2, SAMPLING_50), 1.0)),
    ("much cheaper to find than the optimal", |w| time(w, (3, 1, 10, 2, GreedyMilp), 1.0)),
    ("With n = 5 the gap between the optimal and the greedy", |w| {
        for k in 2..=4 {
            for s in 1..=3 {
                set(w, (5, s, 5, k, Greedy), 1.0);
            }
        }
    }),
    ("At k = 2, query projection outperforms", |w| set(w, (5, 1, 5, 2, BeliefChange), 2.0)),
    ("That advantage grows in reward settings", |w| {
        set(w, (5, 1, 5, 2, QueryProjection), 1.5);
        set(w, (5, 1, 10, 2, QueryProjection), 1.5);
    }),
    ("advantage of query projection decreases as k grows", |w| {
        for s in 1..=3 {
            set(w, (5, s, 10, 8, QueryProjection), 1.5);
        }
    }),
    ("gap between the greedy policy query and the trajectory queries grows", |w| {
        for s in 1..=3 {
            set(w, (5, s, 10, 8, QueryProjection), 2.0);
        }
    }),
    ("Time: optimal > query projection > greedy", |w| {
        for (n, k) in FIG5_CELLS.into_iter().filter(|c| c.0 == 5) {
            for s in 1..=3 {
                time(w, (6, s, n, k, Greedy), 0.001);
            }
        }
    }),
    ("Time ordering at n = 10", |w| {
        for (n, k) in FIG5_CELLS.into_iter().filter(|c| c.0 == 10) {
            for s in 1..=3 {
                time(w, (6, s, n, k, QueryProjection), 5.0);
            }
        }
    }),
    ("Query projection performs as well as the greedy policy query", |w| {
        set(w, (7, 0, 5, 3, QueryProjection), 0.5)
    }),
    ("Belief Change is worse at k = 2 but catches up", |w| set(w, (7, 0, 5, 4, BeliefChange), 0.4)),
    ("never lowers EVOI", |w| set(w, (3, 1, 10, 2, GreedyQi), 0.9)),
];

fn set(w: &mut World, key: (u8, u8, usize, usize, Method), evoi: f64) {
    w.get_mut(&key).unwrap_or_else(|| panic!("no {key:?}")).0 = evoi;
}

fn time(w: &mut World, key: (u8, u8, usize, usize, Method), seconds: f64) {
    w.get_mut(&key).unwrap_or_else(|| panic!("no {key:?}")).1 = seconds;
}

#[test]
fn every_claim_holds_on_the_holding_numbers_and_fails_when_they_break_it() {
    let table = claims_table(&summaries(&holding()), &Rows::default(), 40, 40).unwrap();
    for (text, _) in CASES {
        assert_eq!(verdict(&table, text), "yes", "{text}:\n{table}");
    }
    for (text, change) in CASES {
        let mut w = holding();
        change(&mut w);
        let table = claims_table(&summaries(&w), &Rows::default(), 40, 40).unwrap();
        assert_eq!(verdict(&table, text), "no", "{text} should fail:\n{table}");
    }
}

#[test]
fn fewer_trials_only_indicate_and_reporting_rows_say_so() {
    let mut rows = Rows::default();
    let cell = DataPoint { domain: Domain::Rock, grid: None, setting: Some(RewardSetting::One), n: 10, k: 2 };
    for (method, evoi) in [(Greedy, 1.0), (GreedyMilp, 0.5)] {
        let variant = Variant::of(method);
        let key = RowKey { figure: Figure::Fig3, cell, variant, trial: 0, seed: 1 };
        rows.rows.insert(
            key,
            Measurement { variant, evoi, epu: evoi, eus: Some(evoi), seconds: 0.0, certified_fraction: None },
        );
    }
    let table = claims_table(&summaries(&holding()), &rows, 2, 40).unwrap();
    assert_eq!(verdict(&table, CASES[0].0), "(2 trials: indicative)");
    let ties = "give the same EVOI up to ties";
    assert_eq!(verdict(&table, ties), "reports only (no claim to judge)");
    assert!(table.lines().any(|l| l.contains(ties) && l.contains("1 of 1 trials differ")), "{table}");
}

/// The summaries of `paper` with the rock rows of `authors` added under the authors' protocol.
fn both(paper: &World, authors: &World) -> Vec<(Figure, Vec<SummaryRow>)> {
    let mut all = summaries(paper);
    for (figure, rows) in summaries(authors) {
        let extra = rows.into_iter().filter(|r| r.cell.domain == Domain::Rock).map(|mut r| {
            r.cell.domain = Domain::RockAuthors;
            r
        });
        if let Some((_, existing)) = all.iter_mut().find(|(f, _)| *f == figure) {
            existing.extend(extra);
        }
    }
    all
}

/// The verdict of the row whose figure column is `figure` and whose claim contains `text`.
fn verdict_at(table: &str, figure: &str, text: &str) -> String {
    let prefix = format!("| {figure} | ");
    let line = table
        .lines()
        .find(|l| l.starts_with(&prefix) && l.contains(text))
        .unwrap_or_else(|| panic!("no row {figure:?} for {text:?}:\n{table}"));
    line.trim_end_matches(" |").rsplit(" | ").next().unwrap_or_default().to_string()
}

#[test]
fn each_protocol_is_judged_on_its_own_numbers() {
    for (text, change) in CASES.into_iter().filter(|(t, _)| {
        !t.contains("Query projection performs")
            && !t.contains("Belief Change is worse")
            && !t.contains("never lowers")
    }) {
        let mut broken = holding();
        change(&mut broken);
        let figure = verdict_figure(text);
        // Broken under the authors' protocol only: its row fails, the paper's row holds.
        let table = claims_table(&both(&holding(), &broken), &Rows::default(), 40, 40).unwrap();
        assert_eq!(verdict_at(&table, figure, text), "yes", "{text}:\n{table}");
        assert_eq!(verdict_at(&table, &format!("{figure} (authors' code)"), text), "no", "{text}:\n{table}");
        // And the other way round.
        let table = claims_table(&both(&broken, &holding()), &Rows::default(), 40, 40).unwrap();
        assert_eq!(verdict_at(&table, figure, text), "no", "{text}:\n{table}");
        assert_eq!(verdict_at(&table, &format!("{figure} (authors' code)"), text), "yes", "{text}:\n{table}");
    }
    let table = claims_table(&both(&holding(), &holding()), &Rows::default(), 40, 40).unwrap();
    let split = "by Sampling variant (the method) and by protocol";
    assert_eq!(verdict_at(&table, "3", split), "reports only (no claim to judge)");
    assert!(
        table.contains(
            "N = 10, authors' code: sampling-10 0.500 / 0.500 / 0.500, sampling-pool-10 0.300 / 0.300 / 0.300"
        ),
        "{table}"
    );
}

/// The figure column of a claim of the rock figures.
fn verdict_figure(text: &str) -> &'static str {
    let i = CASES.iter().position(|(t, _)| *t == text).unwrap_or(0);
    match i {
        0..=3 => "3",
        4..=8 => "5",
        _ => "6",
    }
}

#[test]
fn the_authors_reference_numbers_are_judged_within_the_interval_of_a_difference() {
    let mut authors = holding();
    for (s, v) in (1..=3).zip(AUTHORS_OPTIMAL_N5_K2) {
        set(&mut authors, (5, s, 5, 2, Optimal), v);
    }
    let reference = "The authors' code gives the optimal query a mean EVOI";
    let table = claims_table(&both(&holding(), &authors), &Rows::default(), 40, 40).unwrap();
    assert_eq!(verdict_at(&table, "5 (authors' code)", reference), "yes", "{table}");
    // With zero spread the interval is empty: any difference fails.
    set(&mut authors, (5, 2, 5, 2, Optimal), AUTHORS_OPTIMAL_N5_K2[1] + 0.01);
    let table = claims_table(&both(&holding(), &authors), &Rows::default(), 40, 40).unwrap();
    assert_eq!(verdict_at(&table, "5 (authors' code)", reference), "no", "{table}");
    // With a spread, a difference inside 1.96 sd sqrt(1/40 + 1/10) holds and one outside fails.
    let spread = |shift: f64| {
        let mut all = both(&holding(), &authors);
        for (_, rows) in all.iter_mut().filter(|(f, _)| *f == Figure::Fig5) {
            for r in rows.iter_mut().filter(|r| {
                r.cell.domain == Domain::RockAuthors
                    && r.variant == Variant::of(Optimal)
                    && (r.cell.n, r.cell.k) == (5, 2)
            }) {
                let i = usize::from(r.cell.setting.map_or(1, |s| s.number())) - 1;
                // sd = 1: ci95 = 1.96 / sqrt(40); allowed = 1.96 sqrt(0.125) = 0.693.
                r.evoi = MeanCi { mean: AUTHORS_OPTIMAL_N5_K2[i] + shift, ci95: 1.96 / 40f64.sqrt() };
            }
        }
        claims_table(&all, &Rows::default(), 40, 40).unwrap()
    };
    assert_eq!(verdict_at(&spread(0.69), "5 (authors' code)", reference), "yes");
    assert_eq!(verdict_at(&spread(-0.70), "5 (authors' code)", reference), "no");
    // Without the authors' protocol there is no such row.
    assert!(!claims_table(&summaries(&holding()), &Rows::default(), 40, 40).unwrap().contains(reference));
}

#[test]
fn a_cell_the_spec_has_and_the_numbers_lack_is_an_error() {
    for key in [
        (3, 2, 10, 2, Greedy),
        (5, 3, 10, 8, QueryProjection),
        (6, 1, 5, 4, Optimal),
        (7, 0, 5, 3, BeliefChange),
    ] {
        let mut w = holding();
        w.remove(&key).unwrap();
        let err = claims_table(&summaries(&w), &Rows::default(), 40, 40).unwrap_err().to_string();
        let method = key.4.name();
        assert!(err.contains(&format!("has no row for {method}")), "{key:?}: {err}");
    }
}

#[test]
fn a_method_the_run_left_out_is_named_in_the_rows_that_need_it() {
    let mut w = holding();
    w.retain(|key, _| key.4 != GreedyMilp);
    let table = claims_table(&summaries(&w), &Rows::default(), 40, 40).unwrap();
    let left_out = "not measured: this run left out greedy-milp";
    for text in [
        "much cheaper to find than the optimal",
        "Time: optimal > query projection",
        "Time ordering at n = 10",
    ] {
        let line =
            table.lines().find(|l| l.contains(text)).unwrap_or_else(|| panic!("no row for {text}:\n{table}"));
        assert!(line.contains(left_out) && line.ends_with("| - |"), "{line}");
    }
    // Claims that do not need it are judged as before.
    assert_eq!(verdict(&table, CASES[0].0), "yes", "{table}");
}
