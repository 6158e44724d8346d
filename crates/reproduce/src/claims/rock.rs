//! The paper's claims about Figures 3, 5 and 6 (rock collection), under each protocol, and how
//! our numbers under the authors' protocol compare with their code's.

use super::{Claims, Gap, Judged, View, fmt_list, mean, ratio};
use crate::output::{MeanCi, SummaryRow};
use crate::spec::{
    DataPoint, Domain, Figure, Method, SAMPLING_10, SAMPLING_50, SAMPLING_POOL_10, SAMPLING_POOL_50,
};

use Figure::{Fig3, Fig5, Fig6};

/// The distinct values of `f` over `cells`, ascending.
fn distinct(cells: &[DataPoint], f: impl Fn(&DataPoint) -> usize) -> Vec<usize> {
    let mut v: Vec<usize> = cells.iter().map(f).collect();
    v.sort_unstable();
    v.dedup();
    v
}

/// The smallest and largest k of the cells with this n.
fn k_range(cells: &[DataPoint], n: usize) -> Result<(usize, usize), Gap> {
    let ks = distinct(&cells.iter().copied().filter(|c| c.n == n).collect::<Vec<_>>(), |c| c.k);
    match (ks.first(), ks.last()) {
        (Some(&lo), Some(&hi)) => Ok((lo, hi)),
        _ => Err(Gap::Absent(format!("no cell with n = {n}"))),
    }
}

/// The paper's claims about Figures 3, 5 and 6 (rock collection), under one protocol.
pub(super) fn rock_claims(v: &View, figure: &dyn Fn(&str) -> String, claims: &mut Claims) {
    if v.ran(Fig3) {
        figure_3(v, &figure("3"), claims);
    }
    if v.ran(Fig5) {
        figure_5(v, &figure("5"), claims);
    }
    if v.ran(Fig6) {
        figure_6(v, &figure("6"), claims);
    }
}

fn figure_3(v: &View, label: &str, claims: &mut Claims) {
    use Method::*;
    let cells = v.cells(Fig3);
    let per_cell = |f: &dyn Fn(&DataPoint) -> Result<Option<f64>, Gap>| -> Result<Vec<(String, f64)>, Gap> {
        let mut out = Vec::new();
        for c in &cells {
            if let Some(x) = f(c)? {
                out.push((format!("#{}", c.setting_label()), x));
            }
        }
        Ok(out)
    };
    claims.add(label, "Greedy's EVOI is comparable to the optimal query's (n = 10, k = 2)", || {
        let r = per_cell(&|c| Ok(ratio(v.e(Fig3, c, Greedy)?, v.e(Fig3, c, Optimal)?)))?;
        let holds = (!r.is_empty()).then(|| r.iter().all(|(_, x)| *x >= 0.9));
        Ok((format!("greedy / optimal EVOI: {}", fmt_list(&r)), holds))
    });
    claims.add(label, "Greedy always outperforms Sampling with N = 10", || {
        let wins = per_cell(&|c| Ok(Some(v.e(Fig3, c, Greedy)? - v.e(Fig3, c, SAMPLING_10)?)))?;
        Ok((
            format!("greedy - sampling-10 EVOI: {}", fmt_list(&wins)),
            Some(wins.iter().all(|(_, x)| *x > 0.0)),
        ))
    });
    claims.add(
        label,
        "In setting #3 greedy outperforms Sampling with N = 50 and matches the optimal query",
        || {
            let c = v.cell_with_setting(Fig3, "3")?;
            let (g, s50, o) = (v.e(Fig3, &c, Greedy)?, v.e(Fig3, &c, SAMPLING_50)?, v.e(Fig3, &c, Optimal)?);
            Ok((
                format!("#3 EVOI: greedy {g:.3}, sampling-50 {s50:.3}, optimal {o:.3}"),
                Some(g > s50 && g >= 0.99 * o),
            ))
        },
    );
    claims.add(label, "A greedy policy query is much cheaper to find than the optimal query", || {
        let mut times = Vec::new();
        for m in [Optimal, Greedy, GreedyMilp, SAMPLING_10, SAMPLING_50] {
            let secs = cells.iter().map(|c| v.t(Fig3, c, m)).collect::<Result<Vec<_>, _>>()?;
            times.push(format!("{}: {:.4}", m.name(), mean(&secs)));
        }
        let first = v.cell_with_setting(Fig3, "1")?;
        let (milp, opt) = (v.t(Fig3, &first, GreedyMilp)?, v.t(Fig3, &first, Optimal)?);
        let ours = format!(
            "mean seconds: {}. At #1, greedy-milp (the paper's algorithm) takes {milp:.3} s and our exact optimum {opt:.4} s",
            times.join(", "),
        );
        Ok((ours, Some(milp < opt)))
    });
}

