//! Trajectory queries built for the operator who answers them: query projection's paths
//! improved by the policy queries' local search ([`ascend_options`]) on their EPU under the
//! context's operator, over a pool of paths from the same start state.
//!
//! **The pool**: the query's own paths, then one path drawn from the start under each distinct
//! candidate optimum, those of most belief mass first (ties to the lower index), until
//! [`MAX_PATH_POOL`] paths; each path once. The draws come from a ChaCha stream of the seed that
//! no other draw of the trajectory methods uses, so the same seed gives the same pool.

use evoi_mdp::{Trajectory, sample_trajectory};
use evoi_policy_query::{Start, ascend_options};
use evoi_query::{Belief, Planner, QuerySize, epu_with};

use crate::heuristics::stream;
use crate::{TrajectoryContext, TrajectoryError, TrajectoryQuery};

/// The most paths in the pool of the search for a noisy operator (each move's score costs one
/// exact solve per answer, and a pass scores about k x the pool's size moves).
pub const MAX_PATH_POOL: usize = 64;

/// The first stream of the pool's draws: past every start state's own stream (states are
/// below 2^40) and below the fresh draws' streams (from u64::MAX down).
const POOL_STREAMS: u64 = 1 << 62;

/// A trajectory query improved for a noisy operator, with the EPU of both it and the query it
/// started from.
#[derive(Debug, Clone, PartialEq)]
pub struct NoisyPaths {
    /// The query: the same start, kept paths in their places, a replacement in the place of the
    /// path it replaced, an added one last.
    pub query: TrajectoryQuery,
    /// Its EPU under the context's operator.
    pub epu: f64,
    /// The EPU of the query the search started from, as [`TrajectoryContext::score`] gives it.
    pub start_epu: f64,
    /// Moves made.
    pub moves: usize,
}

/// `start` (a trajectory query of at most `k` paths for `belief`) improved by the local search
/// for the context's operator, over the pool drawn with `seed`.
pub fn paths_for_operator(
    context: &TrajectoryContext<'_>,
    belief: &Belief,
    k: QuerySize,
    start: &TrajectoryQuery,
    seed: u64,
) -> Result<NoisyPaths, TrajectoryError> {
    let model = context.model();
    model.check_query(belief, k)?;
    // The start's marginals serve its own score and the pool's; the start is scored as
    // `TrajectoryContext::score` scores it (a fresh planner), so an unmoved search reports the
    // method's EPU bit for bit.
    let marginals = context.marginals(start.start)?;
    let start_responses = context.responses(&marginals, &start.trajectories)?;
    let start_epu = epu_with(&mut Planner::new(model), belief, &start_responses)?;
    let (pool, own) = path_pool(context, belief, start, seed)?;
    // rows[g][i]: the expected distance of pool path i under the marginals g, and the score of
    // candidate r (minus that distance for r's marginals), the numbers
    // `TrajectoryContext::responses` computes for a query of these paths.
    let rows = context.distinct_distances(&marginals, &pool);
    let n = belief.len();
    let operator = context.operator();
    let score = |planner: &mut Planner<'_>, options: &[usize]| -> Result<f64, TrajectoryError> {
        let k = options.len();
        let mut flat = Vec::with_capacity(n * k);
        for r in 0..n {
            let row = &rows[marginals.group_of(r)];
            flat.extend(options.iter().map(|&i| -row[i]));
        }
        let responses = operator.responses_from_scores(n, k, &flat)?;
        Ok(epu_with(planner, belief, &responses)?)
    };
    let tolerance = 1e-12 * model.candidate_optima()?.value_scale().max(start_epu.abs());
    // The pool opens with the start's paths, each once.
    let start_at = Start { options: (0..own).collect(), asked: start.trajectories.len(), epu: start_epu };
    let searched = ascend_options(start_at, pool.len(), k.get(), tolerance, || Planner::new(model), score)?;
    let query = if searched.moves == 0 {
        start.clone()
    } else {
        TrajectoryQuery {
            start: start.start,
            trajectories: searched.options.iter().map(|&i| pool[i].clone()).collect(),
        }
    };
    Ok(NoisyPaths { query, epu: searched.epu, start_epu, moves: searched.moves })
}

/// The pool of [`paths_for_operator`] at the query's start state (see the module's
/// documentation), and how many of its paths are the query's own (they come first).
pub fn path_pool(
    context: &TrajectoryContext<'_>,
    belief: &Belief,
    start: &TrajectoryQuery,
    seed: u64,
) -> Result<(Vec<Trajectory>, usize), TrajectoryError> {
    let mut out: Vec<Trajectory> = Vec::new();
    for u in &start.trajectories {
        if !out.contains(u) {
            out.push(u.clone());
        }
    }
    let own = out.len();
    let (optima, of) = context.distinct_optima();
    let mut mass = vec![0.0; optima.num_distinct()];
    for (&i, &psi) in of.iter().zip(belief.probabilities()) {
        mass[i] += psi;
    }
    let mut order: Vec<usize> = (0..mass.len()).filter(|&i| mass[i] > 0.0).collect();
    order.sort_by(|&a, &b| mass[b].total_cmp(&mass[a]).then(a.cmp(&b)));
    let mut rng = stream(seed, POOL_STREAMS + start.start.index() as u64);
    let mdp = context.model().mdp();
    for i in order {
        if out.len() >= MAX_PATH_POOL {
            break;
        }
        let u = sample_trajectory(mdp, optima.distinct_view(i), start.start, context.length(), &mut rng)?;
        if !out.contains(&u) {
            out.push(u);
        }
    }
    Ok((out, own))
}
