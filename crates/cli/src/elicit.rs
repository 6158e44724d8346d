//! The elicitation loop at a terminal: an [`evoi_session::Session`] whose questions are drawn
//! for a person (or answered by a simulated operator), with "about equal", undo and each
//! option's values as answers, and the session's transcript rewritten after every round. When
//! to stop, which answers count and what undo takes back are the session's rules.

use std::io::{BufRead, Write};

use anyhow::Context as _;
use evoi_domain::Domain;
use evoi_methods::{QueryKind, describe_operator};
use evoi_session::{Answered, Question, Reply, Session, Status, Stop, Transcript, TranscriptFile, Undone};

use crate::render::{BELIEF_LISTED, Style, draw_plan, listed_candidates, reward_panels, wrap};
use crate::{format_belief, progress, render};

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
    /// The session's simulated operator ([`Session::with_simulated_operator`]), who answers by
    /// the question's response model with the round's own seed, so a resumed session answers as
    /// an uninterrupted one.
    Simulated,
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
    pub fn act(&mut self, domain: &Domain, question: &Question, can_undo: bool) -> anyhow::Result<Action> {
        let m = question.options();
        match self {
            Operator::Human { input, output } => loop {
                let equal = if question.allows_no_preference() { ", = about equal" } else { "" };
                let undo = if can_undo { ", u undo" } else { "" };
                let order = ranking_hint(question);
                write!(output, "Your answer (1-{m}{order}{equal}{undo}, ? values, or q to stop): ")?;
                output.flush()?;
                let Some(line) = read_answer(input)? else {
                    writeln!(output)?;
                    return Ok(Action::Stop);
                };
                match parse_answer(&line, m) {
                    Answer::Stop => return Ok(Action::Stop),
                    Answer::Option(j) => return Ok(Action::Reply(Reply::Option(j))),
                    Answer::Ranking(order) => match question.ranking_reply(&order) {
                        Ok(reply) => return Ok(Action::Reply(reply)),
                        Err(e) => writeln!(output, "{e}.")?,
                    },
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
                        "Please answer with a number from 1 to {m}{}, or one of = u ? q (got {echoed}).",
                        ranking_hint(question)
                    )?,
                }
            },
            // The session draws her answer itself (`Session::answer_simulated`).
            Operator::Simulated => Ok(Action::Stop),
        }
    }
}

/// ", or all m in order, such as m ... 1" when the question takes a ranking.
fn ranking_hint(question: &Question) -> String {
    if !question.allows_ranking() {
        return String::new();
    }
    let example: Vec<String> = (1..=question.options()).rev().map(|j| j.to_string()).collect();
    format!(", or all {} in order such as {}", question.options(), example.join(" "))
}

const NUMBERS: &str = "(Its worth is the EVOI: the gain the robot expects in its plan's value from your answer; the worth after the answer is the EPU. Both are expected under its belief.)";

