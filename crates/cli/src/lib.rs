//! The library behind the `evoi` command: choosing a query for a loaded domain under a belief,
//! rendering it for a person, its JSON form, and the elicitation loop (a sequence of queries,
//! each chosen for the current posterior) with a human or a simulated operator.

mod progress;

use std::io::{BufRead, Write};

use anyhow::{Context as _, bail};
use evoi_domain_file::LoadedDomain;
use evoi_grid::{Cell, render_panels};
use evoi_mdp::{Mdp, Policy, StateId};
use evoi_policy_query::{
    CandidateSet, GreedyOptions, GreedyStep, MAX_OPTIMAL_CANDIDATES, best_known, greedy, optimal, sampling,
};
use evoi_query::{
    Belief, OperatorModel, QuerySize, ResponseModel, RewardUncertainMdp, boltzmann_row, epu, posterior,
    response_probabilities, score_policy_query,
};
use evoi_trajectory::{
    TrajectoryContext, TrajectoryOptions, TrajectoryQuery, belief_change, disagreement, query_projection,
    random_query,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// Query methods offered by the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum MethodName {
    /// Greedy policy query (paper Eq. 6), automatic backend.
    Greedy,
    /// The exact optimal policy query (at most 18 candidates).
    Optimal,
    /// Greedy, then query iteration, with an upper bound on the optimal EPU and the gap.
    BestKnown,
    /// The Sampling baseline with 50 samples.
    Sampling,
    /// Trajectory query by projection of the greedy policy query (Eq. 8).
    QueryProjection,
    /// Trajectory query by Expected Belief Change (Eq. 10).
    BeliefChange,
    /// Trajectory query by Disagreement (Eq. 11).
    Disagreement,
    /// A random trajectory query.
    Random,
}

impl MethodName {
    /// The command-line name.
    pub fn name(self) -> String {
        clap::ValueEnum::to_possible_value(&self).map_or_else(String::new, |v| v.get_name().to_string())
    }

    /// Whether the method asks about trajectories (and needs a grid's distance).
    pub fn is_trajectory(self) -> bool {
        matches!(self, Self::QueryProjection | Self::BeliefChange | Self::Disagreement | Self::Random)
    }
}

/// What is asked.
#[derive(Debug, Clone)]
pub enum Asked {
    /// k policies.
    Policies {
        /// The policies.
        policies: Vec<Policy>,
        /// The candidate subsets they are optimal for.
        subsets: Vec<CandidateSet>,
        /// The greedy steps, for greedy and best-known queries.
        steps: Vec<GreedyStep>,
    },
    /// k trajectories from one start state.
    Trajectories(TrajectoryQuery),
}

/// A chosen query with its response model and scores under the operator model in use.
#[derive(Debug, Clone)]
pub struct Chosen {
    /// The query.
    pub asked: Asked,
    /// P(answer j | candidate r).
    pub responses: ResponseModel,
    /// EUS (policy queries only).
    pub eus: Option<f64>,
    /// EPU.
    pub epu: f64,
    /// EVOI.
    pub evoi: f64,
    /// V*(belief): the value without asking.
    pub prior_value: f64,
    /// Seconds spent choosing.
    pub seconds: f64,
    /// An upper bound on the EPU of every k-option policy query (greedy, best-known, optimal).
    pub epu_upper_bound: Option<f64>,
}

/// Chooses a query of size k for `domain` under `belief`. With `beta`, the operator is modelled
/// as Boltzmann-rational: P(j | r) proportional to exp(beta V_r^j) for policies and to
/// exp(-beta E[d(u_j, u*)]) for trajectories.
pub fn choose(
    domain: &LoadedDomain,
    belief: &Belief,
    k: usize,
    method: MethodName,
    seed: u64,
    beta: Option<f64>,
    greedy_options: &GreedyOptions,
) -> anyhow::Result<Chosen> {
    let label = format!("choosing a {} query over {} candidates", method.name(), belief.len());
    crate::progress::while_running(&label, || {
        choose_now(domain, belief, k, method, seed, beta, greedy_options)
    })
}

