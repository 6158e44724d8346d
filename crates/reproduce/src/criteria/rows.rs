//! The criteria study's rows: per unit, method and round the means over the unit's sessions
//! (`criteria_raw.csv`), and per unit and criterion how often its question was EVOI-greedy's
//! (`criteria_agreement.csv`), kept in memory in the CSVs' order and read back to resume.

use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;

use anyhow::Context as _;
use evoi_methods::Method;
use evoi_study::SimulatedRound;
use serde::{Deserialize, Serialize};

use super::{Cell, METHODS, Operator, Place, ROUNDS};
use crate::output::{Fixed, write_csv};

/// The raw rows' file.
pub const RAW: &str = "criteria_raw.csv";
/// The question comparisons' file.
pub const AGREEMENT: &str = "criteria_agreement.csv";

/// A unit of the study: a cell, an operator, and an instance (rock, driving) or a true
/// candidate (gymnasium files).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct UnitKey {
    pub cell: Cell,
    pub operator: Operator,
    pub index: usize,
}

impl fmt::Display for UnitKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (place, k) = (self.cell.place, self.cell.k);
        write!(f, "{}, k = {k}, {}, {} {}", place.name(), self.operator.name(), place.unit(), self.index)
    }
}

/// One method's means over a unit's sessions after `round` answers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitRow {
    /// The regret of the plan optimal for the belief, under the truth.
    pub regret: f64,
    /// The belief's probability of the truth.
    pub belief_on_truth: f64,
    /// The EVOI of the question answered in the round (0 for a session that had stopped,
    /// certain); `None` at round 0.
    pub evoi: Option<f64>,
}

/// How often a criterion asked EVOI-greedy's question, along EVOI-greedy's sessions of a unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AgreementRow {
    pub unit: UnitKey,
    pub method: Method,
    /// Rounds compared.
    pub rounds: usize,
    /// Rounds in which the criterion's question had EVOI-greedy's options.
    pub same: usize,
}

/// A method's rows of a unit: its sessions (truths x seeds per truth) and, per round, the means.
#[derive(Debug, Clone, PartialEq)]
struct MethodRows {
    truths: usize,
    seeds: usize,
    rounds: Vec<UnitRow>,
}

#[derive(Debug, Serialize, Deserialize)]
struct RawRecord {
    domain: String,
    k: usize,
    operator: String,
    unit: String,
    index: usize,
    truths: usize,
    seeds: usize,
    method: String,
    round: usize,
    regret: Fixed<9>,
    belief_on_truth: Fixed<9>,
    evoi: Option<Fixed<9>>,
}

#[derive(Debug, Serialize, Deserialize)]
struct AgreementRecord {
    domain: String,
    k: usize,
    operator: String,
    unit: String,
    index: usize,
    method: String,
    rounds: usize,
    same: usize,
}

/// Every row of a run.
#[derive(Debug, Default)]
pub(super) struct Stored {
    /// Keyed by unit and the method's place in [`METHODS`].
    units: BTreeMap<(UnitKey, usize), MethodRows>,
    agreement: BTreeMap<(UnitKey, usize), (usize, usize)>,
}

fn place_of(method: Method) -> usize {
    METHODS.iter().position(|&m| m == method).unwrap_or(usize::MAX)
}

/// The unit a record names, if it is one of the study's.
fn key_of(domain: &str, k: usize, operator: &str, index: usize) -> Option<UnitKey> {
    let cell = Cell { place: Place::by_name(domain)?, k };
    Some(UnitKey { cell, operator: Operator::by_name(operator)?, index })
}

