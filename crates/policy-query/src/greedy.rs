//! Greedy construction of a k-response policy query (paper Eq. 6): q_1 is the policy optimal for
//! the belief's mean reward, and each step adds the policy that maximises
//! g(pi) = sum_r psi_r max(V_r^pi - b_r, 0), with b_r the best value the query so far gives
//! candidate r.
//!
//! Three backends find that policy: enumeration of the subsets of Theorem 2 (exact, 2^n solves),
//! a local ascent over candidate sets (any n, with a certified bound; see `ascent.rs`), and the
//! paper's MILP over occupancy measures (Eq. 7), optionally warm-started from the ascent.
//!
//! **Ties.** Several subsets (or policies) can reach the same maximal gain while giving queries
//! of different EPU. Among the sets within the gain tolerance of the best, with distinct value
//! vectors, enumeration and ascent take the one whose query has the highest EPU, then the lowest
//! set. The MILP backend takes the policy HiGHS returns. All follow the paper's definition: q_1
//! is always the prior's optimal policy, even where another first policy would give a better
//! query.
//!
//! **Fewer than k options.** When no policy raises any candidate's value (the step's upper bound
//! is within tolerance of 0: identical candidates, or a query that already serves everyone
//! best), greedy stops: the query has fewer options than k, never duplicates.

use evoi_lp::SolveStatus;
use evoi_mdp::Policy;
use evoi_query::{
    Belief, CandidateOptima, CandidateSet, OperatorModel, Planner, QuerySize, RewardUncertainMdp,
    ValueMatrix, epu,
};

use rayon::prelude::*;

use crate::ascent::{Search, gain_of};
use crate::bounds::{StepBounds, cheap_bound, step_bounds, submodular_bound};
use crate::dual::table_dual_bound_with;
use crate::milp::milp_step;
use crate::optimal::best_partition;
use crate::subsets::{SubsetTable, subset_policy};
use crate::tolerance::{Tolerances, candidate_scales};
use crate::{PolicyQuery, PolicyQueryError};

/// Relative tolerance under which two values or gains count as tied: candidate r's values
/// within 1e-9 of r's own value scale (max over policies of |V_r|), gains within 1e-9 of their
/// own size. An option is added only when it serves some candidate better beyond that
/// candidate's tolerance, so the answer does not depend on the unit of reward, nor on one
/// candidate's rewards being far larger than another's.
pub const GAIN_TOLERANCE: f64 = 1e-9;

mod options;

pub use options::{
    BackendChoice, BigM, DEFAULT_EXACT_BUDGET, ExactBudget, GreedyBackend, GreedyOptions, MAX_EXACT_BUDGET,
    SECONDS_PER_PARTITION_STEP, SECONDS_PER_UNIT, UniformBigM,
};

/// One greedy step.
#[derive(Debug, Clone, PartialEq)]
pub struct GreedyStep {
    /// The subset Z whose mean reward the added policy is optimal for.
    pub subset: CandidateSet,
    /// The added policy (exact DP for Z's mean reward).
    pub policy: Policy,
    /// Its gain sum_r psi_r max(V_r^pi - b_r, 0); for the first step, its EUS.
    pub gain: f64,
    /// The MILP's status, for the MILP backend.
    pub status: Option<SolveStatus>,
    /// Upper bounds on the best gain any policy could add at this step (none for the first
    /// step, which is fixed).
    pub bounds: Option<StepBounds>,
}

impl GreedyStep {
    /// (best bound - gain) / bound: 0 when the step is certified optimal.
    pub fn relative_gap(&self) -> Option<f64> {
        self.bounds.map(|b| crate::relative_gap(b.best(), self.gain))
    }
}

/// The greedy query and how it was built.
#[derive(Debug, Clone)]
pub struct GreedyQuery {
    /// The query and its scores (with `epu_upper_bound` set).
    pub query: PolicyQuery,
    /// Each step.
    pub steps: Vec<GreedyStep>,
    /// The backend that ran, and why.
    pub choice: BackendChoice,
    /// Exact solves of mean rewards made by the ascent (0 for other backends).
    pub ascent_solves: usize,
}

