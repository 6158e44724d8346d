//! A chosen query as a record (schema `evoi-query/2`, docs/CLI-JSON.md): what `evoi query
//! --format json` prints and what each round of a transcript keeps. Typed both ways, so a
//! transcript is read back into the same structs it was written from.

use evoi_domain::{Domain, likely_path};
use evoi_lp::SolveStatus;
use evoi_methods::{Asked, Method, MethodResult, QueryKind, describe_operator};
use evoi_query::{Belief, response_probabilities};
use serde::{Deserialize, Serialize};

use crate::SessionError;

/// The query record's schema name.
pub const QUERY_SCHEMA: &str = "evoi-query/2";

/// A chosen query, its scores and how it was chosen.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QueryRecord {
    /// Always [`QUERY_SCHEMA`].
    pub schema: String,
    /// The method.
    pub method: Method,
    /// `policy` or `trajectory`.
    pub kind: QueryKind,
    /// Options asked (distinct).
    pub k: usize,
    /// Options asked for.
    pub asked_for: usize,
    /// Why fewer options are asked than were asked for, in words.
    pub fewer_note: Option<String>,
    /// The seed of the method's draws.
    pub seed: u64,
    /// The operator model the numbers are for.
    pub operator: OperatorRecord,
    /// Candidate names.
    pub candidates: Vec<String>,
    /// The belief the query was chosen under.
    pub belief: Vec<f64>,
    /// The start state of a trajectory query.
    pub start: Option<usize>,
    /// The options.
    pub options: Vec<OptionRecord>,
    /// P(answer j | candidate r), one row per candidate: the options, then "about equal" when
    /// the operator model has it.
    pub responses: Vec<Vec<f64>>,
    /// P(answer j) under the belief.
    pub answer_probabilities: Vec<f64>,
    /// EUS (policy queries).
    pub eus: Option<f64>,
    /// EPU.
    pub epu: f64,
    /// EVOI = EPU - value without asking.
    pub evoi: f64,
    /// The value without asking.
    pub value_without_asking: f64,
    /// Seconds spent choosing.
    pub seconds: f64,
    /// Policy queries of greedy, greedy-milp, best-known and optimal: an upper bound on the EPU
    /// of every policy query of at most k options.
    pub epu_upper_bound: Option<f64>,
    /// (epu_upper_bound - epu) / max(|epu_upper_bound|, |epu|): 0 when the query is certified
    /// optimal.
    pub relative_gap: Option<f64>,
    /// The bound in EVOI units: no policy query of at most k options has a higher EVOI
    /// (`epu_upper_bound - value_without_asking`, and at least `evoi`).
    pub evoi_upper_bound: Option<f64>,
    /// `evoi / evoi_upper_bound`: the certified fraction of the best achievable EVOI this
    /// query gets (1 when no query is worth asking).
    pub certified_fraction: Option<f64>,
    /// Criterion methods (info-gain, volume-removal, max-regret, idrl and the three `-paths`
    /// methods): the criterion's value
    /// of the query under the operator it was chosen for (`null` in records written before).
    #[serde(default)]
    pub criterion_value: Option<f64>,
    /// Greedy, greedy-qi, best-known, optimal and query projection built for a noisy operator
    /// (objective `noisy`): the EPU under the operator of the construction's query, never above
    /// `epu` (`null` otherwise, and in records written before).
    #[serde(default)]
    pub noiseless_built_epu: Option<f64>,
    /// Greedy-based methods: the steps after the first, with their bounds.
    pub steps: Option<Vec<StepRecord>>,
    /// Methods that build a greedy query: the backend its steps ran, and why (`null` in
    /// records written before it was kept).
    #[serde(default)]
    pub backend: Option<BackendRecord>,
}

/// The backend a greedy construction ran, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BackendRecord {
    /// `enumeration`, `ascent` or `milp`.
    pub ran: String,
    /// Why, in words.
    pub reason: String,
    /// `auto`: the seconds it predicted for the exact enumeration (`null` when it cannot run).
    pub predicted_enumeration_seconds: Option<f64>,
    /// `auto`: the seconds it predicted for the ascent.
    pub predicted_ascent_seconds: Option<f64>,
}

/// The operator model of a query.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OperatorRecord {
    /// Boltzmann rationality; `null` for the noiseless operator.
    pub beta: Option<f64>,
    /// The "about equal" threshold in the options' own units (plan values, or expected
    /// distances); `null` without that answer.
    pub about_equal_threshold: Option<f64>,
    /// The model in words.
    pub description: String,
}

