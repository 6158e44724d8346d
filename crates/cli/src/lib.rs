//! The library behind the `evoi` command: choosing a query for a domain under a belief
//! (through the method registry), rendering it for a person, and the elicitation loop at a
//! terminal over an [`evoi_session::Session`] with a human or a simulated operator. Studies
//! (`evoi-study`) and the browser server (`evoi-serve`) are crates of their own. The rules (k,
//! distinct options, the operator model, when a session stops, transcripts) are the library's;
//! this crate shows what they return.

mod elicit;
mod json;
mod progress;
mod render;
mod study;

use std::time::Instant;

use evoi_domain::Domain;
use evoi_methods::{Method, MethodOptions, MethodResult, Runner};
use evoi_query::Belief;

pub use elicit::{Action, Answer, MAX_ANSWER_BYTES, Operator, elicit, parse_answer, read_answer};
pub use json::{SolveCandidateJson, SolveJson, solve_json};
pub use render::{
    BELIEF_LISTED, LEGEND, PATH_SHOWN, REWARD_PANELS, Style, colourise, format_belief, legend,
    legend_entries, likely_path, render, reward_panels, state_number, state_path,
};
pub use render::{draw as draw_panels, draw_plan};
pub use study::study_summary;

/// A chosen query, and how long choosing and scoring it took.
#[derive(Debug, Clone)]
pub struct Chosen {
    /// What the method returned.
    pub result: MethodResult,
    /// Wall-clock seconds of the method's run.
    pub seconds: f64,
}

/// The method runner of a domain, with its [`Domain::distance`].
pub fn runner(domain: &Domain, options: MethodOptions) -> Runner<'_> {
    Runner::new(domain.model(), Some(domain.distance()), options)
}

/// Chooses a query asking for `k` options under `belief` with `method`, showing progress on a
/// terminal while it runs.
pub fn choose(
    runner: &Runner<'_>,
    belief: &Belief,
    k: usize,
    method: Method,
    seed: u64,
) -> anyhow::Result<Chosen> {
    let label = format!("choosing a {method} query over {} candidates", belief.len());
    progress::while_running(&label, || {
        let start = Instant::now();
        let result = runner.run(method, belief, k, seed)?;
        Ok(Chosen { result, seconds: start.elapsed().as_secs_f64() })
    })
}

/// A setting's error with the flag that sets it: `time_limit = -1: ...` becomes
/// `--time-limit -1: ...`.
pub fn flag_error(e: impl Into<evoi_session::SessionError>) -> anyhow::Error {
    use evoi_methods::MethodError;
    use evoi_session::SessionError;
    let flag = |name: &str| format!("--{}", name.replace('_', "-"));
    match e.into() {
        SessionError::Setting { name, value, expected }
        | SessionError::Method(MethodError::Setting { name, value, expected }) => {
            anyhow::anyhow!("{} {value}: expected {expected}", flag(name))
        }
        other => other.into(),
    }
}
