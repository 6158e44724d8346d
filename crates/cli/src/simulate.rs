//! `evoi simulate`: simulated-user studies on a domain file. Each true candidate in turn answers
//! R rounds of each method's questions, over S seeds, through the same session type as
//! `elicit`; the regret of the robot's plan and the belief on the truth are recorded per round,
//! in parallel and deterministically.

use std::path::Path;

use anyhow::{Context as _, bail};
use evoi_domain::Domain;
use evoi_methods::Method;
use evoi_session::{Session, SessionSettings, Status};
use plotters::prelude::*;
use rayon::prelude::*;

/// What a study runs.
#[derive(Debug, Clone)]
pub struct SimulateOptions {
    /// Every session's settings but its method and seed: k, the rounds, the method settings
    /// with the operator model (the simulated operators answer by it). A study never stops a
    /// session for a low EVOI.
    pub session: SessionSettings,
    /// The methods compared.
    pub methods: Vec<Method>,
    /// Seeds per (method, true candidate): seed, seed + 1, ...
    pub seeds: usize,
    /// The first seed.
    pub seed: u64,
    /// The true candidates (default: every candidate in turn).
    pub truths: Vec<usize>,
}

/// One row of the study's CSV: after `round` answers (0: before any question).
#[derive(Debug, Clone, PartialEq)]
pub struct SimulatedRound {
    /// The method.
    pub method: Method,
    /// The true candidate.
    pub truth: usize,
    /// The session's seed.
    pub seed: u64,
    /// Answers given so far.
    pub round: usize,
    /// V*_truth - V_truth of the plan optimal for the belief.
    pub regret: f64,
    /// The belief's probability of the true candidate.
    pub belief_on_truth: f64,
}

/// The CSV header.
pub const SIMULATE_HEADER: &str = "method,truth,seed,round,regret,belief_on_truth";

/// Runs the study: one session per (method, truth, seed), in parallel; rows in that order, then
/// by round. A session that stops early (a certain belief) keeps its last regret for the rounds
/// left.
pub fn simulate(
    domain: &Domain,
    options: &SimulateOptions,
    progress: &(dyn Fn() + Sync),
) -> anyhow::Result<Vec<SimulatedRound>> {
    let n = domain.model().num_candidates();
    if let Some(&t) = options.truths.iter().find(|&&t| t >= n) {
        bail!("--operator candidate:{t}: the domain has {n} candidates (0-based)");
    }
    if options.methods.is_empty() || options.seeds == 0 || options.session.rounds == 0 {
        bail!("simulate needs at least one method, one seed and one round");
    }
    domain.model().candidate_optima()?;
    let jobs: Vec<(Method, usize, u64)> = options
        .methods
        .iter()
        .flat_map(|&method| {
            options
                .truths
                .iter()
                .flat_map(move |&truth| (0..options.seeds as u64).map(move |s| (method, truth, s)))
        })
        .collect();
    let runs: Vec<Vec<SimulatedRound>> = jobs
        .par_iter()
        .map(|&(method, truth, s)| {
            let seed = options.seed.wrapping_add(s);
            let rows = one_session(domain, options, method, truth, seed);
            progress();
            rows.with_context(|| format!("{method}, candidate {truth}, seed {seed}"))
        })
        .collect::<anyhow::Result<_>>()?;
    Ok(runs.into_iter().flatten().collect())
}

fn one_session(
    domain: &Domain,
    options: &SimulateOptions,
    method: Method,
    truth: usize,
    seed: u64,
) -> anyhow::Result<Vec<SimulatedRound>> {
    let settings = SessionSettings { method, seed, min_evoi: None, ..options.session.clone() };
    let mut session =
        Session::new(domain, settings, domain.model().prior().clone())?.with_simulated_operator(truth)?;
    let row = |round: usize, belief: &evoi_query::Belief, regret: f64| SimulatedRound {
        method,
        truth,
        seed,
        round,
        regret,
        belief_on_truth: belief.probabilities()[truth],
    };
    let initial = session.transcript().initial_regret.context("a simulated session's regret")?;
    let mut rows = vec![row(0, session.belief(), initial)];
    for round in 1..=options.session.rounds {
        // The operator's answer depends on (seed, round, truth) only: every method meets the
        // same draws, and `evoi elicit --operator candidate:I --seed S` with the same settings
        // (--about-equal off and --min-evoi -1, which elicit's defaults differ from) answers alike.
        if session.advance()? == Status::Asking {
            session.answer_simulated()?;
            let last = session.rounds().last().context("the answered round")?;
            let regret = last.record.regret.context("a simulated round's regret")?;
            rows.push(row(round, &last.after, regret));
        } else {
            // Certain: the plan no longer changes.
            let last = rows[rows.len() - 1].clone();
            rows.push(SimulatedRound { round, ..last });
        }
    }
    Ok(rows)
}

