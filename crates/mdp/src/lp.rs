//! The occupancy-measure LP of the paper (Eq. 3) on HiGHS, and its flow constraints as a
//! building block for larger models (the greedy MILP of Eq. 7 adds its own columns and rows).

use evoi_lp::{ColumnId, ColumnKind, LinearModel};
#[cfg(feature = "lp")]
use evoi_lp::{Sense, SolveStatus, SolverOptions};

use crate::{ActionId, Mdp, MdpError, Occupancy, Policy, Reward, StateId, lowest_near_max};

/// The x(s, a) columns of the occupancy polytope inside a [`LinearModel`].
#[derive(Debug, Clone)]
pub struct OccupancyColumns {
    /// Column of every pair of a non-terminal state, `None` for terminal states.
    columns: Vec<Option<ColumnId>>,
}

impl OccupancyColumns {
    /// Adds x(s, a) >= 0 for every pair of a non-terminal state, with objective coefficient
    /// `cost[pair]` (or 0), and the flow constraints
    /// `sum_a x(s', a) - gamma sum_{s,a} x(s, a) T(s, a, s') = mu_0(s')` for every non-terminal s'.
    pub fn add_to(mdp: &Mdp, model: &mut LinearModel, cost: Option<&Reward>) -> Result<Self, MdpError> {
        if let Some(r) = cost {
            r.check_len(mdp)?;
        }
        let columns: Vec<Option<ColumnId>> = (0..mdp.num_pairs())
            .map(|p| {
                let s = StateId::new((p / mdp.num_actions()) as u32);
                (!mdp.is_terminal(s)).then(|| {
                    let c = cost.map_or(0.0, |r| r.values()[p]);
                    model.add_column(ColumnKind::Continuous, c, 0.0, f64::INFINITY)
                })
            })
            .collect();
        let mut rows: Vec<Vec<(ColumnId, f64)>> = vec![Vec::new(); mdp.num_states()];
        for s in mdp.states().filter(|&s| !mdp.is_terminal(s)) {
            for a in mdp.actions() {
                let col = columns[mdp.pair(s, a)].expect("non-terminal pairs have columns");
                rows[s.index()].push((col, 1.0));
                let (succ, probs) = mdp.successors(s, a);
                for (&next, &p) in succ.iter().zip(probs) {
                    if !mdp.is_terminal(StateId::new(next)) {
                        rows[next as usize].push((col, -mdp.gamma() * p));
                    }
                }
            }
        }
        let mut start = vec![0.0; mdp.num_states()];
        for (s, p) in mdp.start_distribution() {
            start[s.index()] += p;
        }
        for s in mdp.states().filter(|&s| !mdp.is_terminal(s)) {
            // Self-loops put a pair's column in its own row twice.
            let mut terms = std::mem::take(&mut rows[s.index()]);
            crate::model::merge_by_key(&mut terms);
            model.add_row(start[s.index()], start[s.index()], &terms);
        }
        Ok(Self { columns })
    }

    /// The column of x(s, a), or `None` for a terminal state.
    pub fn column(&self, mdp: &Mdp, state: StateId, action: ActionId) -> Option<ColumnId> {
        self.columns[mdp.pair(state, action)]
    }

    /// Every (pair, column) with a column.
    pub fn iter(&self) -> impl Iterator<Item = (usize, ColumnId)> + '_ {
        self.columns.iter().enumerate().filter_map(|(p, c)| c.map(|c| (p, c)))
    }

    /// Reads x from a primal solution (negative round-off clamped to 0).
    pub fn occupancy(&self, primal: &[f64]) -> Occupancy {
        Occupancy::from_raw(
            self.columns.iter().map(|c| c.map_or(0.0, |c| primal[c.index()].max(0.0))).collect(),
        )
    }
}

/// The result of the occupancy LP.
#[cfg(feature = "lp")]
#[derive(Debug, Clone)]
pub struct LpSolution {
    /// How HiGHS ended.
    pub status: SolveStatus,
    /// The optimal value from the start distribution, when solved.
    pub objective: Option<f64>,
    /// x(s, a), when HiGHS has a primal solution.
    pub occupancy: Option<Occupancy>,
    /// The policy read from x: in each visited state the action of largest x (ties to the lowest
    /// index); states the policy never visits get action 0.
    pub policy: Option<Policy>,
}

/// Visits below this count as zero when reading a policy from x.
const VISIT_TOLERANCE: f64 = 1e-9;

/// Solves max_x sum x(s,a) r(s,a) over the occupancy polytope (paper Eq. 3).
#[cfg(feature = "lp")]
pub fn solve_lp(mdp: &Mdp, reward: &Reward, options: &SolverOptions) -> Result<LpSolution, MdpError> {
    let mut model = LinearModel::new(Sense::Maximise);
    let columns = OccupancyColumns::add_to(mdp, &mut model, Some(reward))?;
    let outcome = model.solve(options)?;
    let occupancy = outcome.primal.as_deref().map(|x| columns.occupancy(x));
    let policy = occupancy.as_ref().map(|x| policy_from_occupancy(mdp, x));
    Ok(LpSolution { status: outcome.status, objective: outcome.objective, occupancy, policy })
}

/// The deterministic policy read from an occupancy measure.
pub fn policy_from_occupancy(mdp: &Mdp, occupancy: &Occupancy) -> Policy {
    let x = occupancy.values();
    let a_count = mdp.num_actions();
    let actions = mdp
        .states()
        .map(|s| {
            let row = &x[s.index() * a_count..(s.index() + 1) * a_count];
            let total: f64 = row.iter().sum();
            if mdp.is_terminal(s) || total <= VISIT_TOLERANCE {
                return ActionId::new(0);
            }
            // Visits are probability mass (the start distribution has mass 1).
            ActionId::from_usize(lowest_near_max(row, total.max(1.0)))
        })
        .collect();
    Policy::from_raw(actions)
}
