//! The ascent backend of a greedy step: Theorem 2 used as a local search over candidate sets,
//! with a one-flip neighbourhood at the best fixed points.
//!
//! A step maximises g(pi) = sum_r psi_r max(V_r^pi - b_r, 0). With Z(pi) = {r : V_r^pi > b_r}
//! and pi' optimal for the psi-weighted mean reward of Z(pi),
//! g(pi') >= sum_{r in Z} psi_r (V_r^pi' - b_r) >= sum_{r in Z} psi_r (V_r^pi - b_r) = g(pi),
//! so the alternation Z -> pi_Z -> Z(pi_Z) never lowers the gain and stops where
//! Z(pi_Z) = Z (a fixed point). One move costs one exact solve and one evaluation of all n
//! candidates. The memo keeps pi_Z per Z in compact form (its d feature expectations under
//! linear rewards, its n values otherwise) while it stays within [`MEMO_BYTES`], and within a
//! step each Z's move (Z(pi_Z) and the gain), so that later steps and other climbs that meet
//! the same set solve nothing.

use std::collections::{HashMap, HashSet};
use std::sync::Arc;

use evoi_mdp::{policy_expectations, policy_values};
use evoi_query::{Belief, CandidateSet, Planner, RewardUncertainMdp};
use rayon::prelude::*;

use crate::PolicyQueryError;
use crate::tolerance::{Tolerances, candidate_scales};

/// The values of pi_Z for the sets met so far, and the buffers to solve more.
#[derive(Debug)]
pub(crate) struct Search<'a> {
    model: &'a RewardUncertainMdp,
    weights: Vec<f64>,
    /// max_r V*_r: a candidate whose best value is within its tolerance of b_r cannot gain.
    max: Vec<f64>,
    /// Each candidate's tolerance on its values, and the tolerance on gains.
    tol: Tolerances,
    planner: Planner<'a>,
    /// Buffer of state visits.
    visits: Vec<f64>,
    memo: HashMap<CandidateSet, Kept>,
    /// Bytes the memo holds ([`Search::remember`]), and the most it may hold.
    memo_bytes: usize,
    memo_budget: usize,
    /// Within the current step (one baseline b): each set's move, Z(pi_Z) and g(pi_Z).
    moves: HashMap<CandidateSet, Move>,
    /// Exact solves done.
    pub(crate) solves: usize,
}

impl<'a> Search<'a> {
    pub(crate) fn new(model: &'a RewardUncertainMdp, belief: &Belief, max: &[f64], tol: Tolerances) -> Self {
        Self {
            model,
            weights: belief.probabilities().to_vec(),
            max: max.to_vec(),
            tol,
            planner: Planner::new(model),
            visits: Vec::new(),
            memo: HashMap::new(),
            memo_bytes: 0,
            memo_budget: MEMO_BYTES,
            moves: HashMap::new(),
            solves: 0,
        }
    }

    /// The same search with a memo of at most `bytes` (for tests of the budget).
    #[cfg(test)]
    pub(crate) fn with_memo_budget(mut self, bytes: usize) -> Self {
        self.memo_budget = bytes;
        self
    }

    /// Keeps what the memo keeps of Z while the memo stays within its budget; past it, Z is
    /// solved again when met again (the same values: only time is lost).
    fn remember(&mut self, z: &CandidateSet, kept: Kept) {
        let bytes = kept.bytes() + z.universe().div_ceil(8) + MEMO_ENTRY_OVERHEAD;
        if self.memo_bytes + bytes <= self.memo_budget {
            self.memo_bytes += bytes;
            self.memo.insert(z.clone(), kept);
        }
    }

    /// V_r of pi_Z (the exact policy of Z's psi-weighted mean reward) for every r.
    pub(crate) fn values(&mut self, z: &CandidateSet) -> Result<Arc<[f64]>, PolicyQueryError> {
        if let Some(kept) = self.memo.get(z) {
            return kept.values(self.model);
        }
        let (kept, values) = evaluate(self.model, &mut self.planner, &mut self.visits, z, &self.weights)?;
        self.solves += 1;
        self.remember(z, kept);
        Ok(values)
    }

    /// Z's move against the baseline `best` of the current step: Z(pi_Z) and g(pi_Z).
    fn step_move(&mut self, z: &CandidateSet, best: &[f64]) -> Result<Move, PolicyQueryError> {
        if let Some(m) = self.moves.get(z) {
            return Ok(m.clone());
        }
        let values = self.values(z)?;
        let m = (self.gaining(&values, best), self.gain(&values, best));
        self.moves.insert(z.clone(), m.clone());
        Ok(m)
    }

