//! Policy queries chosen by the field's other criteria (information gain, volume removal,
//! max-regret, Thompson sampling, and IDRL's information about the return difference), each
//! with its criterion's value; the caller scores every one by exact EUS, EPU and EVOI.
//!
//! **The pool.** Options come from a pool: the greedy query's policies (its first, the
//! belief's optimum, leading), then the candidates' distinct optima, at most
//! [`MAX_CRITERION_POOL`] of them (those whose candidates carry the most belief mass; ties to
//! the first), each policy with distinct values once.
//!
//! **Greedy by the criterion.** Information gain, volume removal and IDRL start from the
//! belief's optimum (greedy's q_1) and add, while the query has fewer than k options, the
//! pool policy that gives the query the highest criterion value (ties to the first in the
//! pool), under the operator model that will answer. Max-regret and Thompson sampling choose
//! among candidates, as their definitions do, and ask their optima.

use evoi_mdp::Policy;
use evoi_query::{
    Belief, CandidateOptima, CandidateSet, OperatorModel, QuerySize, ResponseModel, RewardUncertainMdp,
    ValueMatrix, information_about, information_gain, volume_removal, weighted_index,
};
use rand::Rng;

use crate::{GreedyOptions, PolicyQuery, PolicyQueryError, greedy};

/// The most candidate optima in a criterion's pool, and the most candidates max-regret pairs.
pub const MAX_CRITERION_POOL: usize = 256;

/// A query criterion other than EVOI.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[non_exhaustive]
pub enum Criterion {
    /// The mutual information between the answer and the candidate.
    InformationGain,
    /// The expected belief mass an answer removes, 1 - sum_j p_j^2.
    VolumeRemoval,
    /// Candidate optima whose pairs' weighted regrets sum highest.
    MaxRegret,
    /// The optima of candidates drawn from the belief.
    Thompson,
    /// The information the answer carries about G(r) = V_r(pi_1) - V_r(pi_2), pi_1 and pi_2 the
    /// two candidate optima most likely optimal.
    ReturnDifference,
}

impl Criterion {
    /// Its name, as its policy-query method is called.
    pub fn name(&self) -> &'static str {
        match self {
            Criterion::InformationGain => "info-gain",
            Criterion::VolumeRemoval => "volume-removal",
            Criterion::MaxRegret => "max-regret",
            Criterion::Thompson => "thompson",
            Criterion::ReturnDifference => "idrl",
        }
    }
}

/// A criterion's query and its value (none for Thompson sampling, which has no objective).
#[derive(Debug, Clone)]
pub struct CriterionQuery {
    /// The query, scored under the noiseless operator.
    pub query: PolicyQuery,
    /// The criterion's value of the query under the operator model it was chosen for.
    pub value: Option<f64>,
}

/// The value of a query's responses by a criterion that is a function of them: information
/// gain, volume removal, or IDRL's information about the return difference (whose candidate
/// groups it computes once, on creation).
#[derive(Debug, Clone)]
pub struct ResponseCriterion {
    criterion: Criterion,
    groups: Option<Vec<usize>>,
}

impl ResponseCriterion {
    /// The scorer of `criterion` for `belief` on `model`; `None` for max-regret and Thompson
    /// sampling, whose value is not a function of the responses.
    pub fn new(
        criterion: Criterion,
        model: &RewardUncertainMdp,
        belief: &Belief,
    ) -> Result<Option<Self>, PolicyQueryError> {
        let groups = match criterion {
            Criterion::InformationGain | Criterion::VolumeRemoval => None,
            Criterion::ReturnDifference => Some(return_difference_groups(model.candidate_optima()?, belief)?),
            Criterion::MaxRegret | Criterion::Thompson => return Ok(None),
        };
        Ok(Some(Self { criterion, groups }))
    }

    /// The criterion's value of these responses under `belief`.
    pub fn value(&self, belief: &Belief, responses: &ResponseModel) -> Result<f64, PolicyQueryError> {
        Ok(match (&self.groups, self.criterion) {
            (Some(g), _) => information_about(belief, responses, g)?,
            (None, Criterion::VolumeRemoval) => volume_removal(belief, responses)?,
            _ => information_gain(belief, responses)?,
        })
    }
}

/// One pool policy: its values under every candidate, the policy and its subset.
pub(crate) struct Entry {
    pub(crate) values: Vec<f64>,
    pub(crate) policy: Policy,
    pub(crate) subset: CandidateSet,
}

