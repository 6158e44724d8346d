//! Policy queries built for the operator who answers them: a noiseless construction's query
//! (greedy, best-known, optimal) improved by local search on its EPU under the operator's model.
//!
//! **The pool** is the criteria's (`criteria::pool_from`): the construction's own policies (each
//! optimal for the mean reward of a subset of candidates), then the candidates' distinct optima,
//! the [`MAX_CRITERION_POOL`](crate::MAX_CRITERION_POOL) of most belief mass, each value vector once.
//!
//! **The search** ([`ascend_options`], which trajectory queries share). From the
//! construction's query, each pass scores every move by its exact EPU under the operator (one
//! exact solve per answer): replace one option by a pool policy not asked, drop one option
//! (while two or more remain), add one (while fewer than k are asked). It makes the best move
//! (ties to the first, in that order: by option, then by pool position) if that raises the EPU
//! by more than 1e-12 of the value scale, and stops when none does, or after
//! [`MAX_NOISY_PASSES`] moves. The EPU never falls, so the result is never worse under the
//! operator than the query it started from. A pass scores about k x (pool size) moves of up to
//! k + 1 exact solves each, in parallel; on the 5 x 30 grid at n = 100, k = 4 the whole search
//! takes about twice the construction's time (`cargo bench -p evoi-methods --bench noisy`).

use evoi_query::{
    Belief, OperatorModel, Planner, QuerySize, RewardUncertainMdp, ValueMatrix, epu_with, score_policy_query,
};

use rayon::prelude::*;

use crate::criteria::{Entry, pool_from};
use crate::{PolicyQuery, PolicyQueryError};

/// The most moves one local search makes (each raises the EPU; on the paper's domains a search
/// stops after a few).
pub const MAX_NOISY_PASSES: usize = 64;

/// A query improved for a noisy operator, with the EPU of both it and the query it started from.
#[derive(Debug, Clone)]
pub struct NoisyQuery {
    /// The query: kept options in their places, a replacement in the place of the option it
    /// replaced, an added one last. Its scores are, as every [`PolicyQuery`]'s, under the
    /// noiseless operator; its EPU bound is the construction's (it bounds every query of at
    /// most k options), and the greedy EUS guarantee is dropped when the query changed.
    pub query: PolicyQuery,
    /// Its EPU under the operator.
    pub epu: f64,
    /// The EPU under the operator of the query the search started from, as
    /// [`score_policy_query`] reports it.
    pub start_epu: f64,
    /// Moves made.
    pub moves: usize,
}

/// `start` (a query of at most `k` options for `belief`) improved by the local search for
/// `operator`.
pub fn built_for_operator(
    model: &RewardUncertainMdp,
    belief: &Belief,
    k: QuerySize,
    start: PolicyQuery,
    operator: OperatorModel,
) -> Result<NoisyQuery, PolicyQueryError> {
    model.check_query(belief, k)?;
    let n = belief.len();
    let score = |planner: &mut Planner<'_>, columns: &[&[f64]]| -> Result<f64, PolicyQueryError> {
        let responses = operator.responses(&ValueMatrix::from_columns(n, columns)?);
        Ok(epu_with(planner, belief, &responses)?)
    };
    let start_columns = start.policies.iter().map(|p| model.values(p)).collect::<Result<Vec<_>, _>>()?;
    // Scored as the asked query is (`score_policy_query`), so that an unmoved search reports
    // the construction's EPU bit for bit.
    let start_epu = score_policy_query(model, belief, &start.policies, operator)?.epu;
    let pool = pool_from(model, belief, start.policies.clone(), start.subsets.clone())?;
    // The start's options as pool positions (a policy whose values an earlier one has is one
    // option to the pool).
    let mut current: Vec<usize> = Vec::new();
    for column in &start_columns {
        if let Some(i) = pool.iter().position(|e| e.values == *column)
            && !current.contains(&i)
        {
            current.push(i);
        }
    }
    let tolerance = 1e-12 * model.candidate_optima()?.value_scale().max(start_epu.abs());
    let score_move = |planner: &mut Planner<'_>, candidate: &[usize]| {
        let columns: Vec<&[f64]> = candidate.iter().map(|&i| pool[i].values.as_slice()).collect();
        score(planner, &columns)
    };
    // Two start policies of equal values (they differ where no plan goes) are one pool option.
    let start_at = Start { options: current, asked: start.policies.len(), epu: start_epu };
    let searched =
        ascend_options(start_at, pool.len(), k.get(), tolerance, || Planner::new(model), score_move)?;
    let (best_epu, moves) = (searched.epu, searched.moves);
    if moves == 0 {
        return Ok(NoisyQuery { query: start, epu: start_epu, start_epu, moves: 0 });
    }
    let chosen = searched.options;
    let mut pool: Vec<Option<Entry>> = pool.into_iter().map(Some).collect();
    let (policies, subsets) =
        chosen.iter().filter_map(|&i| pool[i].take()).map(|e| (e.policy, e.subset)).unzip();
    let scored = PolicyQuery::score(model, belief, policies, subsets)?;
    let query = PolicyQuery {
        statuses: start.statuses,
        epu_upper_bound: start.epu_upper_bound,
        bound: None,
        ..scored
    };
    Ok(NoisyQuery { query, epu: best_epu, start_epu, moves })
}

