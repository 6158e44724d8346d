//! The one domain type of every front end: a reward-uncertain MDP with what a person needs to
//! read it (its name, the candidates' and actions' names, and on a grid the geometry, each
//! candidate's value of each cell and the named features), checked once when it is built.
//!
//! Domain files, the rock and driving generators, the Python bindings and the reproduction of
//! the figures all build a [`Domain`]; the command line, the browser server and the sessions
//! read it. Its fields are private, so what [`Domain`]'s constructors checked stays true.
//!
//! ```
//! use evoi_domain::Domain;
//! use evoi_grid::{Cell, GridSpec};
//! use evoi_mdp::Reward;
//! use evoi_query::{Belief, RewardUncertainMdp};
//!
//! // A 1 x 3 corridor northward from the robot's cell; the top cell ends the episode.
//! let world = GridSpec::northward(1, 3, Cell::new(0, 0), 0.0).build().unwrap();
//! let mdp = world.mdp().clone();
//! let rewards: Vec<Reward> = [[0.0, 1.0, 0.0], [0.0, 0.0, 2.0]]
//!     .iter()
//!     .map(|cells| Reward::from_state_values(&mdp, cells).unwrap())
//!     .collect();
//! let model = RewardUncertainMdp::new(mdp, &rewards, Belief::uniform(2).unwrap()).unwrap();
//! let moves = world.moves().iter().map(|m| m.name.clone()).collect();
//! let domain = Domain::new(model)
//!     .with_candidate_names(vec!["middle".into(), "end".into()])
//!     .unwrap()
//!     .with_grid(world.geometry(), moves)
//!     .unwrap();
//! assert_eq!(domain.candidate_names(), ["middle", "end"]);
//! // The top cell's reward is collected on arriving there.
//! assert_eq!(domain.model().candidate_optima().unwrap().max_values(), [1.0, 2.0]);
//! // Names are unique: a repeated one is refused, naming both candidates.
//! let again = Domain::new(domain.model().clone()).with_candidate_names(vec!["a".into(), "a".into()]);
//! assert_eq!(again.unwrap_err().to_string(), "candidate 1's name \"a\" repeats candidate 0's");
//! ```

mod paths;

use std::collections::HashMap;

use evoi_grid::Geometry;
use evoi_mdp::{DiscreteDistance, StateDistance, StateId};
use evoi_query::RewardUncertainMdp;

mod lengths;
mod marks;
mod repeats;
pub use lengths::MAX_PLAN_STEPS;
pub use marks::{CellMarks, SEVERAL_FEATURES};
pub use repeats::merge_repeated_rows;

pub use paths::{
    likely_path, likely_successor, move_words, plan_notes, repeat_note, repeats_from, same_path_notes,
    start_state, state_number,
};

/// What can be wrong with a domain's parts.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DomainError {
    /// A list of names or values of the wrong length.
    #[error("{what}: {got} given for {expected}")]
    Count {
        /// What was given.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The length expected.
        expected: usize,
    },
    /// An empty (or all-blank) name.
    #[error("{what} {index}'s name is empty")]
    EmptyName {
        /// `candidate`, `action` or `feature`.
        what: &'static str,
        /// Its index.
        index: usize,
    },
    /// A name given twice.
    #[error("{what} {index}'s name {name:?} repeats {what} {first}'s")]
    RepeatedName {
        /// `candidate`, `action` or `feature`.
        what: &'static str,
        /// The later index.
        index: usize,
        /// The earlier index with the same name.
        first: usize,
        /// The name.
        name: String,
    },
    /// A grid whose cells are not the model's states.
    #[error("a {width} x {height} grid has {cells} cells, but the model has {states} states (per time step)")]
    GridSize {
        /// Columns.
        width: usize,
        /// Rows.
        height: usize,
        /// width x height, or `usize::MAX` when it overflows.
        cells: usize,
        /// The model's states (of one layer, for a finite horizon).
        states: usize,
    },
    /// Values per cell or features on a model without a grid.
    #[error("{what} need a grid: give the geometry first")]
    NoGrid {
        /// What was given.
        what: &'static str,
    },
    /// A feature's cell outside the grid.
    #[error("feature {feature:?}: cell {cell} is outside the grid's {cells} cells")]
    FeatureCell {
        /// The feature's name.
        feature: String,
        /// The cell's state index.
        cell: usize,
        /// The grid's cells.
        cells: usize,
    },
    /// An undiscounted world in which a candidate's best plan takes too long on average.
    #[error(
        "candidate {candidate:?}'s best plan takes {steps:.3e} steps on average before the episode ends, more \
         than the {max:e} allowed: it stays at {place} (taking {action:?}) as long as it can, and only chance \
         ends the episode, so values grow with its length and mean little. Use a discount < 1 (criterion = \
         \"discounted\"), a step cost (a negative reward on every cell), or less noise"
    )]
    LongPlan {
        /// The candidate.
        candidate: String,
        /// Its optimal plan's expected steps from the start.
        steps: f64,
        /// The state or cell that plan visits most.
        place: String,
        /// Its action there.
        action: String,
        /// The limit, [`MAX_PLAN_STEPS`].
        max: f64,
    },
    /// A value that is not a finite number.
    #[error("{what}: {value:?} is not a finite number")]
    NotFinite {
        /// Where.
        what: String,
        /// The value.
        value: f64,
    },
}

