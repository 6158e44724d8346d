//! Which states a trajectory query may start from: every state (the paper), those reachable
//! from the model's start within a number of steps, or a seeded sample, so that models with
//! hundreds of thousands of states are scored at a chosen number of starts.

use std::num::NonZeroUsize;

use evoi_mdp::{Mdp, StateId};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The start states a trajectory method scores (among the states with room for the
/// trajectory's steps).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum StartStates {
    /// Every state with room for the steps (the paper's experiments).
    All,
    /// The states reachable from the model's start distribution within `steps` steps, under
    /// any actions and outcomes.
    Reachable {
        /// Steps from the start.
        steps: usize,
    },
    /// `count` states drawn uniformly without replacement (all of them if there are fewer),
    /// from a ChaCha8 stream of `seed`.
    Sample {
        /// States drawn.
        count: NonZeroUsize,
        /// Seed of the draw.
        seed: u64,
    },
    /// [`StartStates::All`] when at most [`AUTO_ALL`] states qualify, otherwise a sample of
    /// [`AUTO_SAMPLE`] of them with seed 0 (the default).
    #[default]
    Auto,
}

/// [`StartStates::Auto`] scores every state up to this many.
pub const AUTO_ALL: usize = 10_000;
/// [`StartStates::Auto`] samples this many states on larger models.
pub const AUTO_SAMPLE: usize = 1_000;

impl StartStates {
    /// The chosen states among `eligible` (in index order), returned in index order.
    pub(crate) fn select(self, mdp: &Mdp, eligible: Vec<StateId>) -> Vec<StateId> {
        match self {
            Self::All => eligible,
            Self::Auto if eligible.len() <= AUTO_ALL => eligible,
            Self::Auto => sample(eligible, AUTO_SAMPLE, 0),
            Self::Sample { count, seed } => sample(eligible, count.get(), seed),
            Self::Reachable { steps } => {
                let within = reachable(mdp, steps);
                eligible.into_iter().filter(|s| within[s.index()]).collect()
            }
        }
    }
}

fn sample(eligible: Vec<StateId>, count: usize, seed: u64) -> Vec<StateId> {
    if count >= eligible.len() {
        return eligible;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut picked: Vec<usize> = rand::seq::index::sample(&mut rng, eligible.len(), count).into_vec();
    picked.sort_unstable();
    picked.into_iter().map(|i| eligible[i]).collect()
}

/// States reachable from the start distribution within `steps` steps.
fn reachable(mdp: &Mdp, steps: usize) -> Vec<bool> {
    let mut seen = vec![false; mdp.num_states()];
    let mut frontier: Vec<StateId> = mdp.start_distribution().map(|(s, _)| s).collect();
    for s in &frontier {
        seen[s.index()] = true;
    }
    for _ in 0..steps {
        let mut next = Vec::new();
        for &s in frontier.iter().filter(|&&s| !mdp.is_terminal(s)) {
            for a in mdp.actions() {
                for &t in mdp.successors(s, a).0 {
                    if !seen[t as usize] {
                        seen[t as usize] = true;
                        next.push(StateId::new(t));
                    }
                }
            }
        }
        if next.is_empty() {
            break;
        }
        frontier = next;
    }
    seen
}