    /// Climbs from each of `sets` on its own, in parallel, and keeps what the memo keeps of
    /// every set met and its move, so that the climbs [`Search::step`] then follows in order
    /// find them solved. Each set's values depend only on the set, so the results do not depend
    /// on the thread count; a speculative climb may solve a few sets the ordered climbs stop
    /// short of. A climb holds one set's n values at a time.
    fn prefetch(&mut self, sets: &[CandidateSet], best: &[f64]) -> Result<(), PolicyQueryError> {
        let mut missing: Vec<&CandidateSet> = sets.iter().filter(|z| !self.moves.contains_key(*z)).collect();
        missing.sort();
        missing.dedup();
        if missing.len() < 2 {
            return Ok(());
        }
        let (model, weights, memo, moves) = (self.model, &self.weights, &self.memo, &self.moves);
        let solved = missing
            .par_iter()
            .map_init(
                || (Planner::new(model), Vec::new()),
                |(planner, x), z| -> Result<Vec<Solved>, PolicyQueryError> {
                    let mut path: Vec<Solved> = Vec::new();
                    // Every set this climb met, solved before or not: a repeat ends it.
                    let mut seen: HashSet<CandidateSet> = HashSet::new();
                    let mut z = (*z).clone();
                    while path.len() < SPECULATIVE_MOVES && seen.insert(z.clone()) {
                        let next = match (moves.get(&z), memo.get(&z)) {
                            (Some((next, _)), _) => next.clone(),
                            (None, Some(kept)) => {
                                let values = kept.values(model)?;
                                let m = (
                                    gaining(weights, &values, best, &self.tol),
                                    gain_of(&values, best, weights),
                                );
                                path.push((z.clone(), None, m.clone()));
                                m.0
                            }
                            (None, None) => {
                                let (kept, values) = evaluate(model, planner, x, &z, weights)?;
                                let m = (
                                    gaining(weights, &values, best, &self.tol),
                                    gain_of(&values, best, weights),
                                );
                                path.push((z.clone(), Some(kept), m.clone()));
                                m.0
                            }
                        };
                        if next == z || next.is_empty() {
                            break;
                        }
                        z = next;
                    }
                    Ok(path)
                },
            )
            .collect::<Result<Vec<_>, _>>()?;
        for (z, kept, m) in solved.into_iter().flatten() {
            if let Some(kept) = kept
                && !self.memo.contains_key(&z)
            {
                self.solves += 1;
                self.remember(&z, kept);
            }
            self.moves.entry(z).or_insert(m);
        }
        Ok(())
    }

    /// Z(pi): the candidates of positive weight that pi serves better than b, beyond tolerance.
    pub(crate) fn gaining(&self, values: &[f64], best: &[f64]) -> CandidateSet {
        gaining(&self.weights, values, best, &self.tol)
    }

    /// g(pi) = sum_r psi_r max(V_r^pi - b_r, 0).
    pub(crate) fn gain(&self, values: &[f64], best: &[f64]) -> f64 {
        gain_of(values, best, &self.weights)
    }

    /// Follows Z -> Z(pi_Z) from `z` until a fixed point. `None` when the climb reaches a set
    /// already in `visited` (its climb is known) or a set nobody gains on.
    fn climb(
        &mut self,
        mut z: CandidateSet,
        best: &[f64],
        visited: &mut HashSet<CandidateSet>,
    ) -> Result<Option<(CandidateSet, f64)>, PolicyQueryError> {
        loop {
            let (next, gain) = self.step_move(&z, best)?;
            if next == z {
                return Ok(Some((z, gain)));
            }
            if next.is_empty() || !visited.insert(next.clone()) {
                return Ok(None);
            }
            z = next;
        }
    }

