//! `--shard I/N` and `--merge DIR...`: a run's (cell, trial) units split over machines, and the
//! shards' raw rows gathered into the files of one run.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use anyhow::bail;
use evoi_study::Shard;

use crate::manifest::{Made, Manifest};
use crate::output::{RowKey, Rows};
use crate::spec::{DataPoint, Figure};

/// The (cell, trial) units of `shard`: those whose place among every unit of the run's figures,
/// in the order of the raw CSVs, is I - 1 modulo N. The place does not depend on the rows a
/// shard's folder already holds, so an interrupted shard resumes its own units.
pub(crate) fn shard_units(
    cells: &BTreeMap<Figure, BTreeSet<DataPoint>>,
    trials: impl Fn(Figure) -> usize,
    shard: Shard,
) -> BTreeSet<(DataPoint, usize)> {
    let trials = &trials;
    let all: BTreeSet<(DataPoint, usize)> = cells
        .iter()
        .flat_map(|(&f, cs)| cs.iter().flat_map(move |&c| (0..trials(f)).map(move |t| (c, t))))
        .collect();
    all.into_iter().enumerate().filter(|&(i, _)| shard.includes(i)).map(|(_, u)| u).collect()
}

/// The raw rows of the shards in `dirs`, each folder's manifest checked against the current
/// sources and seed, and every one of `needed` among them. Fails on `out` among `dirs`, on a
/// folder of another run, on a row two shards hold and on a row none holds.
pub(crate) fn load_shards<'k>(
    out: &Path,
    dirs: &[PathBuf],
    cells: &BTreeMap<Figure, BTreeSet<DataPoint>>,
    current: &Made,
    needed: impl Iterator<Item = &'k RowKey>,
) -> anyhow::Result<Rows> {
    let same = |a: &Path, b: &Path| matches!((a.canonicalize(), b.canonicalize()), (Ok(a), Ok(b)) if a == b);
    if let Some(dir) = dirs.iter().find(|d| same(d, out)) {
        bail!("--merge: {} is also --out: merge into a folder of its own", dir.display());
    }
    let mut all = Rows::default();
    for dir in dirs {
        let manifest = Manifest::read(dir);
        for (&f, figure_cells) in cells {
            if let Some(why) = current.mismatch(manifest.figures.get(&f)) {
                bail!("--merge: {}: figure {f} is not a shard of this run: {why}", dir.display());
            }
            let mut rows = Rows::default();
            rows.load_raw(dir, f, &figure_cells.iter().copied().collect::<Vec<_>>())?;
            for (key, m) in rows.rows {
                if all.rows.insert(key, m).is_some() {
                    bail!(
                        "--merge: {}: figure {f}, {:?} trial {} ({}) is in two shards",
                        dir.display(),
                        key.cell,
                        key.trial,
                        key.variant
                    );
                }
            }
        }
    }
    let missing: Vec<&RowKey> = needed.filter(|k| !all.rows.contains_key(k)).collect();
    if let Some(first) = missing.first() {
        bail!(
            "--merge: {} rows are in none of the shards (the first: figure {}, {:?}, trial {}, {}); \
             run the missing shards, with the same options",
            missing.len(),
            first.figure,
            first.cell,
            first.trial,
            first.variant
        );
    }
    Ok(all)
}

/// Fails if `out` holds raw rows of units that are not among `units`: a shard writes its own
/// rows only, so it would drop them.
pub(crate) fn check_shard_folder(
    out: &Path,
    cells: &BTreeMap<Figure, BTreeSet<DataPoint>>,
    units: &BTreeSet<(DataPoint, usize)>,
) -> anyhow::Result<()> {
    for (&f, figure_cells) in cells {
        let mut rows = Rows::default();
        rows.load_raw(out, f, &figure_cells.iter().copied().collect::<Vec<_>>())?;
        if let Some(key) = rows.rows.keys().find(|k| !units.contains(&(k.cell, k.trial))) {
            bail!(
                "--shard: {} holds rows of other units (figure {f}, {:?} trial {}: an unsharded run's or \
                 another shard's), which this shard's files would drop: give each shard a folder of its own",
                out.display(),
                key.cell,
                key.trial
            );
        }
    }
    Ok(())
}
