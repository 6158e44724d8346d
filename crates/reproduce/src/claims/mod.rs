//! The tables of claims, each claim judged from the measured summaries. A claim reads its
//! numbers through the spec's cells (`View`): a cell the spec has but the summaries lack is
//! an error, and a claim whose method this run left out says so in its row. The tables are
//! generated, never typed by hand.

pub mod criteria;
mod other;
mod rock;
pub mod scale;

use std::fmt::Write as _;

use anyhow::bail;

use crate::output::{Rows, SummaryRow};
use crate::spec::{DataPoint, Domain, Figure, Method, Protocols, Variant};

pub use rock::AUTHORS_OPTIMAL_N5_K2;

/// Why a claim cannot be judged.
#[derive(Debug, Clone, PartialEq)]
pub enum Gap {
    /// The run left this method out (`--skip`): the claim's row says so.
    NotRun(Variant),
    /// The summaries lack a cell the spec has, or a claim asks for what its figure does not
    /// show: an error.
    Absent(String),
}

/// What a claim found: what we measure, and whether the claim holds (`None`: it only reports).
pub(crate) type Judged = Result<(String, Option<bool>), Gap>;

/// One claim and what was found.
pub(crate) struct Claim {
    pub figure: String,
    pub text: String,
    pub judged: Judged,
}

/// The claims of a table, in order.
#[derive(Default)]
pub(crate) struct Claims(Vec<Claim>);

impl Claims {
    /// Judges a claim and adds it.
    pub(crate) fn add(
        &mut self,
        figure: impl Into<String>,
        text: impl Into<String>,
        judge: impl FnOnce() -> Judged,
    ) {
        self.0.push(Claim { figure: figure.into(), text: text.into(), judged: judge() });
    }

    /// The rows of a table, each through `row` (figure, text, what we measure, verdict); an
    /// error for the first claim whose cell is absent.
    fn rows(
        self,
        verdict: impl Fn(bool) -> String,
        mut row: impl FnMut(&str, &str, &str, &str),
    ) -> anyhow::Result<()> {
        for c in self.0 {
            let (ours, holds) = match c.judged {
                Ok((ours, Some(h))) => (ours, verdict(h)),
                Ok((ours, None)) => (ours, "reports only (no claim to judge)".to_string()),
                Err(Gap::NotRun(v)) => (format!("not measured: this run left out {v}"), "-".to_string()),
                Err(Gap::Absent(why)) => bail!("claim {:?} (figure {}): {why}", c.text, c.figure),
            };
            row(&c.figure, &c.text, &ours, &holds);
        }
        Ok(())
    }
}

/// The summaries of one run as claims read them: the cells of one rock protocol (and those of
/// the other domains), looked up through the spec.
pub(crate) struct View<'a> {
    summaries: &'a [(Figure, Vec<SummaryRow>)],
    /// The rock domain (protocol) whose cells this view holds.
    rock: Option<Domain>,
}

impl<'a> View<'a> {
    pub(crate) fn new(summaries: &'a [(Figure, Vec<SummaryRow>)], rock: Option<Domain>) -> Self {
        Self { summaries, rock }
    }

    /// Whether the run made `figure`.
    pub(crate) fn ran(&self, figure: Figure) -> bool {
        self.summaries.iter().any(|(f, _)| *f == figure)
    }

