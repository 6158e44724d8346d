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

impl TranscriptFile {
    /// Checks that `path` can hold a transcript: an existing regular file (or a link to one) is
    /// replaced only when it is empty or an earlier transcript (schema `evoi-transcript/N`);
    /// any other file, and any other node (a device, a FIFO, a directory), is refused rather
    /// than replaced; a new file needs an existing, writable directory.
    pub fn new(path: &Path) -> Result<Self, SessionError> {
        let bad =
            |message: String| SessionError::TranscriptFile { path: path.display().to_string(), message };
        let target = match std::fs::metadata(path) {
            Ok(meta) if meta.is_file() => {
                let ours = meta.len() == 0
                    || (meta.len() <= crate::MAX_TRANSCRIPT_BYTES as u64
                        && std::fs::read_to_string(path).is_ok_and(|t| is_transcript(&t)));
                if !ours {
                    return Err(bad(format!(
                        "exists and is not an evoi transcript ({TRANSCRIPT_SCHEMA}); not replacing it (give a new path)"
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
        use std::io::Read as _;
        let shown = path.display().to_string();
        let bad = |message: String| SessionError::TranscriptFile { path: shown.clone(), message };
        let file = std::fs::File::open(path).map_err(|e| bad(e.to_string()))?;
        let mut text = String::new();
        file.take(crate::MAX_TRANSCRIPT_BYTES as u64 + 1)
            .read_to_string(&mut text)
            .map_err(|e| bad(e.to_string()))?;
        Transcript::from_json(&text, &shown)
    }
}
