//! The elicitation transcript (schema `evoi-transcript/1`, docs/CLI-JSON.md): what it holds,
//! where it goes (the path is checked before the first question, and the file is rewritten whole
//! after every round, so an interruption keeps every answered round), and reading one back to
//! resume.

use std::path::{Path, PathBuf};

use anyhow::{Context as _, bail};
use serde::{Deserialize, Serialize};

/// The transcript's schema name.
pub const TRANSCRIPT_SCHEMA: &str = "evoi-transcript/1";

/// An answer as a transcript records it: the option's number (1-based), or `"="` for "about
/// equal".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum AnswerJson {
    /// Option number, 1-based.
    Option(usize),
    /// `"="`.
    Word(AboutEqual),
}

/// The `"="` of an "about equal" answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum AboutEqual {
    /// "About equal / no preference".
    #[serde(rename = "=")]
    AboutEqual,
}

impl AnswerJson {
    /// The session's reply: option j (1-based here) as `Reply::Option(j - 1)`; `None` for
    /// option 0, which no question has.
    pub fn reply(self) -> Option<evoi_session::Reply> {
        match self {
            AnswerJson::Option(0) => None,
            AnswerJson::Option(j) => Some(evoi_session::Reply::Option(j - 1)),
            AnswerJson::Word(AboutEqual::AboutEqual) => Some(evoi_session::Reply::NoPreference),
        }
    }
}

impl PartialEq<usize> for AnswerJson {
    fn eq(&self, other: &usize) -> bool {
        *self == AnswerJson::Option(*other)
    }
}

/// One round of elicitation.
#[derive(Debug, Clone, Serialize)]
pub struct RoundRecord {
    /// 1-based round.
    pub round: usize,
    /// The query asked (`evoi-query/1`).
    pub query: serde_json::Value,
    /// The answer.
    pub answer: AnswerJson,
    /// The belief the question was asked under.
    pub before: Vec<f64>,
    /// The belief after the answer.
    pub posterior: Vec<f64>,
    /// For a simulated operator: regret of the policy the robot would now follow, under the
    /// true reward.
    pub regret: Option<f64>,
}

/// The whole elicitation.
#[derive(Debug, Clone, Serialize)]
pub struct Transcript {
    /// Always [`TRANSCRIPT_SCHEMA`].
    pub schema: &'static str,
    /// The settings, candidates and starting belief (their fields sit at the top level).
    #[serde(flatten)]
    pub head: TranscriptHead,
    /// Rounds asked.
    pub rounds: Vec<RoundRecord>,
    /// The final belief.
    pub final_belief: Vec<f64>,
    /// Why the loop stopped.
    pub stopped: String,
}

/// An answer as a transcript records it.
pub fn answer_json(reply: evoi_session::Reply) -> AnswerJson {
    match reply {
        evoi_session::Reply::Option(j) => AnswerJson::Option(j + 1),
        evoi_session::Reply::NoPreference => AnswerJson::Word(AboutEqual::AboutEqual),
    }
}

/// The settings that shape a session's questions besides its method, k and seed, as a
/// transcript records them and `--resume` compares them.
pub fn settings_text(m: &evoi_methods::MethodOptions) -> String {
    format!(
        "operator {:?}; trajectory operator {:?}; length {}; starts {:?}; backend {:?}",
        m.operator, m.trajectory_operator, m.length, m.starts, m.greedy.backend
    )
}

impl RoundRecord {
    /// The record of `round`, answered to `question` (its query as `evoi-query/1`), with the
    /// regret after it for simulated operators.
    pub fn new(
        domain: &evoi_domain_file::LoadedDomain,
        question: &evoi_session::Question,
        round: &evoi_session::Round,
        regret: Option<f64>,
    ) -> anyhow::Result<Self> {
        let chosen = crate::Chosen { result: question.result.clone(), seconds: question.seconds };
        Ok(Self {
            round: round.round,
            query: serde_json::to_value(crate::to_json(domain, &question.belief, &chosen)?)?,
            answer: answer_json(round.reply),
            before: round.before.probabilities().to_vec(),
            posterior: round.after.probabilities().to_vec(),
            regret,
        })
    }
}

/// What every transcript of one session shares: its settings, candidates and starting belief.
#[derive(Debug, Clone, Serialize)]
pub struct TranscriptHead {
    /// The method's registry name.
    pub method: String,
    /// Options asked for per question.
    pub k: usize,
    /// The seed.
    pub seed: u64,
    /// The other settings that shape the questions ([`settings_text`]: operator model,
    /// trajectory length, start states, greedy backend), as text; `--resume` requires the same.
    pub settings: String,
    /// Candidate names.
    pub candidates: Vec<String>,
    /// The belief the session started from.
    pub start_belief: Vec<f64>,
    /// Regret before any question (simulated operators).
    pub initial_regret: Option<f64>,
}