/// A named set of grid cells.
#[derive(Debug, Clone, PartialEq)]
pub struct CellFeature {
    /// The name, safe to print.
    pub name: String,
    /// The cells' state indices (row-major from the south-west corner).
    pub cells: Vec<usize>,
}

/// A reward-uncertain MDP with the names and the layout that people read it by.
#[derive(Debug, Clone)]
pub struct Domain {
    name: Option<String>,
    model: RewardUncertainMdp,
    candidate_names: Vec<String>,
    action_names: Vec<String>,
    geometry: Option<Geometry>,
    cell_values: Vec<Vec<f64>>,
    features: Vec<CellFeature>,
    /// Posterior samples read before repeats were merged into the candidates, when the
    /// candidates came from samples.
    samples_read: Option<usize>,
}

/// A name safe to print on a terminal or a page: control characters (newlines, escape codes)
/// and the bidirectional overrides and isolates (U+202A-U+202E, U+2066-U+2069), which reorder
/// the text around them, are shown escaped, as `\n` or `\u{202e}`.
pub fn printable(name: &str) -> String {
    name.chars()
        .map(|c| match c {
            c if c.is_control() => c.escape_debug().to_string(),
            '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}' => c.escape_unicode().to_string(),
            c => c.to_string(),
        })
        .collect()
}

/// Names checked: as many as `expected`, each made [`printable`], none of them empty or
/// repeated (in time linear in their number).
fn checked_names(
    what: &'static str,
    names: Vec<String>,
    expected: usize,
) -> Result<Vec<String>, DomainError> {
    if names.len() != expected {
        let what = match what {
            "candidate" => "candidate names",
            "action" => "action names",
            _ => "names",
        };
        return Err(DomainError::Count { what, got: names.len(), expected });
    }
    let shown: Vec<String> = names.iter().map(|n| printable(n)).collect();
    let mut seen: HashMap<&str, usize> = HashMap::with_capacity(names.len());
    for (index, name) in shown.iter().enumerate() {
        if name.trim().is_empty() {
            return Err(DomainError::EmptyName { what, index });
        }
        if let Some(&first) = seen.get(name.as_str()) {
            return Err(DomainError::RepeatedName { what, index, first, name: name.clone() });
        }
        seen.insert(name, index);
    }
    Ok(shown)
}

impl Domain {
    /// A domain of `model` with no name, candidates named `candidate 0`, `candidate 1`, ...,
    /// actions named `action 0`, ..., and no grid.
    pub fn new(model: RewardUncertainMdp) -> Self {
        let n = model.num_candidates();
        let a = model.mdp().num_actions();
        Self {
            name: None,
            candidate_names: (0..n).map(|i| format!("candidate {i}")).collect(),
            action_names: (0..a).map(|i| format!("action {i}")).collect(),
            model,
            geometry: None,
            cell_values: Vec::new(),
            features: Vec::new(),
            samples_read: None,
        }
    }

    /// The domain's name (made [`printable`]).
    pub fn with_name(mut self, name: Option<String>) -> Self {
        self.name = name.map(|n| printable(&n));
        self
    }

    /// The candidates are the distinct ones of `read` posterior samples (repeats merged, their
    /// probabilities summed).
    pub fn with_samples_read(mut self, read: usize) -> Self {
        self.samples_read = Some(read);
        self
    }

    /// How many posterior samples the candidates were merged from, when they came from samples.
    pub fn samples_read(&self) -> Option<usize> {
        self.samples_read
    }

    /// What merging did, in a sentence, when the candidates came from samples: "18 samples
    /// read; 6 distinct candidates remain (repeated samples merged, their probabilities
    /// summed)."
    pub fn samples_note(&self) -> Option<String> {
        let read = self.samples_read?;
        let n = self.model.num_candidates();
        let (s, c) = (if read == 1 { "" } else { "s" }, if n == 1 { "" } else { "s" });
        Some(format!(
            "{read} sample{s} read; {n} distinct candidate{c} remain (repeated samples merged, their probabilities summed)."
        ))
    }

