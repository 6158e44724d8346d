//! Running a study: one session per (method, truth, seed), in parallel on a pool of the given
//! size, with rows in a fixed order whatever the threads.

use evoi_domain::Domain;
use evoi_methods::{Method, Settings};
use evoi_session::{Session, SessionSettings, Status};
use rayon::prelude::*;

use crate::{Shard, StudyError};

/// What a study runs.
#[derive(Debug, Clone)]
pub struct SimulateOptions {
    /// Every session's settings but its method and seed: k, the rounds, the method settings
    /// with the operator model (the simulated operators answer by it). A study never stops a
    /// session for a low EVOI.
    pub session: SessionSettings,
    /// The methods compared.
    pub methods: Vec<Method>,
    /// Seeds per (method, true candidate): seed, seed + 1, ...
    pub seeds: usize,
    /// The first seed.
    pub seed: u64,
    /// The true candidates (default: every candidate in turn).
    pub truths: Vec<usize>,
}

/// The methods a study compares unless told otherwise.
pub const DEFAULT_METHODS: [Method; 2] = [Method::Greedy, Method::Random];
/// Seeds per (method, true candidate) unless told otherwise.
pub const DEFAULT_SEEDS: usize = 10;

impl SimulateOptions {
    /// The study every front end runs unless told otherwise, with questions of `k` options on a
    /// model of `candidates` candidates: the [`DEFAULT_METHODS`], every candidate the truth in
    /// turn, [`DEFAULT_SEEDS`] seeds from 0, a session's default rounds, and the method settings
    /// `options`. Simulated operators pick an option unless `options` enables "about equal".
    pub fn defaults(k: usize, options: Settings, candidates: usize) -> Self {
        let base = SessionSettings::with_method(Method::Greedy);
        Self {
            session: SessionSettings { k, options, ..base },
            methods: DEFAULT_METHODS.to_vec(),
            seeds: DEFAULT_SEEDS,
            seed: 0,
            truths: (0..candidates).collect(),
        }
    }

    /// The sessions the study runs: methods x truths x seeds.
    pub fn sessions(&self) -> u128 {
        self.methods.len() as u128 * self.truths.len() as u128 * self.seeds as u128
    }

    /// Checks, before anything is allocated, that the options describe a study of a model of
    /// `n` candidates within the size limits, run on `threads` threads. A method or truth named
    /// twice is refused: its sessions would count twice as independent units.
    pub fn check(&self, n: usize, threads: usize) -> Result<(), StudyError> {
        let mut methods = self.methods.clone();
        methods.sort_by_key(|m| m.name());
        if let Some(w) = methods.windows(2).find(|w| w[0] == w[1]) {
            return Err(StudyError::Options(format!("method {} is named twice", w[0].name())));
        }
        let mut truths = self.truths.clone();
        truths.sort_unstable();
        if let Some(w) = truths.windows(2).find(|w| w[0] == w[1]) {
            return Err(StudyError::Options(format!("candidate {} is named twice as the truth", w[0])));
        }
        if let Some(&t) = self.truths.iter().find(|&&t| t >= n) {
            return Err(StudyError::Options(format!(
                "candidate {t} is the truth, but the domain has {n} candidates (0-based)"
            )));
        }
        if self.methods.is_empty() || self.truths.is_empty() || self.seeds == 0 || self.session.rounds == 0 {
            return Err(StudyError::Options(
                "a study needs at least one method, one truth, one seed and one round".into(),
            ));
        }
        let sessions = self.sessions();
        if sessions > MAX_SESSIONS as u128 || !(1..=MAX_THREADS).contains(&threads) {
            return Err(StudyError::TooLarge(format!(
                "{sessions} sessions on {threads} threads: at most {MAX_SESSIONS} sessions, 1 to {MAX_THREADS} threads"
            )));
        }
        let rows = sessions * (self.session.rounds as u128 + 1);
        if rows > MAX_ROWS as u128 {
            return Err(StudyError::TooLarge(format!(
                "{sessions} sessions of {} rounds make {rows} rows: at most {MAX_ROWS} (fewer seeds, truths, methods or rounds)",
                self.session.rounds
            )));
        }
        Ok(())
    }
}

/// One row of the study's CSV: after `round` answers (0: before any question).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SimulatedRound {
    /// The method.
    pub method: Method,
    /// The true candidate.
    pub truth: usize,
    /// The session's seed.
    pub seed: u64,
    /// Answers given so far.
    pub round: usize,
    /// V*_truth - V_truth of the plan optimal for the belief (9 decimals in the CSV).
    #[serde(serialize_with = "crate::output::nine_decimals")]
    pub regret: f64,
    /// The belief's probability of the true candidate (9 decimals in the CSV).
    #[serde(serialize_with = "crate::output::nine_decimals")]
    pub belief_on_truth: f64,
    /// The EVOI of the question answered in this round, under the operator model the robot
    /// assumes (9 decimals in the CSV; empty at round 0 and in rounds after the session stopped
    /// for a certain belief, which ask nothing).
    #[serde(serialize_with = "crate::output::nine_decimals_or_empty")]
    pub evoi: Option<f64>,
}