/// One greedy step after the first.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepRecord {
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
    /// (upper_bound - gain) / max(|upper_bound|, |gain|).
    pub relative_gap: Option<f64>,
    /// The MILP's status, when it ran.
    pub milp_status: Option<SolveStatus>,
}

/// One option of a query.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptionRecord {
    /// 1-based number shown to the operator.
    pub number: usize,
    /// Policies: the candidates whose mean reward it is optimal for.
    pub subset: Option<Vec<usize>>,
    /// The states of the most likely path (policies) or of the trajectory (after the start), as
    /// the user numbers them.
    pub states: Vec<usize>,
    /// Grid worlds: the cells `[x, y]` of `states`.
    pub cells: Option<Vec<[usize; 2]>>,
    /// Trajectories: the move names.
    pub moves: Option<Vec<String>>,
}

impl QueryRecord {
    /// The record of `result`, chosen under `belief` in `seconds`.
    pub fn new(
        domain: &Domain,
        belief: &Belief,
        result: &MethodResult,
        seconds: f64,
    ) -> Result<Self, SessionError> {
        let mdp = domain.model().mdp();
        let cells = |states: &[evoi_mdp::StateId]| -> Option<Vec<[usize; 2]>> {
            domain.geometry().map(|_| states.iter().filter_map(|&s| domain.cell_xy(s)).collect())
        };
        let numbers = |states: &[evoi_mdp::StateId]| states.iter().map(|&s| domain.state_number(s)).collect();
        let (start, options): (Option<usize>, Vec<OptionRecord>) = match &result.asked {
            Asked::Policies { policies, subsets, .. } => (
                None,
                policies
                    .iter()
                    .zip(subsets)
                    .enumerate()
                    .map(|(j, (p, z))| {
                        let path = likely_path(mdp, p);
                        OptionRecord {
                            number: j + 1,
                            subset: Some(z.to_vec()),
                            states: numbers(&path),
                            cells: cells(&path),
                            moves: None,
                        }
                    })
                    .collect(),
            ),
            Asked::Trajectories { query: q, .. } => (
                Some(domain.state_number(q.start)),
                q.trajectories
                    .iter()
                    .enumerate()
                    .map(|(j, t)| {
                        let path: Vec<evoi_mdp::StateId> = t.states().collect();
                        let names = domain.action_names();
                        OptionRecord {
                            number: j + 1,
                            subset: None,
                            states: numbers(&path),
                            cells: cells(&path),
                            moves: Some(t.steps().iter().map(|(a, _)| names[a.index()].clone()).collect()),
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
                    .map(|st| StepRecord {
                        gain: st.gain,
                        upper_bound: st.bounds.map(|b| b.best()),
                        cheap_bound: st.bounds.map(|b| b.cheap),
                        lp_bound: st.bounds.and_then(|b| b.lp),
                        milp_bound: st.bounds.and_then(|b| b.milp),
                        relative_gap: st.relative_gap(),
                        milp_status: st.status,
                    })
                    .collect(),
            ),
            _ => None,
        };
        let r = &result.responses;
        let kind = result.method.kind();
        Ok(Self {
            schema: QUERY_SCHEMA.to_string(),
            method: result.method,
            kind,
            k: result.num_options(),
            asked_for: result.asked_for,
            fewer_note: result.fewer_note(),
            seed: result.seed,
            operator: OperatorRecord {
                beta: match result.operator.rationality() {
                    evoi_query::Rationality::Noiseless => None,
                    evoi_query::Rationality::Boltzmann { beta } => Some(beta),
                },
                about_equal_threshold: result.operator.no_preference(),
                description: describe_operator(&result.operator, kind),
            },
            candidates: domain.candidate_names().to_vec(),
            belief: belief.probabilities().to_vec(),
            start,
            options,
            responses: (0..r.num_candidates()).map(|c| r.row(c).to_vec()).collect(),
            answer_probabilities: response_probabilities(belief, r)?,
            eus: result.eus,
            epu: result.epu,
            evoi: result.evoi,
            value_without_asking: result.value_without_asking,
            seconds,
            epu_upper_bound: result.epu_upper_bound,
            relative_gap: result.relative_gap(),
            evoi_upper_bound: result.evoi_upper_bound(),
            certified_fraction: result.certified_fraction(),
            criterion_value: result.criterion_value,
            noiseless_built_epu: result.noiseless_built_epu,
            steps,
            backend: result.backend.as_ref().map(|c| BackendRecord {
                ran: c.backend.name().to_string(),
                reason: c.reason.clone(),
                predicted_enumeration_seconds: c.enumeration_seconds,
                predicted_ascent_seconds: c.ascent_seconds,
            }),
        })
    }
}