/// The rows as CSV, numbers with 9 decimals.
pub fn to_csv(rows: &[SimulatedRound]) -> String {
    let mut text = format!("{SIMULATE_HEADER}\n");
    for r in rows {
        text.push_str(&format!(
            "{},{},{},{},{:.9},{:.9}\n",
            r.method, r.truth, r.seed, r.round, r.regret, r.belief_on_truth
        ));
    }
    text
}

/// Mean regret and its 95% interval (1.96 sd / sqrt(count)) per method and round.
pub fn regret_curves(rows: &[SimulatedRound], methods: &[Method]) -> Vec<(Method, Vec<(f64, f64)>)> {
    methods
        .iter()
        .map(|&m| {
            let rounds = rows.iter().filter(|r| r.method == m).map(|r| r.round).max().unwrap_or(0);
            let curve = (0..=rounds)
                .map(|round| {
                    let xs: Vec<f64> =
                        rows.iter().filter(|r| r.method == m && r.round == round).map(|r| r.regret).collect();
                    let count = xs.len().max(1) as f64;
                    let mean = xs.iter().sum::<f64>() / count;
                    let var = if xs.len() > 1 {
                        xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (count - 1.0)
                    } else {
                        0.0
                    };
                    (mean, 1.96 * var.sqrt() / count.sqrt())
                })
                .collect();
            (m, curve)
        })
        .collect()
}

const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// The SVG of regret against rounds: one line per method with its 95% intervals.
pub fn to_svg(rows: &[SimulatedRound], methods: &[Method], title: &str) -> anyhow::Result<String> {
    let curves = regret_curves(rows, methods);
    let rounds = curves.iter().map(|(_, c)| c.len()).max().unwrap_or(1).max(2) - 1;
    let top =
        curves.iter().flat_map(|(_, c)| c.iter().map(|(m, ci)| m + ci)).fold(0.0f64, f64::max).max(1e-9)
            * 1.1;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, 480)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(64)
            .build_cartesian_2d(-0.2f64..rounds as f64 + 0.2, 0.0f64..top)?;
        chart
            .configure_mesh()
            .light_line_style(TRANSPARENT)
            .x_desc("answers given")
            .y_desc("regret of the robot's plan")
            .x_labels(rounds + 1)
            .x_label_formatter(&|x| format!("{x:.0}"))
            .draw()?;
        // Methods are set a little apart along x, so that equal curves stay visible.
        let spread = 0.12 / curves.len().max(1) as f64;
        for (i, (method, curve)) in curves.iter().enumerate() {
            let colour = COLOURS[i % COLOURS.len()];
            let dx = (i as f64 - (curves.len() as f64 - 1.0) / 2.0) * spread;
            let points: Vec<(f64, f64)> =
                curve.iter().enumerate().map(|(r, (m, _))| (r as f64 + dx, *m)).collect();
            chart
                .draw_series(LineSeries::new(points, colour.stroke_width(2)))?
                .label(method.name())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2)));
            chart.draw_series(curve.iter().enumerate().map(|(r, (m, ci))| {
                ErrorBar::new_vertical(r as f64 + dx, (m - ci).max(0.0), *m, m + ci, colour.filled(), 6)
            }))?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .draw()?;
        root.present()?;
    }
    Ok(svg.replacen("<svg ", "<!-- written by evoi simulate -->\n<svg ", 1))
}

/// The files a study writes, and how each of them begins.
const STUDY_FILES: [(&str, &str); 2] =
    [("simulate.csv", SIMULATE_HEADER), ("simulate.svg", "<!-- written by evoi simulate -->")];

/// Checks, before any work, that `dir` holds no `simulate.csv` or `simulate.svg` that an
/// earlier `evoi simulate` did not write.
pub fn check_study_dir(dir: &Path) -> anyhow::Result<()> {
    for (name, ours) in STUDY_FILES {
        let path = dir.join(name);
        if std::fs::symlink_metadata(&path).is_ok() {
            let ours =
                path.is_file() && std::fs::read_to_string(&path).is_ok_and(|text| text.starts_with(ours));
            if !ours {
                bail!("{}: exists and was not written by evoi simulate; not replacing it", path.display());
            }
        }
    }
    Ok(())
}

/// Writes `simulate.csv` and `simulate.svg` into `dir` (checked again, both before either is
/// written), replacing only files an earlier `evoi simulate` wrote.
pub fn write_study(dir: &Path, csv: &str, svg: &str) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("--out {}", dir.display()))?;
    check_study_dir(dir)?;
    for ((name, _), text) in STUDY_FILES.iter().zip([csv, svg]) {
        let path = dir.join(name);
        evoi_io::write_atomic(&path, text.as_bytes()).with_context(|| path.display().to_string())?;
    }
    Ok(())
}
