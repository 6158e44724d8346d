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

/// The largest `reachable:H` and `sample:N` a user may give.
pub const MAX_START_COUNT: usize = 1 << 40;

impl std::fmt::Display for StartStates {
    /// As the command line and the formats write it: `auto`, `all`, `reachable:H`,
    /// `sample:N:SEED`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Auto => f.write_str("auto"),
            Self::All => f.write_str("all"),
            Self::Reachable { steps } => write!(f, "reachable:{steps}"),
            Self::Sample { count, seed } => write!(f, "sample:{count}:{seed}"),
        }
    }
}

impl std::str::FromStr for StartStates {
    type Err = crate::TrajectoryError;

    /// `auto`, `all`, `reachable:H` or `sample:N[:SEED]` (seed 0 when not given).
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let bad = || crate::TrajectoryError::Starts { given: text.chars().take(60).collect() };
        let number = |v: &str| {
            v.parse::<u64>()
                .ok()
                .filter(|&n| n <= MAX_START_COUNT as u64 && n.to_string() == v)
                .ok_or_else(bad)
        };
        let parts: Vec<&str> = text.split(':').collect();
        match parts.as_slice() {
            ["auto"] => Ok(Self::Auto),
            ["all"] => Ok(Self::All),
            ["reachable", h] => Ok(Self::Reachable { steps: number(h)? as usize }),
            ["sample", n] | ["sample", n, _] => {
                let count = NonZeroUsize::new(number(n)? as usize).ok_or_else(bad)?;
                let seed = match parts.as_slice() {
                    ["sample", _, seed] => seed.parse::<u64>().map_err(|_| bad())?,
                    _ => 0,
                };
                Ok(Self::Sample { count, seed })
            }
            _ => Err(bad()),
        }
    }
}

#[cfg(feature = "serde")]
impl serde::Serialize for StartStates {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

#[cfg(feature = "serde")]
impl<'de> serde::Deserialize<'de> for StartStates {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let text = String::deserialize(deserializer)?;
        text.parse().map_err(serde::de::Error::custom)
    }
}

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
