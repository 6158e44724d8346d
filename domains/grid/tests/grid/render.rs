//! Drawing grids as text: whole grids up to the draw limit, a window around the paths with a
//! note beyond it, panels wrapped to a width, and steps marked in order, every step of a cell
//! entered more than once listed.

use evoi_grid::{
    Cell, DRAW_LIMIT, DrawOptions, Geometry, REPEATS_LISTED, render_panels, render_panels_with, step_mark,
};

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

#[test]
fn panels_wrap_to_the_width_and_mark_steps_in_order() {
    // The case: a 20-wide grid with k = 4 gave 173-column lines.
    let g = Geometry { width: 20, height: 6 };
    let path = |dx: usize| -> Vec<Cell> { (0..5).map(|y| Cell::new((y + dx) % 20, y + 1)).collect() };
    let panels: Vec<(String, Vec<Cell>, char)> =
        (0..4).map(|j| (format!("plan {}", j + 1), path(3 * j), '*')).collect();
    for (width, rows_of_panels) in [(80, 4), (200, 1), (100, 2)] {
        let text = render_panels_with(g, &|_| '.', &panels, &DrawOptions { width, steps: true });
        assert!(text.lines().all(|l| l.chars().count() <= width), "width {width}:\n{text}");
        let titles = text.lines().filter(|l| l.starts_with("plan")).count();
        assert_eq!(titles, rows_of_panels, "width {width}:\n{text}");
        for j in 1..=4 {
            assert!(text.contains(&format!("plan {j}")));
        }
        // Steps 1-5 in order along each path: row y + 1 holds step y + 1.
        let first_grid: Vec<&str> = text.lines().skip(1).take(6).collect();
        for step in 1..=5 {
            let line = first_grid[6 - 1 - step];
            assert!(line.contains(char::from(b'0' + step as u8)), "step {step}:\n{text}");
        }
    }
    // Narrower than one panel: one panel per row all the same.
    let text = render_panels_with(g, &|_| '.', &panels, &DrawOptions { width: 10, steps: false });
    assert_eq!(text.lines().filter(|l| l.starts_with("plan")).count(), 4);
    // A revisited cell is marked `&` and its steps are listed under the drawing.
    let small = Geometry { width: 3, height: 1 };
    let back = vec![Cell::new(1, 0), Cell::new(2, 0), Cell::new(1, 0)];
    let text = render_panels_with(
        small,
        &|_| '.',
        &[("p".into(), back, '*')],
        &DrawOptions { width: 80, steps: true },
    );
    assert_eq!(text.lines().nth(1), Some("|. & 2|"), "{text}");
    assert_eq!(text.lines().nth(2), Some("& p enters (1, 0) at steps 1 and 3."), "{text}");
    assert_eq!(text.lines().count(), 3, "{text}");
    // Without step marks, nothing is listed.
    let plain = render_panels(small, &|_| '.', &[("p".into(), vec![Cell::new(1, 0), Cell::new(1, 0)], '*')]);
    assert_eq!(plain, "p\n|. * .|\n");
    assert_eq!((step_mark(9), step_mark(10), step_mark(35), step_mark(36)), ('9', 'a', 'z', '*'));
}

#[test]
fn every_step_of_a_cell_entered_more_than_once_is_listed_up_to_a_limit() {
    // A path back and forth along a row: x = 0, 1, 2, 1, 0, 1, 2 visits (1, 0) at steps 2, 4 and 6.
    let g = Geometry { width: 3, height: 1 };
    let xs = [0, 1, 2, 1, 0, 1, 2];
    let path: Vec<Cell> = xs.iter().map(|&x| Cell::new(x, 0)).collect();
    let text = render_panels_with(
        g,
        &|_| '.',
        &[("plan 1".into(), path, '*')],
        &DrawOptions { width: 80, steps: true },
    );
    assert_eq!(
        text.lines().nth(2),
        Some("& plan 1 enters (0, 0) at steps 1 and 5; (1, 0) at steps 2, 4 and 6; (2, 0) at steps 3 and 7."),
        "{text}"
    );
    // A path through more repeated cells than are listed says how many more there are.
    let wide = Geometry { width: 20, height: 1 };
    let there: Vec<Cell> = (0..20).chain((0..20).rev()).map(|x| Cell::new(x, 0)).collect();
    let text = render_panels_with(
        wide,
        &|_| '.',
        &[("p".into(), there, '*')],
        &DrawOptions { width: 80, steps: true },
    );
    let line = text.lines().nth(2).unwrap();
    assert_eq!(line.matches(" at steps ").count(), REPEATS_LISTED, "{line}");
    assert!(line.ends_with(&format!(" and {} more cells.", 20 - REPEATS_LISTED)), "{line}");
}
