//! Grids as text: panels side by side, each a path over a background, wrapped onto rows that fit
//! a width, paths marked with one character or with their step numbers (cells entered more than
//! once listed with every step), and large grids drawn as a window around the paths.

use std::collections::HashMap;
use std::fmt::Write as _;

use crate::{Cell, Geometry};

/// Grids wider or taller than this are drawn as a window of this many columns or rows.
pub const DRAW_LIMIT: usize = 60;

/// How panels are laid out and their paths marked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DrawOptions {
    /// The widest line allowed: panels wrap onto further rows of panels to fit it (one panel per
    /// row at the least, however wide).
    pub width: usize,
    /// Mark each path cell with the step at which the path enters it ([`step_mark`]: 1-9, then
    /// a-z, then `*`) instead of the panel's own character; a cell entered more than once with
    /// [`REPEAT_MARK`], its steps listed under the drawing.
    pub steps: bool,
}

impl Default for DrawOptions {
    /// No wrapping, one character per panel.
    fn default() -> Self {
        Self { width: usize::MAX, steps: false }
    }
}

/// The mark of a cell a path enters more than once, when paths are marked by step.
pub const REPEAT_MARK: char = '&';

/// Most cells entered more than once that are listed per panel.
pub const REPEATS_LISTED: usize = 8;

/// The mark of step `i` (1-based) of a path: `1`-`9`, then `a`-`z`, then `*`.
pub fn step_mark(i: usize) -> char {
    match i {
        1..=9 => char::from(b'0' + i as u8),
        10..=35 => char::from(b'a' + (i - 10) as u8),
        _ => '*',
    }
}

/// Draws grids as text, north at the top, `panels` side by side. Each panel has a title and a
/// path of cells marked with `mark`; other cells show `background(cell)`. A grid wider or
/// taller than [`DRAW_LIMIT`] is drawn as a window of that size around the paths (from the
/// first cell of the first path where they spread further), with a last line saying which part
/// of the grid is shown; the cost is proportional to the cells drawn and the paths' lengths.
pub fn render_panels(
    geometry: Geometry,
    background: &dyn Fn(Cell) -> char,
    panels: &[(String, Vec<Cell>, char)],
) -> String {
    render_panels_with(geometry, background, panels, &DrawOptions::default())
}

/// [`render_panels`] with a layout: panels wrapped to `options.width`, and paths marked by step
/// when `options.steps`.
pub fn render_panels_with(
    geometry: Geometry,
    background: &dyn Fn(Cell) -> char,
    panels: &[(String, Vec<Cell>, char)],
    options: &DrawOptions,
) -> String {
    let first = panels.iter().find_map(|(_, path, _)| path.first().copied());
    let cells = || panels.iter().flat_map(|(_, path, _)| path.iter().copied());
    let xs = window(geometry.width, first.map(|c| c.x), cells().map(|c| c.x));
    let ys = window(geometry.height, first.map(|c| c.y), cells().map(|c| c.y));
    let w = xs.len();
    let panel_width = (2 * w + 1).max(panels.iter().map(|(t, _, _)| t.chars().count()).max().unwrap_or(0));
    // The steps (1-based) at which each panel's path enters each of its cells.
    let entered: Vec<HashMap<Cell, Vec<usize>>> = panels
        .iter()
        .map(|(_, path, _)| {
            let mut steps: HashMap<Cell, Vec<usize>> = HashMap::new();
            for (i, &c) in path.iter().enumerate() {
                steps.entry(c).or_default().push(i + 1);
            }
            steps
        })
        .collect();
    // The mark of each marked cell of each panel.
    let marked: Vec<HashMap<Cell, char>> = panels
        .iter()
        .zip(&entered)
        .map(|((_, _, mark), steps)| {
            steps
                .iter()
                .map(|(&c, at)| {
                    let m = match at.as_slice() {
                        _ if !options.steps => *mark,
                        [i] => step_mark(*i),
                        _ => REPEAT_MARK,
                    };
                    (c, m)
                })
                .collect()
        })
        .collect();
    let per_row = ((options.width.saturating_add(3)) / (panel_width + 3)).max(1);
    let mut out = String::new();
    for (row_index, (group, marks)) in panels.chunks(per_row).zip(marked.chunks(per_row)).enumerate() {
        if row_index > 0 {
            out.push('\n');
        }
        let mut titles = String::new();
        for (title, _, _) in group {
            let _ = write!(titles, "{title:<panel_width$}   ");
        }
        out.push_str(titles.trim_end());
        out.push('\n');
        for y in ys.clone().rev() {
            let mut line = String::new();
            for path in marks {
                let mut row = String::from("|");
                for x in xs.clone() {
                    let c = Cell::new(x, y);
                    row.push(path.get(&c).copied().unwrap_or_else(|| background(c)));
                    row.push(if x + 1 == xs.end { '|' } else { ' ' });
                }
                let _ = write!(line, "{row:<panel_width$}   ");
            }
            out.push_str(line.trim_end());
            out.push('\n');
        }
    }
    if options.steps {
        for ((title, _, _), steps) in panels.iter().zip(&entered) {
            out.push_str(&repeat_line(title, steps));
        }
    }
    if w < geometry.width || ys.len() < geometry.height {
        let _ = writeln!(
            out,
            "(Columns {}..={} and rows {}..={} of the {} x {} grid, around the paths.)",
            xs.start,
            xs.end - 1,
            ys.start,
            ys.end - 1,
            geometry.width,
            geometry.height
        );
    }
    out
}

