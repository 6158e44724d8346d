//! Paths as a person reads them: a policy's most likely path from the start, the most likely
//! start state, states numbered as the user numbered them, notes on plans whose drawn paths
//! coincide or repeat, and a trajectory's moves in words, slips included.

use evoi_mdp::{ActionId, Mdp, Policy, StateId, Trajectory};

use crate::Domain;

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
        s = likely_successor(mdp, s, policy.action(s));
        path.push(s);
    }
    path
}

/// Where trying `a` in `s` most likely leads: the most probable successor (of equally likely
/// ones, the first listed; `s` itself when the pair has none).
pub fn likely_successor(mdp: &Mdp, s: StateId, a: ActionId) -> StateId {
    let (succ, probs) = mdp.successors(s, a);
    probs
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1).then(b.0.cmp(&a.0)))
        .map_or(s, |(i, _)| StateId::new(succ[i]))
}

/// The step from which a [`likely_path`] repeats itself: `Some(j)` when its last state is not
/// terminal and is the state of step j (0 for the start), entered again at the last step.
pub fn repeats_from(mdp: &Mdp, path: &[StateId]) -> Option<usize> {
    let (&last, before) = path.split_last()?;
    if mdp.is_terminal(last) {
        return None;
    }
    before.iter().position(|&s| s == last)
}

/// Notes on plans drawn along their most likely paths (`paths[j]` of plan j + 1, the start
/// first): pairs that follow the same path ([`same_path_notes`]), then each plan whose path
/// repeats from a step without reaching a terminal state.
pub fn plan_notes(mdp: &Mdp, paths: &[Vec<StateId>]) -> Vec<String> {
    let mut notes = same_path_notes(paths);
    for (j, path) in paths.iter().enumerate() {
        notes.extend(repeat_note(&format!("Plan {}", j + 1), mdp, path));
    }
    notes
}

/// `"{label} repeats from step j ..."` for a path that [`repeats_from`] a step, adding that it
/// never reaches a terminal state when the model has one.
pub fn repeat_note(label: &str, mdp: &Mdp, path: &[StateId]) -> Option<String> {
    let j = repeats_from(mdp, path)?;
    let from = if j == 0 { "the start".to_string() } else { format!("step {j}") };
    let never = if mdp.states().any(|s| mdp.is_terminal(s)) {
        ": along its most likely path it never reaches a terminal state"
    } else {
        ""
    };
    Some(format!("{label} repeats from {from} (step {} returns there){never}.", path.len() - 1))
}

/// A trajectory's moves in words, one per step: the move's name where the step went where
/// trying it most likely leads ([`likely_successor`]) and that is elsewhere, `tries east but
/// is blocked` on a grid where it most likely leads nowhere, else `tries north but slips east`
/// (on a grid, the direction actually moved, `stays put`, or the cell reached; elsewhere, the
/// state reached).
pub fn move_words(domain: &Domain, trajectory: &Trajectory) -> Vec<String> {
    let mdp = domain.model().mdp();
    let name =
        |a: ActionId| domain.action_names().get(a.index()).cloned().unwrap_or_else(|| a.index().to_string());
    let mut at = trajectory.start();
    let mut words = Vec::with_capacity(trajectory.steps().len());
    for &(a, next) in trajectory.steps() {
        let tried = name(a);
        let likely = likely_successor(mdp, at, a);
        let stays = domain.geometry().is_some_and(|g| g.cell(next) == g.cell(at));
        // A move into a wall or the grid's edge (not a move that never goes anywhere, as a
        // "wait" does).
        if next == likely && stays && moves_somewhere(domain, a) {
            words.push(format!("tries {tried} but is blocked"));
        } else if next == likely {
            words.push(tried);
        } else {
            let went = match domain.geometry() {
                Some(g) => {
                    let (from, to) = (g.cell(at), g.cell(next));
                    let (dx, dy) = (to.x as i64 - from.x as i64, to.y as i64 - from.y as i64);
                    match compass(dx, dy) {
                        Some("") => "stays put".to_string(),
                        Some(dir) => format!("slips {dir}"),
                        None => format!("slips to ({}, {})", to.x, to.y),
                    }
                }
                None => format!("reaches state {} instead", domain.state_number(next)),
            };
            words.push(format!("tries {tried} but {went}"));
        }
        at = next;
    }
    words
}

/// Whether trying `a` most likely leads to another cell from some state (scanned until one is
/// found, so at once for a real move).
fn moves_somewhere(domain: &Domain, a: ActionId) -> bool {
    let (mdp, Some(g)) = (domain.model().mdp(), domain.geometry()) else { return true };
    mdp.states().any(|s| !mdp.is_terminal(s) && g.cell(likely_successor(mdp, s, a)) != g.cell(s))
}

/// The direction of a move of at most one cell on each axis (`""` for none), y to the north.
fn compass(dx: i64, dy: i64) -> Option<&'static str> {
    Some(match (dx, dy) {
        (0, 0) => "",
        (0, 1) => "north",
        (0, -1) => "south",
        (1, 0) => "east",
        (-1, 0) => "west",
        (1, 1) => "north-east",
        (-1, 1) => "north-west",
        (1, -1) => "south-east",
        (-1, -1) => "south-west",
        _ => return None,
    })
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
