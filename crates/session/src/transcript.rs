//! The transcript of a session (schema `evoi-transcript/2`, docs/CLI-JSON.md): its settings,
//! candidates and starting belief, every answered round with its query, answer and beliefs,
//! and why it stopped. Typed both ways: [`Transcript::from_json`] reads back what
//! [`crate::Session::transcript`] wrote, and [`Transcript::checked_rounds`] proves its rounds
//! before a session resumes from them.

use evoi_query::{Belief, Ranking, ResponseModel, posterior_from};
use serde::{Deserialize, Serialize};

use crate::{QueryRecord, Reply, SessionError, SessionSettings, Stop};

/// The transcript's schema name.
pub const TRANSCRIPT_SCHEMA: &str = "evoi-transcript/2";

/// Largest transcript read, in bytes.
pub const MAX_TRANSCRIPT_BYTES: usize = 1 << 30;

/// An answer as a transcript records it: the option's number (1-based), `"="` for "about
/// equal", or a ranking as the list of option numbers, best first.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum AnswerRecord {
    /// Option number, 1-based.
    Option(usize),
    /// `"="`.
    Word(AboutEqual),
    /// Option numbers (1-based), best first.
    Ranking(Vec<usize>),
}

/// The `"="` of an "about equal" answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum AboutEqual {
    /// "About equal / no preference".
    #[serde(rename = "=")]
    AboutEqual,
}

impl AnswerRecord {
    /// The record of a reply.
    pub fn of(reply: Reply) -> Self {
        match reply {
            Reply::Option(j) => AnswerRecord::Option(j + 1),
            Reply::NoPreference => AnswerRecord::Word(AboutEqual::AboutEqual),
            Reply::Ranking(ranking) => AnswerRecord::Ranking(ranking.order().map(|j| j + 1).collect()),
        }
    }

    /// The reply: option j (1-based here) as `Reply::Option(j - 1)`; `None` for option 0, which
    /// no question has, and for a list that is not an order of its own length's options.
    pub fn reply(&self) -> Option<Reply> {
        match self {
            AnswerRecord::Option(0) => None,
            AnswerRecord::Option(j) => Some(Reply::Option(j - 1)),
            AnswerRecord::Word(AboutEqual::AboutEqual) => Some(Reply::NoPreference),
            AnswerRecord::Ranking(order) => {
                let order: Vec<usize> = order.iter().map(|&j| j.checked_sub(1)).collect::<Option<_>>()?;
                evoi_query::Ranking::new(&order, order.len()).ok().map(Reply::Ranking)
            }
        }
    }

    /// The answer as the transcript writes it, for messages.
    fn shown(&self) -> String {
        match self {
            AnswerRecord::Option(j) => j.to_string(),
            AnswerRecord::Word(_) => "\"=\"".to_string(),
            AnswerRecord::Ranking(order) => format!("{order:?}"),
        }
    }
}

/// One answered round.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoundRecord {
    /// 1-based round.
    pub round: usize,
    /// The query asked.
    pub query: QueryRecord,
    /// The answer.
    pub answer: AnswerRecord,
    /// The belief the question was asked under.
    pub before: Vec<f64>,
    /// The belief after the answer.
    pub posterior: Vec<f64>,
    /// For a simulated operator: the regret of the plan the robot would now follow, under her
    /// reward.
    pub regret: Option<f64>,
    /// For a ranking: P(the ranking | candidate r) for every r, the likelihoods its posterior
    /// is Bayes' rule for (the query's `responses` hold single choices only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ranking_likelihoods: Option<Vec<f64>>,
}

/// A whole session.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Transcript {
    /// Always [`TRANSCRIPT_SCHEMA`].
    pub schema: String,
    /// The settings that chose its questions and decide when it stops.
    pub settings: SessionSettings,
    /// The domain's name.
    pub domain: Option<String>,
    /// Candidate names.
    pub candidates: Vec<String>,
    /// The fingerprint of the model the session ran on
    /// ([`evoi_query::RewardUncertainMdp::digest`]); resuming on a model with another is
    /// refused. Absent in transcripts written before it was recorded, which resume on the
    /// candidates' names alone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_digest: Option<String>,
    /// The belief the session started from.
    pub start_belief: Vec<f64>,
    /// A simulated operator's candidate (0-based), when one answered.
    pub simulated_operator: Option<usize>,
    /// Regret before any question (simulated operators).
    pub initial_regret: Option<f64>,
    /// The answered rounds.
    pub rounds: Vec<RoundRecord>,
    /// The belief now.
    pub final_belief: Vec<f64>,
    /// Why the session stopped; `null` while it is in progress.
    pub stopped: Option<Stop>,
    /// Where it stands, in words.
    pub status: String,
}

impl Transcript {
    /// Reads a transcript's text; `source` names it in errors. A transcript of another schema
    /// (an earlier `evoi-transcript/1`, whose settings were text) is refused, naming both.
    pub fn from_json(text: &str, source: &str) -> Result<Self, SessionError> {
        #[derive(Deserialize)]
        struct Schema {
            schema: Option<String>,
        }
        let bad = |message: String| SessionError::Transcript { from: source.to_string(), message };
        if text.len() > MAX_TRANSCRIPT_BYTES {
            return Err(bad(format!(
                "{} bytes, more than the {MAX_TRANSCRIPT_BYTES} a transcript may have",
                text.len()
            )));
        }
        let schema = serde_json::from_str::<Schema>(text)
            .map_err(|e| bad(format!("not a transcript of an evoi session ({TRANSCRIPT_SCHEMA}): {e}")))?;
        match schema.schema.as_deref() {
            Some(TRANSCRIPT_SCHEMA) => {}
            Some("evoi-transcript/1") => {
                return Err(bad(format!(
                    "schema evoi-transcript/1, written by an earlier evoi whose settings were free text that \
                     cannot be checked; this evoi resumes {TRANSCRIPT_SCHEMA} only: start a new session"
                )));
            }
            Some(other) => return Err(bad(format!("schema {other:?}, expected {TRANSCRIPT_SCHEMA:?}"))),
            None => return Err(bad(format!("no schema field: not a transcript ({TRANSCRIPT_SCHEMA})"))),
        }
        serde_json::from_str(text).map_err(|e| bad(e.to_string()))
    }

