//! `--shard I/N` and `--merge DIR...`: a run's (cell, trial) units split over machines, and the
//! shards' raw rows gathered into the files of one run.

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

use anyhow::bail;
use evoi_study::Shard;

use crate::manifest::{Made, Manifest};
use crate::output::Rows;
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

/// The raw rows of the shards in `dirs` for `figures`, each folder's manifest checked against
/// the current sources and seed. Fails on a folder of another run and on a row two shards hold.
pub(crate) fn load_shards(
    dirs: &[PathBuf],
    cells: &BTreeMap<Figure, BTreeSet<DataPoint>>,
    current: &Made,
) -> anyhow::Result<Rows> {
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
    Ok(all)
}
