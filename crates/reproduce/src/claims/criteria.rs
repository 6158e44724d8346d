//! The criteria study's claims (`criteria_claims.md`), judged from its summary: whether
//! EVOI-greedy has the lowest regret after 1, 2 and 4 answers in each cell and under each
//! operator, and how often each criterion asks EVOI-greedy's question.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use evoi_methods::Method;

use super::{Claims, Gap, Judged};
use crate::criteria::{AgreementRow, CELLS, CRITERIA, Operator, Plan, Summary};

/// The rounds the first claim is about.
const ROUNDS_CLAIMED: [usize; 3] = [1, 2, 4];

/// Whether EVOI-greedy's mean regret is the lowest of every criterion's at each round of
/// [`ROUNDS_CLAIMED`] in a cell under an operator; the measured text names each exception
/// and whether the paired test finds it significant.
fn lowest(summary: &Summary, cell: crate::criteria::Cell, operator: Operator, methods: &[Method]) -> Judged {
    let mut exceptions = Vec::new();
    let mut significant = Vec::new();
    let mut closest: Option<(f64, Method, usize)> = None;
    for &m in CRITERIA.iter().filter(|m| methods.contains(m)) {
        // The rounds at which the criterion's mean regret is below greedy's, and the largest
        // such difference.
        let mut below = Vec::new();
        let mut largest = 0.0f64;
        for &round in &ROUNDS_CLAIMED {
            let row = summary.row(cell, operator, m, round).ok_or_else(|| {
                Gap::Absent(format!("no row for {} at {cell:?}, {}", m.name(), operator.name()))
            })?;
            let Some((d, test)) = &row.versus_greedy else { continue };
            if d.mean < 0.0 {
                below.push(round.to_string());
                largest = largest.min(d.mean);
                if row.lower() == Some(m) {
                    significant.push(format!("{} after {round} (p = {:.3})", m.name(), test.p));
                }
            } else if closest.is_none_or(|(c, _, _)| d.mean < c) {
                closest = Some((d.mean, m, round));
            }
        }
        if !below.is_empty() {
            exceptions.push(format!("{} after {} (by up to {:.4})", m.name(), below.join(", "), -largest));
        }
    }
    if exceptions.is_empty() {
        let text = closest.map_or_else(
            || "lowest everywhere".to_string(),
            |(d, m, r)| format!("lowest after 1, 2 and 4; closest: {} after {r} ({d:+.4})", m.name()),
        );
        return Ok((text, Some(true)));
    }
    let tested = if significant.is_empty() {
        "none significantly".to_string()
    } else {
        format!("significantly: {}", significant.join(", "))
    };
    Ok((format!("lower mean regret: {}; {tested}", exceptions.join("; ")), Some(false)))
}

/// The share of compared rounds in which `method` asked EVOI-greedy's question, per domain
/// and over all.
fn agreement(rows: &[AgreementRow], method: Method) -> Judged {
    let mut per_domain: BTreeMap<usize, (&'static str, usize, usize)> = BTreeMap::new();
    for r in rows.iter().filter(|r| r.method == method) {
        let e = per_domain.entry(r.unit.cell.place as usize).or_insert((r.unit.cell.place.name(), 0, 0));
        e.1 += r.rounds;
        e.2 += r.same;
    }
    if per_domain.is_empty() {
        return Err(Gap::Absent(format!("no comparison of {}'s questions", method.name())));
    }
    let (rounds, same) = per_domain.values().fold((0, 0), |(r, s), v| (r + v.1, s + v.2));
    let pct = |same: usize, rounds: usize| 100.0 * same as f64 / rounds.max(1) as f64;
    let parts: Vec<String> =
        per_domain.values().map(|(name, r, s)| format!("{name} {:.1}% of {r}", pct(*s, *r))).collect();
    Ok((format!("x = {:.1}% of {rounds} rounds ({})", pct(same, rounds), parts.join(", ")), None))
}

/// The markdown table of the study's claims.
pub fn claims_table(
    summary: &Summary,
    agreement_rows: &[AgreementRow],
    methods: &[Method],
    plan: Plan,
) -> anyhow::Result<String> {
    let mut claims = Claims::default();
    for cell in CELLS {
        for operator in Operator::ALL {
            let text = format!(
                "{}, k = {}, {}: EVOI-greedy has the lowest regret after 1, 2 and 4 answers",
                cell.place.name(),
                cell.k,
                operator.name()
            );
            claims.add("criteria", text, || lowest(summary, cell, operator, methods));
        }
    }
    for &m in CRITERIA.iter().filter(|m| methods.contains(m)) {
        let text = format!(
            "{} and EVOI-greedy choose the same query at k = 2 under a noiseless operator in at least x% of rounds",
            m.name()
        );
        claims.add("criteria", text, || agreement(agreement_rows, m));
    }
    let mut out = String::from("| claim (ours, not the paper's) | measured | verdict |\n|---|---|---|\n");
    let verdict = |h: bool| if h { "holds" } else { "fails" }.to_string();
    claims.rows(verdict, |_, text, ours, holds| {
        let _ = writeln!(out, "| {text} | {ours} | {holds} |");
    })?;
    let gym = plan
        .gym_truths
        .map_or_else(|| "every candidate".to_string(), |t| format!("the first {t} candidates"));
    let _ = write!(
        out,
        "\nUnits (every interval and paired test is over them): rock collection and driving, {} drawn \
         instances each, a unit being the mean over the instance's candidates as the truth; the \
         gymnasium files, {gym} as the truth, one unit each. Under a Boltzmann operator every \
         truth answers {} (seeded), the noiseless operator one. Differences are a \
         criterion's regret minus EVOI-greedy's, unit by unit; \"significant\" is the Wilcoxon \
         signed-rank test at the 5% level. The question comparisons follow EVOI-greedy's own \
         sessions: in each round every criterion is given greedy's belief, and its question \
         counts as the same when its options have greedy's values under every candidate.\n",
        plan.instances,
        if plan.noisy_seeds == 1 {
            "one session".to_string()
        } else {
            format!("{} sessions", plan.noisy_seeds)
        }
    );
    Ok(out)
}
