//! Response models: P(response j | candidate r) for every candidate, whatever the query type.

use evoi_mdp::lowest_near_max;

use crate::belief::BELIEF_TOLERANCE;
use crate::{QueryError, ValueMatrix};

/// P(response j | candidate r), n rows by m responses, each row a distribution.
///
/// Policy queries get theirs from an [`OperatorModel`]; trajectory queries build one from their
/// own likelihoods with [`ResponseModel::from_likelihoods`]. The query math does not care which.
#[derive(Debug, Clone, PartialEq)]
pub struct ResponseModel {
    n: usize,
    m: usize,
    /// Row-major `likelihood[r * m + j]`.
    likelihood: Vec<f64>,
}

impl ResponseModel {
    /// A model from row-major likelihoods, `likelihood[r * m + j] = P(j | r)`; each row must be a
    /// distribution (within 1e-9).
    pub fn from_likelihoods(n: usize, m: usize, likelihood: Vec<f64>) -> Result<Self, QueryError> {
        if m == 0 {
            return Err(QueryError::EmptyQuery);
        }
        if likelihood.len() != n * m {
            return Err(QueryError::Dimension {
                what: "likelihood length",
                got: likelihood.len(),
                expected: n * m,
            });
        }
        for r in 0..n {
            let row = &likelihood[r * m..(r + 1) * m];
            if let Some(j) = row.iter().position(|p| !(p.is_finite() && *p >= 0.0)) {
                return Err(QueryError::BadProbability {
                    context: format!("P(response {j} | candidate {r})"),
                    value: row[j],
                });
            }
            let sum: f64 = row.iter().sum();
            if (sum - 1.0).abs() > BELIEF_TOLERANCE {
                return Err(QueryError::NotNormalised {
                    context: format!("responses of candidate {r}"),
                    sum,
                });
            }
        }
        Ok(Self { n, m, likelihood })
    }

    /// Number of candidates n.
    pub fn num_candidates(&self) -> usize {
        self.n
    }

    /// Number of responses (k, plus one with a "no preference" answer).
    pub fn num_responses(&self) -> usize {
        self.m
    }

    /// P(response j | candidate r).
    #[inline]
    pub fn likelihood(&self, r: usize, j: usize) -> f64 {
        self.likelihood[r * self.m + j]
    }

    /// P(. | candidate r).
    pub fn row(&self, r: usize) -> &[f64] {
        &self.likelihood[r * self.m..(r + 1) * self.m]
    }
}

/// How the operator picks among k options given her score of each: her value of a policy, or
/// minus a trajectory's expected distance from her own.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rationality {
    /// The highest value, ties to the lowest index (the paper's model). Values within
    /// [`evoi_mdp::TIE_TOLERANCE`] (relative) of the best count as tied.
    Noiseless,
    /// P(j | r) proportional to exp(beta * score_rj) (for policies, exp(beta * V_r^j)); as beta
    /// grows this tends to the noiseless model wherever the best option is unique.
    Boltzmann {
        /// Rationality, >= 0 (0: uniformly random answers).
        beta: f64,
    },
}

/// The operator's answer model, for policy and trajectory queries alike.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatorModel {
    rationality: Rationality,
    no_preference: Option<f64>,
}

impl OperatorModel {
    /// The paper's noiseless operator.
    pub fn noiseless() -> Self {
        Self { rationality: Rationality::Noiseless, no_preference: None }
    }

    /// A Boltzmann-rational operator with rationality `beta >= 0`.
    pub fn boltzmann(beta: f64) -> Result<Self, QueryError> {
        if !(beta.is_finite() && beta >= 0.0) {
            return Err(QueryError::BadParameter { what: "beta", value: beta });
        }
        Ok(Self { rationality: Rationality::Boltzmann { beta }, no_preference: None })
    }

