//! The criteria study's summary (`criteria_summary.csv`): per cell, operator, method and round,
//! the mean over the units with its 95% t interval, and the paired difference from
//! EVOI-greedy unit by unit with its interval and signed-rank test.

use std::path::Path;

use evoi_methods::Method;
use evoi_study::{Interval, IntervalKind, SIGNIFICANCE, SignedRank, interval, signed_rank};
use serde::Serialize;

use super::rows::Stored;
use super::{CELLS, Cell, Operator, ROUNDS};
use crate::output::{Fixed, write_csv};

/// The summary's file.
pub(super) const SUMMARY: &str = "criteria_summary.csv";

/// One method's means after `round` answers in a cell under an operator.
#[derive(Debug, Clone)]
pub struct CurveRow {
    pub cell: Cell,
    pub operator: Operator,
    pub method: Method,
    pub round: usize,
    /// The regret, over the units.
    pub regret: Interval,
    /// The mean belief on the truth.
    pub belief_on_truth: f64,
    /// The mean EVOI of the question answered in the round (`None` at round 0).
    pub evoi: Option<f64>,
    /// The method's regret minus EVOI-greedy's, unit by unit, and its test (`None` for greedy).
    pub versus_greedy: Option<(Interval, SignedRank)>,
}

impl CurveRow {
    /// The method with the lower regret than EVOI-greedy's at the 5% level, if either.
    pub fn lower(&self) -> Option<Method> {
        let (_, test) = self.versus_greedy.as_ref()?;
        (test.p < SIGNIFICANCE && test.lean != 0.0).then_some(if test.lean < 0.0 {
            self.method
        } else {
            Method::Greedy
        })
    }
}

/// The study's summary, in the CSV's order.
#[derive(Debug, Clone, Default)]
pub struct Summary {
    pub rows: Vec<CurveRow>,
}

impl Summary {
    /// The row of a cell, operator, method and round.
    pub fn row(&self, cell: Cell, operator: Operator, method: Method, round: usize) -> Option<&CurveRow> {
        self.rows
            .iter()
            .find(|r| r.cell == cell && r.operator == operator && r.method == method && r.round == round)
    }
}

/// The summary of `stored` for `methods` (EVOI-greedy first).
pub(super) fn summarise(stored: &Stored, methods: &[Method]) -> Summary {
    let mut rows = Vec::new();
    for cell in CELLS {
        for operator in Operator::ALL {
            let greedy = stored.curve(cell, operator, Method::Greedy);
            // Differences within 1e-12 of the largest regret of the cell count as ties.
            let scale = greedy.iter().flat_map(|(_, r)| r.iter().map(|x| x.regret.abs())).fold(0.0, f64::max);
            for &method in methods {
                let curve = stored.curve(cell, operator, method);
                if curve.is_empty() {
                    continue;
                }
                for round in 0..=ROUNDS {
                    let at = |c: &[(usize, &[super::UnitRow])]| -> Vec<f64> {
                        c.iter().map(|(_, r)| r[round].regret).collect()
                    };
                    let mean = |xs: Vec<f64>| xs.iter().sum::<f64>() / xs.len().max(1) as f64;
                    let evoi = (round > 0)
                        .then(|| mean(curve.iter().map(|(_, r)| r[round].evoi.unwrap_or(0.0)).collect()));
                    let versus_greedy = (method != Method::Greedy).then(|| {
                        // Unit by unit: the units both have.
                        let d: Vec<f64> = curve
                            .iter()
                            .filter_map(|(i, r)| {
                                let g = greedy.iter().find(|(j, _)| j == i)?;
                                Some(r[round].regret - g.1[round].regret)
                            })
                            .collect();
                        (interval(&d, IntervalKind::StudentT, 0), signed_rank(&d, 1e-12 * scale))
                    });
                    rows.push(CurveRow {
                        cell,
                        operator,
                        method,
                        round,
                        regret: interval(&at(&curve), IntervalKind::StudentT, 0),
                        belief_on_truth: mean(curve.iter().map(|(_, r)| r[round].belief_on_truth).collect()),
                        evoi,
                        versus_greedy,
                    });
                }
            }
        }
    }
    Summary { rows }
}

#[derive(Serialize)]
struct SummaryRecord {
    domain: &'static str,
    k: usize,
    operator: &'static str,
    method: String,
    round: usize,
    unit: &'static str,
    units: usize,
    regret: Fixed<9>,
    regret_lower: Option<Fixed<9>>,
    regret_upper: Option<Fixed<9>>,
    belief_on_truth: Fixed<9>,
    evoi: Option<Fixed<9>>,
    difference_from_greedy: Option<Fixed<9>>,
    difference_lower: Option<Fixed<9>>,
    difference_upper: Option<Fixed<9>>,
    nonzero: Option<usize>,
    wilcoxon_p: Option<Fixed<9>>,
    lower_regret: String,
}

/// Writes `criteria_summary.csv` into `dir`.
pub(super) fn write(dir: &Path, summary: &Summary) -> anyhow::Result<()> {
    let records = summary.rows.iter().map(|r| {
        let d = r.versus_greedy.as_ref();
        let bound = |b: Option<(f64, f64)>, hi: bool| b.map(|(lo, up)| Fixed(if hi { up } else { lo }));
        SummaryRecord {
            domain: r.cell.place.name(),
            k: r.cell.k,
            operator: r.operator.name(),
            method: r.method.name(),
            round: r.round,
            unit: r.cell.place.unit(),
            units: r.regret.units,
            regret: Fixed(r.regret.mean),
            regret_lower: bound(r.regret.bounds, false),
            regret_upper: bound(r.regret.bounds, true),
            belief_on_truth: Fixed(r.belief_on_truth),
            evoi: r.evoi.map(Fixed),
            difference_from_greedy: d.map(|(i, _)| Fixed(i.mean)),
            difference_lower: d.and_then(|(i, _)| bound(i.bounds, false)),
            difference_upper: d.and_then(|(i, _)| bound(i.bounds, true)),
            nonzero: d.map(|(_, t)| t.nonzero),
            wilcoxon_p: d.map(|(_, t)| Fixed(t.p)),
            lower_regret: match (d, r.lower()) {
                (None, _) => String::new(),
                (Some(_), Some(m)) => m.name(),
                (Some(_), None) => "cannot tell".into(),
            },
        }
    });
    write_csv(&dir.join(SUMMARY), records)
}