    /// The candidates' names: one per candidate, none empty, none repeated.
    pub fn with_candidate_names(mut self, names: Vec<String>) -> Result<Self, DomainError> {
        self.candidate_names = checked_names("candidate", names, self.model.num_candidates())?;
        Ok(self)
    }

    /// The actions' names: one per action, none empty, none repeated.
    pub fn with_action_names(mut self, names: Vec<String>) -> Result<Self, DomainError> {
        self.action_names = checked_names("action", names, self.model.mdp().num_actions())?;
        Ok(self)
    }

    /// A grid whose cells are the model's states (row-major from the south-west corner; of one
    /// layer for a finite horizon), with its moves' names (one per action).
    pub fn with_grid(mut self, geometry: Geometry, moves: Vec<String>) -> Result<Self, DomainError> {
        let mdp = self.model.mdp();
        let states = mdp.horizon().map_or(mdp.num_states(), |h| h.base_states);
        let cells = geometry.width.saturating_mul(geometry.height);
        if cells != states {
            return Err(DomainError::GridSize {
                width: geometry.width,
                height: geometry.height,
                cells,
                states,
            });
        }
        self = self.with_action_names(moves)?;
        self.geometry = Some(geometry);
        Ok(self)
    }

    /// Each candidate's value of each cell as a person gave it (drawn by the page): one row of
    /// width x height finite values per candidate.
    pub fn with_cell_values(mut self, values: Vec<Vec<f64>>) -> Result<Self, DomainError> {
        let cells = self.cells().ok_or(DomainError::NoGrid { what: "values per cell" })?;
        let n = self.model.num_candidates();
        if values.len() != n {
            return Err(DomainError::Count {
                what: "rows of values per cell",
                got: values.len(),
                expected: n,
            });
        }
        for (r, row) in values.iter().enumerate() {
            if row.len() != cells {
                return Err(DomainError::Count { what: "values per cell", got: row.len(), expected: cells });
            }
            if let Some((c, &v)) = row.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(DomainError::NotFinite {
                    what: format!("candidate {r}'s value of cell {c}"),
                    value: v,
                });
            }
        }
        self.cell_values = values;
        Ok(self)
    }

    /// Named sets of cells (the features candidates put weights on): names not empty, not
    /// repeated, cells on the grid.
    pub fn with_features(mut self, features: Vec<CellFeature>) -> Result<Self, DomainError> {
        let cells = self.cells().ok_or(DomainError::NoGrid { what: "features" })?;
        let names =
            checked_names("feature", features.iter().map(|f| f.name.clone()).collect(), features.len())?;
        for (f, name) in features.iter().zip(&names) {
            if let Some(&cell) = f.cells.iter().find(|&&c| c >= cells) {
                return Err(DomainError::FeatureCell { feature: name.clone(), cell, cells });
            }
        }
        self.features =
            features.into_iter().zip(names).map(|(f, name)| CellFeature { name, cells: f.cells }).collect();
        Ok(self)
    }

    fn cells(&self) -> Option<usize> {
        self.geometry.map(|g| g.width * g.height)
    }

    /// The name, if it has one.
    pub fn name(&self) -> Option<&str> {
        self.name.as_deref()
    }

    /// The reward-uncertain MDP.
    pub fn model(&self) -> &RewardUncertainMdp {
        &self.model
    }

    /// The candidates' names, one per candidate, unique and safe to print.
    pub fn candidate_names(&self) -> &[String] {
        &self.candidate_names
    }

    /// The actions' names (a grid's moves), one per action.
    pub fn action_names(&self) -> &[String] {
        &self.action_names
    }

    /// The grid, for grid worlds.
    pub fn geometry(&self) -> Option<Geometry> {
        self.geometry
    }

    /// Each candidate's value of each cell as given (row-major from the south-west corner);
    /// empty when the candidates were not given cell by cell.
    pub fn cell_values(&self) -> &[Vec<f64>] {
        &self.cell_values
    }

    /// The named features, in the order given.
    pub fn features(&self) -> &[CellFeature] {
        &self.features
    }

    /// The distance between states of trajectory queries: the grid's Manhattan distance, or on
    /// a model without a grid 0 for the same state and 1 for any other (so a trajectory's
    /// distance from another counts the steps at which they differ).
    pub fn distance(&self) -> &(dyn StateDistance + Sync) {
        match &self.geometry {
            Some(g) => g,
            None => &DiscreteDistance,
        }
    }

    /// The state as its user numbers it ([`state_number`]).
    pub fn state_number(&self, s: StateId) -> usize {
        state_number(self.model.mdp(), s)
    }

    /// A state's cell `[x, y]` on the grid (x east, y north from the south-west corner).
    pub fn cell_xy(&self, s: StateId) -> Option<[usize; 2]> {
        self.geometry.map(|g| g.xy(s))
    }
}