    /// The fixed points reached from the sets `starts`, then improved by one-flip moves at the
    /// `flips.points` best of them: add or remove one candidate, climb again, and move when
    /// the gain rises. Each pass tries the `flips.width` candidates nearest the boundary of Z,
    /// |psi_r (V_r - b_r)| smallest first: those whose flip changes the least, and so is most
    /// likely to lead to a neighbouring fixed point. Stops early once a gain is within
    /// tolerance of `upper`, a bound on the step's best gain. Returns every fixed point met,
    /// in the order found.
    pub(crate) fn step(
        &mut self,
        best: &[f64],
        starts: Vec<CandidateSet>,
        flips: Flips,
        upper: f64,
    ) -> Result<Vec<(CandidateSet, f64)>, PolicyQueryError> {
        let gain_tol = self.tol.gain(upper);
        let mut visited = HashSet::new();
        let mut points: Vec<(CandidateSet, f64)> = Vec::new();
        self.moves.clear();
        self.prefetch(&starts, best)?;
        for z in starts {
            if z.is_empty() || !visited.insert(z.clone()) {
                continue;
            }
            if let Some(point) = self.climb(z, best, &mut visited)? {
                points.push(point);
            }
        }
        let mut seeds = points.clone();
        seeds.sort_by(|a, b| b.1.total_cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
        seeds.truncate(flips.points);
        for (mut z, mut g) in seeds {
            'passes: while g < upper - gain_tol {
                let values = self.values(&z)?;
                let mut order: Vec<(f64, usize)> = (0..self.weights.len())
                    .filter(|&r| {
                        self.weights[r] > 0.0 && (z.contains(r) || self.max[r] > best[r] + self.tol.value(r))
                    })
                    .map(|r| ((self.weights[r] * (values[r] - best[r])).abs(), r))
                    .collect();
                order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                order.truncate(flips.width);
                let mut flipped_sets: Vec<CandidateSet> = order
                    .iter()
                    .map(|&(_, r)| z.toggled(r))
                    .filter(|f| !f.is_empty() && !visited.contains(f))
                    .collect();
                for chunk in flipped_sets.chunks_mut(FLIP_BATCH) {
                    self.prefetch(chunk, best)?;
                }
                for flipped in flipped_sets {
                    if !visited.insert(flipped.clone()) {
                        continue;
                    }
                    if let Some((z2, g2)) = self.climb(flipped, best, &mut visited)? {
                        points.push((z2.clone(), g2));
                        if g2 > g + gain_tol {
                            (z, g) = (z2, g2);
                            continue 'passes;
                        }
                    }
                }
                break;
            }
        }
        Ok(points)
    }
}

/// Flipped sets solved together (in parallel) before their climbs are followed in order.
const FLIP_BATCH: usize = 16;

/// A set's move against a step's baseline: Z(pi_Z) and g(pi_Z).
type Move = (CandidateSet, f64);

/// A set a speculative climb met, what the memo keeps of it when the climb solved it, and its
/// move.
type Solved = (CandidateSet, Option<Kept>, Move);

/// The most bytes the ascent's memo holds: the values or feature expectations it keeps, its
/// sets and [`MEMO_ENTRY_OVERHEAD`] an entry (1 GiB: at n = 10^4 candidates under dense rewards,
/// about 13,000 sets).
pub(crate) const MEMO_BYTES: usize = 1 << 30;

/// The bytes counted for an entry of the memo beside its set's bits and its numbers (the
/// table's slot and the two allocations' headers).
const MEMO_ENTRY_OVERHEAD: usize = 64;

/// What the memo keeps of pi_Z: 8d bytes under linear rewards, 8n otherwise.
#[derive(Debug)]
enum Kept {
    /// Its feature expectations mu; its values are W mu.
    Expectations(Box<[f64]>),
    /// Its value under every candidate (dense rewards).
    Values(Arc<[f64]>),
}

impl Kept {
    /// The bytes of its numbers.
    fn bytes(&self) -> usize {
        8 * match self {
            Kept::Expectations(mu) => mu.len(),
            Kept::Values(v) => v.len(),
        }
    }

    /// V_r of the policy for every r: the same bits as when it was solved.
    fn values(&self, model: &RewardUncertainMdp) -> Result<Arc<[f64]>, PolicyQueryError> {
        Ok(match self {
            Kept::Expectations(mu) => model.rewards().values_of_expectations(mu)?.into(),
            Kept::Values(v) => Arc::clone(v),
        })
    }
}

/// Solves pi_Z (the exact policy of Z's psi-weighted mean reward) and evaluates it: what the
/// memo keeps of it, and its values.
fn evaluate(
    model: &RewardUncertainMdp,
    planner: &mut Planner<'_>,
    visits: &mut Vec<f64>,
    z: &CandidateSet,
    weights: &[f64],
) -> Result<(Kept, Arc<[f64]>), PolicyQueryError> {
    planner.solve(&z.mask_weights(weights))?;
    let (mdp, rewards, policy) = (model.mdp(), model.rewards(), &planner.solution().policy);
    Ok(match policy_expectations(mdp, policy, rewards, visits)? {
        Some(mu) => {
            let values = rewards.values_of_expectations(&mu)?.into();
            (Kept::Expectations(mu.into()), values)
        }
        None => {
            let values: Arc<[f64]> = policy_values(mdp, policy, rewards, visits)?.into();
            (Kept::Values(Arc::clone(&values)), values)
        }
    })
}

