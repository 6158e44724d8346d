//! The reproduction of the paper's Figures 3, 5, 6 and 7 (`cargo xtask reproduce-figures` runs
//! it): the protocol of `docs/PROTOCOL.md`, per-figure raw and summary CSVs, SVG plots and the
//! table of the paper's claims.
//!
//! Resumable: after every batch of trials the raw CSVs are rewritten atomically, and a rerun of
//! the same code and settings (the output's manifest) skips every (cell, method, trial) row
//! already there. Any other rerun recomputes every row and says why.
//! Deterministic: rows are keyed and sorted, and every random draw is seeded from the instance,
//! so any thread count gives byte-identical CSVs (timing columns aside).

pub mod claims;
pub mod compute;
pub mod manifest;
pub mod output;
pub mod plot;
pub mod scale;
mod scale_plot;
pub mod spec;

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use anyhow::{Context as _, bail};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use output::{RowKey, Rows, SummaryRow};
use spec::{DataPoint, FIGURES, Method, Protocols, cells_under, instance_seed, methods};

/// Options of `reproduce-figures`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Figures to produce, comma-separated: the paper's 3, 5, 6, 7 (default), and `scale`
    /// (not the paper's, not run by default: time and EVOI against n and model size).
    #[arg(long, value_delimiter = ',', default_values_t = FIGURES.map(|f| f.to_string()))]
    figures: Vec<String>,
    /// Trials per data point (default 40, or 2 with --quick).
    #[arg(long)]
    trials: Option<usize>,
    /// Base seed of every instance and method.
    #[arg(long, default_value_t = 2017)]
    seed: u64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// The small configuration used by CI: 2 trials per data point, every figure and method.
    #[arg(long)]
    quick: bool,
    /// Regenerate the quick configuration and compare it with the committed copy in
    /// tests/golden/, every column but the timings.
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
    /// Methods to leave out, comma-separated (for example greedy-milp).
    #[arg(long, value_delimiter = ',')]
    skip: Vec<String>,
    /// Recompute every row, ignoring the rows of an earlier run in the output directory (an
    /// earlier run of other code or settings is never resumed in any case).
    #[arg(long)]
    fresh: bool,
}

const QUICK_TRIALS: usize = 2;
const FULL_TRIALS: usize = 40;
const REGENERATE_GOLDEN: &str = "cargo xtask reproduce-figures --quick --fresh --out tests/golden";

/// Runs `reproduce-figures` for the repository at `root`.
pub fn run(args: Args, root: &Path) -> anyhow::Result<()> {
    if args.check {
        return check(&args, root);
    }
    let out = args.out.clone().unwrap_or_else(|| root.join("target").join("figures"));
    let paper: Vec<u8> = args
        .figures
        .iter()
        .filter(|f| f.as_str() != "scale")
        .map(|f| f.parse::<u8>().ok().filter(|f| FIGURES.contains(f)))
        .collect::<Option<_>>()
        .with_context(|| {
            format!("--figures {}: expected some of 3, 5, 6, 7 and scale", args.figures.join(","))
        })?;
    if args.figures.iter().any(|f| f == "scale") {
        let trials = args.trials.unwrap_or(if args.quick { 1 } else { scale::FULL_TRIALS });
        if trials == 0 {
            bail!("--trials must be at least 1");
        }
        let written = scale::run(root, &out, args.quick, trials, args.seed, args.fresh)?;
        println!("\nWrote:");
        for f in &written {
            println!("  {}", f.display());
        }
        if paper.is_empty() {
            return Ok(());
        }
    }
    let args = Args { figures: paper.iter().map(|f| f.to_string()).collect(), ..args };
    let trials = args.trials.unwrap_or(if args.quick { QUICK_TRIALS } else { FULL_TRIALS });
    let (summaries, mut written) = produce(&args, root, &out, trials)?;
    print_summary(&summaries);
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
        && trials == FULL_TRIALS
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
    methods: Vec<Method>,
}

