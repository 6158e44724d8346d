//! `evoi simulate --shard I/N` and `--merge`: three shards merged give the files of one
//! unsharded run byte for byte, and a merge refuses shards of another study, a missing shard,
//! a shard given twice and an edited row.

use std::path::{Path, PathBuf};

use crate::common::{evoi, example};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("evoi-shards-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// The arguments of a study of the rock example with a Boltzmann operator (so seeds matter), of
/// `rounds` rounds, into `out`.
fn study(out: &Path, rounds: &str) -> Vec<String> {
    let file = example("rock-collection.toml");
    let args = ["simulate", file.to_str().unwrap(), "--k", "2", "--methods", "greedy,random", "--seeds", "2"];
    let more = ["--rounds", rounds, "--beta", "2", "--out", out.to_str().unwrap()];
    args.iter().chain(&more).map(|s| s.to_string()).collect()
}

/// `evoi simulate` of the 2-round study, plus `extra`.
fn simulate(out: &Path, extra: &[&str]) -> (String, String, bool) {
    let args = study(out, "2");
    let mut args: Vec<&str> = args.iter().map(String::as_str).collect();
    args.extend_from_slice(extra);
    evoi(&args, "")
}

const FILES: [&str; 4] = ["simulate.csv", "simulate-summary.csv", "simulate-paired.csv", "simulate.svg"];

#[test]
fn three_shards_merge_to_the_files_of_one_run() {
    let (whole, shards, merged) = (scratch("whole"), scratch("parts"), scratch("merged"));
    let (stdout, stderr, ok) = simulate(&whole, &[]);
    assert!(ok, "{stderr}");
    // 2 methods x 5 candidates x 2 seeds = 20 sessions: 7, 7 and 6 in the three shards.
    for (i, sessions, threads) in [(1, 7, "1"), (2, 7, "2"), (3, 6, "1")] {
        let shard = format!("{i}/3");
        let (out, stderr, ok) = simulate(&shards, &["--shard", &shard, "--threads", threads]);
        assert!(ok && out.contains(&format!("Shard {shard}: {sessions} sessions")), "{stderr}{out}");
        assert!(!shards.join("simulate.csv").exists(), "a shard writes no summary");
    }
    let dir = shards.to_str().unwrap();
    let (merged_out, stderr, ok) = simulate(&merged, &["--merge", dir]);
    assert!(ok, "{stderr}");
    for name in FILES {
        let (a, b) = (std::fs::read(whole.join(name)).unwrap(), std::fs::read(merged.join(name)).unwrap());
        assert!(a == b, "{name} differs between the merged shards and one run");
    }
    // The terminal summary too, but for the line naming the folder written.
    let body = |s: &str| s.lines().filter(|l| !l.starts_with("Wrote ")).collect::<Vec<_>>().join("\n");
    assert_eq!(body(&stdout), body(&merged_out));

    // Shards of other options are refused, naming the file.
    let other = scratch("other");
    let mut three = study(&other, "3");
    three.extend(["--merge".to_string(), dir.to_string()]);
    let (_, stderr, ok) = evoi(&three.iter().map(String::as_str).collect::<Vec<_>>(), "");
    assert!(!ok && stderr.contains("a shard of another study"), "{stderr}");
    // A shard missing, or given twice.
    let two = scratch("two");
    std::fs::create_dir_all(&two).unwrap();
    for i in [1, 3] {
        let name = format!("shard-{i}-of-3.csv");
        std::fs::copy(shards.join(&name), two.join(&name)).unwrap();
    }
    let (_, stderr, ok) = simulate(&other, &["--merge", two.to_str().unwrap()]);
    assert!(!ok && stderr.contains("shards [2] of 3 are missing"), "{stderr}");
    let first = shards.join("shard-1-of-3.csv");
    let (_, stderr, ok) = simulate(&other, &["--merge", dir, first.to_str().unwrap()]);
    assert!(!ok && stderr.contains("shard 1/3, but") && stderr.contains("shard-1-of-3.csv"), "{stderr}");
    // An edited row: a session under another index.
    let text = std::fs::read_to_string(&first).unwrap();
    let edited: String = text.replacen("\n0,greedy,0,", "\n3,greedy,0,", 1);
    assert_ne!(edited, text);
    std::fs::write(two.join("shard-1-of-3.csv"), edited).unwrap();
    std::fs::copy(shards.join("shard-2-of-3.csv"), two.join("shard-2-of-3.csv")).unwrap();
    let (_, stderr, ok) = simulate(&other, &["--merge", two.to_str().unwrap()]);
    assert!(
        !ok && stderr.contains("shard-1-of-3.csv") && stderr.contains("not the session its index names"),
        "{stderr}"
    );
    // A merge of a study past the size limits is refused before anything is allocated.
    let file = example("rock-collection.toml");
    let huge = [
        "simulate",
        file.to_str().unwrap(),
        "--k",
        "2",
        "--seeds",
        "100000000000",
        "--out",
        other.to_str().unwrap(),
        "--merge",
        dir,
    ];
    let (_, stderr, ok) = evoi(&huge, "");
    assert!(!ok && stderr.contains("at most") && !stderr.contains("panicked"), "{stderr}");
    // A bad shard argument, and a file in the way that is not a shard.
    let (_, stderr, ok) = simulate(&other, &["--shard", "4/3"]);
    assert!(!ok && stderr.contains("1 <= I <= N"), "{stderr}");
    std::fs::create_dir_all(&other).unwrap();
    std::fs::write(other.join("shard-1-of-2.csv"), "my own data\n").unwrap();
    let (_, stderr, ok) = simulate(&other, &["--shard", "1/2"]);
    assert!(!ok && stderr.contains("was not written by evoi simulate"), "{stderr}");
    assert_eq!(std::fs::read_to_string(other.join("shard-1-of-2.csv")).unwrap(), "my own data\n");
    for dir in [whole, shards, merged, other, two] {
        std::fs::remove_dir_all(dir).unwrap();
    }
}

/// A scratch folder with a link to the repository's `examples`, where the commands of
/// docs/CLUSTER.md run as written (from the repository's root), with `evoi` on the PATH.
fn cluster_dir(name: &str) -> (PathBuf, String) {
    let dir = scratch(name);
    std::fs::create_dir_all(&dir).unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    std::os::unix::fs::symlink(root.join("examples").canonicalize().unwrap(), dir.join("examples")).unwrap();
    let bin = Path::new(env!("CARGO_BIN_EXE_evoi")).parent().unwrap().to_path_buf();
    let path = std::env::join_paths(
        std::iter::once(bin).chain(std::env::split_paths(&std::env::var_os("PATH").unwrap_or_default())),
    )
    .unwrap();
    (dir, path.to_str().unwrap().to_string())
}

/// The `STUDY=(...)` line of a script, as bash words (they have no quotes).
fn study_of(text: &str) -> Vec<String> {
    let line = text.lines().find(|l| l.starts_with("STUDY=(")).expect("a STUDY line");
    line.trim_start_matches("STUDY=(").trim_end_matches(')').split_whitespace().map(String::from).collect()
}

fn bash(dir: &Path, path: &str, script: &str, env: &[(&str, &str)]) {
    let mut c = std::process::Command::new("bash");
    c.args(["-euo", "pipefail", "-c", script]).current_dir(dir).env("PATH", path);
    for (k, v) in env {
        c.env(k, v);
    }
    let out = c.output().unwrap();
    assert!(
        out.status.success(),
        "{script}\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// One unsharded run of `study` into `dir/one`, and each of its files compared with `merged`'s.
fn same_as_one_run(dir: &Path, path: &str, study: &[String], merged: &Path) {
    bash(dir, path, &format!("evoi simulate {} --out one", study.join(" ")), &[]);
    for name in FILES {
        let (a, b) =
            (std::fs::read(dir.join("one").join(name)).unwrap(), std::fs::read(merged.join(name)).unwrap());
        assert!(a == b, "{name}: the merged study differs from one run");
    }
}

#[test]
fn the_slurm_script_and_the_gnu_parallel_line_of_the_docs_merge_to_one_run() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    // The job array's script, run as Slurm would run its three tasks and then the merge.
    let script = root.join("examples/cluster/simulate.sbatch");
    let (dir, path) = cluster_dir("slurm");
    let sbatch = script.to_str().unwrap();
    for i in ["1", "2", "3"] {
        bash(
            &dir,
            &path,
            &format!("bash {sbatch}"),
            &[("SLURM_ARRAY_TASK_ID", i), ("SLURM_ARRAY_TASK_COUNT", "3")],
        );
    }
    bash(&dir, &path, &format!("bash {sbatch} merge"), &[]);
    let study = study_of(&std::fs::read_to_string(&script).unwrap());
    same_as_one_run(&dir, &path, &study, &dir.join("evoi-study/study"));
    std::fs::remove_dir_all(&dir).unwrap();

    // The GNU parallel lines of docs/CLUSTER.md, as written.
    let docs = std::fs::read_to_string(root.join("docs/CLUSTER.md")).unwrap();
    let block = docs.split("```sh\n").nth(2).and_then(|b| b.split("```").next()).expect("the parallel block");
    assert!(block.contains("parallel --will-cite"), "{block}");
    let parallel = std::env::var_os("EVOI_PARALLEL").map(PathBuf::from).or_else(|| {
        std::env::split_paths(&std::env::var_os("PATH").unwrap_or_default())
            .map(|d| d.join("parallel"))
            .find(|p| p.is_file())
    });
    let Some(parallel) = parallel else {
        assert!(
            std::env::var_os("CI").is_none(),
            "GNU parallel not found under CI (cargo xtask test fetches it)"
        );
        eprintln!(
            "SKIPPED the GNU parallel lines of docs/CLUSTER.md: GNU parallel not found (set EVOI_PARALLEL)"
        );
        return;
    };
    let (dir, path) = cluster_dir("parallel");
    let path = format!("{}:{path}", parallel.parent().unwrap().display());
    bash(&dir, &path, block, &[]);
    same_as_one_run(&dir, &path, &study_of(block), &dir.join("study"));
    std::fs::remove_dir_all(&dir).unwrap();
}
