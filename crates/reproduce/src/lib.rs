//! The reproduction of the paper's Figures 3, 5, 6 and 7 and of our scaling figure (`cargo
//! xtask reproduce-figures` runs it): the protocol of `docs/PROTOCOL.md`, per-figure raw and
//! summary CSVs, SVG plots and the tables of claims, every figure through one path.
//!
//! Resumable: after every batch of trials the raw CSVs are rewritten atomically, and a rerun of
//! the same code and seed (the output's manifest, per figure) skips every (cell, method,
//! trial) row already there. Any other rerun recomputes the figure's rows and says why.
//! Deterministic: rows are keyed and sorted, and every random draw is seeded from the instance,
//! so any thread count gives byte-identical CSVs (timing columns aside).

pub mod claims;
pub mod compute;
pub mod criteria;
pub mod manifest;
pub mod output;
pub mod plot;
mod scale_plot;
mod seeds;
mod shards;
pub mod spec;

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use anyhow::{Context as _, bail};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use manifest::{Made, Manifest};
use output::{RowKey, Rows, SummaryRow};
use spec::{DataPoint, Extent, FULL_TRIALS, Figure, Method, Protocols, Variant, instance_seed};

/// Options of `reproduce-figures`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Figures to produce, comma-separated: the paper's 3, 5, 6, 7 (default), `scale` (not
    /// the paper's, not run by default: time and EVOI against n and model size) and `criteria`
    /// (not the paper's, not run by default: the query criteria of the field against
    /// EVOI-greedy over 8 rounds of simulated answers).
    #[arg(long, value_delimiter = ',', default_values_t = Figure::PAPER)]
    figures: Vec<Figure>,
    /// Trials per data point (default 40 for the paper's figures and 3 for scale, or 2 and 1
    /// with --quick); for criteria, the instances of rock collection and of driving (default
    /// 20, or 2 with --quick).
    #[arg(long)]
    trials: Option<usize>,
    /// Base seed of every instance and method.
    #[arg(long, default_value_t = 2017)]
    seed: u64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// The small configuration used by CI: 2 trials per data point of the paper's figures,
    /// every figure and method; the scaling figure's small points, 1 trial each; the criteria
    /// study on 2 instances, the first 3 candidates of each gymnasium file and one session per
    /// truth.
    #[arg(long)]
    quick: bool,
    /// The scaling figure also at n = 10^6 candidates (greedy by the ascent and best-known, k =
    /// 2, 4, 8; about 10 minutes a trial). Resumes the rows of an earlier run in --out.
    #[arg(long, conflicts_with = "quick")]
    full: bool,
    /// Regenerate the quick configuration of the paper's figures and of the criteria study
    /// and compare it with the committed copy in tests/golden/, every column but the timings.
    #[arg(long)]
    check: bool,
    /// Output directory (default: target/figures). `--out figures` replaces the committed
    /// figures, and a full 40-trial run there also rewrites the generated table of
    /// docs/REPRODUCTION.md; so does a full `--protocol both` run into figures/protocols.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Which description of rock collection the rock figures (3, 5, 6) follow: the paper's text
    /// (`paper`, the default, docs/PROTOCOL.md), the paper authors' published code (`authors`:
    /// start (0, 0), noise to each reachable cell, overlapping bonus sets), or `both` side by
    /// side. The CSVs' domain column says which (`rock`, `rock-authors`).
    #[arg(long, value_enum, default_value_t = Protocols::Paper)]
    protocol: Protocols,
    /// Methods to leave out, comma-separated: a method's name (greedy-milp) or a figure's
    /// name for one backend of it (greedy-ascent).
    #[arg(long, value_delimiter = ',')]
    skip: Vec<String>,
    /// Recompute every row, ignoring the rows of an earlier run in the output directory (an
    /// earlier run of other code or another seed is never resumed in any case).
    #[arg(long)]
    fresh: bool,
    /// Run shard I of N only (`2/3`): the (cell, trial) units whose place among all of them,
    /// in the order of the raw CSVs, is I - 1 modulo N; writes their raw rows and the manifest
    /// into --out (one folder per shard), and no summary, plot or claims.
    #[arg(long, conflicts_with_all = ["merge", "check"])]
    shard: Option<evoi_study::Shard>,
    /// Gather the shards in these folders (run with the same options, sources and seed) into
    /// --out: the files of one unsharded run, every column but the timings byte for byte (the
    /// timings are the shards'). Refuses a folder of another run, a unit in two shards or in none.
    #[arg(long, num_args = 1.., value_name = "DIR", conflicts_with = "check")]
    merge: Vec<PathBuf>,
}