impl TranscriptHead {
    /// The head of a session on `domain` with these options, started from `start`.
    pub fn new(
        domain: &evoi_domain_file::LoadedDomain,
        options: &evoi_session::SessionOptions,
        start: &evoi_query::Belief,
        initial_regret: Option<f64>,
    ) -> Self {
        Self {
            method: options.method.name(),
            k: options.k,
            seed: options.seed,
            settings: settings_text(&options.methods),
            candidates: domain.candidate_names.clone(),
            start_belief: start.probabilities().to_vec(),
            initial_regret,
        }
    }

    /// The transcript of `records`, ending at `belief`, stopped for `stopped`.
    pub fn transcript(
        &self,
        records: &[RoundRecord],
        belief: &evoi_query::Belief,
        stopped: String,
    ) -> Transcript {
        Transcript {
            schema: TRANSCRIPT_SCHEMA,
            head: self.clone(),
            rounds: records.to_vec(),
            final_belief: belief.probabilities().to_vec(),
            stopped,
        }
    }
}

/// What `--resume` reads back from a transcript: the settings and, per round, the answer and
/// the beliefs around it (every other field is ignored).
#[derive(Debug, Clone, Deserialize)]
pub struct SavedTranscript {
    /// Must be [`TRANSCRIPT_SCHEMA`].
    pub schema: String,
    /// The method's registry name.
    pub method: String,
    /// Options asked for.
    pub k: usize,
    /// The seed.
    pub seed: u64,
    /// The other settings, as text.
    pub settings: String,
    /// Candidate names.
    pub candidates: Vec<String>,
    /// The starting belief.
    pub start_belief: Vec<f64>,
    /// The rounds.
    pub rounds: Vec<SavedRound>,
}

/// One saved round.
#[derive(Debug, Clone, Deserialize)]
pub struct SavedRound {
    /// The query, kept as it was.
    pub query: serde_json::Value,
    /// The regret after it, for simulated operators.
    #[serde(default)]
    pub regret: Option<f64>,
    /// The answer.
    pub answer: AnswerJson,
    /// The belief before it.
    pub before: Vec<f64>,
    /// The belief after it.
    pub posterior: Vec<f64>,
}

/// What a resumed session must match.
#[derive(Debug, Clone)]
pub struct ResumeCheck<'a> {
    /// Method, k and seed.
    pub method: String,
    /// Options per question.
    pub k: usize,
    /// The seed.
    pub seed: u64,
    /// The other settings, as [`Transcript::settings`] writes them.
    pub settings: &'a str,
    /// The domain's candidate names.
    pub candidates: &'a [String],
    /// At most this many rounds in all.
    pub rounds: usize,
}

impl SavedTranscript {
    /// The saved rounds as (reply, belief before, belief after), after checking that the
    /// transcript belongs to this session (settings and candidates), that its beliefs chain from
    /// its starting belief, and that every posterior is Bayes' rule applied to the saved query's
    /// responses, bit for bit. Every refusal names the round.
    pub fn checked_rounds(
        &self,
        expect: &ResumeCheck<'_>,
    ) -> anyhow::Result<Vec<(evoi_session::Reply, evoi_query::Belief, evoi_query::Belief)>> {
        use evoi_query::{Belief, ResponseModel, posterior};
        use evoi_session::Reply;
        if (self.method.as_str(), self.k, self.seed) != (expect.method.as_str(), expect.k, expect.seed) {
            bail!(
                "--resume: the transcript was made with --method {} --k {} --seed {}; pass the same to continue it",
                self.method,
                self.k,
                self.seed
            );
        }
        if self.candidates != expect.candidates {
            bail!("--resume: the transcript's candidates ({:?}) are not this domain's", self.candidates);
        }
        if self.settings != expect.settings {
            bail!(
                "--resume: the transcript was made with other settings ({}); this run has {}",
                self.settings,
                expect.settings
            );
        }
        if self.rounds.len() > expect.rounds {
            bail!(
                "--resume: the transcript has {} rounds, more than --rounds {}",
                self.rounds.len(),
                expect.rounds
            );
        }
        let n = expect.candidates.len();
        let mut last = Belief::new(self.start_belief.clone()).context("--resume: the starting belief")?;
        let mut out = Vec::new();
        for (i, r) in self.rounds.iter().enumerate() {
            let round = i + 1;
            let before =
                Belief::new(r.before.clone()).with_context(|| format!("--resume: round {round}: before"))?;
            if before != last {
                bail!(
                    "--resume: round {round}: its belief before is not the belief after round {}",
                    round - 1
                );
            }
            let rows: Vec<Vec<f64>> = serde_json::from_value(r.query["responses"].clone())
                .with_context(|| format!("--resume: round {round}: the query's responses"))?;
            let options = r.query["options"].as_array().map_or(0, Vec::len);
            let m = rows.first().map_or(0, Vec::len);
            if rows.len() != n || rows.iter().any(|row| row.len() != m) || options == 0 || m < options {
                bail!("--resume: round {round}: the query's responses are not {n} rows of its options");
            }
            let (reply, index) = match r.answer.reply() {
                Some(Reply::Option(j)) if j < options => (Reply::Option(j), j),
                Some(Reply::NoPreference) if m > options => (Reply::NoPreference, options),
                _ => bail!("--resume: round {round}: answer {:?} is not one of the question's", r.answer),
            };
            let responses = ResponseModel::from_likelihoods(n, m, rows.concat())
                .with_context(|| format!("--resume: round {round}: the query's responses"))?;
            let expected = posterior(&before, &responses, index)?.unwrap_or_else(|| before.clone());
            let after = Belief::new(r.posterior.clone())
                .with_context(|| format!("--resume: round {round}: posterior"))?;
            if after != expected {
                bail!(
                    "--resume: round {round}: the posterior is not Bayes' rule applied to the saved question"
                );
            }
            out.push((reply, before, after.clone()));
            last = after;
        }
        Ok(out)
    }

