//! Running a method: the shared per-model state, the choice of each method (with the search
//! that builds a query for an operator who errs), and the one result type.

use std::sync::OnceLock;

use evoi_lp::SolveStatus;
use evoi_mdp::{Policy, StateDistance};
use evoi_policy_query::{
    BackendChoice, CandidateSet, GreedyBackend, GreedyOptions, GreedyStep, PolicyQuery, ResponseCriterion,
    best_known, built_for_operator, criterion_query, greedy, optimal, query_iteration, sampling,
    sampling_pool,
};
use evoi_query::{Belief, OperatorModel, QuerySize, ResponseModel, RewardUncertainMdp, score_policy_query};
use evoi_trajectory::{
    TrajectoryContext, TrajectoryOptions, TrajectoryQuery, TrajectoryResult, belief_change, criterion_paths,
    disagreement, paths_for_operator, query_projection, random_query,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::{Method, MethodError, MethodOptions, Objective, QueryKind};

/// Why a query asks fewer options than were asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fewer {
    /// Only this many candidates have weight, and a query asks at most one option per
    /// candidate with weight.
    Support {
        /// Candidates with weight.
        support: usize,
    },
    /// No further distinct option serves any candidate better.
    Distinct,
    /// The query built for a Boltzmann operator dropped options of the paper's query: asking
    /// them would lower its EPU under her.
    ForOperator,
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
    /// The seed of its draws.
    pub seed: u64,
    /// Options asked for (the k given; the query may have fewer, see [`MethodResult::fewer`]).
    pub asked_for: usize,
    /// Why it asks fewer options than asked for, if it does.
    pub fewer: Option<Fewer>,
    /// The operator model its responses and scores are for.
    pub operator: OperatorModel,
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
    /// Methods that build a greedy query (greedy, greedy-milp, greedy-qi, best-known, query
    /// projection): the backend its steps ran, and why.
    pub backend: Option<BackendChoice>,
    /// Criterion methods (info-gain, volume-removal, max-regret, idrl and the three `-paths`
    /// methods): the criterion's value
    /// of the query, under the operator model it was chosen for (information in nats).
    pub criterion_value: Option<f64>,
    /// Greedy, greedy-qi, best-known, optimal and query projection built for a Boltzmann
    /// operator (objective `noisy`): the EPU under her model of the query the construction gave
    /// (for query projection, the projected paths), which the asked query's `epu` is never
    /// below.
    pub noiseless_built_epu: Option<f64>,
}

impl MethodResult {
    /// Options asked (a policy query never repeats one; any query may ask fewer than k).
    pub fn num_options(&self) -> usize {
        match &self.asked {
            Asked::Policies { policies, .. } => policies.len(),
            Asked::Trajectories { query, .. } => query.trajectories.len(),
        }
    }

    /// Why fewer options are asked than were asked for, in words; `None` when none are missing.
    pub fn fewer_note(&self) -> Option<String> {
        let (shown, asked_for) = (self.num_options(), self.asked_for);
        let what = match self.method.kind() {
            QueryKind::Policy => "plans",
            QueryKind::Trajectory => "paths",
        };
        self.fewer.map(|fewer| match fewer {
            Fewer::Support { support } => format!(
                "Only {support} candidate rewards have weight, so {shown} {what} are asked about rather than {asked_for}."
            ),
            Fewer::Distinct => format!(
                "Only {shown} distinct {what} are worth asking about: no further one serves any candidate better ({asked_for} asked for)."
            ),
            Fewer::ForOperator => format!(
                "{shown} {what} are asked about rather than {asked_for}: for this operator, whose answers are noisy, asking more would lower what the robot expects from her answer."
            ),
        })
    }

    /// (upper bound - EPU) / max(|upper bound|, |EPU|), for methods with a bound.
    pub fn relative_gap(&self) -> Option<f64> {
        self.epu_upper_bound.map(|b| evoi_policy_query::relative_gap(b, self.epu))
    }

    /// The EPU bound in EVOI units: no policy query of at most k options has an EVOI above
    /// `epu_upper_bound - value_without_asking` (at least this query's EVOI).
    pub fn evoi_upper_bound(&self) -> Option<f64> {
        self.epu_upper_bound.map(|b| (b - self.value_without_asking).max(self.evoi))
    }

