//! The reward-uncertain MDP: one MDP, n candidate rewards and a prior belief over them.

use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};

use evoi_mdp::{LaneSolver, Mdp, Policy, Reward, RewardSet, Solution, occupancy, solve_into};

use crate::{Belief, CandidateOptima, QueryError};

/// An MDP whose reward is one of n candidates, with a prior belief psi over them.
#[derive(Debug, Clone)]
pub struct RewardUncertainMdp {
    mdp: Mdp,
    rewards: RewardSet,
    prior: Belief,
    /// Solved on first use and kept with the model (the rewards never change).
    optima: OnceLock<CandidateOptima>,
    /// Candidates whose optimum this model (or the one it was cloned from) has solved.
    solves: SolveCount,
    /// Held while the optima are built.
    building: BuildLock,
    /// The fingerprint, computed on first use.
    digest: OnceLock<String>,
}

/// A lock that a clone gets afresh.
#[derive(Debug, Default)]
struct BuildLock(std::sync::Mutex<()>);

impl Clone for BuildLock {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl std::ops::Deref for BuildLock {
    type Target = std::sync::Mutex<()>;
    fn deref(&self) -> &Self::Target {
        &self.0
    }
}

/// A counter that a clone copies.
#[derive(Debug, Default)]
struct SolveCount(AtomicUsize);

impl Clone for SolveCount {
    fn clone(&self) -> Self {
        Self(AtomicUsize::new(self.0.load(Ordering::Relaxed)))
    }
}

impl RewardUncertainMdp {
    /// Ties an MDP, its candidate rewards and a prior of the same length.
    pub fn new(mdp: Mdp, rewards: &[Reward], prior: Belief) -> Result<Self, QueryError> {
        if rewards.len() != prior.len() {
            return Err(QueryError::Dimension {
                what: "prior length",
                got: prior.len(),
                expected: rewards.len(),
            });
        }
        let rewards = RewardSet::new(&mdp, rewards)?;
        Self::from_set(mdp, rewards, prior)
    }

    /// Ties an MDP, a reward set of either form ([`RewardSet::new`], [`RewardSet::linear`])
    /// and a prior of the same length.
    pub fn from_set(mdp: Mdp, rewards: RewardSet, prior: Belief) -> Result<Self, QueryError> {
        if rewards.len() != prior.len() {
            return Err(QueryError::Dimension {
                what: "prior length",
                got: prior.len(),
                expected: rewards.len(),
            });
        }
        if rewards.num_pairs() != mdp.num_pairs() {
            return Err(QueryError::Dimension {
                what: "reward pairs",
                got: rewards.num_pairs(),
                expected: mdp.num_pairs(),
            });
        }
        Ok(Self {
            mdp,
            rewards,
            prior,
            optima: OnceLock::new(),
            digest: OnceLock::new(),
            solves: SolveCount::default(),
            building: BuildLock::default(),
        })
    }

    /// The same model with another prior.
    pub fn with_prior(mut self, prior: Belief) -> Result<Self, QueryError> {
        self.check_belief(&prior)?;
        self.prior = prior;
        self.digest = OnceLock::new();
        Ok(self)
    }

    /// A fingerprint of the model (16 hex digits of a 64-bit FNV-1a hash of its transitions,
    /// criterion, start distribution, candidate rewards as stored (a dense set's values, or a
    /// linear set's features and weights) and prior, bit for bit), computed once:
    /// two models with the same fingerprint are, short of a forgery, the same model. A saved
    /// session records it, so that resuming on another model is refused.
    pub fn digest(&self) -> &str {
        self.digest.get_or_init(|| crate::digest::digest(self))
    }

    /// Whether `saved` is this model's fingerprint: [`RewardUncertainMdp::digest`], or for
    /// linear rewards the fingerprint earlier versions computed over every candidate's reward
    /// on every pair (checked only when the first differs: it costs n times the pairs).
    pub fn has_digest(&self, saved: &str) -> bool {
        saved == self.digest()
            || (self.rewards.linear_parts().is_some() && saved == crate::digest::legacy_digest(self))
    }

    /// The MDP.
    pub fn mdp(&self) -> &Mdp {
        &self.mdp
    }

    /// The candidate rewards as one matrix.
    pub fn rewards(&self) -> &RewardSet {
        &self.rewards
    }

    /// The prior psi.
    pub fn prior(&self) -> &Belief {
        &self.prior
    }

