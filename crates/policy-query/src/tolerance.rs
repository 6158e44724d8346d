//! Tolerances relative to the quantity they compare: candidate r's values against
//! [`GAIN_TOLERANCE`] times r's own value scale (not the largest of any candidate, which would
//! drown a candidate of small rewards beside one of huge rewards), and gains against
//! [`GAIN_TOLERANCE`] times their own size, above a rounding floor.

use evoi_query::CandidateOptima;

use crate::GAIN_TOLERANCE;

/// A rounding floor for gains, relative to sum_r psi_r scale_r (far above the round-off of a
/// sum of values, far below any gain worth an option).
const GAIN_FLOOR: f64 = 1e-12;

/// The tolerances of one query's construction.
#[derive(Debug, Clone)]
pub(crate) struct Tolerances {
    /// GAIN_TOLERANCE * scale_r, for each candidate.
    values: Vec<f64>,
    /// GAIN_FLOOR * sum_r psi_r scale_r.
    floor: f64,
}

/// scale_r = max over policies of |V_r|, from each candidate's range of values.
pub(crate) fn candidate_scales(optima: &CandidateOptima) -> Vec<f64> {
    optima.max_values().iter().zip(optima.min_values()).map(|(hi, lo)| hi.abs().max(lo.abs())).collect()
}

impl Tolerances {
    /// From each candidate's value scale and the belief's weights.
    pub(crate) fn new(scales: &[f64], weights: &[f64]) -> Self {
        Self {
            values: scales.iter().map(|s| GAIN_TOLERANCE * s).collect(),
            floor: GAIN_FLOOR * scales.iter().zip(weights).map(|(s, w)| s * w).sum::<f64>(),
        }
    }

    /// Candidate r's tolerance on its values.
    pub(crate) fn value(&self, r: usize) -> f64 {
        self.values[r]
    }

    /// The tolerance on a gain (or bound) of size `g`: two gains within it are tied.
    pub(crate) fn gain(&self, g: f64) -> f64 {
        GAIN_TOLERANCE * g.abs() + self.floor
    }

    /// Whether `values` serve some candidate of positive weight better than `best` beyond
    /// that candidate's tolerance: an option worth adding.
    pub(crate) fn improves(&self, weights: &[f64], values: &[f64], best: &[f64]) -> bool {
        (0..weights.len()).any(|r| weights[r] > 0.0 && values[r] > best[r] + self.values[r])
    }

    /// Whether a policy could still improve some candidate beyond its tolerance, given each
    /// candidate's best value `max` and `bound`, an upper bound on the step's gain: no, when
    /// no candidate of weight has room beyond its tolerance, or when the bound is below the
    /// least gain such an improvement would bring (psi_r times r's tolerance).
    pub(crate) fn can_improve(&self, weights: &[f64], max: &[f64], best: &[f64], bound: f64) -> bool {
        let least = (0..weights.len())
            .filter(|&r| weights[r] > 0.0 && max[r] > best[r] + self.values[r])
            .map(|r| weights[r] * self.values[r])
            .fold(f64::INFINITY, f64::min);
        least.is_finite() && bound > least
    }
}
