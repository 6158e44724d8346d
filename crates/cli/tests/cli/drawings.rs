//! What the terminal's drawings say about a cell and a path: each named feature's letter on its
//! cells in every round, every step of a cell entered twice, plans whose most likely paths
//! repeat without an end, and trajectory moves that slip, on a new user's garden.

use crate::common::evoi_env;

/// The garden of `tests/data/garden.toml`, discounted so that it loads.
fn garden() -> tempfile::NamedTempFile {
    let text = include_str!("../../../../tests/data/garden.toml")
        .replace("noise = 0.05", "noise = 0.05\ncriterion = \"discounted\"\ndiscount = 0.9");
    let mut file = tempfile::Builder::new().suffix(".toml").tempfile().unwrap();
    std::io::Write::write_all(&mut file, text.as_bytes()).unwrap();
    file
}

const WIDTH: usize = 8;
const HEIGHT: usize = 6;
const POND: [(usize, usize); 3] = [(3, 1), (3, 2), (4, 2)];
const ROSES: [(usize, usize); 3] = [(1, 3), (2, 3), (1, 4)];

/// The mark of cell (x, y) of panel `j` in a row of panels (`rows`: the grid's lines, north
/// first), each panel 2 * WIDTH + 1 columns and 3 apart.
fn mark(rows: &[&str], j: usize, x: usize, y: usize) -> char {
    rows[HEIGHT - 1 - y].chars().nth(j * (2 * WIDTH + 4) + 1 + 2 * x).unwrap_or(' ')
}

/// Whether `c` marks a path's step (or a cell it enters twice), which hides the cell's own mark.
fn on_path(c: char) -> bool {
    c.is_ascii_digit() || c.is_ascii_lowercase() || c == '*' || c == '&'
}

#[test]
fn every_round_marks_the_pond_cells_as_pond_and_the_legend_says_so() {
    let file = garden();
    let path = file.path().to_str().unwrap();
    for method in ["greedy", "query-projection"] {
        let (stdout, stderr, ok) = evoi_env(
            &["elicit", path, "--k", "2", "--rounds", "3", "--method", method, "--min-evoi", "0"],
            "1\n2\n1\n",
            &[("COLUMNS", "80")],
        );
        assert!(ok, "{stderr}");
        let rounds: Vec<&str> = stdout.split("== Round ").skip(1).collect();
        assert!(rounds.len() >= 2, "{method}:\n{stdout}");
        let mut pond_shown = 0;
        for round in rounds {
            let rows: Vec<&str> = round.lines().filter(|l| l.starts_with('|')).take(HEIGHT).collect();
            assert_eq!(rows.len(), HEIGHT, "{round}");
            assert!(round.contains("P pond") && round.contains("R roses"), "{round}");
            for j in 0..2 {
                for (x, y) in POND {
                    let c = mark(&rows, j, x, y);
                    assert!(c == 'P' || on_path(c), "{method}: pond cell ({x}, {y}) shows {c:?}:\n{round}");
                    pond_shown += usize::from(c == 'P');
                }
                for (x, y) in ROSES {
                    let c = mark(&rows, j, x, y);
                    assert!(c == 'R' || on_path(c), "{method}: rose cell ({x}, {y}) shows {c:?}:\n{round}");
                }
                // No other cell shows the pond's letter.
                for x in 0..WIDTH {
                    for y in 0..HEIGHT {
                        if mark(&rows, j, x, y) == 'P' {
                            assert!(POND.contains(&(x, y)), "({x}, {y}) marked P:\n{round}");
                        }
                    }
                }
            }
        }
        assert!(pond_shown > 0, "{method}: the pond is always under a path?\n{stdout}");
        assert!(stdout.contains("This question is worth "), "{stdout}");
    }
}

#[test]
fn plans_that_repeat_say_so_and_list_every_step_of_a_cell_entered_twice() {
    // The legend's entry for cells entered twice names the grid's mark for them.
    assert!(evoi_cli::LEGEND[3].starts_with(evoi_grid::REPEAT_MARK));
    let file = garden();
    let (stdout, stderr, ok) =
        evoi_env(&["query", file.path().to_str().unwrap(), "--k", "3"], "", &[("COLUMNS", "80")]);
    assert!(ok, "{stderr}");
    // Plan 1 goes north past the roses and comes back: step 6 enters the cell of step 4.
    let rows: Vec<&str> = stdout.lines().filter(|l| l.starts_with('|')).collect();
    let repeated =
        (0..WIDTH).flat_map(|x| (0..HEIGHT).map(move |y| (x, y))).find(|&(x, y)| mark(&rows, 0, x, y) == '&');
    let (x, y) = repeated.unwrap_or_else(|| panic!("no cell of plan 1 is entered twice:\n{stdout}"));
    let listed = format!("& plan 1 enters ({x}, {y}) at steps ");
    let line = stdout.lines().find(|l| l.starts_with(&listed)).unwrap_or_else(|| panic!("{stdout}"));
    let (j, m) = {
        let steps: Vec<usize> =
            line[listed.len()..].trim_end_matches('.').split(" and ").map(|n| n.parse().unwrap()).collect();
        (steps[0], steps[1])
    };
    assert!(j < m, "{line}");
    let text = stdout.replace("\n  ", " ");
    assert!(
        text.contains(&format!(
            "Plan 1 repeats from step {j} (step {m} returns there): along its most likely path it never reaches a terminal state."
        )),
        "{stdout}"
    );
}

#[test]
fn a_trajectory_move_that_slips_is_described_as_a_slip() {
    let file = garden();
    let path = file.path().to_str().unwrap();
    // Sampled trajectories with noise 0.05 slip now and then: some seed among the first few
    // shows one, and each slip names the direction actually moved.
    let mut slips = Vec::new();
    for seed in 1..=12 {
        let (stdout, stderr, ok) = evoi_env(
            &["query", path, "--k", "4", "--method", "query-projection", "--seed", &seed.to_string()],
            "",
            &[],
        );
        assert!(ok, "{stderr}");
        slips.extend(stdout.lines().filter(|l| l.contains(" but slips ")).map(str::to_string));
    }
    assert!(!slips.is_empty(), "no slip in 12 seeds");
    let directions = ["north", "south", "east", "west"];
    for line in &slips {
        for word in line.split(" but slips ").skip(1) {
            let dir = word.split(',').next().unwrap_or("").trim();
            assert!(directions.contains(&dir), "{line}");
        }
    }
}
