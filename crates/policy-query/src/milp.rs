//! One greedy step as the paper's MILP over occupancy measures (Eq. 7), optionally started from
//! a known policy (the ascent's incumbent) so that HiGHS only has to prove or improve it.

use evoi_lp::{ColumnId, ColumnKind, LinearModel, Sense, SolveStatus};
use evoi_mdp::{OccupancyColumns, Policy, occupancy, policy_from_occupancy};
use evoi_query::{Belief, CandidateOptima, CandidateSet, RewardUncertainMdp};

use crate::PolicyQueryError;
use crate::greedy::{BigM, GreedyOptions};
use crate::subsets::subset_policy;

/// What one MILP step found.
#[derive(Debug)]
pub(crate) struct MilpStep {
    pub(crate) policy: Policy,
    pub(crate) subset: CandidateSet,
    pub(crate) status: SolveStatus,
    /// The objective bound HiGHS proved (at least the step's best gain).
    pub(crate) dual_bound: Option<f64>,
}

/// max sum_r psi_r y_r  s.t.  y_r <= V_r(x) - b_r + M^a_r (1 - z_r),  y_r <= M^b_r z_r,
/// x in the occupancy polytope, z_r binary, y_r >= 0.
///
/// With [`BigM::Tight`], M^a_r = b_r - min_pi V_r^pi (7a must not bind when z_r = 0, where
/// y_r = 0) and M^b_r = max_pi V_r^pi - b_r (7b must not bind when z_r = 1, where
/// y_r <= V_r - b_r); candidates with max_pi V_r^pi <= b_r cannot gain and are left out.
/// Both bounds hold for every x of the polytope, so the MILP's optimum is unchanged.
///
/// `start`, when given, is a policy whose point (x, y, z) is handed to HiGHS as its first
/// incumbent. The result has no solution only when HiGHS found none (then `policy` is the
/// start, if any).
pub(crate) fn milp_step(
    model: &RewardUncertainMdp,
    belief: &Belief,
    best: &[f64],
    optima: &CandidateOptima,
    options: &GreedyOptions,
    step: usize,
    start: Option<&Policy>,
) -> Result<MilpStep, PolicyQueryError> {
    let (lp, x, z_columns, units) = build(model, belief, best, optima, options.big_m, ColumnKind::Binary)?;
    solve_step(model, belief, best, options, step, start, (lp, x, z_columns, units))
}

/// The LP relaxation of the step MILP (tight big-M, z_r in [0, 1]) as HiGHS solves it, for
/// checking the closed form [`crate::StepBounds::lp`] that greedy uses: `best` is b_r.
pub fn relaxed_step_bound(
    model: &RewardUncertainMdp,
    belief: &Belief,
    best: &[f64],
) -> Result<f64, PolicyQueryError> {
    let optima = model.candidate_optima()?;
    let (lp, _, _, units) = build(model, belief, best, optima, BigM::Tight, ColumnKind::Continuous)?;
    let outcome = solve(&lp, &evoi_lp::SolverOptions::default(), None)?;
    let objective = outcome.objective.ok_or(PolicyQueryError::Milp { step: 0, status: outcome.status })?;
    Ok(objective * units.objective)
}

/// The MILP's units. Candidate r's row is written in r's own value scale s_r (rewards, b_r,
/// the big-Ms and y_r divided by s_r) and the objective in `objective`, the largest
/// psi_r s_r of the candidates in it, so that HiGHS's absolute tolerances (primal feasibility
/// 1e-7, integrality) and its limits on coefficients see numbers near 1 whatever the unit of
/// reward, and a candidate of small rewards beside one of huge rewards keeps its gains: the
/// answer for rewards times 1e-9 is the answer for the rewards.
#[derive(Debug, Clone, Copy)]
struct Units {
    /// The objective's unit: MILP objective x `objective` = gain.
    objective: f64,
}

/// s, or 1 when it is 0 (a candidate whose values are all 0).
fn positive(s: f64) -> f64 {
    if s > 0.0 && s.is_finite() { s } else { 1.0 }
}

/// The columns of a candidate that can gain.
#[derive(Debug, Clone, Copy)]
struct Gain {
    /// The candidate.
    r: usize,
    /// y_r, in the row's unit.
    y: ColumnId,
    /// z_r.
    z: ColumnId,
    /// M^b_r, in the row's unit.
    m_b: f64,
    /// The row's unit s_r.
    unit: f64,
    /// r's tolerance on its values, in the rewards' unit.
    tol: f64,
}

/// The gain columns of every candidate in the MILP.
type GainColumns = Vec<Gain>;

