//! The library behind the `evoi` command: choosing a query for a loaded domain under a belief
//! (through the method registry), rendering it for a person, its JSON form, and the elicitation
//! loop (a sequence of queries, each chosen for the current posterior) with a human or a
//! simulated operator.

mod elicit;
mod json;
mod progress;
mod render;
mod simulate;
mod transcript;

use std::time::Instant;

use anyhow::bail;
use evoi_domain_file::LoadedDomain;
use evoi_methods::{Method, MethodOptions, MethodResult, Runner};
use evoi_policy_query::MAX_OPTIMAL_CANDIDATES;
use evoi_query::{Belief, QuerySize};

pub use elicit::{
    Action, Answer, ElicitOptions, MAX_ANSWER_BYTES, Operator, elicit, parse_answer, read_answer, regret,
};
pub use json::{OptionJson, QueryJson, SolveCandidateJson, SolveJson, StepJson, solve_json, to_json};
pub use render::{
    LEGEND, PATH_SHOWN, REWARD_PANELS, Style, colourise, format_belief, legend, likely_path, render,
    reward_panels, state_number, state_path,
};
pub use render::{draw as draw_panels, draw_plan};
pub use simulate::{
    SIMULATE_HEADER, SimulateOptions, SimulatedRound, check_study_dir, regret_curves, simulate, to_csv,
    to_svg, write_study,
};
pub use transcript::{
    AboutEqual, AnswerJson, RoundRecord, SavedRound, SavedTranscript, TRANSCRIPT_SCHEMA, Transcript,
    TranscriptFile,
};

/// A chosen query, and how long choosing and scoring it took.
#[derive(Debug, Clone)]
pub struct Chosen {
    /// What the method returned.
    pub result: MethodResult,
    /// Wall-clock seconds of the method's run.
    pub seconds: f64,
}

/// The distance between states that trajectory queries use on a loaded domain: its grid's
/// Manhattan distance, or on a tabular model 0 for the same state and 1 for any other (so a
/// trajectory's distance from another counts the steps at which they differ).
pub fn distance(domain: &LoadedDomain) -> &(dyn evoi_mdp::StateDistance + Sync) {
    match &domain.geometry {
        Some(g) => g,
        None => &evoi_mdp::DiscreteDistance,
    }
}

/// The method runner of a loaded domain, with its [`distance`].
pub fn runner(domain: &LoadedDomain, options: MethodOptions) -> Runner<'_> {
    Runner::new(&domain.model, Some(distance(domain)), options)
}

/// Chooses a query of at most `k` options under `belief` with `method`, showing progress on a
/// terminal while it runs.
pub fn choose(
    runner: &Runner<'_>,
    belief: &Belief,
    k: usize,
    method: Method,
    seed: u64,
) -> anyhow::Result<Chosen> {
    let n = runner.model().num_candidates();
    if method == Method::Optimal && n > MAX_OPTIMAL_CANDIDATES {
        bail!(
            "--method optimal is exact up to {MAX_OPTIMAL_CANDIDATES} candidates and this belief has {n}: \
             use --method best-known (greedy, then query iteration, with an upper bound on the optimum and the gap) \
             or --method greedy"
        );
    }
    let size = QuerySize::new(k, n)?;
    let label = format!("choosing a {method} query over {} candidates", belief.len());
    progress::while_running(&label, || {
        let start = Instant::now();
        let result = runner.run(method, belief, size, seed)?;
        Ok(Chosen { result, seconds: start.elapsed().as_secs_f64() })
    })
}
