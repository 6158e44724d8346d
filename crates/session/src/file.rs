//! Where a transcript goes: the path is checked before the first question (a file that is not
//! a transcript is never replaced), and the file is rewritten whole after every round, so an
//! interruption keeps every answered round.

use std::path::{Path, PathBuf};

use crate::{SessionError, TRANSCRIPT_SCHEMA, Transcript};

/// A checked transcript destination.
#[derive(Debug, Clone)]
pub struct TranscriptFile {
    /// The path the user gave, for messages.
    given: PathBuf,
    /// The regular file written (a symbolic link's target).
    target: PathBuf,
}

/// Whether the text of a file is a transcript of ours, of any version.
fn is_transcript(text: &str) -> bool {
    #[derive(serde::Deserialize)]
    struct Schema {
        schema: String,
    }
    serde_json::from_str::<Schema>(text).is_ok_and(|s| s.schema.starts_with("evoi-transcript/"))
}

/// How many rounds the transcript `text` has answered, when it has answered some that
/// `session` does not continue (another session's work, which only `overwrite` replaces).
/// A transcript of another schema counts by its `rounds` array.
fn answered_elsewhere(text: &str, session: &Transcript) -> Option<usize> {
    #[derive(serde::Deserialize)]
    struct Rounds {
        #[serde(default)]
        rounds: Vec<serde::de::IgnoredAny>,
    }
    let answered = serde_json::from_str::<Rounds>(text).map_or(0, |r| r.rounds.len());
    if answered == 0 {
        return None;
    }
    let continued = Transcript::from_json(text, "").is_ok_and(|saved| {
        saved.candidates == session.candidates
            && saved.start_belief == session.start_belief
            && session.rounds.get(..saved.rounds.len()) == Some(saved.rounds.as_slice())
    });
    (!continued).then_some(answered)
}

impl TranscriptFile {
    /// Checks that `path` can hold the transcript of `session` (its transcript so far): an
    /// existing regular file (or a link to one) is replaced only when it is empty, an earlier
    /// transcript without answered rounds, or a transcript that `session` continues (its rounds
    /// are the first of `session`'s: a resumed session, or one saved again) — or, with
    /// `overwrite`, any transcript. A file that is not a transcript, and any other node (a
    /// device, a FIFO, a directory), is refused rather than replaced; a new file needs an
    /// existing, writable directory.
    pub fn new(path: &Path, session: &Transcript, overwrite: bool) -> Result<Self, SessionError> {
        let bad =
            |message: String| SessionError::TranscriptFile { path: path.display().to_string(), message };
        let target = match std::fs::metadata(path) {
            Ok(meta) if meta.is_file() => {
                let text = if meta.len() == 0 {
                    Some(String::new())
                } else {
                    evoi_io::read_text(path, crate::MAX_TRANSCRIPT_BYTES as u64)
                        .ok()
                        .filter(|t| is_transcript(t))
                };
                let Some(text) = text else {
                    return Err(bad(format!(
                        "exists and is not an evoi transcript ({TRANSCRIPT_SCHEMA}); not replacing it (give a new path)"
                    )));
                };
                if !overwrite && let Some(answered) = answered_elsewhere(&text, session) {
                    return Err(bad(format!(
                        "holds another session's transcript with {answered} answered round(s); continue it with \
                         --resume, or replace it with --overwrite (Python: overwrite=True)"
                    )));
                }
                path.canonicalize().map_err(|e| bad(format!("resolving the path: {e}")))?
            }
            Ok(_) => {
                return Err(bad(
                    "exists and is not a regular file (a device, FIFO or directory); give the path of a regular file"
                        .into(),
                ));
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                if std::fs::symlink_metadata(path).is_ok() {
                    return Err(bad("a symbolic link to nothing; give the path of a regular file".into()));
                }
                path.to_path_buf()
            }
            Err(e) => return Err(bad(e.to_string())),
        };
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        if !dir.is_dir() {
            return Err(bad(format!("the directory {} does not exist", dir.display())));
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
            .map_err(|e| bad(format!("cannot write in {}: {e}", dir.display())))?;
        let _ = std::fs::remove_file(&probe);
        Ok(Self { given: path.to_path_buf(), target })
    }

    /// The path as given.
    pub fn path(&self) -> &Path {
        &self.given
    }

    /// Writes the transcript so far, whole.
    pub fn write(&self, transcript: &Transcript) -> Result<(), SessionError> {
        evoi_io::write_atomic(&self.target, transcript.to_json().as_bytes()).map_err(|e| {
            SessionError::TranscriptFile { path: self.given.display().to_string(), message: e.to_string() }
        })
    }

    /// Reads a transcript from `path` (at most [`crate::MAX_TRANSCRIPT_BYTES`] of it).
    pub fn read(path: &Path) -> Result<Transcript, SessionError> {
        let shown = path.display().to_string();
        let text = evoi_io::read_text(path, crate::MAX_TRANSCRIPT_BYTES as u64)
            .map_err(|e| SessionError::TranscriptFile { path: shown.clone(), message: e.reason() })?;
        Transcript::from_json(&text, &shown)
    }
}