/// The criterion's query of at most `k` options for `belief`, chosen for `operator`;
/// `greedy_options` build the pool's greedy query, and `rng` makes Thompson's draws.
pub fn criterion_query<R: Rng + ?Sized>(
    model: &RewardUncertainMdp,
    belief: &Belief,
    k: QuerySize,
    criterion: Criterion,
    operator: OperatorModel,
    greedy_options: &GreedyOptions,
    rng: &mut R,
) -> Result<CriterionQuery, PolicyQueryError> {
    model.check_query(belief, k)?;
    let optima = model.candidate_optima()?;
    let (entries, value) = match criterion {
        Criterion::MaxRegret => max_regret(optima, belief, k.get())?,
        Criterion::Thompson => (thompson(optima, belief, k.get(), rng)?, None),
        _ => {
            let pool = pool(model, belief, k, greedy_options)?;
            let scorer = ResponseCriterion::new(criterion, model, belief)?
                .ok_or(PolicyQueryError::NotOfResponses { criterion: criterion.name() })?;
            let score = |chosen: &[&Entry]| -> Result<f64, PolicyQueryError> {
                let columns: Vec<&[f64]> = chosen.iter().map(|e| e.values.as_slice()).collect();
                let responses = operator.responses(&ValueMatrix::from_columns(belief.len(), &columns)?);
                scorer.value(belief, &responses)
            };
            let mut chosen: Vec<usize> = vec![0];
            while chosen.len() < k.get() {
                let mut best: Option<(usize, f64)> = None;
                for i in (0..pool.len()).filter(|i| !chosen.contains(i)) {
                    let mut with: Vec<&Entry> = chosen.iter().map(|&c| &pool[c]).collect();
                    with.push(&pool[i]);
                    let v = score(&with)?;
                    if best.is_none_or(|(_, b)| v > b) {
                        best = Some((i, v));
                    }
                }
                let Some((i, _)) = best else { break };
                chosen.push(i);
            }
            let value = score(&chosen.iter().map(|&c| &pool[c]).collect::<Vec<_>>())?;
            let mut pool: Vec<Option<Entry>> = pool.into_iter().map(Some).collect();
            (chosen.iter().filter_map(|&c| pool[c].take()).collect(), Some(value))
        }
    };
    let (policies, subsets) = entries.into_iter().map(|e| (e.policy, e.subset)).unzip();
    Ok(CriterionQuery { query: PolicyQuery::score(model, belief, policies, subsets)?, value })
}

/// The greedy query's policies, then the distinct optima with the most belief mass, each
/// value vector once.
fn pool(
    model: &RewardUncertainMdp,
    belief: &Belief,
    k: QuerySize,
    greedy_options: &GreedyOptions,
) -> Result<Vec<Entry>, PolicyQueryError> {
    let g = greedy(model, belief, k, greedy_options)?;
    pool_from(model, belief, g.query.policies, g.query.subsets)
}

/// `policies` (with their `subsets`, by position) first, in order, then the [`MAX_CRITERION_POOL`] distinct
/// optima with the most belief mass (ties to the first), each value vector once.
pub(crate) fn pool_from(
    model: &RewardUncertainMdp,
    belief: &Belief,
    policies: Vec<Policy>,
    subsets: Vec<CandidateSet>,
) -> Result<Vec<Entry>, PolicyQueryError> {
    let optima = model.candidate_optima()?;
    let mut pool: Vec<Entry> = Vec::new();
    let push = |pool: &mut Vec<Entry>, e: Entry| {
        if !pool.iter().any(|p| p.values == e.values) {
            pool.push(e);
        }
    };
    let n = belief.len();
    for (j, policy) in policies.into_iter().enumerate() {
        // A query without subsets (Sampling's) lists its policies with empty ones.
        let subset = subsets.get(j).cloned().unwrap_or_else(|| CandidateSet::from_fn(n, |_| false));
        push(&mut pool, Entry { values: model.values(&policy)?, policy, subset });
    }
    for i in likeliest_optima(optima, belief, MAX_CRITERION_POOL) {
        push(&mut pool, optimum_entry(optima, belief.len(), i)?);
    }
    Ok(pool)
}

/// Each distinct optimum's belief mass: the weight of the candidates whose optimum it is.
fn optimum_mass(optima: &CandidateOptima, belief: &Belief) -> Vec<f64> {
    let mut mass = vec![0.0; optima.num_distinct()];
    for (r, w) in belief.probabilities().iter().enumerate() {
        mass[optima.distinct_of(r)] += w;
    }
    mass
}

/// The distinct optima of positive mass, the `most` of largest mass (ties to the first), in
/// decreasing order of mass.
fn likeliest_optima(optima: &CandidateOptima, belief: &Belief, most: usize) -> Vec<usize> {
    let mass = optimum_mass(optima, belief);
    let mut order: Vec<usize> = (0..mass.len()).filter(|&i| mass[i] > 0.0).collect();
    order.sort_by(|&a, &b| mass[b].total_cmp(&mass[a]).then(a.cmp(&b)));
    order.truncate(most);
    order
}

/// The distinct optimum `i` as a pool entry, its subset its first candidate.
fn optimum_entry(optima: &CandidateOptima, n: usize, i: usize) -> Result<Entry, PolicyQueryError> {
    let first = (0..n).find(|&r| optima.distinct_of(r) == i).unwrap_or(0);
    Ok(Entry {
        values: optima.values_of_distinct(i)?.into_owned(),
        policy: optima.distinct_policy(i),
        subset: CandidateSet::from_fn(n, |r| r == first),
    })
}

