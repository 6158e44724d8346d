//! The paper's claims about driving (Figure 7), and ours about the greedy backends and query
//! iteration.

use super::{Claims, Gap, View, fmt_list, mean, ratio};
use crate::output::{RowKey, Rows, SummaryRow};
use crate::spec::{Figure, Method, Variant};

/// The claims about driving (Figure 7) and ours about the backends and query iteration.
pub(super) fn other_claims(summaries: &[(Figure, Vec<SummaryRow>)], rows: &Rows, claims: &mut Claims) {
    use Method::*;
    let v = View::new(summaries, None);
    if v.ran(Figure::Fig7) {
        let cells = v.cells(Figure::Fig7);
        let by_k = |a: Method, b: Method| -> Result<Vec<(usize, Option<f64>)>, Gap> {
            cells
                .iter()
                .map(|c| Ok((c.k, ratio(v.e(Figure::Fig7, c, a)?, v.e(Figure::Fig7, c, b)?))))
                .collect()
        };
        claims.add("7", "Query projection performs as well as the greedy policy query (driving)", || {
            let f7: Vec<(String, f64)> = by_k(QueryProjection, Greedy)?
                .into_iter()
                .filter_map(|(k, r)| Some((format!("k={k}"), r?)))
                .collect();
            let holds = (!f7.is_empty()).then(|| f7.iter().all(|(_, x)| *x >= 0.9));
            Ok((format!("QP / greedy EVOI: {}", fmt_list(&f7)), holds))
        });
        claims.add("7", "Belief Change is worse at k = 2 but catches up as k grows", || {
            let bc7 = by_k(BeliefChange, QueryProjection)?;
            let ours = bc7
                .iter()
                .map(|(k, r)| r.map_or_else(|| format!("k={k}: undefined"), |r| format!("k={k}: {r:.3}")))
                .collect::<Vec<_>>()
                .join(", ");
            let holds = match (bc7.first(), bc7.last()) {
                (Some((_, Some(first))), Some((_, Some(last)))) if bc7.len() > 1 => {
                    Some(*first < 1.0 && last > first)
                }
                _ => None,
            };
            Ok((format!("BC / QP EVOI: {ours}"), holds))
        });
    }

    // Ours: backends and query iteration.
    if v.ran(Figure::Fig3) || v.ran(Figure::Fig6) {
        claims.add(
            "3, 6",
            "(ours) greedy (subset enumeration) and greedy-milp (the paper's MILP) give the same EVOI up to ties",
            || {
                let mut differ = 0;
                let mut compared = 0;
                for (key, m) in rows.rows.iter().filter(|(k, _)| k.variant == Variant::of(GreedyMilp)) {
                    let twin = RowKey { variant: Variant::of(Greedy), ..*key };
                    if let Some(g) = rows.rows.get(&twin) {
                        compared += 1;
                        if (g.evoi - m.evoi).abs() > 1e-9 * g.evoi.abs().max(1.0) {
                            differ += 1;
                        }
                    }
                }
                if compared == 0 {
                    return Err(Gap::NotRun(Variant::of(GreedyMilp)));
                }
                Ok((
                    format!("{differ} of {compared} trials differ by more than 1e-9 (a difference would come from ties broken differently)"),
                    None,
                ))
            },
        );
    }
    if v.ran(Figure::Fig3) || v.ran(Figure::Fig5) {
        claims.add(
            "3, 5",
            "(ours) query iteration after greedy (greedy-qi) never lowers EVOI; what it adds, and how close it comes to the optimum",
            || {
                let mut gains = Vec::new();
                let mut fractions = Vec::new();
                for (f, rows) in summaries.iter().filter(|(f, _)| matches!(f, Figure::Fig3 | Figure::Fig5)) {
                    for r in rows.iter().filter(|r| r.variant == Variant::of(GreedyQi)) {
                        let view = View::new(summaries, r.cell.domain.rock_protocol().map(|_| r.cell.domain));
                        let g = view.e(*f, &r.cell, Greedy)?;
                        let o = view.e(*f, &r.cell, Optimal)?;
                        gains.push(r.evoi.mean - g);
                        fractions.push(ratio(r.evoi.mean, o).unwrap_or(1.0));
                    }
                }
                if gains.is_empty() {
                    return Err(Gap::NotRun(Variant::of(GreedyQi)));
                }
                let ours = format!(
                    "mean EVOI added over greedy {:.4} (largest {:.4}); greedy-qi / optimal EVOI: mean {:.3}, worst {:.3}",
                    mean(&gains),
                    gains.iter().copied().fold(0.0, f64::max),
                    mean(&fractions),
                    fractions.iter().copied().fold(f64::INFINITY, f64::min)
                );
                Ok((ours, Some(gains.iter().all(|g| *g >= -1e-9))))
            },
        );
    }
}
