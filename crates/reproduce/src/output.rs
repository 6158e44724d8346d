//! Raw and summary CSVs: rows as serde records with fixed decimals, written atomically through
//! the csv crate, read back by column name for resuming.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Context as _;
use serde::{Deserialize, Serialize};

use super::compute::Measurement;
use super::spec::{DataPoint, Domain, FEATURES, Figure, Variant};

pub use evoi_io::write_atomic;
/// A mean and its 95% interval, as every summary of the workspace has it.
pub use evoi_study::MeanCi;

/// Columns that hold timings, ignored by `--check`.
pub const TIMING_COLUMNS: [&str; 3] = ["seconds", "seconds_mean", "seconds_ci95"];

/// A number as the CSVs write it, with `D` decimals.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(transparent)]
pub struct Fixed<const D: usize>(pub f64);

impl<const D: usize> Fixed<D> {
    /// `x` as it reads back from its CSV field, so that summaries of a fresh run and of a
    /// resumed one are computed from the same numbers.
    pub fn stored(x: f64) -> f64 {
        format!("{x:.D$}").parse().unwrap_or(x)
    }
}

impl<const D: usize> Serialize for Fixed<D> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(&format_args!("{:.D$}", self.0))
    }
}

type Value = Fixed<9>;
type Seconds = Fixed<6>;

/// A certified fraction as the scaling figure's CSVs write it: 9 decimals, or `-` for a method
/// without a bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Certified(pub Option<f64>);

impl Serialize for Certified {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self.0 {
            Some(x) => Value::serialize(&Fixed(x), serializer),
            None => serializer.serialize_str("-"),
        }
    }
}

impl<'de> Deserialize<'de> for Certified {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let text = String::deserialize(deserializer)?;
        match text.as_str() {
            "-" => Ok(Self(None)),
            t => t.parse().map(|x| Self(Some(x))).map_err(serde::de::Error::custom),
        }
    }
}

/// A measurement as the raw CSV stores it.
pub fn as_stored(m: Measurement) -> Measurement {
    Measurement {
        evoi: Value::stored(m.evoi),
        epu: Value::stored(m.epu),
        eus: m.eus.map(Value::stored),
        seconds: Seconds::stored(m.seconds),
        certified_fraction: m.certified_fraction.map(Value::stored),
        variant: m.variant,
    }
}

/// The columns that name a cell: the domain, setting, n and k, and for the scaling figure's
/// cells, their series, states and features (the last three columns of its CSVs).
#[derive(Debug, Clone, PartialEq, Eq)]
struct CellColumns {
    domain: String,
    setting: String,
    n: usize,
    k: usize,
    series: Option<String>,
    states: Option<usize>,
    features: Option<usize>,
}

impl CellColumns {
    fn of(cell: &DataPoint) -> Self {
        Self {
            domain: cell.domain.name().to_string(),
            setting: cell.setting_label(),
            n: cell.n,
            k: cell.k,
            series: cell.grid.map(|g| g.series.name().to_string()),
            states: cell.grid.map(|g| g.states()),
            features: (cell.domain == Domain::RockKinds).then_some(FEATURES),
        }
    }
}