/// What a run produced: each figure's summary, and the files written.
type Produced = (Vec<(u8, Vec<SummaryRow>)>, Vec<PathBuf>);

fn produce(args: &Args, root: &Path, out: &Path, trials: usize) -> anyhow::Result<Produced> {
    if trials == 0 {
        bail!("--trials must be at least 1");
    }
    let figures: BTreeSet<u8> = args.figures.iter().filter_map(|f| f.parse().ok()).collect();
    if let Some(f) = figures.iter().find(|f| !FIGURES.contains(f)) {
        bail!("unknown figure {f}: expected some of 3, 5, 6, 7");
    }
    let skip: Vec<Method> = args
        .skip
        .iter()
        .map(|s| s.parse::<Method>().with_context(|| format!("--skip {s:?}")))
        .collect::<anyhow::Result<_>>()?;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mut skipped: Vec<String> = skip.iter().map(|m| m.name()).collect();
    skipped.sort_unstable();
    let list = |items: Vec<String>| items.join(", ");
    let settings = vec![
        format!("figures {{{}}}", list(figures.iter().map(u8::to_string).collect())),
        format!("trials {trials}"),
        format!("seed {}", args.seed),
        format!("skip [{}]", list(skipped.iter().map(|s| format!("\"{s}\"")).collect())),
        format!("protocol {}", args.protocol.name()),
    ];
    let current = manifest::Manifest::current(root, settings)?;
    let mut fresh = args.fresh;
    if !fresh {
        let earlier = manifest::Manifest::read(out);
        let any_rows = figures.iter().any(|f| out.join(format!("fig{f}_raw.csv")).exists());
        if let Some(why) = current.mismatch(earlier.as_ref()).filter(|_| any_rows) {
            eprintln!("reproduce-figures: recomputing every row, not resuming: {why}");
            fresh = true;
        }
    }
    if fresh {
        // Rows of another run must not sit beside this run's manifest, or an interruption
        // before the first batch is written would let the next run resume them.
        for &f in &figures {
            let raw = out.join(format!("fig{f}_raw.csv"));
            if raw.exists() {
                std::fs::remove_file(&raw).with_context(|| format!("removing {}", raw.display()))?;
            }
        }
    }
    let manifest_path = out.join(manifest::MANIFEST);
    output::write_atomic(&manifest_path, current.to_text(root).as_bytes())?;
    let mut written = vec![manifest_path];

    // Rows of an earlier run that still belong to this configuration.
    let mut previous = Rows::default();
    if !fresh {
        for &f in &figures {
            previous.load_raw(out, f, &cells_under(f, args.protocol))?;
        }
    }
    let mut rows = Rows::default();
    // (instance seed, methods still to run) per (cell, trial).
    let mut wanted: BTreeMap<(DataPoint, usize), (u64, BTreeSet<Method>)> = BTreeMap::new();
    for &f in &figures {
        for cell in cells_under(f, args.protocol) {
            for trial in 0..trials {
                let seed = instance_seed(args.seed, &cell, trial);
                for &method in methods(f).iter().filter(|m| !skip.contains(m)) {
                    let key = RowKey { figure: f, cell, method, trial, seed };
                    match previous.rows.get(&key) {
                        Some(m) => {
                            rows.rows.insert(key, m.clone());
                        }
                        None => {
                            let entry =
                                wanted.entry((cell, trial)).or_insert_with(|| (seed, BTreeSet::new()));
                            entry.1.insert(method);
                        }
                    }
                }
            }
        }
    }
    // Which figures each (cell, method) feeds.
    let feeds = |cell: &DataPoint, method: Method| -> Vec<u8> {
        figures
            .iter()
            .copied()
            .filter(|&f| cells_under(f, args.protocol).contains(cell) && methods(f).contains(&method))
            .collect()
    };
    let units: Vec<Unit> = wanted
        .into_iter()
        .map(|((cell, trial), (seed, methods))| Unit {
            cell,
            trial,
            seed,
            methods: methods.into_iter().collect(),
        })
        .collect();
    let kept = rows.rows.len();
    let threads = args.threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
    eprintln!(
        "reproduce-figures: figures {:?}, {trials} trials, seed {}, {threads} threads, {} trial cells to run ({kept} rows kept from an earlier run) into {}",
        figures,
        args.seed,
        units.len(),
        out.display()
    );
    let bar = ProgressBar::new(units.len() as u64);
    bar.set_style(ProgressStyle::with_template(
        "{bar:40} {pos}/{len} trial cells, {elapsed} elapsed, eta {eta}",
    )?);
    for batch in units.chunks(threads.max(1) * 2) {
        let results = pool.install(|| {
            batch
                .par_iter()
                .map(|u| {
                    let r = compute::measure(&u.cell, u.seed, &u.methods);
                    bar.inc(1);
                    r.with_context(|| format!("{:?}, trial {}", u.cell, u.trial))
                })
                .collect::<anyhow::Result<Vec<_>>>()
        })?;
        for (u, measured) in batch.iter().zip(results) {
            for m in measured.into_iter().map(output::as_stored) {
                for f in feeds(&u.cell, m.method) {
                    rows.rows.insert(
                        RowKey { figure: f, cell: u.cell, method: m.method, trial: u.trial, seed: u.seed },
                        m.clone(),
                    );
                }
            }
        }
        for &f in &figures {
            rows.write_raw(out, f)?;
        }
    }
    bar.finish_and_clear();
    let mut summaries = Vec::new();
    for &f in &figures {
        rows.write_raw(out, f)?;
        let summary = rows.summary(f);
        output::write_summary(out, f, &summary)?;
        plot::plot(out, f, &summary)?;
        for name in [format!("fig{f}_raw.csv"), format!("fig{f}_summary.csv"), format!("fig{f}.svg")] {
            written.push(out.join(name));
        }
        summaries.push((f, summary));
    }
    let table = claims::claims_table(&summaries, &rows, trials, FULL_TRIALS);
    output::write_atomic(&out.join("claims.md"), table.as_bytes())?;
    written.push(out.join("claims.md"));
    Ok((summaries, written))
}