    /// Number of candidates n.
    pub fn num_candidates(&self) -> usize {
        self.rewards.len()
    }

    /// Checks that `belief` is over this model's n candidates and that `k` (checked for some n)
    /// is at most this model's n.
    pub fn check_query(&self, belief: &Belief, k: crate::QuerySize) -> Result<(), QueryError> {
        self.check_belief(belief)?;
        crate::QuerySize::new(k.get(), self.num_candidates()).map(|_| ())
    }

    /// Checks that `belief` is over this model's n candidates.
    pub fn check_belief(&self, belief: &Belief) -> Result<(), QueryError> {
        if belief.len() == self.num_candidates() {
            Ok(())
        } else {
            Err(QueryError::Dimension {
                what: "belief length",
                got: belief.len(),
                expected: self.num_candidates(),
            })
        }
    }

    /// Each candidate's optimum and value range, solved on the first call and kept.
    pub fn candidate_optima(&self) -> Result<&CandidateOptima, QueryError> {
        if let Some(optima) = self.optima.get() {
            return Ok(optima);
        }
        // One build even when threads ask at once: the others wait for it.
        let _building = self.building.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        if let Some(optima) = self.optima.get() {
            return Ok(optima);
        }
        let built = CandidateOptima::build(self)?;
        self.solves.0.fetch_add(self.num_candidates(), Ordering::Relaxed);
        Ok(self.optima.get_or_init(|| built))
    }

    /// How many candidate optima this model has solved so far ([`Self::candidate_optima`] solves
    /// all n once, on its first call): a check that callers share the cached optima.
    pub fn candidate_solves(&self) -> usize {
        self.solves.0.load(Ordering::Relaxed)
    }

    /// The mean reward under a belief, sum_r psi_r r.
    pub fn mean_reward(&self, belief: &Belief) -> Result<Reward, QueryError> {
        self.check_belief(belief)?;
        Ok(self.rewards.weighted_sum(belief.probabilities())?)
    }

    /// The policy optimal for the belief's mean reward (optimal in expectation under it) and
    /// its values under that mean reward.
    pub fn optimal_for(&self, belief: &Belief) -> Result<Solution, QueryError> {
        let mut planner = Planner::new(self);
        planner.solve(belief.probabilities())?;
        Ok(planner.solution)
    }

    /// max over policies of sum_r psi_r V_r^pi: the value of the belief's optimal policy.
    pub fn best_value(&self, belief: &Belief) -> Result<f64, QueryError> {
        self.check_belief(belief)?;
        Planner::new(self).solve(belief.probabilities())
    }

    /// V*(psi) for the prior: the value the robot gets without asking.
    pub fn prior_value(&self) -> Result<f64, QueryError> {
        self.best_value(&self.prior)
    }

    /// V_r^pi for every candidate r.
    pub fn values(&self, policy: &Policy) -> Result<Vec<f64>, QueryError> {
        let x = occupancy(&self.mdp, policy)?;
        Ok(self.rewards.values(&x)?)
    }

    /// The regret under candidate `truth` of the policy optimal for `belief`: V*_truth minus
    /// that policy's value under `truth` (>= 0 up to rounding).
    pub fn regret(&self, belief: &Belief, truth: usize) -> Result<f64, QueryError> {
        let n = self.num_candidates();
        if truth >= n {
            return Err(QueryError::Dimension { what: "candidate index", got: truth, expected: n });
        }
        self.check_belief(belief)?;
        let policy = self.optimal_for(belief)?.policy;
        let values = self.values(&policy)?;
        Ok(self.candidate_optima()?.max_values()[truth] - values[truth])
    }

    /// The n-by-k matrix of V_r^{pi_j} for the policies of a query.
    pub fn value_matrix(&self, policies: &[Policy]) -> Result<ValueMatrix, QueryError> {
        let columns = policies.iter().map(|p| self.values(p)).collect::<Result<Vec<_>, _>>()?;
        ValueMatrix::from_columns(self.num_candidates(), &columns)
    }
}

/// Reusable buffers for many solves of mean rewards on one model.
#[derive(Debug)]
pub struct Planner<'a> {
    model: &'a RewardUncertainMdp,
    reward: Reward,
    solution: Solution,
    /// [`Planner::solve_extremes`]' rewards, solutions and pass buffers.
    lane_rewards: Vec<Reward>,
    lane_solutions: Vec<Solution>,
    lanes: LaneSolver,
}