    /// Reads a transcript written by `evoi elicit --transcript`.
    pub fn read(path: &Path) -> anyhow::Result<Self> {
        let shown = path.display();
        let text = std::fs::read_to_string(path).with_context(|| format!("--resume {shown}"))?;
        let saved: SavedTranscript = serde_json::from_str(&text).with_context(|| {
            format!("--resume {shown}: not a transcript of `evoi elicit` ({TRANSCRIPT_SCHEMA})")
        })?;
        if saved.schema != TRANSCRIPT_SCHEMA {
            bail!("--resume {shown}: schema {:?}, expected {TRANSCRIPT_SCHEMA:?}", saved.schema);
        }
        Ok(saved)
    }
}

/// A checked transcript destination.
#[derive(Debug, Clone)]
pub struct TranscriptFile {
    /// The path the user gave, for messages.
    given: PathBuf,
    /// The regular file written (a symbolic link's target).
    target: PathBuf,
}

impl TranscriptFile {
    /// Checks that `path` can hold a transcript: an existing regular file (or a link to one) is
    /// replaced only when it is empty or an earlier transcript (schema `evoi-transcript/1`); any
    /// other file, and any other node (a device, a FIFO, a directory), is refused rather than
    /// replaced; a new file needs an existing, writable directory.
    pub fn new(path: &Path) -> anyhow::Result<Self> {
        let shown = path.display();
        let target = match std::fs::metadata(path) {
            Ok(meta) if meta.is_file() => {
                let ours = meta.len() == 0
                    || std::fs::read_to_string(path)
                        .ok()
                        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
                        .is_some_and(|v| v["schema"] == TRANSCRIPT_SCHEMA);
                if !ours {
                    bail!(
                        "--transcript {shown}: exists and is not an evoi transcript; not replacing it (give a new path)"
                    );
                }
                path.canonicalize().with_context(|| format!("--transcript {shown}: resolving the path"))?
            }
            Ok(_) => bail!(
                "--transcript {shown}: exists and is not a regular file (a device, FIFO or directory); \
                 give the path of a regular file"
            ),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                if std::fs::symlink_metadata(path).is_ok() {
                    bail!(
                        "--transcript {shown}: a symbolic link to nothing; give the path of a regular file"
                    );
                }
                path.to_path_buf()
            }
            Err(e) => bail!("--transcript {shown}: {e}"),
        };
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        if !dir.is_dir() {
            bail!("--transcript {shown}: the directory {} does not exist", dir.display());
        }
        // Writing needs a temporary file beside the target: try a new one now, before any
        // question (never touching a file that is there already).
        let probe = dir.join(format!(
            ".evoi-transcript-probe-{}-{}",
            std::process::id(),
            std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos())
        ));
        std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&probe)
            .with_context(|| format!("--transcript {shown}: cannot write in {}", dir.display()))?;
        let _ = std::fs::remove_file(&probe);
        Ok(Self { given: path.to_path_buf(), target })
    }

    /// Writes the transcript so far, whole.
    pub fn write(&self, transcript: &Transcript) -> anyhow::Result<()> {
        let text = serde_json::to_string_pretty(transcript)?;
        evoi_io::write_atomic(&self.target, text.as_bytes())
            .with_context(|| format!("--transcript {}", self.given.display()))
    }
}
