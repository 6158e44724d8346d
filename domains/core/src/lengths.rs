//! How long the robot's plans take: an undiscounted world in which some candidate's best plan
//! takes millions of steps on average (it lingers where its reward is positive, and only noise
//! ends the episode) gives values that grow with the episode and mean little, so it is refused
//! with where that plan lingers and the fixes.

use evoi_mdp::{Criterion, occupancy};

use crate::{Domain, DomainError};

/// The most expected steps before a terminal state that a candidate's best plan may take in an
/// undiscounted cyclic world ([`Domain::check_plan_lengths`]).
pub const MAX_PLAN_STEPS: f64 = 1e6;

impl Domain {
    /// Refuses an undiscounted cyclic world in which some candidate's optimal plan takes more
    /// than [`MAX_PLAN_STEPS`] steps on average from the start ([`DomainError::LongPlan`],
    /// naming the candidate, the state or cell the plan visits most and its action there).
    /// Costs nothing past the candidates' optima, which every query needs and keeps. Models
    /// with a discount or a horizon, and acyclic ones, are not checked: their episodes are
    /// bounded.
    pub fn check_plan_lengths(self) -> Result<Self, DomainError> {
        let mdp = self.model.mdp();
        if mdp.criterion() != Criterion::Episodic || mdp.topological_order().is_some() {
            return Ok(self);
        }
        // A model its solver cannot solve (a loop left with probability 1e-300) is not judged
        // here: the solver's own error comes where its numbers are asked for.
        let Ok(optima) = self.model.candidate_optima() else { return Ok(self) };
        let (r, steps) = optima.longest_optimum();
        if steps <= MAX_PLAN_STEPS {
            return Ok(self);
        }
        let policy = optima.policy(r);
        let Ok(x) = occupancy(mdp, &policy) else { return Ok(self) };
        let pair =
            (0..x.values().len()).fold(0, |best, p| if x.values()[p] > x.values()[best] { p } else { best });
        // States are u32-indexed: a pair's state fits.
        let state = mdp.states().nth(pair / mdp.num_actions()).unwrap_or(evoi_mdp::StateId::new(0));
        let place = match self.geometry {
            Some(g) => {
                let c = g.cell(state);
                format!("cell ({}, {})", c.x, c.y)
            }
            None => format!("state {}", state.index()),
        };
        Err(DomainError::LongPlan {
            candidate: self.candidate_names[r].clone(),
            steps,
            place,
            action: self.action_names[policy.action(state).index()].clone(),
            max: MAX_PLAN_STEPS,
        })
    }
}
