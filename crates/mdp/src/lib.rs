//! Tabular MDPs for planning under reward uncertainty: validated models, exact solvers, the
//! occupancy-measure LP, policy evaluation under many rewards, and trajectories.
//!
//! The query crates only ever ask this crate "solve this MDP for this reward" ([`solve`]),
//! "what is this policy worth under these n rewards" ([`occupancy`] and [`RewardSet::values`]),
//! "give me its occupancy measure" and "sample or enumerate its l-step trajectories"
//! ([`sample_trajectory`], [`trajectory_distribution`]).
//!
//! ```
//! use evoi_mdp::{ActionId, MdpBuilder, Reward, StateId, solve};
//! // From state 0, action 0 ends the episode with reward 1 and action 1 with reward 2.
//! let (s0, end) = (StateId::new(0), StateId::new(1));
//! let mut b = MdpBuilder::new(2, 2);
//! b.transition(s0, ActionId::new(0), &[(end, 1.0)])
//!     .transition(s0, ActionId::new(1), &[(end, 1.0)])
//!     .terminal(end)
//!     .start(s0);
//! let mdp = b.build().unwrap();
//! let reward = Reward::new(&mdp, vec![1.0, 2.0, 0.0, 0.0]).unwrap();
//! let solution = solve(&mdp, &reward).unwrap();
//! assert_eq!(solution.policy.action(s0), ActionId::new(1));
//! assert_eq!(solution.start_value(&mdp), 2.0);
//! ```

mod dp;
mod error;
mod evaluate;
mod features;
mod ids;
mod lanes;
mod lp;
mod model;
mod pack;
mod policy;
mod reward;
mod trajectory;

pub use dp::{Solution, TIE_TOLERANCE, greedy_policy, lowest_near_max, solve, solve_into};
pub use error::MdpError;
pub use evaluate::{
    MAX_CYCLIC_STATES, Occupancy, evaluate, occupancy, occupancy_into, policy_expectations, policy_values,
    state_values,
};
pub use features::{Features, MAX_WEIGHTS};
pub use ids::{ActionId, StateId};
pub use lanes::{LANES, LaneSolver};
#[cfg(feature = "lp")]
pub use lp::{LpSolution, solve_lp};
pub use lp::{OccupancyColumns, policy_from_occupancy};
pub use model::{
    Criterion, HorizonLayout, MAX_PAIRS, MAX_TRANSITIONS, Mdp, MdpBuilder, PROBABILITY_TOLERANCE, check_size,
};
pub use pack::PolicyPack;
pub use policy::{Policy, PolicyRef, StochasticPolicy};
pub use reward::{MAX_REWARD, MAX_REWARD_ENTRIES, Reward, RewardSet, arrival_values, check_reward_size};
pub use trajectory::{
    DiscreteDistance, StateDistance, Trajectory, sample_trajectory, state_marginals, trajectory_distribution,
    weighted_index,
};
