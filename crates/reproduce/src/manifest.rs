//! The manifest kept beside a run's output: per figure, which code and base seed produced its
//! rows, so that a rerun resumes a figure's rows only when both are the same. Nothing else can
//! change a row: rows are keyed by cell, method and trial, so more trials, other protocols or
//! other skipped methods resume the rows they share.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::Context as _;

use crate::spec::Figure;

/// File name of the manifest in an output directory.
pub const MANIFEST: &str = "manifest.txt";

/// What produced a figure's rows.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Made {
    /// FNV-1a hash of every source file that can change a result (crates' and domains' `src/`
    /// folders, every `Cargo.toml`, `Cargo.lock`, and the gymnasium domain files the criteria
    /// study runs on).
    pub sources: String,
    /// The base seed of every instance and method.
    pub seed: u64,
}

/// What produced each figure's rows in a directory.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Manifest {
    pub figures: BTreeMap<Figure, Made>,
}

impl Made {
    /// The current sources under `root` and this seed.
    pub fn current(root: &Path, seed: u64) -> anyhow::Result<Self> {
        Ok(Self { sources: source_hash(root)?, seed })
    }

    /// Why rows made by `earlier` cannot be resumed by a run of `self`, or `None` if they can.
    pub fn mismatch(&self, earlier: Option<&Self>) -> Option<String> {
        match earlier {
            None => Some("no manifest line of an earlier run".into()),
            Some(e) if e.sources != self.sources => Some("the sources changed since the earlier run".into()),
            Some(e) if e.seed != self.seed => Some(format!("the earlier run had --seed {}", e.seed)),
            Some(_) => None,
        }
    }
}

impl Manifest {
    /// The text written to disk; the git commit is informational (not compared).
    pub fn to_text(&self, root: &Path) -> String {
        let mut text = String::from(
            "# evoi-reproduce manifest: a figure's rows are resumed only by a run of the sources and seed on its line\n",
        );
        for (figure, made) in &self.figures {
            text.push_str(&format!("figure {figure} seed {} sources {}\n", made.seed, made.sources));
        }
        if let Some(commit) = git_commit(root) {
            text.push_str(&format!("# git commit {commit}\n"));
        }
        text
    }

    /// Reads the manifest of `dir` back: empty when there is none or it cannot be read, and
    /// without the lines it cannot parse (those figures' rows are then recomputed).
    pub fn read(dir: &Path) -> Self {
        let Ok(text) = std::fs::read_to_string(dir.join(MANIFEST)) else { return Self::default() };
        let figures = text
            .lines()
            .filter_map(|line| {
                let rest = line.strip_prefix("figure ")?;
                let (figure, rest) = rest.split_once(" seed ")?;
                let (seed, sources) = rest.split_once(" sources ")?;
                Some((figure.parse().ok()?, Made { sources: sources.to_string(), seed: seed.parse().ok()? }))
            })
            .collect();
        Self { figures }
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
    // The criteria study's gymnasium files are its domains.
    collect(&root.join("examples").join("domains").join("gymnasium"), &mut files)?;
    files.push(root.join("Cargo.toml"));
    files.push(root.join("Cargo.lock"));
    files.retain(|f| f.is_file());
    files.sort();
    let mut hash = evoi_io::Fnv1a::default();
    let mut eat = |bytes: &[u8]| hash.write(bytes);
    for f in &files {
        let relative = f.strip_prefix(root).unwrap_or(f);
        eat(relative.to_string_lossy().as_bytes());
        eat(&[0]);
        eat(&std::fs::read(f).with_context(|| format!("reading {}", f.display()))?);
        eat(&[0]);
    }
    Ok(format!("{:016x} ({} files)", hash.finish(), files.len()))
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
        let made = Made { sources: "abc (3 files)".into(), seed: 7 };
        let mut m = Manifest::default();
        m.figures.insert(Figure::Fig3, made.clone());
        m.figures.insert(Figure::Scale, Made { seed: 8, ..made.clone() });
        std::fs::write(dir.join(MANIFEST), m.to_text(&dir)).unwrap();
        let back = Manifest::read(&dir);
        assert_eq!(back, m);
        assert_eq!(made.mismatch(back.figures.get(&Figure::Fig3)), None);
        let other = Made { sources: "abd (3 files)".into(), ..made.clone() };
        assert!(other.mismatch(back.figures.get(&Figure::Fig3)).unwrap().contains("sources changed"));
        assert!(made.mismatch(back.figures.get(&Figure::Scale)).unwrap().contains("--seed 8"));
        assert!(made.mismatch(back.figures.get(&Figure::Fig5)).unwrap().contains("no manifest line"));
        // A manifest of the earlier format, or none, resumes nothing.
        std::fs::write(dir.join(MANIFEST), "sources abc (3 files)\nsetting seed 7\n").unwrap();
        assert_eq!(Manifest::read(&dir), Manifest::default());
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(Manifest::read(&dir), Manifest::default());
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
