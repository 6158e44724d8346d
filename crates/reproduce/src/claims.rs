//! The paper's claims about Figures 3, 5, 6 and 7, each checked against the measured summaries.
//! The table is generated, never typed by hand.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::output::{MeanCi, Rows, SummaryRow};
use super::spec::{Domain, Method, SAMPLING_10, SAMPLING_50, SAMPLING_POOL_10, SAMPLING_POOL_50};

/// Mean EVOI and seconds by (figure, setting label, n, k, method), for the driving cells and the
/// rock cells of one protocol.
struct Table {
    evoi: BTreeMap<(u8, String, usize, usize, Method), f64>,
    seconds: BTreeMap<(u8, String, usize, usize, Method), f64>,
}

impl Table {
    fn new(summaries: &[(u8, Vec<SummaryRow>)], rock: Domain) -> Self {
        let mut evoi = BTreeMap::new();
        let mut seconds = BTreeMap::new();
        for (figure, rows) in summaries {
            for r in rows.iter().filter(|r| r.cell.domain == rock || r.cell.domain.rock_protocol().is_none())
            {
                let key = (*figure, r.cell.setting_label(), r.cell.n, r.cell.k, r.method);
                evoi.insert(key.clone(), r.evoi.mean);
                seconds.insert(key, r.seconds.mean);
            }
        }
        Self { evoi, seconds }
    }

    fn e(&self, f: u8, s: &str, n: usize, k: usize, m: Method) -> Option<f64> {
        self.evoi.get(&(f, s.to_string(), n, k, m)).copied()
    }

    fn t(&self, f: u8, s: &str, n: usize, k: usize, m: Method) -> Option<f64> {
        self.seconds.get(&(f, s.to_string(), n, k, m)).copied()
    }
}

struct Claim {
    figure: String,
    text: &'static str,
    ours: String,
    holds: Option<bool>,
}

fn mean(xs: &[f64]) -> f64 {
    xs.iter().sum::<f64>() / xs.len().max(1) as f64
}

const SETTINGS: [&str; 3] = ["1", "2", "3"];

fn fmt_list(items: &[(String, f64)]) -> String {
    items.iter().map(|(l, v)| format!("{l}: {v:.3}")).collect::<Vec<_>>().join(", ")
}

fn ratio(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) if b.abs() > 1e-12 => Some(a / b),
        _ => None,
    }
}

/// The rock domains (protocols) the summaries hold, in order.
fn rock_domains(summaries: &[(u8, Vec<SummaryRow>)]) -> Vec<Domain> {
    let mut domains: Vec<Domain> = summaries
        .iter()
        .flat_map(|(_, rows)| rows.iter().map(|r| r.cell.domain))
        .filter(|d| d.rock_protocol().is_some())
        .collect();
    domains.sort();
    domains.dedup();
    domains
}

/// The markdown table of claims from the summaries (and raw rows, for counts). The paper's
/// claims about rock collection are judged under each protocol the summaries hold; a row under
/// the authors' protocol says so in its figure column. With fewer `trials` than the paper's
/// `full`, the last column says "(N trials: indicative)" rather than judging.
pub fn claims_table(summaries: &[(u8, Vec<SummaryRow>)], rows: &Rows, trials: usize, full: usize) -> String {
    let mut claims: Vec<Claim> = Vec::new();
    let rocks = rock_domains(summaries);
    for &rock in &rocks {
        let figure = |f: &str| match rock {
            Domain::RockAuthors => format!("{f} (authors' code)"),
            _ => f.to_string(),
        };
        rock_claims(&Table::new(summaries, rock), &figure, &mut claims);
    }
    if rocks.len() > 1 {
        protocol_against_method(summaries, &mut claims);
    }
    if rocks.contains(&Domain::RockAuthors) {
        authors_reference(summaries, &mut claims);
    }
    other_claims(summaries, rows, &mut claims);
    let mut out = String::from("| figure | the paper says | we measure | holds here |\n|---|---|---|---|\n");
    for c in claims {
        let holds = match c.holds {
            Some(_) if trials < full => format!("({trials} trials: indicative)"),
            Some(true) => "yes".into(),
            Some(false) => "no".into(),
            None => "reports only (no claim to judge)".into(),
        };
        let _ = writeln!(out, "| {} | {} | {} | {} |", c.figure, c.text, c.ours, holds);
    }
    out
}

