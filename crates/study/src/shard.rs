//! Studies split over machines: shard I of N runs every N-th session (I-th first) and writes
//! its rows with every bit of their numbers; merging the N shards gives the rows of one run.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use evoi_methods::Method;

use crate::run::sessions_of;
use crate::{SimulateOptions, SimulatedRound, StudyError};

/// The most shards a study may be split into.
pub const MAX_SHARDS: usize = 1 << 20;

/// Shard I of N (1 <= I <= N): the sessions whose index in the study's fixed order (method,
/// then truth, then seed) is I - 1 modulo N.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Shard {
    /// I - 1.
    index: usize,
    /// N.
    count: usize,
}

impl Shard {
    /// Shard `i` of `n`, 1 <= i <= n <= [`MAX_SHARDS`].
    pub fn new(i: usize, n: usize) -> Result<Self, StudyError> {
        if !(1..=MAX_SHARDS).contains(&n) || !(1..=n).contains(&i) {
            return Err(StudyError::Options(format!(
                "shard {i}/{n}: a shard I/N needs 1 <= I <= N <= {MAX_SHARDS}"
            )));
        }
        Ok(Self { index: i - 1, count: n })
    }

    /// I, from 1.
    pub fn number(&self) -> usize {
        self.index + 1
    }

    /// N.
    pub fn count(&self) -> usize {
        self.count
    }

    /// Whether the session of index `job` (from 0, in the study's order) is this shard's.
    pub fn includes(&self, job: usize) -> bool {
        job % self.count == self.index
    }

    /// How many of a study's `sessions` sessions are this shard's.
    pub fn share(&self, sessions: u128) -> u128 {
        let (n, i) = (self.count as u128, self.index as u128);
        sessions / n + u128::from(i < sessions % n)
    }

    /// The shard's file name in its folder: `shard-I-of-N.csv`.
    pub fn file_name(&self) -> String {
        format!("shard-{}-of-{}.csv", self.number(), self.count)
    }
}

impl FromStr for Shard {
    type Err = StudyError;

    /// `I/N`, such as `2/3`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || StudyError::Options(format!("{s:?}: expected a shard I/N, such as 2/3"));
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let number = |t: &str| t.parse::<usize>().ok().filter(|v| v.to_string() == t).ok_or_else(bad);
        Shard::new(number(i)?, number(n)?)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.number(), self.count)
    }
}

/// The first line of a shard file.
const SHARD_MAGIC: &str = "# evoi simulate shard";
/// The header of a shard's rows: each session's index, then [`crate::SIMULATE_HEADER`]'s
/// columns, numbers with every bit (Rust's shortest round-trip form).
pub const SHARD_HEADER: &str = "job,method,truth,seed,round,regret,belief_on_truth,evoi";

/// What a shard and the merge must agree on: evoi's version, the model's fingerprint, and a
/// fingerprint of every option of the study (threads aside, which change no row). Two builds of
/// one version look the same to it.
pub fn study_key(model_digest: &str, options: &SimulateOptions) -> String {
    let mut h = evoi_io::Fnv1a::default();
    h.write(format!("{options:?}").as_bytes());
    format!("evoi {}; model {model_digest}; options {:016x}", env!("CARGO_PKG_VERSION"), h.finish())
}

/// A shard's file: its identity, the study's key, and its sessions' rows with their indices.
pub fn shard_csv(shard: Shard, key: &str, rows: &[(usize, SimulatedRound)]) -> String {
    let mut out = format!("{SHARD_MAGIC} {shard}\n# study: {key}\n{SHARD_HEADER}\n");
    for (job, r) in rows {
        let _ = writeln!(
            out,
            "{job},{},{},{},{},{},{},{}",
            r.method.name(),
            r.truth,
            r.seed,
            r.round,
            r.regret,
            r.belief_on_truth,
            r.evoi.map_or_else(String::new, |e| e.to_string())
        );
    }
    out
}

/// Writes a shard's file into `dir` (created if need be), replacing only a shard file an
/// earlier `evoi simulate --shard` wrote.
pub fn write_shard(dir: &Path, shard: Shard, text: &str) -> Result<PathBuf, StudyError> {
    let write = |path: &Path, e: String| StudyError::Write { path: path.display().to_string(), message: e };
    std::fs::create_dir_all(dir).map_err(|e| write(dir, e.to_string()))?;
    let path = dir.join(shard.file_name());
    if std::fs::symlink_metadata(&path).is_ok() {
        let ours = path.is_file() && std::fs::read_to_string(&path).is_ok_and(|t| t.starts_with(SHARD_MAGIC));
        if !ours {
            return Err(StudyError::NotOurs { path: path.display().to_string() });
        }
    }
    evoi_io::write_atomic(&path, text.as_bytes()).map_err(|e| write(&path, e.to_string()))?;
    Ok(path)
}

