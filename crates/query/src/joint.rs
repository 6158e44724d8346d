//! A belief over pairs (candidate reward, operator rationality beta), for an operator whose beta
//! nobody knows: beta ranges over a grid with a prior, and every answer updates the pairs
//! exactly by Bayes' rule.
//!
//! The robot's answer model is then the mixture P(j | r) = sum_g b(g | r) P_g(j | r), where
//! b(g | r) is the belief's conditional over the grid given candidate r and P_g the Boltzmann
//! operator of the grid's beta g. The candidates' marginal after an answer is Bayes' rule under
//! that mixture, so a question is scored by the mixture's EPU as by any response model. Beta is
//! in the units of the options' scores: per unit of plan value, or per step of expected distance
//! for paths ([`BetaGrid::scale_free`] builds a grid relative to a spread of the scores).

use crate::{Belief, OperatorModel, QueryError, Ranking, ResponseModel};

/// The most points a grid of beta values may have.
pub const MAX_BETA_POINTS: usize = 64;

/// Beta values, ascending and distinct, each finite and >= 0, with prior probabilities.
#[derive(Debug, Clone, PartialEq)]
pub struct BetaGrid {
    betas: Vec<f64>,
    prior: Vec<f64>,
}

impl BetaGrid {
    /// The grid `betas` (ascending, distinct, finite, >= 0; 1 to [`MAX_BETA_POINTS`] of them)
    /// with the prior `prior` (a distribution, within 1e-9).
    pub fn new(betas: Vec<f64>, prior: Vec<f64>) -> Result<Self, QueryError> {
        if betas.is_empty() || betas.len() > MAX_BETA_POINTS {
            return Err(QueryError::GridPoints { got: betas.len(), max: MAX_BETA_POINTS });
        }
        if prior.len() != betas.len() {
            return Err(QueryError::Dimension {
                what: "beta prior",
                got: prior.len(),
                expected: betas.len(),
            });
        }
        if let Some(&b) = betas.iter().find(|b| !(b.is_finite() && **b >= 0.0)) {
            return Err(QueryError::BadParameter { what: "beta", value: b });
        }
        if let Some(w) = betas.windows(2).find(|w| w[0] >= w[1]) {
            return Err(QueryError::BadParameter { what: "beta grid (ascending and distinct)", value: w[1] });
        }
        let prior = Belief::new(prior)?.probabilities().to_vec();
        Ok(Self { betas, prior })
    }

    /// One point: the operator's beta is known (every answer then reads as under
    /// [`OperatorModel::boltzmann`], bit for bit).
    pub fn known(beta: f64) -> Result<Self, QueryError> {
        Self::new(vec![beta], vec![1.0])
    }

    /// `points` values from `lowest` to `highest` (both > 0) evenly spaced in log beta, with a
    /// uniform prior.
    pub fn log_spaced(lowest: f64, highest: f64, points: usize) -> Result<Self, QueryError> {
        for value in [lowest, highest] {
            if !(value.is_finite() && value > 0.0) {
                return Err(QueryError::BadParameter { what: "beta grid end", value });
            }
        }
        if points == 0 || points > MAX_BETA_POINTS {
            return Err(QueryError::GridPoints { got: points, max: MAX_BETA_POINTS });
        }
        if (points == 1) != (lowest == highest) {
            // One point needs equal ends, and more points distinct ones.
            return Err(QueryError::BadParameter {
                what: "beta grid end (one point: equal ends)",
                value: highest,
            });
        }
        let step = if points == 1 { 0.0 } else { (highest / lowest).ln() / (points - 1) as f64 };
        let mut betas: Vec<f64> = (0..points).map(|i| lowest * (step * i as f64).exp()).collect();
        // The ends exactly as given.
        betas[0] = lowest;
        betas[points - 1] = highest;
        Self::new(betas, vec![1.0 / points as f64; points])
    }