/// Runs the elicitation loop on `session` until it stops, writing what a person sees to `out`
/// and the transcript to `file` after every round (and after an undo).
pub fn elicit<R: BufRead, W: Write>(
    session: &mut Session<'_>,
    file: Option<&TranscriptFile>,
    operator: &mut Operator<R, W>,
    style: &Style,
    show_rewards: bool,
    out: &mut dyn Write,
) -> anyhow::Result<Transcript> {
    let domain = session.domain();
    let simulated = matches!(operator, Operator::Simulated);
    if simulated && session.simulated_operator().is_none() {
        anyhow::bail!("a simulated operator answers, but the session has none");
    }
    let answered = session.rounds().len();
    if answered > 0 {
        let rounds = if answered == 1 { "round" } else { "rounds" };
        writeln!(
            out,
            "Resumed after {answered} answered {rounds}. Belief: {}",
            format_belief(domain, session.belief())
        )?;
    }
    if show_rewards {
        writeln!(out, "What the rewards mark:")?;
        write!(out, "{}", reward_panels(domain, style))?;
    }
    let save = |session: &Session<'_>| -> anyhow::Result<()> {
        if let Some(file) = file {
            file.write(&session.transcript())?;
        }
        Ok(())
    };
    let label = format!(
        "choosing a {} query over {} candidates",
        session.settings().method,
        domain.model().num_candidates()
    );
    let mut explained = false;
    loop {
        match progress::while_running(&label, || session.advance()) {
            Ok(Status::Asking) => {}
            Ok(Status::Stopped) => break,
            Err(e) => {
                save(session)?;
                return Err(e.into());
            }
        }
        let question = session.question().context("a prepared question")?.clone();
        let r = &question.result;
        writeln!(
            out,
            "\n== Round {} ==\n{}",
            question.round,
            wrap(&question.worth(), style.width.max(40), "")
        )?;
        if !explained {
            writeln!(out, "{}", wrap(NUMBERS, style.width.max(40), " "))?;
            let operator =
                format!("(These numbers are for {}.)", describe_operator(&r.operator, question.kind()));
            writeln!(out, "{}", wrap(&operator, style.width.max(40), " "))?;
            explained = true;
        }
        write!(out, "{}", render(domain, r, style))?;
        if let Some(note) = question.fewer_note() {
            writeln!(out, "{note}")?;
        }
        writeln!(out, "{}\n{}", question.text(), question.effect())?;
        if simulated {
            session.answer_simulated()?;
        } else {
            match operator.act(domain, &question, session.can_undo())? {
                Action::Stop => {
                    session.finish();
                    break;
                }
                Action::Undo => {
                    if let Some(Undone::Answer(undone)) = session.undo() {
                        writeln!(out, "Took back the answer of round {}; its question again:", undone.round)?;
                        save(session)?;
                    }
                    continue;
                }
                Action::Reply(reply) => {
                    if session.answer(reply)? == Answered::NotCounted {
                        writeln!(out, "{}", Answered::NOT_COUNTED)?;
                        continue;
                    }
                }
            }
        }
        let round = session.rounds().last().context("the answered round")?;
        if !round.informative {
            writeln!(out, "No candidate with weight would give that answer; the belief is unchanged.")?;
        }
        match round.reply {
            Reply::Option(j) => {
                writeln!(out, "Answer {}. Belief: {}", j + 1, format_belief(domain, &round.after))?
            }
            Reply::NoPreference => {
                writeln!(out, "Answer: about equal. Belief: {}", format_belief(domain, &round.after))?
            }
            Reply::Ranking(ranking) => {
                let order: Vec<String> = ranking.order().map(|j| (j + 1).to_string()).collect();
                writeln!(
                    out,
                    "Answer: {} (best first). Belief: {}",
                    order.join(" "),
                    format_belief(domain, &round.after)
                )?
            }
        }
        if let Some(regret) = round.record.regret {
            writeln!(out, "Regret of the plan under the true reward: {regret:.6}")?;
        }
        save(session)?;
    }
    save(session)?;
    let done = session.transcript();
    let belief = session.belief().clone();
    let stopped = session.stopped().map_or_else(|| Stop::Finished.to_string(), Stop::to_string);
    writeln!(out, "\nStopped: {stopped}.\nFinal belief: {}", format_belief(domain, &belief))?;
    let plan = domain.model().optimal_for(&belief)?.policy;
    let values = domain.model().values(&plan)?;
    write!(out, "{}", plan_values(domain, &belief, &values))?;
    if let Some(drawing) = draw_plan(domain, &plan, "final plan", style) {
        write!(out, "{drawing}")?;
    }
    Ok(done)
}

