//! Posteriors (Eq. 4), EUS (Eq. 2), EPU (Eq. 1), EVOI and the conditional entropy of Eq. 8.

use crate::uncertain::Planner;
use crate::{Belief, QueryError, ResponseModel, RewardUncertainMdp, ValueMatrix};

fn check_model(belief: &Belief, model: &ResponseModel) -> Result<(), QueryError> {
    if belief.len() == model.num_candidates() {
        Ok(())
    } else {
        Err(QueryError::Dimension {
            what: "response model candidates",
            got: model.num_candidates(),
            expected: belief.len(),
        })
    }
}

/// P(q -> j; psi) = sum_r psi_r P(j | r) for every response j.
pub fn response_probabilities(belief: &Belief, model: &ResponseModel) -> Result<Vec<f64>, QueryError> {
    check_model(belief, model)?;
    let mut p = vec![0.0; model.num_responses()];
    for (r, &psi) in belief.probabilities().iter().enumerate() {
        if psi > 0.0 {
            for (pj, l) in p.iter_mut().zip(model.row(r)) {
                *pj += psi * l;
            }
        }
    }
    Ok(p)
}

/// The posterior after response j (Eq. 4): psi'_r proportional to P(j | r) psi_r. A response of
/// zero probability has no posterior (`None`).
pub fn posterior(belief: &Belief, model: &ResponseModel, j: usize) -> Result<Option<Belief>, QueryError> {
    check_model(belief, model)?;
    if j >= model.num_responses() {
        return Err(QueryError::Dimension {
            what: "response index",
            got: j,
            expected: model.num_responses(),
        });
    }
    let likelihoods: Vec<f64> = (0..belief.len()).map(|r| model.likelihood(r, j)).collect();
    posterior_from(belief, &likelihoods)
}

/// The posterior after an answer whose probability under each candidate r is
/// `likelihoods[r]` (Eq. 4): psi'_r proportional to likelihoods\[r\] psi_r; `None` when no
/// candidate with weight gives it. [`posterior`] is this for response j of a model.
pub fn posterior_from(belief: &Belief, likelihoods: &[f64]) -> Result<Option<Belief>, QueryError> {
    if likelihoods.len() != belief.len() {
        return Err(QueryError::Dimension {
            what: "answer likelihoods",
            got: likelihoods.len(),
            expected: belief.len(),
        });
    }
    if let Some(r) = likelihoods.iter().position(|l| !(l.is_finite() && *l >= 0.0)) {
        return Err(QueryError::BadProbability {
            context: format!("P(answer | candidate {r})"),
            value: likelihoods[r],
        });
    }
    let weights: Vec<f64> =
        belief.probabilities().iter().zip(likelihoods).map(|(&psi, &l)| psi * l).collect();
    let total: f64 = weights.iter().sum();
    Ok((total > 0.0).then(|| Belief::from_normalised(weights.into_iter().map(|w| w / total).collect())))
}

/// Every response's probability and posterior.
pub fn posteriors(belief: &Belief, model: &ResponseModel) -> Result<Vec<(f64, Option<Belief>)>, QueryError> {
    let p = response_probabilities(belief, model)?;
    (0..model.num_responses()).map(|j| Ok((p[j], posterior(belief, model, j)?))).collect()
}

/// EUS (Eq. 2) from its definition: sum_j P(j) sum_r P(r | j) V_r^{pi_j}. After a response
/// beyond the k options (a "no preference" answer) the robot follows the query's option of best
/// posterior value, so that EUS <= EPU still holds.
pub fn eus(belief: &Belief, model: &ResponseModel, values: &ValueMatrix) -> Result<f64, QueryError> {
    check_values(belief, values)?;
    let k = values.num_options();
    if model.num_responses() != k && model.num_responses() != k + 1 {
        return Err(QueryError::Dimension {
            what: "responses per option",
            got: model.num_responses(),
            expected: k,
        });
    }
    let mut total = 0.0;
    for (j, (p, post)) in posteriors(belief, model)?.into_iter().enumerate() {
        if let Some(post) = post {
            let value_of = |o: usize| -> f64 {
                post.probabilities().iter().enumerate().map(|(r, &q)| q * values.value(r, o)).sum()
            };
            let v = if j < k { value_of(j) } else { (0..k).map(value_of).fold(f64::NEG_INFINITY, f64::max) };
            total += p * v;
        }
    }
    Ok(total)
}

/// EUS of a noiseless policy query in closed form: sum_r psi_r max_j V_r^{pi_j}.
pub fn eus_noiseless(belief: &Belief, values: &ValueMatrix) -> Result<f64, QueryError> {
    check_values(belief, values)?;
    Ok(belief
        .probabilities()
        .iter()
        .enumerate()
        .map(|(r, &psi)| psi * values.row(r).iter().copied().fold(f64::NEG_INFINITY, f64::max))
        .sum())
}

fn check_values(belief: &Belief, values: &ValueMatrix) -> Result<(), QueryError> {
    if values.num_candidates() == belief.len() {
        Ok(())
    } else {
        Err(QueryError::Dimension {
            what: "value matrix candidates",
            got: values.num_candidates(),
            expected: belief.len(),
        })
    }
}

/// EPU (Eq. 1): sum_j P(j) max_pi sum_r P(r | j) V_r^pi, replanning for each posterior's mean
/// reward (one exact solve per response of positive probability).
pub fn epu(
    model: &RewardUncertainMdp,
    belief: &Belief,
    responses: &ResponseModel,
) -> Result<f64, QueryError> {
    model.check_belief(belief)?;
    epu_with(&mut Planner::new(model), belief, responses)
}

/// [`epu`] with a planner the caller keeps, for many queries on one model (a local search
/// scores hundreds): the same sums in the same order, so the same number bit for bit.
pub fn epu_with(
    planner: &mut Planner<'_>,
    belief: &Belief,
    responses: &ResponseModel,
) -> Result<f64, QueryError> {
    planner.model().check_belief(belief)?;
    check_model(belief, responses)?;
    let mut weights = vec![0.0; belief.len()];
    let mut total = 0.0;
    for j in 0..responses.num_responses() {
        let mut pj = 0.0;
        for (r, (w, &psi)) in weights.iter_mut().zip(belief.probabilities()).enumerate() {
            *w = psi * responses.likelihood(r, j);
            pj += *w;
        }
        if pj > 0.0 {
            // Plan for the normalised posterior, so that the DP's relative tie tolerance means
            // the same for likely and unlikely answers.
            weights.iter_mut().for_each(|w| *w /= pj);
            total += pj * planner.solve(&weights)?;
        }
    }
    Ok(total)
}

/// EVOI = EPU - V*(psi): what asking is expected to add to the robot's value. Always >= 0.
pub fn evoi(
    model: &RewardUncertainMdp,
    belief: &Belief,
    responses: &ResponseModel,
) -> Result<f64, QueryError> {
    Ok(epu(model, belief, responses)? - model.best_value(belief)?)
}

/// H(target | given) = -sum_j P(given -> j) sum_j' P(target -> j' | given -> j) ln P(...),
/// with both answers independent given the candidate. In nats.
pub fn conditional_entropy(
    belief: &Belief,
    target: &ResponseModel,
    given: &ResponseModel,
) -> Result<f64, QueryError> {
    check_model(belief, target)?;
    let mut h = 0.0;
    for (p, post) in posteriors(belief, given)? {
        let Some(post) = post else { continue };
        let conditional = response_probabilities(&post, target)?;
        h -= p * conditional.iter().filter(|&&c| c > 0.0).map(|&c| c * c.ln()).sum::<f64>();
    }
    Ok(h)
}
