//! Building a model: its parts collected by [`MdpBuilder`] and validated at once, within the
//! size limits.

use super::{Criterion, Mdp, PROBABILITY_TOLERANCE};
use crate::{ActionId, MdpError, StateId};

/// Collects the parts of a model; [`MdpBuilder::build`] validates them all at once.
#[derive(Debug, Clone)]
pub struct MdpBuilder {
    num_states: usize,
    num_actions: usize,
    /// Per state-action pair, the (start, len) of its row in `entries`.
    rows: Vec<Option<(usize, usize)>>,
    entries: Vec<(usize, f64)>,
    terminal: Vec<usize>,
    start: Option<Vec<(usize, f64)>>,
    criterion: Criterion,
    /// Indices given out of range before rows could be stored.
    deferred: Option<MdpError>,
}

impl MdpBuilder {
    /// A model with `num_states` states and `num_actions` actions available in every
    /// non-terminal state; episodic unless [`MdpBuilder::criterion`] says otherwise.
    pub fn new(num_states: usize, num_actions: usize) -> Self {
        Self {
            num_states,
            num_actions,
            rows: vec![None; num_states.saturating_mul(num_actions)],
            entries: Vec::new(),
            terminal: Vec::new(),
            start: None,
            criterion: Criterion::Episodic,
            deferred: None,
        }
    }

    /// Sets T(state, action, .) to the given successors and probabilities (replacing an earlier
    /// row). Successors that repeat are merged; zero-probability ones are dropped.
    pub fn transition(
        &mut self,
        state: StateId,
        action: ActionId,
        successors: &[(StateId, f64)],
    ) -> &mut Self {
        if self.deferred.is_some() {
            return self;
        }
        if let Err(e) = self.check_pair(state, action, "transition") {
            self.deferred = Some(e);
            return self;
        }
        let start = self.entries.len();
        self.entries.extend(successors.iter().map(|&(s, p)| (s.index(), p)));
        self.rows[state.index() * self.num_actions + action.index()] = Some((start, successors.len()));
        self
    }

    /// Marks a state terminal: it has no actions and ends the episode.
    pub fn terminal(&mut self, state: StateId) -> &mut Self {
        self.terminal.push(state.index());
        self
    }

    /// Starts every episode in `state`.
    pub fn start(&mut self, state: StateId) -> &mut Self {
        self.start = Some(vec![(state.index(), 1.0)]);
        self
    }

    /// Starts episodes according to a distribution over states.
    pub fn start_distribution(&mut self, distribution: &[(StateId, f64)]) -> &mut Self {
        self.start = Some(distribution.iter().map(|&(s, p)| (s.index(), p)).collect());
        self
    }

    /// Sets the optimality criterion.
    pub fn criterion(&mut self, criterion: Criterion) -> &mut Self {
        self.criterion = criterion;
        self
    }

    fn check_pair(&self, state: StateId, action: ActionId, context: &str) -> Result<(), MdpError> {
        if state.index() >= self.num_states {
            return Err(MdpError::StateOutOfRange {
                context: context.to_string(),
                state: state.index(),
                states: self.num_states,
            });
        }
        if action.index() >= self.num_actions {
            return Err(MdpError::ActionOutOfRange {
                context: format!("{context} from state {}", state.index()),
                action: action.index(),
                actions: self.num_actions,
            });
        }
        Ok(())
    }

