//! Greedy construction of a k-response policy query (paper Eq. 6): q_1 is the policy optimal for
//! the belief's mean reward, and each step adds the policy that maximises
//! sum_r psi_r max(V_r^pi - b_r, 0), with b_r the best value the query so far gives candidate r.
//!
//! Two exact backends find that policy: the paper's MILP over occupancy measures (Eq. 7) and
//! enumeration of the subsets of Theorem 2 (max over Z of f(Z) - sum_{r in Z} psi_r b_r).
//!
//! **Ties.** Several subsets (or policies) can reach the same maximal gain while giving queries
//! of different EPU. The enumeration backend takes, among the subsets within 1e-9 (relative) of
//! the best gain, the one whose query has the highest EPU, then the lowest mask. The MILP backend
//! takes the policy HiGHS returns. Both follow the paper's definition: q_1 is always the prior's
//! optimal policy, even where another first policy would give a better query.

use evoi_lp::{ColumnKind, LinearModel, Sense, SolveStatus, SolverOptions};
use evoi_mdp::{OccupancyColumns, Policy, Reward, policy_from_occupancy, solve};
use evoi_query::{Belief, OperatorModel, QuerySize, RewardUncertainMdp, ValueMatrix, epu};

use crate::subsets::{Subset, SubsetTable, check_mask_size, subset_policy};
use crate::{PolicyQuery, PolicyQueryError};

/// Relative tolerance under which two gains count as tied.
pub const GAIN_TOLERANCE: f64 = 1e-9;

/// With at most this many candidates, [`GreedyBackend::Auto`] enumerates subsets.
pub const AUTO_ENUMERATION_MAX_CANDIDATES: usize = 16;

/// How each greedy step finds its policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GreedyBackend {
    /// Enumeration up to [`AUTO_ENUMERATION_MAX_CANDIDATES`] candidates, the MILP above.
    Auto,
    /// Subset enumeration: 2^n - 1 DP solves shared by all steps, then a scan per step.
    Enumeration,
    /// The paper's MILP (Eq. 7), one per step.
    Milp,
}

impl GreedyBackend {
    /// The backend `Auto` picks for n candidates.
    pub fn resolve(self, n: usize) -> Self {
        match self {
            Self::Auto if n <= AUTO_ENUMERATION_MAX_CANDIDATES => Self::Enumeration,
            Self::Auto => Self::Milp,
            other => other,
        }
    }
}

/// How big-M is chosen in the MILP.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BigM {
    /// One M for every constraint, as in the paper.
    Uniform(f64),
    /// Per candidate and per constraint from bounds on V_r (see [`milp_step`]).
    Tight,
}

/// Options of the greedy construction.
#[derive(Debug, Clone, PartialEq)]
pub struct GreedyOptions {
    /// Which backend finds each step's policy.
    pub backend: GreedyBackend,
    /// HiGHS options for the MILP backend (default: one thread, relative gap 1e-9).
    pub solver: SolverOptions,
    /// The big-M of the MILP backend.
    pub big_m: BigM,
}

impl Default for GreedyOptions {
    fn default() -> Self {
        Self {
            backend: GreedyBackend::Auto,
            solver: SolverOptions::default().with_mip_rel_gap(1e-9).expect("valid gap"),
            big_m: BigM::Tight,
        }
    }
}

/// One greedy step.
#[derive(Debug, Clone, PartialEq)]
pub struct GreedyStep {
    /// The subset Z whose mean reward the added policy is optimal for.
    pub subset: Subset,
    /// The added policy (exact DP for Z's mean reward).
    pub policy: Policy,
    /// Its gain sum_r psi_r max(V_r^pi - b_r, 0); for the first step, its EUS.
    pub gain: f64,
    /// The MILP's status, for the MILP backend.
    pub status: Option<SolveStatus>,
}

/// The greedy query and how it was built.
#[derive(Debug, Clone)]
pub struct GreedyQuery {
    /// The query and its scores.
    pub query: PolicyQuery,
    /// Each step.
    pub steps: Vec<GreedyStep>,
    /// The backend that was used.
    pub backend: GreedyBackend,
}

/// eta = 1 - ((k - 1) / k)^k: greedy EUS >= eta * optimal EUS.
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
    let start = std::time::Instant::now();
    check_mask_size("greedy construction", model.num_candidates())?;
    let backend = options.backend.resolve(model.num_candidates());
    let steps = match backend {
        GreedyBackend::Milp => greedy_milp_steps(model, belief, k, options)?,
        _ => {
            let table = SubsetTable::build(model, belief)?;
            greedy_enumeration_steps(model, belief, &table, k)?
        }
    };
    finish(model, belief, steps, backend, start)
}