    /// Adds a "no preference" answer (response index k): the operator gives it whenever her
    /// best and second-best options differ in value by at most `threshold`, and otherwise
    /// answers as before.
    pub fn with_no_preference(mut self, threshold: f64) -> Result<Self, QueryError> {
        if !(threshold.is_finite() && threshold >= 0.0) {
            return Err(QueryError::BadParameter { what: "no-preference threshold", value: threshold });
        }
        self.no_preference = Some(threshold);
        Ok(self)
    }

    /// The rationality.
    pub fn rationality(&self) -> Rationality {
        self.rationality
    }

    /// The "no preference" threshold, if the model has that answer.
    pub fn no_preference(&self) -> Option<f64> {
        self.no_preference
    }

    /// Whether the model has a "no preference" answer.
    pub fn has_no_preference(&self) -> bool {
        self.no_preference.is_some()
    }

    /// The same rationality without the "about equal" answer: how the operator picks once she
    /// picks.
    pub(crate) fn choice_only(&self) -> Self {
        Self { rationality: self.rationality, no_preference: None }
    }

    /// Whether a candidate with these scores of the options answers "about equal" (her two best
    /// are within the threshold), as [`OperatorModel::responses`] decides it.
    pub(crate) fn answers_about_equal(&self, scores: &[f64]) -> bool {
        self.no_preference.is_some_and(|threshold| scores.len() >= 2 && top_two_gap(scores) <= threshold)
    }

    /// P(j | r) for a policy query whose values are `values`.
    pub fn responses(&self, values: &ValueMatrix) -> ResponseModel {
        let (n, k) = (values.num_candidates(), values.num_options());
        self.responses_to(n, k, |r| values.row(r))
    }

    /// P(j | r) for any query from each candidate's scores of its k options (row-major
    /// `scores[r * k + j]`, higher is better): a policy's value, or minus a trajectory's expected
    /// distance.
    pub fn responses_from_scores(
        &self,
        n: usize,
        k: usize,
        scores: &[f64],
    ) -> Result<ResponseModel, QueryError> {
        if k == 0 {
            return Err(QueryError::EmptyQuery);
        }
        if scores.len() != n * k {
            return Err(QueryError::Dimension { what: "score count", got: scores.len(), expected: n * k });
        }
        if let Some(&v) = scores.iter().find(|v| !v.is_finite()) {
            return Err(QueryError::NotFinite { what: "option score", value: v });
        }
        Ok(self.responses_to(n, k, |r| &scores[r * k..(r + 1) * k]))
    }

    fn responses_to<'s>(&self, n: usize, k: usize, row: impl Fn(usize) -> &'s [f64]) -> ResponseModel {
        let m = k + usize::from(self.no_preference.is_some());
        let mut likelihood = vec![0.0; n * m];
        for r in 0..n {
            let row = row(r);
            let out = &mut likelihood[r * m..(r + 1) * m];
            if self.answers_about_equal(row) {
                out[k] = 1.0;
                continue;
            }
            match self.rationality {
                Rationality::Noiseless => out[best_option(row)] = 1.0,
                Rationality::Boltzmann { beta } => boltzmann_row(row, beta, &mut out[..k]),
            }
        }
        ResponseModel { n, m, likelihood }
    }
}

/// out\[j\] = exp(beta s_j) / sum_i exp(beta s_i), computed stably (shifted by the largest score).
pub fn boltzmann_row(scores: &[f64], beta: f64, out: &mut [f64]) {
    let max = scores.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let weights: Vec<f64> = scores.iter().map(|&v| (beta * (v - max)).exp()).collect();
    let total: f64 = weights.iter().sum();
    for (o, w) in out.iter_mut().zip(weights) {
        *o = w / total;
    }
}

/// The option a noiseless operator picks: highest value, ties to the lowest index. Two values tie
/// when they differ by at most 1e-9 of the row's largest magnitude, so the choice does not change
/// when every value is scaled by the same positive factor.
pub fn best_option(values: &[f64]) -> usize {
    let scale = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    lowest_near_max(values, scale)
}

fn top_two_gap(values: &[f64]) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(|a, b| b.total_cmp(a));
    sorted[0] - sorted[1]
}
