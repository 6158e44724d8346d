//! Validation: a parsed file into a reward-uncertain MDP, every problem a [`DomainFileError`]
//! naming the file, the field, the value and what was expected.

use evoi_grid::{Cell, Geometry, GridSpec, Move, OffGrid};
use evoi_mdp::{ActionId, Criterion, Mdp, MdpBuilder, Reward, RewardSet, StateId};
use evoi_query::{Belief, RewardUncertainMdp};

use evoi_domain::{CellFeature, Domain, DomainError};

use crate::{
    CandidateSection, CriterionFields, DomainFile, DomainFileError, GridSection, Outcome, TabularSection,
};

pub(crate) struct Validator<'a> {
    pub(crate) file: &'a str,
}

impl Validator<'_> {
    pub(crate) fn field(
        &self,
        field: impl Into<String>,
        value: impl std::fmt::Debug,
        expected: impl Into<String>,
    ) -> DomainFileError {
        DomainFileError::Field {
            file: self.file.to_string(),
            field: field.into(),
            value: written(value),
            expected: expected.into(),
        }
    }

    pub(crate) fn model(&self, e: impl std::fmt::Display) -> DomainFileError {
        DomainFileError::Model { file: self.file.to_string(), message: e.to_string() }
    }

    pub(crate) fn index(&self, field: &str, value: i64, bound: usize) -> Result<usize, DomainFileError> {
        usize::try_from(value)
            .ok()
            .filter(|&v| v < bound)
            .ok_or_else(|| self.field(field, value, format!("an index in 0..{bound}")))
    }

    /// A reward: finite and at most [`MAX_REWARD`] in magnitude.
    pub(crate) fn reward(&self, field: &str, value: f64) -> Result<f64, DomainFileError> {
        if value.is_finite() && value.abs() <= MAX_REWARD {
            Ok(value)
        } else {
            Err(self.field(field, value, "a finite reward of magnitude at most 1e150"))
        }
    }

    fn finite(&self, field: &str, value: f64) -> Result<f64, DomainFileError> {
        if value.is_finite() { Ok(value) } else { Err(self.field(field, value, "a finite number")) }
    }

    pub(crate) fn size(&self, field: &str, value: i64, max: i64) -> Result<usize, DomainFileError> {
        if (1..=max).contains(&value) {
            Ok(value as usize)
        } else {
            Err(self.field(field, value, format!("an integer in 1..={max}")))
        }
    }

    fn criterion(&self, section: &str, c: &CriterionFields) -> Result<Criterion, DomainFileError> {
        let name = c.criterion.as_deref().unwrap_or("episodic");
        let unexpected = |f: &str, v: &dyn std::fmt::Debug| {
            self.field(format!("{section}.{f}"), v, format!("no {f} for criterion {name:?}"))
        };
        match name {
            "episodic" => {
                if let Some(d) = c.discount {
                    return Err(unexpected("discount", &d));
                }
                if let Some(h) = c.horizon {
                    return Err(unexpected("horizon", &h));
                }
                Ok(Criterion::Episodic)
            }
            "discounted" => {
                if let Some(h) = c.horizon {
                    return Err(unexpected("horizon", &h));
                }
                match c.discount {
                    Some(d) if d > 0.0 && d <= 1.0 => Ok(Criterion::Discounted(d)),
                    other => {
                        Err(self.field(format!("{section}.discount"), other, "a discount factor in (0, 1]"))
                    }
                }
            }
            "finite-horizon" => {
                if let Some(d) = c.discount {
                    return Err(unexpected("discount", &d));
                }
                match c.horizon {
                    Some(h) if (1..=100_000).contains(&h) => Ok(Criterion::FiniteHorizon(h as usize)),
                    other => Err(self.field(
                        format!("{section}.horizon"),
                        other,
                        "a number of steps in 1..=100000",
                    )),
                }
            }
            other => Err(self.field(
                format!("{section}.criterion"),
                other,
                "\"episodic\", \"discounted\" or \"finite-horizon\"",
            )),
        }
    }

    pub(crate) fn domain(&self, d: &DomainFile) -> Result<Domain, DomainFileError> {
        let given = self.given(d)?;
        let candidates: &[CandidateSection] = &given.candidates;
        if candidates.is_empty() {
            return Err(self.field(
                "candidates",
                "[]",
                "at least one [[candidates]] entry or a [sampled] section",
            ));
        }
        let n = candidates.len();
        let budget = |mdp: &Mdp| evoi_mdp::check_reward_size(mdp, n).map_err(|e| self.model(e));
        let mut cell_values = Vec::new();
        let mut features = Vec::new();
        let (mdp, rewards, geometry, moves) = match (&d.grid, &d.tabular) {
            (Some(g), None) => {
                let (mdp, geometry, moves) = self.grid(g)?;
                features = self.grid_features(d, geometry)?;
                let names = d.feature_names();
                let linear = !features.is_empty() && candidates.iter().all(|c| c.cells.is_empty());
                let rewards = if linear {
                    self.linear_rewards(&mdp, candidates, &features, &names)?
                } else {
                    budget(&mdp)?;
                    cell_values = self.grid_cell_values(candidates, &features, &names, geometry)?;
                    let rewards = cell_values
                        .iter()
                        .map(|values| Reward::from_state_values(&mdp, values).map_err(|e| self.model(e)))
                        .collect::<Result<Vec<_>, _>>()?;
                    RewardSet::new(&mdp, &rewards).map_err(|e| self.model(e))?
                };
                (mdp, rewards, Some(geometry), moves)
            }
            (None, Some(t)) => {
                if !d.features.is_empty() {
                    return Err(self.field(
                        "features",
                        d.features.keys().collect::<Vec<_>>(),
                        "no cell features in a tabular model (its features are [tabular.features], of pairs)",
                    ));
                }
                let mdp = self.tabular(t)?;
                let linear = !t.features.is_empty()
                    && candidates.iter().all(|c| c.state_rewards.is_empty() && c.pairs.is_empty());
                let rewards = if linear {
                    self.tabular_linear_rewards(&mdp, t, candidates)?
                } else {
                    budget(&mdp)?;
                    let rewards = self.tabular_rewards(candidates, &mdp)?;
                    RewardSet::new(&mdp, &rewards).map_err(|e| self.model(e))?
                };
                (mdp, rewards, None, (0..t.actions).map(|a| format!("action {a}")).collect())
            }
            (Some(_), Some(_)) => {
                return Err(self.field("grid, tabular", "both", "exactly one of [grid] and [tabular]"));
            }
            (None, None) => {
                return Err(self.field("grid, tabular", "neither", "exactly one of [grid] and [tabular]"));
            }
        };
        let prior = match (&d.prior, given.prior) {
            (None, Some(p)) => Belief::new(p).map_err(|e| self.model(e))?,
            (None, None) => Belief::uniform(n).map_err(|e| self.model(e))?,
            (Some(p), _) => {
                if p.len() != n {
                    return Err(self.field("prior", p, format!("{n} probabilities, one per candidate")));
                }
                for (i, &x) in p.iter().enumerate() {
                    if !(x.is_finite() && x >= 0.0) {
                        return Err(self.field(format!("prior[{i}]"), x, "a probability >= 0"));
                    }
                }
                Belief::new(p.clone())
                    .map_err(|_| self.field("prior", p, "probabilities summing to 1 (within 1e-9)"))?
            }
        };
        let model = RewardUncertainMdp::from_set(mdp, rewards, prior).map_err(|e| self.model(e))?;
        let names: Vec<String> = candidates
            .iter()
            .enumerate()
            .map(|(i, c)| c.name.clone().unwrap_or_else(|| format!("candidate {i}")))
            .collect();
        let mut domain = Domain::new(model).with_name(d.name.clone()).with_candidate_names(names).map_err(
            |e| match e {
                DomainError::EmptyName { index, .. } => self.field(
                    format!("candidates[{index}].name"),
                    &candidates[index].name,
                    "a name that is not empty",
                ),
                DomainError::RepeatedName { index, name, .. } => {
                    self.field(format!("candidates[{index}].name"), &name, "a name no other candidate has")
                }
                other => self.model(other),
            },
        )?;
        domain = match geometry {
            Some(g) => domain.with_grid(g, moves),
            None => domain.with_action_names(moves),
        }
        .map_err(|e| self.model(e))?;
        if !cell_values.is_empty() {
            domain = domain.with_cell_values(cell_values).map_err(|e| self.model(e))?;
        }
        if !features.is_empty() {
            domain = domain.with_features(features).map_err(|e| self.model(e))?;
        }
        if let Some(read) = given.read {
            domain = domain.with_samples_read(read);
        }
        domain.check_plan_lengths().map_err(|e| self.model(e))
    }

    pub(crate) fn cell(
        &self,
        field: &str,
        at: [i64; 2],
        geometry: Geometry,
    ) -> Result<Cell, DomainFileError> {
        let inside = |v: i64, bound: usize| v >= 0 && (v as u64) < bound as u64;
        if inside(at[0], geometry.width) && inside(at[1], geometry.height) {
            Ok(Cell::new(at[0] as usize, at[1] as usize))
        } else {
            Err(self.field(
                field,
                at,
                format!("a cell [x, y] with 0 <= x < {} and 0 <= y < {}", geometry.width, geometry.height),
            ))
        }
    }

    fn grid(&self, g: &GridSection) -> Result<(Mdp, Geometry, Vec<String>), DomainFileError> {
        let width = self.size("grid.width", g.width, 10_000)?;
        let height = self.size("grid.height", g.height, 10_000)?;
        if width * height > 4_000_000 {
            return Err(self.field("grid.width * grid.height", width * height, "at most 4000000 cells"));
        }
        let geometry = Geometry { width, height };
        let start = self.cell("grid.start", g.start, geometry)?;
        if !(0.0..=1.0).contains(&g.noise) {
            return Err(self.field("grid.noise", g.noise, "a probability in [0, 1]"));
        }
        if g.moves.is_empty() || g.moves.len() > 64 {
            return Err(self.field("grid.moves", g.moves.len(), "between 1 and 64 [[grid.moves]] entries"));
        }
        let mut moves = Vec::new();
        for (i, m) in g.moves.iter().enumerate() {
            if m.offset.iter().any(|v| v.unsigned_abs() > 10_000) {
                return Err(self.field(
                    format!("grid.moves[{i}].offset"),
                    m.offset,
                    "offsets of at most 10000 cells",
                ));
            }
            if moves.iter().any(|x: &Move| x.name == m.name) {
                return Err(self.field(
                    format!("grid.moves[{i}].name"),
                    &m.name,
                    "a name not used by another move",
                ));
            }
            moves.push(Move::new(&m.name, m.offset[0], m.offset[1]));
        }
        let off_grid = match g.off_grid.as_str() {
            "stay" => OffGrid::Stay,
            name => OffGrid::Fallback(
                moves
                    .iter()
                    .position(|m| m.name == name)
                    .ok_or_else(|| self.field("grid.off_grid", name, "\"stay\" or the name of a move"))?,
            ),
        };
        let terminal_rows = g
            .terminal_rows
            .iter()
            .enumerate()
            .map(|(i, &r)| self.index(&format!("grid.terminal_rows[{i}]"), r, height))
            .collect::<Result<Vec<_>, _>>()?;
        let terminal_cells = g
            .terminal_cells
            .iter()
            .enumerate()
            .map(|(i, &c)| self.cell(&format!("grid.terminal_cells[{i}]"), c, geometry))
            .collect::<Result<Vec<_>, _>>()?;
        let spec = GridSpec {
            width,
            height,
            start,
            moves,
            off_grid,
            noise: g.noise,
            noise_rule: evoi_grid::NoiseRule::UniformMove,
            terminal_rows,
            terminal_cells,
            criterion: self.criterion("grid", &g.criterion)?,
        };
        let world = spec.build().map_err(|e| self.model(e))?;
        let names = world.moves().iter().map(|m| m.name.clone()).collect();
        let (mdp, geometry) = world.into_parts();
        Ok((mdp, geometry, names))
    }

    /// Each candidate's value of each cell.
    fn grid_cell_values(
        &self,
        candidates: &[CandidateSection],
        features: &[CellFeature],
        names: &[&str],
        geometry: Geometry,
    ) -> Result<Vec<Vec<f64>>, DomainFileError> {
        let weights = self.candidate_weights(candidates, names)?;
        let base = geometry.width * geometry.height;
        candidates
            .iter()
            .enumerate()
            .map(|(i, c)| {
                if !c.state_rewards.is_empty() || !c.pairs.is_empty() {
                    return Err(self.field(
                        format!("candidates[{i}]"),
                        "state_rewards/pairs",
                        "cells or weights in a grid world",
                    ));
                }
                let mut values = vec![0.0; base];
                let mut seen = vec![false; base];
                for (j, cv) in c.cells.iter().enumerate() {
                    let cell = self.cell(&format!("candidates[{i}].cells[{j}].at"), cv.at, geometry)?;
                    let s = geometry.state(cell).index();
                    if seen[s] {
                        return Err(self.field(
                            format!("candidates[{i}].cells[{j}].at"),
                            cv.at,
                            "a cell not listed before for this candidate",
                        ));
                    }
                    seen[s] = true;
                    values[s] += self.reward(&format!("candidates[{i}].cells[{j}].value"), cv.value)?;
                }
                for (feature, &w) in features.iter().zip(&weights[i]) {
                    for &s in &feature.cells {
                        values[s] += w;
                    }
                }
                Ok(values)
            })
            .collect()
    }

    fn tabular(&self, t: &TabularSection) -> Result<Mdp, DomainFileError> {
        let states = self.size("tabular.states", t.states, 10_000_000)?;
        let actions = self.size("tabular.actions", t.actions, 1_000)?;
        if states.saturating_mul(actions) > evoi_mdp::MAX_PAIRS {
            return Err(self.field(
                "tabular.states * tabular.actions",
                states * actions,
                format!("at most {} pairs (the size budget)", evoi_mdp::MAX_PAIRS),
            ));
        }
        let mut b = MdpBuilder::new(states, actions);
        let outcomes = |field: &str, list: &[Outcome]| -> Result<Vec<(StateId, f64)>, DomainFileError> {
            list.iter()
                .enumerate()
                .map(|(i, o)| {
                    let s = self.index(&format!("{field}[{i}].state"), o.state, states)?;
                    let p = self.finite(&format!("{field}[{i}].p"), o.p)?;
                    Ok((StateId::new(s as u32), p))
                })
                .collect()
        };
        match (t.start, t.start_distribution.is_empty()) {
            (Some(s), true) => {
                b.start(StateId::new(self.index("tabular.start", s, states)? as u32));
            }
            (None, false) => {
                b.start_distribution(&outcomes("tabular.start_distribution", &t.start_distribution)?);
            }
            _ => {
                return Err(self.field(
                    "tabular.start",
                    t.start,
                    "exactly one of start and start_distribution",
                ));
            }
        }
        for (i, &s) in t.terminal.iter().enumerate() {
            b.terminal(StateId::new(self.index(&format!("tabular.terminal[{i}]"), s, states)? as u32));
        }
        let mut given = std::collections::HashSet::new();
        for (i, tr) in t.transitions.iter().enumerate() {
            let s = self.index(&format!("tabular.transitions[{i}].state"), tr.state, states)?;
            let a = self.index(&format!("tabular.transitions[{i}].action"), tr.action, actions)?;
            if !given.insert((s, a)) {
                return Err(self.field(
                    format!("tabular.transitions[{i}]"),
                    (s, a),
                    "one entry per (state, action)",
                ));
            }
            let to = outcomes(&format!("tabular.transitions[{i}].to"), &tr.to)?;
            b.transition(StateId::new(s as u32), ActionId::new(a as u32), &to);
        }
        b.criterion(self.criterion("tabular", &t.criterion)?);
        b.build().map_err(|e| self.model(e))
    }

    fn tabular_rewards(
        &self,
        candidates: &[CandidateSection],
        mdp: &Mdp,
    ) -> Result<Vec<Reward>, DomainFileError> {
        let horizon = mdp.horizon();
        let states = horizon.map_or(mdp.num_states(), |h| h.base_states);
        let actions = mdp.num_actions();
        candidates
            .iter()
            .enumerate()
            .map(|(i, c)| {
                if !c.cells.is_empty() || !c.weights.is_empty() {
                    return Err(self.field(
                        format!("candidates[{i}]"),
                        "cells/weights",
                        "state_rewards or pairs in a tabular model",
                    ));
                }
                let mut values = vec![0.0; states * actions];
                if !c.state_rewards.is_empty() {
                    if c.state_rewards.len() != states {
                        return Err(self.field(
                            format!("candidates[{i}].state_rewards"),
                            c.state_rewards.len(),
                            format!("{states} values, one per state"),
                        ));
                    }
                    let state_values = c
                        .state_rewards
                        .iter()
                        .enumerate()
                        .map(|(s, &v)| self.reward(&format!("candidates[{i}].state_rewards[{s}]"), v))
                        .collect::<Result<Vec<_>, _>>()?;
                    values = evoi_mdp::arrival_values(mdp, &state_values).map_err(|e| self.model(e))?;
                }
                let mut given = std::collections::HashSet::new();
                for (j, p) in c.pairs.iter().enumerate() {
                    let s = self.index(&format!("candidates[{i}].pairs[{j}].state"), p.state, states)?;
                    let a = self.index(&format!("candidates[{i}].pairs[{j}].action"), p.action, actions)?;
                    if mdp.is_terminal(StateId::new(s as u32)) {
                        return Err(self.field(
                            format!("candidates[{i}].pairs[{j}].state"),
                            p.state,
                            "a non-terminal state (a terminal state has no actions; give its reward in state_rewards, collected on arrival)",
                        ));
                    }
                    if !given.insert((s, a)) {
                        return Err(self.field(
                            format!("candidates[{i}].pairs[{j}]"),
                            (p.state, p.action),
                            "a (state, action) not listed before for this candidate",
                        ));
                    }
                    values[s * actions + a] +=
                        self.reward(&format!("candidates[{i}].pairs[{j}].value"), p.value)?;
                }
                Reward::new(mdp, values).map_err(|e| self.model(e))
            })
            .collect()
    }
}

/// The largest reward magnitude a file may give (the models' own limit).
pub(crate) const MAX_REWARD: f64 = evoi_mdp::MAX_REWARD;

/// A value as the user wrote it: an option by its content (or "(not given)"), numbers in
/// Rust's shortest round-trip form (1e308, not 309 digits).
fn written(value: impl std::fmt::Debug) -> String {
    let shown = format!("{value:?}");
    if shown == "None" {
        return "(not given)".to_string();
    }
    match shown.strip_prefix("Some(").and_then(|rest| rest.strip_suffix(')')) {
        Some(inner) => inner.to_string(),
        None => shown,
    }
}
