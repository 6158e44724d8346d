//! Beliefs psi over the n reward candidates.

use crate::QueryError;

/// Tolerance on a belief summing to one.
pub const BELIEF_TOLERANCE: f64 = 1e-9;

/// A probability distribution over the n reward candidates.
///
/// **Invariant:** non-empty, every entry finite and >= 0, summing to 1 within 1e-9.
#[derive(Debug, Clone, PartialEq)]
pub struct Belief {
    probabilities: Vec<f64>,
}

impl Belief {
    /// A belief from probabilities that already sum to one (within 1e-9).
    pub fn new(probabilities: Vec<f64>) -> Result<Self, QueryError> {
        check_entries(&probabilities)?;
        let sum: f64 = probabilities.iter().sum();
        if (sum - 1.0).abs() > BELIEF_TOLERANCE {
            return Err(QueryError::NotNormalised { context: "belief".into(), sum });
        }
        Ok(Self { probabilities })
    }

    /// A belief proportional to non-negative weights (not all zero).
    pub fn from_weights(weights: Vec<f64>) -> Result<Self, QueryError> {
        check_entries(&weights)?;
        let sum: f64 = weights.iter().sum();
        if sum <= 0.0 {
            return Err(QueryError::ZeroBelief);
        }
        if !sum.is_finite() {
            return Err(QueryError::BadProbability { context: "sum of belief weights".into(), value: sum });
        }
        Ok(Self { probabilities: weights.into_iter().map(|w| w / sum).collect() })
    }

    /// A belief from weights as a person or a program gives them: kept as they are, bit for
    /// bit, when they already sum to one (within 1e-9), so that a belief read back is the belief
    /// written; otherwise normalised ([`Belief::from_weights`]). The command line's `--belief`
    /// and Python's `belief=` read beliefs this way.
    pub fn given(weights: Vec<f64>) -> Result<Self, QueryError> {
        check_entries(&weights)?;
        let sum: f64 = weights.iter().sum();
        if (sum - 1.0).abs() <= BELIEF_TOLERANCE {
            return Ok(Self { probabilities: weights });
        }
        Self::from_weights(weights)
    }

    /// The uniform belief over `n >= 1` candidates.
    pub fn uniform(n: usize) -> Result<Self, QueryError> {
        if n == 0 {
            return Err(QueryError::EmptyBelief);
        }
        Ok(Self { probabilities: vec![1.0 / n as f64; n] })
    }

    /// psi_r for every candidate r.
    pub fn probabilities(&self) -> &[f64] {
        &self.probabilities
    }

    /// Number of candidates n.
    pub fn len(&self) -> usize {
        self.probabilities.len()
    }

    /// Always false: a belief has at least one candidate.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Candidates with positive probability.
    pub fn support(&self) -> impl Iterator<Item = usize> + '_ {
        self.probabilities.iter().enumerate().filter(|(_, p)| **p > 0.0).map(|(r, _)| r)
    }

    /// The belief restricted to the candidates where `keep` holds, renormalised; `None` if
    /// they carry no mass.
    pub fn condition(&self, keep: impl Fn(usize) -> bool) -> Option<Self> {
        let weights: Vec<f64> =
            self.probabilities.iter().enumerate().map(|(r, &p)| if keep(r) { p } else { 0.0 }).collect();
        Self::from_weights(weights).ok()
    }

    /// The `top` most likely candidates (ties by index) with the belief's support, effective
    /// sample size and entropy: a belief over many candidates in a few numbers. O(n + top log
    /// top) time.
    pub fn summary(&self, top: usize) -> BeliefSummary {
        let p = &self.probabilities;
        let order = |a: &usize, b: &usize| p[*b].total_cmp(&p[*a]).then(a.cmp(b));
        let mut most: Vec<usize> = self.support().collect();
        let support = most.len();
        if top == 0 {
            most.clear();
        } else if most.len() > top {
            most.select_nth_unstable_by(top - 1, order);
            most.truncate(top);
        }
        most.sort_by(order);
        let squares: f64 = p.iter().map(|x| x * x).sum();
        let entropy = -p.iter().filter(|x| **x > 0.0).map(|x| x * x.ln()).sum::<f64>();
        BeliefSummary {
            top: most.into_iter().map(|r| (r, p[r])).collect(),
            support,
            effective_size: 1.0 / squares,
            entropy: entropy.max(0.0),
        }
    }

    /// Wraps probabilities known to be valid (crate-internal: posteriors).
    pub(crate) fn from_normalised(probabilities: Vec<f64>) -> Self {
        Self { probabilities }
    }
}

/// A belief in a few numbers ([`Belief::summary`]).
#[derive(Debug, Clone, PartialEq)]
pub struct BeliefSummary {
    /// The most likely candidates and their probabilities, most likely first.
    pub top: Vec<(usize, f64)>,
    /// Candidates with positive probability.
    pub support: usize,
    /// The effective sample size 1 / sum_r psi_r^2: n for a uniform belief over n, 1 for a
    /// certain one.
    pub effective_size: f64,
    /// The entropy -sum_r psi_r ln psi_r, in nats: ln n for a uniform belief over n.
    pub entropy: f64,
}

fn check_entries(values: &[f64]) -> Result<(), QueryError> {
    if values.is_empty() {
        return Err(QueryError::EmptyBelief);
    }
    match values.iter().position(|p| !(p.is_finite() && *p >= 0.0)) {
        Some(r) => {
            Err(QueryError::BadProbability { context: format!("belief of candidate {r}"), value: values[r] })
        }
        None => Ok(()),
    }
}