/// The shard files in `dirs` (each a folder of shard files, or one shard file), merged into the
/// rows of the whole study of `options` (its [`study_key`] is `key`), in the order one run
/// writes them. Fails, naming the file, on a shard of another study, a shard missing or given
/// twice, or a session missing, repeated, cut short or not the one its index names.
pub fn merge_shards(
    dirs: &[PathBuf],
    key: &str,
    options: &SimulateOptions,
    candidates: usize,
) -> Result<Vec<SimulatedRound>, StudyError> {
    options.check(candidates, 1)?;
    let mut files = Vec::new();
    for dir in dirs {
        if dir.is_dir() {
            let entries = std::fs::read_dir(dir).map_err(|e| io_error(dir, e))?;
            for entry in entries {
                let path = entry.map_err(|e| io_error(dir, e))?.path();
                let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
                if name.starts_with("shard-") && name.ends_with(".csv") {
                    files.push(path);
                }
            }
        } else {
            files.push(dir.clone());
        }
    }
    files.sort();
    if files.is_empty() {
        return Err(StudyError::Options(format!("--merge: no shard-I-of-N.csv files in {dirs:?}")));
    }
    // One file read at a time: only its text is held beside the rows parsed so far.
    let texts = files.iter().map(|path| {
        Ok((path.display().to_string(), std::fs::read_to_string(path).map_err(|e| io_error(path, e))?))
    });
    merge(texts, key, options)
}

/// [`merge_shards`] of shard files already read: `(label, text)` pairs, the label (a path, or
/// any name) naming the shard in errors.
pub fn merge_shard_texts(
    shards_given: &[(&str, &str)],
    key: &str,
    options: &SimulateOptions,
    candidates: usize,
) -> Result<Vec<SimulatedRound>, StudyError> {
    options.check(candidates, 1)?;
    merge(shards_given.iter().map(|&(label, text)| Ok((label.to_string(), text))), key, options)
}

/// The merge of the shards whose `(label, text)` `texts` yields in turn, for checked `options`.
fn merge<T: AsRef<str>>(
    texts: impl Iterator<Item = Result<(String, T), StudyError>>,
    key: &str,
    options: &SimulateOptions,
) -> Result<Vec<SimulatedRound>, StudyError> {
    let sessions = sessions_of(options);
    let mut shards: Vec<(Shard, String)> = Vec::new();
    let mut jobs: Vec<Option<Vec<SimulatedRound>>> = vec![None; sessions.len()];
    for item in texts {
        let (label, text) = item?;
        let (shard, rows) = header(&label, text.as_ref(), key)?;
        if let Some((other, first)) = shards.iter().find(|(s, _)| s.count != shard.count || *s == shard) {
            return Err(bad(
                &label,
                format!("shard {shard}, but {first} is shard {other} of the same study"),
            ));
        }
        read_rows(&label, rows, shard, (&sessions, options.session.rounds), &mut jobs)?;
        shards.push((shard, label));
    }
    let Some(n) = shards.first().map(|(s, _)| s.count) else {
        return Err(StudyError::Options("--merge: no shards given".into()));
    };
    if shards.len() != n {
        let have: Vec<usize> = shards.iter().map(|(s, _)| s.number()).collect();
        let missing: Vec<usize> = (1..=n).filter(|i| !have.contains(i)).collect();
        return Err(StudyError::Options(format!("--merge: shards {missing:?} of {n} are missing")));
    }
    jobs.into_iter()
        .enumerate()
        .map(|(job, rows)| {
            rows.ok_or_else(|| StudyError::Options(format!("--merge: session {job} is in no shard")))
        })
        .collect::<Result<Vec<_>, _>>()
        .map(|rows| rows.into_iter().flatten().collect())
}

