//! Running a method: the options of each family, the shared per-model state, and the one result
//! type.

use std::num::NonZeroUsize;
use std::sync::OnceLock;

use evoi_lp::SolveStatus;
use evoi_mdp::{Policy, StateDistance};
use evoi_policy_query::{
    CandidateSet, GreedyBackend, GreedyOptions, GreedyStep, PolicyQuery, best_known, greedy, optimal,
    query_iteration, sampling, sampling_pool,
};
use evoi_query::{Belief, OperatorModel, QuerySize, ResponseModel, RewardUncertainMdp, score_policy_query};
use evoi_trajectory::{
    DEFAULT_LENGTH, FinalQuery, StartStates, TrajectoryContext, TrajectoryOptions, TrajectoryQuery,
    TrajectoryResult, belief_change, disagreement, query_projection, random_query,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::{Method, MethodError};

/// The options of every method family; the defaults are the paper's. Each field's type admits
/// only valid values, so a run never fails on its options.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodOptions {
    /// Greedy steps (greedy, greedy-qi, best-known, and the policy query that query projection
    /// projects). `greedy-milp` always uses the paper's cold MILP.
    pub greedy: GreedyOptions,
    /// Trajectory methods: steps per trajectory (4).
    pub length: NonZeroUsize,
    /// Trajectory methods: sampled queries per start state (20).
    pub samples: NonZeroUsize,
    /// Trajectory methods: how the asked query is drawn at the chosen state.
    pub final_query: FinalQuery,
    /// Trajectory methods: the start states scored (default: all states up to 10,000 of
    /// them, else a seeded sample of 1,000).
    pub starts: StartStates,
    /// How the operator answers. Trajectory methods choose and score their queries under it;
    /// policy methods choose for the noiseless operator (their definition) and are scored under
    /// it.
    pub operator: OperatorModel,
    /// The operator model of trajectory queries when it differs from `operator`: a no-preference
    /// threshold is in the units of the options' scores, values for policies and distances for
    /// trajectories, so the two kinds may need different ones.
    pub trajectory_operator: Option<OperatorModel>,
}

impl Default for MethodOptions {
    fn default() -> Self {
        let trajectory = TrajectoryOptions::default();
        Self {
            greedy: GreedyOptions::default(),
            length: NonZeroUsize::new(DEFAULT_LENGTH).unwrap_or(NonZeroUsize::MIN),
            samples: trajectory.samples,
            final_query: trajectory.final_query,
            starts: StartStates::default(),
            operator: OperatorModel::noiseless(),
            trajectory_operator: None,
        }
    }
}

/// What a query asks.
#[derive(Debug, Clone)]
pub enum Asked {
    /// k policies.
    Policies {
        /// The policies, in answer order.
        policies: Vec<Policy>,
        /// The candidate subsets whose mean reward each policy is optimal for.
        subsets: Vec<CandidateSet>,
        /// The greedy steps, for greedy-based methods (empty otherwise).
        steps: Vec<GreedyStep>,
    },
    /// k trajectories from one start state.
    Trajectories {
        /// The query.
        query: TrajectoryQuery,
        /// The method's heuristic at the chosen state (none for random).
        heuristic: Option<f64>,
    },
}

/// What any method returns: the query and its exact scores under the operator model in use.
#[derive(Debug, Clone)]
pub struct MethodResult {
    /// The method that chose it.
    pub method: Method,
    /// The query.
    pub asked: Asked,
    /// P(answer j | candidate r).
    pub responses: ResponseModel,
    /// Expected utility of selection (Eq. 2), for policy queries.
    pub eus: Option<f64>,
    /// Expected posterior utility (Eq. 1).
    pub epu: f64,
    /// EPU - V*(belief).
    pub evoi: f64,
    /// V*(belief): what the robot gets without asking.
    pub value_without_asking: f64,
    /// optimal, greedy, greedy-milp and best-known: an upper bound on the EPU of every policy
    /// query of at most k options (under any operator model without a "no preference" answer).
    pub epu_upper_bound: Option<f64>,
    /// Greedy methods whose every step is exact: eta = 1 - ((k-1)/k)^k, EUS >= eta * optimal.
    pub greedy_bound: Option<f64>,
    /// MILP statuses met on the way.
    pub statuses: Vec<SolveStatus>,
    /// Query projection: the greedy policy query it projected.
    pub projected: Option<PolicyQuery>,
}

impl MethodResult {
    /// Options asked (distinct: a method never repeats one, but it may ask fewer than k).
    pub fn num_options(&self) -> usize {
        match &self.asked {
            Asked::Policies { policies, .. } => policies.len(),
            Asked::Trajectories { query, .. } => query.trajectories.len(),
        }
    }

    /// (upper bound - EPU) / |upper bound|, for methods with a bound.
    pub fn relative_gap(&self) -> Option<f64> {
        self.epu_upper_bound.map(|b| evoi_policy_query::relative_gap(b, self.epu))
    }
}

/// Runs methods on one model. What does not depend on the belief (each candidate's optimum,
/// the trajectory context with its marginals) is built on first use and kept, so a sequence of
/// runs under changing beliefs solves each candidate once.
pub struct Runner<'a> {
    model: &'a RewardUncertainMdp,
    distance: Option<&'a (dyn StateDistance + Sync)>,
    options: MethodOptions,
    context: OnceLock<TrajectoryContext<'a>>,
}