const REGENERATE_GOLDEN: &str =
    "cargo xtask reproduce-figures --figures 3,5,6,7,criteria --quick --fresh --out tests/golden";

/// Runs `reproduce-figures` for the repository at `root`.
pub fn run(args: Args, root: &Path) -> anyhow::Result<()> {
    if args.check {
        return check(&args, root);
    }
    let out = args.out.clone().unwrap_or_else(|| root.join("target").join("figures"));
    let produced = produce(&args, root, &out)?;
    print_summary(&produced.summaries);
    let mut written = produced.written;
    // A full run into the committed figures/ (or, with both protocols, figures/protocols/) also
    // refreshes its generated table in docs/REPRODUCTION.md.
    let committed = match args.protocol {
        Protocols::Paper => Some((root.join("figures"), BEGIN)),
        Protocols::Both => Some((root.join("figures").join("protocols"), BEGIN_PROTOCOLS)),
        Protocols::Authors => None,
    };
    let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if let Some((committed, begin)) = committed
        && produced.paper_trials == Some(FULL_TRIALS)
        && same(&out, &committed)
        && update_reproduction_doc(root, &out, begin)?
    {
        written.push(root.join("docs").join("REPRODUCTION.md"));
    }
    println!("\nWrote:");
    for f in &written {
        println!("  {}", f.display());
    }
    Ok(())
}

/// One unit of work: a cell's trial and the methods still missing for it.
struct Unit {
    cell: DataPoint,
    trial: usize,
    seed: u64,
    variants: Vec<Variant>,
    /// Whether its methods are timed with nothing else running.
    alone: bool,
}

/// What a run produced.
struct Produced {
    /// Each figure's summary.
    summaries: Vec<(Figure, Vec<SummaryRow>)>,
    /// Trials per cell of the paper's figures, if any ran.
    paper_trials: Option<usize>,
    /// The files written.
    written: Vec<PathBuf>,
}

/// The methods `--skip` leaves out of `figure`.
fn skipped(skip: &[String]) -> anyhow::Result<impl Fn(&Variant) -> bool + '_> {
    for s in skip {
        let a_variant = Figure::ALL.iter().flat_map(|f| f.methods()).any(|v| v.name() == *s);
        if !a_variant && s.parse::<Method>().is_err() {
            bail!("--skip {s:?}: no figure has that method (for example greedy-milp or greedy-ascent)");
        }
    }
    Ok(move |v: &Variant| skip.iter().any(|s| *s == v.name() || *s == v.method.name()))
}

impl Args {
    fn extent(&self) -> Extent {
        match (self.quick, self.full) {
            (true, _) => Extent::Quick,
            (false, false) => Extent::Standard,
            (false, true) => Extent::Full,
        }
    }
}

