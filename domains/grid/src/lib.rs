//! Grid worlds: a width-by-height grid, named moves as offsets, a boundary rule, action noise and
//! terminal rows or cells, built into an [`evoi_mdp::Mdp`] with coordinates, Manhattan distance
//! and text rendering. The rock collection and driving domains are grid worlds.
//!
//! ```
//! use evoi_grid::{Cell, GridSpec};
//! // A 3 x 4 grid entered at the bottom middle: moves north, north-east, north-west, no noise.
//! let world = GridSpec::northward(3, 4, Cell::new(1, 0), 0.0).build().unwrap();
//! let (mdp, geometry) = (world.mdp(), world.geometry());
//! assert_eq!((mdp.num_states(), mdp.num_actions()), (12, 3));
//! assert_eq!(geometry.cell(geometry.state(Cell::new(2, 3))), Cell::new(2, 3));
//! assert!(mdp.is_terminal(geometry.state(Cell::new(0, 3))), "the top row ends the episode");
//! ```

mod render;

pub use render::{
    DRAW_LIMIT, DrawOptions, REPEAT_MARK, REPEATS_LISTED, render_panels, render_panels_with, step_mark,
};

use evoi_mdp::{ActionId, Criterion, Mdp, MdpBuilder, MdpError, StateDistance, StateId};

/// Errors in a grid specification.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GridError {
    /// A grid with no cells.
    #[error("grid size {width} x {height}: both must be at least 1")]
    Size {
        /// Width given.
        width: usize,
        /// Height given.
        height: usize,
    },
    /// A cell outside the grid.
    #[error("{what} ({x}, {y}) is outside the {width} x {height} grid")]
    CellOutside {
        /// Which cell.
        what: String,
        /// Column.
        x: i64,
        /// Row.
        y: i64,
        /// Grid width.
        width: usize,
        /// Grid height.
        height: usize,
    },
    /// No moves.
    #[error("a grid world needs at least one move")]
    NoMoves,
    /// A noise probability outside [0, 1].
    #[error("noise {0} is outside [0, 1]")]
    Noise(f64),
    /// A per-cell noise so large that the intended move would get a negative probability.
    #[error(
        "noise {noise} per reachable cell: with {moves} moves the intended cell would get 1 - {noise} x {others} < 0; expected noise <= 1 / {others}"
    )]
    NoisePerCell {
        /// The noise.
        noise: f64,
        /// Number of moves.
        moves: usize,
        /// Moves other than the intended one.
        others: usize,
    },
    /// The fallback move of the boundary rule does not exist.
    #[error("boundary fallback move {index} does not exist ({moves} moves)")]
    Fallback {
        /// Index given.
        index: usize,
        /// Number of moves.
        moves: usize,
    },
    /// A grid whose transition table would be too large to build.
    #[error(
        "a {width} x {height} grid with {moves} moves needs {entries} transition entries, more than {max}"
    )]
    TooLarge {
        /// Grid width.
        width: usize,
        /// Grid height.
        height: usize,
        /// Number of moves.
        moves: usize,
        /// Entries it would need.
        entries: u128,
        /// The limit.
        max: u128,
    },
    /// An undiscounted grid where some policy never reaches a terminal cell.
    #[error(
        "undiscounted grid: at cell ({}, {}), move {mv:?} (and so on from where it leads) keeps the robot among non-terminal cells forever (use a discount < 1, a finite horizon, or terminal cells every policy reaches)",
        cell.x,
        cell.y
    )]
    Loops {
        /// A cell of the loop.
        cell: Cell,
        /// A move that stays in it.
        mv: String,
    },
    /// The MDP built from the grid is invalid.
    #[error(transparent)]
    Mdp(#[from] MdpError),
}

/// A cell: column `x` (west to east) and row `y` (south to north).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Cell {
    /// Column.
    pub x: usize,
    /// Row.
    pub y: usize,
}

impl Cell {
    /// The cell (x, y).
    pub const fn new(x: usize, y: usize) -> Self {
        Self { x, y }
    }
}

/// A named move by an offset.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Move {
    /// Name shown to users.
    pub name: String,
    /// Column offset.
    pub dx: i64,
    /// Row offset.
    pub dy: i64,
}

impl Move {
    /// A move named `name` by (dx, dy).
    pub fn new(name: &str, dx: i64, dy: i64) -> Self {
        Self { name: name.to_string(), dx, dy }
    }

    /// North, north-east and north-west: the moves of rock collection and driving.
    pub fn northward() -> Vec<Move> {
        vec![Move::new("north", 0, 1), Move::new("north-east", 1, 1), Move::new("north-west", -1, 1)]
    }
}

/// What a move off the grid does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OffGrid {
    /// The robot stays where it is.
    Stay,
    /// The move becomes this other move (stays if that one leaves the grid too).
    Fallback(usize),
}

