//! The state marginals of trajectory queries: each start state's per-step state distributions
//! under the candidates' optima, kept once per distinct sequence and shared by the candidates
//! whose optima act alike near the start.

use std::borrow::Cow;

use evoi_mdp::{Mdp, StateId};

use crate::StepMarginals;

/// The marginals of every distinct optimal policy from one start state, each distinct
/// sequence once.
#[derive(Debug, Clone, Default)]
pub(crate) struct Grouped {
    /// The distinct sequences, in order of the first optimum that has each.
    pub(crate) unique: Vec<StepMarginals>,
    /// `group[i]`: the index in `unique` of distinct optimum i's marginals.
    pub(crate) group: Vec<usize>,
}

/// `each` (one sequence of marginals per distinct optimum) with equal sequences kept once:
/// equal in every state and every bit of every probability.
pub(crate) fn group(each: Vec<StepMarginals>) -> Grouped {
    use std::hash::Hasher;
    let key = |m: &StepMarginals| {
        let mut h = std::hash::DefaultHasher::new();
        for step in m {
            h.write_usize(step.len());
            for &(s, p) in step {
                h.write_usize(s.index());
                h.write_u64(p.to_bits());
            }
        }
        h.finish()
    };
    let mut by_key: std::collections::HashMap<u64, Vec<usize>> = std::collections::HashMap::new();
    let mut out = Grouped { unique: Vec::new(), group: Vec::with_capacity(each.len()) };
    for m in each {
        let same = by_key.entry(key(&m)).or_default();
        let g = match same.iter().find(|&&g| same_bits(&out.unique[g], &m)) {
            Some(&g) => g,
            None => {
                let g = out.unique.len();
                out.unique.push(m);
                same.push(g);
                g
            }
        };
        out.group.push(g);
    }
    out
}

/// Whether two sequences of marginals hold the same states with the same bits.
fn same_bits(a: &StepMarginals, b: &StepMarginals) -> bool {
    a.len() == b.len()
        && a.iter().zip(b).all(|(x, y)| {
            x.len() == y.len()
                && x.iter().zip(y).all(|(&(s, p), &(t, q))| s == t && p.to_bits() == q.to_bits())
        })
}

/// Every candidate's step marginals from one start state ([`crate::TrajectoryContext::marginals`]),
/// stored once per distinct sequence of them.
#[derive(Debug, Clone)]
pub struct Marginals<'c> {
    pub(crate) grouped: Cow<'c, Grouped>,
    pub(crate) of: &'c [usize],
}

impl Marginals<'_> {
    /// Candidate r's marginals: the state distribution at each step under its optimal policy.
    pub fn of(&self, r: usize) -> &StepMarginals {
        &self.grouped.unique[self.group_of(r)]
    }

    /// The number of distinct sequences of marginals: at most the number of distinct optima,
    /// fewer when some act alike within the trajectory's reach.
    pub fn num_distinct(&self) -> usize {
        self.grouped.unique.len()
    }

    /// The index of candidate r's marginals among the distinct sequences.
    pub(crate) fn group_of(&self, r: usize) -> usize {
        self.grouped.group[self.of[r]]
    }

    /// The number of candidates.
    pub fn len(&self) -> usize {
        self.of.len()
    }

    /// Whether there are no candidates (never, for a context of a model).
    pub fn is_empty(&self) -> bool {
        self.of.is_empty()
    }
}

/// The non-terminal states within `length - 1` steps of `start` under any actions and outcomes
/// (`start` first): where the first `length` steps of a trajectory can take an action.
pub(crate) fn decision_states(mdp: &Mdp, start: StateId, length: usize) -> Vec<StateId> {
    let mut seen = std::collections::HashSet::from([start]);
    let mut level = vec![start];
    let mut out = Vec::new();
    for _ in 0..length {
        let mut next = Vec::new();
        for &s in &level {
            if mdp.is_terminal(s) {
                continue;
            }
            out.push(s);
            for a in mdp.actions() {
                for &t in mdp.successors(s, a).0 {
                    let t = StateId::new(t);
                    if seen.insert(t) {
                        next.push(t);
                    }
                }
            }
        }
        level = next;
    }
    out
}
