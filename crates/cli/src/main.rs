//! `evoi`: solve a domain file, choose a query for it, or elicit the operator's reward with a
//! person (or a simulated operator) answering a sequence of queries.

use std::io::{self, BufRead, Write};
use std::path::PathBuf;

use anyhow::Context as _;
use clap::{Parser, Subcommand, ValueEnum};
use evoi_cli::{
    ElicitOptions, Operator, Style, choose, elicit, likely_path, render, reward_panels, runner, state_path,
    to_json,
};
use evoi_domain_file::{LoadedDomain, load, load_str};
use evoi_methods::{Method, MethodOptions, StartStates};
use evoi_policy_query::{GreedyBackend, GreedyOptions};
use evoi_query::OperatorModel;
use rand::SeedableRng;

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

#[derive(Clone, Copy, ValueEnum)]
enum Format {
    Text,
    Json,
}

/// How greedy steps are found.
#[derive(Clone, Copy, ValueEnum)]
enum Backend {
    /// Enumeration while it is cheap (about 16 candidates on the paper's grid), ascent above.
    Auto,
    /// Exact subset enumeration (at most 24 candidates).
    Enumeration,
    /// Local ascent with certified bounds (any number of candidates).
    Ascent,
    /// The paper's MILP, started from the ascent's policy: certifies or improves each step
    /// within --time-limit.
    Milp,
}

/// Options of greedy steps shared by `query` and `elicit`.
#[derive(clap::Args)]
struct GreedyArgs {
    /// How each greedy step is found (greedy, best-known, and query-projection).
    #[arg(long, value_enum, default_value = "auto")]
    backend: Backend,
    /// Seconds the MILP may spend on one step (`--backend milp`); it then keeps the best policy
    /// found, never worse than the ascent's.
    #[arg(long, allow_negative_numbers = true)]
    time_limit: Option<f64>,
    /// Trajectory methods: the start states scored: `auto` (every state up to 10,000 of them,
    /// else a sample of 1,000), `all`, `reachable:H` (within H steps of the start) or
    /// `sample:N[:SEED]`.
    #[arg(long, default_value = "auto", value_parser = parse_starts)]
    starts: StartStates,
    /// Trajectory methods: steps per trajectory (the paper's l = 4). On a tabular model two
    /// trajectories are compared by the number of steps at which their states differ.
    #[arg(long, default_value_t = std::num::NonZeroUsize::new(4).unwrap_or(std::num::NonZeroUsize::MIN))]
    length: std::num::NonZeroUsize,
}

/// `--about-equal`: a fraction of the value scale, or off.
#[derive(Clone, Copy, Debug)]
struct AboutEqualArg(Option<f64>);

fn parse_about_equal(text: &str) -> Result<AboutEqualArg, String> {
    if text == "off" {
        return Ok(AboutEqualArg(None));
    }
    match text.parse::<f64>() {
        Ok(f) if f.is_finite() && (0.0..=1.0).contains(&f) => Ok(AboutEqualArg(Some(f))),
        _ => Err("expected a fraction in [0, 1] of the value scale, or off".into()),
    }
}

/// `--belief`: a JSON list of weights, or a file holding one.
fn parse_belief(text: &str, n: usize) -> anyhow::Result<evoi_query::Belief> {
    let trimmed = text.trim_start();
    let json = if trimmed.starts_with('[') {
        text.to_string()
    } else {
        std::fs::read_to_string(text)
            .with_context(|| format!("--belief {text}: not a JSON list, and not a readable file"))?
    };
    let weights: Vec<f64> = serde_json::from_str(&json)
        .with_context(|| format!("--belief: expected a JSON list of {n} weights, for example [1, 1, 0]"))?;
    if weights.len() != n {
        anyhow::bail!("--belief: {} weights given for {n} candidates", weights.len());
    }
    evoi_query::Belief::from_weights(weights).context("--belief")
}

fn parse_starts(text: &str) -> Result<StartStates, String> {
    let number = |v: &str| v.parse::<u64>().map_err(|_| format!("{v:?} is not a whole number"));
    let parts: Vec<&str> = text.split(':').collect();
    match parts.as_slice() {
        ["auto"] => Ok(StartStates::Auto),
        ["all"] => Ok(StartStates::All),
        ["reachable", h] => Ok(StartStates::Reachable { steps: number(h)? as usize }),
        ["sample", n] | ["sample", n, _] => {
            let count = std::num::NonZeroUsize::new(number(n)? as usize).ok_or("sample:N needs N >= 1")?;
            let seed = if let ["sample", _, seed] = parts.as_slice() { number(seed)? } else { 0 };
            Ok(StartStates::Sample { count, seed })
        }
        _ => Err("expected auto, all, reachable:H or sample:N[:SEED]".into()),
    }
}

impl GreedyArgs {
    fn options(&self) -> anyhow::Result<GreedyOptions> {
        let mut options = GreedyOptions {
            backend: match self.backend {
                Backend::Auto => GreedyBackend::Auto,
                Backend::Enumeration => GreedyBackend::Enumeration,
                Backend::Ascent => GreedyBackend::Ascent,
                Backend::Milp => GreedyBackend::Milp,
            },
            warm_start: true,
            ..GreedyOptions::default()
        };
        if let Some(seconds) = self.time_limit {
            if !(seconds.is_finite() && seconds > 0.0 && seconds <= 1e9) {
                anyhow::bail!("--time-limit {seconds}: expected a number of seconds in (0, 1e9]");
            }
            options.solver = options.solver.with_time_limit(std::time::Duration::from_secs_f64(seconds))?;
        }
        Ok(options)
    }
}