/// Where the verdicts of the two Sampling claims come from: greedy's lead over each Sampling
/// variant (the method) under each protocol.
fn protocol_against_method(summaries: &[(u8, Vec<SummaryRow>)], claims: &mut Vec<Claim>) {
    let tables = [
        ("paper's text", Table::new(summaries, Domain::Rock)),
        ("authors' code", Table::new(summaries, Domain::RockAuthors)),
    ];
    let mut parts = Vec::new();
    for (n, authors, pool) in [(10, SAMPLING_10, SAMPLING_POOL_10), (50, SAMPLING_50, SAMPLING_POOL_50)] {
        for (protocol, t) in &tables {
            let lead = |m: Method| -> Option<String> {
                let v: Vec<String> = SETTINGS
                    .iter()
                    .map(|s| Some(format!("{:.3}", t.e(3, s, 10, 2, Method::Greedy)? - t.e(3, s, 10, 2, m)?)))
                    .collect::<Option<_>>()?;
                Some(v.join(" / "))
            };
            if let (Some(a), Some(p)) = (lead(authors), lead(pool)) {
                parts.push(format!("N = {n}, {protocol}: sampling-{n} {a}, sampling-pool-{n} {p}"));
            }
        }
    }
    if !parts.is_empty() {
        claims.push(Claim {
            figure: "3".into(),
            text: "(ours) Greedy's EVOI lead over Sampling at settings #1 / #2 / #3, by Sampling variant (the method) and by protocol",
            ours: parts.join("; "),
            holds: None,
        });
    }
}

/// The optimal query's mean EVOI at n = 5, k = 2 that the paper authors' code gives under its
/// own protocol (10 instances per setting, CBC in place of CPLEX).
pub const AUTHORS_OPTIMAL_N5_K2: [f64; 3] = [0.95, 1.64, 2.06];

/// Our optimal query under the authors' protocol against their code's means: each difference
/// must lie within the 95% interval of a difference of two means, 1.96 sd sqrt(1/trials +
/// 1/10), with our sd standing for both.
fn authors_reference(summaries: &[(u8, Vec<SummaryRow>)], claims: &mut Vec<Claim>) {
    let ours: Vec<&SummaryRow> = summaries
        .iter()
        .filter(|(f, _)| *f == 5)
        .flat_map(|(_, rows)| rows)
        .filter(|r| {
            r.cell.domain == Domain::RockAuthors
                && r.method == Method::Optimal
                && (r.cell.n, r.cell.k) == (5, 2)
        })
        .collect();
    if ours.len() != 3 {
        return;
    }
    let mut parts = Vec::new();
    let mut within = true;
    for r in &ours {
        let Some(theirs) = r.cell.setting.map(|s| AUTHORS_OPTIMAL_N5_K2[usize::from(s.number()) - 1]) else {
            return;
        };
        let trials = r.trials.max(1) as f64;
        let sd = r.evoi.sd(r.trials);
        let allowed = MeanCi::Z95 * sd * (1.0 / trials + 0.1).sqrt();
        within &= (r.evoi.mean - theirs).abs() <= allowed;
        parts.push(format!(
            "#{}: {:.3} against {theirs:.2} (allowed +- {allowed:.3})",
            r.cell.setting_label(),
            r.evoi.mean
        ));
    }
    claims.push(Claim {
        figure: "5 (authors' code)".into(),
        text: "The authors' code gives the optimal query a mean EVOI of about 0.95 / 1.64 / 2.06 at n = 5, k = 2 (settings #1-#3, 10 instances each)",
        ours: format!("optimal EVOI under their protocol, {} instances: {}", ours[0].trials, parts.join(", ")),
        holds: Some(within),
    });
}

