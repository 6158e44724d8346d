//! One way to run a query method: a [`Method`] names it, [`Settings`] are what a user sets for
//! it (the operator model among them), checked once into [`MethodOptions`], and [`Runner::run`]
//! runs any method for a model, a belief, k and a seed, returning one [`MethodResult`]: the
//! query (k capped at the candidates with weight, a policy asked once), its exact scores under
//! the operator model, and why it asks fewer options than asked for. Every front end (the
//! command line, the browser server, Python, the reproduction of the figures) calls it, so
//! adding a method means adding it here.
//!
//! ```
//! use evoi_methods::{Method, MethodOptions, Runner};
//! use evoi_rock::{RewardSetting, RockConfig};
//!
//! let inst = RockConfig::paper(5, RewardSetting::One).generate(7).unwrap();
//! let runner = Runner::new(&inst.model, Some(&inst.geometry), MethodOptions::default());
//! let greedy = runner.run("greedy".parse().unwrap(), inst.model.prior(), 2, 0).unwrap();
//! let optimal = runner.run(Method::Optimal, inst.model.prior(), 2, 0).unwrap();
//! assert!(greedy.evoi <= optimal.evoi + 1e-9 * optimal.epu.abs());
//! // Seven options asked of five candidates: five at most, and the result says why.
//! let capped = runner.run(Method::Greedy, inst.model.prior(), 7, 0).unwrap();
//! assert!(capped.num_options() <= 5 && capped.fewer_note().is_some());
//! ```

mod method;
mod run;
mod settings;

pub use evoi_policy_query::GreedyBackend;
pub use evoi_trajectory::StartStates;
pub use method::{Method, QueryKind};
pub use run::{Asked, Fewer, MethodResult, Runner};
pub use settings::{
    MAX_LENGTH, MAX_SAMPLES, MAX_TIME_LIMIT, MethodOptions, Objective, Operator, SESSION_ABOUT_EQUAL,
    Settings, describe_operator,
};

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
    /// A query of no options (k = 0).
    #[error("a query needs at least one option (k = 0)")]
    NoOptions,
    /// A setting out of range.
    #[error("{name} = {value}: expected {expected}")]
    Setting {
        /// The setting, as [`Settings`] names it.
        name: &'static str,
        /// The value given.
        value: String,
        /// What is expected.
        expected: String,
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