    /// The log-spaced grid of `points` values from `lowest / spread` to `highest / spread`: beta
    /// relative to a spread of the scores (for plans, for example, the largest range of a
    /// candidate's values), so that beta times a difference of scores means the same on every
    /// model. A beta of 1 here is an operator for whom options a whole spread apart differ by a
    /// factor e in probability.
    pub fn scale_free(lowest: f64, highest: f64, points: usize, spread: f64) -> Result<Self, QueryError> {
        if !(spread.is_finite() && spread > 0.0) {
            return Err(QueryError::BadParameter { what: "score spread", value: spread });
        }
        Self::log_spaced(lowest / spread, highest / spread, points)
    }

    /// The beta values, ascending.
    pub fn betas(&self) -> &[f64] {
        &self.betas
    }

    /// Their prior probabilities.
    pub fn prior(&self) -> &[f64] {
        &self.prior
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        self.betas.len()
    }

    /// Whether it has no points (never: a grid has at least one).
    pub fn is_empty(&self) -> bool {
        self.betas.is_empty()
    }
}

/// A distribution over (candidate r, grid point g), `joint[r * G + g]`.
///
/// **Invariant:** n >= 1 candidates, every entry finite and >= 0, summing to 1 within 1e-9.
#[derive(Debug, Clone, PartialEq)]
pub struct JointBelief {
    grid: BetaGrid,
    joint: Vec<f64>,
}

impl JointBelief {
    /// The candidates' belief and the grid's prior, independent: psi_r times prior_g.
    pub fn independent(candidates: &Belief, grid: BetaGrid) -> Self {
        let joint = candidates
            .probabilities()
            .iter()
            .flat_map(|&psi| grid.prior.iter().map(move |&p| psi * p))
            .collect();
        Self { grid, joint }
    }

    /// The grid.
    pub fn grid(&self) -> &BetaGrid {
        &self.grid
    }

    /// The number of candidates n.
    pub fn num_candidates(&self) -> usize {
        self.joint.len() / self.grid.len()
    }

    /// P(r, g), candidate by candidate (`[r * G + g]`).
    pub fn probabilities(&self) -> &[f64] {
        &self.joint
    }

    /// The candidates' marginal, sum_g P(r, g): the belief the robot plans for.
    pub fn candidates(&self) -> Belief {
        Belief::from_normalised(self.joint.chunks(self.grid.len()).map(|row| row.iter().sum()).collect())
    }

    /// The grid's marginal, sum_r P(r, g): what the answers say of the operator's beta.
    pub fn betas(&self) -> Vec<f64> {
        let g = self.grid.len();
        (0..g).map(|i| self.joint.iter().skip(i).step_by(g).sum()).collect()
    }

    /// The operator of grid point `g`, with "about equal" within `about_equal` when given.
    fn operator(&self, g: usize, about_equal: Option<f64>) -> Result<OperatorModel, QueryError> {
        let operator = OperatorModel::boltzmann(self.grid.betas[g])?;
        about_equal.map_or(Ok(operator), |t| operator.with_no_preference(t))
    }

    /// Each grid point's response model of a query scored `scores[r * k + j]`.
    fn grid_responses(
        &self,
        k: usize,
        scores: &[f64],
        about_equal: Option<f64>,
    ) -> Result<Vec<ResponseModel>, QueryError> {
        let n = self.num_candidates();
        (0..self.grid.len())
            .map(|g| self.operator(g, about_equal)?.responses_from_scores(n, k, scores))
            .collect()
    }

    /// b(g | r): the grid's conditional given candidate r; the grid's prior for a candidate of
    /// no weight (whose answers then still form a distribution).
    fn conditional(&self, r: usize) -> Vec<f64> {
        let row = &self.joint[r * self.grid.len()..(r + 1) * self.grid.len()];
        let total: f64 = row.iter().sum();
        if total > 0.0 { row.iter().map(|&p| p / total).collect() } else { self.grid.prior.clone() }
    }