fn choose_now(
    domain: &LoadedDomain,
    belief: &Belief,
    k: usize,
    method: MethodName,
    seed: u64,
    beta: Option<f64>,
    greedy_options: &GreedyOptions,
) -> anyhow::Result<Chosen> {
    let model = domain.model.clone().with_prior(belief.clone())?;
    let n = model.num_candidates();
    let size = QuerySize::new(k, n)?;
    let prior_value = model.prior_value()?;
    if method.is_trajectory() {
        let geometry =
            domain.geometry.context("trajectory queries need a grid world (its distance between cells)")?;
        let options =
            TrajectoryOptions { seed, greedy: greedy_options.clone(), ..TrajectoryOptions::default() };
        let r = match method {
            MethodName::QueryProjection => query_projection(&model, &geometry, size, &options)?,
            MethodName::BeliefChange => belief_change(&model, &geometry, size, &options)?,
            MethodName::Disagreement => disagreement(&model, &geometry, size, &options)?,
            _ => random_query(&model, &geometry, size, &options)?,
        };
        let (responses, epu_value) = match beta {
            None => (r.responses, r.epu),
            Some(beta) => {
                let context = TrajectoryContext::new(&model, &geometry, options.length)?;
                let marginals = context.marginals(r.query.start)?;
                let distances = context.expected_distances(&marginals, &r.query.trajectories);
                let responses = boltzmann(
                    &distances.iter().map(|row| row.iter().map(|d| -d).collect()).collect::<Vec<_>>(),
                    beta,
                )?;
                let e = epu(&model, belief, &responses)?;
                (responses, e)
            }
        };
        return Ok(Chosen {
            asked: Asked::Trajectories(r.query),
            responses,
            eus: None,
            epu: epu_value,
            evoi: epu_value - prior_value,
            prior_value,
            seconds: r.seconds,
            epu_upper_bound: None,
        });
    }
    let (q, steps) = match method {
        MethodName::Greedy => {
            let g = greedy(&model, belief, size, greedy_options)?;
            (g.query, g.steps)
        }
        MethodName::BestKnown => {
            let b = best_known(&model, belief, size, greedy_options)?;
            (b.query, b.greedy.steps)
        }
        MethodName::Optimal if n > MAX_OPTIMAL_CANDIDATES => bail!(
            "--method optimal is exact up to {MAX_OPTIMAL_CANDIDATES} candidates and this belief has {n}: \
             use --method best-known (greedy, then query iteration, with an upper bound on the optimum and the gap) \
             or --method greedy"
        ),
        MethodName::Optimal => (optimal(&model, belief, size)?.query, Vec::new()),
        _ => (sampling(&model, belief, size, 50, &mut ChaCha8Rng::seed_from_u64(seed))?, Vec::new()),
    };
    let operator = match beta {
        None => OperatorModel::noiseless(),
        Some(beta) => OperatorModel::boltzmann(beta)?,
    };
    let score = score_policy_query(&model, belief, &q.policies, operator)?;
    Ok(Chosen {
        asked: Asked::Policies { policies: q.policies, subsets: q.subsets, steps },
        responses: score.responses,
        eus: Some(score.eus),
        epu: score.epu,
        evoi: score.evoi,
        prior_value,
        seconds: q.seconds,
        // The bound is on noiseless EPU; a Boltzmann operator's EPU is never above it.
        epu_upper_bound: q.epu_upper_bound,
    })
}

/// Rows of scores into a Boltzmann response model: P(j | r) proportional to exp(beta s_rj).
fn boltzmann(scores: &[Vec<f64>], beta: f64) -> anyhow::Result<ResponseModel> {
    if !(beta.is_finite() && beta >= 0.0) {
        bail!("--beta must be a finite number >= 0, got {beta}");
    }
    let m = scores.first().map_or(0, Vec::len);
    let mut likelihood = vec![0.0; scores.len() * m];
    for (row, out) in scores.iter().zip(likelihood.chunks_mut(m.max(1))) {
        boltzmann_row(row, beta, out);
    }
    Ok(ResponseModel::from_likelihoods(scores.len(), m, likelihood)?)
}

/// The most likely path of a policy from the start: the most probable successor at each step,
/// until a terminal state (or as many steps as there are states).
pub fn likely_path(mdp: &Mdp, policy: &Policy) -> Vec<StateId> {
    let mut s = mdp.start_distribution().max_by(|a, b| a.1.total_cmp(&b.1)).map_or(StateId::new(0), |x| x.0);
    let mut path = vec![s];
    for _ in 0..mdp.num_states() {
        if mdp.is_terminal(s) {
            break;
        }
        let (succ, probs) = mdp.successors(s, policy.action(s));
        let best =
            probs.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1).then(b.0.cmp(&a.0))).map_or(0, |x| x.0);
        s = StateId::new(succ[best]);
        path.push(s);
    }
    path
}

