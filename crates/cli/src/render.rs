//! The query as text for a person: plans drawn along their most likely paths, trajectories
//! drawn cell by cell on the grid, and beliefs as names with probabilities.

use evoi_domain_file::LoadedDomain;
use evoi_grid::{Cell, render_panels};
use evoi_mdp::{Mdp, Policy, StateId};
use evoi_methods::Asked;
use evoi_query::Belief;

use crate::Chosen;

/// The most likely path of a policy from the start: the most probable successor at each step,
/// until a terminal state (or as many steps as there are states).
pub fn likely_path(mdp: &Mdp, policy: &Policy) -> Vec<StateId> {
    let mut s = mdp.start_distribution().max_by(|a, b| a.1.total_cmp(&b.1)).map_or(StateId::new(0), |x| x.0);
    let mut path = vec![s];
    for _ in 0..mdp.num_states() {
        if mdp.is_terminal(s) {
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

/// A state as the user numbered it: the original state of an unrolled finite-horizon model (the
/// time step is its position along a path).
pub fn state_number(mdp: &Mdp, s: StateId) -> usize {
    mdp.layer_of(s).map_or(s.index(), |(_, base)| base.index())
}

/// Paths longer than this many states are written as their first states and their last.
pub const PATH_SHOWN: usize = 40;

/// A path of a tabular model as text, `0 -> 3 -> 7`, states numbered as the user numbered them;
/// past [`PATH_SHOWN`] states, the first ones, how many are left out, and the last.
pub fn state_path(mdp: &Mdp, path: &[StateId]) -> String {
    let number = |s: &StateId| state_number(mdp, *s).to_string();
    if path.len() <= PATH_SHOWN {
        return path.iter().map(number).collect::<Vec<_>>().join(" -> ");
    }
    let head: Vec<String> = path[..PATH_SHOWN - 1].iter().map(number).collect();
    let last = path.last().map(number).unwrap_or_default();
    format!("{} -> ... ({} more) -> {last}", head.join(" -> "), path.len() - PATH_SHOWN)
}

/// A note under plans whose drawn paths coincide, so that a person knows they differ elsewhere.
fn same_path_note(paths: &[Vec<StateId>]) -> String {
    let mut note = String::new();
    for i in 0..paths.len() {
        for j in i + 1..paths.len() {
            if paths[i] == paths[j] {
                note.push_str(&format!(
                    "Plans {} and {} follow the same most likely path; they differ after less likely outcomes or from another start state.\n",
                    i + 1,
                    j + 1
                ));
            }
        }
    }
    note
}

/// The background of a grid drawing: `S` at the start, `+` where some candidate has a positive
/// reward, `-` where all rewards are negative, `.` elsewhere.
pub(crate) fn background(
    domain: &LoadedDomain,
    geometry: evoi_grid::Geometry,
    start: Option<StateId>,
) -> impl Fn(Cell) -> char + '_ {
    let cells = geometry.width * geometry.height;
    let marks = domain.cell_marks();
    move |c: Cell| {
        let s = geometry.state(c);
        if Some(s) == start {
            return 'S';
        }
        marks.get(s.index() % cells.max(1)).copied().unwrap_or('.')
    }
}

fn mark(j: usize) -> char {
    char::from_digit((j + 1) as u32 % 36, 36).unwrap_or('#')
}

/// The query as text for a person.
pub fn render(domain: &LoadedDomain, chosen: &Chosen) -> String {
    let mdp = domain.model.mdp();
    let describe = |states: &[StateId]| -> Vec<Cell> {
        domain.geometry.map(|g| states.iter().map(|&s| g.cell(s)).collect()).unwrap_or_default()
    };
    match &chosen.result.asked {
        Asked::Policies { policies, .. } => {
            let paths: Vec<Vec<StateId>> = policies.iter().map(|p| likely_path(mdp, p)).collect();
            match domain.geometry {
                Some(g) => {
                    let start = paths.first().and_then(|p| p.first().copied());
                    let panels: Vec<(String, Vec<Cell>, char)> = paths
                        .iter()
                        .enumerate()
                        .map(|(j, p)| (format!("plan {}", j + 1), describe(&p[1..]), mark(j)))
                        .collect();
                    let mut text = render_panels(g, &background(domain, g, start), &panels);
                    text.push_str("Each plan is drawn along its most likely path; S is the start.\n");
                    text.push_str(&same_path_note(&paths));
                    text
                }
                None => {
                    let mut text: String = paths
                        .iter()
                        .enumerate()
                        .map(|(j, p)| format!("plan {}: states {}\n", j + 1, state_path(mdp, p)))
                        .collect();
                    text.push_str(&same_path_note(&paths));
                    text
                }
            }
        }
        Asked::Trajectories { query: q, .. } => {
            let Some(g) = domain.geometry else {
                // Trajectory methods need a grid's distance, so this is not reached; say what
                // was asked rather than fail.
                let states: Vec<String> = q
                    .trajectories
                    .iter()
                    .map(|t| format!("{:?}", t.states().map(|s| s.index()).collect::<Vec<_>>()))
                    .collect();
                return format!("trajectories from state {}: {}\n", q.start.index(), states.join(", "));
            };
            let panels: Vec<(String, Vec<Cell>, char)> = q
                .trajectories
                .iter()
                .enumerate()
                .map(|(j, t)| {
                    (format!("option {}", j + 1), describe(&t.states().collect::<Vec<_>>()), mark(j))
                })
                .collect();
            let mut text = render_panels(g, &background(domain, g, Some(q.start)), &panels);
            let c = g.cell(q.start);
            text.push_str(&format!("Each option starts at S = ({}, {}) and moves:\n", c.x, c.y));
            for (j, t) in q.trajectories.iter().enumerate() {
                let moves: Vec<&str> =
                    t.steps().iter().map(|(a, _)| domain.moves[a.index()].as_str()).collect();
                text.push_str(&format!("  {}: {}\n", j + 1, moves.join(", ")));
            }
            text
        }
    }
}

/// `name: p` for every candidate with positive probability.
pub fn format_belief(domain: &LoadedDomain, belief: &Belief) -> String {
    domain
        .candidate_names
        .iter()
        .zip(belief.probabilities())
        .filter(|(_, p)| **p > 0.0)
        .map(|(n, p)| format!("{n} {p:.3}"))
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use evoi_mdp::{ActionId, MdpBuilder};

    #[test]
    fn long_paths_show_their_first_states_and_their_last() {
        let states = 100;
        let mut b = MdpBuilder::new(states, 1);
        for s in 0..states - 1 {
            b.transition(StateId::new(s as u32), ActionId::new(0), &[(StateId::new(s as u32 + 1), 1.0)]);
        }
        b.terminal(StateId::new(states as u32 - 1)).start(StateId::new(0));
        let mdp = b.build().unwrap();
        let path: Vec<StateId> = (0..states as u32).map(StateId::new).collect();
        assert_eq!(state_path(&mdp, &path[..3]), "0 -> 1 -> 2");
        let long = state_path(&mdp, &path);
        assert!(long.starts_with("0 -> 1 -> ") && long.ends_with("38 -> ... (60 more) -> 99"), "{long}");
        assert_eq!(state_path(&mdp, &path[..PATH_SHOWN]).matches("->").count(), PATH_SHOWN - 1);
    }
}