    /// The mixture response model of a query whose options candidate r scores
    /// `scores[r * k + j]`: P(j | r) = sum_g b(g | r) P_g(j | r), with the "about equal"
    /// answer last when `about_equal` is given.
    pub fn responses(
        &self,
        k: usize,
        scores: &[f64],
        about_equal: Option<f64>,
    ) -> Result<ResponseModel, QueryError> {
        let n = self.num_candidates();
        let models = self.grid_responses(k, scores, about_equal)?;
        let m = models[0].num_responses();
        let mut likelihood = vec![0.0; n * m];
        for r in 0..n {
            let b = self.conditional(r);
            let out = &mut likelihood[r * m..(r + 1) * m];
            for (model, &weight) in models.iter().zip(&b) {
                for (o, &p) in out.iter_mut().zip(model.row(r)) {
                    *o += weight * p;
                }
            }
        }
        ResponseModel::from_likelihoods(n, m, likelihood)
    }

    /// The belief after an answer whose probability under candidate r and grid point g is
    /// `likelihood[r * G + g]`: P'(r, g) proportional to P(r, g) likelihood(r, g), summed
    /// candidate by candidate, grid point by grid point. `None` when no pair with weight gives
    /// the answer.
    pub fn posterior(&self, likelihood: &[f64]) -> Result<Option<Self>, QueryError> {
        if likelihood.len() != self.joint.len() {
            return Err(QueryError::Dimension {
                what: "joint likelihoods",
                got: likelihood.len(),
                expected: self.joint.len(),
            });
        }
        if let Some(i) = likelihood.iter().position(|l| !(l.is_finite() && *l >= 0.0)) {
            return Err(QueryError::BadProbability {
                context: format!("P(answer | pair {i})"),
                value: likelihood[i],
            });
        }
        let weights: Vec<f64> = self.joint.iter().zip(likelihood).map(|(&p, &l)| p * l).collect();
        let total: f64 = weights.iter().sum();
        Ok((total > 0.0).then(|| Self {
            grid: self.grid.clone(),
            joint: weights.into_iter().map(|w| w / total).collect(),
        }))
    }

    /// P(answer j | r, g) for every pair, of a query scored `scores[r * k + j]` (j = k: "about
    /// equal", when `about_equal` is given), for [`JointBelief::posterior`].
    pub fn choice_likelihoods(
        &self,
        k: usize,
        scores: &[f64],
        about_equal: Option<f64>,
        j: usize,
    ) -> Result<Vec<f64>, QueryError> {
        let n = self.num_candidates();
        let models = self.grid_responses(k, scores, about_equal)?;
        if j >= models[0].num_responses() {
            return Err(QueryError::Dimension {
                what: "response index",
                got: j,
                expected: models[0].num_responses(),
            });
        }
        Ok((0..n).flat_map(|r| models.iter().map(move |m| m.likelihood(r, j))).collect())
    }

    /// P(ranking | r, g) for every pair ([`OperatorModel::ranking_likelihood`] of each grid
    /// point's operator), for [`JointBelief::posterior`].
    pub fn ranking_likelihoods(
        &self,
        scores: &[f64],
        ranking: &Ranking,
        about_equal: Option<f64>,
    ) -> Result<Vec<f64>, QueryError> {
        let (n, k) = (self.num_candidates(), ranking.len());
        if scores.len() != n * k {
            return Err(QueryError::Dimension { what: "score count", got: scores.len(), expected: n * k });
        }
        let operators: Vec<OperatorModel> =
            (0..self.grid.len()).map(|g| self.operator(g, about_equal)).collect::<Result<_, _>>()?;
        let mut out = Vec::with_capacity(n * operators.len());
        for r in 0..n {
            for operator in &operators {
                out.push(operator.ranking_likelihood(&scores[r * k..(r + 1) * k], ranking)?);
            }
        }
        Ok(out)
    }
}
