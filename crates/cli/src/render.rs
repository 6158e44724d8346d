//! The query as text for a person: plans drawn along their most likely paths, trajectories
//! drawn cell by cell on the grid with their steps in order and their moves in words (slips
//! named), cells marked by feature, a legend, wrapped to the terminal's width and optionally
//! coloured, and beliefs as names with probabilities.

use evoi_domain::Domain;
use evoi_grid::{Cell, DrawOptions, REPEAT_MARK, render_panels_with};
use evoi_mdp::{Mdp, Policy, StateId};
use evoi_methods::Asked;
use evoi_query::Belief;

use evoi_methods::MethodResult;

pub use evoi_domain::{likely_path, state_number};
use evoi_domain::{move_words, plan_notes, repeat_note};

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

/// [`plan_notes`] as lines under a drawing, wrapped to `width`.
fn plan_note_lines(mdp: &Mdp, paths: &[Vec<StateId>], width: usize) -> String {
    plan_notes(mdp, paths).into_iter().map(|n| wrap(&n, width.max(40), "  ") + "\n").collect()
}

/// How drawings are laid out for the terminal at hand.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Style {
    /// The widest line: panels wrap onto further rows to fit it.
    pub width: usize,
    /// ANSI colours.
    pub colour: bool,
}

impl Style {
    /// 80 columns, no colour.
    pub fn plain() -> Self {
        Self { width: 80, colour: false }
    }

    /// The width of `COLUMNS` when it is set (at least 20), else of the terminal that standard
    /// output is, else 80; colour when standard output is a terminal and `NO_COLOR` is unset or
    /// empty.
    pub fn detect() -> Self {
        use std::io::IsTerminal as _;
        let columns =
            std::env::var("COLUMNS").ok().and_then(|c| c.trim().parse::<usize>().ok()).map(|w| w.max(20));
        let terminal = || terminal_size::terminal_size().map(|(w, _)| usize::from(w.0).max(20));
        let no_colour = std::env::var_os("NO_COLOR").is_some_and(|v| !v.is_empty());
        Self {
            width: columns.or_else(terminal).unwrap_or(80),
            colour: std::io::stdout().is_terminal() && !no_colour,
        }
    }

    fn draw(&self) -> DrawOptions {
        DrawOptions { width: self.width, steps: true }
    }
}

/// What the marks of a drawing mean, entry by entry, but for the cells' own marks
/// ([`evoi_domain::CellMarks::legend`]), which come between the first two and the rest.
pub const LEGEND: [&str; 4] = [
    "S start",
    "# the episode ends there",
    "1-9 then a-z: the path's steps in order",
    "& a cell the path enters more than once (its steps are listed under the drawing)",
];

/// The legend of `drawing`: the entries of [`LEGEND`] and of the cells' own marks (`own`,
/// [`evoi_domain::CellMarks::legend`]) whose mark shows on one of its grid rows (the steps'
/// entry always).
pub fn legend_entries(own: &[String], drawing: &str) -> Vec<String> {
    let rows: Vec<&str> = drawing.lines().filter(|l| l.starts_with('|')).collect();
    let shows = |entry: &String| {
        let mark = entry.chars().next().unwrap_or(' ');
        entry == LEGEND[2] || rows.iter().any(|r| r.contains(mark))
    };
    LEGEND[..2]
        .iter()
        .map(|e| e.to_string())
        .chain(own.iter().cloned())
        .chain(LEGEND[2..].iter().map(|e| e.to_string()))
        .filter(shows)
        .collect()
}

/// `entries` as a legend, wrapped to `width` between entries (and within an entry only when it
/// is wider than a line).
pub fn legend(entries: &[String], width: usize) -> String {
    let mut lines: Vec<String> = vec!["Legend:".into()];
    for (i, entry) in entries.iter().enumerate() {
        let piece = format!("{entry}{}", if i + 1 == entries.len() { "." } else { ";" });
        let last = lines.len() - 1;
        if lines[last].chars().count() + 1 + piece.chars().count() <= width {
            lines[last].push(' ');
            lines[last].push_str(&piece);
            continue;
        }
        let mut line = String::from(" ");
        for word in piece.split(' ') {
            if line.chars().count() + 1 + word.chars().count() > width && !line.trim().is_empty() {
                lines.push(std::mem::replace(&mut line, String::from(" ")));
            }
            line.push(' ');
            line.push_str(word);
        }
        lines.push(line);
    }
    lines.join("\n") + "\n"
}

/// A drawing with ANSI colours on its grid rows: steps (and `&`) bold cyan, `+` green, `-` red,
/// `S` bold and `#` dim; feature letters as they are.
pub fn colourise(text: &str) -> String {
    let mut out = String::with_capacity(text.len() * 2);
    for line in text.split_inclusive('\n') {
        if !line.starts_with('|') {
            out.push_str(line);
            continue;
        }
        for ch in line.chars() {
            let code = match ch {
                '+' => Some("32"),
                '-' => Some("31"),
                'S' => Some("1"),
                '#' => Some("2"),
                '0'..='9' | 'a'..='z' | '*' => Some("1;36"),
                c if c == REPEAT_MARK => Some("1;36"),
                _ => None,
            };
            match code {
                Some(c) => {
                    let _ = std::fmt::Write::write_fmt(&mut out, format_args!("\x1b[{c}m{ch}\x1b[0m"));
                }
                None => out.push(ch),
            }
        }
    }
    out
}