impl std::fmt::Debug for Runner<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Runner")
            .field("options", &self.options)
            .field("has_distance", &self.distance.is_some())
            .finish_non_exhaustive()
    }
}

impl<'a> Runner<'a> {
    /// A runner for `model`; trajectory methods need `distance`.
    pub fn new(
        model: &'a RewardUncertainMdp,
        distance: Option<&'a (dyn StateDistance + Sync)>,
        options: MethodOptions,
    ) -> Self {
        Self { model, distance, options, context: OnceLock::new() }
    }

    /// The model.
    pub fn model(&self) -> &'a RewardUncertainMdp {
        self.model
    }

    /// The options.
    pub fn options(&self) -> &MethodOptions {
        &self.options
    }

    /// The trajectory context, built on the first call.
    pub fn trajectory_context(&self, method: Method) -> Result<&TrajectoryContext<'a>, MethodError> {
        if let Some(c) = self.context.get() {
            return Ok(c);
        }
        let distance = self.distance.ok_or_else(|| MethodError::NoDistance { method: method.name() })?;
        let built = TrajectoryContext::new(self.model, distance, self.options.length.get())?
            .with_operator(self.options.trajectory_operator.unwrap_or(self.options.operator))
            .with_start_states(self.options.starts);
        Ok(self.context.get_or_init(|| built))
    }

    /// Runs `method` for `belief` with at most `k` options; every random draw comes from ChaCha8
    /// streams of `seed`.
    pub fn run(
        &self,
        method: Method,
        belief: &Belief,
        k: QuerySize,
        seed: u64,
    ) -> Result<MethodResult, MethodError> {
        let (model, greedy_options) = (self.model, &self.options.greedy);
        model.check_query(belief, k)?;
        let (query, steps) = match method {
            Method::Optimal => (optimal(model, belief, k)?.query, Vec::new()),
            Method::Greedy => {
                let g = greedy(model, belief, k, greedy_options)?;
                (g.query, g.steps)
            }
            Method::GreedyMilp => {
                let options = GreedyOptions {
                    backend: GreedyBackend::Milp,
                    warm_start: false,
                    ..greedy_options.clone()
                };
                let g = greedy(model, belief, k, &options)?;
                (g.query, g.steps)
            }
            Method::GreedyQi => {
                let g = greedy(model, belief, k, greedy_options)?;
                (query_iteration(model, belief, &g.query)?, g.steps)
            }
            Method::BestKnown => {
                let b = best_known(model, belief, k, greedy_options)?;
                (b.query, b.greedy.steps)
            }
            Method::Sampling(samples) => {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                (sampling(model, belief, k, samples.get(), &mut rng)?, Vec::new())
            }
            Method::SamplingPool(samples) => {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                (sampling_pool(model, belief, k, samples.get(), &mut rng)?, Vec::new())
            }
            Method::QueryProjection => return self.trajectory(method, query_projection, belief, k, seed),
            Method::BeliefChange => return self.trajectory(method, belief_change, belief, k, seed),
            Method::Disagreement => return self.trajectory(method, disagreement, belief, k, seed),
            Method::Random => return self.trajectory(method, random_query, belief, k, seed),
        };
        let operator = self.options.operator;
        let (responses, eus, epu, evoi) = if operator == OperatorModel::noiseless() {
            let values = model.value_matrix(&query.policies)?;
            (operator.responses(&values), query.eus, query.epu, query.evoi)
        } else {
            let s = score_policy_query(model, belief, &query.policies, operator)?;
            (s.responses, s.eus, s.epu, s.evoi)
        };
        let bound = query.epu_upper_bound.filter(|_| method.has_bound() && !operator.has_no_preference());
        Ok(MethodResult {
            method,
            value_without_asking: model.best_value(belief)?,
            asked: Asked::Policies { policies: query.policies, subsets: query.subsets, steps },
            responses,
            eus: Some(eus),
            epu,
            evoi,
            epu_upper_bound: bound,
            greedy_bound: query.bound,
            statuses: query.statuses,
            projected: None,
        })
    }

    fn trajectory(
        &self,
        method: Method,
        run: TrajectoryMethod,
        belief: &Belief,
        k: QuerySize,
        seed: u64,
    ) -> Result<MethodResult, MethodError> {
        let context = self.trajectory_context(method)?;
        let options = TrajectoryOptions {
            samples: self.options.samples,
            seed,
            final_query: self.options.final_query,
            greedy: self.options.greedy.clone(),
        };
        let TrajectoryResult { query, responses, epu, evoi, heuristic, policy_query } =
            run(context, belief, k, &options)?;
        Ok(MethodResult {
            method,
            asked: Asked::Trajectories { query, heuristic },
            responses,
            eus: None,
            epu,
            evoi,
            value_without_asking: self.model.best_value(belief)?,
            epu_upper_bound: None,
            greedy_bound: None,
            statuses: Vec::new(),
            projected: policy_query,
        })
    }
}

/// The signature the four trajectory methods share.
type TrajectoryMethod = fn(
    &TrajectoryContext<'_>,
    &Belief,
    QuerySize,
    &TrajectoryOptions,
) -> Result<TrajectoryResult, evoi_trajectory::TrajectoryError>;