/// What the final plan is worth under each candidate, or past [`BELIEF_LISTED`] candidates,
/// under the most likely ones, with the range over all and the value expected under the
/// belief.
fn plan_values(domain: &Domain, belief: &evoi_query::Belief, values: &[f64]) -> String {
    let names = domain.candidate_names();
    if names.len() <= BELIEF_LISTED {
        let mut text = String::from("The plan the robot now follows is worth, under each candidate:\n");
        for (name, v) in names.iter().zip(values) {
            text.push_str(&format!("  {name}: {v:.4}\n"));
        }
        return text;
    }
    let top = belief.summary(BELIEF_LISTED).top;
    let mut text =
        format!("The plan the robot now follows is worth, under the {} most likely candidates:\n", top.len());
    for (r, _) in &top {
        text.push_str(&format!("  {}: {:.4}\n", names[*r], values[*r]));
    }
    let (lo, hi) = values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| (l.min(v), h.max(v)));
    let expected: f64 = belief.probabilities().iter().zip(values).map(|(p, v)| p * v).sum();
    text.push_str(&format!(
        "  over all {} candidates: from {lo:.4} to {hi:.4}, {expected:.4} expected under the belief\n",
        names.len()
    ));
    text
}

/// Each option's score under each candidate with weight (past [`BELIEF_LISTED`] of them, the
/// most likely), for the `?` answer.
fn values_table(domain: &Domain, question: &Question) -> String {
    let what = match question.kind() {
        QueryKind::Policy => "the plan's value under the candidate reward; higher is better",
        QueryKind::Trajectory => {
            "minus the expected distance from the candidate's own path; higher is better"
        }
    };
    let header = format!("How each candidate with weight rates each option ({what}):");
    let mut text = wrap(&header, Style::detect().width.max(40), "  ") + "\n";
    let width = domain.candidate_names().iter().map(|s| s.chars().count()).max().unwrap_or(9).max(9);
    text.push_str(&format!("  {:<width$}  weight", "candidate"));
    for j in 0..question.options() {
        text.push_str(&format!("  {:>10}", format!("option {}", j + 1)));
    }
    text.push('\n');
    // Every candidate with weight, or past BELIEF_LISTED of them the most likely.
    let (rows, summary) = listed_candidates(&question.belief);
    let names = domain.candidate_names();
    for &r in &rows {
        let (name, p) = (&names[r], question.belief.probabilities()[r]);
        text.push_str(&format!("  {name:<width$}  {p:>6.3}"));
        for v in &question.scores[r] {
            text.push_str(&format!("  {v:>10.4}"));
        }
        text.push('\n');
    }
    if summary.support > rows.len() {
        text.push_str(&format!("  (the {} most likely of {} with weight)\n", rows.len(), summary.support));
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
    /// Several option numbers, best first (0-based): a ranking, checked by the question.
    Ranking(Vec<usize>),
    /// `=`: about equal, no preference.
    AboutEqual,
    /// `u` (any case): take back the last answer.
    Undo,
    /// `?`: show each option's values.
    Values,
    /// Anything else, as echoed back to the person (quoted, escaped, cut at 40 characters).
    Invalid(String),
}

/// Reads one answer line of a query with `m` options: a number from 1 to m, several of them
/// (separated by spaces or commas, best first: a ranking), `=`, `u`, `?` or `q`.
pub fn parse_answer(line: &str, m: usize) -> Answer {
    let line = line.trim();
    match line {
        "=" => return Answer::AboutEqual,
        "?" => return Answer::Values,
        _ if line.eq_ignore_ascii_case("q") => return Answer::Stop,
        _ if line.eq_ignore_ascii_case("u") => return Answer::Undo,
        _ => {}
    }
    let numbers: Vec<&str> =
        line.split(|c: char| c == ',' || c.is_whitespace()).filter(|t| !t.is_empty()).collect();
    let options: Option<Vec<usize>> = numbers
        .iter()
        .map(|t| t.parse::<usize>().ok().filter(|j| (1..=m).contains(j)).map(|j| j - 1))
        .collect();
    match options {
        Some(order) if order.len() == 1 => Answer::Option(order[0]),
        Some(order) if order.len() > 1 => Answer::Ranking(order),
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