/// Most sessions a study runs (methods x truths x seeds).
pub const MAX_SESSIONS: u64 = 1 << 32;
/// Most rows a study writes (sessions x (rounds + 1); about 60 bytes each in memory).
pub const MAX_ROWS: u64 = 10_000_000;
/// Most worker threads.
pub const MAX_THREADS: usize = 1024;

/// Runs the study on `threads` worker threads: one session per (method, truth, seed); rows in
/// that order, then by round, whatever the threads. A session that stops early (a certain
/// belief) keeps its last regret for the rounds left. `progress` is called after each session.
pub fn simulate(
    domain: &Domain,
    options: &SimulateOptions,
    threads: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<SimulatedRound>, StudyError> {
    let rows = run_sessions(domain, options, None, threads, progress)?;
    Ok(rows.into_iter().map(|(_, r)| r).collect())
}

/// [`simulate`] for the sessions of one shard only: their rows, each with its session's index
/// in the whole study's order, the same rows as the whole study has for them.
pub fn simulate_shard(
    domain: &Domain,
    options: &SimulateOptions,
    shard: Shard,
    threads: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<(usize, SimulatedRound)>, StudyError> {
    run_sessions(domain, options, Some(shard), threads, progress)
}

fn run_sessions(
    domain: &Domain,
    options: &SimulateOptions,
    shard: Option<Shard>,
    threads: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<(usize, SimulatedRound)>, StudyError> {
    options.check(domain.model().num_candidates(), threads)?;
    domain.model().candidate_optima().map_err(evoi_session::SessionError::from)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| StudyError::Options(format!("{threads} threads: {e}")))?;
    let jobs: Vec<(usize, (Method, usize, u64))> = sessions_of(options)
        .into_iter()
        .enumerate()
        .filter(|&(j, _)| shard.is_none_or(|s| s.includes(j)))
        .collect();
    pool.install(|| {
        let runs: Vec<Vec<(usize, SimulatedRound)>> = jobs
            .par_iter()
            .map(|&(job, (method, truth, seed))| {
                let rows = one_session(domain, options, method, truth, seed);
                progress();
                rows.map(|rows| rows.into_iter().map(|r| (job, r)).collect())
                    .map_err(|error| StudyError::Session { method, truth, seed, error: Box::new(error) })
            })
            .collect::<Result<_, _>>()?;
        Ok(runs.into_iter().flatten().collect())
    })
}

/// The study's sessions in its fixed order: (method, true candidate, seed) for each method, then
/// each truth, then seeds --seed, --seed + 1, ...
pub(crate) fn sessions_of(options: &SimulateOptions) -> Vec<(Method, usize, u64)> {
    options
        .methods
        .iter()
        .flat_map(|&method| {
            options.truths.iter().flat_map(move |&truth| {
                (0..options.seeds as u64).map(move |s| (method, truth, options.seed.wrapping_add(s)))
            })
        })
        .collect()
}

fn one_session(
    domain: &Domain,
    options: &SimulateOptions,
    method: Method,
    truth: usize,
    seed: u64,
) -> Result<Vec<SimulatedRound>, evoi_session::SessionError> {
    let settings = SessionSettings { method, seed, min_evoi: None, ..options.session.clone() };
    let mut session =
        Session::new(domain, settings, domain.model().prior().clone())?.with_simulated_operator(truth)?;
    let row = |round: usize, belief: &evoi_query::Belief, regret: f64, evoi: Option<f64>| SimulatedRound {
        method,
        truth,
        seed,
        round,
        regret,
        belief_on_truth: belief.probabilities()[truth],
        evoi,
    };
    let initial = session.initial_regret().unwrap_or(0.0);
    let mut rows = vec![row(0, session.belief(), initial, None)];
    for round in 1..=options.session.rounds {
        // The operator's answer depends on (seed, round, truth) only: every method meets the
        // same draws, and `evoi elicit --operator candidate:I --seed S` with the same settings
        // (--about-equal off and --min-evoi -1, which elicit's defaults differ from) answers alike.
        if session.advance()? == Status::Asking {
            session.answer_simulated()?;
            if let Some(last) = session.rounds().last() {
                // A simulated session records the regret after every answer.
                let evoi = last.question.as_ref().map(|q| q.result.evoi);
                rows.push(row(round, &last.after, last.record.regret.unwrap_or(0.0), evoi));
            }
        } else {
            // Certain: the plan no longer changes.
            let last = rows[rows.len() - 1].clone();
            rows.push(SimulatedRound { round, evoi: None, ..last });
        }
    }
    Ok(rows)
}
