//! Raw and summary CSVs with fixed decimals, written atomically, and read back for resuming.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Context as _;

use super::compute::Measurement;
use super::spec::{DataPoint, Method, methods};

pub const RAW_HEADER: [&str; 12] =
    ["figure", "domain", "setting", "n", "k", "method", "trial", "seed", "evoi", "epu", "eus", "seconds"];
pub const SUMMARY_HEADER: [&str; 11] = [
    "figure",
    "domain",
    "setting",
    "n",
    "k",
    "method",
    "trials",
    "evoi_mean",
    "evoi_ci95",
    "seconds_mean",
    "seconds_ci95",
];
/// Columns that hold timings, ignored by `--check`.
pub const TIMING_COLUMNS: [&str; 3] = ["seconds", "seconds_mean", "seconds_ci95"];

/// Key of a raw row: which figure, cell, method and trial it measures, on which instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct RowKey {
    pub figure: u8,
    pub cell: DataPoint,
    pub method: Method,
    pub trial: usize,
    pub seed: u64,
}

/// All raw rows of a run, ordered as in the CSVs.
#[derive(Debug, Default)]
pub struct Rows {
    pub rows: BTreeMap<RowKey, Measurement>,
}

/// A measurement as the raw CSV stores it, so that summaries of a fresh run and of a resumed
/// one (whose rows are read back from the CSV) are computed from the same numbers.
pub fn as_stored(m: Measurement) -> Measurement {
    let round = |x: f64, s: String| s.parse().unwrap_or(x);
    Measurement {
        evoi: round(m.evoi, value(m.evoi)),
        epu: round(m.epu, value(m.epu)),
        eus: m.eus.map(|e| round(e, value(e))),
        seconds: round(m.seconds, seconds(m.seconds)),
        method: m.method,
    }
}

fn value(x: f64) -> String {
    format!("{x:.9}")
}

fn seconds(x: f64) -> String {
    format!("{x:.6}")
}

pub use evoi_io::write_atomic;

fn csv_bytes(header: &[&str], records: impl Iterator<Item = Vec<String>>) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header)?;
    for r in records {
        w.write_record(&r)?;
    }
    w.into_inner().map_err(|e| anyhow::anyhow!("csv: {e}"))
}

impl Rows {
    /// Raw rows of one figure, in order.
    fn of_figure(&self, figure: u8) -> impl Iterator<Item = (&RowKey, &Measurement)> {
        self.rows.iter().filter(move |(k, _)| k.figure == figure)
    }

    /// Writes `fig{N}_raw.csv`.
    pub fn write_raw(&self, dir: &Path, figure: u8) -> anyhow::Result<()> {
        let records = self.of_figure(figure).map(|(k, m)| {
            vec![
                figure.to_string(),
                k.cell.domain.name().to_string(),
                k.cell.setting_label(),
                k.cell.n.to_string(),
                k.cell.k.to_string(),
                k.method.name(),
                k.trial.to_string(),
                k.seed.to_string(),
                value(m.evoi),
                value(m.epu),
                m.eus.map(value).unwrap_or_default(),
                seconds(m.seconds),
            ]
        });
        Ok(write_atomic(&dir.join(format!("fig{figure}_raw.csv")), &csv_bytes(&RAW_HEADER, records)?)?)
    }

    /// Reads back the rows of an earlier run of `figure` that belong to `figure_cells`.
    pub fn load_raw(&mut self, dir: &Path, figure: u8, figure_cells: &[DataPoint]) -> anyhow::Result<usize> {
        let path = dir.join(format!("fig{figure}_raw.csv"));
        if !path.exists() {
            return Ok(0);
        }
        let mut reader = csv::Reader::from_path(&path)?;
        let mut loaded = 0;
        for record in reader.records() {
            let r = record?;
            let get = |i: usize| r.get(i).with_context(|| format!("{}: short row", path.display()));
            let parse_f =
                |s: &str| s.parse::<f64>().with_context(|| format!("{}: bad number {s:?}", path.display()));
            let (setting, n, k) = (get(2)?, get(3)?.parse::<usize>()?, get(4)?.parse::<usize>()?);
            let Some(&cell) = figure_cells.iter().find(|c| {
                c.setting_label() == setting
                    && c.n == n
                    && c.k == k
                    && c.domain.name() == get(1).unwrap_or("")
            }) else {
                continue;
            };
            let Ok(method) = get(5)?.parse::<Method>() else { continue };
            let key = RowKey { figure, cell, method, trial: get(6)?.parse()?, seed: get(7)?.parse()? };
            let eus = get(10)?;
            let m = Measurement {
                method,
                evoi: parse_f(get(8)?)?,
                epu: parse_f(get(9)?)?,
                eus: if eus.is_empty() { None } else { Some(parse_f(eus)?) },
                seconds: parse_f(get(11)?)?,
            };
            self.rows.insert(key, m);
            loaded += 1;
        }
        Ok(loaded)
    }