    fn rows(&self, figure: Figure) -> &'a [SummaryRow] {
        self.summaries.iter().find(|(f, _)| *f == figure).map_or(&[], |(_, rows)| rows.as_slice())
    }

    /// The spec's cells of `figure` under this view's rock protocol, in the order of its CSVs.
    pub(crate) fn cells(&self, figure: Figure) -> Vec<DataPoint> {
        figure
            .cells(Protocols::Both, crate::spec::Extent::Standard)
            .into_iter()
            .filter(|c| c.domain.rock_protocol().is_none() || Some(c.domain) == self.rock)
            .collect()
    }

    /// The spec's one cell of `figure` with this setting label.
    pub(crate) fn cell_with_setting(&self, figure: Figure, setting: &str) -> Result<DataPoint, Gap> {
        let cells: Vec<DataPoint> =
            self.cells(figure).into_iter().filter(|c| c.setting_label() == setting).collect();
        match cells.as_slice() {
            [one] => Ok(*one),
            _ => Err(Gap::Absent(format!("figure {figure} has {} cells of setting #{setting}", cells.len()))),
        }
    }

    /// The summary of `method` at `cell` of `figure`.
    pub(crate) fn row(
        &self,
        figure: Figure,
        cell: &DataPoint,
        method: Method,
    ) -> Result<&'a SummaryRow, Gap> {
        let variant = Variant::of(method);
        if !figure.methods().contains(&variant) {
            return Err(Gap::Absent(format!("figure {figure} does not show {variant}")));
        }
        let rows = self.rows(figure);
        if !rows.iter().any(|r| r.variant == variant) {
            return Err(Gap::NotRun(variant));
        }
        rows.iter()
            .find(|r| r.cell == *cell && r.variant == variant)
            .ok_or_else(|| Gap::Absent(format!("figure {figure} has no row for {variant} at {cell:?}")))
    }

    /// Mean EVOI of `method` at `cell`.
    pub(crate) fn e(&self, figure: Figure, cell: &DataPoint, method: Method) -> Result<f64, Gap> {
        Ok(self.row(figure, cell, method)?.evoi.mean)
    }

    /// Mean seconds of `method` at `cell`.
    pub(crate) fn t(&self, figure: Figure, cell: &DataPoint, method: Method) -> Result<f64, Gap> {
        Ok(self.row(figure, cell, method)?.seconds.mean)
    }
}

pub(crate) fn mean(xs: &[f64]) -> f64 {
    xs.iter().sum::<f64>() / xs.len().max(1) as f64
}

pub(crate) fn fmt_list(items: &[(String, f64)]) -> String {
    items.iter().map(|(l, v)| format!("{l}: {v:.3}")).collect::<Vec<_>>().join(", ")
}

/// a / b, or `None` where b is zero to the precision of the CSVs.
pub(crate) fn ratio(a: f64, b: f64) -> Option<f64> {
    (b.abs() > 1e-12).then(|| a / b)
}

/// The rock domains (protocols) the summaries hold, in order.
fn rock_domains(summaries: &[(Figure, Vec<SummaryRow>)]) -> Vec<Domain> {
    let mut domains: Vec<Domain> = summaries
        .iter()
        .flat_map(|(_, rows)| rows.iter().map(|r| r.cell.domain))
        .filter(|d| d.rock_protocol().is_some())
        .collect();
    domains.sort();
    domains.dedup();
    domains
}

/// The markdown table of the paper's claims from the summaries of its figures (and the raw
/// rows, for counts). The claims about rock collection are judged under each protocol the
/// summaries hold; a row under the authors' protocol says so in its figure column. With fewer
/// `trials` than the paper's `full`, the last column says "(N trials: indicative)" rather than
/// judging. An error when the summaries lack a cell of the spec.
pub fn claims_table(
    summaries: &[(Figure, Vec<SummaryRow>)],
    rows: &Rows,
    trials: usize,
    full: usize,
) -> anyhow::Result<String> {
    let mut claims = Claims::default();
    let rocks = rock_domains(summaries);
    for &rock in &rocks {
        let figure = |f: &str| match rock {
            Domain::RockAuthors => format!("{f} (authors' code)"),
            _ => f.to_string(),
        };
        rock::rock_claims(&View::new(summaries, Some(rock)), &figure, &mut claims);
    }
    if rocks.len() > 1 {
        rock::protocol_against_method(summaries, &mut claims);
    }
    if rocks.contains(&Domain::RockAuthors) {
        rock::authors_reference(&View::new(summaries, Some(Domain::RockAuthors)), &mut claims);
    }
    other::other_claims(summaries, rows, &mut claims);
    let mut out = String::from("| figure | the paper says | we measure | holds here |\n|---|---|---|---|\n");
    let verdict = |h: bool| match h {
        _ if trials < full => format!("({trials} trials: indicative)"),
        true => "yes".into(),
        false => "no".into(),
    };
    claims.rows(verdict, |figure, text, ours, holds| {
        let _ = writeln!(out, "| {figure} | {text} | {ours} | {holds} |");
    })?;
    Ok(out)
}