/// The most steps of the partition dynamic program ([`exact_bound_work`]) the enumeration
/// backend spends to make its bound exact (8 x 3^14: n = 14 up to k = 9, n = 15 up to k = 3).
pub const EXACT_BOUND_WORK: f64 = 4_782_969.0 * 8.0;

/// Steps of the partition dynamic program for n candidates and k options: (k - 1) 3^n.
pub fn exact_bound_work(n: usize, k: usize) -> f64 {
    k.saturating_sub(1) as f64 * 3f64.powi(n as i32)
}

/// Whether the enumeration backend runs the partition program that makes its bound exact:
/// [`exact_bound_work`] within [`EXACT_BOUND_WORK`].
pub fn exact_bound_runs(n: usize, k: usize) -> bool {
    exact_bound_work(n, k) <= EXACT_BOUND_WORK
}

/// The most candidate optima an ascent step climbs from: past it, the ones with the most room
/// over the query so far (the sum of psi_r (V*_r - b_r) over the candidates whose optimum it
/// is; ties to the first). A model with at most this many distinct optima climbs from all.
pub const MAX_ASCENT_STARTS: usize = 256;

/// eta = 1 - ((k - 1) / k)^k: greedy EUS >= eta * optimal EUS when every step is exact.
pub fn greedy_bound(k: usize) -> f64 {
    let k = k as f64;
    1.0 - ((k - 1.0) / k).powf(k)
}

/// The greedy k-response policy query under `belief`.
pub fn greedy(
    model: &RewardUncertainMdp,
    belief: &Belief,
    k: QuerySize,
    options: &GreedyOptions,
) -> Result<GreedyQuery, PolicyQueryError> {
    check_size(model, belief, k)?;
    let choice = options.backend.choose(model, k.get(), options.exact_budget);
    choice.backend.check_built()?;
    let table = match choice.backend {
        GreedyBackend::Enumeration => Some(SubsetTable::build(model, belief)?),
        _ => None,
    };
    run(model, belief, k, options, choice, table.as_ref())
}

/// The greedy query from a prebuilt subset table (enumeration backend).
pub fn greedy_with_table(
    model: &RewardUncertainMdp,
    belief: &Belief,
    table: &SubsetTable,
    k: QuerySize,
) -> Result<GreedyQuery, PolicyQueryError> {
    check_size(model, belief, k)?;
    table.check_matches(model, belief)?;
    let choice = BackendChoice {
        reason: "enumeration, from the subset table given".into(),
        ..GreedyBackend::Enumeration.choose(model, k.get(), ExactBudget::default())
    };
    run(model, belief, k, &GreedyOptions::default(), choice, Some(table))
}

fn check_size(model: &RewardUncertainMdp, belief: &Belief, k: QuerySize) -> Result<(), PolicyQueryError> {
    Ok(model.check_query(belief, k)?)
}

/// b_r = max_j V_r^{q_j} over the columns of a value matrix.
pub(crate) fn best_values(columns: &[Vec<f64>], n: usize) -> Vec<f64> {
    (0..n).map(|r| columns.iter().map(|c| c[r]).fold(f64::NEG_INFINITY, f64::max)).collect()
}

/// What every step needs.
struct Steps<'a> {
    model: &'a RewardUncertainMdp,
    belief: &'a Belief,
    /// Each candidate's optimum (not solved for the enumeration backend, which reads what it
    /// needs from its table).
    optima: Option<&'a CandidateOptima>,
    /// V*_r for every r.
    max_values: Vec<f64>,
    /// The candidates' value scale.
    scale: f64,
    /// Tolerances on each candidate's values and on gains.
    tol: Tolerances,
    planner: Planner<'a>,
    columns: Vec<Vec<f64>>,
    steps: Vec<GreedyStep>,
    /// min over prefixes S of EUS(S) + k U(S).
    query_bound: f64,
}

