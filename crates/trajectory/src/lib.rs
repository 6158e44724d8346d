//! Trajectory queries: "starting here, which of these k short plans is most like what you would
//! do?" The robot picks the start state and the plans by projecting its greedy policy query
//! (Eq. 8, h^QP), or by the Expected Belief Change (Eq. 10), Query by Disagreement (Eq. 11) and
//! Random baselines. Every query is scored exactly by the query math crate.
//!
//! **Reuse.** A [`TrajectoryContext`] holds what does not depend on the belief (each candidate's
//! optimal policy, the start states, the operator model and the step marginals), so a sequence
//! of queries under changing beliefs, as in elicitation, builds it once.
//!
//! **Response model.** Candidate r answers with the option u minimising E[d(u, u*)] over u*
//! drawn from her optimal policy's l-step trajectories from the same start (noiseless, ties to
//! the lowest index), or with probability proportional to exp(-beta E[d(u, u*)]) (Boltzmann).
//! Because d sums over steps, that expectation needs only the distribution of the state at each
//! step (exact forward propagation, no enumeration and no cap).
//!
//! **Determinism.** Each start state draws from its own ChaCha stream (seed, state), so one
//! thread and many give identical queries.
//!
//! ```
//! use evoi_grid::{Cell, GridSpec};
//! use evoi_mdp::Reward;
//! use evoi_query::{Belief, QuerySize, RewardUncertainMdp};
//! use evoi_trajectory::{TrajectoryContext, TrajectoryOptions, query_projection};
//! // A 3 x 4 northward grid (its top row ends the episode); one candidate rewards row 2 of the
//! // west column, the other row 2 of the east column.
//! let world = GridSpec::northward(3, 4, Cell::new(1, 0), 0.0).build().unwrap();
//! let (mdp, geometry) = (world.mdp(), world.geometry());
//! let reward = |x: usize| {
//!     let mut v = vec![0.0; mdp.num_pairs()];
//!     let s = geometry.state(Cell::new(x, 2));
//!     for a in mdp.actions() { v[mdp.pair(s, a)] = 1.0; }
//!     Reward::new(mdp, v).unwrap()
//! };
//! let rewards = [reward(0), reward(2)];
//! let model = RewardUncertainMdp::new(mdp.clone(), &rewards, Belief::uniform(2).unwrap()).unwrap();
//! let context = TrajectoryContext::new(&model, &geometry, 2).unwrap();
//! let q = query_projection(&context, model.prior(), QuerySize::new(2, 2).unwrap(), &TrajectoryOptions::default()).unwrap();
//! // Two 2-step paths from one start; the answer tells the candidates apart.
//! assert_eq!(q.query.trajectories.len(), 2);
//! assert!(q.evoi > 0.0);
//! ```

mod context;
mod heuristics;
mod marginals;
mod methods;
mod noisy;
mod starts;

use std::num::NonZeroUsize;

use evoi_mdp::{MdpError, StateId, Trajectory};
use evoi_policy_query::{BackendChoice, GreedyOptions, PolicyQuery, PolicyQueryError};
use evoi_query::{QueryError, ResponseModel};

pub use context::{TrajectoryContext, expected_distance};
pub use marginals::Marginals;
pub use methods::{belief_change, criterion_paths, disagreement, query_projection, random_query};
pub use noisy::{MAX_PATH_POOL, NoisyPaths, path_pool, paths_for_operator};
pub use starts::{AUTO_ALL, AUTO_SAMPLE, MAX_START_COUNT, StartStates};

/// For one policy and start, the distribution of the state at each step.
pub type StepMarginals = Vec<Vec<(StateId, f64)>>;

/// The paper's trajectory length l.
pub const DEFAULT_LENGTH: usize = 4;

/// Errors of trajectory-query construction.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TrajectoryError {
    /// No state of those chosen (`StartStates`) has `length` steps before every terminal state.
    #[error(
        "no start state has {length} steps to go before a terminal state among those chosen (try shorter trajectories, a smaller length; with start states reachable:H, a larger H or all)"
    )]
    NoStartState {
        /// Trajectory length.
        length: usize,
    },
    /// Start states that are none of the forms.
    #[error(
        "start states {given:?}: expected auto, all, reachable:H or sample:N[:SEED] (whole numbers up to 2^40)"
    )]
    Starts {
        /// What was given (its first 60 characters).
        given: String,
    },
    /// Zero trajectory length or zero samples.
    #[error("{what} must be at least 1")]
    Zero {
        /// Which parameter.
        what: &'static str,
    },
    /// An error of the policy-query construction.
    #[error(transparent)]
    PolicyQuery(#[from] PolicyQueryError),
    /// An error of the query math.
    #[error(transparent)]
    Query(#[from] QueryError),
    /// An error of the MDP core.
    #[error(transparent)]
    Mdp(#[from] MdpError),
}

/// How the asked query is generated at the chosen start state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FinalQuery {
    /// A fresh draw from U(s), as the paper describes.
    FreshDraw,
    /// The best of the state's sampled queries under the method's own heuristic.
    BestSample,
}

/// Settings of the trajectory methods (the trajectory length belongs to the
/// [`TrajectoryContext`]); the defaults are the paper's.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryOptions {
    /// Sampled queries per start state for the heuristic's expectation (20).
    pub samples: NonZeroUsize,
    /// Seed of every random draw.
    pub seed: u64,
    /// How the asked query is generated.
    pub final_query: FinalQuery,
    /// Options of the greedy policy query that projection starts from.
    pub greedy: GreedyOptions,
}

impl TrajectoryOptions {
    /// The defaults with `samples` sampled queries per start state (at least 1).
    pub fn with_samples(self, samples: usize) -> Result<Self, TrajectoryError> {
        let samples =
            NonZeroUsize::new(samples).ok_or(TrajectoryError::Zero { what: "samples per state" })?;
        Ok(Self { samples, ..self })
    }
}

impl Default for TrajectoryOptions {
    fn default() -> Self {
        Self {
            samples: NonZeroUsize::new(20).unwrap_or(NonZeroUsize::MIN),
            seed: 0,
            final_query: FinalQuery::FreshDraw,
            greedy: GreedyOptions::default(),
        }
    }
}

/// k trajectories from one start state.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TrajectoryQuery {
    /// The shared start state.
    pub start: StateId,
    /// The options, in response order.
    pub trajectories: Vec<Trajectory>,
}

/// A chosen trajectory query with its exact scores.
#[derive(Debug, Clone)]
pub struct TrajectoryResult {
    /// The query.
    pub query: TrajectoryQuery,
    /// P(answer j | candidate r) under the context's operator model.
    pub responses: ResponseModel,
    /// Expected posterior utility (Eq. 1).
    pub epu: f64,
    /// EPU - V*(psi).
    pub evoi: f64,
    /// The heuristic's value at the chosen state (none for Random).
    pub heuristic: Option<f64>,
    /// For query projection, the greedy policy query it projected.
    pub policy_query: Option<PolicyQuery>,
    /// For query projection, the backend its greedy query ran, and why.
    pub backend: Option<BackendChoice>,
}