fn produce(args: &Args, root: &Path, out: &Path) -> anyhow::Result<Produced> {
    let figures: BTreeSet<Figure> = args.figures.iter().copied().collect();
    let trials = |f: Figure| args.trials.unwrap_or(f.default_trials(args.quick));
    if args.trials == Some(0) {
        bail!("--trials must be at least 1");
    }
    let is_skipped = skipped(&args.skip)?;
    if figures.contains(&Figure::Criteria) && (args.shard.is_some() || !args.merge.is_empty()) {
        bail!("the criteria study runs whole: --shard and --merge are for the other figures");
    }
    let current = Made::current(root, args.seed)?;
    let cells: BTreeMap<Figure, BTreeSet<DataPoint>> =
        figures.iter().map(|&f| (f, f.cells(args.protocol, args.extent()).into_iter().collect())).collect();
    let in_shard = args.shard.map(|s| shards::shard_units(&cells, trials, s));
    // Every row the run needs (a shard's: those of its units), in the order of the CSVs.
    let mut keys: Vec<(RowKey, bool)> = Vec::new();
    for (&f, figure_cells) in &cells {
        for &cell in figure_cells {
            for trial in (0..trials(f)).filter(|&t| in_shard.as_ref().is_none_or(|u| u.contains(&(cell, t))))
            {
                let seed = instance_seed(args.seed, &cell, trial);
                for &variant in f.methods().iter().filter(|v| !is_skipped(v) && f.runs(&cell, **v)) {
                    keys.push((RowKey { figure: f, cell, variant, trial, seed }, f.timed_alone()));
                }
            }
        }
    }
    // Checked before anything in --out is touched: a merge's shards hold every row once, and a
    // shard's folder holds no other unit's rows (which its files would drop).
    let merged = if args.merge.is_empty() {
        None
    } else {
        Some(shards::load_shards(out, &args.merge, &cells, &current, keys.iter().map(|(k, _)| k))?)
    };
    if let Some(units) = &in_shard {
        shards::check_shard_folder(out, &cells, units)?;
    }
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;

    // A figure's rows of an earlier run are resumed only under the same sources and seed.
    let mut manifest = Manifest::read(out);
    let mut resumed = BTreeSet::new();
    for &f in &figures {
        let raw = out.join(format!("{}_raw.csv", f.stem()));
        if !raw.exists() {
            continue;
        }
        // A merge replaces the output folder's rows by the shards'.
        match (args.fresh || merged.is_some(), current.mismatch(manifest.figures.get(&f))) {
            (false, None) => {
                resumed.insert(f);
            }
            (fresh, why) => {
                if let (false, Some(why)) = (fresh, why) {
                    eprintln!("reproduce-figures: figure {f}: recomputing every row, not resuming: {why}");
                }
                // Rows of another run must not sit beside this run's manifest line, or an
                // interruption before the first batch is written would let a rerun resume them.
                std::fs::remove_file(&raw).with_context(|| format!("removing {}", raw.display()))?;
            }
        }
    }
    for &f in &figures {
        manifest.figures.insert(f, current.clone());
    }
    let manifest_path = out.join(manifest::MANIFEST);
    output::write_atomic(&manifest_path, manifest.to_text(root).as_bytes())?;
    let mut written = vec![manifest_path];

    let mut previous = merged.unwrap_or_default();
    for &f in resumed.iter().filter(|&&f| f != Figure::Criteria) {
        previous.load_raw(out, f, &f.cells(args.protocol, args.extent()))?;
    }
    let mut rows = Rows::default();
    // (instance seed, methods still to run, timed alone) per (cell, trial).
    let mut wanted: BTreeMap<(DataPoint, usize), (u64, BTreeSet<Variant>, bool)> = BTreeMap::new();
    for (key, alone) in keys {
        match previous.rows.get(&key) {
            Some(m) => {
                rows.rows.insert(key, m.clone());
            }
            None => {
                let entry = wanted.entry((key.cell, key.trial)).or_insert((key.seed, BTreeSet::new(), false));
                entry.1.insert(key.variant);
                entry.2 |= alone;
            }
        }
    }
    // Which figures each (cell, method) feeds.
    let feeds = |cell: &DataPoint, variant: Variant| -> Vec<Figure> {
        cells
            .iter()
            .filter(|(f, c)| c.contains(cell) && f.methods().contains(&variant))
            .map(|(f, _)| *f)
            .collect()
    };
    let units: Vec<Unit> = wanted
        .into_iter()
        .map(|((cell, trial), (seed, variants, alone))| Unit {
            cell,
            trial,
            seed,
            variants: variants.into_iter().collect(),
            alone,
        })
        .collect();
    let kept = rows.rows.len();
    let threads = args.threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
    eprintln!(
        "reproduce-figures: figures {}, seed {}, {threads} threads, {} trial cells to run ({kept} rows kept from an earlier run) into {}",
        figures.iter().map(|f| format!("{f} ({} trials)", trials(*f))).collect::<Vec<_>>().join(", "),
        args.seed,
        units.len(),
        out.display()
    );
    let bar = ProgressBar::new(units.len() as u64);
    bar.set_style(ProgressStyle::with_template(
        "{bar:40} {pos}/{len} trial cells, {elapsed} elapsed, eta {eta}",
    )?);
    for batch in batches(&units, threads.max(1) * 2) {
        let results = pool.install(|| {
            batch
                .par_iter()
                .map(|u| {
                    let r = compute::measure(&u.cell, u.seed, &u.variants);
                    bar.inc(1);
                    r.with_context(|| format!("{:?}, trial {}", u.cell, u.trial))
                })
                .collect::<anyhow::Result<Vec<_>>>()
        })?;
        let mut fed = BTreeSet::new();
        for (u, measured) in batch.iter().zip(results) {
            for m in measured.into_iter().map(output::as_stored) {
                for f in feeds(&u.cell, m.variant) {
                    fed.insert(f);
                    let key =
                        RowKey { figure: f, cell: u.cell, variant: m.variant, trial: u.trial, seed: u.seed };
                    rows.rows.insert(key, m.clone());
                }
            }
        }
        for f in fed {
            rows.write_raw(out, f)?;
        }
    }
    bar.finish_and_clear();
    if let Some(shard) = args.shard {
        // A shard's rows alone: summaries, plots and claims come from the merge.
        for &f in &figures {
            rows.write_raw(out, f)?;
            written.push(out.join(format!("{}_raw.csv", f.stem())));
        }
        eprintln!("reproduce-figures: shard {shard}: merge the shards' folders with --merge");
        return Ok(Produced { summaries: Vec::new(), paper_trials: None, written });
    }
    let mut summaries = Vec::new();
    for &f in figures.iter().filter(|&&f| f != Figure::Criteria) {
        rows.write_raw(out, f)?;
        let summary = rows.summary(f);
        output::write_summary(out, f, &summary)?;
        if f.is_paper() {
            plot::plot(out, f, &summary)?;
        } else {
            scale_plot::plot(out, &summary)?;
        }
        for name in [
            format!("{}_raw.csv", f.stem()),
            format!("{}_summary.csv", f.stem()),
            format!("{}.svg", f.stem()),
        ] {
            written.push(out.join(name));
        }
        summaries.push((f, summary));
    }
    let paper_trials = figures.iter().find(|f| f.is_paper()).map(|&f| trials(f));
    if let Some(trials) = paper_trials {
        let paper: Vec<_> = summaries.iter().filter(|(f, _)| f.is_paper()).cloned().collect();
        let table = claims::claims_table(&paper, &rows, trials, FULL_TRIALS)?;
        output::write_atomic(&out.join("claims.md"), table.as_bytes())?;
        written.push(out.join("claims.md"));
    }
    if let Some((_, summary)) = summaries.iter().find(|(f, _)| *f == Figure::Scale) {
        let table = claims::scale::claims_table(summary, trials(Figure::Scale))?;
        output::write_atomic(&out.join("scale_claims.md"), table.as_bytes())?;
        written.push(out.join("scale_claims.md"));
    }
    if figures.contains(&Figure::Criteria) {
        let plan = criteria::Plan::new(trials(Figure::Criteria), args.quick);
        let methods: Vec<Method> =
            criteria::METHODS.into_iter().filter(|&m| !is_skipped(&Variant::of(m))).collect();
        let resume = resumed.contains(&Figure::Criteria);
        let study = criteria::produce(root, out, args.seed, plan, &methods, resume, threads)?;
        let table = claims::criteria::claims_table(&study.summary, &study.agreement, &methods, plan)?;
        output::write_atomic(&out.join("criteria_claims.md"), table.as_bytes())?;
        println!("Criteria study:\n{table}");
        written.extend(study.written);
        written.push(out.join("criteria_claims.md"));
    }
    Ok(Produced { summaries, paper_trials, written })
}