/// The paper's claims about Figures 3, 5 and 6 (rock collection), under one protocol.
fn rock_claims(t: &Table, figure: &dyn Fn(&str) -> String, claims: &mut Vec<Claim>) {
    use Method::*;

    // Figure 3.
    let r: Vec<(String, f64)> = SETTINGS
        .iter()
        .filter_map(|s| {
            ratio(t.e(3, s, 10, 2, Greedy), t.e(3, s, 10, 2, Optimal)).map(|v| (format!("#{s}"), v))
        })
        .collect();
    if !r.is_empty() {
        claims.push(Claim {
            figure: figure("3"),
            text: "Greedy's EVOI is comparable to the optimal query's (n = 10, k = 2)",
            ours: format!("greedy / optimal EVOI: {}", fmt_list(&r)),
            holds: Some(r.iter().all(|(_, v)| *v >= 0.9)),
        });
    }
    let wins: Vec<(String, f64)> = SETTINGS
        .iter()
        .filter_map(|s| Some((format!("#{s}"), t.e(3, s, 10, 2, Greedy)? - t.e(3, s, 10, 2, SAMPLING_10)?)))
        .collect();
    if !wins.is_empty() {
        claims.push(Claim {
            figure: figure("3"),
            text: "Greedy always outperforms Sampling with N = 10",
            ours: format!("greedy - sampling-10 EVOI: {}", fmt_list(&wins)),
            holds: Some(wins.iter().all(|(_, v)| *v > 0.0)),
        });
    }
    if let (Some(g), Some(s50), Some(o)) =
        (t.e(3, "3", 10, 2, Greedy), t.e(3, "3", 10, 2, SAMPLING_50), t.e(3, "3", 10, 2, Optimal))
    {
        claims.push(Claim {
            figure: figure("3"),
            text: "In setting #3 greedy outperforms Sampling with N = 50 and matches the optimal query",
            ours: format!("#3 EVOI: greedy {g:.3}, sampling-50 {s50:.3}, optimal {o:.3}"),
            holds: Some(g > s50 && g >= 0.99 * o),
        });
    }
    let times: Vec<(String, f64)> = [Optimal, Greedy, GreedyMilp, SAMPLING_10, SAMPLING_50]
        .iter()
        .map(|&m| (m.name(), mean(&SETTINGS.iter().filter_map(|s| t.t(3, s, 10, 2, m)).collect::<Vec<_>>())))
        .filter(|(_, v)| *v > 0.0)
        .collect();
    if let (Some(milp), Some(opt)) = (t.t(3, "1", 10, 2, GreedyMilp), t.t(3, "1", 10, 2, Optimal)) {
        claims.push(Claim {
            figure: figure("3"),
            text: "A greedy policy query is much cheaper to find than the optimal query",
            ours: format!(
                "mean seconds: {}. At #1, greedy-milp (the paper's algorithm) takes {milp:.3} s and our exact optimum {opt:.4} s",
                times.iter().map(|(l, v)| format!("{l}: {v:.4}")).collect::<Vec<_>>().join(", "),
            ),
            holds: Some(milp < opt),
        });
    }

    // Figure 5.
    let n5: Vec<f64> = (2..=4)
        .flat_map(|k| SETTINGS.iter().map(move |s| (*s, k)))
        .filter_map(|(s, k)| ratio(t.e(5, s, 5, k, Greedy), t.e(5, s, 5, k, Optimal)))
        .collect();
    if !n5.is_empty() {
        let worst = n5.iter().copied().fold(f64::INFINITY, f64::min);
        claims.push(Claim {
            figure: figure("5"),
            text: "With n = 5 the gap between the optimal and the greedy policy query is small",
            ours: format!(
                "greedy / optimal EVOI over settings and k: mean {:.3}, worst {worst:.3}",
                mean(&n5)
            ),
            holds: Some(mean(&n5) >= 0.95),
        });
    }
    let advantage = |s: &str, n: usize, k: usize| -> Option<f64> {
        Some(
            t.e(5, s, n, k, QueryProjection)?
                - t.e(5, s, n, k, BeliefChange)?.max(t.e(5, s, n, k, Disagreement)?),
        )
    };
    let k2: Vec<(String, f64)> = [5, 10]
        .iter()
        .flat_map(|&n| {
            SETTINGS.iter().filter_map(move |s| Some((format!("n={n} #{s}"), advantage(s, n, 2)?)))
        })
        .collect();
    if !k2.is_empty() {
        claims.push(Claim {
            figure: figure("5"),
            text: "At k = 2, query projection outperforms Belief Change and Disagreement",
            ours: format!("QP - best of (BC, D) EVOI: {}", fmt_list(&k2)),
            holds: Some(k2.iter().all(|(_, v)| *v > 0.0)),
        });
        let by_setting =
            |s: &str| mean(&[5, 10].iter().filter_map(|&n| advantage(s, n, 2)).collect::<Vec<_>>());
        let (a1, a2, a3) = (by_setting("1"), by_setting("2"), by_setting("3"));
        claims.push(Claim {
            figure: figure("5"),
            text: "That advantage grows in reward settings #2 and #3",
            ours: format!("mean advantage at k = 2: #1 {a1:.3}, #2 {a2:.3}, #3 {a3:.3}"),
            holds: Some(a2 > a1 && a3 > a1),
        });
    }
    let shrink: Vec<(String, f64, f64)> = [(5, 2, 4), (10, 2, 8)]
        .iter()
        .filter_map(|&(n, lo, hi)| {
            let at = |k| mean(&SETTINGS.iter().filter_map(|s| advantage(s, n, k)).collect::<Vec<_>>());
            t.e(5, "1", n, hi, QueryProjection)?;
            Some((format!("n={n}"), at(lo), at(hi)))
        })
        .collect();
    if !shrink.is_empty() {
        claims.push(Claim {
            figure: figure("5"),
            text: "The advantage of query projection decreases as k grows",
            ours: shrink
                .iter()
                .map(|(l, a, b)| format!("{l}: {a:.3} at the smallest k, {b:.3} at the largest"))
                .collect::<Vec<_>>()
                .join("; "),
            holds: Some(shrink.iter().all(|(_, a, b)| b < a)),
        });
    }
    let gap = |k: usize| {
        mean(
            &SETTINGS
                .iter()
                .filter_map(|s| Some(t.e(5, s, 10, k, Greedy)? - t.e(5, s, 10, k, QueryProjection)?))
                .collect::<Vec<_>>(),
        )
    };
    if t.e(5, "1", 10, 8, Greedy).is_some() {
        let (g2, g8) = (gap(2), gap(8));
        claims.push(Claim {
            figure: figure("5"),
            text: "The gap between the greedy policy query and the trajectory queries grows with k (n = 10)",
            ours: format!("greedy - QP EVOI: k = 2: {g2:.3}, k = 8: {g8:.3}"),
            holds: Some(g8 > g2),
        });
    }

    // Figure 6.
    for n in [5, 10] {
        let secs = |m: Method| {
            mean(
                &[2, 3, 4, 5, 8]
                    .iter()
                    .flat_map(|&k| SETTINGS.iter().filter_map(move |s| t.t(6, s, n, k, m)))
                    .collect::<Vec<_>>(),
            )
        };
        if t.t(6, "1", n, 2, Optimal).is_none() {
            continue;
        }
        let (o, qp, g, gm, bc, d) = (
            secs(Optimal),
            secs(QueryProjection),
            secs(Greedy),
            secs(GreedyMilp),
            secs(BeliefChange),
            secs(Disagreement),
        );
        claims.push(Claim {
            figure: figure("6"),
            text: if n == 5 {
                "Time: optimal > query projection > greedy > Belief Change, Disagreement (n = 5)"
            } else {
                "Time ordering at n = 10 (the paper could not compute the optimum there)"
            },
            ours: format!(
                "mean seconds: optimal {o:.4}, QP {qp:.4}, greedy {g:.4}, greedy-milp {gm:.4}, BC {bc:.4}, D {d:.4}. With the paper's MILP greedy: {}",
                if gm > o { "greedy-milp > optimal, the paper's order turned around" } else { "greedy-milp <= optimal" }
            ),
            holds: Some(o > qp && qp > g && g > bc.max(d)),
        });
    }
}