    /// Per (cell, method) of a figure: trials, mean and 95% interval of EVOI and seconds.
    pub fn summary(&self, figure: u8) -> Vec<SummaryRow> {
        // (method, EVOI samples, seconds samples) per (cell, legend position).
        type Samples = (Method, Vec<f64>, Vec<f64>);
        let mut groups: BTreeMap<(DataPoint, usize), Samples> = BTreeMap::new();
        let order = methods(figure);
        for (k, m) in self.of_figure(figure) {
            let position = order.iter().position(|&x| x == k.method).unwrap_or(usize::MAX);
            let e = groups.entry((k.cell, position)).or_insert_with(|| (k.method, Vec::new(), Vec::new()));
            e.1.push(m.evoi);
            e.2.push(m.seconds);
        }
        groups
            .into_iter()
            .map(|((cell, _), (method, evoi, secs))| SummaryRow {
                cell,
                method,
                trials: evoi.len(),
                evoi: MeanCi::of(&evoi),
                seconds: MeanCi::of(&secs),
            })
            .collect()
    }
}

/// A mean and its 95% interval, as every summary of the workspace has it.
pub use evoi_study::MeanCi;

#[derive(Debug, Clone)]
pub struct SummaryRow {
    pub cell: DataPoint,
    pub method: Method,
    pub trials: usize,
    pub evoi: MeanCi,
    pub seconds: MeanCi,
}

/// Writes `fig{N}_summary.csv`.
pub fn write_summary(dir: &Path, figure: u8, rows: &[SummaryRow]) -> anyhow::Result<()> {
    let records = rows.iter().map(|r| {
        vec![
            figure.to_string(),
            r.cell.domain.name().to_string(),
            r.cell.setting_label(),
            r.cell.n.to_string(),
            r.cell.k.to_string(),
            r.method.name(),
            r.trials.to_string(),
            value(r.evoi.mean),
            value(r.evoi.ci95),
            seconds(r.seconds.mean),
            seconds(r.seconds.ci95),
        ]
    });
    Ok(write_atomic(&dir.join(format!("fig{figure}_summary.csv")), &csv_bytes(&SUMMARY_HEADER, records)?)?)
}

/// Compares two CSV files column by column, skipping timing columns; the first difference.
pub fn compare_ignoring_timings(expected: &Path, actual: &Path) -> anyhow::Result<Option<String>> {
    let read = |p: &Path| -> anyhow::Result<Vec<Vec<String>>> {
        let mut r = csv::ReaderBuilder::new()
            .has_headers(false)
            .from_path(p)
            .with_context(|| format!("reading {}", p.display()))?;
        r.records().map(|rec| Ok(rec?.iter().map(str::to_string).collect())).collect()
    };
    let (a, b) = (read(expected)?, read(actual)?);
    let header = a.first().cloned().unwrap_or_default();
    let skip: Vec<bool> = header.iter().map(|h| TIMING_COLUMNS.contains(&h.as_str())).collect();
    if a.len() != b.len() {
        return Ok(Some(format!("{} rows expected, {} regenerated", a.len(), b.len())));
    }
    for (line, (x, y)) in a.iter().zip(&b).enumerate() {
        let keep = |row: &Vec<String>| -> Vec<String> {
            row.iter()
                .zip(skip.iter().chain(std::iter::repeat(&false)))
                .filter(|(_, s)| !**s)
                .map(|(v, _)| v.clone())
                .collect()
        };
        if keep(x) != keep(y) {
            return Ok(Some(format!("line {}: expected {:?}, regenerated {:?}", line + 1, x, y)));
        }
    }
    Ok(None)
}