fn run(
    model: &RewardUncertainMdp,
    belief: &Belief,
    k: QuerySize,
    options: &GreedyOptions,
    choice: BackendChoice,
    table: Option<&SubsetTable>,
) -> Result<GreedyQuery, PolicyQueryError> {
    let backend = choice.backend;
    let n = model.num_candidates();
    let w = belief.probabilities();
    let full = CandidateSet::full(n);
    // The table holds V*_r (the singletons' policies) and a value scale; other backends solve
    // every candidate's optimum and range.
    let optima = if table.is_some() { None } else { Some(model.candidate_optima()?) };
    let (max_values, scales) = match (table, optima) {
        (Some(t), _) => t.ranges(),
        (None, Some(o)) => (o.max_values().to_vec(), candidate_scales(o)),
        (None, None) => unreachable!("optima are solved when there is no table"),
    };
    let scale = scales.iter().copied().fold(0.0_f64, f64::max);
    let (first, first_values) = match table {
        Some(t) => (t.policy(model, &full)?, t.values(&full)?.to_vec()),
        None => {
            let policy = model.optimal_for(belief)?.policy;
            let values = model.values(&policy)?;
            (policy, values)
        }
    };
    let perfect_information: f64 = w.iter().zip(&max_values).map(|(w, v)| w * v).sum();
    let mut s = Steps {
        model,
        belief,
        optima,
        tol: Tolerances::new(&scales, w),
        max_values,
        scale,
        planner: Planner::new(model),
        columns: vec![first_values.clone()],
        steps: vec![GreedyStep {
            gain: w.iter().zip(&first_values).map(|(w, v)| w * v).sum(),
            subset: full,
            policy: first,
            status: None,
            bounds: None,
        }],
        query_bound: perfect_information,
    };
    let mut search = Search::new(model, belief, &s.max_values, s.tol.clone());
    loop {
        let best = best_values(&s.columns, n);
        let (bounds, lp_policy, scores) = match (table, s.optima) {
            (Some(t), _) => {
                let scores = t.scores(&best);
                let top = scores.iter().copied().fold(0.0, f64::max);
                let cheap = cheap_bound(w, &s.max_values, &best);
                (StepBounds { cheap, lp: None, milp: None, exact: Some(top) }, None, scores)
            }
            (None, Some(optima)) => {
                let (bounds, policy) = step_bounds(w, optima, &best, &mut s.planner)?;
                (bounds, Some(policy), Vec::new())
            }
            (None, None) => unreachable!("optima are solved when there is no table"),
        };
        let eus: f64 = w.iter().zip(&best).map(|(w, b)| w * b).sum();
        s.query_bound = s.query_bound.min(submodular_bound(eus, k.get(), bounds.best()));
        if s.steps.len() == k.get() || !s.tol.can_improve(w, &s.max_values, &best, bounds.best()) {
            break;
        }
        let step = match backend {
            GreedyBackend::Enumeration => {
                let table = table.expect("the enumeration backend has a table");
                enumeration_step(&s, table, &scores, &best, bounds)?
            }
            GreedyBackend::Milp if !options.warm_start => {
                let optima = s.optima.expect("the MILP backend solves the optima");
                let m = milp_step(model, belief, &best, optima, options, s.steps.len(), None)?;
                let values = model.values(&m.policy)?;
                GreedyStep {
                    gain: gain_of(&values, &best, w),
                    subset: m.subset,
                    policy: m.policy,
                    status: Some(m.status),
                    bounds: Some(StepBounds { milp: proven(options, m.dual_bound), ..bounds }),
                }
            }
            _ => {
                let lp_policy = lp_policy.expect("the LP bound is computed without a table");
                let lp_values = model.values(&lp_policy)?;
                // No fixed point with a gain: no further option is worth asking about.
                let Some(incumbent) = ascent_step(&s, &mut search, &best, &lp_values, bounds, options)?
                else {
                    break;
                };
                if backend == GreedyBackend::Milp {
                    certify(&s, incumbent, &best, options)?
                } else {
                    incumbent
                }
            }
        };
        let values = model.values(&step.policy)?;
        if !s.tol.improves(w, &values, &best) {
            break;
        }
        s.columns.push(values);
        s.steps.push(step);
    }
    let policies = s.steps.iter().map(|st| st.policy.clone()).collect();
    let subsets = s.steps.iter().map(|st| st.subset.clone()).collect();
    let statuses = s.steps.iter().filter_map(|st| st.status).collect();
    let mut query = PolicyQuery::score(model, belief, policies, subsets)?;
    query.statuses = statuses;
    let exact = s.steps.iter().all(|st| st.relative_gap().is_none_or(|g| g <= GAIN_TOLERANCE))
        || backend == GreedyBackend::Enumeration;
    query.bound = exact.then(|| greedy_bound(s.steps.len()));
    // With the subset table at hand and the partition DP cheap, the bound is the optimal
    // query's EUS itself: exact. Past the DP's budget, the set-partition dual priced by the
    // table (`dual.rs`).
    let bound = match table {
        Some(t) if exact_bound_runs(t.num_candidates(), k.get()) => {
            s.query_bound.min(best_partition(t, k.get()).0)
        }
        Some(t) => s.query_bound.min(table_dual_bound_with(t, k, &s.columns, &s.max_values, &s.tol)?),
        None => s.query_bound,
    };
    query.epu_upper_bound = Some(bound.max(query.epu));
    Ok(GreedyQuery { query, steps: s.steps, choice, ascent_solves: search.solves })
}

