//! Drawing grids as text: whole grids up to the draw limit, and a window around the paths with
//! a note beyond it.

use evoi_grid::{Cell, DRAW_LIMIT, Geometry, render_panels};

#[test]
fn small_grids_are_drawn_whole_and_large_ones_as_a_window_around_the_paths() {
    let small = Geometry { width: 5, height: 30 };
    let text = render_panels(small, &|_| '.', &[("p".into(), vec![Cell::new(2, 1)], '*')]);
    assert_eq!(text.lines().count(), 31);
    assert!(!text.contains("grid, around"));

    let big = Geometry { width: 1000, height: 1000 };
    // A short path: the window is its span with a margin of 2.
    let path: Vec<Cell> = (1..6).map(|y| Cell::new(500, y)).collect();
    let text =
        render_panels(big, &|c| if c == Cell::new(500, 0) { 'S' } else { '.' }, &[("p".into(), path, '*')]);
    let lines: Vec<&str> = text.lines().collect();
    assert!(
        lines.last().unwrap().contains("Columns 498..=502 and rows 0..=7 of the 1000 x 1000 grid"),
        "{text}"
    );
    assert_eq!(lines.len(), 1 + 8 + 1);
    assert!(lines[8].contains('S') && lines[7].contains('*'));
    // A path up the whole grid: DRAW_LIMIT rows from a little below its first cell.
    let long: Vec<Cell> = (1..1000).map(|y| Cell::new(10 + y % 3, y)).collect();
    let text = render_panels(big, &|_| '.', &[("a".into(), long.clone(), '1'), ("b".into(), long, '2')]);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1 + DRAW_LIMIT + 1);
    assert!(
        lines.last().unwrap().contains(&format!("rows 0..={}", DRAW_LIMIT - 1)),
        "{}",
        lines.last().unwrap()
    );
    assert!(lines.iter().all(|l| l.chars().count() <= 2 * (2 * DRAW_LIMIT + 1) + 3));
}

#[test]
fn a_large_grid_without_paths_draws_its_first_window() {
    let big = Geometry { width: 100, height: 100 };
    let text = render_panels(big, &|_| '.', &[("nothing".into(), Vec::new(), '*')]);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1 + DRAW_LIMIT + 1);
    assert!(lines.last().unwrap().contains(&format!("Columns 0..={0} and rows 0..={0}", DRAW_LIMIT - 1)));
}