/// Max-regret: among the [`MAX_CRITERION_POOL`] likeliest candidates, the pair (i, j) of
/// distinct optima maximising psi_i psi_j [(V*_j - V_j(pi_i)) + (V*_i - V_i(pi_j))], then
/// candidates added one at a time by the same sum over their pairs with those chosen.
fn max_regret(
    optima: &CandidateOptima,
    belief: &Belief,
    k: usize,
) -> Result<(Vec<Entry>, Option<f64>), PolicyQueryError> {
    let w = belief.probabilities();
    let n = w.len();
    let mut top: Vec<usize> = (0..n).filter(|&r| w[r] > 0.0).collect();
    top.sort_by(|&a, &b| w[b].total_cmp(&w[a]).then(a.cmp(&b)));
    top.truncate(MAX_CRITERION_POOL);
    // value[a][b] = V_{top[b]} of top[a]'s optimum.
    let value: Vec<Vec<f64>> = top
        .iter()
        .map(|&a| {
            optima.values_of_distinct(optima.distinct_of(a)).map(|v| top.iter().map(|&b| v[b]).collect())
        })
        .collect::<Result<_, _>>()?;
    let max = optima.max_values();
    let regret = |a: usize, b: usize| -> f64 {
        let (i, j) = (top[a], top[b]);
        w[i] * w[j] * ((max[j] - value[a][b]) + (max[i] - value[b][a]))
    };
    let mut chosen: Vec<usize> = Vec::new();
    let mut total = 0.0;
    while chosen.len() < k {
        let taken =
            |a: usize| chosen.iter().any(|&c| optima.distinct_of(top[c]) == optima.distinct_of(top[a]));
        let best = if chosen.is_empty() {
            let mut best: Option<(usize, usize, f64)> = None;
            for a in 0..top.len() {
                for b in a + 1..top.len() {
                    if optima.distinct_of(top[a]) != optima.distinct_of(top[b]) {
                        let v = regret(a, b);
                        if best.is_none_or(|(_, _, x)| v > x) {
                            best = Some((a, b, v));
                        }
                    }
                }
            }
            best.map(|(a, b, v)| (vec![a, b], v))
        } else {
            (0..top.len()).filter(|&a| !taken(a)).fold(None, |best: Option<(Vec<usize>, f64)>, a| {
                let v: f64 = chosen.iter().map(|&c| regret(c, a)).sum();
                if best.as_ref().is_none_or(|(_, x)| v > *x) { Some((vec![a], v)) } else { best }
            })
        };
        let Some((add, v)) = best else { break };
        if chosen.len() + add.len() > k {
            break;
        }
        chosen.extend(add);
        total += v;
    }
    if chosen.is_empty() && !top.is_empty() {
        // One candidate optimum serves every candidate of weight: ask it alone (`chosen` holds
        // positions in `top`).
        chosen.push(0);
    }
    let entries = chosen
        .iter()
        .map(|&a| optimum_entry(optima, n, optima.distinct_of(top[a])))
        .collect::<Result<_, _>>()?;
    Ok((entries, Some(total)))
}

/// Thompson sampling: candidates drawn from the belief one at a time without replacement,
/// each asked by its optimum unless an earlier draw's optimum is the same policy.
fn thompson<R: Rng + ?Sized>(
    optima: &CandidateOptima,
    belief: &Belief,
    k: usize,
    rng: &mut R,
) -> Result<Vec<Entry>, PolicyQueryError> {
    let mut weights = belief.probabilities().to_vec();
    let mut chosen: Vec<usize> = Vec::new();
    while chosen.len() < k {
        let Some(r) = weighted_index(&weights, rng) else { break };
        weights[r] = 0.0;
        let i = optima.distinct_of(r);
        if !chosen.contains(&i) {
            chosen.push(i);
        }
    }
    chosen.into_iter().map(|i| optimum_entry(optima, belief.len(), i)).collect()
}

/// Each candidate's group of G(r) = V_r(pi_1) - V_r(pi_2), for pi_1 and pi_2 the two distinct
/// optima of largest belief mass: the candidates sorted by G, a new group beginning wherever
/// G exceeds the value before it by more than 1e-9 of the value scale (so equal returns share
/// a group). One group when there is only one optimum of positive mass.
fn return_difference_groups(
    optima: &CandidateOptima,
    belief: &Belief,
) -> Result<Vec<usize>, PolicyQueryError> {
    let n = belief.len();
    let likeliest = likeliest_optima(optima, belief, 2);
    let [a, b] = likeliest[..] else { return Ok(vec![0; n]) };
    let (va, vb) = (optima.values_of_distinct(a)?, optima.values_of_distinct(b)?);
    let g: Vec<f64> = (0..n).map(|r| va[r] - vb[r]).collect();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&x, &y| g[x].total_cmp(&g[y]).then(x.cmp(&y)));
    let tol = 1e-9 * optima.value_scale();
    let mut group = vec![0; n];
    let mut current = 0;
    for pair in order.windows(2) {
        if g[pair[1]] - g[pair[0]] > tol {
            current += 1;
        }
        group[pair[1]] = current;
    }
    Ok(group)
}
