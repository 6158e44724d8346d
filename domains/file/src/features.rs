//! Features: a grid's named cell sets (`[features]`) and a tabular model's named pair values
//! (`[tabular.features]`), each candidate's weights over them, and candidates given by weights
//! alone as a linear reward set (a sparse feature matrix).

use evoi_grid::Geometry;
use evoi_mdp::{Features, Mdp, RewardSet, StateId};

use evoi_domain::{CellFeature, printable};

use crate::validate::Validator;
use crate::{CandidateSection, DomainFile, DomainFileError, TabularSection};

/// The most features `[features]` may name.
pub const MAX_FEATURES: usize = 1024;
/// The most cells `[features]` may list in all.
pub const MAX_FEATURE_CELLS: usize = 1 << 24;
/// The most (features x state-action pairs) a linear reward set is built over: building walks
/// every pair once per feature.
pub const MAX_FEATURE_WORK: u128 = 1 << 31;

impl Validator<'_> {
    /// The named cell sets of `[features]`, in name order, as state indices.
    pub(crate) fn grid_features(
        &self,
        d: &DomainFile,
        geometry: Geometry,
    ) -> Result<Vec<CellFeature>, DomainFileError> {
        let cells: usize = d.features.values().map(Vec::len).sum();
        if d.features.len() > MAX_FEATURES || cells > MAX_FEATURE_CELLS {
            return Err(self.field(
                "features",
                format!("{} features of {cells} cells in all", d.features.len()),
                format!("at most {MAX_FEATURES} features and {MAX_FEATURE_CELLS} listed cells in all"),
            ));
        }
        d.features
            .iter()
            .map(|(name, cells)| {
                let cells = cells
                    .iter()
                    .enumerate()
                    .map(|(i, &c)| {
                        Ok(geometry.state(self.cell(&format!("features.{name}[{i}]"), c, geometry)?).index())
                    })
                    .collect::<Result<Vec<_>, DomainFileError>>()?;
                Ok(CellFeature { name: printable(name), cells })
            })
            .collect()
    }

    /// Each candidate's weights, one per feature of `names` (in name order; 0 where not given).
    pub(crate) fn candidate_weights(
        &self,
        candidates: &[CandidateSection],
        names: &[&str],
    ) -> Result<Vec<Vec<f64>>, DomainFileError> {
        candidates
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let mut w = vec![0.0; names.len()];
                for (name, &v) in &c.weights {
                    let f = names.iter().position(|n| *n == name.as_str()).ok_or_else(|| {
                        self.field(
                            format!("candidates[{i}].weights.{name}"),
                            name,
                            "the name of a feature of [features]",
                        )
                    })?;
                    w[f] = self.reward(&format!("candidates[{i}].weights.{name}"), v)?;
                }
                Ok(w)
            })
            .collect()
    }

    /// Candidates given by weights alone, in the linear form: feature f's column is its cells'
    /// indicator, collected on occupying a cell or on arriving at a terminal one.
    pub(crate) fn linear_rewards(
        &self,
        mdp: &Mdp,
        candidates: &[CandidateSection],
        features: &[CellFeature],
        names: &[&str],
    ) -> Result<RewardSet, DomainFileError> {
        let work = features.len() as u128 * mdp.num_pairs() as u128;
        if work > MAX_FEATURE_WORK {
            return Err(self.field(
                "features",
                format!("{} features over {} state-action pairs", features.len(), mdp.num_pairs()),
                format!("at most {MAX_FEATURE_WORK} features x pairs (fewer features or a smaller grid)"),
            ));
        }
        for (i, c) in candidates.iter().enumerate() {
            if !c.state_rewards.is_empty() || !c.pairs.is_empty() {
                return Err(self.field(
                    format!("candidates[{i}]"),
                    "state_rewards/pairs",
                    "cells or weights in a grid world",
                ));
            }
        }
        let weights = self.candidate_weights(candidates, names)?;
        // Feature f's column is its cells' indicator (a cell listed twice counts twice, as in
        // the dense form), collected as state rewards are.
        let entries: Vec<(usize, usize, f64)> = features
            .iter()
            .enumerate()
            .flat_map(|(f, feature)| feature.cells.iter().map(move |&s| (s, f, 1.0)))
            .collect();
        let phi = Features::from_states(mdp, features.len(), mdp.horizon().is_some(), &entries)
            .map_err(|e| self.model(e))?;
        RewardSet::linear(mdp, phi, &weights).map_err(|e| self.model(e))
    }

    /// A tabular model's candidates given by weights over `[tabular.features]`, in the linear
    /// form: feature f's column holds its listed pairs' values (a pair listed twice adds up),
    /// collected on taking the action. Terminal states take no action, so list no pairs.
    pub(crate) fn tabular_linear_rewards(
        &self,
        mdp: &Mdp,
        t: &TabularSection,
        candidates: &[CandidateSection],
    ) -> Result<RewardSet, DomainFileError> {
        let listed: usize = t.features.values().map(Vec::len).sum();
        if t.features.len() > MAX_FEATURES || listed > MAX_FEATURE_CELLS {
            return Err(self.field(
                "tabular.features",
                format!("{} features of {listed} pairs in all", t.features.len()),
                format!("at most {MAX_FEATURES} features and {MAX_FEATURE_CELLS} listed pairs in all"),
            ));
        }
        for (i, c) in candidates.iter().enumerate() {
            if !c.cells.is_empty() {
                return Err(self.field(
                    format!("candidates[{i}]"),
                    "cells",
                    "weights in a tabular model with features",
                ));
            }
        }
        let horizon = mdp.horizon();
        let states = horizon.map_or(mdp.num_states(), |h| h.base_states);
        let actions = mdp.num_actions();
        let mut entries = Vec::with_capacity(listed);
        for (f, (name, pairs)) in t.features.iter().enumerate() {
            for (j, p) in pairs.iter().enumerate() {
                let at = format!("tabular.features.{name}[{j}]");
                let s = self.index(&format!("{at}.state"), p.state, states)?;
                let a = self.index(&format!("{at}.action"), p.action, actions)?;
                if mdp.is_terminal(StateId::new(s as u32)) {
                    return Err(self.field(
                        format!("{at}.state"),
                        p.state,
                        "a non-terminal state (terminal states take no action)",
                    ));
                }
                entries.push((s * actions + a, f, self.reward(&format!("{at}.value"), p.value)?));
            }
        }
        let names: Vec<&str> = t.features.keys().map(String::as_str).collect();
        let weights = self.candidate_weights(candidates, &names)?;
        let phi = Features::new(mdp, names.len(), horizon.is_some(), &entries).map_err(|e| self.model(e))?;
        RewardSet::linear(mdp, phi, &weights).map_err(|e| self.model(e))
    }
}
