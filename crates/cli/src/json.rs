//! The JSON form of `evoi solve` (schema `evoi-solve/1`, docs/CLI-JSON.md); a query's is
//! the library's [`evoi_session::QueryRecord`] (`evoi-query/2`).

use evoi_domain::Domain;
use evoi_mdp::StateId;
use serde::Serialize;

use crate::likely_path;

/// The JSON form of `evoi solve` (schema `evoi-solve/1`, docs/CLI-JSON.md).
#[derive(Debug, Clone, Serialize)]
pub struct SolveJson {
    /// Always `evoi-solve/1`.
    pub schema: &'static str,
    /// The file's name, if it has one.
    pub name: Option<String>,
    /// The plan's expected value under the prior.
    pub value: f64,
    /// Each candidate: name, prior probability and the plan's value under it.
    pub candidates: Vec<SolveCandidateJson>,
    /// The plan: the action of every state, numbered as the file numbers them (for an unrolled
    /// finite horizon, one entry per state and time step).
    pub policy: Vec<usize>,
    /// Its most likely path from the start, as states.
    pub path: Vec<usize>,
}

/// One candidate of [`SolveJson`].
#[derive(Debug, Clone, Serialize)]
pub struct SolveCandidateJson {
    /// Name.
    pub name: String,
    /// Prior probability.
    pub prior: f64,
    /// The plan's value under it.
    pub value: f64,
}

/// The JSON form of the prior's optimal plan and its values.
pub fn solve_json(domain: &Domain, plan: &evoi_mdp::Policy, values: &[f64]) -> anyhow::Result<SolveJson> {
    let model = domain.model();
    let mdp = model.mdp();
    Ok(SolveJson {
        schema: "evoi-solve/1",
        name: domain.name().map(str::to_string),
        value: model.prior_value()?,
        candidates: domain
            .candidate_names()
            .iter()
            .zip(model.prior().probabilities())
            .zip(values)
            .map(|((name, &prior), &value)| SolveCandidateJson { name: name.clone(), prior, value })
            .collect(),
        policy: (0..mdp.num_states()).map(|s| plan.action(StateId::new(s as u32)).index()).collect(),
        path: likely_path(mdp, plan).iter().map(|&s| domain.state_number(s)).collect(),
    })
}