fn print_summary(summaries: &[(u8, Vec<SummaryRow>)]) {
    println!(
        "{:<7} {:<8} {:>7} {:>3} {:>3} {:<17} {:>6} {:>22} {:>12}",
        "figure", "domain", "setting", "n", "k", "method", "trials", "EVOI (95% CI)", "seconds"
    );
    for (f, rows) in summaries {
        for r in rows {
            println!(
                "{:<7} {:<8} {:>7} {:>3} {:>3} {:<17} {:>6} {:>12.4} +- {:<7.4} {:>12.6}",
                f,
                r.cell.domain.name(),
                r.cell.setting_label(),
                r.cell.n,
                r.cell.k,
                r.method.name(),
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
    let scratch = std::env::temp_dir().join(format!("evoi-check-{}", std::process::id()));
    if scratch.exists() {
        std::fs::remove_dir_all(&scratch)?;
    }
    let quick = Args {
        figures: FIGURES.map(|f| f.to_string()).to_vec(),
        trials: None,
        seed: args.seed,
        threads: args.threads,
        quick: true,
        check: false,
        out: Some(scratch.clone()),
        protocol: Protocols::Paper,
        skip: Vec::new(),
        fresh: true,
    };
    produce(&quick, root, &scratch, QUICK_TRIALS)?;
    let mut problems = Vec::new();
    for f in FIGURES {
        for name in [format!("fig{f}_raw.csv"), format!("fig{f}_summary.csv")] {
            let expected = golden.join(&name);
            if !expected.exists() {
                problems.push(format!("{} is missing", expected.display()));
                continue;
            }
            if let Some(diff) = output::compare_ignoring_timings(&expected, &scratch.join(&name))? {
                problems.push(format!("{name}: {diff}"));
            }
        }
    }
    std::fs::remove_dir_all(&scratch)?;
    if problems.is_empty() {
        println!("reproduce-figures --check: the quick configuration matches tests/golden (timings aside)");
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