/// How action noise spreads over the cells a step can reach.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NoiseRule {
    /// With probability `noise` the robot makes one of the moves uniformly at random instead of
    /// the one it chose; moves that land on the same cell are merged (the paper's text).
    #[default]
    UniformMove,
    /// Of the distinct cells C that the moves reach from a cell, each other than the intended
    /// one gets `noise`, and the intended one gets 1 - noise (|C| - 1): with three moves and
    /// noise 0.05, 0.9 / 0.05 / 0.05 where all three cells differ and 0.95 / 0.05 where two
    /// coincide (the paper authors' code).
    PerReachableCell,
}

/// A grid-world specification; [`GridSpec::build`] turns it into an MDP.
#[derive(Debug, Clone, PartialEq)]
pub struct GridSpec {
    /// Number of columns.
    pub width: usize,
    /// Number of rows.
    pub height: usize,
    /// Where every episode starts.
    pub start: Cell,
    /// The actions, in index order.
    pub moves: Vec<Move>,
    /// What a move off the grid does.
    pub off_grid: OffGrid,
    /// The action noise, spread as `noise_rule` says.
    pub noise: f64,
    /// How the noise spreads: by default one of the moves uniformly at random with probability
    /// `noise`.
    pub noise_rule: NoiseRule,
    /// Rows whose cells are terminal.
    pub terminal_rows: Vec<usize>,
    /// Further terminal cells.
    pub terminal_cells: Vec<Cell>,
    /// How rewards accumulate.
    pub criterion: Criterion,
}

impl GridSpec {
    /// The rock collection and driving grid: `width` x `height`, moves north, north-east and
    /// north-west, a move off a side becomes north, the top row is terminal, episodic.
    pub fn northward(width: usize, height: usize, start: Cell, noise: f64) -> Self {
        Self {
            width,
            height,
            start,
            moves: Move::northward(),
            off_grid: OffGrid::Fallback(0),
            noise,
            noise_rule: NoiseRule::UniformMove,
            terminal_rows: vec![height.saturating_sub(1)],
            terminal_cells: Vec::new(),
            criterion: Criterion::Episodic,
        }
    }

    fn check_cell(&self, what: &str, x: i64, y: i64) -> Result<Cell, GridError> {
        if x < 0 || y < 0 || x >= self.width as i64 || y >= self.height as i64 {
            return Err(GridError::CellOutside {
                what: what.to_string(),
                x,
                y,
                width: self.width,
                height: self.height,
            });
        }
        Ok(Cell::new(x as usize, y as usize))
    }

    /// Validates the specification and builds the grid world.
    pub fn build(&self) -> Result<GridWorld, GridError> {
        if self.width == 0 || self.height == 0 {
            return Err(GridError::Size { width: self.width, height: self.height });
        }
        if self.moves.is_empty() {
            return Err(GridError::NoMoves);
        }
        if !(0.0..=1.0).contains(&self.noise) {
            return Err(GridError::Noise(self.noise));
        }
        let others = self.moves.len() - 1;
        if self.noise_rule == NoiseRule::PerReachableCell && self.noise * others as f64 > 1.0 {
            return Err(GridError::NoisePerCell { noise: self.noise, moves: self.moves.len(), others });
        }
        // Each row lists the intended move and, with noise, every move (merged later).
        let per_row = 1 + if self.noise > 0.0 { self.moves.len() } else { 0 };
        let entries =
            (self.width as u128) * (self.height as u128) * self.moves.len() as u128 * per_row as u128;
        const MAX_ENTRIES: u128 = 1 << 28;
        if entries > MAX_ENTRIES {
            return Err(GridError::TooLarge {
                width: self.width,
                height: self.height,
                moves: self.moves.len(),
                entries,
                max: MAX_ENTRIES,
            });
        }
        if let OffGrid::Fallback(index) = self.off_grid
            && index >= self.moves.len()
        {
            return Err(GridError::Fallback { index, moves: self.moves.len() });
        }
        let start = self.check_cell("start", self.start.x as i64, self.start.y as i64)?;
        let geometry = Geometry { width: self.width, height: self.height };
        let mut terminal = vec![false; self.width * self.height];
        for &row in &self.terminal_rows {
            self.check_cell("terminal row", 0, row as i64)?;
            for x in 0..self.width {
                terminal[geometry.index(Cell::new(x, row))] = true;
            }
        }
        for c in &self.terminal_cells {
            let c = self.check_cell("terminal cell", c.x as i64, c.y as i64)?;
            terminal[geometry.index(c)] = true;
        }
        let target = |cell: Cell, m: usize| -> StateId {
            let inside = |m: &Move| {
                let (x, y) = (cell.x as i64 + m.dx, cell.y as i64 + m.dy);
                (x >= 0 && y >= 0 && x < self.width as i64 && y < self.height as i64)
                    .then(|| Cell::new(x as usize, y as usize))
            };
            let landed = inside(&self.moves[m]).or_else(|| match self.off_grid {
                OffGrid::Stay => None,
                OffGrid::Fallback(f) => inside(&self.moves[f]),
            });
            geometry.state(landed.unwrap_or(cell))
        };
        let a_count = self.moves.len();
        let mut b = MdpBuilder::new(self.width * self.height, a_count);
        for y in 0..self.height {
            for x in 0..self.width {
                let cell = Cell::new(x, y);
                let s = geometry.state(cell);
                if terminal[s.index()] {
                    b.terminal(s);
                    continue;
                }
                for a in 0..a_count {
                    let row = match self.noise_rule {
                        NoiseRule::UniformMove => {
                            let mut row = vec![(target(cell, a), 1.0 - self.noise)];
                            row.extend((0..a_count).map(|m| (target(cell, m), self.noise / a_count as f64)));
                            row
                        }
                        NoiseRule::PerReachableCell => {
                            let intended = target(cell, a);
                            let mut reached: Vec<StateId> = (0..a_count).map(|m| target(cell, m)).collect();
                            reached.sort_unstable();
                            reached.dedup();
                            let slips = reached.iter().filter(|&&t| t != intended).count();
                            let mut row = vec![(intended, 1.0 - self.noise * slips as f64)];
                            row.extend(reached.iter().filter(|&&t| t != intended).map(|&t| (t, self.noise)));
                            row
                        }
                    };
                    b.transition(s, ActionId::new(a as u32), &row);
                }
            }
        }
        b.start(geometry.state(start)).criterion(self.criterion);
        let mdp = b.build().map_err(|e| match e {
            MdpError::Improper { state, action } => {
                GridError::Loops { cell: geometry.cell(state), mv: self.moves[action.index()].name.clone() }
            }
            other => GridError::Mdp(other),
        })?;
        Ok(GridWorld { mdp, geometry, moves: self.moves.clone() })
    }
}

