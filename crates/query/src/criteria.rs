//! Query criteria other than EVOI, each exact for a finite belief and a response model: the
//! information the answer carries about the candidate (or about a function of it), and the
//! belief mass an answer is expected to remove. Entropies are in nats.

use crate::{Belief, QueryError, ResponseModel, response_probabilities};

/// -sum_j p_j ln p_j over the positive p_j.
fn entropy(p: &[f64]) -> f64 {
    -p.iter().filter(|&&x| x > 0.0).map(|x| x * x.ln()).sum::<f64>()
}

/// The mutual information between the answer and the candidate, H(p) - sum_r psi_r
/// H(P(. | r)), with p_j = sum_r psi_r P(j | r): under a noiseless operator, the entropy of
/// the answer.
pub fn information_gain(belief: &Belief, responses: &ResponseModel) -> Result<f64, QueryError> {
    let p = response_probabilities(belief, responses)?;
    let noise: f64 = belief
        .probabilities()
        .iter()
        .enumerate()
        .filter(|(_, w)| **w > 0.0)
        .map(|(r, w)| w * entropy(responses.row(r)))
        .sum();
    Ok((entropy(&p) - noise).max(0.0))
}

/// The belief mass an answer is expected to remove, 1 - sum_j p_j^2 (volume removal).
pub fn volume_removal(belief: &Belief, responses: &ResponseModel) -> Result<f64, QueryError> {
    let p = response_probabilities(belief, responses)?;
    Ok((1.0 - p.iter().map(|x| x * x).sum::<f64>()).max(0.0))
}

/// The mutual information between the answer and a function G of the candidate, given as each
/// candidate's group (`group[r]`: candidates of one group share G's value): H(p) -
/// sum_g P(g) H(P(. | g)), with P(j | g) = sum_{r in g} psi_r P(j | r) / P(g).
pub fn information_about(
    belief: &Belief,
    responses: &ResponseModel,
    group: &[usize],
) -> Result<f64, QueryError> {
    if group.len() != belief.len() {
        return Err(QueryError::Dimension { what: "groups", got: group.len(), expected: belief.len() });
    }
    // At most one group per candidate: labels 0..n.
    if let Some(&g) = group.iter().find(|&&g| g >= belief.len()) {
        return Err(QueryError::Dimension { what: "group label", got: g, expected: belief.len() });
    }
    let p = response_probabilities(belief, responses)?;
    let m = responses.num_responses();
    let groups = group.iter().max().map_or(0, |g| g + 1);
    // joint[g * m + j] = sum_{r in g} psi_r P(j | r).
    let mut joint = vec![0.0; groups * m];
    for (r, &w) in belief.probabilities().iter().enumerate().filter(|(_, w)| **w > 0.0) {
        for (x, l) in joint[group[r] * m..(group[r] + 1) * m].iter_mut().zip(responses.row(r)) {
            *x += w * l;
        }
    }
    let conditional: f64 = joint
        .chunks(m.max(1))
        .map(|row| {
            let mass: f64 = row.iter().sum();
            if mass > 0.0 {
                let within: Vec<f64> = row.iter().map(|x| x / mass).collect();
                mass * entropy(&within)
            } else {
                0.0
            }
        })
        .sum();
    Ok((entropy(&p) - conditional).max(0.0))
}