/// The claims about driving (Figure 7) and ours about the backends and query iteration.
fn other_claims(summaries: &[(u8, Vec<SummaryRow>)], rows: &Rows, claims: &mut Vec<Claim>) {
    use Method::*;
    let table = Table::new(summaries, Domain::Rock);
    let t = &table;

    // Figure 7.
    let f7: Vec<(String, f64)> = (2..=4)
        .filter_map(|k| {
            Some((format!("k={k}"), ratio(t.e(7, "-", 5, k, QueryProjection), t.e(7, "-", 5, k, Greedy))?))
        })
        .collect();
    if !f7.is_empty() {
        claims.push(Claim {
            figure: "7".into(),
            text: "Query projection performs as well as the greedy policy query (driving)",
            ours: format!("QP / greedy EVOI: {}", fmt_list(&f7)),
            holds: Some(f7.iter().all(|(_, v)| *v >= 0.9)),
        });
    }
    let bc7: Vec<(usize, f64)> = (2..=4)
        .filter_map(|k| {
            Some((k, ratio(t.e(7, "-", 5, k, BeliefChange), t.e(7, "-", 5, k, QueryProjection))?))
        })
        .collect();
    if bc7.len() == 3 {
        claims.push(Claim {
            figure: "7".into(),
            text: "Belief Change is worse at k = 2 but catches up as k grows",
            ours: format!(
                "BC / QP EVOI: {}",
                bc7.iter().map(|(k, v)| format!("k={k}: {v:.3}")).collect::<Vec<_>>().join(", ")
            ),
            holds: Some(bc7[0].1 < 1.0 && bc7[2].1 > bc7[0].1),
        });
    }

    // Ours: backends and query iteration.
    let mut differ = 0;
    let mut compared = 0;
    for (key, m) in rows.rows.iter().filter(|(k, _)| k.method == GreedyMilp) {
        let twin = super::output::RowKey { method: Greedy, ..*key };
        if let Some(g) = rows.rows.get(&twin) {
            compared += 1;
            if (g.evoi - m.evoi).abs() > 1e-9 * g.evoi.abs().max(1.0) {
                differ += 1;
            }
        }
    }
    if compared > 0 {
        claims.push(Claim {
            figure: "3, 6".into(),
            text: "(ours) greedy (subset enumeration) and greedy-milp (the paper's MILP) give the same EVOI up to ties",
            ours: format!("{differ} of {compared} trials differ by more than 1e-9 (a difference would come from ties broken differently)"),
            holds: None,
        });
    }
    let authors = Table::new(summaries, Domain::RockAuthors);
    let qi: Vec<(f64, f64)> = summaries
        .iter()
        .filter(|(f, _)| *f == 3 || *f == 5)
        .flat_map(|(f, rows)| rows.iter().filter(|r| r.method == GreedyQi).map(move |r| (*f, r)))
        .filter_map(|(f, r)| {
            let s = r.cell.setting_label();
            let t = if r.cell.domain == Domain::RockAuthors { &authors } else { t };
            let g = t.e(f, &s, r.cell.n, r.cell.k, Greedy)?;
            let o = t.e(f, &s, r.cell.n, r.cell.k, Optimal)?;
            Some((r.evoi.mean - g, if o.abs() > 1e-12 { r.evoi.mean / o } else { 1.0 }))
        })
        .collect();
    if !qi.is_empty() {
        let gains: Vec<f64> = qi.iter().map(|x| x.0).collect();
        let fractions: Vec<f64> = qi.iter().map(|x| x.1).collect();
        claims.push(Claim {
            figure: "3, 5".into(),
            text: "(ours) query iteration after greedy (greedy-qi) never lowers EVOI; what it adds, and how close it comes to the optimum",
            ours: format!(
                "mean EVOI added over greedy {:.4} (largest {:.4}); greedy-qi / optimal EVOI: mean {:.3}, worst {:.3}",
                mean(&gains),
                gains.iter().copied().fold(0.0, f64::max),
                mean(&fractions),
                fractions.iter().copied().fold(f64::INFINITY, f64::min)
            ),
            holds: Some(gains.iter().all(|g| *g >= -1e-9)),
        });
    }
}
