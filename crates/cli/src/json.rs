//! The JSON form of a chosen query (schema `evoi-query/1`, documented in docs/CLI-JSON.md).

use evoi_domain_file::LoadedDomain;
use evoi_mdp::StateId;
use evoi_methods::Asked;
use evoi_query::{Belief, response_probabilities};
use serde::Serialize;

use crate::render::cell_xy;
use crate::{Chosen, likely_path, state_number};

/// The JSON form of a chosen query (schema `evoi-query/1`, documented in docs/CLI-JSON.md).
#[derive(Debug, Clone, Serialize)]
pub struct QueryJson {
    /// Always `evoi-query/1`.
    pub schema: &'static str,
    /// The method's registry name.
    pub method: String,
    /// `policy` or `trajectory`.
    pub kind: &'static str,
    /// Number of options.
    pub k: usize,
    /// Candidate names.
    pub candidates: Vec<String>,
    /// The belief the query was chosen under.
    pub belief: Vec<f64>,
    /// The start state of a trajectory query.
    pub start: Option<usize>,
    /// The options.
    pub options: Vec<OptionJson>,
    /// P(option j | candidate r), one row per candidate.
    pub responses: Vec<Vec<f64>>,
    /// P(option j) under the belief.
    pub answer_probabilities: Vec<f64>,
    /// EUS (null for trajectory queries).
    pub eus: Option<f64>,
    /// EPU.
    pub epu: f64,
    /// EVOI = EPU - value without asking.
    pub evoi: f64,
    /// The value without asking.
    pub value_without_asking: f64,
    /// Seconds spent choosing.
    pub seconds: f64,
    /// Policy queries of greedy, best-known and optimal: an upper bound on the EPU of every
    /// policy query of at most k options (null otherwise).
    pub epu_upper_bound: Option<f64>,
    /// (epu_upper_bound - epu) / |epu_upper_bound|: 0 when the query is certified optimal.
    pub relative_gap: Option<f64>,
    /// Greedy and best-known: the greedy steps after the first, with their bounds.
    pub steps: Option<Vec<StepJson>>,
}

/// One greedy step after the first.
#[derive(Debug, Clone, Serialize)]
pub struct StepJson {
    /// The gain sum_r psi_r max(V_r - b_r, 0) of the added policy.
    pub gain: f64,
    /// The tightest upper bound on the best gain of the step.
    pub upper_bound: Option<f64>,
    /// sum_r psi_r max(0, V*_r - b_r).
    pub cheap_bound: Option<f64>,
    /// The LP relaxation of the step's MILP (not computed for exact enumeration steps).
    pub lp_bound: Option<f64>,
    /// The bound HiGHS proved, when the MILP ran.
    pub milp_bound: Option<f64>,
    /// (upper_bound - gain) / upper_bound.
    pub relative_gap: Option<f64>,
    /// The MILP's status, when it ran (`Optimal`, `TimeLimit`, ...).
    pub milp_status: Option<String>,
}

/// One option of a query.
#[derive(Debug, Clone, Serialize)]
pub struct OptionJson {
    /// 1-based number shown to the operator.
    pub number: usize,
    /// Policies: the candidates whose mean reward it is optimal for.
    pub subset: Option<Vec<usize>>,
    /// The states of the most likely path (policies) or of the trajectory (after the start).
    pub states: Vec<usize>,
    /// Grid worlds: the cells `[x, y]` of `states`.
    pub cells: Option<Vec<[usize; 2]>>,
    /// Trajectories: the move names.
    pub moves: Option<Vec<String>>,
}

/// The JSON form of a chosen query.
pub fn to_json(domain: &LoadedDomain, belief: &Belief, chosen: &Chosen) -> anyhow::Result<QueryJson> {
    let result = &chosen.result;
    let mdp = domain.model.mdp();
    let cells = |states: &[usize]| {
        domain.geometry.map(|g| states.iter().map(|&s| cell_xy(g, StateId::new(s as u32))).collect())
    };
    let (kind, start, options): (&str, Option<usize>, Vec<OptionJson>) = match &result.asked {
        Asked::Policies { policies, subsets, .. } => (
            "policy",
            None,
            policies
                .iter()
                .zip(subsets)
                .enumerate()
                .map(|(j, (p, z))| {
                    let states: Vec<usize> =
                        likely_path(mdp, p).iter().map(|&s| state_number(mdp, s)).collect();
                    OptionJson {
                        number: j + 1,
                        subset: Some(z.to_vec()),
                        cells: cells(&states),
                        states,
                        moves: None,
                    }
                })
                .collect(),
        ),
        Asked::Trajectories { query: q, .. } => (
            "trajectory",
            Some(state_number(mdp, q.start)),
            q.trajectories
                .iter()
                .enumerate()
                .map(|(j, t)| {
                    let states: Vec<usize> = t.states().map(|s| state_number(mdp, s)).collect();
                    OptionJson {
                        number: j + 1,
                        subset: None,
                        cells: cells(&states),
                        states,
                        moves: Some(t.steps().iter().map(|(a, _)| domain.moves[a.index()].clone()).collect()),
                    }
                })
                .collect(),
        ),
    };
    let steps = match &result.asked {
        Asked::Policies { steps, .. } if !steps.is_empty() => Some(
            steps
                .iter()
                .skip(1)
                .map(|st| StepJson {
                    gain: st.gain,
                    upper_bound: st.bounds.map(|b| b.best()),
                    cheap_bound: st.bounds.map(|b| b.cheap),
                    lp_bound: st.bounds.and_then(|b| b.lp),
                    milp_bound: st.bounds.and_then(|b| b.milp),
                    relative_gap: st.relative_gap(),
                    milp_status: st.status.as_ref().map(|s| format!("{s:?}")),
                })
                .collect(),
        ),
        _ => None,
    };
    let r = &result.responses;
    Ok(QueryJson {
        schema: "evoi-query/1",
        method: result.method.name(),
        kind,
        k: result.num_options(),
        candidates: domain.candidate_names.clone(),
        belief: belief.probabilities().to_vec(),
        start,
        options,
        responses: (0..r.num_candidates()).map(|c| r.row(c).to_vec()).collect(),
        answer_probabilities: response_probabilities(belief, r)?,
        eus: result.eus,
        epu: result.epu,
        evoi: result.evoi,
        value_without_asking: result.value_without_asking,
        seconds: chosen.seconds,
        epu_upper_bound: result.epu_upper_bound,
        relative_gap: result.relative_gap(),
        steps,
    })
}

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
pub fn solve_json(
    domain: &LoadedDomain,
    plan: &evoi_mdp::Policy,
    values: &[f64],
) -> anyhow::Result<SolveJson> {
    let model = &domain.model;
    let mdp = model.mdp();
    Ok(SolveJson {
        schema: "evoi-solve/1",
        name: domain.name.clone(),
        value: model.prior_value()?,
        candidates: domain
            .candidate_names
            .iter()
            .zip(model.prior().probabilities())
            .zip(values)
            .map(|((name, &prior), &value)| SolveCandidateJson { name: name.clone(), prior, value })
            .collect(),
        policy: (0..mdp.num_states()).map(|s| plan.action(StateId::new(s as u32)).index()).collect(),
        path: likely_path(mdp, plan).iter().map(|&s| state_number(mdp, s)).collect(),
    })
}