impl Stored {
    /// The rows of an earlier run in `dir` (none when its files are missing); rows of a method
    /// or unit the study does not have, or cut short, are left out.
    pub(super) fn read(dir: &Path) -> anyhow::Result<Self> {
        let mut out = Self::default();
        let raw = dir.join(RAW);
        if raw.exists() {
            let mut reader =
                csv::Reader::from_path(&raw).with_context(|| format!("reading {}", raw.display()))?;
            for (line, record) in reader.deserialize::<RawRecord>().enumerate() {
                let r: RawRecord = record.with_context(|| format!("{}: row {}", raw.display(), line + 1))?;
                let Some(key) = key_of(&r.domain, r.k, &r.operator, r.index) else { continue };
                let Ok(method) = r.method.parse::<Method>() else { continue };
                let rows = out.units.entry((key, place_of(method))).or_insert_with(|| MethodRows {
                    truths: r.truths,
                    seeds: r.seeds,
                    rounds: Vec::new(),
                });
                if r.round == rows.rounds.len() && (r.truths, r.seeds) == (rows.truths, rows.seeds) {
                    let row = UnitRow {
                        regret: r.regret.0,
                        belief_on_truth: r.belief_on_truth.0,
                        evoi: r.evoi.map(|e| e.0),
                    };
                    rows.rounds.push(row);
                }
            }
        }
        out.units.retain(|_, rows| rows.rounds.len() == ROUNDS + 1);
        let path = dir.join(AGREEMENT);
        if path.exists() {
            let mut reader =
                csv::Reader::from_path(&path).with_context(|| format!("reading {}", path.display()))?;
            for (line, record) in reader.deserialize::<AgreementRecord>().enumerate() {
                let r: AgreementRecord =
                    record.with_context(|| format!("{}: row {}", path.display(), line + 1))?;
                let Some(key) = key_of(&r.domain, r.k, &r.operator, r.index) else { continue };
                let Ok(method) = r.method.parse::<Method>() else { continue };
                out.agreement.insert((key, place_of(method)), (r.rounds, r.same));
            }
        }
        Ok(out)
    }

    /// Keeps the rows of `keys` only (a run of fewer instances than the earlier one).
    pub(super) fn retain(&mut self, keys: &[UnitKey]) {
        let keys: std::collections::BTreeSet<&UnitKey> = keys.iter().collect();
        self.units.retain(|(k, _), _| keys.contains(k));
        self.agreement.retain(|(k, _), _| keys.contains(k));
    }

    /// Whether `method`'s rows of `unit` are there, over `seeds` sessions per truth.
    pub(super) fn has(&self, unit: &UnitKey, method: Method, seeds: usize) -> bool {
        self.units.get(&(*unit, place_of(method))).is_some_and(|r| r.seeds == seeds)
    }

    /// Whether every criterion among `methods` has its comparison of `unit`.
    pub(super) fn has_agreement(&self, unit: &UnitKey, methods: &[Method]) -> bool {
        super::CRITERIA
            .iter()
            .filter(|m| methods.contains(m))
            .all(|&m| self.agreement.contains_key(&(*unit, place_of(m))))
    }

    /// Adds a unit's sessions (one study's rows): per method and round, the means over them,
    /// as the CSV stores them (so a resumed run summarises the same numbers).
    pub(super) fn add_sessions(
        &mut self,
        unit: &UnitKey,
        truths: usize,
        seeds: usize,
        sessions: &[SimulatedRound],
    ) {
        let mut sums: BTreeMap<(usize, usize), (f64, f64, f64, usize)> = BTreeMap::new();
        for s in sessions {
            let e = sums.entry((place_of(s.method), s.round)).or_insert((0.0, 0.0, 0.0, 0));
            e.0 += s.regret;
            e.1 += s.belief_on_truth;
            e.2 += s.evoi.unwrap_or(0.0);
            e.3 += 1;
        }
        for ((method, round), (regret, belief, evoi, count)) in sums {
            let c = count as f64;
            let stored = Fixed::<9>::stored;
            let row = UnitRow {
                regret: stored(regret / c),
                belief_on_truth: stored(belief / c),
                evoi: (round > 0).then(|| stored(evoi / c)),
            };
            // The sums come by method, then round: round 0 starts a method's rows afresh.
            let rows = self.units.entry((*unit, method)).or_insert_with(|| MethodRows {
                truths,
                seeds,
                rounds: Vec::new(),
            });
            if round == 0 {
                *rows = MethodRows { truths, seeds, rounds: Vec::new() };
            }
            rows.rounds.push(row);
        }
    }

