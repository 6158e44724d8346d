//! Policy evaluation: occupancy measures, start values and state values of a fixed policy.
//!
//! Acyclic models use one forward (occupancy) or backward (values) pass in topological order;
//! cyclic ones solve the linear system `(I - gamma P_pi)` with a dense LU factorisation (faer).

use faer::Mat;

use crate::reward::check_len;
use crate::{Mdp, MdpError, PolicyRef, Reward, RewardSet, StateId};

/// The occupancy measure x(s, a) of a policy: the expected (discounted) number of times the pair
/// is visited from the start distribution, one entry per pair (index [`Mdp::pair`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Occupancy {
    values: Vec<f64>,
}

impl Occupancy {
    /// An empty measure to pass to [`occupancy_into`], which sizes it.
    pub fn empty() -> Self {
        Self { values: Vec::new() }
    }

    pub(crate) fn from_raw(values: Vec<f64>) -> Self {
        Self { values }
    }

    /// x(s, a) for every pair.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The policy's value under `reward` from the start: `sum x(s,a) r(s,a)`.
    pub fn value(&self, reward: &Reward) -> Result<f64, MdpError> {
        check_len(reward.len(), self.values.len(), "reward")?;
        Ok(self.values.iter().zip(reward.values()).map(|(x, r)| x * r).sum())
    }

    /// Expected (discounted) visits of every state: `sum_a x(s, a)`.
    pub fn state_visits(&self, mdp: &Mdp) -> Vec<f64> {
        self.values.chunks(mdp.num_actions()).map(|c| c.iter().sum()).collect()
    }
}

/// The occupancy measure of a deterministic or stochastic policy.
pub fn occupancy<'a>(mdp: &Mdp, policy: impl Into<PolicyRef<'a>>) -> Result<Occupancy, MdpError> {
    let mut out = Occupancy::empty();
    occupancy_into(mdp, policy, &mut out)?;
    Ok(out)
}

/// [`occupancy`] into an existing measure, reusing its buffer.
pub fn occupancy_into<'a>(
    mdp: &Mdp,
    policy: impl Into<PolicyRef<'a>>,
    out: &mut Occupancy,
) -> Result<(), MdpError> {
    let policy = policy.into();
    policy.check(mdp)?;
    out.values.clear();
    out.values.resize(mdp.num_pairs(), 0.0);
    let visits = match mdp.topological_order() {
        Some(order) => {
            let mut visits = Vec::new();
            acyclic_visits(mdp, policy, order, &mut visits);
            visits
        }
        None => {
            let mut rhs = Mat::<f64>::zeros(mdp.num_states(), 1);
            for (s, p) in mdp.start_distribution() {
                rhs[(s.index(), 0)] += p;
            }
            // Visits are non-negative; the LU solve can leave -1e-17 where the exact answer is 0.
            linear_solve(mdp, policy, rhs, true)?.into_iter().map(|v| v.max(0.0)).collect()
        }
    };
    for s in mdp.states().filter(|&s| !mdp.is_terminal(s)) {
        let d = visits[s.index()];
        policy.for_each_action(s, |a, prob| out.values[mdp.pair(s, a)] = d * prob);
    }
    Ok(())
}

/// V_r of a deterministic policy for every reward of `rewards`: [`RewardSet::values_sparse`] of
/// its occupancy, bit for bit, without building the occupancy over all pairs on acyclic models
/// (one forward pass over the states into `visits`, then the visited pairs only).
pub fn policy_values(
    mdp: &Mdp,
    policy: &crate::Policy,
    rewards: &RewardSet,
    visits: &mut Vec<f64>,
) -> Result<Vec<f64>, MdpError> {
    check_len(rewards.num_pairs(), mdp.num_pairs(), "reward set")?;
    match visited_pairs(mdp, policy, visits)? {
        Some(visited) => Ok(rewards.values_at(visited)),
        None => rewards.values_sparse(&occupancy(mdp, policy)?),
    }
}

/// The feature expectations mu of a deterministic policy under linear rewards (`None` for a dense
/// reward set): [`RewardSet::values_of_expectations`] of them is [`policy_values`], bit for
/// bit, kept in d numbers rather than n.
pub fn policy_expectations(
    mdp: &Mdp,
    policy: &crate::Policy,
    rewards: &RewardSet,
    visits: &mut Vec<f64>,
) -> Result<Option<Vec<f64>>, MdpError> {
    check_len(rewards.num_pairs(), mdp.num_pairs(), "reward set")?;
    if rewards.linear_parts().is_none() {
        return Ok(None);
    }
    match visited_pairs(mdp, policy, visits)? {
        Some(visited) => Ok(rewards.expectations_at(visited)),
        None => rewards.expectations(&occupancy(mdp, policy)?),
    }
}

/// On an acyclic model, the pairs a deterministic policy visits with their visits, in state
/// order, from one forward pass into `visits` (x(s, pi(s)) = visits(s) x probability 1, as
/// `occupancy_into` writes it); `None` on a cyclic model.
fn visited_pairs<'a>(
    mdp: &'a Mdp,
    policy: &'a crate::Policy,
    visits: &'a mut Vec<f64>,
) -> Result<Option<impl Iterator<Item = (usize, f64)> + 'a>, MdpError> {
    let Some(order) = mdp.topological_order() else { return Ok(None) };
    let policy_ref = PolicyRef::from(policy);
    policy_ref.check(mdp)?;
    acyclic_visits(mdp, policy_ref, order, visits);
    let visits: &'a [f64] = visits;
    Ok(Some(
        mdp.states()
            .filter(move |&s| !mdp.is_terminal(s) && visits[s.index()] != 0.0)
            .map(move |s| (mdp.pair(s, policy.action(s)), visits[s.index()] * 1.0)),
    ))
}