/// The background of a grid drawing: `S` at the start, `+` where some candidate has a positive
/// reward, `-` where all rewards are negative, `.` elsewhere.
fn background(domain: &LoadedDomain, start: Option<StateId>) -> impl Fn(Cell) -> char + '_ {
    let geometry = domain.geometry.expect("only called for grid worlds");
    let model = &domain.model;
    let a = model.mdp().num_actions();
    move |c: Cell| {
        let s = geometry.state(c);
        if Some(s) == start {
            return 'S';
        }
        let values: Vec<f64> =
            (0..model.num_candidates()).map(|r| model.rewards().reward(r).values()[s.index() * a]).collect();
        if values.iter().any(|&v| v > 0.0) {
            '+'
        } else if values.iter().any(|&v| v < 0.0) {
            '-'
        } else {
            '.'
        }
    }
}

fn mark(j: usize) -> char {
    char::from_digit((j + 1) as u32 % 36, 36).unwrap_or('#')
}

/// The query as text for a person.
pub fn render(domain: &LoadedDomain, chosen: &Chosen) -> String {
    let mdp = domain.model.mdp();
    let describe = |states: &[StateId]| -> Vec<Cell> {
        domain.geometry.map(|g| states.iter().map(|&s| g.cell(s)).collect()).unwrap_or_default()
    };
    match &chosen.asked {
        Asked::Policies { policies, .. } => {
            let paths: Vec<Vec<StateId>> = policies.iter().map(|p| likely_path(mdp, p)).collect();
            match domain.geometry {
                Some(g) => {
                    let start = paths.first().and_then(|p| p.first().copied());
                    let panels: Vec<(String, Vec<Cell>, char)> = paths
                        .iter()
                        .enumerate()
                        .map(|(j, p)| (format!("plan {}", j + 1), describe(&p[1..]), mark(j)))
                        .collect();
                    let mut text = render_panels(g, &background(domain, start), &panels);
                    text.push_str("Each plan is drawn along its most likely path; S is the start.\n");
                    text
                }
                None => paths
                    .iter()
                    .enumerate()
                    .map(|(j, p)| {
                        let steps: Vec<String> = p.iter().map(|s| s.index().to_string()).collect();
                        format!("plan {}: states {}\n", j + 1, steps.join(" -> "))
                    })
                    .collect(),
            }
        }
        Asked::Trajectories(q) => {
            let g = domain.geometry.expect("trajectory queries are only chosen on grid worlds");
            let panels: Vec<(String, Vec<Cell>, char)> = q
                .trajectories
                .iter()
                .enumerate()
                .map(|(j, t)| {
                    (format!("option {}", j + 1), describe(&t.states().collect::<Vec<_>>()), mark(j))
                })
                .collect();
            let mut text = render_panels(g, &background(domain, Some(q.start)), &panels);
            let c = g.cell(q.start);
            text.push_str(&format!(
                "Starting at S = ({}, {}), which of these short plans is most like what you would do?\n",
                c.x, c.y
            ));
            for (j, t) in q.trajectories.iter().enumerate() {
                let moves: Vec<&str> =
                    t.steps().iter().map(|(a, _)| domain.moves[a.index()].as_str()).collect();
                text.push_str(&format!("  {}: {}\n", j + 1, moves.join(", ")));
            }
            text
        }
    }
}

/// The JSON form of a chosen query (schema `evoi-query/1`, documented in docs/CLI-JSON.md).
#[derive(Debug, Clone, Serialize)]
pub struct QueryJson {
    /// Always `evoi-query/1`.
    pub schema: &'static str,
    /// The method.
    pub method: MethodName,
    /// `policy` or `trajectory`.
    pub kind: &'static str,
    /// Number of options.
    pub k: usize,
    /// Candidate names.
    pub candidates: Vec<String>,
    /// The belief the query was chosen under.
    pub belief: Vec<f64>,
    /// The start state of a trajectory query.
    pub start: Option<usize>,
    /// The options.
    pub options: Vec<OptionJson>,
    /// P(option j | candidate r), one row per candidate.
    pub responses: Vec<Vec<f64>>,
    /// P(option j) under the belief.
    pub answer_probabilities: Vec<f64>,
    /// EUS (null for trajectory queries).
    pub eus: Option<f64>,
    /// EPU.
    pub epu: f64,
    /// EVOI = EPU - value without asking.
    pub evoi: f64,
    /// The value without asking.
    pub value_without_asking: f64,
    /// Seconds spent choosing.
    pub seconds: f64,
    /// Policy queries of greedy, best-known and optimal: an upper bound on the EPU of every
    /// policy query of at most k options (null otherwise).
    pub epu_upper_bound: Option<f64>,
    /// (epu_upper_bound - epu) / |epu_upper_bound|: 0 when the query is certified optimal.
    pub relative_gap: Option<f64>,
    /// Greedy and best-known: the greedy steps after the first, with their bounds.
    pub steps: Option<Vec<StepJson>>,
}

