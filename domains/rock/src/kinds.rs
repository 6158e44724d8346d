//! Rock collection with rocks of d kinds and n candidates sampled from a weight prior: candidate
//! j values a rock of kind f at w_jf, w_jf drawn from a normal. The rewards are stored in the
//! linear form, so grids of 10^6 state-action pairs and n in the thousands fit in memory (the
//! scaling runs).

use evoi_domain::Domain;
use evoi_grid::{Cell, Geometry, GridSpec};
use evoi_mdp::{Features, RewardSet};
use evoi_query::{Belief, QueryError, RewardUncertainMdp};
use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::RockError;

/// A rock grid with rocks of `kinds` kinds on a fraction `density` of the cells below the top
/// row, and `candidates` weight vectors drawn from N(`mean`, `sd`) per kind.
#[derive(Debug, Clone, PartialEq)]
pub struct RockKindsConfig {
    /// Columns.
    pub width: usize,
    /// Rows; the top row is terminal and holds no rocks.
    pub height: usize,
    /// Probability of a uniformly random move.
    pub noise: f64,
    /// Number of rock kinds d (the features).
    pub kinds: usize,
    /// Fraction of the cells below the top row that hold a rock, in [0, 1].
    pub density: f64,
    /// Number of candidates n.
    pub candidates: usize,
    /// Mean of every weight.
    pub mean: f64,
    /// Standard deviation of every weight.
    pub sd: f64,
}

impl RockKindsConfig {
    /// A `width` x `height` grid with `kinds` kinds of rock on 20% of the cells (the paper's 5 x 30
    /// grid holds 20 of 145 rocks at n = 5), weights N(0, 1) and noise 0.05.
    pub fn new(width: usize, height: usize, kinds: usize, candidates: usize) -> Self {
        Self { width, height, noise: 0.05, kinds, density: 0.2, candidates, mean: 0.0, sd: 1.0 }
    }

    /// The grid: northward moves from the middle of the bottom row, the top row terminal.
    pub fn grid_spec(&self) -> GridSpec {
        GridSpec::northward(self.width, self.height, Cell::new(self.width / 2, 0), self.noise)
    }

    /// The instance of a seed (ChaCha8).
    pub fn generate(&self, seed: u64) -> Result<RockKindsInstance, RockError> {
        self.generate_with(&mut ChaCha8Rng::seed_from_u64(seed))
    }

    /// The instance of a seed as a [`Domain`] (named by its configuration and seed, with the
    /// grid's moves), with its rock cells.
    pub fn domain(&self, seed: u64) -> Result<(Domain, Vec<Cell>), RockError> {
        let inst = self.generate(seed)?;
        let moves = self.grid_spec().moves.iter().map(|m| m.name.clone()).collect();
        let name = format!(
            "rock collection, {} kinds on a {} x {} grid: n = {}, seed {seed}",
            self.kinds, self.width, self.height, self.candidates
        );
        let domain = Domain::new(inst.model).with_name(Some(name)).with_grid(inst.geometry, moves)?;
        Ok((domain, inst.rocks))
    }

    /// The instance drawn from `rng`: the rock cells (uniformly without replacement), each
    /// rock's kind (uniformly), then candidate by candidate its d weights.
    pub fn generate_with<R: Rng>(&self, rng: &mut R) -> Result<RockKindsInstance, RockError> {
        if self.candidates == 0 {
            return Err(RockError::NoCandidates);
        }
        for (what, value) in [("density", self.density), ("mean", self.mean), ("sd", self.sd)] {
            if !value.is_finite() {
                return Err(RockError::NotFinite { what, value });
            }
        }
        if !(0.0..=1.0).contains(&self.density) || self.sd < 0.0 || self.kinds == 0 {
            return Err(RockError::Kinds { kinds: self.kinds, density: self.density, sd: self.sd });
        }
        let world = self.grid_spec().build()?;
        let (mdp, geometry) = world.into_parts();
        let below = self.height.saturating_sub(1);
        let count = (self.density * (self.width * below) as f64).round() as usize;
        let rocks = geometry
            .draw_cells_below(below, count, rng)
            .map_err(|cells| RockError::TooManyRocks { rocks: count, cells })?;
        let kinds: Vec<usize> = (0..rocks.len()).map(|_| rng.random_range(0..self.kinds)).collect();
        let entries: Vec<(usize, usize, f64)> =
            rocks.iter().zip(&kinds).map(|(&c, &f)| (geometry.state(c).index(), f, 1.0)).collect();
        let features = Features::from_states(&mdp, self.kinds, false, &entries).map_err(QueryError::from)?;
        let normal = Normal::new(self.mean, self.sd).map_err(|_| RockError::Kinds {
            kinds: self.kinds,
            density: self.density,
            sd: self.sd,
        })?;
        let weights: Vec<Vec<f64>> =
            (0..self.candidates).map(|_| (0..self.kinds).map(|_| normal.sample(rng)).collect()).collect();
        let rewards = RewardSet::linear(&mdp, features, &weights).map_err(QueryError::from)?;
        let model = RewardUncertainMdp::from_set(mdp, rewards, Belief::uniform(self.candidates)?)?;
        Ok(RockKindsInstance { model, geometry, rocks, kinds })
    }
}

/// A generated instance.
#[derive(Debug, Clone)]
pub struct RockKindsInstance {
    /// The reward-uncertain MDP (linear rewards) with a uniform prior.
    pub model: RewardUncertainMdp,
    /// Cells and distances.
    pub geometry: Geometry,
    /// Rock cells.
    pub rocks: Vec<Cell>,
    /// Each rock's kind.
    pub kinds: Vec<usize>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rewards_are_the_weights_of_each_rock_kind() {
        let inst = RockKindsConfig::new(7, 9, 3, 4).generate(5).unwrap();
        assert_eq!(inst.rocks.len(), (0.2_f64 * 56.0).round() as usize);
        let (_, weights) = inst.model.rewards().linear_parts().unwrap();
        let a = evoi_mdp::ActionId::new(1);
        for (j, w) in weights.iter().enumerate() {
            let r = inst.model.rewards().reward(j);
            for (rock, &cell) in inst.rocks.iter().enumerate() {
                assert_eq!(
                    r.values()[inst.model.mdp().pair(inst.geometry.state(cell), a)],
                    w[inst.kinds[rock]]
                );
            }
            let nonzero = r.values().iter().filter(|&&v| v != 0.0).count();
            assert!(nonzero <= 3 * inst.rocks.len());
        }
        let again = RockKindsConfig::new(7, 9, 3, 4).generate(5).unwrap();
        assert_eq!((&inst.rocks, &inst.kinds), (&again.rocks, &again.kinds));
    }

    #[test]
    fn bad_configurations() {
        let c = RockKindsConfig::new(5, 30, 4, 10);
        assert!(matches!(
            RockKindsConfig { candidates: 0, ..c.clone() }.generate(0),
            Err(RockError::NoCandidates)
        ));
        assert!(matches!(
            RockKindsConfig { kinds: 0, ..c.clone() }.generate(0),
            Err(RockError::Kinds { .. })
        ));
        assert!(matches!(
            RockKindsConfig { density: 1.5, ..c.clone() }.generate(0),
            Err(RockError::Kinds { .. })
        ));
        assert!(matches!(
            RockKindsConfig { sd: f64::NAN, ..c }.generate(0),
            Err(RockError::NotFinite { .. })
        ));
    }
}
