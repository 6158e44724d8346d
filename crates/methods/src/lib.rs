//! One way to run a query method: a [`Method`] names it, [`MethodOptions`] hold the options of
//! its family (validated when built), and [`Runner::run`] runs any method for a model, a belief,
//! k, an operator model and a seed, returning one [`MethodResult`]. The command line and the
//! reproduction of the figures both call it, so adding a method means adding it here.
//!
//! ```
//! use evoi_methods::{Method, MethodOptions, Runner};
//! use evoi_query::QuerySize;
//! use evoi_rock::{RewardSetting, RockConfig};
//!
//! let inst = RockConfig::paper(5, RewardSetting::One).generate(7).unwrap();
//! let runner = Runner::new(&inst.model, Some(&inst.geometry), MethodOptions::default());
//! let k = QuerySize::new(2, 5).unwrap();
//! let greedy = runner.run("greedy".parse().unwrap(), inst.model.prior(), k, 0).unwrap();
//! let optimal = runner.run(Method::Optimal, inst.model.prior(), k, 0).unwrap();
//! assert!(greedy.evoi <= optimal.evoi + 1e-9 * optimal.epu.abs());
//! ```

mod method;
mod run;

pub use evoi_trajectory::StartStates;
pub use method::{Method, QueryKind};
pub use run::{Asked, MethodOptions, MethodResult, Runner};

/// What can go wrong when naming or running a method.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MethodError {
    /// A name that is no method's.
    #[error("unknown method {name:?}: expected one of {}", Method::NAMES)]
    Unknown {
        /// The name given.
        name: String,
    },
    /// `sampling-0` or `sampling-pool-0`.
    #[error("the Sampling baselines need at least one sample (sampling-N or sampling-pool-N with N >= 1)")]
    NoSamples,
    /// A trajectory method on a model without a distance between states.
    #[error(
        "{method}: trajectory queries need a distance between states (a grid world's, or evoi_mdp::DiscreteDistance)"
    )]
    NoDistance {
        /// The method's name.
        method: String,
    },
    /// A policy-query method.
    #[error(transparent)]
    PolicyQuery(#[from] evoi_policy_query::PolicyQueryError),
    /// A trajectory-query method.
    #[error(transparent)]
    Trajectory(#[from] evoi_trajectory::TrajectoryError),
    /// The query math.
    #[error(transparent)]
    Query(#[from] evoi_query::QueryError),
}