/// One greedy step after the first.
#[derive(Debug, Clone, Serialize)]
pub struct StepJson {
    /// The gain sum_r psi_r max(V_r - b_r, 0) of the added policy.
    pub gain: f64,
    /// The tightest upper bound on the best gain of the step.
    pub upper_bound: Option<f64>,
    /// sum_r psi_r max(0, V*_r - b_r).
    pub cheap_bound: Option<f64>,
    /// The LP relaxation of the step's MILP (not computed for exact enumeration steps).
    pub lp_bound: Option<f64>,
    /// The bound HiGHS proved, when the MILP ran.
    pub milp_bound: Option<f64>,
    /// (upper_bound - gain) / upper_bound.
    pub relative_gap: Option<f64>,
    /// The MILP's status, when it ran (`Optimal`, `TimeLimit`, ...).
    pub milp_status: Option<String>,
}

/// One option of a query.
#[derive(Debug, Clone, Serialize)]
pub struct OptionJson {
    /// 1-based number shown to the operator.
    pub number: usize,
    /// Policies: the candidates whose mean reward it is optimal for.
    pub subset: Option<Vec<usize>>,
    /// The states of the most likely path (policies) or of the trajectory (after the start).
    pub states: Vec<usize>,
    /// Grid worlds: the cells `[x, y]` of `states`.
    pub cells: Option<Vec<[usize; 2]>>,
    /// Trajectories: the move names.
    pub moves: Option<Vec<String>>,
}

/// The JSON form of a chosen query.
pub fn to_json(
    domain: &LoadedDomain,
    belief: &Belief,
    method: MethodName,
    chosen: &Chosen,
) -> anyhow::Result<QueryJson> {
    let mdp = domain.model.mdp();
    let cells = |states: &[usize]| {
        domain
            .geometry
            .map(|g| states.iter().map(|&s| g.cell(StateId::new(s as u32))).map(|c| [c.x, c.y]).collect())
    };
    let (kind, start, options): (&str, Option<usize>, Vec<OptionJson>) = match &chosen.asked {
        Asked::Policies { policies, subsets, .. } => (
            "policy",
            None,
            policies
                .iter()
                .zip(subsets)
                .enumerate()
                .map(|(j, (p, z))| {
                    let states: Vec<usize> = likely_path(mdp, p).iter().map(|s| s.index()).collect();
                    OptionJson {
                        number: j + 1,
                        subset: Some(z.to_vec()),
                        cells: cells(&states),
                        states,
                        moves: None,
                    }
                })
                .collect(),
        ),
        Asked::Trajectories(q) => (
            "trajectory",
            Some(q.start.index()),
            q.trajectories
                .iter()
                .enumerate()
                .map(|(j, t)| {
                    let states: Vec<usize> = t.states().map(|s| s.index()).collect();
                    OptionJson {
                        number: j + 1,
                        subset: None,
                        cells: cells(&states),
                        states,
                        moves: Some(t.steps().iter().map(|(a, _)| domain.moves[a.index()].clone()).collect()),
                    }
                })
                .collect(),
        ),
    };
    let steps = match &chosen.asked {
        Asked::Policies { steps, .. } if !steps.is_empty() => Some(
            steps
                .iter()
                .skip(1)
                .map(|st| StepJson {
                    gain: st.gain,
                    upper_bound: st.bounds.map(|b| b.best()),
                    cheap_bound: st.bounds.map(|b| b.cheap),
                    lp_bound: st.bounds.and_then(|b| b.lp),
                    milp_bound: st.bounds.and_then(|b| b.milp),
                    relative_gap: st.relative_gap(),
                    milp_status: st.status.as_ref().map(|s| format!("{s:?}")),
                })
                .collect(),
        ),
        _ => None,
    };
    let r = &chosen.responses;
    Ok(QueryJson {
        schema: "evoi-query/1",
        method,
        kind,
        k: r.num_responses(),
        candidates: domain.candidate_names.clone(),
        belief: belief.probabilities().to_vec(),
        start,
        options,
        responses: (0..r.num_candidates()).map(|c| r.row(c).to_vec()).collect(),
        answer_probabilities: response_probabilities(belief, r)?,
        eus: chosen.eus,
        epu: chosen.epu,
        evoi: chosen.evoi,
        value_without_asking: chosen.prior_value,
        seconds: chosen.seconds,
        epu_upper_bound: chosen.epu_upper_bound,
        relative_gap: chosen.epu_upper_bound.map(|b| evoi_policy_query::relative_gap(b, chosen.epu)),
        steps,
    })
}

