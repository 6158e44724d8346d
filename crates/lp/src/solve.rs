//! Solving with HiGHS (the `highs` feature): a [`LinearModel`] as a HiGHS row problem, the
//! options applied, and HiGHS's statuses read back as [`SolveStatus`]es.

use highs::{HighsModelStatus, HighsSolutionStatus, RowProblem};

use crate::{ColumnKind, LinearModel, LpError, Outcome, Sense, SolveStatus, SolverOptions};

impl LinearModel {
    /// Solves the model with HiGHS.
    pub fn solve(&self, options: &SolverOptions) -> Result<Outcome, LpError> {
        self.solve_inner(options, None)
    }

    /// Solves the model with HiGHS, starting from a known point (one value per column): for a
    /// MILP, a feasible `start` is HiGHS's first incumbent, so the result is never worse.
    pub fn solve_from(&self, options: &SolverOptions, start: &[f64]) -> Result<Outcome, LpError> {
        if start.len() != self.columns.len() {
            return Err(LpError::StartLength { got: start.len(), expected: self.columns.len() });
        }
        if let Some(i) = start.iter().position(|v| !v.is_finite()) {
            return Err(LpError::NotFinite { what: format!("start value of column {i}"), value: start[i] });
        }
        self.solve_inner(options, Some(start))
    }

    fn solve_inner(&self, options: &SolverOptions, start: Option<&[f64]>) -> Result<Outcome, LpError> {
        self.validate()?;
        let mut problem = RowProblem::default();
        let cols: Vec<highs::Col> = self
            .columns
            .iter()
            .map(|c| match c.kind {
                ColumnKind::Continuous => problem.add_column(c.cost, c.lower..=c.upper),
                ColumnKind::Binary | ColumnKind::Integer => {
                    problem.add_integer_column(c.cost, c.lower..=c.upper)
                }
            })
            .collect();
        for i in 0..self.rows.len() {
            let r = &self.rows[i];
            problem.add_row(r.lower..=r.upper, self.row_terms(i).iter().map(|&(c, v)| (cols[c], v)));
        }
        let sense = match self.sense() {
            Sense::Maximise => highs::Sense::Maximise,
            Sense::Minimise => highs::Sense::Minimise,
        };
        let mut model = problem
            .try_optimise(sense)
            .map_err(|s| LpError::Solver { stage: "loading the model", status: format!("{s:?}") })?;
        options.apply(&mut model)?;
        if let Some(start) = start {
            model.try_set_solution(Some(start), None, None, None).map_err(|s| LpError::Solver {
                stage: "setting the start point",
                status: format!("{s:?}"),
            })?;
        }
        let solved =
            model.try_solve().map_err(|s| LpError::Solver { stage: "solving", status: format!("{s:?}") })?;
        Ok(Outcome::read(&solved, self.is_mip(), self.columns.is_empty()))
    }
}

impl SolverOptions {
    pub(crate) fn apply(&self, model: &mut highs::Model) -> Result<(), LpError> {
        let fail = |option: &'static str| {
            move |s: highs::TrySetOptionError| LpError::Solver { stage: option, status: format!("{s:?}") }
        };
        let threads = i32::try_from(self.threads.get()).unwrap_or(i32::MAX);
        model.try_set_option("threads", threads).map_err(fail("setting threads"))?;
        if let Some(limit) = self.time_limit {
            model.try_set_option("time_limit", limit.as_secs_f64()).map_err(fail("setting time_limit"))?;
        }
        if let Some(gap) = self.mip_rel_gap {
            model.try_set_option("mip_rel_gap", gap).map_err(fail("setting mip_rel_gap"))?;
            // The relative gap alone decides: HiGHS's absolute gap (1e-6) would otherwise stop
            // branch and bound at a gap that depends on the objective's unit.
            model.try_set_option("mip_abs_gap", 0.0).map_err(fail("setting mip_abs_gap"))?;
        }
        if let Some(seed) = self.seed {
            let seed = i32::try_from(seed % (i32::MAX as u32)).unwrap_or(0);
            model.try_set_option("random_seed", seed).map_err(fail("setting random_seed"))?;
        }
        if self.output {
            model.try_set_option("output_flag", true).map_err(fail("setting output_flag"))?;
            model.try_set_option("log_to_console", true).map_err(fail("setting log_to_console"))?;
        }
        Ok(())
    }
}

