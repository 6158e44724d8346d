//! The elicitation loop: a sequence of queries, each chosen for the current posterior, answered
//! by a person at a terminal or by a simulated operator.

use std::io::{BufRead, Write};
use std::path::PathBuf;

use anyhow::bail;
use evoi_domain_file::LoadedDomain;
use evoi_grid::{Cell, render_panels};
use evoi_methods::{Method, MethodOptions};
use evoi_query::{Belief, RewardUncertainMdp, posterior, weighted_index};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::render::background;
use crate::transcript::TranscriptFile;
use crate::{Chosen, QueryJson, choose, format_belief, likely_path, render, runner, to_json};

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
    /// A simulated operator holding candidate `candidate`'s reward, who answers by the query's
    /// response model: noiseless, or Boltzmann-rational when the methods' operator model is.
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
        let m = chosen.result.responses.num_responses();
        match self {
            Operator::Human { input, output } => loop {
                write!(output, "Your answer (1-{m}, or q to stop): ")?;
                output.flush()?;
                let Some(line) = read_answer(input)? else {
                    writeln!(output)?;
                    return Ok(None);
                };
                match parse_answer(&line, m) {
                    Answer::Stop => return Ok(None),
                    Answer::Option(j) => return Ok(Some(j)),
                    Answer::Invalid(echoed) => {
                        writeln!(output, "Please answer with a number from 1 to {m} (got {echoed}).")?
                    }
                }
            },
            Operator::Simulated { candidate, rng } => {
                Ok(weighted_index(chosen.result.responses.row(*candidate), rng.as_mut()))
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
    pub method: Method,
    /// At most this many rounds.
    pub rounds: usize,
    /// Stop when the next query's EVOI is below this.
    pub min_evoi: f64,
    /// Seed of the methods' draws (round r uses seed + r).
    pub seed: u64,
    /// The methods' options, with the operator model the robot assumes.
    pub methods: MethodOptions,
    /// Where to save the transcript, rewritten after every round (checked before the first
    /// question).
    pub transcript: Option<PathBuf>,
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
    Ok(model.candidate_optima()?.max_values()[truth] - values[truth])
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
    if !(options.min_evoi.is_finite()) {
        bail!("--min-evoi {}: expected a finite number", options.min_evoi);
    }
    let file = options.transcript.as_deref().map(TranscriptFile::new).transpose()?;
    let runner = runner(domain, options.methods.clone());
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
        let chosen = choose(&runner, &belief, k, options.method, options.seed.wrapping_add(round as u64))?;
        let r = &chosen.result;
        if r.evoi < options.min_evoi {
            stopped = format!("the next query's EVOI {:.6} is below {}", r.evoi, options.min_evoi);
            break;
        }
        writeln!(
            out,
            "\n== Round {round}: EVOI {:.4} (EPU {:.4}, value without asking {:.4})",
            r.evoi, r.epu, r.value_without_asking
        )?;
        write!(out, "{}", render(domain, &chosen))?;
        let Some(answer) = operator.answer(&chosen)? else {
            stopped = "the operator stopped".into();
            break;
        };
        let query = to_json(domain, &belief, &chosen)?;
        match posterior(&belief, &chosen.result.responses, answer)? {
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
        if let Some(file) = &file {
            let so_far = Transcript {
                rounds: rounds.clone(),
                initial_regret,
                final_belief: belief.probabilities().to_vec(),
                stopped: format!("in progress: {round} of at most {} rounds answered", options.rounds),
            };
            file.write(&so_far)?;
        }
    }
    let transcript =
        Transcript { rounds, initial_regret, final_belief: belief.probabilities().to_vec(), stopped };
    if let Some(file) = &file {
        file.write(&transcript)?;
    }
    let stopped = &transcript.stopped;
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
        write!(
            out,
            "{}",
            render_panels(g, &background(domain, g, start), &[("final plan".into(), path, '*')])
        )?;
    }
    Ok(transcript)
}

/// Longest answer line kept; the rest of a longer line is read and dropped.
pub const MAX_ANSWER_BYTES: usize = 256;

/// What a typed answer line says.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Answer {
    /// `q` (any case): stop asking.
    Stop,
    /// Option j (0-based) of the query.
    Option(usize),
    /// Anything else, as echoed back to the person (quoted, escaped, cut at 40 characters).
    Invalid(String),
}

/// Reads one answer line of a query with `m` options: a number from 1 to m, or `q`.
pub fn parse_answer(line: &str, m: usize) -> Answer {
    let line = line.trim();
    if line.eq_ignore_ascii_case("q") {
        return Answer::Stop;
    }
    match line.parse::<usize>() {
        Ok(j) if (1..=m).contains(&j) => Answer::Option(j - 1),
        _ => Answer::Invalid(echo(line)),
    }
}

/// One answer line, at most [`MAX_ANSWER_BYTES`] of it kept, invalid UTF-8 replaced (so that
/// it re-prompts like any bad answer); `None` at the end of input.
pub fn read_answer(input: &mut impl BufRead) -> std::io::Result<Option<String>> {
    let mut kept = Vec::new();
    let mut any = false;
    loop {
        let chunk = input.fill_buf()?;
        if chunk.is_empty() {
            break;
        }
        any = true;
        let (used, done) = match chunk.iter().position(|&b| b == b'\n') {
            Some(i) => (i + 1, true),
            None => (chunk.len(), false),
        };
        let room = MAX_ANSWER_BYTES.saturating_sub(kept.len());
        kept.extend_from_slice(&chunk[..used.min(room)]);
        input.consume(used);
        if done {
            break;
        }
    }
    Ok(any.then(|| String::from_utf8_lossy(&kept).into_owned()))
}

/// A bad answer as echoed back: quoted, escaped, and cut at 40 characters.
fn echo(line: &str) -> String {
    let cut: String = line.chars().take(40).collect();
    if cut.len() < line.len() { format!("{cut:?}...") } else { format!("{cut:?}") }
}
