//! The manifest kept beside a run's output: which code and which settings produced the rows, so
//! that a rerun resumes only an interrupted run of the same code and settings.

use std::path::{Path, PathBuf};

use anyhow::Context as _;

/// File name of the manifest in an output directory.
pub const MANIFEST: &str = "manifest.txt";

/// What produced a run's rows.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Manifest {
    /// FNV-1a hash of every source file that can change a result (crates' and domains' `src/`
    /// folders, every `Cargo.toml`, `Cargo.lock`).
    pub sources: String,
    /// The run's settings, as one line each (figures, trials, seed, skipped methods).
    pub settings: Vec<String>,
}

impl Manifest {
    /// The manifest of the current sources under `root` and these settings.
    pub fn current(root: &Path, settings: Vec<String>) -> anyhow::Result<Self> {
        Ok(Self { sources: source_hash(root)?, settings })
    }

    /// The text written to disk; the git commit is informational (not compared).
    pub fn to_text(&self, root: &Path) -> String {
        let mut text = String::from("# evoi-reproduce manifest: resume only a run with these lines\n");
        text.push_str(&format!("sources {}\n", self.sources));
        for s in &self.settings {
            text.push_str(&format!("setting {s}\n"));
        }
        if let Some(commit) = git_commit(root) {
            text.push_str(&format!("# git commit {commit}\n"));
        }
        text
    }

    /// Reads a manifest back; `None` when there is none or it cannot be read.
    pub fn read(dir: &Path) -> Option<Self> {
        Self::read_file(&dir.join(MANIFEST))
    }

    /// Reads a manifest file back; `None` when there is none or it cannot be read.
    pub fn read_file(path: &Path) -> Option<Self> {
        let text = std::fs::read_to_string(path).ok()?;
        let mut sources = None;
        let mut settings = Vec::new();
        for line in text.lines() {
            if let Some(s) = line.strip_prefix("sources ") {
                sources = Some(s.to_string());
            } else if let Some(s) = line.strip_prefix("setting ") {
                settings.push(s.to_string());
            }
        }
        Some(Self { sources: sources?, settings })
    }

    /// Why an earlier run's rows cannot be resumed under `self`, or `None` if they can.
    pub fn mismatch(&self, earlier: Option<&Self>) -> Option<String> {
        let Some(earlier) = earlier else {
            return Some("no manifest of an earlier run".into());
        };
        if earlier.sources != self.sources {
            return Some("the sources changed since the earlier run".into());
        }
        if earlier.settings != self.settings {
            return Some(format!(
                "the settings differ from the earlier run's ({})",
                earlier.settings.join(", ")
            ));
        }
        None
    }
}

/// The current commit and "-dirty" when the work tree differs from it, if git is at hand.
fn git_commit(root: &Path) -> Option<String> {
    let run = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .current_dir(root)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let commit = run(&["rev-parse", "HEAD"])?;
    let dirty = run(&["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty());
    Some(if dirty { format!("{commit}-dirty") } else { commit })
}

/// FNV-1a over the relative path and bytes of every result-relevant source file, in sorted order.
pub fn source_hash(root: &Path) -> anyhow::Result<String> {
    let mut files = Vec::new();
    for top in ["crates", "domains"] {
        let Ok(entries) = std::fs::read_dir(root.join(top)) else { continue };
        for entry in entries {
            let dir = entry?.path();
            collect(&dir.join("src"), &mut files)?;
            files.push(dir.join("Cargo.toml"));
        }
    }
    files.push(root.join("Cargo.toml"));
    files.push(root.join("Cargo.lock"));
    files.retain(|f| f.is_file());
    files.sort();
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes {
            hash ^= u64::from(b);
            hash = hash.wrapping_mul(0x0100_0000_01b3);
        }
    };
    for f in &files {
        let relative = f.strip_prefix(root).unwrap_or(f);
        eat(relative.to_string_lossy().as_bytes());
        eat(&[0]);
        eat(&std::fs::read(f).with_context(|| format!("reading {}", f.display()))?);
        eat(&[0]);
    }
    Ok(format!("{hash:016x} ({} files)", files.len()))
}

fn collect(dir: &Path, out: &mut Vec<PathBuf>) -> anyhow::Result<()> {
    let Ok(entries) = std::fs::read_dir(dir) else { return Ok(()) };
    for entry in entries {
        let path = entry?.path();
        if path.is_dir() {
            collect(&path, out)?;
        } else {
            out.push(path);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn manifests_round_trip_and_name_the_difference() {
        let dir = std::env::temp_dir().join(format!("evoi-manifest-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let m =
            Manifest { sources: "abc (3 files)".into(), settings: vec!["trials 2".into(), "seed 7".into()] };
        std::fs::write(dir.join(MANIFEST), m.to_text(&dir)).unwrap();
        let back = Manifest::read(&dir).unwrap();
        assert_eq!(back, m);
        assert_eq!(m.mismatch(Some(&back)), None);
        let other = Manifest { sources: "abd (3 files)".into(), ..m.clone() };
        assert!(other.mismatch(Some(&back)).unwrap().contains("sources changed"));
        let more = Manifest { settings: vec!["trials 40".into(), "seed 7".into()], ..m.clone() };
        assert!(more.mismatch(Some(&back)).unwrap().contains("settings differ"));
        assert!(m.mismatch(None).unwrap().contains("no manifest"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_source_hash_sees_a_changed_file() {
        let root = std::env::temp_dir().join(format!("evoi-hash-{}", std::process::id()));
        let src = root.join("crates").join("a").join("src");
        std::fs::create_dir_all(&src).unwrap();
        std::fs::write(src.join("lib.rs"), "fn a() {}").unwrap();
        std::fs::write(root.join("Cargo.lock"), "lock").unwrap();
        let before = source_hash(&root).unwrap();
        assert_eq!(before, source_hash(&root).unwrap());
        std::fs::write(src.join("lib.rs"), "fn b() {}").unwrap();
        assert_ne!(before, source_hash(&root).unwrap());
        std::fs::remove_dir_all(&root).unwrap();
    }
}