/// Width and height: the mapping between cells and states.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Geometry {
    /// Number of columns.
    pub width: usize,
    /// Number of rows.
    pub height: usize,
}

impl Geometry {
    fn index(&self, c: Cell) -> usize {
        c.y * self.width + c.x
    }

    /// The state of a cell (row-major from the south-west corner).
    pub fn state(&self, c: Cell) -> StateId {
        StateId::new(self.index(c) as u32)
    }

    /// The cell of a state of the grid (or of its time-unrolled copy under a finite horizon).
    pub fn cell(&self, s: StateId) -> Cell {
        let i = s.index() % (self.width * self.height);
        Cell::new(i % self.width, i / self.width)
    }

    /// A state's cell as `[x, y]` (x east, y north from the south-west corner), as formats
    /// write it.
    pub fn xy(&self, s: StateId) -> [usize; 2] {
        let c = self.cell(s);
        [c.x, c.y]
    }

    /// Every cell, row by row from the south.
    pub fn cells(&self) -> impl Iterator<Item = Cell> + use<> {
        let (w, h) = (self.width, self.height);
        (0..h).flat_map(move |y| (0..w).map(move |x| Cell::new(x, y)))
    }

    /// `count` distinct cells drawn uniformly among those below row `below` (a shuffle of them,
    /// in row order, then the first `count`), as the generators place rocks and cars; `Err` with
    /// the number of such cells when there are fewer than `count`.
    pub fn draw_cells_below<R: rand::Rng + ?Sized>(
        &self,
        below: usize,
        count: usize,
        rng: &mut R,
    ) -> Result<Vec<Cell>, usize> {
        use rand::seq::SliceRandom;
        let mut cells: Vec<Cell> = self.cells().filter(|c| c.y < below).collect();
        if count > cells.len() {
            return Err(cells.len());
        }
        cells.shuffle(rng);
        cells.truncate(count);
        Ok(cells)
    }
}

impl StateDistance for Geometry {
    /// Manhattan distance |x1 - x2| + |y1 - y2|.
    fn distance(&self, a: StateId, b: StateId) -> f64 {
        let (a, b) = (self.cell(a), self.cell(b));
        (a.x.abs_diff(b.x) + a.y.abs_diff(b.y)) as f64
    }

    /// Between opposite corners, width + height - 2 (at least 1).
    fn diameter(&self) -> f64 {
        (self.width + self.height).saturating_sub(2).max(1) as f64
    }
}

/// A grid world: its MDP, geometry and move names.
#[derive(Debug, Clone)]
pub struct GridWorld {
    mdp: Mdp,
    geometry: Geometry,
    moves: Vec<Move>,
}

impl GridWorld {
    /// The MDP.
    pub fn mdp(&self) -> &Mdp {
        &self.mdp
    }

    /// Cells and states.
    pub fn geometry(&self) -> Geometry {
        self.geometry
    }

    /// The moves, in action order.
    pub fn moves(&self) -> &[Move] {
        &self.moves
    }

    /// Splits into the MDP and its geometry.
    pub fn into_parts(self) -> (Mdp, Geometry) {
        (self.mdp, self.geometry)
    }
}