/// A drawing of panels for a person: wrapped, marked by step (cells entered more than once
/// listed), cells marked by feature, with the legend under it and colours if the style has
/// them.
pub fn draw(
    domain: &Domain,
    geometry: evoi_grid::Geometry,
    start: Option<StateId>,
    panels: &[(String, Vec<Cell>, char)],
    style: &Style,
) -> String {
    let marks = domain.cell_marks();
    let drawn = render_panels_with(
        geometry,
        &background(domain, geometry, start, marks.marks),
        panels,
        &style.draw(),
    );
    // The lists of cells entered more than once, wrapped like the rest.
    let mut text: String = drawn
        .lines()
        .map(|l| if l.starts_with(REPEAT_MARK) { wrap(l, style.width.max(40), "  ") } else { l.to_string() } + "\n")
        .collect();
    let entries = legend_entries(&marks.legend, &text);
    text.push_str(&legend(&entries, style.width));
    if style.colour { colourise(&text) } else { text }
}

/// A plan drawn along its most likely path from the start, under `title`, with a note when
/// that path repeats itself; `None` without a grid.
pub fn draw_plan(domain: &Domain, plan: &Policy, title: &str, style: &Style) -> Option<String> {
    let g = domain.geometry()?;
    let mdp = domain.model().mdp();
    let states = likely_path(mdp, plan);
    let path: Vec<Cell> = states.iter().skip(1).map(|&s| g.cell(s)).collect();
    let start = mdp.start_distribution().next().map(|x| x.0);
    let mut text = draw(domain, g, start, &[(title.to_string(), path, '*')], style);
    if let Some(note) = repeat_note("The plan", mdp, &states) {
        text.push_str(&wrap(&note, style.width.max(40), "  "));
        text.push('\n');
    }
    Some(text)
}

/// The background of a grid drawing: `S` at the start, `#` on terminal cells, elsewhere the
/// cell's own mark (`marks`, [`Domain::cell_marks`]: its feature's letter, or `+` / `-`).
pub(crate) fn background(
    domain: &Domain,
    geometry: evoi_grid::Geometry,
    start: Option<StateId>,
    marks: Vec<char>,
) -> impl Fn(Cell) -> char + '_ {
    let cells = geometry.width * geometry.height;
    let mdp = domain.model().mdp();
    move |c: Cell| {
        let s = geometry.state(c);
        if Some(s) == start {
            return 'S';
        }
        if s.index() < mdp.num_states() && mdp.is_terminal(s) {
            return '#';
        }
        marks.get(s.index() % cells.max(1)).copied().unwrap_or('.')
    }
}

/// The query as text for a person.
pub fn render(domain: &Domain, result: &MethodResult, style: &Style) -> String {
    let mdp = domain.model().mdp();
    let describe = |states: &[StateId]| -> Vec<Cell> {
        domain.geometry().map(|g| states.iter().map(|&s| g.cell(s)).collect()).unwrap_or_default()
    };
    match &result.asked {
        Asked::Policies { policies, .. } => {
            let paths: Vec<Vec<StateId>> = policies.iter().map(|p| likely_path(mdp, p)).collect();
            match domain.geometry() {
                Some(g) => {
                    let start = paths.first().and_then(|p| p.first().copied());
                    let panels: Vec<(String, Vec<Cell>, char)> = paths
                        .iter()
                        .enumerate()
                        .map(|(j, p)| (format!("plan {}", j + 1), describe(&p[1..]), '*'))
                        .collect();
                    let mut text = draw(domain, g, start, &panels, style);
                    text.push_str("Each plan is drawn along its most likely path from S.\n");
                    text.push_str(&plan_note_lines(mdp, &paths, style.width));
                    text
                }
                None => {
                    let mut text: String = paths
                        .iter()
                        .enumerate()
                        .map(|(j, p)| format!("plan {}: states {}\n", j + 1, state_path(mdp, p)))
                        .collect();
                    text.push_str(&plan_note_lines(mdp, &paths, style.width));
                    text
                }
            }
        }
        Asked::Trajectories { query: q, .. } => {
            let Some(g) = domain.geometry() else {
                // A tabular model: each option as its states after the start.
                let mut text =
                    format!("Each option starts at state {} and visits:\n", state_number(mdp, q.start));
                for (j, t) in q.trajectories.iter().enumerate() {
                    let states: Vec<StateId> = t.states().collect();
                    text.push_str(&format!("  {}: states {}\n", j + 1, state_path(mdp, &states)));
                }
                return text;
            };
            let panels: Vec<(String, Vec<Cell>, char)> = q
                .trajectories
                .iter()
                .enumerate()
                .map(|(j, t)| (format!("option {}", j + 1), describe(&t.states().collect::<Vec<_>>()), '*'))
                .collect();
            let mut text = draw(domain, g, Some(q.start), &panels, style);
            let c = g.cell(q.start);
            text.push_str(&format!("Each option starts at S = ({}, {}) and moves:\n", c.x, c.y));
            for (j, t) in q.trajectories.iter().enumerate() {
                text.push_str(&format!("  {}: {}\n", j + 1, move_words(domain, t).join(", ")));
            }
            text
        }
    }
}