/// Where [`ascend_options`] starts: a query's options as pool positions (each once), how many
/// options the query asked (more when it repeated one: its repeats are one pool option), and
/// its score as asked.
#[derive(Debug, Clone, PartialEq)]
pub struct Start {
    /// The options, each once.
    pub options: Vec<usize>,
    /// Options the query asked.
    pub asked: usize,
    /// Its score, as asked.
    pub epu: f64,
}

/// Where [`ascend_options`] ended: the options (pool positions), their score, the moves made.
#[derive(Debug, Clone, PartialEq)]
pub struct Ascended {
    /// The options, kept ones in their places, a replacement in the place of the option it
    /// replaced, an added one last (the start when no move was made).
    pub options: Vec<usize>,
    /// Their score (the start's when no move was made).
    pub epu: f64,
    /// Moves made, at most [`MAX_NOISY_PASSES`].
    pub moves: usize,
}

/// The local search of every query built for a noisy operator (policy and trajectory queries
/// alike), over options that are positions in a pool of `pool` entries. From `start`: when
/// the query repeated an option (a noisy operator splits her answers between the repeats), the
/// query with each option once is the first move, made if it scores higher. Then each pass
/// scores every move (replace, drop while two or more remain, add while fewer than `k` are
/// asked) with `score`, in parallel (`init` makes each thread's state), makes the best (ties
/// to the first in the moves' order, so the same result at any thread count) if it raises the
/// score by more than `tolerance`, and stops when none does or after [`MAX_NOISY_PASSES`]
/// moves in all.
pub fn ascend_options<S, E: Send>(
    start: Start,
    pool: usize,
    k: usize,
    tolerance: f64,
    init: impl Fn() -> S + Sync + Send,
    score: impl Fn(&mut S, &[usize]) -> Result<f64, E> + Sync + Send,
) -> Result<Ascended, E> {
    let mut at = Ascended { options: start.options, epu: start.epu, moves: 0 };
    if at.options.len() < start.asked {
        let v = score(&mut init(), &at.options)?;
        if v > at.epu + tolerance {
            (at.epu, at.moves) = (v, 1);
        }
    }
    while at.moves < MAX_NOISY_PASSES {
        let moves_here = neighbours(&at.options, pool, k);
        let scores: Vec<f64> = moves_here
            .par_iter()
            .map_init(&init, |state, candidate| score(state, candidate))
            .collect::<Result<_, _>>()?;
        let mut best: Option<(Vec<usize>, f64)> = None;
        for (candidate, v) in moves_here.into_iter().zip(scores) {
            if best.as_ref().is_none_or(|(_, b)| v > *b) {
                best = Some((candidate, v));
            }
        }
        match best {
            Some((candidate, v)) if v > at.epu + tolerance => {
                at = Ascended { options: candidate, epu: v, moves: at.moves + 1 };
            }
            _ => break,
        }
    }
    Ok(at)
}

/// Every move from `current` (pool positions) in the search's order: each option replaced by
/// each pool policy not asked, each option dropped (two or more asked), each pool policy added
/// (fewer than `k` asked).
fn neighbours(current: &[usize], pool: usize, k: usize) -> Vec<Vec<usize>> {
    let free: Vec<usize> = (0..pool).filter(|i| !current.contains(i)).collect();
    let mut out = Vec::new();
    for a in 0..current.len() {
        for &i in &free {
            let mut c = current.to_vec();
            c[a] = i;
            out.push(c);
        }
    }
    if current.len() > 1 {
        for a in 0..current.len() {
            let mut c = current.to_vec();
            c.remove(a);
            out.push(c);
        }
    }
    if current.len() < k {
        for &i in &free {
            let mut c = current.to_vec();
            c.push(i);
            out.push(c);
        }
    }
    out
}
