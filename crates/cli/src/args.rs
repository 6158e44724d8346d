//! The command line's shared arguments and their parsing. Every setting is optional here: a
//! flag left out takes the library's default (`evoi_methods::Settings::default`, or
//! `evoi_session::SessionSettings::new` for sessions), or the transcript's value on `--resume`,
//! where a flag that contradicts the transcript is an error naming both values.

use std::io;
use std::path::Path;

use anyhow::{Context as _, bail};
use clap::ValueEnum;
use evoi_domain::Domain;
use evoi_domain_file::{load, load_reader};
use evoi_methods::{GreedyBackend, Method, Objective, Settings, StartStates};
use evoi_session::{SessionSettings, Transcript};

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum Format {
    Text,
    Json,
}

/// The operator model the robot assumes, and the trajectory and greedy settings: shared by
/// `query`, `elicit`, `serve` and `simulate`.
#[derive(clap::Args)]
pub(crate) struct MethodArgs {
    /// Boltzmann rationality of the operator (the robot's model and simulated answers): the
    /// inverse temperature on the plan's value (policy queries) or on minus the expected
    /// distance from her own path (trajectory queries); `none` is the noiseless operator.
    #[arg(long, value_parser = parse_beta)]
    pub(crate) beta: Option<Optional>,
    /// The operator may answer "about equal" (`=`) when her two best options are within this
    /// fraction of the largest difference options can have: of a candidate's range of plan
    /// values for plans, of the largest distance between two paths for paths. The robot
    /// models that answer, so the posterior stays right. `off` removes the answer.
    #[arg(long, value_parser = parse_about_equal)]
    pub(crate) about_equal: Option<Optional>,
    /// How each greedy step is found (greedy, best-known, and query-projection): auto
    /// (the exact enumeration while it is predicted to take at most --budget seconds or no
    /// longer than the ascent, 14 candidates on the paper's grid by default; the ascent
    /// above), enumeration (exact, at most 24 candidates), ascent (local ascent with certified
    /// bounds, any number of candidates) or milp (the paper's MILP started from the ascent's
    /// policy: it certifies or improves each step within --time-limit).
    #[arg(long, value_parser = parse_backend)]
    pub(crate) backend: Option<GreedyBackend>,
    /// Seconds the MILP may spend on one step (`--backend milp`, greedy-milp); it then keeps
    /// the best policy found, never worse than the ascent's.
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) time_limit: Option<f64>,
    /// `--backend auto`: the most seconds the exact enumeration may be predicted to take for
    /// auto to run it rather than the ascent, unless it is no slower (default 0.1; `query`
    /// says which ran and why, and so does the JSON's `backend`).
    #[arg(long, allow_negative_numbers = true, value_name = "SECONDS")]
    pub(crate) budget: Option<f64>,
    /// What greedy, greedy-qi, best-known, optimal and query-projection maximise when the
    /// operator errs (a finite --beta): noisy (the default: the paper's construction, then a
    /// local search on the EPU under the operator; `query` reports both EPUs) or noiseless
    /// (the paper's construction as it is).
    #[arg(long, value_parser = parse_objective)]
    pub(crate) objective: Option<Objective>,
    /// Trajectory methods: the start states scored: `auto` (every state up to 10,000 of them,
    /// else a sample of 1,000), `all`, `reachable:H` (within H steps of the start) or
    /// `sample:N[:SEED]`.
    #[arg(long, value_parser = parse_starts)]
    pub(crate) starts: Option<StartStates>,
    /// Trajectory methods: steps per trajectory. On a tabular model two trajectories are
    /// compared by the number of steps at which their states differ.
    #[arg(long)]
    pub(crate) length: Option<usize>,
    /// Trajectory methods: sampled queries per start state.
    #[arg(long)]
    pub(crate) samples: Option<usize>,
}

/// A value that may be `none` / `off`: `--beta none`, `--about-equal off`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Optional(pub(crate) Option<f64>);

