//! The discrete driving domain of the paper (Figure 7), as `docs/PROTOCOL.md`
//! specifies it: a 5-lane, 30-row road with deterministic northward moves, 5 other cars, and five
//! drivers (nice, nasty, dangerous, nice in the left lane, nice in the right lane).
//!
//! ```
//! use evoi_driving::DrivingConfig;
//! let road = DrivingConfig::default().generate(7).unwrap();
//! assert_eq!(road.model.num_candidates(), 5);
//! assert_eq!(road.cars.len(), 5);
//! ```

use evoi_domain::Domain;
use evoi_grid::{Cell, Geometry, GridError, GridSpec, render_panels};
use evoi_mdp::Reward;
use evoi_query::{Belief, QueryError, RewardUncertainMdp};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Errors in a driving configuration.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DrivingError {
    /// More cars than cells.
    #[error("{cars} cars do not fit in the {cells} non-terminal cells")]
    TooManyCars {
        /// Cars asked for.
        cars: usize,
        /// Cells available.
        cells: usize,
    },
    /// A reward value that is not finite.
    #[error("{what} = {value}: expected a finite number")]
    NotFinite {
        /// Which value.
        what: &'static str,
        /// The value.
        value: f64,
    },
    /// An invalid grid.
    #[error(transparent)]
    Grid(#[from] GridError),
    /// An invalid reward-uncertain model.
    #[error(transparent)]
    Query(#[from] QueryError),
    /// The instance as a domain (it cannot fail for a valid instance).
    #[error(transparent)]
    Domain(#[from] evoi_domain::DomainError),
}

/// The five drivers, in candidate order.
pub const DRIVERS: [&str; 5] = ["nice", "nasty", "dangerous", "nice-left", "nice-right"];

/// Every parameter of the domain, with the paper's values as defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct DrivingConfig {
    /// Lanes (5).
    pub lanes: usize,
    /// Rows (30); the top row is terminal.
    pub rows: usize,
    /// Start cell (lane 0, row 0).
    pub start: Cell,
    /// Other cars (5), at distinct uniformly random cells of rows 0..rows-1.
    pub cars: usize,
    /// Reward for hitting a car, for every driver but the nasty one (-10).
    pub crash: f64,
    /// The nasty driver's reward for hitting a car (+1).
    pub hit: f64,
    /// The dangerous driver's reward on the cell just behind a car (+1).
    pub tailgate: f64,
    /// The lane-keeping drivers' reward on every cell of their lane (+0.01).
    pub lane_bonus: f64,
}

impl Default for DrivingConfig {
    fn default() -> Self {
        Self {
            lanes: 5,
            rows: 30,
            start: Cell::new(0, 0),
            cars: 5,
            crash: -10.0,
            hit: 1.0,
            tailgate: 1.0,
            lane_bonus: 0.01,
        }
    }
}

/// A generated instance.
#[derive(Debug, Clone)]
pub struct DrivingInstance {
    /// The reward-uncertain MDP with a uniform prior over [`DRIVERS`].
    pub model: RewardUncertainMdp,
    /// Cells and distances.
    pub geometry: Geometry,
    /// The other cars' cells.
    pub cars: Vec<Cell>,
}

impl DrivingConfig {
    /// The road: northward deterministic moves, a move off a side becomes north, the top row
    /// terminal.
    pub fn grid_spec(&self) -> GridSpec {
        GridSpec::northward(self.lanes, self.rows, self.start, 0.0)
    }

    /// The instance of a seed (ChaCha8).
    pub fn generate(&self, seed: u64) -> Result<DrivingInstance, DrivingError> {
        self.generate_with(&mut ChaCha8Rng::seed_from_u64(seed))
    }

    /// The instance of a seed as a [`Domain`] (named by its configuration and seed, with the
    /// grid's moves and the drivers' names, [`DRIVERS`]), with the other cars' cells.
    pub fn domain(&self, seed: u64) -> Result<(Domain, Vec<Cell>), DrivingError> {
        let inst = self.generate(seed)?;
        let moves = self.grid_spec().moves.iter().map(|m| m.name.clone()).collect();
        let name =
            format!("driving: {} lanes, {} rows, {} cars, seed {seed}", self.lanes, self.rows, self.cars);
        let domain = Domain::new(inst.model)
            .with_name(Some(name))
            .with_candidate_names(DRIVERS.iter().map(|d| d.to_string()).collect())?
            .with_grid(inst.geometry, moves)?;
        Ok((domain, inst.cars))
    }

    /// The instance drawn from `rng`.
    pub fn generate_with<R: Rng>(&self, rng: &mut R) -> Result<DrivingInstance, DrivingError> {
        for (what, value) in [
            ("crash", self.crash),
            ("hit", self.hit),
            ("tailgate", self.tailgate),
            ("lane_bonus", self.lane_bonus),
        ] {
            if !value.is_finite() {
                return Err(DrivingError::NotFinite { what, value });
            }
        }
        let world = self.grid_spec().build()?;
        let (mdp, geometry) = world.into_parts();
        let cars = geometry
            .draw_cells_below(self.rows.saturating_sub(1), self.cars, rng)
            .map_err(|cells| DrivingError::TooManyCars { cars: self.cars, cells })?;
        let on_road = |c: &Cell| c.y + 1 < self.rows;
        let rewards = (0..DRIVERS.len())
            .map(|driver| {
                let mut values = vec![0.0; mdp.num_states()];
                let mut add = |c: Cell, v: f64| values[geometry.state(c).index()] += v;
                for &car in &cars {
                    add(car, if driver == 1 { self.hit } else { self.crash });
                    if driver == 2 && car.y > 0 {
                        add(Cell::new(car.x, car.y - 1), self.tailgate);
                    }
                }
                let lane = match driver {
                    3 => Some(0),
                    4 => Some(self.lanes - 1),
                    _ => None,
                };
                if let Some(lane) = lane {
                    for c in geometry.cells().filter(|c| c.x == lane && on_road(c)) {
                        add(c, self.lane_bonus);
                    }
                }
                Reward::from_state_values(&mdp, &values)
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(QueryError::from)?;
        let model = RewardUncertainMdp::new(mdp, &rewards, Belief::uniform(DRIVERS.len())?)?;
        Ok(DrivingInstance { model, geometry, cars })
    }
}

impl DrivingInstance {
    /// The road as text: cars as `C`, the start as `S`, each path marked with its character.
    pub fn render(&self, panels: &[(String, Vec<Cell>, char)]) -> String {
        let start = self.model.mdp().start_distribution().next().map(|(s, _)| self.geometry.cell(s));
        let background = |c: Cell| {
            if self.cars.contains(&c) {
                'C'
            } else if Some(c) == start {
                'S'
            } else {
                '.'
            }
        };
        render_panels(self.geometry, &background, panels)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use evoi_mdp::{ActionId, StateId};

    fn value(inst: &DrivingInstance, driver: usize, c: Cell) -> f64 {
        let r = inst.model.rewards().reward(driver);
        r.values()[inst.model.mdp().pair(inst.geometry.state(c), ActionId::new(0))]
    }

    #[test]
    fn rewards_follow_the_spec() {
        let inst = DrivingConfig::default().generate(5).unwrap();
        assert_eq!(inst.cars.len(), 5);
        assert_eq!(inst.model.num_candidates(), 5);
        for &car in &inst.cars {
            assert!(car.y <= 28 && car.x < 5);
            let lane_bonus = |lane| if car.x == lane { 0.01 } else { 0.0 };
            let behind_car = |d: usize| {
                inst.cars.iter().filter(|c| c.x == car.x && c.y == car.y + 1).count() as f64
                    * if d == 2 { 1.0 } else { 0.0 }
            };
            assert!((value(&inst, 0, car) - (-10.0)).abs() < 1e-12);
            assert!((value(&inst, 1, car) - 1.0).abs() < 1e-12);
            assert!((value(&inst, 2, car) - (-10.0 + behind_car(2))).abs() < 1e-12);
            assert!((value(&inst, 3, car) - (-10.0 + lane_bonus(0))).abs() < 1e-12);
            assert!((value(&inst, 4, car) - (-10.0 + lane_bonus(4))).abs() < 1e-12);
        }
        // Deterministic moves: one successor per action.
        let mdp = inst.model.mdp();
        let s = inst.geometry.state(Cell::new(2, 3));
        assert_eq!(
            mdp.successors(s, ActionId::new(1)).0,
            &[inst.geometry.state(Cell::new(3, 4)).index() as u32]
        );
        assert_eq!(mdp.start_distribution().next(), Some((StateId::new(0), 1.0)));
    }

    #[test]
    fn determinism_and_errors() {
        let c = DrivingConfig::default();
        assert_eq!(c.generate(1).unwrap().cars, c.generate(1).unwrap().cars);
        let bad = DrivingConfig { cars: 1000, ..c.clone() };
        assert!(matches!(bad.generate(0), Err(DrivingError::TooManyCars { .. })));
        let bad = DrivingConfig { crash: f64::INFINITY, ..c };
        assert!(matches!(bad.generate(0), Err(DrivingError::NotFinite { .. })));
    }
}
