//! A trajectory's moves in words on a small grid without terminal cells: a move into the
//! grid's edge "is blocked", a move that never goes anywhere (a wait) is named as it is, and a
//! plan whose path repeats says so without claiming a terminal cell it never reaches.

use evoi_domain::{move_words, repeat_note};
use evoi_domain_file::load_str;
use evoi_grid::Cell;
use evoi_mdp::{ActionId, Trajectory};

const GRID: &str = "[grid]\nwidth = 3\nheight = 3\nstart = [0, 0]\ncriterion = \"discounted\"\ndiscount = 0.9\n\
    moves = [{ name = \"north\", offset = [0, 1] }, { name = \"east\", offset = [1, 0] }, { name = \"wait\", offset = [0, 0] }]\n\
    [[candidates]]\nname = \"a\"\ncells = [{ at = [2, 2], value = 1.0 }]\n";

#[test]
fn blocked_moves_waits_and_repeats_are_named() {
    let domain = load_str(GRID, "words.toml").unwrap();
    let g = domain.geometry().expect("a grid");
    let at = |x, y| g.state(Cell { x, y });
    let (north, east, wait) = (ActionId::new(0), ActionId::new(1), ActionId::new(2));
    let t = Trajectory::new(
        at(1, 0),
        vec![(east, at(2, 0)), (east, at(2, 0)), (wait, at(2, 0)), (north, at(2, 1))],
    );
    assert_eq!(move_words(&domain, &t), ["east", "tries east but is blocked", "wait", "north"]);
    let mdp = domain.model().mdp();
    let path = [at(0, 0), at(1, 0), at(0, 0)];
    assert_eq!(
        repeat_note("Plan 1", mdp, &path).as_deref(),
        Some("Plan 1 repeats from the start (step 2 returns there)."),
        "no terminal clause in a model without terminal states"
    );
}