    /// Adds comparisons of questions.
    pub(super) fn add_agreement(&mut self, rows: Vec<AgreementRow>) {
        for r in rows {
            self.agreement.insert((r.unit, place_of(r.method)), (r.rounds, r.same));
        }
    }

    /// `method`'s rows of every unit of (`cell`, `operator`), by unit index.
    pub(super) fn curve(&self, cell: Cell, operator: Operator, method: Method) -> Vec<(usize, &[UnitRow])> {
        let m = place_of(method);
        self.units
            .iter()
            .filter(|((k, place), _)| k.cell == cell && k.operator == operator && *place == m)
            .map(|((k, _), rows)| (k.index, rows.rounds.as_slice()))
            .collect()
    }

    /// The question comparisons, in the CSV's order.
    pub(super) fn agreement(&self) -> Vec<AgreementRow> {
        self.agreement
            .iter()
            .map(|(&(unit, m), &(rounds, same))| AgreementRow { unit, method: METHODS[m], rounds, same })
            .collect()
    }

    /// Writes both CSVs into `dir`, atomically.
    pub(super) fn write(&self, dir: &Path) -> anyhow::Result<()> {
        let names = |k: &UnitKey| {
            (k.cell.place.name().to_string(), k.operator.name().to_string(), k.cell.place.unit().to_string())
        };
        let raw = self.units.iter().flat_map(|((key, m), rows)| {
            let (domain, operator, unit) = names(key);
            rows.rounds.iter().enumerate().map(move |(round, r)| RawRecord {
                domain: domain.clone(),
                k: key.cell.k,
                operator: operator.clone(),
                unit: unit.clone(),
                index: key.index,
                truths: rows.truths,
                seeds: rows.seeds,
                method: METHODS[*m].name(),
                round,
                regret: Fixed(r.regret),
                belief_on_truth: Fixed(r.belief_on_truth),
                evoi: r.evoi.map(Fixed),
            })
        });
        write_csv(&dir.join(RAW), raw)?;
        let agreement = self.agreement().into_iter().map(|a| {
            let (domain, operator, unit) = names(&a.unit);
            AgreementRecord {
                domain,
                k: a.unit.cell.k,
                operator,
                unit,
                index: a.unit.index,
                method: a.method.name(),
                rounds: a.rounds,
                same: a.same,
            }
        });
        write_csv(&dir.join(AGREEMENT), agreement)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_unit_row_is_the_mean_over_its_sessions() {
        let unit = UnitKey { cell: Cell { place: Place::Rock, k: 2 }, operator: Operator::Beta1, index: 3 };
        let session = |truth: usize, regret: [f64; 2], evoi: f64| {
            (0..2).map(move |round| SimulatedRound {
                method: Method::InfoGain,
                truth,
                seed: 0,
                round,
                regret: regret[round],
                belief_on_truth: 0.25 * (round + 1) as f64,
                evoi: (round == 1).then_some(evoi),
            })
        };
        // Two truths; the second session had stopped (no question, EVOI 0) in round 1.
        let mut rows: Vec<SimulatedRound> =
            session(0, [2.0, 1.0], 0.5).chain(session(1, [4.0, 2.0], 0.0)).collect();
        rows[3].evoi = None;
        let mut stored = Stored::default();
        stored.add_sessions(&unit, 2, 1, &rows);
        let curve = stored.curve(unit.cell, unit.operator, Method::InfoGain);
        assert_eq!(curve.len(), 1);
        let (index, means) = curve[0];
        assert_eq!(index, 3);
        assert_eq!(means[0], UnitRow { regret: 3.0, belief_on_truth: 0.25, evoi: None });
        assert_eq!(means[1], UnitRow { regret: 1.5, belief_on_truth: 0.5, evoi: Some(0.25) });
        assert!(stored.has(&unit, Method::InfoGain, 1) && !stored.has(&unit, Method::InfoGain, 2));
        assert!(!stored.has(&unit, Method::Greedy, 1));
    }
}