/// The (discounted) expected visits of every state under `policy` on an acyclic model, by one
/// forward pass in the topological `order`, into `visits`.
fn acyclic_visits(mdp: &Mdp, policy: PolicyRef<'_>, order: &[u32], visits: &mut Vec<f64>) {
    visits.clear();
    visits.resize(mdp.num_states(), 0.0);
    for (s, p) in mdp.start_distribution() {
        visits[s.index()] += p;
    }
    for &s in order {
        let d = visits[s as usize];
        let state = StateId::new(s);
        if d == 0.0 || mdp.is_terminal(state) {
            continue;
        }
        policy.for_each_action(state, |a, prob| {
            let (succ, probs) = mdp.successors(state, a);
            for (&next, &p) in succ.iter().zip(probs) {
                visits[next as usize] += mdp.gamma() * d * prob * p;
            }
        });
    }
}

/// The policy's expected (discounted) return from the start distribution.
pub fn evaluate<'a>(mdp: &Mdp, policy: impl Into<PolicyRef<'a>>, reward: &Reward) -> Result<f64, MdpError> {
    reward.check_len(mdp)?;
    occupancy(mdp, policy)?.value(reward)
}

/// V^pi(s) for every state.
pub fn state_values<'a>(
    mdp: &Mdp,
    policy: impl Into<PolicyRef<'a>>,
    reward: &Reward,
) -> Result<Vec<f64>, MdpError> {
    let policy = policy.into();
    policy.check(mdp)?;
    reward.check_len(mdp)?;
    match mdp.topological_order() {
        Some(order) => {
            let mut values = vec![0.0; mdp.num_states()];
            for &s in order.iter().rev() {
                let state = StateId::new(s);
                if mdp.is_terminal(state) {
                    continue;
                }
                let mut v = 0.0;
                policy.for_each_action(state, |a, prob| {
                    let (succ, probs) = mdp.successors(state, a);
                    let next: f64 = succ.iter().zip(probs).map(|(&n, &p)| p * values[n as usize]).sum();
                    v += prob * (reward.values()[mdp.pair(state, a)] + mdp.gamma() * next);
                });
                values[s as usize] = v;
            }
            Ok(values)
        }
        None => state_values_linear(mdp, reward.values(), policy),
    }
}

/// V^pi by solving `(I - gamma P_pi) v = r_pi` densely.
pub(crate) fn state_values_linear(
    mdp: &Mdp,
    reward: &[f64],
    policy: PolicyRef<'_>,
) -> Result<Vec<f64>, MdpError> {
    let mut rhs = Mat::<f64>::zeros(mdp.num_states(), 1);
    for s in mdp.states().filter(|&s| !mdp.is_terminal(s)) {
        let mut r = 0.0;
        policy.for_each_action(s, |a, prob| r += prob * reward[mdp.pair(s, a)]);
        rhs[(s.index(), 0)] = r;
    }
    linear_solve(mdp, policy, rhs, false)
}

/// Cyclic models (evaluated by a sparse LU factorisation of `I - gamma P_pi`) may have at most
/// this many states: a 64 x 64 grid world with four moves answers a greedy query in about 4 s
/// on one core (a 128 x 128 one took 30 s, over the budget).
pub const MAX_CYCLIC_STATES: usize = 1 << 12;

/// Solves `(I - gamma P_pi) v = rhs`, or its transpose, with terminal rows fixed to `v = rhs`,
/// by a sparse LU factorisation with partial pivoting (faer).
pub(crate) fn linear_solve(
    mdp: &Mdp,
    policy: PolicyRef<'_>,
    mut rhs: Mat<f64>,
    transpose: bool,
) -> Result<Vec<f64>, MdpError> {
    use faer::linalg::solvers::Solve as _;
    use faer::sparse::{SparseColMat, Triplet};
    let n = mdp.num_states();
    if n > MAX_CYCLIC_STATES {
        return Err(MdpError::TooLargeCyclic { states: n, max: MAX_CYCLIC_STATES });
    }
    let mut entries: Vec<Triplet<usize, usize, f64>> = Vec::with_capacity(n * 4);
    let mut row: Vec<(usize, f64)> = Vec::new();
    for s in mdp.states() {
        row.clear();
        row.push((s.index(), 1.0));
        if !mdp.is_terminal(s) {
            policy.for_each_action(s, |act, prob| {
                let (succ, probs) = mdp.successors(s, act);
                for (&next, &p) in succ.iter().zip(probs) {
                    row.push((next as usize, -mdp.gamma() * prob * p));
                }
            });
        }
        crate::model::merge_by_key(&mut row);
        entries.extend(row.iter().map(|&(j, v)| {
            if transpose { Triplet::new(j, s.index(), v) } else { Triplet::new(s.index(), j, v) }
        }));
    }
    let a = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &entries)
        .map_err(|_| MdpError::TooLargeCyclic { states: n, max: MAX_CYCLIC_STATES })?;
    let lu = a.sp_lu().map_err(|_| MdpError::NearlySingular)?;
    lu.solve_in_place(rhs.as_mut());
    let v: Vec<f64> = (0..n).map(|i| rhs[(i, 0)]).collect();
    if v.iter().all(|x| x.is_finite()) { Ok(v) } else { Err(MdpError::NearlySingular) }
}