/// Who answers the questions.
#[derive(Debug)]
pub enum Operator<R, W> {
    /// A person at a terminal: answers are read from `input`, prompts written to `output`.
    Human {
        /// Where answers come from.
        input: R,
        /// Where prompts go.
        output: W,
    },
    /// A simulated operator holding candidate `candidate`'s reward: noiseless, or
    /// Boltzmann-rational with the query's response model when `beta` is given.
    Simulated {
        /// The true candidate.
        candidate: usize,
        /// Seeded draws of Boltzmann answers.
        rng: Box<ChaCha8Rng>,
    },
}

impl<R: BufRead, W: Write> Operator<R, W> {
    /// The operator's answer (0-based), or `None` to stop (end of input or `q`).
    pub fn answer(&mut self, chosen: &Chosen) -> anyhow::Result<Option<usize>> {
        let m = chosen.responses.num_responses();
        match self {
            Operator::Human { input, output } => loop {
                write!(output, "Your answer (1-{m}, or q to stop): ")?;
                output.flush()?;
                let mut line = String::new();
                if input.read_line(&mut line)? == 0 {
                    writeln!(output)?;
                    return Ok(None);
                }
                let line = line.trim();
                if line.eq_ignore_ascii_case("q") {
                    return Ok(None);
                }
                match line.parse::<usize>() {
                    Ok(j) if (1..=m).contains(&j) => return Ok(Some(j - 1)),
                    _ => writeln!(output, "Please answer with a number from 1 to {m} (got {line:?}).")?,
                }
            },
            Operator::Simulated { candidate, rng } => {
                let row = chosen.responses.row(*candidate);
                let mut u = rng.random::<f64>();
                for (j, &p) in row.iter().enumerate() {
                    if u < p {
                        return Ok(Some(j));
                    }
                    u -= p;
                }
                Ok(row.iter().rposition(|&p| p > 0.0))
            }
        }
    }
}

/// Settings of the elicitation loop.
#[derive(Debug, Clone)]
pub struct ElicitOptions {
    /// Options per query.
    pub k: usize,
    /// How each query is chosen.
    pub method: MethodName,
    /// At most this many rounds.
    pub rounds: usize,
    /// Stop when the next query's EVOI is below this.
    pub min_evoi: f64,
    /// Seed of the methods' draws (round r uses seed + r).
    pub seed: u64,
    /// Boltzmann rationality of the operator model (none: noiseless).
    pub beta: Option<f64>,
    /// Options of greedy (and of what builds on it).
    pub greedy: GreedyOptions,
}

/// One round of elicitation.
#[derive(Debug, Clone, Serialize)]
pub struct RoundRecord {
    /// 1-based round.
    pub round: usize,
    /// The query asked.
    pub query: QueryJson,
    /// The answer (1-based).
    pub answer: usize,
    /// The belief after the answer.
    pub posterior: Vec<f64>,
    /// For a simulated operator: regret of the policy the robot would now follow, under the
    /// true reward.
    pub regret: Option<f64>,
}

/// The whole elicitation.
#[derive(Debug, Clone, Serialize)]
pub struct Transcript {
    /// Rounds asked.
    pub rounds: Vec<RoundRecord>,
    /// Regret before any question (simulated operators).
    pub initial_regret: Option<f64>,
    /// The final belief.
    pub final_belief: Vec<f64>,
    /// Why the loop stopped.
    pub stopped: String,
}

