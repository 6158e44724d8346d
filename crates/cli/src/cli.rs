//! The command line: its commands and their options, with the library's defaults added to
//! each command's help.

use std::path::PathBuf;

use clap::{CommandFactory as _, FromArgMatches as _, Parser, Subcommand};
use evoi_methods::{Method, Settings};
use evoi_session::SessionSettings;

use crate::args::{Format, MethodArgs, SessionArgs};

#[derive(Parser)]
#[command(
    name = "evoi",
    version,
    about = "Exact value-of-information queries for planning under reward uncertainty"
)]
pub(crate) struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub(crate) enum Command {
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
        #[arg(long, value_delimiter = ',', default_values_t = evoi_study::DEFAULT_METHODS)]
        methods: Vec<Method>,
        /// Rounds per session.
        #[arg(long)]
        rounds: Option<usize>,
        /// Sessions per method and true candidate, with seeds --seed, --seed + 1, ...
        #[arg(long, default_value_t = evoi_study::DEFAULT_SEEDS)]
        seeds: usize,
        /// The first seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// `all` (every candidate in turn is the truth) or `candidate:I`.
        #[arg(long, default_value = "all")]
        operator: String,
        /// Worker threads (default: all cores); the results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Where the study's files go: simulate.csv (the rows), simulate-summary.csv (mean
        /// regret per method and round with its interval), simulate-paired.csv (every two
        /// methods' paired difference, its interval and signed-rank test) and simulate.svg.
        #[arg(long, default_value = "evoi-simulate")]
        out: PathBuf,
        /// The 95% intervals: `t` (Student's t over the independent units) or `bootstrap`
        /// (percentile, 2000 resamples of the units, drawn from --seed). The units are the truth
        /// candidates when no seed changes a method's sessions, else the sessions.
        #[arg(long, default_value = "t")]
        interval: evoi_study::IntervalKind,
        /// Run shard I of N only (`2/3`): the sessions whose index in the study's order (method,
        /// truth, seed) is I - 1 modulo N; writes their rows, every bit kept, to
        /// `--out/shard-I-of-N.csv` for `--merge`, and no summary.
        #[arg(long, conflicts_with = "merge")]
        shard: Option<evoi_study::Shard>,
        /// Merge the shards in these folders (or files) instead of running: with the same file
        /// and options as the shards, writes into --out the files one unsharded run writes,
        /// byte for byte. Refuses shards of another model or options, and a shard or session
        /// missing or given twice.
        #[arg(long, num_args = 1.., value_name = "DIR")]
        merge: Vec<PathBuf>,
        /// The simulated operators rank every option of questions of 3 to 5 options (drawn by
        /// the Plackett-Luce rule over the operator model, docs/CLI-JSON.md) rather than pick
        /// one; the robot reads the ranking so.
        #[arg(long)]
        rank: bool,
        #[command(flatten)]
        method_args: MethodArgs,
    },
    /// Elicitation in a browser: serves a page that draws each question and takes the answer as
    /// a click, over the same sessions as `elicit`.
    #[command(after_help = "Examples:\n  evoi serve examples/domains/custom-world.toml\n  \
        evoi serve examples/domains/rock-collection.toml --k 3 --port 8000\n  \
        evoi serve examples/domains/tabular.toml --k 2 --method greedy --beta 5")]
    Serve {
        /// A domain file.
        file: PathBuf,
        /// Every new session continues the session this transcript saved (written by `elicit`,
        /// the page or Python), with its settings.
        #[arg(long)]
        resume: Option<PathBuf>,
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
        #[arg(long, default_value_t = Method::Greedy)]
        method: Method,
        /// Seed of the method's random draws.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Output format (JSON schema `evoi-query/2`, docs/CLI-JSON.md).
        #[arg(long, value_enum, default_value = "text")]
        format: Format,
        #[command(flatten)]
        method_args: MethodArgs,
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
        /// `human` (answers from standard input) or `candidate:I` (a simulated operator with
        /// candidate I's reward, 0-based). Default: human, or the transcript's on --resume.
        #[arg(long)]
        operator: Option<String>,
        /// Start from this belief instead of the file's prior: a JSON list of weights, one per
        /// candidate (for example `[1, 1, 0]`), or a file holding one.
        #[arg(long)]
        belief: Option<String>,
        /// Continue the session saved in this transcript: its settings and rounds are kept and
        /// the next question is chosen for its last belief (a flag that contradicts the
        /// transcript is an error; --rounds and --min-evoi may change). The transcript is
        /// rewritten in place unless --transcript names another file.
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
        /// Replace a transcript that holds another session's answered rounds (without it, such
        /// a file is refused: continue it with --resume instead).
        #[arg(long)]
        overwrite: bool,
        /// A simulated --operator candidate:I ranks every option of questions of 3 to 5
        /// options rather than pick one, as `simulate --rank` (a person may rank either way).
        #[arg(long)]
        rank: bool,
        #[command(flatten)]
        session: SessionArgs,
    },
}

/// The library's defaults of the options a command leaves out, for its help text: `session`
/// for commands a person answers (`elicit`, `serve`).
fn defaults_help(session: bool) -> String {
    let (base, about_equal) = if session {
        let s = SessionSettings::with_method(Method::Greedy);
        let line = format!(
            "--k {}, --method query-projection on grid worlds and greedy otherwise, --rounds {}, --min-evoi {}, --seed {}, ",
            s.k,
            s.rounds,
            s.min_evoi.map_or_else(|| "none".into(), |m| m.to_string()),
            s.seed
        );
        (line, s.options.about_equal)
    } else {
        (String::new(), Settings::default().about_equal)
    };
    let d = Settings::default();
    format!(
        "Defaults (the library's): {base}--beta {}, --about-equal {}, --backend {}, --budget {}, --objective {}, --starts {}, --length {}, --samples {}, --time-limit none.",
        d.beta.map_or_else(|| "none (the noiseless operator)".into(), |b| b.to_string()),
        about_equal.map_or_else(|| "off".into(), |f| f.to_string()),
        d.backend,
        d.budget,
        d.objective,
        d.starts,
        d.length,
        d.samples,
    )
}

/// The command line, with each command's defaults added to its help.
pub(crate) fn parse() -> Cli {
    let mut command = Cli::command();
    for (name, session) in [("query", false), ("simulate", false), ("elicit", true), ("serve", true)] {
        command = command.mut_subcommand(name, |c| {
            let examples = c.get_after_help().map(|h| h.to_string()).unwrap_or_default();
            c.after_help(format!("{}\n\n{examples}", defaults_help(session)))
        });
    }
    let matches = command.get_matches();
    Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit())
}