    /// The transcript as pretty JSON.
    pub fn to_json(&self) -> String {
        // Every field serialises (no maps with non-string keys, no non-finite floats by
        // construction: beliefs and scores are finite).
        serde_json::to_string_pretty(self)
            .unwrap_or_else(|e| serde_json::json!({ "error": e.to_string() }).to_string())
    }

    /// The saved rounds as (reply, belief before, belief after, whether some candidate with
    /// weight could give the answer), after checking that the beliefs chain from the starting
    /// belief and that every posterior is Bayes' rule applied to the saved query's responses,
    /// bit for bit, or for a ranking to its saved likelihoods (which the transcript does not
    /// derive: they are checked to be probabilities no larger than the choice of the ranking's
    /// first option, and the posterior against them). Every refusal names the round.
    pub fn checked_rounds(&self) -> Result<Vec<(Reply, Belief, Belief, bool)>, SessionError> {
        let bad = |round: usize, message: String| SessionError::Round { round, message };
        let n = self.candidates.len();
        let mut last = Belief::new(self.start_belief.clone())
            .map_err(|e| bad(0, format!("the starting belief: {e}")))?;
        let mut out = Vec::with_capacity(self.rounds.len());
        for (i, r) in self.rounds.iter().enumerate() {
            let round = i + 1;
            if r.round != round {
                return Err(bad(round, format!("numbered {}", r.round)));
            }
            let before = Belief::new(r.before.clone()).map_err(|e| bad(round, format!("before: {e}")))?;
            if before != last {
                return Err(bad(
                    round,
                    format!("its belief before is not the belief after round {}", round - 1),
                ));
            }
            let rows = &r.query.responses;
            let options = r.query.options.len();
            let m = rows.first().map_or(0, Vec::len);
            if rows.len() != n || rows.iter().any(|row| row.len() != m) || options == 0 || m < options {
                return Err(bad(round, format!("the query's responses are not {n} rows of its options")));
            }
            let responses = ResponseModel::from_likelihoods(n, m, rows.concat())
                .map_err(|e| bad(round, format!("the query's responses: {e}")))?;
            let column = |j: usize| (0..n).map(|c| responses.likelihood(c, j)).collect::<Vec<f64>>();
            let not_an_answer =
                || bad(round, format!("answer {} is not one of the question's", r.answer.shown()));
            let (reply, likelihoods) = match r.answer.reply() {
                Some(Reply::Option(j)) if j < options => (Reply::Option(j), column(j)),
                Some(Reply::NoPreference) if m > options => (Reply::NoPreference, column(options)),
                Some(Reply::Ranking(ranking))
                    if ranking.len() == options && crate::takes_ranking(options) =>
                {
                    (
                        Reply::Ranking(ranking),
                        ranked_likelihoods(r, &responses, &ranking).map_err(|m| bad(round, m))?,
                    )
                }
                _ => return Err(not_an_answer()),
            };
            if r.ranking_likelihoods.is_some() && !matches!(reply, Reply::Ranking(_)) {
                return Err(bad(round, "ranking likelihoods on a round not answered with a ranking".into()));
            }
            let bayes = posterior_from(&before, &likelihoods)?;
            let informative = bayes.is_some();
            let expected = bayes.unwrap_or_else(|| before.clone());
            let after =
                Belief::new(r.posterior.clone()).map_err(|e| bad(round, format!("posterior: {e}")))?;
            if after != expected {
                return Err(bad(
                    round,
                    "the posterior is not Bayes' rule applied to the saved question".into(),
                ));
            }
            out.push((reply, before, after.clone(), informative));
            last = after;
        }
        Ok(out)
    }
}

/// A ranked round's saved likelihoods, checked against its saved question: one per candidate,
/// each a probability no larger than the choice of the ranking's first option (a ranking's
/// probability is that choice's times the rest's).
fn ranked_likelihoods(
    r: &RoundRecord,
    responses: &ResponseModel,
    ranking: &Ranking,
) -> Result<Vec<f64>, String> {
    let n = responses.num_candidates();
    let Some(likelihoods) = &r.ranking_likelihoods else {
        return Err("a ranking without its likelihoods (ranking_likelihoods)".into());
    };
    if likelihoods.len() != n {
        return Err(format!("{} ranking likelihoods for {n} candidates", likelihoods.len()));
    }
    let first = ranking.order().next().unwrap_or(0);
    for (c, &l) in likelihoods.iter().enumerate() {
        let choice = responses.likelihood(c, first);
        if !(l.is_finite() && (0.0..=1.0).contains(&l)) || l > choice * (1.0 + 1e-12) {
            return Err(format!(
                "the ranking's likelihood under candidate {c}, {l}, is not a probability at most its first option's, {choice}"
            ));
        }
    }
    Ok(likelihoods.clone())
}
