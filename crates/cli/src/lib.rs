//! The library behind the `evoi` command: choosing a query for a loaded domain under a belief
//! (through the method registry), rendering it for a person, its JSON form, and the elicitation
//! loop (a sequence of queries, each chosen for the current posterior) with a human or a
//! simulated operator.

mod elicit;
mod json;
mod progress;
mod render;
pub mod serve;
mod simulate;
mod transcript;

use std::time::Instant;

use anyhow::{Context as _, bail};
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
    TranscriptFile, TranscriptHead, answer_json, settings_text,
};

/// A chosen query, and how long choosing and scoring it took.
#[derive(Debug, Clone)]
pub struct Chosen {
    /// What the method returned.
    pub result: MethodResult,
    /// Wall-clock seconds of the method's run.
    pub seconds: f64,
}

/// The operator models of `--beta` (none: noiseless) and `--about-equal F` (none: off), for policy queries and for
/// trajectory queries of `length` steps. "About equal" is in each kind's own units: within F of
/// the largest range of a candidate's values (max over r of V*_r - min_r, unchanged when a
/// reward is shifted) for plans, and within F of the largest distance two trajectories can have
/// (length times the largest distance between two states: the grid's width + height - 2, or 1 on
/// a tabular model) for paths.
pub fn operator_models(
    beta: Option<f64>,
    about_equal: Option<f64>,
    domain: &LoadedDomain,
    length: std::num::NonZeroUsize,
) -> anyhow::Result<(evoi_query::OperatorModel, Option<evoi_query::OperatorModel>)> {
    let base = match beta {
        None => evoi_query::OperatorModel::noiseless(),
        Some(beta) => evoi_query::OperatorModel::boltzmann(beta).context("--beta")?,
    };
    let Some(fraction) = about_equal else { return Ok((base, None)) };
    let optima = domain.model.candidate_optima()?;
    let range =
        optima.max_values().iter().zip(optima.min_values()).fold(0.0_f64, |m, (hi, lo)| m.max(hi - lo));
    let step = domain.geometry.map_or(1.0, |g| (g.width + g.height).saturating_sub(2).max(1) as f64);
    let policies = base.with_no_preference(fraction * range).context("--about-equal")?;
    let paths = base.with_no_preference(fraction * step * length.get() as f64).context("--about-equal")?;
    Ok((policies, Some(paths)))
}

/// The method runner of a loaded domain, with its [`LoadedDomain::distance`].
pub fn runner(domain: &LoadedDomain, options: MethodOptions) -> Runner<'_> {
    Runner::new(&domain.model, Some(domain.distance()), options)
}

/// Refuses a method that cannot serve `n` candidates (`optimal` past
/// [`MAX_OPTIMAL_CANDIDATES`]), naming the methods that can.
pub fn check_method(method: Method, n: usize) -> anyhow::Result<()> {
    if method == Method::Optimal && n > MAX_OPTIMAL_CANDIDATES {
        bail!(
            "--method optimal is exact up to {MAX_OPTIMAL_CANDIDATES} candidates and this domain has {n}: \
             use --method best-known (greedy, then query iteration, with an upper bound on the optimum and the gap) \
             or --method greedy"
        );
    }
    Ok(())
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
    check_method(method, n)?;
    let size = QuerySize::new(k, n)?;
    let label = format!("choosing a {method} query over {} candidates", belief.len());
    progress::while_running(&label, || {
        let start = Instant::now();
        let result = runner.run(method, belief, size, seed)?;
        Ok(Chosen { result, seconds: start.elapsed().as_secs_f64() })
    })
}
