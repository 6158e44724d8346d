//! Writing domain files: a grid world with cell rewards as a [`DomainFile`], and TOML text.

use std::collections::BTreeMap;

use evoi_grid::{Cell, Geometry, GridSpec, OffGrid};
use evoi_mdp::Criterion;
use evoi_query::RewardUncertainMdp;

use crate::{
    CandidateSection, CellValue, CriterionFields, DomainFile, DomainFileError, GridSection, MoveSection,
};

/// Writes a domain file as TOML.
pub fn to_toml(domain: &DomainFile) -> Result<String, DomainFileError> {
    toml::to_string(domain)
        .map_err(|e| DomainFileError::Parse { file: "<output>".into(), message: e.to_string() })
}

impl DomainFile {
    /// The file of a grid world whose candidates collect rewards on cells: `spec` and, per
    /// candidate, a name and one value per cell (row-major from the south-west corner).
    pub fn grid_world(
        spec: &GridSpec,
        candidates: &[(String, Vec<f64>)],
        prior: &[f64],
        name: Option<String>,
    ) -> Self {
        let (criterion, discount, horizon) = match spec.criterion {
            Criterion::Episodic => ("episodic", None, None),
            Criterion::Discounted(d) => ("discounted", Some(d), None),
            Criterion::FiniteHorizon(h) => ("finite-horizon", None, Some(h as i64)),
        };
        let geometry = Geometry { width: spec.width, height: spec.height };
        let at = |c: Cell| [c.x as i64, c.y as i64];
        let grid = GridSection {
            width: spec.width as i64,
            height: spec.height as i64,
            start: at(spec.start),
            noise: spec.noise,
            off_grid: match spec.off_grid {
                OffGrid::Stay => "stay".to_string(),
                OffGrid::Fallback(m) => spec.moves[m].name.clone(),
            },
            terminal_rows: spec.terminal_rows.iter().map(|&r| r as i64).collect(),
            terminal_cells: spec.terminal_cells.iter().map(|&c| at(c)).collect(),
            criterion: CriterionFields { criterion: Some(criterion.to_string()), discount, horizon },
            moves: spec
                .moves
                .iter()
                .map(|m| MoveSection { name: m.name.clone(), offset: [m.dx, m.dy] })
                .collect(),
        };
        let candidates = candidates
            .iter()
            .map(|(name, values)| CandidateSection {
                name: Some(name.clone()),
                cells: geometry
                    .cells()
                    .zip(values)
                    .filter(|(_, v)| **v != 0.0)
                    .map(|(c, &value)| CellValue { at: at(c), value })
                    .collect(),
                ..CandidateSection::default()
            })
            .collect();
        DomainFile {
            name,
            grid: Some(grid),
            tabular: None,
            features: BTreeMap::new(),
            candidates,
            sampled: None,
            samples: None,
            prior: Some(prior.to_vec()),
        }
    }
}

/// The per-cell values of every candidate of a model whose rewards are collected on cells
/// (the same for every action); `None` if some reward depends on the action.
pub fn cell_values(model: &RewardUncertainMdp) -> Option<Vec<Vec<f64>>> {
    let a = model.mdp().num_actions();
    (0..model.num_candidates())
        .map(|r| {
            let reward = model.rewards().reward(r);
            let values = reward.values();
            values
                .chunks(a)
                .all(|c| c.iter().all(|&v| v == c[0]))
                .then(|| values.chunks(a).map(|c| c[0]).collect())
        })
        .collect()
}