/// Regret of the policy optimal for `belief` under candidate `truth`: V*_truth - V_truth^pi.
pub fn regret(model: &RewardUncertainMdp, belief: &Belief, truth: usize) -> anyhow::Result<f64> {
    let policy = model.optimal_for(belief)?.policy;
    let values = model.values(&policy)?;
    let best = evoi_mdp::solve(model.mdp(), &model.rewards().reward(truth))?.start_value(model.mdp());
    Ok(best - values[truth])
}

/// Runs the elicitation loop, writing what a person sees to `out`.
pub fn elicit<R: BufRead, W: Write>(
    domain: &LoadedDomain,
    options: &ElicitOptions,
    operator: &mut Operator<R, W>,
    out: &mut dyn Write,
) -> anyhow::Result<Transcript> {
    let truth = match operator {
        Operator::Simulated { candidate, .. } => Some(*candidate),
        Operator::Human { .. } => None,
    };
    if let Some(t) = truth
        && t >= domain.model.num_candidates()
    {
        bail!(
            "--operator candidate:{t}: the domain has {} candidates (0-based)",
            domain.model.num_candidates()
        );
    }
    let mut belief = domain.model.prior().clone();
    let initial_regret = truth.map(|t| regret(&domain.model, &belief, t)).transpose()?;
    let mut rounds = Vec::new();
    let mut stopped = format!("asked all {} rounds", options.rounds);
    for round in 1..=options.rounds {
        let support = belief.support().count();
        if support < 2 {
            stopped = "the belief is certain".into();
            break;
        }
        let k = options.k.min(support.max(1)).min(domain.model.num_candidates());
        let chosen = choose(
            domain,
            &belief,
            k,
            options.method,
            options.seed.wrapping_add(round as u64),
            options.beta,
            &options.greedy,
        )?;
        if chosen.evoi < options.min_evoi {
            stopped = format!("the next query's EVOI {:.6} is below {}", chosen.evoi, options.min_evoi);
            break;
        }
        writeln!(
            out,
            "\n== Round {round}: EVOI {:.4} (EPU {:.4}, value without asking {:.4})",
            chosen.evoi, chosen.epu, chosen.prior_value
        )?;
        write!(out, "{}", render(domain, &chosen))?;
        let Some(answer) = operator.answer(&chosen)? else {
            stopped = "the operator stopped".into();
            break;
        };
        let query = to_json(domain, &belief, options.method, &chosen)?;
        match posterior(&belief, &chosen.responses, answer)? {
            Some(post) => belief = post,
            None => writeln!(out, "No candidate would give answer {}; the belief is unchanged.", answer + 1)?,
        }
        let regret = truth.map(|t| regret(&domain.model, &belief, t)).transpose()?;
        writeln!(out, "Answer {}. Belief: {}", answer + 1, format_belief(domain, &belief))?;
        if let Some(r) = regret {
            writeln!(out, "Regret of the plan under the true reward: {r:.6}")?;
        }
        rounds.push(RoundRecord {
            round,
            query,
            answer: answer + 1,
            posterior: belief.probabilities().to_vec(),
            regret,
        });
    }
    writeln!(out, "\nStopped: {stopped}.\nFinal belief: {}", format_belief(domain, &belief))?;
    let plan = domain.model.optimal_for(&belief)?.policy;
    let values = domain.model.values(&plan)?;
    writeln!(out, "The plan the robot now follows is worth, under each candidate:")?;
    for (name, v) in domain.candidate_names.iter().zip(&values) {
        writeln!(out, "  {name}: {v:.4}")?;
    }
    if let Some(g) = domain.geometry {
        let path: Vec<Cell> =
            likely_path(domain.model.mdp(), &plan).iter().skip(1).map(|&s| g.cell(s)).collect();
        let start = domain.model.mdp().start_distribution().next().map(|x| x.0);
        write!(out, "{}", render_panels(g, &background(domain, start), &[("final plan".into(), path, '*')]))?;
    }
    Ok(Transcript { rounds, initial_regret, final_belief: belief.probabilities().to_vec(), stopped })
}

/// `name: p` for every candidate with positive probability.
pub fn format_belief(domain: &LoadedDomain, belief: &Belief) -> String {
    domain
        .candidate_names
        .iter()
        .zip(belief.probabilities())
        .filter(|(_, p)| **p > 0.0)
        .map(|(n, p)| format!("{n} {p:.3}"))
        .collect::<Vec<_>>()
        .join(", ")
}
