//! Ranked answers: the operator orders all k options, best first, and the robot reads the
//! order by the Plackett-Luce rule over its choice model.
//!
//! P(ranking | r) is the product, position by position, of the probability that the operator's
//! choice among the options not yet ranked is the one ranked there: under a Boltzmann operator
//! that is Plackett-Luce over the same utilities `beta * score`, and under the noiseless one it
//! is 1 for the order by score (ties to the lower option) and 0 for every other. An operator
//! who answers "about equal" when her two best options are within the threshold ranks only
//! when they are not (the ranking's probability is 0 for a candidate who would have said
//! "about equal"). The first position alone is the choice model, so a ranking refines a
//! choice: it is never less informative. Exact for k <= [`MAX_RANKED_OPTIONS`] (all k! orders
//! are scored).

use evoi_mdp::lowest_near_max;

use crate::{OperatorModel, QueryError, Rationality, ResponseModel};

/// The most options a ranking may order: 5 (120 orders), so that its EPU, which replans for
/// every order, stays exact at a few hundred solves.
pub const MAX_RANKED_OPTIONS: usize = 5;

/// An order of the k options of a question, best first (0-based option indices).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Ranking {
    order: [u8; MAX_RANKED_OPTIONS],
    len: u8,
}

impl Ranking {
    /// The ranking `order` of k options: each of 0..k exactly once, best first.
    pub fn new(order: &[usize], k: usize) -> Result<Self, QueryError> {
        if k > MAX_RANKED_OPTIONS {
            return Err(QueryError::TooManyToRank { k, max: MAX_RANKED_OPTIONS });
        }
        let mut seen = [false; MAX_RANKED_OPTIONS];
        if order.len() != k || order.iter().any(|&j| j >= k || std::mem::replace(&mut seen[j], true)) {
            return Err(QueryError::NotARanking { k, given: order.to_vec() });
        }
        let mut out = [0; MAX_RANKED_OPTIONS];
        for (o, &j) in out.iter_mut().zip(order) {
            *o = j as u8;
        }
        Ok(Self { order: out, len: k as u8 })
    }

    /// The options, best first (0-based).
    pub fn order(&self) -> impl ExactSizeIterator<Item = usize> + '_ {
        self.order[..self.len()].iter().map(|&j| usize::from(j))
    }

    /// The number of options k it orders.
    pub fn len(&self) -> usize {
        usize::from(self.len)
    }

    /// Whether it orders no options (only the ranking of a question of none).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Its position among the k! orders of k options in lexicographic order (the response
    /// index of [`OperatorModel::ranked_responses`]).
    pub fn index(&self) -> usize {
        let k = self.len();
        let mut index = 0;
        for i in 0..k {
            let smaller_later = self.order[i + 1..k].iter().filter(|&&b| b < self.order[i]).count();
            index = index * (k - i) + smaller_later;
        }
        index
    }

    /// Every order of k options, in lexicographic order (position i is the ranking of index i).
    pub fn all(k: usize) -> Result<Vec<Ranking>, QueryError> {
        if k > MAX_RANKED_OPTIONS {
            return Err(QueryError::TooManyToRank { k, max: MAX_RANKED_OPTIONS });
        }
        let mut out = Vec::new();
        let mut order: Vec<usize> = (0..k).collect();
        loop {
            out.push(Ranking::new(&order, k)?);
            // The next permutation in lexicographic order, if any.
            let Some(i) = (1..k).rev().find(|&i| order[i - 1] < order[i]) else { break };
            let j = (i..k).rev().find(|&j| order[j] > order[i - 1]).unwrap_or(i);
            order.swap(i - 1, j);
            order[i..].reverse();
        }
        Ok(out)
    }
}

