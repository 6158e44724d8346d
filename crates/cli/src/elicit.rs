//! The elicitation loop at a terminal: an [`evoi_session::Session`] whose questions are drawn
//! for a person (or answered by a simulated operator), with "about equal", undo and each
//! option's values as answers, a transcript rewritten after every round, and resuming from one.

use std::io::{BufRead, Write};
use std::path::PathBuf;

use anyhow::{Context as _, bail};
use evoi_domain_file::LoadedDomain;
use evoi_methods::{Method, MethodOptions, QueryKind};
use evoi_query::{Belief, RewardUncertainMdp};
use evoi_session::{Question, Reply, Session, SessionOptions, Status};

use crate::render::{Style, draw_plan, reward_panels};
use crate::transcript::{
    ResumeCheck, RoundRecord, SavedTranscript, Transcript, TranscriptFile, TranscriptHead, settings_text,
};
use crate::{Chosen, format_belief, progress, render};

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
    /// Round r's answer is drawn with the round's own seed from `seed` (the session's seed), so
    /// a resumed session answers as an uninterrupted one.
    Simulated {
        /// The true candidate.
        candidate: usize,
        /// The seed of the draws.
        seed: u64,
    },
}

/// What the operator does with a question.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// Answers it.
    Reply(Reply),
    /// Takes back the last answer.
    Undo,
    /// Stops (`q` or the end of input).
    Stop,
}