/// The units in batches: up to `size` units of one pool at a time, and each unit timed alone
/// in a batch of its own.
fn batches(units: &[Unit], size: usize) -> Vec<&[Unit]> {
    let mut out = Vec::new();
    let mut start = 0;
    while start < units.len() {
        let end = if units[start].alone {
            start + 1
        } else {
            let run = units[start..].iter().take(size).take_while(|u| !u.alone).count();
            start + run
        };
        out.push(&units[start..end]);
        start = end;
    }
    out
}

fn print_summary(summaries: &[(Figure, Vec<SummaryRow>)]) {
    if summaries.is_empty() {
        return;
    }
    println!(
        "{:<7} {:<10} {:>7} {:>4} {:>3} {:<18} {:>6} {:>22} {:>12}",
        "figure", "domain", "setting", "n", "k", "method", "trials", "EVOI (95% CI)", "seconds"
    );
    for (f, rows) in summaries {
        for r in rows {
            println!(
                "{:<7} {:<10} {:>7} {:>4} {:>3} {:<18} {:>6} {:>12.4} +- {:<7.4} {:>12.6}",
                f.name(),
                r.cell.domain.name(),
                r.cell.grid.map_or_else(|| r.cell.setting_label(), |g| format!("{}x{}", g.width, g.height)),
                r.cell.n,
                r.cell.k,
                r.variant.name(),
                r.trials,
                r.evoi.mean,
                r.evoi.ci95,
                r.seconds.mean
            );
        }
    }
}