/// `text` wrapped at spaces to lines of at most `width` characters (a longer word stays
/// whole), each line after the first indented by `indent`.
pub(crate) fn wrap(text: &str, width: usize, indent: &str) -> String {
    let mut lines: Vec<String> = vec![String::new()];
    for word in text.split(' ') {
        let line = lines.last().map_or(0, |l| l.chars().count());
        let fits = line == 0 || line + 1 + word.chars().count() <= width;
        if !fits {
            lines.push(indent.to_string());
        }
        if let Some(l) = lines.last_mut() {
            if fits && line > 0 {
                l.push(' ');
            }
            l.push_str(word);
        }
    }
    lines.join("\n")
}

/// Most panels `--show-rewards` draws.
pub const REWARD_PANELS: usize = 12;

/// What the rewards mark, for `--show-rewards`: each named feature's cells (`x`), or, for a
/// domain without features, each candidate's rewarded (`+`) and penalised (`-`) cells; at most
/// [`REWARD_PANELS`] panels.
pub fn reward_panels(domain: &Domain, style: &Style) -> String {
    let Some(g) = domain.geometry() else {
        return "This model has no grid, so its rewards cannot be drawn.\n".into();
    };
    let cells = g.width * g.height;
    let blank = |_: Cell| '.';
    let (panels, of): (Vec<(String, Vec<Cell>, char)>, usize) = if !domain.features().is_empty() {
        let panels = domain
            .features()
            .iter()
            .take(REWARD_PANELS)
            .map(|f| (f.name.clone(), f.cells.iter().map(|&c| g.cell(StateId::new(c as u32))).collect(), 'x'))
            .collect();
        (panels, domain.features().len())
    } else {
        let mut panels = Vec::new();
        for (name, values) in
            domain.candidate_names().iter().zip(domain.cell_values()).take(REWARD_PANELS / 2)
        {
            let pick = |positive: bool| -> Vec<Cell> {
                (0..cells.min(values.len()))
                    .filter(|&c| if positive { values[c] > 0.0 } else { values[c] < 0.0 })
                    .map(|c| g.cell(StateId::new(c as u32)))
                    .collect()
            };
            panels.push((format!("{name} +"), pick(true), '+'));
            panels.push((format!("{name} -"), pick(false), '-'));
        }
        (panels, 2 * domain.cell_values().len())
    };
    if panels.is_empty() {
        return "This domain's rewards are not given cell by cell, so they cannot be drawn.\n".into();
    }
    let mut text = render_panels_with(g, &blank, &panels, &DrawOptions { width: style.width, steps: false });
    if of > panels.len() {
        text.push_str(&format!("(The first {} of {of} panels.)\n", panels.len()));
    }
    // Not coloured: its marks are not path steps.
    text
}

/// Most candidates a belief lists by name; past it, the most likely and a summary.
pub const BELIEF_LISTED: usize = 12;

/// The candidates a person is shown of `belief`: every one with weight, in the candidates'
/// order, or past [`BELIEF_LISTED`] of them the most likely, most likely first; with the
/// belief's summary.
pub(crate) fn listed_candidates(belief: &Belief) -> (Vec<usize>, evoi_query::BeliefSummary) {
    let s = belief.summary(BELIEF_LISTED);
    let rows = if s.support <= BELIEF_LISTED {
        belief.support().collect()
    } else {
        s.top.iter().map(|&(r, _)| r).collect()
    };
    (rows, s)
}

/// `name p` for every candidate with positive probability, in the candidates' order; past
/// [`BELIEF_LISTED`] of them, the most likely first, then how many more have weight, the
/// effective sample size and the entropy ([`Belief::summary`]).
pub fn format_belief(domain: &Domain, belief: &Belief) -> String {
    let names = domain.candidate_names();
    let (rows, s) = listed_candidates(belief);
    let p = belief.probabilities();
    let listed: Vec<String> = rows.iter().map(|&r| format!("{} {:.3}", names[r], p[r])).collect();
    if s.support <= BELIEF_LISTED {
        return listed.join(", ");
    }
    format!(
        "{}, and {} more with weight (effective sample size {:.1} of {} candidates, entropy {:.3} nats)",
        listed.join(", "),
        s.support - s.top.len(),
        s.effective_size,
        belief.len(),
        s.entropy
    )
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