fn parse_beta(text: &str) -> Result<Optional, String> {
    if text == "none" {
        return Ok(Optional(None));
    }
    text.parse::<f64>().map(|b| Optional(Some(b))).map_err(|_| "expected a rationality >= 0, or none".into())
}

pub(crate) fn parse_about_equal(text: &str) -> Result<Optional, String> {
    if text == "off" {
        return Ok(Optional(None));
    }
    text.parse::<f64>().map(|f| Optional(Some(f))).map_err(|_| {
        "expected a fraction in [0, 1] of the largest difference options can have, or off".into()
    })
}

fn parse_backend(text: &str) -> Result<GreedyBackend, String> {
    text.parse::<GreedyBackend>().map_err(|e| e.to_string())
}

fn parse_objective(text: &str) -> Result<Objective, String> {
    text.parse::<Objective>().map_err(|e| e.to_string())
}

fn parse_starts(text: &str) -> Result<StartStates, String> {
    text.parse::<StartStates>().map_err(|e| e.to_string())
}

/// A setting as the command line writes it.
fn shown(value: Option<f64>, none: &str) -> String {
    value.map_or_else(|| none.to_string(), |v| v.to_string())
}

/// Refuses `--flag given` when a transcript holds `saved`.
fn same<T: PartialEq>(
    flag: &str,
    given: Option<T>,
    saved: &T,
    show: impl Fn(&T) -> String,
) -> anyhow::Result<()> {
    match given {
        Some(g) if g != *saved => bail!(
            "--resume: {flag} {} contradicts the transcript, which was made with {flag} {}; leave {flag} out to \
             continue the session as it was made",
            show(&g),
            show(saved)
        ),
        _ => Ok(()),
    }
}

impl MethodArgs {
    /// `settings` with the flags given.
    pub(crate) fn apply(&self, mut settings: Settings) -> Settings {
        if let Some(Optional(b)) = self.beta {
            settings.beta = b;
        }
        if let Some(Optional(f)) = self.about_equal {
            settings.about_equal = f;
        }
        settings.backend = self.backend.unwrap_or(settings.backend);
        settings.time_limit = self.time_limit.or(settings.time_limit);
        settings.budget = self.budget.unwrap_or(settings.budget);
        settings.objective = self.objective.unwrap_or(settings.objective);
        settings.starts = self.starts.unwrap_or(settings.starts);
        settings.length = self.length.unwrap_or(settings.length);
        settings.samples = self.samples.unwrap_or(settings.samples);
        settings
    }

    /// Refuses a flag that contradicts the settings a transcript was made with.
    pub(crate) fn check_resume(&self, saved: &Settings) -> anyhow::Result<()> {
        same("--beta", self.beta.map(|b| b.0), &saved.beta, |b| shown(*b, "none"))?;
        same("--about-equal", self.about_equal.map(|f| f.0), &saved.about_equal, |f| shown(*f, "off"))?;
        same("--backend", self.backend, &saved.backend, GreedyBackend::to_string)?;
        same("--time-limit", self.time_limit.map(Some), &saved.time_limit, |t| shown(*t, "none"))?;
        same("--budget", self.budget, &saved.budget, f64::to_string)?;
        same("--objective", self.objective, &saved.objective, Objective::to_string)?;
        same("--starts", self.starts, &saved.starts, StartStates::to_string)?;
        same("--length", self.length, &saved.length, usize::to_string)?;
        same("--samples", self.samples, &saved.samples, usize::to_string)
    }
}

/// What shapes a session's questions and when it stops, shared by `elicit` and `serve`.
#[derive(clap::Args)]
pub(crate) struct SessionArgs {
    /// Options per question.
    #[arg(long, short)]
    pub(crate) k: Option<usize>,
    /// How to choose each question, as for `query`.
    #[arg(long)]
    pub(crate) method: Option<Method>,
    /// At most this many rounds.
    #[arg(long)]
    pub(crate) rounds: Option<usize>,
    /// Stop when the next query's EVOI falls below this.
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) min_evoi: Option<f64>,
    /// Seed of the methods' draws (and of a simulated operator's).
    #[arg(long)]
    pub(crate) seed: Option<u64>,
    #[command(flatten)]
    pub(crate) method_args: MethodArgs,
}

