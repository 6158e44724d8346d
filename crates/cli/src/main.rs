//! `evoi`: solve a domain file, choose a query for it, or elicit the operator's reward with a
//! person (or a simulated operator) answering a sequence of queries.

use std::io::{self, BufRead, Write};
use std::path::PathBuf;

mod args;

use anyhow::Context as _;
use args::{
    AboutEqualArg, Format, GreedyArgs, SessionArgs, load_domain, parse_about_equal, parse_belief,
    parse_candidate,
};
use clap::{Parser, Subcommand};
use evoi_cli::{
    ElicitOptions, Operator, SimulateOptions, Style, check_study_dir, choose, elicit, likely_path,
    operator_models, regret_curves, render, reward_panels, runner, simulate, state_path, to_csv, to_json,
    to_svg, write_study,
};
use evoi_methods::{Method, MethodOptions};

#[derive(Parser)]
#[command(
    name = "evoi",
    version,
    about = "Exact value-of-information queries for planning under reward uncertainty"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulated-user studies: each true candidate in turn answers R rounds of each method's
    /// questions over S seeds; writes the regret and the belief on the truth per round (CSV) and
    /// regret against rounds (SVG).
    #[command(
        after_help = "Examples:\n  evoi simulate examples/domains/rock-collection.toml --k 2 --methods greedy,query-projection,random\n  \
        evoi simulate examples/domains/tabular.toml --k 2 --methods greedy,optimal --beta 5 --seeds 20 --out study"
    )]
    Simulate {
        /// A domain file, or `-` to read it from standard input.
        file: PathBuf,
        /// Options per question.
        #[arg(long, short)]
        k: usize,
        /// The methods compared, comma-separated (names as for `query`).
        #[arg(long, value_delimiter = ',', default_value = "greedy,random")]
        methods: Vec<Method>,
        /// Rounds per session.
        #[arg(long, default_value_t = 5)]
        rounds: usize,
        /// Sessions per method and true candidate, with seeds --seed, --seed + 1, ...
        #[arg(long, default_value_t = 10)]
        seeds: usize,
        /// The first seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// `all` (every candidate in turn is the truth) or `candidate:I`.
        #[arg(long, default_value = "all")]
        operator: String,
        /// Boltzmann rationality of the simulated operators and of the robot's model of them,
        /// as for `elicit`; none is the noiseless operator.
        #[arg(long, allow_negative_numbers = true)]
        beta: Option<f64>,
        /// The "about equal" answer, as for `elicit` (a fraction, or off; off by default here, so
        /// that simulated operators always pick an option).
        #[arg(long, default_value = "off", value_parser = parse_about_equal)]
        about_equal: AboutEqualArg,
        /// Worker threads (default: all cores); the results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Where simulate.csv and simulate.svg go.
        #[arg(long, default_value = "evoi-simulate")]
        out: PathBuf,
        #[command(flatten)]
        greedy: GreedyArgs,
    },
    /// Elicitation in a browser: serves a page that draws each question and takes the answer as
    /// a click, over the same sessions as `elicit`.
    #[command(after_help = "Examples:\n  evoi serve examples/domains/custom-world.toml\n  \
        evoi serve examples/domains/rock-collection.toml --k 3 --port 8000\n  \
        evoi serve examples/domains/tabular.toml --k 2 --method greedy --beta 5")]
    Serve {
        /// A domain file.
        file: PathBuf,
        /// Options per question.
        #[arg(long, short, default_value_t = 2)]
        k: usize,
        /// How to choose each question, as for `elicit`.
        #[arg(long)]
        method: Option<Method>,
        /// The address to listen on. Only this machine can reach the default; any other address
        /// is warned about.
        #[arg(long, default_value = "127.0.0.1")]
        host: String,
        /// The port (0: any free one).
        #[arg(long, default_value_t = 8765)]
        port: u16,
        #[command(flatten)]
        session: SessionArgs,
        /// At most this many sessions at once (each browser tab is one).
        #[arg(long, default_value_t = 8)]
        max_sessions: usize,
        /// A session unused for this many minutes is dropped.
        #[arg(long, default_value_t = 60)]
        idle_minutes: u64,
    },
    /// Print a shell completion script for evoi.
    #[command(
        after_help = "Examples:\n  evoi completions bash > ~/.local/share/bash-completion/completions/evoi\n  \
        evoi completions zsh > ~/.zfunc/_evoi\n  evoi completions fish > ~/.config/fish/completions/evoi.fish"
    )]
    Completions {
        /// The shell: bash, zsh, fish, elvish or powershell.
        shell: clap_complete::Shell,
    },
    /// The policy optimal under the prior and its value under each candidate.
    #[command(after_help = "Examples:\n  evoi solve examples/domains/tabular.toml\n  \
        evoi solve examples/domains/rock-collection.toml --format json\n  \
        cat examples/domains/tabular.toml | evoi solve -")]
    Solve {
        /// A domain file (see docs/DOMAIN-FORMAT.md), or `-` to read it from standard input.
        file: PathBuf,
        /// Output format (JSON schema `evoi-solve/1`, docs/CLI-JSON.md).
        #[arg(long, value_enum, default_value = "text")]
        format: Format,
        /// Also draw what the rewards mark on a grid: each named feature's cells, or each
        /// candidate's rewarded and penalised cells.
        #[arg(long)]
        show_rewards: bool,
    },
    /// Choose a k-option query and show it with its EUS, EPU, EVOI and time.
    #[command(after_help = "Examples:\n  evoi query examples/domains/rock-collection.toml --k 2\n  \
        evoi query examples/domains/rock-collection.toml --k 3 --method optimal --format json\n  \
        evoi query examples/domains/custom-world.toml --k 2 --method query-projection --seed 7")]
    Query {
        /// A domain file, or `-` to read it from standard input.
        file: PathBuf,
        /// Options in the query.
        #[arg(long, short)]
        k: usize,
        /// How to choose it: optimal, greedy, greedy-milp, greedy-qi, best-known, sampling-N,
        /// sampling-pool-N, query-projection, belief-change, disagreement or random.
        #[arg(long, default_value = "greedy")]
        method: Method,
        /// Seed of the method's random draws.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Output format.
        #[arg(long, value_enum, default_value = "text")]
        format: Format,
        #[command(flatten)]
        greedy: GreedyArgs,
    },
    /// Ask a sequence of queries, update the belief after each answer, and show the final plan.
    #[command(
        after_help = "Answers: a number picks an option, = says they are about equal, u takes back the \
        last answer, ? shows each option's value under each candidate, q stops.\n\nExamples:\n  \
        evoi elicit examples/domains/rock-collection.toml --k 2 --transcript session.json\n  \
        evoi elicit examples/domains/rock-collection.toml --k 2 --resume session.json\n  \
        evoi elicit examples/domains/tabular.toml --k 2 --operator candidate:1 --beta 5\n  \
        evoi elicit examples/domains/rock-collection.toml --k 2 --belief '[1, 1, 0, 0, 0]'"
    )]
    Elicit {
        /// A domain file, or `-` to read it from standard input (then only a simulated operator
        /// can answer).
        file: PathBuf,
        /// Options per query.
        #[arg(long, short)]
        k: usize,
        /// How to choose each query, as for `query` (default: query-projection on grid worlds,
        /// greedy otherwise).
        #[arg(long)]
        method: Option<Method>,
        /// `human` (answers from standard input) or `candidate:I` (a simulated operator with
        /// candidate I's reward, 0-based).
        #[arg(long, default_value = "human")]
        operator: String,
        /// Start from this belief instead of the file's prior: a JSON list of weights, one per
        /// candidate (for example `[1, 1, 0]`), or a file holding one.
        #[arg(long)]
        belief: Option<String>,
        /// Continue the session saved in this transcript: its rounds are kept and the next
        /// question is chosen for its last belief (pass the same --method, --k and --seed).
        /// The transcript is rewritten in place unless --transcript names another file.
        #[arg(long)]
        resume: Option<PathBuf>,
        /// Draw what the rewards mark before the first question: each named feature's cells
        /// (the features a person has preferences over), or each candidate's rewarded and
        /// penalised cells.
        #[arg(long)]
        show_rewards: bool,
        /// Save every question, answer and posterior as JSON.
        #[arg(long)]
        transcript: Option<PathBuf>,
        #[command(flatten)]
        session: SessionArgs,
    },
}