impl Outcome {
    pub(crate) fn read(solved: &highs::SolvedModel, is_mip: bool, empty: bool) -> Self {
        let status = match solved.status() {
            HighsModelStatus::Optimal => SolveStatus::Optimal,
            // An empty model is trivially optimal with objective 0.
            HighsModelStatus::ModelEmpty => SolveStatus::Optimal,
            HighsModelStatus::Infeasible => SolveStatus::Infeasible,
            HighsModelStatus::Unbounded => SolveStatus::Unbounded,
            HighsModelStatus::UnboundedOrInfeasible => SolveStatus::UnboundedOrInfeasible,
            HighsModelStatus::ReachedTimeLimit => SolveStatus::TimeLimit,
            HighsModelStatus::ReachedIterationLimit => SolveStatus::IterationLimit,
            HighsModelStatus::ObjectiveBound
            | HighsModelStatus::ObjectiveTarget
            | HighsModelStatus::ReachedSolutionLimit
            | HighsModelStatus::ReachedInterrupt
            | HighsModelStatus::ReachedMemoryLimit => SolveStatus::OtherLimit,
            HighsModelStatus::NotSet
            | HighsModelStatus::LoadError
            | HighsModelStatus::ModelError
            | HighsModelStatus::PresolveError
            | HighsModelStatus::SolveError
            | HighsModelStatus::PostsolveError
            | HighsModelStatus::Unknown => SolveStatus::SolverError,
            // The enum is non-exhaustive: a status of a later HiGHS is not understood.
            _ => SolveStatus::SolverError,
        };
        let feasible = empty || solved.primal_solution_status() == HighsSolutionStatus::Feasible;
        let has_point = feasible && !matches!(status, SolveStatus::Infeasible | SolveStatus::Unbounded);
        let primal = has_point.then(|| solved.get_solution().columns().to_vec());
        let objective = has_point.then(|| solved.objective_value());
        let mip_gap = (has_point && is_mip).then(|| solved.mip_gap());
        let dual_bound = if is_mip {
            solved.double_info_value(c"mip_dual_bound").ok().filter(|b| b.is_finite())
        } else {
            None
        };
        Self { status, primal, objective, mip_gap, dual_bound }
    }
}

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use crate::{ColumnId, ColumnKind, LinearModel, LpError, Sense, SolveStatus, SolverOptions};

    fn lp_max(costs: &[f64]) -> (LinearModel, Vec<ColumnId>) {
        let mut m = LinearModel::new(Sense::Maximise);
        let cols =
            costs.iter().map(|&c| m.add_column(ColumnKind::Continuous, c, 0.0, f64::INFINITY)).collect();
        (m, cols)
    }

    #[test]
    fn optimal_lp_matches_hand_solution() {
        // max 3x + 2y s.t. x + y <= 4, x + 3y <= 6, x <= 3: optimum x = 3, y = 1, value 11.
        let (mut m, c) = lp_max(&[3.0, 2.0]);
        m.add_row(f64::NEG_INFINITY, 4.0, &[(c[0], 1.0), (c[1], 1.0)]);
        m.add_row(f64::NEG_INFINITY, 6.0, &[(c[0], 1.0), (c[1], 3.0)]);
        m.add_row(f64::NEG_INFINITY, 3.0, &[(c[0], 1.0)]);
        let out = m.solve(&SolverOptions::default()).unwrap();
        assert_eq!(out.status, SolveStatus::Optimal);
        let x = out.optimal().unwrap();
        assert!((x[0] - 3.0).abs() < 1e-9 && (x[1] - 1.0).abs() < 1e-9, "{x:?}");
        assert!((out.objective.unwrap() - 11.0).abs() < 1e-9);
        assert_eq!(out.mip_gap, None);
    }

    /// Items (value, weight): (10, 5), (7, 4), (6, 3), capacity 7.
    fn knapsack() -> LinearModel {
        let mut m = LinearModel::new(Sense::Maximise);
        let items = [(10.0, 5.0), (7.0, 4.0), (6.0, 3.0)];
        let cols: Vec<_> =
            items.iter().map(|&(v, _)| m.add_column(ColumnKind::Binary, v, 0.0, 1.0)).collect();
        let terms: Vec<_> = cols.iter().zip(&items).map(|(&c, &(_, w))| (c, w)).collect();
        m.add_row(f64::NEG_INFINITY, 7.0, &terms);
        m
    }

    #[test]
    fn binary_knapsack_is_solved_exactly() {
        // Items (value, weight): (10, 5), (7, 4), (6, 3), capacity 7: best is items 2 and 3 = 13.
        let m = knapsack();
        let out = m.solve(&SolverOptions::default().with_mip_rel_gap(0.0).unwrap()).unwrap();
        assert_eq!(out.status, SolveStatus::Optimal);
        assert!((out.objective.unwrap() - 13.0).abs() < 1e-9);
        let x = out.primal.unwrap();
        assert!(x[0] < 0.5 && x[1] > 0.5 && x[2] > 0.5);
        assert!(out.mip_gap.unwrap() <= 1e-9);
        assert!((out.dual_bound.unwrap() - 13.0).abs() < 1e-6, "{:?}", out.dual_bound);
    }

    #[test]
    fn a_start_point_is_kept_when_the_time_runs_out() {
        // The knapsack again, from the start point {item 1} (value 10), with no time to search:
        // HiGHS keeps the start as its incumbent, and the proven bound is at least the optimum.
        let m = knapsack();
        let options = SolverOptions::default().with_mip_rel_gap(0.0).unwrap();
        let out = m.solve_from(&options, &[1.0, 0.0, 0.0]).unwrap();
        assert!(out.objective.unwrap() >= 10.0 - 1e-9);
        assert!(out.dual_bound.unwrap() >= 13.0 - 1e-6);
        assert_eq!(m.solve_from(&options, &[1.0]).unwrap_err(), LpError::StartLength { got: 1, expected: 3 });
        assert!(matches!(m.solve_from(&options, &[f64::NAN, 0.0, 0.0]), Err(LpError::NotFinite { .. })));
    }

    #[test]
    fn integer_column_is_integral() {
        // max x s.t. 2x <= 7, x integer: 3.
        let mut m = LinearModel::new(Sense::Maximise);
        let x = m.add_column(ColumnKind::Integer, 1.0, 0.0, 100.0);
        m.add_row(f64::NEG_INFINITY, 7.0, &[(x, 2.0)]);
        let out = m.solve(&SolverOptions::default()).unwrap();
        assert!((out.objective.unwrap() - 3.0).abs() < 1e-9);
    }

    #[test]
    fn minimise_is_respected() {
        let mut m = LinearModel::new(Sense::Minimise);
        let x = m.add_column(ColumnKind::Continuous, 1.0, 2.0, 5.0);
        let out = m.solve(&SolverOptions::default()).unwrap();
        assert!((out.primal.unwrap()[x.index()] - 2.0).abs() < 1e-12);
    }

    #[test]
    fn infeasible_is_a_status_not_an_error() {
        let (mut m, c) = lp_max(&[1.0]);
        m.add_row(f64::NEG_INFINITY, -1.0, &[(c[0], 1.0)]);
        let out = m.solve(&SolverOptions::default()).unwrap();
        assert_eq!(out.status, SolveStatus::Infeasible);
        assert_eq!(out.primal, None);
    }

    #[test]
    fn unbounded_is_kept_apart_from_infeasible() {
        let (m, _) = lp_max(&[1.0]);
        let out = m.solve(&SolverOptions::default()).unwrap();
        assert!(
            matches!(out.status, SolveStatus::Unbounded | SolveStatus::UnboundedOrInfeasible),
            "{:?}",
            out.status
        );
        assert_ne!(out.status, SolveStatus::Infeasible);
        assert_eq!(out.objective, None);
    }

    #[test]
    fn empty_model_is_optimal_with_zero_objective() {
        let m = LinearModel::new(Sense::Maximise);
        let out = m.solve(&SolverOptions::default()).unwrap();
        assert_eq!(out.status, SolveStatus::Optimal);
        assert_eq!(out.objective, Some(0.0));
    }

    #[test]
    fn malformed_models_are_errors() {
        let (mut m, c) = lp_max(&[f64::NAN]);
        assert!(matches!(m.solve(&SolverOptions::default()), Err(LpError::NotFinite { .. })));
        m.set_cost(c[0], 1.0);
        m.add_row(0.0, 1.0, &[(ColumnId(7), 1.0)]);
        assert_eq!(
            m.solve(&SolverOptions::default()),
            Err(LpError::UnknownColumn { row: 0, column: 7, columns: 1 })
        );
        let mut m = LinearModel::new(Sense::Maximise);
        m.add_column(ColumnKind::Continuous, 1.0, 2.0, 1.0);
        assert!(matches!(m.solve(&SolverOptions::default()), Err(LpError::CrossedBounds { .. })));
        let mut m = LinearModel::new(Sense::Maximise);
        m.add_column(ColumnKind::Binary, 1.0, 0.0, 2.0);
        assert!(matches!(m.validate(), Err(LpError::CrossedBounds { .. })));
        let mut m = LinearModel::new(Sense::Maximise);
        let x = m.add_column(ColumnKind::Continuous, 1.0, 0.0, 1.0);
        m.add_row(0.0, 1.0, &[(x, f64::INFINITY)]);
        assert!(matches!(m.validate(), Err(LpError::NotFinite { .. })));
        let mut m = LinearModel::new(Sense::Maximise);
        m.add_column(ColumnKind::Continuous, 1.0, f64::INFINITY, f64::INFINITY);
        assert!(matches!(m.validate(), Err(LpError::NotFinite { .. })));
    }

    #[test]
    fn invalid_options_are_errors() {
        assert!(SolverOptions::default().with_mip_rel_gap(-1.0).is_err());
        assert!(SolverOptions::default().with_mip_rel_gap(f64::NAN).is_err());
        assert!(SolverOptions::default().with_time_limit(Duration::ZERO).is_err());
    }

    #[test]
    fn time_limit_returns_status_with_incumbent_or_none() {
        // A MILP large enough not to finish in a millisecond: 40 binary knapsack items.
        let mut m = LinearModel::new(Sense::Maximise);
        let mut terms = Vec::new();
        for i in 0..60 {
            let w = 1000.0 + ((i * 7919) % 613) as f64;
            let c = m.add_column(ColumnKind::Binary, w + ((i * 31) % 17) as f64, 0.0, 1.0);
            terms.push((c, w));
        }
        for k in 0..30 {
            let row: Vec<_> =
                terms.iter().enumerate().map(|(i, &(c, w))| (c, w + ((i * k) % 11) as f64)).collect();
            m.add_row(f64::NEG_INFINITY, 20_000.5 + k as f64, &row);
        }
        let opts = SolverOptions::default()
            .with_time_limit(Duration::from_micros(1))
            .unwrap()
            .with_mip_rel_gap(0.0)
            .unwrap();
        let out = m.solve(&opts).unwrap();
        assert_eq!(out.status, SolveStatus::TimeLimit);
        // Whatever incumbent there is must be feasible for the knapsack rows.
        if let Some(x) = &out.primal {
            let load: f64 = terms.iter().map(|&(c, w)| w * x[c.index()]).sum();
            assert!(load <= 20_000.5 + 1e-6);
        }
    }

    #[test]
    fn errors_are_send_and_sync() {
        fn check<T: Send + Sync + std::error::Error>() {}
        check::<LpError>();
    }
}