impl OperatorModel {
    /// P(ranking | a candidate whose scores of the k options are `scores`): the product over
    /// positions of the choice model's probability of the option ranked there among the options
    /// not ranked before it; 0 when the candidate would answer "about equal". Needs
    /// k <= [`MAX_RANKED_OPTIONS`].
    pub fn ranking_likelihood(&self, scores: &[f64], ranking: &Ranking) -> Result<f64, QueryError> {
        self.check_ranks(scores.len())?;
        if ranking.len() != scores.len() {
            return Err(QueryError::Dimension {
                what: "ranked options",
                got: ranking.len(),
                expected: scores.len(),
            });
        }
        if let Some(&v) = scores.iter().find(|v| !v.is_finite()) {
            return Err(QueryError::NotFinite { what: "option score", value: v });
        }
        self.ranking_probability(scores, ranking)
    }

    /// P(ranking | r) for every candidate r, from row-major scores (`scores[r * k + j]`).
    pub fn ranking_likelihoods(
        &self,
        n: usize,
        scores: &[f64],
        ranking: &Ranking,
    ) -> Result<Vec<f64>, QueryError> {
        let k = ranking.len();
        if scores.len() != n * k {
            return Err(QueryError::Dimension { what: "score count", got: scores.len(), expected: n * k });
        }
        (0..n).map(|r| self.ranking_likelihood(&scores[r * k..(r + 1) * k], ranking)).collect()
    }

    /// The response model whose responses are the k! rankings of k options ([`Ranking::all`]
    /// order), then "about equal" when the model has it, for the EPU of a question answered by
    /// ranking (`epu` replans for each).
    pub fn ranked_responses(&self, n: usize, k: usize, scores: &[f64]) -> Result<ResponseModel, QueryError> {
        self.check_ranks(k)?;
        if scores.len() != n * k {
            return Err(QueryError::Dimension { what: "score count", got: scores.len(), expected: n * k });
        }
        let rankings = Ranking::all(k)?;
        let choice = self.responses_from_scores(n, k, scores)?;
        let m = rankings.len() + usize::from(choice.num_responses() > k);
        let mut likelihood = Vec::with_capacity(n * m);
        for r in 0..n {
            let row = &scores[r * k..(r + 1) * k];
            for ranking in &rankings {
                likelihood.push(self.ranking_likelihood(row, ranking)?);
            }
            if m > rankings.len() {
                likelihood.push(choice.likelihood(r, k));
            }
        }
        ResponseModel::from_likelihoods(n, m, likelihood)
    }

    /// Whether this operator can rank k options: k <= [`MAX_RANKED_OPTIONS`].
    pub fn check_ranks(&self, k: usize) -> Result<(), QueryError> {
        if k > MAX_RANKED_OPTIONS {
            return Err(QueryError::TooManyToRank { k, max: MAX_RANKED_OPTIONS });
        }
        Ok(())
    }

    /// The product of the choice probabilities, position by position (scores checked), after
    /// the operator's decision not to answer "about equal".
    fn ranking_probability(&self, scores: &[f64], ranking: &Ranking) -> Result<f64, QueryError> {
        if self.answers_about_equal(scores) {
            return Ok(0.0);
        }
        let choose = self.choice_only();
        // A noiseless operator's ties are within the tolerance of the whole row's scale at every
        // position (as her choice's are at the first), so her order is the row's order by value.
        let scale = scores.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let mut remaining: Vec<usize> = (0..scores.len()).collect();
        let mut probability = 1.0;
        for ranked in ranking.order() {
            let sub: Vec<f64> = remaining.iter().map(|&j| scores[j]).collect();
            // A ranking orders each option once (`Ranking::new`), so it is among the remaining.
            let Some(at) = remaining.iter().position(|&j| j == ranked) else {
                return Err(QueryError::NotARanking { k: scores.len(), given: ranking.order().collect() });
            };
            probability *= match choose.rationality() {
                Rationality::Noiseless => f64::from(u8::from(lowest_near_max(&sub, scale) == at)),
                Rationality::Boltzmann { .. } => {
                    choose.responses_from_scores(1, sub.len(), &sub)?.likelihood(0, at)
                }
            };
            remaining.remove(at);
        }
        Ok(probability)
    }
}