/// Prints an error as its message and causes, one line; a stack backtrace only when
/// `EVOI_BACKTRACE` is set (not whenever `RUST_BACKTRACE` is, as many machines have it).
fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("Error: {e:#}");
            if std::env::var_os("EVOI_BACKTRACE").is_some() {
                eprintln!("\n{}", e.backtrace());
            }
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> anyhow::Result<()> {
    let cli = Cli::parse();
    let stdout = io::stdout();
    let mut out = stdout.lock();
    match cli.command {
        Command::Simulate {
            file,
            k,
            methods,
            rounds,
            seeds,
            seed,
            operator,
            beta,
            about_equal,
            threads,
            out: dir,
            greedy,
        } => {
            let domain = load_domain(&file)?;
            let n = domain.model.num_candidates();
            let truths = match operator.as_str() {
                "all" => (0..n).collect(),
                other => vec![parse_candidate(other, "all")?],
            };
            let (operator, trajectory_operator) =
                operator_models(beta, about_equal.0, &domain, greedy.length)?;
            let methods_options = MethodOptions {
                greedy: greedy.options()?,
                operator,
                trajectory_operator,
                starts: greedy.starts,
                length: greedy.length,
                ..MethodOptions::default()
            };
            let options =
                SimulateOptions { k, methods: methods.clone(), rounds, seeds, seed, truths, methods_options };
            let jobs = (methods.len() * options.truths.len() * seeds) as u64;
            let bar = indicatif::ProgressBar::new(jobs);
            bar.set_style(indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} sessions, eta {eta}",
            )?);
            let threads =
                threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |t| t.get()));
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads.max(1)).build()?;
            check_study_dir(&dir)?;
            let rows = pool.install(|| simulate(&domain, &options, &|| bar.inc(1)))?;
            bar.finish_and_clear();
            let title = format!(
                "{}: regret against answers (k = {k})",
                domain.name.as_deref().unwrap_or("simulated users")
            );
            write_study(&dir, &to_csv(&rows), &to_svg(&rows, &methods, &title)?)?;
            // Regret is >= 0; a mean below zero by rounding (relative to the value scale) shows as 0.
            let scale = domain.model.candidate_optima()?.value_scale();
            let shown = |x: f64| if x.abs() <= 1e-12 * scale { 0.0 } else { x };
            writeln!(out, "{:<18} {:>12} {:>18}", "method", "regret at 0", format!("regret after {rounds}"))?;
            for (m, curve) in regret_curves(&rows, &methods) {
                let (first, last) = (curve[0], curve[curve.len() - 1]);
                writeln!(
                    out,
                    "{:<18} {:>12.4} {:>10.4} +- {:.4}",
                    m.name(),
                    shown(first.0),
                    shown(last.0),
                    shown(last.1)
                )?;
            }
            writeln!(
                out,
                "Wrote {} and {}",
                dir.join("simulate.csv").display(),
                dir.join("simulate.svg").display()
            )?;
        }
        Command::Serve { file, k, method, host, port, session, max_sessions, idle_minutes } => {
            let domain = load_domain(&file)?;
            let options = evoi_cli::serve::ServeOptions {
                session: session.options(&domain, k, method)?,
                rounds: session.rounds,
                min_evoi: session.min_evoi,
                max_sessions,
                idle: std::time::Duration::from_secs(idle_minutes.saturating_mul(60)),
            };
            let app = evoi_cli::serve::App::new(&domain, options, evoi_cli::serve::new_token()?)?;
            evoi_cli::serve::serve(&app, &host, port, &mut out)?;
        }
        Command::Completions { shell } => {
            use clap::CommandFactory as _;
            clap_complete::generate(shell, &mut Cli::command(), "evoi", &mut out);
        }
        Command::Solve { file, format, show_rewards } => {
            let domain = load_domain(&file)?;
            let model = &domain.model;
            let plan = model.optimal_for(model.prior())?.policy;
            let values = model.values(&plan)?;
            if let Format::Json = format {
                serde_json::to_writer_pretty(&mut out, &evoi_cli::solve_json(&domain, &plan, &values)?)?;
                writeln!(out)?;
                return Ok(());
            }
            if let Some(name) = &domain.name {
                writeln!(out, "{name}")?;
            }
            writeln!(
                out,
                "The policy optimal under the prior (value {:.4}) is worth, under each candidate:",
                model.prior_value()?
            )?;
            for ((name, v), p) in
                domain.candidate_names.iter().zip(&values).zip(model.prior().probabilities())
            {
                writeln!(out, "  {name:<24} prior {p:.3}  value {v:.4}")?;
            }
            match evoi_cli::draw_plan(&domain, &plan, "most likely path", &Style::detect()) {
                Some(drawing) => {
                    write!(out, "{drawing}")?;
                    if show_rewards {
                        write!(out, "What the rewards mark:\n{}", reward_panels(&domain, &Style::detect()))?;
                    }
                }
                None => {
                    let path = likely_path(model.mdp(), &plan);
                    writeln!(out, "Most likely path: states {}", state_path(model.mdp(), &path))?;
                }
            }
        }
        Command::Query { file, k, method, seed, format, greedy } => {
            let options = MethodOptions {
                greedy: greedy.options()?,
                starts: greedy.starts,
                length: greedy.length,
                ..MethodOptions::default()
            };
            let domain = load_domain(&file)?;
            let belief = domain.model.prior().clone();
            // As `elicit` does: at most one option per candidate with weight, and a note when
            // fewer options are asked than --k.
            let support = belief.support().count().max(1);
            let chosen = choose(&runner(&domain, options), &belief, k.min(support), method, seed)
                .with_context(|| file.display().to_string())?;
            let r = &chosen.result;
            let shown = r.num_options();
            let fewer = evoi_session::fewer_options_note(r.method.kind(), shown, k, support);
            match format {
                Format::Json => {
                    serde_json::to_writer_pretty(&mut out, &to_json(&domain, &belief, &chosen)?)?;
                    writeln!(out)?;
                    if let Some(note) = fewer {
                        eprintln!("evoi: {note}");
                    }
                }
                Format::Text => {
                    write!(out, "{}", render(&domain, &chosen, &Style::detect()))?;
                    if let Some(note) = fewer {
                        writeln!(out, "{note}")?;
                    }
                    let eus = r.eus.map_or_else(|| "-".to_string(), |e| format!("{e:.6}"));
                    writeln!(
                        out,
                        "EUS {eus}, EPU {:.6}, EVOI {:.6} (value without asking {:.6}), chosen in {:.4} s",
                        r.epu, r.evoi, r.value_without_asking, chosen.seconds
                    )?;
                    if let (Some(bound), Some(gap)) = (r.epu_upper_bound, r.relative_gap()) {
                        writeln!(
                            out,
                            "No {k}-option policy query has EPU above {bound:.6} (relative gap {gap:.2e})"
                        )?;
                    }
                }
            }
        }
        Command::Elicit { file, k, method, operator, belief, resume, show_rewards, transcript, session } => {
            if file.as_os_str() == "-" && operator == "human" {
                anyhow::bail!(
                    "elicit -: the domain comes from standard input, so a person cannot answer there; \
                     give the file's path, or a simulated --operator candidate:I"
                );
            }
            let domain = load_domain(&file)?;
            let options = session.options(&domain, k, method)?;
            let belief = belief.map(|b| parse_belief(&b, domain.model.num_candidates())).transpose()?;
            let seed = options.seed;
            let options = ElicitOptions {
                k,
                method: options.method,
                rounds: session.rounds,
                min_evoi: session.min_evoi,
                seed,
                methods: options.methods,
                transcript,
                belief,
                resume,
                style: Style::detect(),
                show_rewards,
            };
            let stdin = io::stdin();
            let mut op: Operator<Box<dyn BufRead>, Box<dyn Write>> = match operator.as_str() {
                "human" => Operator::Human { input: Box::new(stdin.lock()), output: Box::new(io::stdout()) },
                other => Operator::Simulated { candidate: parse_candidate(other, "human")?, seed },
            };
            elicit(&domain, &options, &mut op, &mut out).with_context(|| file.display().to_string())?;
        }
    }
    Ok(())
}