/// Defines the record of one line of a figure's CSV: the figure, the columns that name its
/// cell and the method, the record's own columns, then the scaling cells' last three columns
/// (left out for other cells, which have none). With `new`, from a cell, and `cell_columns`,
/// to find the cell back.
macro_rules! figure_record {
    ($(#[$attr:meta])* $name:ident { $($(#[$fattr:meta])* $field:ident: $ty:ty),* $(,)? }) => {
        $(#[$attr])*
        struct $name {
            figure: String,
            domain: String,
            setting: String,
            n: usize,
            k: usize,
            method: String,
            $($(#[$fattr])* $field: $ty,)*
            #[serde(skip_serializing_if = "Option::is_none")]
            series: Option<String>,
            #[serde(skip_serializing_if = "Option::is_none")]
            states: Option<usize>,
            #[serde(skip_serializing_if = "Option::is_none")]
            features: Option<usize>,
        }

        impl $name {
            #[allow(clippy::too_many_arguments)]
            fn new(figure: Figure, cell: &DataPoint, variant: Variant, $($field: $ty),*) -> Self {
                let c = CellColumns::of(cell);
                Self {
                    figure: figure.name().to_string(),
                    domain: c.domain,
                    setting: c.setting,
                    n: c.n,
                    k: c.k,
                    method: variant.name(),
                    $($field,)*
                    series: c.series,
                    states: c.states,
                    features: c.features,
                }
            }

            #[allow(dead_code)]
            fn cell_columns(&self) -> CellColumns {
                CellColumns {
                    domain: self.domain.clone(),
                    setting: self.setting.clone(),
                    n: self.n,
                    k: self.k,
                    series: self.series.clone(),
                    states: self.states,
                    features: self.features,
                }
            }
        }
    };
}

figure_record! {
    /// One line of `{stem}_raw.csv`.
    #[derive(Debug, Serialize, Deserialize)]
    RawRecord {
        trial: usize,
        seed: u64,
        evoi: Value,
        epu: Value,
        eus: Option<Value>,
        seconds: Seconds,
        // The scaling figure's column only (see `certified`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        certified_fraction: Option<Certified>,
    }
}

figure_record! {
    /// One line of `{stem}_summary.csv`.
    #[derive(Debug, Serialize)]
    SummaryRecord {
        trials: usize,
        evoi_mean: Value,
        evoi_ci95: Value,
        seconds_mean: Seconds,
        seconds_ci95: Seconds,
        // The scaling figure's columns only: the mean and the least certified fraction over
        // the trials (`-` for a method without a bound).
        #[serde(skip_serializing_if = "Option::is_none")]
        certified_fraction_mean: Option<Certified>,
        #[serde(skip_serializing_if = "Option::is_none")]
        certified_fraction_min: Option<Certified>,
    }
}

/// The certified-fraction column of a row of `figure`: the scaling figure's only.
fn certified(figure: Figure, fraction: Option<f64>) -> Option<Certified> {
    (figure == Figure::Scale).then_some(Certified(fraction))
}

/// Key of a raw row: which figure, cell, method and trial it measures, on which instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct RowKey {
    pub figure: Figure,
    pub cell: DataPoint,
    pub variant: Variant,
    pub trial: usize,
    pub seed: u64,
}

/// All raw rows of a run, ordered as in the CSVs.
#[derive(Debug, Default)]
pub struct Rows {
    pub rows: BTreeMap<RowKey, Measurement>,
}

/// Writes `records` as CSV (a header from their fields) to `path`, atomically.
pub(crate) fn write_csv<T: Serialize>(path: &Path, records: impl Iterator<Item = T>) -> anyhow::Result<()> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in records {
        w.serialize(r)?;
    }
    let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("csv: {e}"))?;
    Ok(write_atomic(path, &bytes)?)
}

impl Rows {
    /// Raw rows of one figure, in order.
    pub fn of_figure(&self, figure: Figure) -> impl Iterator<Item = (&RowKey, &Measurement)> {
        self.rows.iter().filter(move |(k, _)| k.figure == figure)
    }

    /// Writes `{stem}_raw.csv`.
    pub fn write_raw(&self, dir: &Path, figure: Figure) -> anyhow::Result<()> {
        let records = self.of_figure(figure).map(|(k, m)| {
            let eus = m.eus.map(Fixed);
            RawRecord::new(
                figure,
                &k.cell,
                k.variant,
                k.trial,
                k.seed,
                Fixed(m.evoi),
                Fixed(m.epu),
                eus,
                Fixed(m.seconds),
                certified(figure, m.certified_fraction),
            )
        });
        write_csv(&dir.join(format!("{}_raw.csv", figure.stem())), records)
    }

    /// Reads back the rows of an earlier run of `figure` that belong to `cells` and to the
    /// figure's methods; the number read.
    pub fn load_raw(&mut self, dir: &Path, figure: Figure, cells: &[DataPoint]) -> anyhow::Result<usize> {
        let path = dir.join(format!("{}_raw.csv", figure.stem()));
        if !path.exists() {
            return Ok(0);
        }
        let columns: Vec<(CellColumns, DataPoint)> = cells.iter().map(|c| (CellColumns::of(c), *c)).collect();
        let mut reader =
            csv::Reader::from_path(&path).with_context(|| format!("reading {}", path.display()))?;
        let mut loaded = 0;
        for (line, record) in reader.deserialize::<RawRecord>().enumerate() {
            let r = record.with_context(|| format!("{}: row {}", path.display(), line + 1))?;
            let wanted = r.cell_columns();
            let Some(&(_, cell)) = columns.iter().find(|(c, _)| *c == wanted) else { continue };
            let Some(&variant) = figure.methods().iter().find(|v| v.name() == r.method) else { continue };
            // A scaling row written before the certified fraction was kept is measured again.
            if figure == Figure::Scale && r.certified_fraction.is_none() {
                continue;
            }
            let key = RowKey { figure, cell, variant, trial: r.trial, seed: r.seed };
            let m = Measurement {
                variant,
                evoi: r.evoi.0,
                epu: r.epu.0,
                eus: r.eus.map(|e| e.0),
                seconds: r.seconds.0,
                certified_fraction: r.certified_fraction.and_then(|c| c.0),
            };
            self.rows.insert(key, m);
            loaded += 1;
        }
        Ok(loaded)
    }

    /// Per (cell, method) of a figure, in legend order: trials, mean and 95% interval of EVOI
    /// and seconds over the trials (independent instances).
    pub fn summary(&self, figure: Figure) -> Vec<SummaryRow> {
        // (method, EVOI samples, seconds samples, certified fractions) per (cell, legend
        // position).
        type Samples = (Variant, Vec<f64>, Vec<f64>, Vec<f64>);
        let mut groups: BTreeMap<(DataPoint, usize), Samples> = BTreeMap::new();
        let order = figure.methods();
        for (k, m) in self.of_figure(figure) {
            let position = order.iter().position(|&x| x == k.variant).unwrap_or(usize::MAX);
            let e = groups
                .entry((k.cell, position))
                .or_insert_with(|| (k.variant, Vec::new(), Vec::new(), Vec::new()));
            e.1.push(m.evoi);
            e.2.push(m.seconds);
            e.3.extend(m.certified_fraction);
        }
        groups
            .into_iter()
            .map(|((cell, _), (variant, evoi, secs, certified))| SummaryRow {
                cell,
                variant,
                trials: evoi.len(),
                evoi: MeanCi::of(&evoi),
                seconds: MeanCi::of(&secs),
                // Every trial of a method with a bound has one.
                certified: (certified.len() == evoi.len() && !certified.is_empty()).then(|| {
                    let mean = certified.iter().sum::<f64>() / certified.len() as f64;
                    (mean, certified.iter().copied().fold(f64::INFINITY, f64::min))
                }),
            })
            .collect()
    }
}

/// A (cell, method) of a figure over its trials.
#[derive(Debug, Clone)]
pub struct SummaryRow {
    pub cell: DataPoint,
    pub variant: Variant,
    pub trials: usize,
    pub evoi: MeanCi,
    pub seconds: MeanCi,
    /// The mean and the least certified fraction over the trials, for a method with a bound.
    pub certified: Option<(f64, f64)>,
}

/// Writes `{stem}_summary.csv`.
pub fn write_summary(dir: &Path, figure: Figure, rows: &[SummaryRow]) -> anyhow::Result<()> {
    let records = rows.iter().map(|r| {
        let (evoi, seconds) = (r.evoi, r.seconds);
        let (e, e95, t, t95) = (Fixed(evoi.mean), Fixed(evoi.ci95), Fixed(seconds.mean), Fixed(seconds.ci95));
        let mean = certified(figure, r.certified.map(|c| c.0));
        let min = certified(figure, r.certified.map(|c| c.1));
        SummaryRecord::new(figure, &r.cell, r.variant, r.trials, e, e95, t, t95, mean, min)
    });
    write_csv(&dir.join(format!("{}_summary.csv", figure.stem())), records)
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
