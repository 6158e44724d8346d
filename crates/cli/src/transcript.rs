//! Where an elicitation's transcript goes: the path is checked before the first question, and
//! the file is rewritten whole after every round, so an interruption keeps every answered round.

use std::path::{Path, PathBuf};

use anyhow::{Context as _, bail};

use crate::Transcript;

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
    /// replaced; any other existing node (a device, a FIFO, a directory) is refused rather than
    /// replaced; a new file needs an existing, writable directory.
    pub fn new(path: &Path) -> anyhow::Result<Self> {
        let shown = path.display();
        let target = match std::fs::metadata(path) {
            Ok(meta) if meta.is_file() => {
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
        // Writing needs a temporary file beside the target: try one now, before any question.
        let probe = dir.join(format!(".evoi-transcript-probe-{}", std::process::id()));
        std::fs::write(&probe, b"")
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