impl<'a> Planner<'a> {
    /// Buffers for `model`.
    pub fn new(model: &'a RewardUncertainMdp) -> Self {
        Self {
            model,
            reward: Reward::buffer(),
            solution: Solution::empty(),
            lane_rewards: Vec::new(),
            lane_solutions: Vec::new(),
            lanes: LaneSolver::new(),
        }
    }

    /// Solves for the weighted reward `sum_r weights[r] r` and returns the start value; the
    /// policy is then in [`Planner::solution`].
    pub fn solve(&mut self, weights: &[f64]) -> Result<f64, QueryError> {
        self.model.rewards.weighted_sum_into(weights, &mut self.reward)?;
        Ok(solve_into(&self.model.mdp, &self.reward, &mut self.solution)?)
    }

    /// Solves for `weight` times candidate `r`'s reward alone (as [`Planner::solve`] with that
    /// one weight, in time independent of the number of candidates).
    pub fn solve_one(&mut self, r: usize, weight: f64) -> Result<f64, QueryError> {
        self.model.rewards.one_into(r, weight, &mut self.reward)?;
        Ok(solve_into(&self.model.mdp, &self.reward, &mut self.solution)?)
    }

    /// For each candidate r of `rs`, max and min over policies of V_r: the solves of
    /// [`Planner::solve_one`] with weights 1 and -1 (the same bits, the minimum as minus the
    /// second's start value), several in one pass over an acyclic model ([`LaneSolver`]). The
    /// solutions are in [`Planner::lane_solutions`], r's maximum at `2 i` and minimum at
    /// `2 i + 1` for the i-th of `rs`.
    pub fn solve_extremes(&mut self, rs: &[usize]) -> Result<Vec<(f64, f64)>, QueryError> {
        self.lane_rewards.resize_with(2 * rs.len(), Reward::buffer);
        for (&r, pair) in rs.iter().zip(self.lane_rewards.chunks_mut(2)) {
            let (max, min) = pair.split_at_mut(1);
            self.model.rewards.one_into(r, 1.0, &mut max[0])?;
            max[0].negated_into(&mut min[0]);
        }
        let starts = self.lanes.solve_into(&self.model.mdp, &self.lane_rewards, &mut self.lane_solutions)?;
        Ok(starts.chunks(2).map(|pair| (pair[0], -pair[1])).collect())
    }

    /// The solutions of the last [`Planner::solve_extremes`], in the order given there.
    pub fn lane_solutions(&self) -> &[Solution] {
        &self.lane_solutions
    }

    /// The model it plans for.
    pub fn model(&self) -> &'a RewardUncertainMdp {
        self.model
    }

    /// The last solution.
    pub fn solution(&self) -> &Solution {
        &self.solution
    }
}

/// V_r^{pi_j} for n candidates (rows) and the k options of a query (columns).
#[derive(Debug, Clone, PartialEq)]
pub struct ValueMatrix {
    n: usize,
    k: usize,
    /// Row-major: `values[r * k + j]`.
    values: Vec<f64>,
}

impl ValueMatrix {
    /// A matrix from one column of n values per option (owned vectors or borrowed slices).
    pub fn from_columns<C: AsRef<[f64]>>(n: usize, columns: &[C]) -> Result<Self, QueryError> {
        if columns.is_empty() {
            return Err(QueryError::EmptyQuery);
        }
        let k = columns.len();
        let mut values = vec![0.0; n * k];
        for (j, col) in columns.iter().enumerate() {
            let col = col.as_ref();
            if col.len() != n {
                return Err(QueryError::Dimension {
                    what: "value column length",
                    got: col.len(),
                    expected: n,
                });
            }
            for (r, &v) in col.iter().enumerate() {
                if !v.is_finite() {
                    return Err(QueryError::NotFinite { what: "policy value", value: v });
                }
                values[r * k + j] = v;
            }
        }
        Ok(Self { n, k, values })
    }

    /// Number of candidates n.
    pub fn num_candidates(&self) -> usize {
        self.n
    }

    /// Number of options k.
    pub fn num_options(&self) -> usize {
        self.k
    }

    /// V_r^{pi_j}.
    #[inline]
    pub fn value(&self, r: usize, j: usize) -> f64 {
        self.values[r * self.k + j]
    }

    /// The values of candidate r for every option.
    pub fn row(&self, r: usize) -> &[f64] {
        &self.values[r * self.k..(r + 1) * self.k]
    }
}
