//! The command line's shared arguments and their parsing: output formats, greedy backends and
//! trajectory options, `--about-equal`, `--belief`, `--starts`, and loading a domain from a
//! path or standard input.

use std::io;

use anyhow::Context as _;
use clap::ValueEnum;
use evoi_domain_file::{LoadedDomain, load, load_str};
use evoi_methods::StartStates;
use evoi_policy_query::{GreedyBackend, GreedyOptions};

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum Format {
    Text,
    Json,
}

/// How greedy steps are found.
#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum Backend {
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
pub(crate) struct GreedyArgs {
    /// How each greedy step is found (greedy, best-known, and query-projection).
    #[arg(long, value_enum, default_value = "auto")]
    pub(crate) backend: Backend,
    /// Seconds the MILP may spend on one step (`--backend milp`); it then keeps the best policy
    /// found, never worse than the ascent's.
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) time_limit: Option<f64>,
    /// Trajectory methods: the start states scored: `auto` (every state up to 10,000 of them,
    /// else a sample of 1,000), `all`, `reachable:H` (within H steps of the start) or
    /// `sample:N[:SEED]`.
    #[arg(long, default_value = "auto", value_parser = parse_starts)]
    pub(crate) starts: StartStates,
    /// Trajectory methods: steps per trajectory (the paper's l = 4). On a tabular model two
    /// trajectories are compared by the number of steps at which their states differ.
    #[arg(long, default_value_t = std::num::NonZeroUsize::new(4).unwrap_or(std::num::NonZeroUsize::MIN))]
    pub(crate) length: std::num::NonZeroUsize,
}

/// What shapes a session's questions, shared by `elicit` and `serve`.
#[derive(clap::Args)]
pub(crate) struct SessionArgs {
    /// At most this many rounds.
    #[arg(long, default_value_t = 5)]
    pub(crate) rounds: usize,
    /// Stop when the next query's EVOI falls below this.
    #[arg(long, default_value_t = 1e-9, allow_negative_numbers = true)]
    pub(crate) min_evoi: f64,
    /// Boltzmann rationality of the operator (the robot's model and simulated answers): the
    /// inverse temperature on the plan's value (policy queries) or on minus the expected
    /// distance from her own path (trajectory queries); none is the noiseless operator.
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) beta: Option<f64>,
    /// The operator may answer "about equal" (`=`) when her two best options are within this
    /// fraction of the largest difference options can have: of a candidate's range of plan
    /// values for plans, of the largest distance between two paths for paths. The robot
    /// models that answer, so the posterior stays right. `off` removes the answer.
    #[arg(long, default_value = "0.02", value_parser = parse_about_equal)]
    pub(crate) about_equal: AboutEqualArg,
    /// Seed of the methods' draws (and of a simulated operator's).
    #[arg(long, default_value_t = 0)]
    pub(crate) seed: u64,
    #[command(flatten)]
    pub(crate) greedy: GreedyArgs,
}

impl SessionArgs {
    /// The session's options: `method` (by default query-projection on grid worlds, greedy
    /// otherwise), k, the seed, and the methods' options with the operator models.
    pub(crate) fn options(
        &self,
        domain: &LoadedDomain,
        k: usize,
        method: Option<evoi_methods::Method>,
    ) -> anyhow::Result<evoi_session::SessionOptions> {
        use evoi_methods::Method;
        let method = method.unwrap_or(if domain.geometry.is_some() {
            Method::QueryProjection
        } else {
            Method::Greedy
        });
        let (operator, trajectory_operator) =
            evoi_cli::operator_models(self.beta, self.about_equal.0, domain, self.greedy.length)?;
        let methods = evoi_methods::MethodOptions {
            greedy: self.greedy.options()?,
            operator,
            trajectory_operator,
            starts: self.greedy.starts,
            length: self.greedy.length,
            ..evoi_methods::MethodOptions::default()
        };
        Ok(evoi_session::SessionOptions { k, method, seed: self.seed, methods })
    }
}

/// `--about-equal`: a fraction of the value scale, or off.
#[derive(Clone, Copy, Debug)]
pub(crate) struct AboutEqualArg(pub(crate) Option<f64>);

pub(crate) fn parse_about_equal(text: &str) -> Result<AboutEqualArg, String> {
    if text == "off" {
        return Ok(AboutEqualArg(None));
    }
    match text.parse::<f64>() {
        Ok(f) if f.is_finite() && (0.0..=1.0).contains(&f) => Ok(AboutEqualArg(Some(f))),
        _ => Err("expected a fraction in [0, 1] of the value scale, or off".into()),
    }
}

/// `--operator candidate:I`, where the other accepted word is `other`.
pub(crate) fn parse_candidate(text: &str, other: &str) -> anyhow::Result<usize> {
    text.strip_prefix("candidate:")
        .and_then(|i| i.parse::<usize>().ok())
        .with_context(|| format!("--operator {text:?}: expected `{other}` or `candidate:I`"))
}

/// `--belief`: a JSON list of weights, or a file holding one.
pub(crate) fn parse_belief(text: &str, n: usize) -> anyhow::Result<evoi_query::Belief> {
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

pub(crate) fn parse_starts(text: &str) -> Result<StartStates, String> {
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
    pub(crate) fn options(&self) -> anyhow::Result<GreedyOptions> {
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

/// Loads a domain file, or standard input for `-`.
pub(crate) fn load_domain(file: &std::path::Path) -> anyhow::Result<LoadedDomain> {
    if file.as_os_str() == "-" {
        let mut text = String::new();
        io::Read::read_to_string(&mut io::stdin(), &mut text)
            .context("reading the domain from standard input")?;
        return Ok(load_str(&text, "<stdin>")?);
    }
    Ok(load(file)?)
}