impl<R: BufRead, W: Write> Operator<R, W> {
    /// The operator's action on `question`.
    pub fn act(
        &mut self,
        domain: &LoadedDomain,
        question: &Question,
        can_undo: bool,
    ) -> anyhow::Result<Action> {
        let m = question.options();
        match self {
            Operator::Human { input, output } => loop {
                let equal = if question.allows_no_preference() { ", = about equal" } else { "" };
                let undo = if can_undo { ", u undo" } else { "" };
                write!(output, "Your answer (1-{m}{equal}{undo}, ? values, or q to stop): ")?;
                output.flush()?;
                let Some(line) = read_answer(input)? else {
                    writeln!(output)?;
                    return Ok(Action::Stop);
                };
                match parse_answer(&line, m) {
                    Answer::Stop => return Ok(Action::Stop),
                    Answer::Option(j) => return Ok(Action::Reply(Reply::Option(j))),
                    Answer::AboutEqual if question.allows_no_preference() => {
                        return Ok(Action::Reply(Reply::NoPreference));
                    }
                    Answer::AboutEqual => writeln!(
                        output,
                        "\"About equal\" is off for this session (see --about-equal); please pick an option."
                    )?,
                    Answer::Undo if can_undo => return Ok(Action::Undo),
                    Answer::Undo => writeln!(output, "There is no answer to take back yet.")?,
                    Answer::Values => write!(output, "{}", values_table(domain, question))?,
                    Answer::Invalid(echoed) => writeln!(
                        output,
                        "Please answer with a number from 1 to {m}, or one of = u ? q (got {echoed})."
                    )?,
                }
            },
            Operator::Simulated { candidate, seed } => {
                Ok(question.simulated_reply(*candidate, *seed).map_or(Action::Stop, Action::Reply))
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
    /// At most this many rounds in all (resumed rounds included).
    pub rounds: usize,
    /// Stop when the next query's EVOI is below this.
    pub min_evoi: f64,
    /// Seed of the methods' draws (round r uses seed + r).
    pub seed: u64,
    /// The methods' options, with the operator model the robot assumes.
    pub methods: MethodOptions,
    /// Where to save the transcript, rewritten after every round (checked before the first
    /// question); with `resume` and no path of its own, the resumed file.
    pub transcript: Option<PathBuf>,
    /// The belief to start from (default: the file's prior).
    pub belief: Option<Belief>,
    /// A transcript to continue: its rounds are kept and the session goes on from its last
    /// belief.
    pub resume: Option<PathBuf>,
    /// How drawings are laid out (width, colour).
    pub style: Style,
    /// Draw what the rewards mark before the first question.
    pub show_rewards: bool,
}

/// Regret of the policy optimal for `belief` under candidate `truth`: V*_truth - V_truth^pi.
pub fn regret(model: &RewardUncertainMdp, belief: &Belief, truth: usize) -> anyhow::Result<f64> {
    let policy = model.optimal_for(belief)?.policy;
    let values = model.values(&policy)?;
    Ok(model.candidate_optima()?.max_values()[truth] - values[truth])
}

const NUMBERS: &str = "(EVOI: how much the robot expects its plan to gain from your answer.\n \
     EPU: what it expects its plan to be worth after the answer.\n \
     Value without asking: what its plan is worth now. All are expected under its belief.)";

/// Runs the elicitation loop, writing what a person sees to `out`.
pub fn elicit<R: BufRead, W: Write>(
    domain: &LoadedDomain,
    options: &ElicitOptions,
    operator: &mut Operator<R, W>,
    out: &mut dyn Write,
) -> anyhow::Result<Transcript> {
    let n = domain.model.num_candidates();
    let truth = match operator {
        Operator::Simulated { candidate, .. } => Some(*candidate),
        Operator::Human { .. } => None,
    };
    if let Some(t) = truth
        && t >= n
    {
        bail!("--operator candidate:{t}: the domain has {n} candidates (0-based)");
    }
    if !(options.min_evoi.is_finite()) {
        bail!("--min-evoi {}: expected a finite number", options.min_evoi);
    }
    if options.resume.is_some() && options.belief.is_some() {
        bail!(
            "--belief and --resume: a resumed session starts from its transcript's belief; give one of them"
        );
    }
    let settings = settings_text(&options.methods);
    let saved = options.resume.as_deref().map(SavedTranscript::read).transpose()?;
    let start = match (&saved, &options.belief) {
        (Some(s), _) => Belief::new(s.start_belief.clone()).context("--resume: the starting belief")?,
        (None, Some(b)) => b.clone(),
        (None, None) => domain.model.prior().clone(),
    };
    let path = options.transcript.clone().or_else(|| options.resume.clone());
    let file = path.as_deref().map(TranscriptFile::new).transpose()?;
    let session_options = SessionOptions {
        k: options.k,
        method: options.method,
        seed: options.seed,
        methods: options.methods.clone(),
    };
    let mut session = Session::new(&domain.model, Some(domain.distance()), session_options, start.clone())?;
    let mut records: Vec<RoundRecord> = Vec::new();
    if let Some(s) = saved {
        let restored = s.checked_rounds(&ResumeCheck {
            method: options.method.name(),
            k: options.k,
            seed: options.seed,
            settings: &settings,
            candidates: &domain.candidate_names,
            rounds: options.rounds,
        })?;
        for (i, r) in s.rounds.into_iter().enumerate() {
            records.push(RoundRecord {
                round: i + 1,
                query: r.query,
                answer: r.answer,
                before: r.before,
                posterior: r.posterior,
                regret: r.regret,
            });
        }
        session.restore(restored)?;
        let rounds = if records.len() == 1 { "round" } else { "rounds" };
        writeln!(
            out,
            "Resumed after {} answered {rounds}. Belief: {}",
            records.len(),
            format_belief(domain, session.belief())
        )?;
    }
    let initial_regret = truth.map(|t| regret(&domain.model, &start, t)).transpose()?;
    let head = TranscriptHead::new(domain, session.options(), &start, initial_regret);
    let transcript = |records: &[RoundRecord], belief: &Belief, stopped: String| -> Transcript {
        head.transcript(records, belief, stopped)
    };
    if options.show_rewards {
        writeln!(out, "What the rewards mark:")?;
        write!(out, "{}", reward_panels(domain, &options.style))?;
    }
    let stopped;
    let mut explained = false;
    loop {
        let label = format!("choosing a {} query over {n} candidates", options.method);
        let prepare = |s: &mut Session<'_>| progress::while_running(&label, || s.prepare());
        if let Some(reason) = stop_reason(&mut session, options.rounds, options.min_evoi, prepare)? {
            stopped = reason;
            break;
        }
        let question = session.question().context("a prepared question")?.clone();
        let r = &question.result;
        writeln!(
            out,
            "\n== Round {}: EVOI {:.4} (EPU {:.4}, value without asking {:.4})",
            question.round, r.evoi, r.epu, r.value_without_asking
        )?;
        if !explained {
            writeln!(out, "{NUMBERS}")?;
            explained = true;
        }
        let chosen = Chosen { result: question.result.clone(), seconds: question.seconds };
        write!(out, "{}", render(domain, &chosen, &options.style))?;
        if let Some(note) = question.fewer_note() {
            writeln!(out, "{note}")?;
        }
        writeln!(out, "{}\n{}", question.text(), question.effect())?;
        let reply = match operator.act(domain, &question, !session.rounds().is_empty())? {
            Action::Stop => {
                stopped = FINISHED.into();
                break;
            }
            Action::Undo => {
                if let Some(undone) = session.undo() {
                    records.pop();
                    writeln!(out, "Took back the answer of round {}; its question again:", undone.round)?;
                    if let Some(file) = &file {
                        let progress =
                            format!("in progress: {} rounds answered after an undo", records.len());
                        file.write(&transcript(&records, session.belief(), progress))?;
                    }
                }
                continue;
            }
            Action::Reply(reply) => reply,
        };
        let round = session.answer(reply)?.clone();
        if !round.informative {
            if truth.is_none() {
                // It tells the robot nothing: ask again rather than spend a round on it.
                session.undo();
                writeln!(
                    out,
                    "No candidate with weight would give that answer, so it tells the robot nothing; please answer again (this round is not counted)."
                )?;
                continue;
            }
            writeln!(out, "No candidate with weight would give that answer; the belief is unchanged.")?;
        }
        let regret = truth.map(|t| regret(&domain.model, &round.after, t)).transpose()?;
        match reply {
            Reply::Option(j) => {
                writeln!(out, "Answer {}. Belief: {}", j + 1, format_belief(domain, &round.after))?
            }
            Reply::NoPreference => {
                writeln!(out, "Answer: about equal. Belief: {}", format_belief(domain, &round.after))?
            }
        }
        if let Some(r) = regret {
            writeln!(out, "Regret of the plan under the true reward: {r:.6}")?;
        }
        records.push(RoundRecord::new(domain, &question, &round, regret)?);
        if let Some(file) = &file {
            let progress =
                format!("in progress: {} of at most {} rounds answered", records.len(), options.rounds);
            file.write(&transcript(&records, session.belief(), progress))?;
        }
    }
    let belief = session.belief().clone();
    let done = transcript(&records, &belief, stopped);
    if let Some(file) = &file {
        file.write(&done)?;
    }
    writeln!(out, "\nStopped: {}.\nFinal belief: {}", done.stopped, format_belief(domain, &belief))?;
    let plan = domain.model.optimal_for(&belief)?.policy;
    let values = domain.model.values(&plan)?;
    writeln!(out, "The plan the robot now follows is worth, under each candidate:")?;
    for (name, v) in domain.candidate_names.iter().zip(&values) {
        writeln!(out, "  {name}: {v:.4}")?;
    }
    if let Some(drawing) = draw_plan(domain, &plan, "final plan", &options.style) {
        write!(out, "{drawing}")?;
    }
    Ok(done)
}

/// Why a session stops when at most one candidate has weight.
pub(crate) const CERTAIN: &str = "the belief is certain";

/// Why a session stops when the operator stops it.
pub(crate) const FINISHED: &str = "the operator stopped";

/// Why a session stops before its next question, if it does: it asked `rounds` rounds, its
/// belief is certain, or the next question's EVOI is below `min_evoi`; otherwise the question
/// is prepared (by `prepare`) and `None` returned. `elicit` and `serve` stop alike.
pub(crate) fn stop_reason(
    session: &mut Session<'_>,
    rounds: usize,
    min_evoi: f64,
    prepare: impl FnOnce(&mut Session<'_>) -> Result<Status, evoi_session::SessionError>,
) -> anyhow::Result<Option<String>> {
    if session.rounds().len() >= rounds {
        return Ok(Some(format!("asked all {rounds} rounds")));
    }
    if prepare(session)? == Status::Certain {
        return Ok(Some(CERTAIN.into()));
    }
    let evoi = session.question().context("a prepared question")?.result.evoi;
    if evoi < min_evoi {
        // EVOI >= 0; a value below zero by rounding (relative to the value scale) shows as 0.
        let scale = session.model().candidate_optima()?.value_scale();
        let evoi = if evoi.abs() <= 1e-12 * scale { 0.0 } else { evoi };
        return Ok(Some(format!("the next query's EVOI {evoi:.6} is below {min_evoi}")));
    }
    Ok(None)
}

/// Each option's score under each candidate with weight, for the `?` answer.
fn values_table(domain: &LoadedDomain, question: &Question) -> String {
    let what = match question.kind() {
        QueryKind::Policy => "the plan's value under the candidate reward; higher is better",
        QueryKind::Trajectory => {
            "minus the expected distance from the candidate's own path; higher is better"
        }
    };
    let mut text = format!("How each candidate with weight rates each option ({what}):\n");
    let width = domain.candidate_names.iter().map(|s| s.chars().count()).max().unwrap_or(9).max(9);
    text.push_str(&format!("  {:<width$}  weight", "candidate"));
    for j in 0..question.options() {
        text.push_str(&format!("  {:>10}", format!("option {}", j + 1)));
    }
    text.push('\n');
    for (r, name) in domain.candidate_names.iter().enumerate() {
        let p = question.belief.probabilities()[r];
        if p <= 0.0 {
            continue;
        }
        text.push_str(&format!("  {name:<width$}  {p:>6.3}"));
        for v in &question.scores[r] {
            text.push_str(&format!("  {v:>10.4}"));
        }
        text.push('\n');
    }
    text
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
    /// `=`: about equal, no preference.
    AboutEqual,
    /// `u` (any case): take back the last answer.
    Undo,
    /// `?`: show each option's values.
    Values,
    /// Anything else, as echoed back to the person (quoted, escaped, cut at 40 characters).
    Invalid(String),
}

/// Reads one answer line of a query with `m` options: a number from 1 to m, `=`, `u`, `?` or
/// `q`.
pub fn parse_answer(line: &str, m: usize) -> Answer {
    let line = line.trim();
    match line {
        "=" => return Answer::AboutEqual,
        "?" => return Answer::Values,
        _ if line.eq_ignore_ascii_case("q") => return Answer::Stop,
        _ if line.eq_ignore_ascii_case("u") => return Answer::Undo,
        _ => {}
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