/// The greedy query from a prebuilt subset table (enumeration backend).
pub fn greedy_with_table(
    model: &RewardUncertainMdp,
    belief: &Belief,
    table: &SubsetTable,
    k: QuerySize,
) -> Result<GreedyQuery, PolicyQueryError> {
    let start = std::time::Instant::now();
    table.check_matches(model, belief)?;
    let steps = greedy_enumeration_steps(model, belief, table, k)?;
    finish(model, belief, steps, GreedyBackend::Enumeration, start)
}

fn finish(
    model: &RewardUncertainMdp,
    belief: &Belief,
    steps: Vec<GreedyStep>,
    backend: GreedyBackend,
    start: std::time::Instant,
) -> Result<GreedyQuery, PolicyQueryError> {
    let seconds = start.elapsed().as_secs_f64();
    let policies = steps.iter().map(|s| s.policy.clone()).collect();
    let subsets = steps.iter().map(|s| s.subset).collect();
    let statuses = steps.iter().filter_map(|s| s.status.clone()).collect();
    let mut query = PolicyQuery::score(model, belief, policies, subsets, seconds)?;
    query.statuses = statuses;
    query.bound = Some(greedy_bound(steps.len()));
    Ok(GreedyQuery { query, steps, backend })
}

/// b_r = max_j V_r^{q_j} over the columns of a value matrix.
fn best_values(columns: &[Vec<f64>], n: usize) -> Vec<f64> {
    (0..n).map(|r| columns.iter().map(|c| c[r]).fold(f64::NEG_INFINITY, f64::max)).collect()
}

fn gain_of(values: &[f64], best: &[f64], weights: &[f64]) -> f64 {
    values.iter().zip(best).zip(weights).map(|((v, b), w)| w * (v - b).max(0.0)).sum()
}

fn greedy_enumeration_steps(
    model: &RewardUncertainMdp,
    belief: &Belief,
    table: &SubsetTable,
    k: QuerySize,
) -> Result<Vec<GreedyStep>, PolicyQueryError> {
    let n = model.num_candidates();
    let w = table.weights();
    let full = table.full();
    let mut columns = vec![table.values(full).to_vec()];
    let mut steps = vec![GreedyStep {
        subset: full,
        policy: table.policy(model, full)?,
        gain: w.iter().zip(table.values(full)).map(|(w, v)| w * v).sum(),
        status: None,
    }];
    for _ in 1..k.get() {
        let best = best_values(&columns, n);
        // f(Z) - sum_{r in Z} psi_r b_r for every Z.
        let scores: Vec<f64> = (1..=full)
            .map(|z| table.f(z) - (0..n).filter(|r| z >> r & 1 == 1).map(|r| w[r] * best[r]).sum::<f64>())
            .collect();
        let top = scores.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let tol = GAIN_TOLERANCE * top.abs().max(1.0);
        // Tied subsets, one per distinct value vector (the same values give the same query).
        let mut tied: Vec<Subset> = Vec::new();
        for (i, &s) in scores.iter().enumerate() {
            let z = i as Subset + 1;
            if s >= top - tol && !tied.iter().any(|&t| table.values(t) == table.values(z)) {
                tied.push(z);
            }
        }
        let chosen = if tied.len() == 1 {
            tied[0]
        } else {
            let mut best_z = tied[0];
            let mut best_epu = f64::NEG_INFINITY;
            for &z in &tied {
                let mut cols = columns.clone();
                cols.push(table.values(z).to_vec());
                let values = ValueMatrix::from_columns(n, &cols)?;
                let e = epu(model, belief, &OperatorModel::noiseless().responses(&values))?;
                if e > best_epu + 1e-12 * e.abs().max(1.0) {
                    best_epu = e;
                    best_z = z;
                }
            }
            best_z
        };
        let values = table.values(chosen).to_vec();
        steps.push(GreedyStep {
            subset: chosen,
            policy: table.policy(model, chosen)?,
            gain: gain_of(&values, &best, w),
            status: None,
        });
        columns.push(values);
    }
    Ok(steps)
}

/// Per-candidate bounds on V_r over all policies, for big-M.
struct ValueBounds {
    max: Vec<f64>,
    min: Vec<f64>,
}

impl ValueBounds {
    fn new(model: &RewardUncertainMdp) -> Result<Self, PolicyQueryError> {
        let mdp = model.mdp();
        let mut max = Vec::new();
        let mut min = Vec::new();
        for r in 0..model.num_candidates() {
            let reward = model.rewards().reward(r);
            max.push(solve(mdp, &reward)?.start_value(mdp));
            let negated = Reward::new(mdp, reward.values().iter().map(|v| -v).collect())?;
            min.push(-solve(mdp, &negated)?.start_value(mdp));
        }
        Ok(Self { max, min })
    }
}