fn figure_5(v: &View, label: &str, claims: &mut Claims) {
    use Method::*;
    let cells = v.cells(Fig5);
    let ns = distinct(&cells, |c| c.n);
    let advantage = |c: &DataPoint| -> Result<f64, Gap> {
        Ok(v.e(Fig5, c, QueryProjection)? - v.e(Fig5, c, BeliefChange)?.max(v.e(Fig5, c, Disagreement)?))
    };
    // The cells at each n's smallest k, where the paper compares trajectory queries (k = 2).
    let smallest_k: Vec<DataPoint> =
        cells.iter().copied().filter(|c| k_range(&cells, c.n).is_ok_and(|(lo, _)| c.k == lo)).collect();
    claims.add(label, "With n = 5 the gap between the optimal and the greedy policy query is small", || {
        let n = *ns.first().ok_or_else(|| Gap::Absent("figure 5 has no cells".into()))?;
        let mut r = Vec::new();
        for c in cells.iter().filter(|c| c.n == n) {
            r.extend(ratio(v.e(Fig5, c, Greedy)?, v.e(Fig5, c, Optimal)?));
        }
        let worst = r.iter().copied().fold(f64::INFINITY, f64::min);
        let ours =
            format!("greedy / optimal EVOI over settings and k: mean {:.3}, worst {worst:.3}", mean(&r));
        Ok((ours, (!r.is_empty()).then(|| mean(&r) >= 0.95)))
    });
    claims.add(label, "At k = 2, query projection outperforms Belief Change and Disagreement", || {
        let mut k2 = Vec::new();
        for c in &smallest_k {
            k2.push((format!("n={} #{}", c.n, c.setting_label()), advantage(c)?));
        }
        Ok((format!("QP - best of (BC, D) EVOI: {}", fmt_list(&k2)), Some(k2.iter().all(|(_, x)| *x > 0.0))))
    });
    claims.add(label, "That advantage grows in reward settings #2 and #3", || {
        let by_setting = |s: &str| -> Result<f64, Gap> {
            let a = smallest_k
                .iter()
                .filter(|c| c.setting_label() == s)
                .map(advantage)
                .collect::<Result<Vec<_>, _>>()?;
            Ok(mean(&a))
        };
        let (a1, a2, a3) = (by_setting("1")?, by_setting("2")?, by_setting("3")?);
        Ok((format!("mean advantage at k = 2: #1 {a1:.3}, #2 {a2:.3}, #3 {a3:.3}"), Some(a2 > a1 && a3 > a1)))
    });
    claims.add(label, "The advantage of query projection decreases as k grows", || {
        let mut shrink = Vec::new();
        for &n in &ns {
            let (lo, hi) = k_range(&cells, n)?;
            let at = |k: usize| -> Result<f64, Gap> {
                let a = cells
                    .iter()
                    .filter(|c| c.n == n && c.k == k)
                    .map(advantage)
                    .collect::<Result<Vec<_>, _>>()?;
                Ok(mean(&a))
            };
            shrink.push((n, at(lo)?, at(hi)?));
        }
        let ours = shrink
            .iter()
            .map(|(n, a, b)| format!("n={n}: {a:.3} at the smallest k, {b:.3} at the largest"))
            .collect::<Vec<_>>()
            .join("; ");
        Ok((ours, Some(shrink.iter().all(|(_, a, b)| b < a))))
    });
    claims.add(
        label,
        "The gap between the greedy policy query and the trajectory queries grows with k (n = 10)",
        || {
            let n = *ns.last().ok_or_else(|| Gap::Absent("figure 5 has no cells".into()))?;
            let (lo, hi) = k_range(&cells, n)?;
            let gap = |k: usize| -> Result<f64, Gap> {
                let g = cells
                    .iter()
                    .filter(|c| c.n == n && c.k == k)
                    .map(|c| Ok(v.e(Fig5, c, Greedy)? - v.e(Fig5, c, QueryProjection)?))
                    .collect::<Result<Vec<_>, Gap>>()?;
                Ok(mean(&g))
            };
            let (g_lo, g_hi) = (gap(lo)?, gap(hi)?);
            Ok((format!("greedy - QP EVOI: k = {lo}: {g_lo:.3}, k = {hi}: {g_hi:.3}"), Some(g_hi > g_lo)))
        },
    );
}