#[derive(Subcommand)]
enum Command {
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
        /// At most this many rounds.
        #[arg(long, default_value_t = 5)]
        rounds: usize,
        /// Stop when the next query's EVOI falls below this.
        #[arg(long, default_value_t = 1e-9, allow_negative_numbers = true)]
        min_evoi: f64,
        /// `human` (answers from standard input) or `candidate:I` (a simulated operator with
        /// candidate I's reward, 0-based).
        #[arg(long, default_value = "human")]
        operator: String,
        /// Boltzmann rationality of the operator (the robot's model and simulated answers): the
        /// inverse temperature on the plan's value (policy queries) or on minus the expected
        /// distance from her own path (trajectory queries); none is the noiseless operator.
        #[arg(long, allow_negative_numbers = true)]
        beta: Option<f64>,
        /// The operator may answer "about equal" (`=`) when her two best options are within
        /// this fraction of the candidates' value scale; the robot models that answer, so the
        /// posterior stays right. `off` removes the answer.
        #[arg(long, default_value = "0.02", value_parser = parse_about_equal)]
        about_equal: AboutEqualArg,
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
        /// Seed of the methods' and the simulated operator's draws.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Save every question, answer and posterior as JSON.
        #[arg(long)]
        transcript: Option<PathBuf>,
        #[command(flatten)]
        greedy: GreedyArgs,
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

/// Loads a domain file, or standard input for `-`.
fn load_domain(file: &std::path::Path) -> anyhow::Result<LoadedDomain> {
    if file.as_os_str() == "-" {
        let mut text = String::new();
        io::Read::read_to_string(&mut io::stdin(), &mut text)
            .context("reading the domain from standard input")?;
        return Ok(load_str(&text, "<stdin>")?);
    }
    Ok(load(file)?)
}

fn run() -> anyhow::Result<()> {
    let cli = Cli::parse();
    let stdout = io::stdout();
    let mut out = stdout.lock();
    match cli.command {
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
            match domain.geometry {
                Some(g) => {
                    let path = likely_path(model.mdp(), &plan).iter().skip(1).map(|&s| g.cell(s)).collect();
                    let start = model.mdp().start_distribution().next().map(|x| x.0);
                    let panels = [("most likely path".to_string(), path, '*')];
                    write!(out, "{}", evoi_cli::draw_panels(&domain, g, start, &panels, &Style::detect()))?;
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
            let fewer = (shown < k).then(|| {
                if support < k {
                    format!(
                        "Only {support} candidates have weight, so {shown} options are asked rather than {k}."
                    )
                } else {
                    format!("Only {shown} distinct options are worth asking about ({k} asked for).")
                }
            });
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
        Command::Elicit {
            file,
            k,
            method,
            rounds,
            min_evoi,
            operator,
            beta,
            about_equal,
            belief,
            resume,
            show_rewards,
            seed,
            transcript,
            greedy,
        } => {
            if file.as_os_str() == "-" && operator == "human" {
                anyhow::bail!(
                    "elicit -: the domain comes from standard input, so a person cannot answer there; \
                     give the file's path, or a simulated --operator candidate:I"
                );
            }
            let domain = load_domain(&file)?;
            let method = method.unwrap_or(if domain.geometry.is_some() {
                Method::QueryProjection
            } else {
                Method::Greedy
            });
            let mut model = match beta {
                None => OperatorModel::noiseless(),
                Some(beta) => OperatorModel::boltzmann(beta).context("--beta")?,
            };
            if let AboutEqualArg(Some(fraction)) = about_equal {
                let scale = domain.model.candidate_optima()?.value_scale();
                model = model.with_no_preference(fraction * scale).context("--about-equal")?;
            }
            let belief = belief.map(|b| parse_belief(&b, domain.model.num_candidates())).transpose()?;
            let methods = MethodOptions {
                greedy: greedy.options()?,
                operator: model,
                starts: greedy.starts,
                length: greedy.length,
                ..MethodOptions::default()
            };
            let options = ElicitOptions {
                k,
                method,
                rounds,
                min_evoi,
                seed,
                methods,
                transcript,
                belief,
                resume,
                style: Style::detect(),
                show_rewards,
            };
            let stdin = io::stdin();
            let mut op: Operator<Box<dyn BufRead>, Box<dyn Write>> = match operator.as_str() {
                "human" => Operator::Human { input: Box::new(stdin.lock()), output: Box::new(io::stdout()) },
                other => {
                    let index =
                        other.strip_prefix("candidate:").and_then(|i| i.parse::<usize>().ok()).with_context(
                            || format!("--operator {other:?}: expected `human` or `candidate:I`"),
                        )?;
                    Operator::Simulated {
                        candidate: index,
                        rng: Box::new(rand_chacha::ChaCha8Rng::seed_from_u64(seed)),
                    }
                }
            };
            elicit(&domain, &options, &mut op, &mut out).with_context(|| file.display().to_string())?;
        }
    }
    Ok(())
}