/// A speculative climb ([`Search::prefetch`]) solves at most this many sets.
const SPECULATIVE_MOVES: usize = 64;

/// Z(pi) = {r : psi_r > 0 and V_r^pi > b_r + tol_r}.
fn gaining(weights: &[f64], values: &[f64], best: &[f64], tol: &Tolerances) -> CandidateSet {
    CandidateSet::from_fn(weights.len(), |r| weights[r] > 0.0 && values[r] > best[r] + tol.value(r))
}

/// How much of the one-flip neighbourhood the ascent searches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Flips {
    /// The number of best fixed points the moves start from (0: plain ascent).
    pub points: usize,
    /// The candidates tried per pass, nearest the boundary of Z first.
    pub width: usize,
}

impl Default for Flips {
    /// Three fixed points, 48 candidates a pass: every flip up to 48 candidates.
    fn default() -> Self {
        Self { points: 3, width: 48 }
    }
}

/// g = sum_r psi_r max(V_r - b_r, 0).
pub(crate) fn gain_of(values: &[f64], best: &[f64], weights: &[f64]) -> f64 {
    values.iter().zip(best).zip(weights).map(|((v, b), w)| w * (v - b).max(0.0)).sum()
}

/// One climb of the ascent from the set `start` against the baseline `best`, as the greedy
/// step runs it: the fixed point Z with Z(pi_Z) = Z that it reaches, and its gain. `None` if
/// the climb meets a set it has seen before without a fixed point (possible only through
/// ties), or a set on which no candidate gains.
pub fn local_ascent(
    model: &RewardUncertainMdp,
    belief: &Belief,
    best: &[f64],
    start: &CandidateSet,
) -> Result<Option<(CandidateSet, f64)>, PolicyQueryError> {
    let optima = model.candidate_optima()?;
    let tol = Tolerances::new(&candidate_scales(optima), belief.probabilities());
    let mut search = Search::new(model, belief, optima.max_values(), tol);
    let mut visited = HashSet::from([start.clone()]);
    search.climb(start.clone(), best, &mut visited)
}

#[cfg(test)]
mod tests {
    use evoi_query::CandidateSet;
    use evoi_rock::{RewardSetting, RockConfig};

    use super::{Flips, Search};
    use crate::tolerance::{Tolerances, candidate_scales};

    /// A memo that keeps nothing (its budget spent) gives every step the same fixed points and
    /// gains as one that keeps every set: it only solves again.
    #[test]
    fn a_memo_past_its_budget_changes_no_step() {
        for seed in 0..6_u64 {
            let inst = RockConfig::paper(8, RewardSetting::ALL[seed as usize % 3]).generate(seed).unwrap();
            let (model, belief) = (&inst.model, inst.model.prior());
            let optima = model.candidate_optima().unwrap();
            let best = optima.min_values().to_vec();
            let upper: f64 = belief
                .probabilities()
                .iter()
                .zip(optima.max_values())
                .zip(&best)
                .map(|((w, m), b)| w * (m - b))
                .sum();
            let n = belief.len();
            let starts: Vec<CandidateSet> = (0..n).map(|r| CandidateSet::from_fn(n, |q| q == r)).collect();
            let run = |budget: Option<usize>| {
                let tol = Tolerances::new(&candidate_scales(optima), belief.probabilities());
                let mut search = Search::new(model, belief, optima.max_values(), tol);
                if let Some(bytes) = budget {
                    search = search.with_memo_budget(bytes);
                }
                let points = search.step(&best, starts.clone(), Flips::default(), upper).unwrap();
                // A second step, against a higher baseline, meets the first's sets again.
                let middle: Vec<f64> =
                    best.iter().zip(optima.max_values()).map(|(lo, hi)| 0.5 * (lo + hi)).collect();
                let again = search.step(&middle, starts.clone(), Flips::default(), upper).unwrap();
                assert!(!again.is_empty());
                (points, again, search.solves, search.memo.len())
            };
            let (points, again, solves, held) = run(None);
            let (capped, capped_again, capped_solves, none) = run(Some(0));
            assert_eq!((&points, &again), (&capped, &capped_again), "seed {seed}");
            assert!(held > 0 && none == 0, "seed {seed}: {held} and {none} sets held");
            assert!(capped_solves > solves, "seed {seed}: {capped_solves} solves against {solves}");
        }
    }
}