/// `"{title} enters (x, y) at steps 2 and 5; ..."` for the cells a path enters more than
/// once (at most [`REPEATS_LISTED`], in the order first entered), or nothing.
fn repeat_line(title: &str, steps: &HashMap<Cell, Vec<usize>>) -> String {
    let mut repeated: Vec<(&Cell, &Vec<usize>)> = steps.iter().filter(|(_, at)| at.len() > 1).collect();
    if repeated.is_empty() {
        return String::new();
    }
    repeated.sort_by_key(|(_, at)| at[0]);
    let listed: Vec<String> = repeated
        .iter()
        .take(REPEATS_LISTED)
        .filter_map(|(c, at)| {
            let (last, rest) = at.split_last()?;
            let rest: Vec<String> = rest.iter().map(usize::to_string).collect();
            Some(format!("({}, {}) at steps {} and {last}", c.x, c.y, rest.join(", ")))
        })
        .collect();
    let more = match repeated.len().saturating_sub(REPEATS_LISTED) {
        0 => String::new(),
        1 => " and 1 more cell".to_string(),
        m => format!(" and {m} more cells"),
    };
    format!("{REPEAT_MARK} {title} enters {}{more}.\n", listed.join("; "))
}

/// The drawn range of one axis of `size` cells: all of it up to [`DRAW_LIMIT`]; otherwise the
/// span of `coords` with a margin of 2 when it fits, else [`DRAW_LIMIT`] cells from a little
/// before `anchor`.
fn window(size: usize, anchor: Option<usize>, coords: impl Iterator<Item = usize>) -> std::ops::Range<usize> {
    if size <= DRAW_LIMIT {
        return 0..size;
    }
    let (lo, hi) = coords.fold((usize::MAX, 0), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if lo > hi {
        // No paths: the first DRAW_LIMIT cells.
        return 0..DRAW_LIMIT;
    }
    let (lo, hi) = (lo.saturating_sub(2), (hi + 3).min(size));
    let start = if hi - lo <= DRAW_LIMIT { lo } else { anchor.unwrap_or(lo).saturating_sub(DRAW_LIMIT / 4) };
    let start = start.min(size - DRAW_LIMIT);
    let end = if hi - lo <= DRAW_LIMIT { hi.max(start + 1) } else { start + DRAW_LIMIT };
    start..end
}