    /// The certified fraction of the best achievable EVOI this query gets, `evoi /
    /// evoi_upper_bound` in [0, 1]: never above the true fraction against the optimal query,
    /// since the bound is at least the optimum's EVOI. 1 when no query is worth asking (a bound
    /// within rounding of 0, 1e-12 of the values' scale).
    pub fn certified_fraction(&self) -> Option<f64> {
        let bound = self.evoi_upper_bound()?;
        let zero = 1e-12 * self.value_without_asking.abs().max(self.epu.abs());
        Some(if bound <= zero { 1.0 } else { (self.evoi / bound).clamp(0.0, 1.0) })
    }
}

/// Runs methods on one model. What does not depend on the belief (each candidate's optimum,
/// the operator models, the trajectory context with its marginals) is built on first use and
/// kept, so a sequence of runs under changing beliefs solves each candidate once.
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

    /// The operator model of queries of `kind`: the options' rationality, and their "about
    /// equal" fraction of the largest difference two options of that kind can have: for plans,
    /// of the largest range of a candidate's values (max over r of V*_r - min_r, unchanged when
    /// a reward is shifted); for paths, of the largest distance between two paths (the length
    /// times the distance's diameter).
    pub fn operator_model(&self, kind: QueryKind) -> Result<OperatorModel, MethodError> {
        let scale = match (self.options.operator.about_equal(), kind) {
            (None, _) => 0.0,
            (Some(_), QueryKind::Policy) => {
                let optima = self.model.candidate_optima()?;
                optima
                    .max_values()
                    .iter()
                    .zip(optima.min_values())
                    .fold(0.0_f64, |m, (hi, lo)| m.max(hi - lo))
            }
            (Some(_), QueryKind::Trajectory) => {
                let diameter = self.distance.map_or(1.0, |d| d.diameter());
                diameter * self.options.length.get() as f64
            }
        };
        self.options.operator.model(scale)
    }

    /// The trajectory context, built on the first call.
    pub fn trajectory_context(&self, method: Method) -> Result<&TrajectoryContext<'a>, MethodError> {
        if let Some(c) = self.context.get() {
            return Ok(c);
        }
        let distance = self.distance.ok_or_else(|| MethodError::NoDistance { method: method.name() })?;
        let built = TrajectoryContext::new(self.model, distance, self.options.length.get())?
            .with_operator(self.operator_model(QueryKind::Trajectory)?)
            .with_start_states(self.options.starts);
        Ok(self.context.get_or_init(|| built))
    }

    /// Runs `method` for `belief` asking for `k` options; every random draw comes from ChaCha8
    /// streams of `seed`. The query asks at most one option per candidate with weight, so k
    /// is capped at their number ([`MethodResult::fewer`] says so), and a policy query asks
    /// each policy once (the one place every method passes through).
    pub fn run(
        &self,
        method: Method,
        belief: &Belief,
        k: usize,
        seed: u64,
    ) -> Result<MethodResult, MethodError> {
        let model = self.model;
        if k == 0 {
            return Err(MethodError::NoOptions);
        }
        model.check_belief(belief)?;
        method.check_built()?;
        method.check_candidates(model.num_candidates())?;
        let support = belief.support().count();
        let size = QuerySize::new(k.min(support).min(model.num_candidates()), model.num_candidates())?;
        let mut result = self.choose(method, belief, size, seed)?;
        result.asked_for = k;
        result.fewer = match result.num_options() {
            shown if shown >= k => None,
            shown if shown == support => Some(Fewer::Support { support }),
            // `choose` says when the search for a noisy operator dropped options.
            _ => Some(result.fewer.unwrap_or(Fewer::Distinct)),
        };
        Ok(result)
    }

    /// Whether greedy, greedy-qi, best-known, optimal and query projection build their queries
    /// for the operator: she errs (a finite beta) and the objective is `noisy`.
    fn builds_for_operator(&self) -> bool {
        self.options.operator.beta().is_some() && self.options.objective == Objective::Noisy
    }

    fn choose(
        &self,
        method: Method,
        belief: &Belief,
        k: QuerySize,
        seed: u64,
    ) -> Result<MethodResult, MethodError> {
        let (model, greedy_options) = (self.model, &self.options.greedy);
        // Criterion methods: the criterion's value of the query they chose.
        let mut criterion_value = None;
        let (query, steps, backend) = match method {
            Method::Optimal => (optimal(model, belief, k)?.query, Vec::new(), None),
            Method::Greedy => {
                let g = greedy(model, belief, k, greedy_options)?;
                (g.query, g.steps, Some(g.choice))
            }
            Method::GreedyMilp => {
                let options = GreedyOptions {
                    backend: GreedyBackend::Milp,
                    warm_start: false,
                    ..greedy_options.clone()
                };
                let g = greedy(model, belief, k, &options)?;
                (g.query, g.steps, Some(g.choice))
            }
            Method::GreedyQi => {
                let g = greedy(model, belief, k, greedy_options)?;
                (query_iteration(model, belief, &g.query)?, g.steps, Some(g.choice))
            }
            Method::BestKnown => {
                let b = best_known(model, belief, k, greedy_options)?;
                (b.query, b.greedy.steps, Some(b.greedy.choice))
            }
            Method::Sampling(samples) => {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                (sampling(model, belief, k, samples.get(), &mut rng)?, Vec::new(), None)
            }
            Method::SamplingPool(samples) => {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                (sampling_pool(model, belief, k, samples.get(), &mut rng)?, Vec::new(), None)
            }
            Method::QueryProjection => return self.trajectory(method, query_projection, belief, k, seed),
            Method::BeliefChange => return self.trajectory(method, belief_change, belief, k, seed),
            Method::Disagreement => return self.trajectory(method, disagreement, belief, k, seed),
            Method::Random => return self.trajectory(method, random_query, belief, k, seed),
            Method::InfoGain
            | Method::VolumeRemoval
            | Method::MaxRegret
            | Method::Thompson
            | Method::Idrl => {
                let criterion =
                    method.criterion().ok_or_else(|| MethodError::Unknown { name: method.name() })?;
                let operator = self.operator_model(QueryKind::Policy)?;
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                let c = criterion_query(model, belief, k, criterion, operator, greedy_options, &mut rng)?;
                criterion_value = c.value;
                (c.query, Vec::new(), None)
            }
            Method::InfoGainPaths | Method::VolumeRemovalPaths | Method::IdrlPaths => {
                let criterion =
                    method.criterion().ok_or_else(|| MethodError::Unknown { name: method.name() })?;
                let run = |c: &TrajectoryContext<'_>, b: &Belief, k: QuerySize, o: &TrajectoryOptions| {
                    criterion_paths(c, b, k, o, criterion)
                };
                return self.trajectory(method, run, belief, k, seed);
            }
        };
        let mut query = query.distinct(model, belief)?;
        let operator = self.operator_model(QueryKind::Policy)?;
        let builds =
            matches!(method, Method::Greedy | Method::GreedyQi | Method::BestKnown | Method::Optimal);
        let (mut steps, mut fewer, mut noiseless_built_epu) = (steps, None, None);
        if builds && self.builds_for_operator() {
            let built = query.policies.len();
            let improved = built_for_operator(model, belief, k, query, operator)?;
            if improved.moves > 0 {
                // The greedy steps describe the construction's options, no longer the asked ones.
                steps.clear();
                if improved.query.policies.len() < built {
                    fewer = Some(Fewer::ForOperator);
                }
            }
            noiseless_built_epu = Some(improved.start_epu);
            query = improved.query;
        }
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
            seed,
            asked_for: k.get(),
            fewer,
            operator,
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
            backend,
            criterion_value,
            noiseless_built_epu,
        })
    }

    fn trajectory(
        &self,
        method: Method,
        run: impl Fn(
            &TrajectoryContext<'_>,
            &Belief,
            QuerySize,
            &TrajectoryOptions,
        ) -> Result<TrajectoryResult, evoi_trajectory::TrajectoryError>,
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
        let TrajectoryResult {
            mut query,
            mut responses,
            mut epu,
            mut evoi,
            heuristic,
            policy_query,
            backend,
        } = run(context, belief, k, &options)?;
        let (mut fewer, mut noiseless_built_epu) = (None, None);
        if method == Method::QueryProjection && self.builds_for_operator() {
            let built = query.trajectories.len();
            let improved = paths_for_operator(context, belief, k, &query, seed)?;
            noiseless_built_epu = Some(improved.start_epu);
            if improved.moves > 0 {
                if improved.query.trajectories.len() < built {
                    fewer = Some(Fewer::ForOperator);
                }
                query = improved.query;
                (responses, epu, evoi) = context.score(belief, &query)?;
            }
        }
        // A criterion method's value is the asked query's (the heuristic is its state's mean).
        let criterion_value = match method.criterion() {
            Some(c) => ResponseCriterion::new(c, self.model, belief)?
                .map(|s| s.value(belief, &responses))
                .transpose()?,
            None => None,
        };
        Ok(MethodResult {
            method,
            seed,
            asked_for: k.get(),
            fewer,
            operator: context.operator(),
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
            backend,
            criterion_value,
            noiseless_built_epu,
        })
    }
}
