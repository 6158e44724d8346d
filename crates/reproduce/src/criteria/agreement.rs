//! How often each criterion asks EVOI-greedy's question: along EVOI-greedy's own sessions of a
//! unit (the study's, noiseless: the same answers), each round's belief is also given to each
//! criterion, and its options are compared with greedy's by their values under every
//! candidate (two plans of equal values are one option to the operator).

use anyhow::{Context as _, bail};
use evoi_methods::{Asked, Method, Settings};
use evoi_session::{Session, SessionSettings, Status, round_seed};
use rayon::prelude::*;

use super::{AgreementRow, ROUNDS, UnitKey};

/// The comparisons of `criteria` with EVOI-greedy over the sessions of `truths` (seed
/// `seed`, the study's), on `threads` threads.
pub(super) fn agreement(
    domain: &evoi_domain::Domain,
    unit: &UnitKey,
    truths: &[usize],
    seed: u64,
    criteria: &[Method],
    threads: usize,
) -> anyhow::Result<Vec<AgreementRow>> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
    let per_truth: Vec<Vec<(usize, usize)>> = pool.install(|| {
        truths
            .par_iter()
            .map(|&t| {
                along_greedy(domain, unit.cell.k, t, seed, criteria).with_context(|| format!("truth {t}"))
            })
            .collect::<anyhow::Result<_>>()
    })?;
    Ok(criteria
        .iter()
        .enumerate()
        .map(|(c, &method)| {
            let (rounds, same) = per_truth.iter().fold((0, 0), |(r, s), t| (r + t[c].0, s + t[c].1));
            AgreementRow { unit: *unit, method, rounds, same }
        })
        .collect())
}

/// Per criterion, (rounds compared, rounds with greedy's options) along greedy's session with
/// `truth` answering noiselessly.
fn along_greedy(
    domain: &evoi_domain::Domain,
    k: usize,
    truth: usize,
    seed: u64,
    criteria: &[Method],
) -> anyhow::Result<Vec<(usize, usize)>> {
    let settings = SessionSettings {
        k,
        seed,
        rounds: ROUNDS,
        min_evoi: None,
        options: Settings::default(),
        ..SessionSettings::with_method(Method::Greedy)
    };
    let model = domain.model();
    let mut session =
        Session::new(domain, settings, model.prior().clone())?.with_simulated_operator(truth)?;
    let mut counts = vec![(0, 0); criteria.len()];
    while session.advance()? == Status::Asking {
        let question = session.question().context("an open question")?;
        let greedy = columns(&question.scores);
        for (c, &method) in criteria.iter().enumerate() {
            let result =
                session.runner().run(method, &question.belief, k, round_seed(seed, question.round))?;
            let Asked::Policies { policies, .. } = &result.asked else {
                bail!("{} asks about trajectories, not plans", method.name());
            };
            let values = model.value_matrix(policies)?;
            let theirs: Vec<Vec<f64>> = (0..model.num_candidates()).map(|r| values.row(r).to_vec()).collect();
            counts[c].0 += 1;
            counts[c].1 += usize::from(same_options(&greedy, &columns(&theirs)));
        }
        session.answer_simulated()?;
    }
    Ok(counts)
}

/// The options of a score table (`scores[r][j]`), each its column of values, sorted.
fn columns(scores: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let k = scores.first().map_or(0, Vec::len);
    let mut out: Vec<Vec<f64>> = (0..k).map(|j| scores.iter().map(|row| row[j]).collect()).collect();
    out.sort_by(|a, b| {
        a.iter().zip(b).map(|(x, y)| x.total_cmp(y)).find(|o| o.is_ne()).unwrap_or(std::cmp::Ordering::Equal)
    });
    out
}

/// Whether two sorted option sets are the same: as many options, each of equal values under
/// every candidate, to 1e-9 of the largest value's magnitude.
fn same_options(a: &[Vec<f64>], b: &[Vec<f64>]) -> bool {
    let scale = a.iter().chain(b).flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| x.len() == y.len() && x.iter().zip(y).all(|(p, q)| (p - q).abs() <= 1e-9 * scale))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_are_compared_as_sets_of_value_columns() {
        // Two candidates, two options, in either order.
        let a = columns(&[vec![1.0, 3.0], vec![2.0, 0.5]]);
        let b = columns(&[vec![3.0, 1.0], vec![0.5, 2.0]]);
        assert!(same_options(&a, &b));
        // A value off by more than 1e-9 of the scale is another option; within it, the same.
        let c = columns(&[vec![3.0, 1.0], vec![0.5, 2.0 + 1e-6]]);
        assert!(!same_options(&a, &c));
        let d = columns(&[vec![3.0, 1.0], vec![0.5, 2.0 + 1e-10]]);
        assert!(same_options(&a, &d));
        // Fewer options are not the same question.
        assert!(!same_options(&a, &columns(&[vec![1.0], vec![2.0]])));
    }
}