fn build(
    model: &RewardUncertainMdp,
    belief: &Belief,
    best: &[f64],
    optima: &CandidateOptima,
    big_m: BigM,
    z_kind: ColumnKind,
) -> Result<(LinearModel, OccupancyColumns, GainColumns, Units), PolicyQueryError> {
    let mdp = model.mdp();
    let psi = belief.probabilities();
    let mut lp = LinearModel::new(Sense::Maximise);
    let x = OccupancyColumns::add_to(mdp, &mut lp, None)?;
    let scales = crate::tolerance::candidate_scales(optima);
    let tolerance = |r: usize| crate::GAIN_TOLERANCE * scales[r];
    let rows: Vec<(usize, f64, f64)> = (0..model.num_candidates())
        .filter_map(|r| {
            let (m_a, m_b) = match big_m {
                BigM::Uniform(m) => (m.get(), m.get()),
                BigM::Tight => {
                    ((best[r] - optima.min_values()[r]).max(0.0), optima.max_values()[r] - best[r])
                }
            };
            (big_m != BigM::Tight || m_b > tolerance(r)).then_some((r, m_a, m_b))
        })
        .collect();
    let objective = positive(rows.iter().map(|&(r, _, _)| psi[r] * positive(scales[r])).fold(0.0, f64::max));
    let mut z_columns = Vec::new();
    for (r, m_a, m_b) in rows {
        let unit = positive(scales[r]);
        let (m_a, m_b, b_r) = (m_a / unit, m_b / unit, best[r] / unit);
        let y = lp.add_column(ColumnKind::Continuous, psi[r] * unit / objective, 0.0, m_b);
        let z = lp.add_column(z_kind, 0.0, 0.0, 1.0);
        let reward = model.rewards().reward(r);
        let mut terms: Vec<_> = x
            .iter()
            .filter(|&(p, _)| reward.values()[p] != 0.0)
            .map(|(p, c)| (c, -reward.values()[p] / unit))
            .collect();
        terms.push((y, 1.0));
        terms.push((z, m_a));
        lp.add_row(f64::NEG_INFINITY, m_a - b_r, &terms);
        lp.add_row(f64::NEG_INFINITY, 0.0, &[(y, 1.0), (z, -m_b)]);
        z_columns.push(Gain { r, y, z, m_b, unit, tol: tolerance(r) });
    }
    Ok((lp, x, z_columns, Units { objective }))
}

/// Solves the MILP with HiGHS (from `start`, when given), where HiGHS is built (the `milp`
/// feature); otherwise an error naming the feature.
fn solve(
    lp: &LinearModel,
    options: &evoi_lp::SolverOptions,
    start: Option<&[f64]>,
) -> Result<evoi_lp::Outcome, PolicyQueryError> {
    #[cfg(feature = "milp")]
    {
        Ok(match start {
            None => lp.solve(options)?,
            Some(point) => lp.solve_from(options, point)?,
        })
    }
    #[cfg(not(feature = "milp"))]
    {
        let _ = (lp, options, start);
        Err(PolicyQueryError::FeatureOff { what: "the MILP (Eq. 7)", feature: "milp" })
    }
}

fn solve_step(
    model: &RewardUncertainMdp,
    belief: &Belief,
    best: &[f64],
    options: &GreedyOptions,
    step: usize,
    start: Option<&Policy>,
    (lp, x, z_columns, units): (LinearModel, OccupancyColumns, GainColumns, Units),
) -> Result<MilpStep, PolicyQueryError> {
    let (mdp, n) = (model.mdp(), model.num_candidates());
    let outcome = match start {
        None => solve(&lp, &options.solver, None)?,
        Some(policy) => {
            let occupancy = occupancy(mdp, policy)?;
            let values = model.rewards().values(&occupancy)?;
            let mut point = vec![0.0; lp.num_columns()];
            for (p, c) in x.iter() {
                point[c.index()] = occupancy.values()[p];
            }
            for &Gain { r, y, z, m_b, unit, .. } in &z_columns {
                if values[r] > best[r] {
                    point[z.index()] = 1.0;
                    point[y.index()] = ((values[r] - best[r]) / unit).min(m_b);
                }
            }
            solve(&lp, &options.solver, Some(&point))?
        }
    };
    // The bound in the rewards' unit.
    let dual_bound = outcome.dual_bound.map(|b| b * units.objective);
    let Some(primal) = outcome.primal.as_deref() else {
        return match start {
            Some(policy) => Ok(MilpStep {
                policy: policy.clone(),
                subset: CandidateSet::empty(n),
                status: outcome.status,
                dual_bound,
            }),
            None => Err(PolicyQueryError::Milp { step, status: outcome.status }),
        };
    };
    let occupancy = x.occupancy(primal);
    let values = model.rewards().values(&occupancy)?;
    let mut subset = CandidateSet::empty(n);
    for &Gain { r, z, tol, .. } in &z_columns {
        if primal[z.index()] > 0.5 && values[r] >= best[r] - tol {
            subset.insert(r);
        }
    }
    let policy = if subset.is_empty() {
        policy_from_occupancy(mdp, &occupancy)
    } else {
        subset_policy(model, belief.probabilities(), &subset)?
    };
    Ok(MilpStep { policy, subset, status: outcome.status, dual_bound })
}