/// Regenerates the quick configuration in a scratch directory and compares it with tests/golden.
fn check(args: &Args, root: &Path) -> anyhow::Result<()> {
    let golden = root.join("tests").join("golden");
    let scratch = tempfile::Builder::new().prefix("evoi-check-").tempdir()?;
    let quick = Args {
        figures: Figure::CHECKED.to_vec(),
        trials: None,
        seed: args.seed,
        threads: args.threads,
        quick: true,
        full: false,
        check: false,
        out: Some(scratch.path().to_path_buf()),
        protocol: Protocols::Paper,
        skip: Vec::new(),
        fresh: true,
        shard: None,
        merge: Vec::new(),
    };
    produce(&quick, root, scratch.path())?;
    let mut problems = Vec::new();
    let criteria_files = [criteria::AGREEMENT.to_string()];
    for f in Figure::CHECKED {
        let extra = if f == Figure::Criteria { &criteria_files[..] } else { &[] };
        let files = [format!("{}_raw.csv", f.stem()), format!("{}_summary.csv", f.stem())];
        for name in files.iter().chain(extra) {
            let expected = golden.join(name);
            if !expected.exists() {
                problems.push(format!("{} is missing", expected.display()));
                continue;
            }
            if let Some(diff) = output::compare_ignoring_timings(&expected, &scratch.path().join(name))? {
                problems.push(format!("{name}: {diff}"));
            }
        }
    }
    if problems.is_empty() {
        println!(
            "reproduce-figures --check: the quick configuration of figures 3, 5, 6, 7 and criteria matches tests/golden (timings aside)"
        );
        Ok(())
    } else {
        bail!(
            "reproduce-figures --check failed:\n  {}\nIf the change is intended, run `{REGENERATE_GOLDEN}` and commit the result.",
            problems.join("\n  ")
        )
    }
}

const BEGIN: &str = "<!-- BEGIN GENERATED: cargo xtask reproduce-figures -->";
const BEGIN_PROTOCOLS: &str = "<!-- BEGIN GENERATED: cargo xtask reproduce-figures --protocol both -->";
const END: &str = "<!-- END GENERATED -->";

/// Replaces the generated block that opens with `begin` in docs/REPRODUCTION.md with the claims
/// table; false when the document or its markers are missing.
fn update_reproduction_doc(root: &Path, out: &Path, begin: &str) -> anyhow::Result<bool> {
    let path = root.join("docs").join("REPRODUCTION.md");
    let Ok(doc) = std::fs::read_to_string(&path) else { return Ok(false) };
    let Some(b) = doc.find(begin) else { return Ok(false) };
    let Some(e) = doc[b..].find(END).map(|e| b + e) else { return Ok(false) };
    let table = std::fs::read_to_string(out.join("claims.md"))?;
    let updated = format!("{}{begin}\n{table}{}", &doc[..b], &doc[e..]);
    output::write_atomic(&path, updated.as_bytes())?;
    Ok(true)
}
