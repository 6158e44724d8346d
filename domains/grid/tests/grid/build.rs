//! Building grid worlds: the intended move and the noise of each noise rule, the side rule,
//! terminal rows and cells, and the errors of bad specifications.

use evoi_grid::*;
use evoi_mdp::{ActionId, StateDistance, StateId};

fn grid() -> GridWorld {
    GridSpec::northward(5, 30, Cell::new(2, 0), 0.05).build().unwrap()
}

fn row(world: &GridWorld, c: Cell, a: u32) -> Vec<(Cell, f64)> {
    let g = world.geometry();
    let (succ, probs) = world.mdp().successors(g.state(c), ActionId::new(a));
    succ.iter().zip(probs).map(|(&s, &p)| (g.cell(StateId::new(s)), p)).collect()
}

fn close(a: &[(Cell, f64)], b: &[(Cell, f64)]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.0 == y.0 && (x.1 - y.1).abs() < 1e-12)
}

#[test]
fn interior_rows_have_the_intended_move_and_noise() {
    let w = grid();
    let n = 0.05 / 3.0;
    // From (2, 5), north-east: (3, 6) with 0.95 + n, (2, 6) and (1, 6) with n each.
    let expected = [(Cell::new(1, 6), n), (Cell::new(2, 6), n), (Cell::new(3, 6), 0.95 + n)];
    assert!(close(&row(&w, Cell::new(2, 5), 1), &expected), "{:?}", row(&w, Cell::new(2, 5), 1));
}

#[test]
fn per_cell_noise_keeps_the_intended_probability_non_negative() {
    let spec = |noise| GridSpec {
        noise_rule: NoiseRule::PerReachableCell,
        ..GridSpec::northward(5, 30, Cell::new(2, 0), noise)
    };
    assert!(spec(0.5).build().is_ok(), "0.5 x 2 others = 1: the intended cell gets 0");
    assert_eq!(spec(0.6).build().unwrap_err(), GridError::NoisePerCell { noise: 0.6, moves: 3, others: 2 });
}

#[test]
fn moves_off_a_side_become_north_and_merge() {
    let w = grid();
    let n = 0.05 / 3.0;
    // West edge, north-west: becomes north; noise north-west also lands north.
    let expected = [(Cell::new(0, 1), 0.95 + 2.0 * n), (Cell::new(1, 1), n)];
    assert!(close(&row(&w, Cell::new(0, 0), 2), &expected), "{:?}", row(&w, Cell::new(0, 0), 2));
    // East edge, north-east.
    let expected = [(Cell::new(3, 8), n), (Cell::new(4, 8), 0.95 + 2.0 * n)];
    assert!(close(&row(&w, Cell::new(4, 7), 1), &expected));
    // Corner cells of the row below the top.
    let expected = [(Cell::new(3, 29), n), (Cell::new(4, 29), 0.95 + 2.0 * n)];
    assert!(close(&row(&w, Cell::new(4, 28), 0), &expected));
}

#[test]
fn top_row_is_terminal_and_the_model_is_acyclic() {
    let w = grid();
    let g = w.geometry();
    assert!((0..5).all(|x| w.mdp().is_terminal(g.state(Cell::new(x, 29)))));
    assert!(!w.mdp().is_terminal(g.state(Cell::new(0, 28))));
    assert!(w.mdp().topological_order().is_some());
    assert_eq!(w.mdp().start_distribution().collect::<Vec<_>>(), vec![(g.state(Cell::new(2, 0)), 1.0)]);
}

#[test]
fn manhattan_distance() {
    let g = grid().geometry();
    assert_eq!(g.distance(g.state(Cell::new(0, 0)), g.state(Cell::new(4, 29))), 33.0);
    assert_eq!(g.distance(g.state(Cell::new(3, 2)), g.state(Cell::new(3, 2))), 0.0);
}

#[test]
fn bad_specifications() {
    let ok = GridSpec::northward(5, 30, Cell::new(2, 0), 0.05);
    let mut s = ok.clone();
    s.width = 0;
    assert!(matches!(s.build(), Err(GridError::Size { .. })));
    let mut s = ok.clone();
    s.start = Cell::new(5, 0);
    assert!(matches!(s.build(), Err(GridError::CellOutside { x: 5, .. })));
    let mut s = ok.clone();
    s.noise = 1.5;
    assert!(matches!(s.build(), Err(GridError::Noise(_))));
    let mut s = ok.clone();
    s.off_grid = OffGrid::Fallback(3);
    assert!(matches!(s.build(), Err(GridError::Fallback { .. })));
    let mut s = ok.clone();
    s.moves.clear();
    assert!(matches!(s.build(), Err(GridError::NoMoves)));
    let mut s = ok.clone();
    (s.width, s.height) = (4000, 4000);
    s.moves = (0..64).map(|i| Move::new(&format!("m{i}"), 0, 1)).collect();
    assert!(matches!(s.build(), Err(GridError::TooLarge { .. })));
    // Without a terminal row, the episodic grid loops at the top forever.
    let mut s = ok;
    s.terminal_rows.clear();
    assert!(matches!(s.build(), Err(GridError::Loops { .. })));
}

#[test]
fn panels_render_side_by_side() {
    let g = Geometry { width: 3, height: 2 };
    let text = render_panels(
        g,
        &|c| if c == Cell::new(0, 0) { 'S' } else { '.' },
        &[("a".into(), vec![Cell::new(1, 1)], '1'), ("b".into(), vec![Cell::new(2, 1)], '2')],
    );
    assert_eq!(text, "a         b\n|. 1 .|   |. . 2|\n|S . .|   |S . .|\n");
}