fn figure_6(v: &View, label: &str, claims: &mut Claims) {
    use Method::*;
    let cells = v.cells(Fig6);
    let ns = distinct(&cells, |c| c.n);
    for (i, &n) in ns.iter().enumerate() {
        let text = if i == 0 {
            "Time: optimal > query projection > greedy > Belief Change, Disagreement (n = 5)"
        } else {
            "Time ordering at n = 10 (the paper could not compute the optimum there)"
        };
        claims.add(label, text, || {
            let secs = |m: Method| -> Result<f64, Gap> {
                let t = cells.iter().filter(|c| c.n == n).map(|c| v.t(Fig6, c, m)).collect::<Result<Vec<_>, _>>()?;
                Ok(mean(&t))
            };
            let (o, qp, g, gm, bc, d) = (
                secs(Optimal)?,
                secs(QueryProjection)?,
                secs(Greedy)?,
                secs(GreedyMilp)?,
                secs(BeliefChange)?,
                secs(Disagreement)?,
            );
            let ours = format!(
                "mean seconds: optimal {o:.4}, QP {qp:.4}, greedy {g:.4}, greedy-milp {gm:.4}, BC {bc:.4}, D {d:.4}. With the paper's MILP greedy: {}",
                if gm > o { "greedy-milp > optimal, the paper's order turned around" } else { "greedy-milp <= optimal" }
            );
            Ok((ours, Some(o > qp && qp > g && g > bc.max(d))))
        });
    }
}

/// Where the verdicts of the two Sampling claims come from: greedy's lead over each Sampling
/// variant (the method) under each protocol.
pub(super) fn protocol_against_method(summaries: &[(Figure, Vec<SummaryRow>)], claims: &mut Claims) {
    let views = [
        ("paper's text", View::new(summaries, Some(Domain::Rock))),
        ("authors' code", View::new(summaries, Some(Domain::RockAuthors))),
    ];
    if !views[0].1.ran(Fig3) {
        return;
    }
    claims.add(
        "3",
        "(ours) Greedy's EVOI lead over Sampling at settings #1 / #2 / #3, by Sampling variant (the method) and by protocol",
        || {
            let mut parts = Vec::new();
            for (n, authors, pool) in [(10, SAMPLING_10, SAMPLING_POOL_10), (50, SAMPLING_50, SAMPLING_POOL_50)] {
                for (protocol, v) in &views {
                    let lead = |m: Method| -> Result<String, Gap> {
                        let leads = v
                            .cells(Fig3)
                            .iter()
                            .map(|c| Ok(format!("{:.3}", v.e(Fig3, c, Method::Greedy)? - v.e(Fig3, c, m)?)))
                            .collect::<Result<Vec<_>, Gap>>()?;
                        Ok(leads.join(" / "))
                    };
                    parts.push(format!(
                        "N = {n}, {protocol}: sampling-{n} {}, sampling-pool-{n} {}",
                        lead(authors)?,
                        lead(pool)?
                    ));
                }
            }
            Ok((parts.join("; "), None))
        },
    );
}

/// The optimal query's mean EVOI at n = 5, k = 2 that the paper authors' code gives under its
/// own protocol (10 instances per setting, CBC in place of CPLEX).
pub const AUTHORS_OPTIMAL_N5_K2: [f64; 3] = [0.95, 1.64, 2.06];

/// Our optimal query under the authors' protocol against their code's means: each difference
/// must lie within the 95% interval of a difference of two means, 1.96 sd sqrt(1/trials +
/// 1/10), with our sd standing for both.
pub(super) fn authors_reference(v: &View, claims: &mut Claims) {
    if !v.ran(Fig5) {
        return;
    }
    let judge = || -> Judged {
        let cells = v.cells(Fig5);
        let n =
            *distinct(&cells, |c| c.n).first().ok_or_else(|| Gap::Absent("figure 5 has no cells".into()))?;
        let (k, _) = k_range(&cells, n)?;
        let mut parts = Vec::new();
        let mut within = true;
        let mut trials = 0;
        for c in cells.iter().filter(|c| c.n == n && c.k == k) {
            let r = v.row(Fig5, c, Method::Optimal)?;
            let setting = c.setting.ok_or_else(|| Gap::Absent(format!("{c:?} has no reward setting")))?;
            let theirs = AUTHORS_OPTIMAL_N5_K2[usize::from(setting.number()) - 1];
            trials = r.trials;
            let sd = r.evoi.sd(r.trials);
            let allowed = MeanCi::Z95 * sd * (1.0 / r.trials.max(1) as f64 + 0.1).sqrt();
            within &= (r.evoi.mean - theirs).abs() <= allowed;
            parts.push(format!(
                "#{}: {:.3} against {theirs:.2} (allowed +- {allowed:.3})",
                c.setting_label(),
                r.evoi.mean
            ));
        }
        Ok((
            format!("optimal EVOI under their protocol, {trials} instances: {}", parts.join(", ")),
            Some(within),
        ))
    };
    claims.add(
        "5 (authors' code)",
        "The authors' code gives the optimal query a mean EVOI of about 0.95 / 1.64 / 2.06 at n = 5, k = 2 (settings #1-#3, 10 instances each)",
        judge,
    );
}