impl SessionArgs {
    /// The session's settings: the library's defaults for a session a person answers, with the
    /// flags given ("about equal" within 2% unless `--about-equal` says otherwise).
    pub(crate) fn settings(&self, domain: &Domain) -> SessionSettings {
        let base = SessionSettings::new(domain);
        SessionSettings {
            method: self.method.unwrap_or(base.method),
            k: self.k.unwrap_or(base.k),
            seed: self.seed.unwrap_or(base.seed),
            rounds: self.rounds.unwrap_or(base.rounds),
            min_evoi: self.min_evoi.or(base.min_evoi),
            options: self.method_args.apply(base.options),
            ranked_answers: base.ranked_answers,
        }
    }

    /// The transcript's settings, after checking that no flag contradicts them; `--rounds`
    /// and `--min-evoi` may change (a resumed session may go on for longer).
    pub(crate) fn resumed(&self, transcript: &Transcript) -> anyhow::Result<SessionSettings> {
        let saved = &transcript.settings;
        same("--method", self.method, &saved.method, Method::name)?;
        same("--k", self.k, &saved.k, usize::to_string)?;
        same("--seed", self.seed, &saved.seed, u64::to_string)?;
        self.method_args.check_resume(&saved.options)?;
        Ok(SessionSettings {
            rounds: self.rounds.unwrap_or(saved.rounds),
            min_evoi: self.min_evoi.or(saved.min_evoi),
            ..saved.clone()
        })
    }
}

/// `--operator candidate:I`, where the other accepted word is `other`.
pub(crate) fn parse_candidate(text: &str, other: &str) -> anyhow::Result<usize> {
    text.strip_prefix("candidate:")
        .and_then(|i| i.parse::<usize>().ok())
        .with_context(|| format!("--operator {text:?}: expected `{other}` or `candidate:I`"))
}

/// `--belief`: a JSON list of weights (normalised unless they sum to one, as Python's beliefs
/// are), or a file holding one.
pub(crate) fn parse_belief(text: &str, n: usize) -> anyhow::Result<evoi_query::Belief> {
    let trimmed = text.trim_start();
    let json = if trimmed.starts_with('[') {
        text.to_string()
    } else {
        read_bounded(Path::new(text), "--belief")
            .with_context(|| format!("--belief {text}: not a JSON list, and not a readable file"))?
    };
    let weights: Vec<f64> = serde_json::from_str(&json)
        .with_context(|| format!("--belief: expected a JSON list of {n} weights, for example [1, 1, 0]"))?;
    if weights.len() != n {
        bail!("--belief: {} weights given for {n} candidates", weights.len());
    }
    evoi_query::Belief::given(weights).context("--belief")
}

/// Largest belief file read, in bytes (domain files have their own limit,
/// [`evoi_domain_file::MAX_FILE_BYTES`]).
pub(crate) const MAX_BELIEF_BYTES: u64 = 1 << 30;

/// A belief file's text, at most [`MAX_BELIEF_BYTES`] of it.
fn read_bounded(path: &Path, what: &str) -> anyhow::Result<String> {
    evoi_io::read_text(path, MAX_BELIEF_BYTES).with_context(|| what.to_string())
}

/// Loads a domain file, or standard input for `-`.
pub(crate) fn load_domain(file: &Path) -> anyhow::Result<Domain> {
    let domain = if file.as_os_str() == "-" { load_reader(io::stdin(), "<stdin>")? } else { load(file)? };
    if let Some(note) = domain.samples_note() {
        eprintln!("evoi: {note}");
    }
    Ok(domain)
}