fn enumeration_step(
    s: &Steps<'_>,
    table: &SubsetTable,
    scores: &[f64],
    best: &[f64],
    bounds: StepBounds,
) -> Result<GreedyStep, PolicyQueryError> {
    let w = table.weights();
    let full = table.full_mask();
    let top = scores.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let tied = (1..=full)
        .filter(|&z| scores[z as usize - 1] >= top - s.tol.gain(top))
        .map(|z| (table.set_of(z), table.values_of_mask(z).to_vec()));
    let (subset, values) = pick_tied(s, tied)?;
    Ok(GreedyStep {
        gain: gain_of(&values, best, w),
        policy: table.policy(s.model, &subset)?,
        subset,
        status: None,
        bounds: Some(bounds),
    })
}

/// Among tied sets (in increasing set order), one per distinct value vector, the one whose
/// query has the highest EPU, then the lowest set.
fn pick_tied(
    s: &Steps<'_>,
    tied: impl Iterator<Item = (CandidateSet, Vec<f64>)>,
) -> Result<(CandidateSet, Vec<f64>), PolicyQueryError> {
    let mut distinct: Vec<(CandidateSet, Vec<f64>)> = Vec::new();
    for (z, v) in tied {
        if !distinct.iter().any(|(_, u)| *u == v) {
            distinct.push((z, v));
        }
    }
    if distinct.len() == 1 {
        return Ok(distinct.remove(0));
    }
    let n = s.model.num_candidates();
    let mut best_i = 0;
    let mut best_epu = f64::NEG_INFINITY;
    for (i, (_, v)) in distinct.iter().enumerate() {
        let mut cols = s.columns.clone();
        cols.push(v.clone());
        let values = ValueMatrix::from_columns(n, &cols)?;
        let e = epu(s.model, s.belief, &OperatorModel::noiseless().responses(&values))?;
        if e > best_epu + 1e-12 * e.abs().max(s.scale) {
            best_epu = e;
            best_i = i;
        }
    }
    Ok(distinct.swap_remove(best_i))
}