    /// Validates everything and builds the model.
    pub fn build(&self) -> Result<Mdp, MdpError> {
        if let Some(e) = &self.deferred {
            return Err(e.clone());
        }
        let (s_count, a_count) = (self.num_states, self.num_actions);
        if s_count == 0 || a_count == 0 {
            return Err(MdpError::Empty { states: s_count, actions: a_count });
        }
        let mut terminal = vec![false; s_count];
        for &t in &self.terminal {
            if t >= s_count {
                return Err(MdpError::StateOutOfRange {
                    context: "terminal state".into(),
                    state: t,
                    states: s_count,
                });
            }
            terminal[t] = true;
        }
        let start = self.start.as_ref().ok_or(MdpError::MissingStart)?;
        let start = normalised_distribution(start, s_count, || "start distribution".to_string())?;

        let mut offsets = Vec::with_capacity(s_count * a_count + 1);
        offsets.push(0u32);
        let mut succ_states: Vec<u32> = Vec::new();
        let mut succ_probs: Vec<f64> = Vec::new();
        for s in 0..s_count {
            for a in 0..a_count {
                let state = StateId::from_usize(s);
                let action = ActionId::from_usize(a);
                let row = self.rows[s * a_count + a];
                match (terminal[s], row) {
                    (true, Some(_)) => return Err(MdpError::TransitionFromTerminal { state, action }),
                    (false, None) => return Err(MdpError::MissingTransition { state, action }),
                    (true, None) => {}
                    (false, Some((begin, len))) => {
                        let context = || format!("transition from state {s}, action {a}");
                        for (succ, p) in
                            normalised_distribution(&self.entries[begin..begin + len], s_count, context)?
                        {
                            succ_states.push(succ as u32);
                            succ_probs.push(p);
                        }
                    }
                }
                let end = u32::try_from(succ_states.len()).map_err(|_| MdpError::Length {
                    what: "transition table",
                    got: succ_states.len(),
                    expected: u32::MAX as usize,
                })?;
                offsets.push(end);
            }
        }
        check_size(s_count, a_count, succ_states.len(), 1)?;
        let flat = Mdp {
            num_states: s_count,
            num_actions: a_count,
            offsets,
            succ_states,
            succ_probs,
            start,
            terminal,
            criterion: self.criterion,
            gamma: 1.0,
            topological_order: None,
            index_order: false,
            horizon: None,
        };
        match self.criterion {
            Criterion::Discounted(gamma) if !(gamma > 0.0 && gamma <= 1.0) => {
                Err(MdpError::BadDiscount { gamma })
            }
            Criterion::Discounted(gamma) if gamma < 1.0 => flat.with_order(gamma).checked_cyclic_size(),
            Criterion::Episodic | Criterion::Discounted(_) => {
                let mdp =
                    Mdp { criterion: Criterion::Episodic, ..flat }.with_order(1.0).checked_cyclic_size()?;
                if mdp.topological_order.is_none() {
                    mdp.check_proper()?;
                }
                Ok(mdp)
            }
            Criterion::FiniteHorizon(0) => Err(MdpError::ZeroHorizon),
            Criterion::FiniteHorizon(steps) => {
                check_size(s_count, a_count, flat.succ_states.len(), steps.saturating_add(1))?;
                Ok(flat.unroll(steps).with_order(1.0))
            }
        }
    }
}

/// The most state-action pairs a model may have (after unrolling a finite horizon): 2^25, about
/// 33.5 million. With [`MAX_TRANSITIONS`] it bounds a model to about 2 GB and one exact solve of
/// an acyclic model to about a second on one core.
pub const MAX_PAIRS: usize = 1 << 25;

/// The most transition entries (successor, probability) a model may have after unrolling: 2^27,
/// about 134 million (12 bytes each).
pub const MAX_TRANSITIONS: usize = 1 << 27;

/// Checks a model of `states` x `actions` pairs and `transitions` entries, repeated over `layers`
/// time steps, against [`MAX_PAIRS`] and [`MAX_TRANSITIONS`] before anything that size is built.
pub fn check_size(states: usize, actions: usize, transitions: usize, layers: usize) -> Result<(), MdpError> {
    let pairs = states as u128 * actions as u128 * layers as u128;
    let entries = transitions as u128 * layers as u128;
    if pairs > MAX_PAIRS as u128 {
        return Err(MdpError::TooLarge { what: "state-action pairs", count: pairs, max: MAX_PAIRS as u128 });
    }
    if entries > MAX_TRANSITIONS as u128 {
        return Err(MdpError::TooLarge {
            what: "transition entries",
            count: entries,
            max: MAX_TRANSITIONS as u128,
        });
    }
    Ok(())
}

/// Checks a sparse distribution over `0..n`, merges repeated entries, drops zeros, sorts by index.
fn normalised_distribution(
    entries: &[(usize, f64)],
    n: usize,
    context: impl Fn() -> String,
) -> Result<Vec<(usize, f64)>, MdpError> {
    let mut sum = 0.0;
    for &(s, p) in entries {
        if s >= n {
            return Err(MdpError::StateOutOfRange { context: context(), state: s, states: n });
        }
        if !(p.is_finite() && (0.0..=1.0 + PROBABILITY_TOLERANCE).contains(&p)) {
            return Err(MdpError::BadProbability {
                context: format!("{}, to state {s}", context()),
                value: p,
            });
        }
        sum += p;
    }
    if (sum - 1.0).abs() > PROBABILITY_TOLERANCE {
        return Err(MdpError::NotNormalised { context: context(), sum });
    }
    let mut merged: Vec<(usize, f64)> = entries.iter().copied().filter(|&(_, p)| p > 0.0).collect();
    merge_by_key(&mut merged);
    Ok(merged)
}

/// Sorts (key, weight) pairs by key and sums the weights of equal keys.
pub(crate) fn merge_by_key<K: Ord + Copy>(entries: &mut Vec<(K, f64)>) {
    entries.sort_by_key(|&(k, _)| k);
    entries.dedup_by(|later, kept| {
        if later.0 == kept.0 {
            kept.1 += later.1;
            true
        } else {
            false
        }
    });
}
