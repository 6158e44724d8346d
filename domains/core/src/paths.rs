//! Paths as a person reads them: a policy's most likely path from the start, the most likely
//! start state, states numbered as the user numbered them, and notes on plans whose drawn paths
//! coincide.

use evoi_mdp::{Mdp, Policy, StateId};

/// The most likely path of a policy from the start: the most probable successor at each step
/// (of equally likely ones, the first listed), until a terminal state, or until it enters a
/// state it visited before (from there it repeats itself, the policy being deterministic).
pub fn likely_path(mdp: &Mdp, policy: &Policy) -> Vec<StateId> {
    let mut s = start_state(mdp);
    let mut path = vec![s];
    let mut seen = std::collections::HashSet::from([s]);
    for _ in 0..mdp.num_states() {
        if mdp.is_terminal(s) || (path.len() > 1 && !seen.insert(s)) {
            break;
        }
        let (succ, probs) = mdp.successors(s, policy.action(s));
        let best =
            probs.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1).then(b.0.cmp(&a.0))).map_or(0, |x| x.0);
        s = StateId::new(succ[best]);
        path.push(s);
    }
    path
}

/// The most likely start state (of equally likely ones, the last listed).
pub fn start_state(mdp: &Mdp) -> StateId {
    mdp.start_distribution().max_by(|a, b| a.1.total_cmp(&b.1)).map_or(StateId::new(0), |x| x.0)
}

/// A state as the user numbered it: the original state of an unrolled finite-horizon model (the
/// time step is its position along a path).
pub fn state_number(mdp: &Mdp, s: StateId) -> usize {
    mdp.layer_of(s).map_or(s.index(), |(_, base)| base.index())
}

/// Notes on plans whose drawn paths coincide, so that a person knows they differ elsewhere.
pub fn same_path_notes(paths: &[Vec<StateId>]) -> Vec<String> {
    let mut notes = Vec::new();
    for i in 0..paths.len() {
        for j in i + 1..paths.len() {
            if paths[i] == paths[j] {
                notes.push(format!(
                    "Plans {} and {} follow the same most likely path; they differ after less likely outcomes or from another start state.",
                    i + 1,
                    j + 1
                ));
            }
        }
    }
    notes
}
