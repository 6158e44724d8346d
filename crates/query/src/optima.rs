//! Each candidate's own optimum, solved once per model: the distinct optimal policies, each
//! candidate's value range, and the values of every distinct optimum.

use rayon::prelude::*;

use evoi_mdp::{Occupancy, Policy, PolicyPack, RewardSet, occupancy_into};

use crate::{Planner, QueryError, RewardUncertainMdp};

/// Below this many candidate-pair products, [`CandidateOptima`] are solved on the calling thread.
const PARALLEL_WORK: usize = 1 << 16;

/// Candidates whose optima [`CandidateOptima`] solves before merging them into the distinct ones.
const SOLVE_BLOCK: usize = 4096;

/// Candidates whose two solves (maximum and minimum) share one pass over the model
/// ([`Planner::solve_extremes`]).
const PASS_CANDIDATES: usize = evoi_mdp::LANES / 2;

/// How [`CandidateOptima`] keeps the values of its distinct optima.
#[derive(Debug, Clone)]
enum DistinctValues {
    /// `t[i * n + r]` = V_r of the distinct optimum i: 8 n d bytes for d distinct optima.
    Table(Vec<f64>),
    /// Linear rewards: each optimum's feature expectations (`expectations[i * f..]`, f
    /// features), its values recomputed as W mu when asked for.
    Linear { rewards: RewardSet, expectations: Vec<f64> },
}

/// Each candidate's own optimal policy, the range of its value over all policies, and the value
/// of every distinct candidate optimum under every candidate. Built once per model
/// ([`RewardUncertainMdp::candidate_optima`]): 2n exact solves and one evaluation per distinct
/// optimum, in parallel. Dense rewards keep a value table of 8 n d bytes for d distinct optima;
/// linear rewards keep d feature expectations per optimum and recompute values when asked.
/// The distinct policies are kept packed ([`PolicyPack`]: 2 bits a state for 4 actions) and
/// unpacked when asked for.
#[derive(Debug, Clone)]
pub struct CandidateOptima {
    n: usize,
    /// The distinct optimal policies, in order of their first candidate.
    distinct: PolicyPack,
    /// `optimum[r]`: the index in `distinct` of candidate r's optimal policy.
    optimum: Vec<usize>,
    max: Vec<f64>,
    min: Vec<f64>,
    /// V_r of each distinct optimum, for every r.
    values: DistinctValues,
    /// `steps[i]`: the distinct optimum i's expected steps from the start.
    steps: Vec<f64>,
}