fn ascent_step(
    s: &Steps<'_>,
    search: &mut Search<'_>,
    best: &[f64],
    lp_values: &[f64],
    bounds: StepBounds,
    options: &GreedyOptions,
) -> Result<Option<GreedyStep>, PolicyQueryError> {
    // Starts: the candidates' own optima (past MAX_ASCENT_STARTS distinct ones, those with the
    // most room: sum over the candidates whose optimum it is of psi_r (V*_r - b_r), in
    // O(n + D log D) for D distinct optima), the belief's optimum (the first column), the query's policies so far, and
    // the policy of the LP bound.
    let optima = s.optima.expect("the ascent solves the optima");
    let distinct = optima.num_distinct();
    let mut chosen: Vec<usize> = (0..distinct).collect();
    if distinct > MAX_ASCENT_STARTS {
        let w = s.belief.probabilities();
        let mut room = vec![0.0; distinct];
        for r in 0..w.len() {
            room[optima.distinct_of(r)] += w[r] * (s.max_values[r] - best[r]).max(0.0);
        }
        chosen.sort_by(|&a, &b| room[b].total_cmp(&room[a]).then(a.cmp(&b)));
        chosen.truncate(MAX_ASCENT_STARTS);
        chosen.sort_unstable();
    }
    let own: Vec<CandidateSet> = chosen
        .into_par_iter()
        .map(|i| Ok(search.gaining(&optima.values_of_distinct(i)?, best)))
        .collect::<Result<Vec<_>, PolicyQueryError>>()?;
    let starts: Vec<CandidateSet> = own
        .into_iter()
        .chain(s.columns.iter().map(|c| search.gaining(c, best)))
        .chain(std::iter::once(search.gaining(lp_values, best)))
        .collect();
    let points = search.step(best, starts, options.flips, bounds.best())?;
    if points.is_empty() {
        return Ok(None);
    }
    let top = points.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    let mut tied: Vec<CandidateSet> =
        points.into_iter().filter(|p| p.1 >= top - s.tol.gain(top)).map(|p| p.0).collect();
    tied.sort();
    tied.dedup();
    let with_values = tied
        .into_iter()
        .map(|z| search.values(&z).map(|v| (z, v.to_vec())))
        .collect::<Result<Vec<_>, _>>()?;
    let (subset, values) = pick_tied(s, with_values.into_iter())?;
    Ok(Some(GreedyStep {
        gain: gain_of(&values, best, s.belief.probabilities()),
        policy: subset_policy(s.model, s.belief.probabilities(), &subset)?,
        subset,
        status: None,
        bounds: Some(bounds),
    }))
}

/// HiGHS's bound bounds the step only with the tight big-M: a uniform M smaller than a
/// candidate's value range cuts off policies.
fn proven(options: &GreedyOptions, dual_bound: Option<f64>) -> Option<f64> {
    dual_bound.filter(|_| options.big_m == BigM::Tight)
}

/// The MILP started from the ascent's incumbent: its policy when it gains more, the
/// incumbent otherwise; the step's bounds gain the MILP's proven bound.
fn certify(
    s: &Steps<'_>,
    incumbent: GreedyStep,
    best: &[f64],
    options: &GreedyOptions,
) -> Result<GreedyStep, PolicyQueryError> {
    let optima = s.optima.expect("the MILP backend solves the optima");
    let m = milp_step(s.model, s.belief, best, optima, options, s.steps.len(), Some(&incumbent.policy))?;
    let values = s.model.values(&m.policy)?;
    let gain = gain_of(&values, best, s.belief.probabilities());
    let bounds = incumbent.bounds.map(|b| StepBounds { milp: proven(options, m.dual_bound), ..b });
    if gain > incumbent.gain + s.tol.gain(incumbent.gain) {
        Ok(GreedyStep { gain, subset: m.subset, policy: m.policy, status: Some(m.status), bounds })
    } else {
        Ok(GreedyStep { status: Some(m.status), bounds, ..incumbent })
    }
}
