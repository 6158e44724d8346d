//! Upper bounds that certify greedy steps and queries: the cheap per-candidate bound, the LP
//! relaxation of the step MILP (Eq. 7) in closed form, and a bound on the optimal query's EPU.

use evoi_mdp::Policy;
use evoi_query::{CandidateOptima, Planner};

use crate::PolicyQueryError;

/// Upper bounds on the best gain of one greedy step, max over policies pi of
/// g(pi) = sum_r psi_r max(V_r^pi - b_r, 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepBounds {
    /// sum_r psi_r max(0, V*_r - b_r): every candidate gains its most on its own.
    pub cheap: f64,
    /// The LP relaxation of the step's MILP (Eq. 7 with the tight big-M): never above `cheap`.
    /// Not computed by the enumeration backend, whose steps are exact.
    pub lp: Option<f64>,
    /// The bound HiGHS proved for the MILP, when the MILP backend ran.
    pub milp: Option<f64>,
    /// The step's best gain itself, when subset enumeration proved it.
    pub exact: Option<f64>,
}

impl StepBounds {
    /// The tightest of the bounds.
    pub fn best(&self) -> f64 {
        [self.lp, self.milp, self.exact].into_iter().flatten().fold(self.cheap, f64::min)
    }
}

/// sum_r psi_r max(0, V*_r - b_r) for the candidates' best values `max`.
pub(crate) fn cheap_bound(weights: &[f64], max: &[f64], best: &[f64]) -> f64 {
    weights
        .iter()
        .zip(max)
        .zip(best)
        .map(|((w, m), b)| if *w > 0.0 { w * (m - b).max(0.0) } else { 0.0 })
        .sum()
}

/// (upper - value) / |upper|, at least 0, and 0 when both are 0: how far `value` may lie below
/// the best possible.
pub fn relative_gap(upper: f64, value: f64) -> f64 {
    let gap = (upper - value).max(0.0);
    if gap == 0.0 { 0.0 } else { gap / upper.abs().max(value.abs()) }
}

/// The step bounds for the baseline `best` (b_r), and the policy that attains the LP bound.
///
/// With M^a_r = b_r - min_r and M^b_r = max_r - b_r (min_r, max_r the range of V_r over all
/// policies), the relaxed constraints y_r <= M^b_r z_r and y_r <= V_r(x) - b_r + M^a_r (1 - z_r)
/// meet at z_r = (V_r - min_r) / (max_r - min_r), so the relaxation is
/// max_x sum_r c_r (V_r(x) - min_r) with c_r = psi_r (max_r - b_r) / (max_r - min_r) over the
/// candidates that can gain (max_r > b_r): one exact solve of the c-weighted reward.
pub(crate) fn step_bounds(
    weights: &[f64],
    optima: &CandidateOptima,
    best: &[f64],
    planner: &mut Planner<'_>,
) -> Result<(StepBounds, Policy), PolicyQueryError> {
    let (max, min) = (optima.max_values(), optima.min_values());
    let cheap = cheap_bound(weights, max, best);
    let mut offset = 0.0;
    let mut c = vec![0.0; weights.len()];
    for r in 0..weights.len() {
        let room = max[r] - best[r];
        if weights[r] > 0.0 && room > 0.0 {
            c[r] = weights[r] * room / (max[r] - min[r]);
            offset += c[r] * min[r];
        }
    }
    let lp = (planner.solve(&c)? - offset).max(0.0).min(cheap);
    Ok((StepBounds { cheap, lp: Some(lp), milp: None, exact: None }, planner.solution().policy.clone()))
}

/// An upper bound on the EUS (so on the EPU, for the noiseless operator) of every query of at
/// most `k` policies, from a query `S` and the best gain U(S) of adding one more policy to it:
/// EUS is monotone and submodular in the set of policies, so for the optimal query O,
/// EUS(O) <= EUS(S u O) <= EUS(S) + sum_{o in O} gain(o | S) <= EUS(S) + k U(S).
pub fn submodular_bound(eus_of_s: f64, k: usize, step_bound: f64) -> f64 {
    eus_of_s + k as f64 * step_bound
}