fn greedy_milp_steps(
    model: &RewardUncertainMdp,
    belief: &Belief,
    k: QuerySize,
    options: &GreedyOptions,
) -> Result<Vec<GreedyStep>, PolicyQueryError> {
    let n = model.num_candidates();
    let w = belief.probabilities();
    let first = model.optimal_for(belief)?.policy;
    let first_values = model.values(&first)?;
    let mut steps = vec![GreedyStep {
        subset: if n == 64 { u64::MAX } else { (1u64 << n) - 1 },
        gain: w.iter().zip(&first_values).map(|(w, v)| w * v).sum(),
        policy: first,
        status: None,
    }];
    let mut columns = vec![first_values];
    let bounds = ValueBounds::new(model)?;
    for step in 1..k.get() {
        let best = best_values(&columns, n);
        let (policy, subset, status) = milp_step(model, belief, &best, &bounds, options, step)?;
        let values = model.values(&policy)?;
        steps.push(GreedyStep { subset, gain: gain_of(&values, &best, w), policy, status: Some(status) });
        columns.push(values);
    }
    Ok(steps)
}

/// One greedy step as the MILP of Eq. 7, with y_r >= 0:
///
/// max sum_r psi_r y_r  s.t.  y_r <= V_r(x) - b_r + M^a_r (1 - z_r),  y_r <= M^b_r z_r,
/// x in the occupancy polytope, z_r binary.
///
/// With [`BigM::Tight`], M^a_r = b_r - min_pi V_r^pi (7a must not bind when z_r = 0, where
/// y_r = 0) and M^b_r = max_pi V_r^pi - b_r (7b must not bind when z_r = 1, where
/// y_r <= V_r - b_r); candidates with max_pi V_r^pi <= b_r cannot gain and are left out.
/// Both bounds hold for every x of the polytope, so the MILP's optimum is unchanged.
fn milp_step(
    model: &RewardUncertainMdp,
    belief: &Belief,
    best: &[f64],
    bounds: &ValueBounds,
    options: &GreedyOptions,
    step: usize,
) -> Result<(Policy, Subset, SolveStatus), PolicyQueryError> {
    let mdp = model.mdp();
    let n = model.num_candidates();
    let mut lp = LinearModel::new(Sense::Maximise);
    let x = OccupancyColumns::add_to(mdp, &mut lp, None)?;
    let mut z_columns = Vec::new();
    for r in 0..n {
        let (m_a, m_b) = match options.big_m {
            BigM::Uniform(m) => (m, m),
            BigM::Tight => ((best[r] - bounds.min[r]).max(0.0), bounds.max[r] - best[r]),
        };
        if options.big_m == BigM::Tight && m_b <= GAIN_TOLERANCE * best[r].abs().max(1.0) {
            continue;
        }
        let psi = belief.probabilities()[r];
        let y = lp.add_column(ColumnKind::Continuous, psi, 0.0, m_b);
        let z = lp.add_column(ColumnKind::Binary, 0.0, 0.0, 1.0);
        let reward = model.rewards().reward(r);
        let mut terms: Vec<_> = x
            .iter()
            .filter(|&(p, _)| reward.values()[p] != 0.0)
            .map(|(p, c)| (c, -reward.values()[p]))
            .collect();
        terms.push((y, 1.0));
        terms.push((z, m_a));
        lp.add_row(f64::NEG_INFINITY, m_a - best[r], &terms);
        lp.add_row(f64::NEG_INFINITY, 0.0, &[(y, 1.0), (z, -m_b)]);
        z_columns.push((r, z));
    }
    let outcome = lp.solve(&options.solver)?;
    let Some(primal) = outcome.primal.as_deref() else {
        return Err(PolicyQueryError::Milp { step, status: outcome.status });
    };
    let occupancy = x.occupancy(primal);
    let values = model.rewards().values(&occupancy)?;
    let mut subset: Subset = 0;
    for &(r, z) in &z_columns {
        if primal[z.index()] > 0.5 && values[r] >= best[r] - GAIN_TOLERANCE * best[r].abs().max(1.0) {
            subset |= 1 << r;
        }
    }
    let policy = if subset == 0 {
        policy_from_occupancy(mdp, &occupancy)
    } else {
        subset_policy(model, belief.probabilities(), subset)?
    };
    Ok((policy, subset, outcome.status))
}