impl CandidateOptima {
    pub(crate) fn build(model: &RewardUncertainMdp) -> Result<Self, QueryError> {
        let n = model.num_candidates();
        // Each policy's hash is computed with its solve, on the pool.
        let pack = PolicyPack::new(model.mdp());
        // A few candidates at a time, their maxima and minima in one pass over the model.
        type Solved = (Vec<u64>, u64, f64, f64);
        let solve = |planner: &mut Planner<'_>, rs: &[usize]| -> Result<Vec<Solved>, QueryError> {
            let extremes = planner.solve_extremes(rs)?;
            let mut solved = Vec::with_capacity(rs.len());
            for (&(max, min), solutions) in extremes.iter().zip(planner.lane_solutions().chunks(2)) {
                let words = pack.pack(&solutions[0].policy)?;
                let hash = std::hash::BuildHasher::hash_one(
                    &std::hash::BuildHasherDefault::<std::hash::DefaultHasher>::default(),
                    &words,
                );
                solved.push((words, hash, max, min));
            }
            Ok(solved)
        };
        // Small models are solved on this thread: handing them to the pool costs more than the
        // solves (results are the same either way).
        let parallel = n * model.mdp().num_pairs() >= PARALLEL_WORK;
        let mut out = Self {
            n,
            distinct: pack.clone(),
            optimum: Vec::with_capacity(n),
            max: Vec::with_capacity(n),
            min: Vec::with_capacity(n),
            values: DistinctValues::Table(Vec::new()),
            steps: Vec::new(),
        };
        // Solved a block at a time and merged in candidate order, so that only one block's
        // policies are held beside the distinct ones (not n policies at 10^6 candidates).
        // `index`: the distinct policies of each hash.
        let mut index: std::collections::HashMap<u64, Vec<usize>> = std::collections::HashMap::new();
        // The calling thread's planner, made on the first block it solves.
        let mut planner: Option<Planner<'_>> = None;
        for block in (0..n).step_by(SOLVE_BLOCK) {
            let block = block..(block + SOLVE_BLOCK).min(n);
            let candidates: Vec<usize> = block.collect();
            let solved: Vec<Vec<Solved>> = if parallel {
                candidates
                    .par_chunks(PASS_CANDIDATES)
                    .map_init(|| Planner::new(model), |planner, rs| solve(planner, rs))
                    .collect::<Result<Vec<_>, _>>()?
            } else {
                let planner = planner.get_or_insert_with(|| Planner::new(model));
                candidates
                    .chunks(PASS_CANDIDATES)
                    .map(|rs| solve(planner, rs))
                    .collect::<Result<Vec<_>, _>>()?
            };
            let solved = solved.into_iter().flatten();
            for (words, hash, max, min) in solved {
                let same = index.entry(hash).or_default();
                let i = match same.iter().find(|&&i| out.distinct.packed(i) == words.as_slice()) {
                    Some(&i) => i,
                    None => {
                        let i = out.distinct.push_packed(&words)?;
                        same.push(i);
                        i
                    }
                };
                out.optimum.push(i);
                out.max.push(max);
                out.min.push(min);
            }
        }
        // Linear rewards keep each optimum's d feature expectations, not its n values.
        let evaluate = |x: &mut Occupancy, i: usize| -> Result<(Vec<f64>, f64), QueryError> {
            occupancy_into(model.mdp(), &out.distinct.get(i), x)?;
            let values = match model.rewards().expectations(x)? {
                Some(mu) => mu,
                None => model.rewards().values(x)?,
            };
            Ok((values, x.values().iter().sum()))
        };
        let distinct = out.distinct.len();
        let rows = if parallel {
            (0..distinct)
                .into_par_iter()
                .map_init(Occupancy::empty, evaluate)
                .collect::<Result<Vec<_>, _>>()?
        } else {
            let mut x = Occupancy::empty();
            (0..distinct).map(|i| evaluate(&mut x, i)).collect::<Result<Vec<_>, _>>()?
        };
        let linear = model.rewards().linear_parts().is_some();
        let mut table = Vec::with_capacity(rows.len() * rows.first().map_or(0, |r| r.0.len()));
        for (values, steps) in rows {
            table.extend(values);
            out.steps.push(steps);
        }
        out.values = if linear {
            DistinctValues::Linear { rewards: model.rewards().clone(), expectations: table }
        } else {
            DistinctValues::Table(table)
        };
        Ok(out)
    }

    /// pi*_r: the policy optimal for candidate r alone (ties to the lowest action), unpacked.
    pub fn policy(&self, r: usize) -> Policy {
        self.distinct.get(self.optimum[r])
    }

    /// The index among the distinct optima ([`CandidateOptima::distinct_policy`]) of
    /// candidate r's optimal policy.
    pub fn distinct_of(&self, r: usize) -> usize {
        self.optimum[r]
    }

    /// The number of distinct optimal policies.
    pub fn num_distinct(&self) -> usize {
        self.distinct.len()
    }

    /// The distinct optimal policy `i`, in order of the first candidate it is optimal for,
    /// unpacked (panics for i past [`CandidateOptima::num_distinct`], as a slice index).
    pub fn distinct_policy(&self, i: usize) -> Policy {
        self.distinct.get(i)
    }

    /// The distinct optimal policy `i` read in place, not unpacked: what trajectories and state
    /// marginals need of it (an i past [`CandidateOptima::num_distinct`] is their typed error,
    /// `MdpError::PolicyIndex`).
    pub fn distinct_view(&self, i: usize) -> evoi_mdp::PolicyRef<'_> {
        self.distinct.view(i)
    }

    /// The distinct optimal policy `i`'s action at state `s` (panics past the number of distinct
    /// optima or of states, as a slice index).
    pub fn distinct_action(&self, i: usize, s: evoi_mdp::StateId) -> evoi_mdp::ActionId {
        self.distinct.action(i, s)
    }

    /// V*_r = max over policies of V_r^pi, for every r.
    pub fn max_values(&self) -> &[f64] {
        &self.max
    }

    /// min over policies of V_r^pi, for every r.
    pub fn min_values(&self) -> &[f64] {
        &self.min
    }

    /// The expected number of steps of the distinct optimum `i` from the start distribution
    /// (its occupancy's total: discounted for a discounted model).
    pub fn expected_steps(&self, i: usize) -> f64 {
        self.steps[i]
    }

    /// The candidate whose optimum takes the most expected steps (the first such), with them.
    pub fn longest_optimum(&self) -> (usize, f64) {
        (0..self.n).fold((0, f64::NEG_INFINITY), |best, r| {
            let steps = self.steps[self.optimum[r]];
            if steps > best.1 { (r, steps) } else { best }
        })
    }

    /// V_r of the distinct optimum `i` ([`CandidateOptima::distinct_policy`]) for every r:
    /// read from the table, or for linear rewards computed from its feature expectations (the
    /// same bits as [`RewardUncertainMdp::values`] of the policy).
    pub fn values_of_distinct(&self, i: usize) -> Result<std::borrow::Cow<'_, [f64]>, QueryError> {
        Ok(match &self.values {
            DistinctValues::Table(t) => std::borrow::Cow::Borrowed(&t[i * self.n..(i + 1) * self.n]),
            DistinctValues::Linear { rewards, expectations } => {
                let d = expectations.len() / self.distinct.len().max(1);
                std::borrow::Cow::Owned(rewards.values_of_expectations(&expectations[i * d..(i + 1) * d])?)
            }
        })
    }

    /// The scale of the candidates' values: max over r of |V*_r| and |min_r|, the unit of every
    /// relative tolerance on values (0 only when every candidate's reward is 0).
    pub fn value_scale(&self) -> f64 {
        self.max.iter().chain(&self.min).fold(0.0_f64, |m, v| m.max(v.abs()))
    }

    /// `x`, or 0 when it is within rounding of 0 (1e-12 of the value scale): how a quantity
    /// that exact arithmetic keeps at or above 0 (a regret, an EVOI) is shown to a person.
    pub fn shown(&self, x: f64) -> f64 {
        if x.abs() <= 1e-12 * self.value_scale() { 0.0 } else { x }
    }
}