/// A shard file's shard and its rows' lines, checking that it belongs to the study `key`.
fn header<'t>(path: &str, text: &'t str, key: &str) -> Result<(Shard, std::str::Lines<'t>), StudyError> {
    let mut lines = text.lines();
    let shard: Shard = lines
        .next()
        .and_then(|l| l.strip_prefix(SHARD_MAGIC))
        .ok_or_else(|| bad(path, "not a shard of evoi simulate".into()))?
        .trim()
        .parse()?;
    let theirs = lines.next().and_then(|l| l.strip_prefix("# study: ")).unwrap_or("");
    if theirs != key {
        return Err(bad(
            path,
            format!(
                "a shard of another study (another evoi, model or options): its {theirs}, the merge's {key}"
            ),
        ));
    }
    if lines.next() != Some(SHARD_HEADER) {
        return Err(bad(path, format!("expected the header {SHARD_HEADER}")));
    }
    Ok((shard, lines))
}

/// Reads a shard's rows into `jobs`: each session of the shard whole, under its own index.
fn read_rows(
    path: &str,
    lines: std::str::Lines<'_>,
    shard: Shard,
    (sessions, rounds): (&[(Method, usize, u64)], usize),
    jobs: &mut [Option<Vec<SimulatedRound>>],
) -> Result<(), StudyError> {
    for (i, line) in lines.enumerate() {
        let at = |what: &str| bad(path, format!("row {}: {what}: {line:?}", i + 1));
        let f: Vec<&str> = line.split(',').collect();
        let [job, method, truth, seed, round, regret, belief, evoi] = f[..] else {
            return Err(at("expected 8 fields"));
        };
        let job: usize = job.parse().map_err(|_| at("job"))?;
        if job >= jobs.len() || !shard.includes(job) {
            return Err(at("a session not of this shard"));
        }
        let row = SimulatedRound {
            method: method.parse::<Method>().map_err(|_| at("method"))?,
            truth: truth.parse().map_err(|_| at("truth"))?,
            seed: seed.parse().map_err(|_| at("seed"))?,
            round: round.parse().map_err(|_| at("round"))?,
            regret: regret.parse().map_err(|_| at("regret"))?,
            belief_on_truth: belief.parse().map_err(|_| at("belief_on_truth"))?,
            evoi: match evoi {
                "" => None,
                e => Some(e.parse().map_err(|_| at("evoi"))?),
            },
        };
        if (row.method, row.truth, row.seed) != sessions[job] {
            return Err(at("not the session its index names"));
        }
        let rows = jobs[job].get_or_insert_with(Vec::new);
        if row.round != rows.len() || row.round > rounds {
            return Err(at("a round out of order or repeated"));
        }
        rows.push(row);
    }
    for (job, rows) in jobs.iter().enumerate().filter(|&(j, _)| shard.includes(j)) {
        if rows.as_ref().is_none_or(|r| r.len() != rounds + 1) {
            return Err(bad(path, format!("session {job} is missing or cut short")));
        }
    }
    Ok(())
}

fn bad(label: &str, message: String) -> StudyError {
    StudyError::Options(format!("--merge: {label}: {message}"))
}

fn io_error(path: &Path, e: std::io::Error) -> StudyError {
    StudyError::Write { path: path.display().to_string(), message: e.to_string() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_partition_the_sessions() {
        for (text, ok) in [
            ("2/3", true),
            ("1/1", true),
            ("3/3", true),
            ("0/3", false),
            ("4/3", false),
            ("1/0", false),
            ("02/3", false),
            ("2/3/4", false),
            ("a/b", false),
            ("2", false),
            ("1/2000000", false),
        ] {
            assert_eq!(text.parse::<Shard>().is_ok(), ok, "{text}");
        }
        let s: Shard = "2/3".parse().unwrap();
        assert_eq!(
            (s.number(), s.count(), s.to_string(), s.file_name()),
            (2, 3, "2/3".into(), "shard-2-of-3.csv".into())
        );
        for n in 1..7 {
            for sessions in 0..20usize {
                let shards: Vec<Shard> = (1..=n).map(|i| Shard::new(i, n).unwrap()).collect();
                // Every session in exactly one shard, and each shard's share counted right.
                for job in 0..sessions {
                    assert_eq!(shards.iter().filter(|s| s.includes(job)).count(), 1);
                }
                for s in &shards {
                    let share = (0..sessions).filter(|&j| s.includes(j)).count() as u128;
                    assert_eq!(s.share(sessions as u128), share, "{s} of {sessions}");
                }
            }
        }
    }
}
