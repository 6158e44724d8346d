//! `--shard I/N` and `--merge`: a quick run of a paper figure (7) and the scaling figure in three
//! shards, merged, gives the files of one unsharded run (every column but the timings), made of
//! the shards' rows byte for byte; a merge refuses a missing shard, a shard given twice, a
//! shard of another seed and its own output among the shards, touching nothing when it fails;
//! a shard refuses a folder holding other units' rows.

use std::path::Path;

use evoi_reproduce::output::compare_ignoring_timings;

const FIGURES: [&str; 3] = ["--quick", "--figures", "7,scale"];

fn lines(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path).unwrap().lines().skip(1).map(String::from).collect()
}

fn merge_fails(out: &Path, dirs: &[&Path], extra: &[&str]) -> String {
    let mut argv = vec!["t", "--out", out.to_str().unwrap()];
    argv.extend_from_slice(&FIGURES);
    argv.extend_from_slice(extra);
    argv.push("--merge");
    argv.extend(dirs.iter().map(|d| d.to_str().unwrap()));
    let cli = <super::Cli as clap::Parser>::parse_from(argv);
    format!("{:#}", evoi_reproduce::run(cli.args, &super::root()).unwrap_err())
}

#[test]
fn three_shards_merge_to_the_files_of_one_run() {
    let base = std::env::temp_dir().join(format!("evoi-reproduce-shards-{}", std::process::id()));
    let one = base.join("one");
    super::reproduce(&one, &FIGURES);
    let shards: Vec<_> = (1..=3).map(|i| base.join(format!("shard-{i}"))).collect();
    for (i, dir) in shards.iter().enumerate() {
        let shard = format!("{}/3", i + 1);
        super::reproduce(dir, &[&FIGURES[..], &["--shard", &shard]].concat());
        assert!(!dir.join("fig7_summary.csv").exists(), "a shard writes no summary");
    }
    let merged = base.join("merged");
    let dirs: Vec<&str> = shards.iter().map(|d| d.to_str().unwrap()).collect();
    super::reproduce(&merged, &[&FIGURES[..], &["--merge"], &dirs[..]].concat());
    for stem in ["fig7", "scale"] {
        for file in [format!("{stem}_raw.csv"), format!("{stem}_summary.csv")] {
            let diff = compare_ignoring_timings(&one.join(&file), &merged.join(&file)).unwrap();
            assert_eq!(diff, None, "{file}: the merged shards and one run differ");
        }
        // The merged rows are the shards' rows, timings included: nothing was recomputed, and
        // the shards split the rows between them.
        let raw = format!("{stem}_raw.csv");
        let mut from_shards: Vec<String> = shards.iter().flat_map(|d| lines(&d.join(&raw))).collect();
        from_shards.sort();
        let mut rows = lines(&merged.join(&raw));
        rows.sort();
        assert_eq!(rows, from_shards, "{raw}");
        assert!(shards.iter().all(|d| !lines(&d.join(&raw)).is_empty()), "{raw}: a shard without rows");
    }
    for name in ["fig7.svg", "scale.svg", "claims.md", "scale_claims.md"] {
        assert!(merged.join(name).exists(), "{name}");
    }
    let other = base.join("other");
    let message = merge_fails(&other, &[&shards[0], &shards[2]], &[]);
    assert!(message.contains("in none of the shards"), "{message}");
    // A merge that fails touches nothing in --out: the run there keeps every file.
    let before = std::fs::read(merged.join("fig7_raw.csv")).unwrap();
    let message = merge_fails(&merged, &[&shards[0], &shards[2]], &[]);
    assert!(message.contains("in none of the shards"), "{message}");
    assert_eq!(std::fs::read(merged.join("fig7_raw.csv")).unwrap(), before);
    let message = merge_fails(&shards[0], &[&shards[0], &shards[1], &shards[2]], &[]);
    assert!(message.contains("is also --out"), "{message}");
    // A shard into the folder of an unsharded run would drop its other rows: refused.
    let mut argv = vec!["t", "--out", one.to_str().unwrap()];
    argv.extend_from_slice(&FIGURES);
    argv.extend_from_slice(&["--shard", "1/3"]);
    let cli = <super::Cli as clap::Parser>::parse_from(argv);
    let message = format!("{:#}", evoi_reproduce::run(cli.args, &super::root()).unwrap_err());
    assert!(message.contains("holds rows of other units"), "{message}");
    assert!(one.join("fig7_summary.csv").exists());
    let message = merge_fails(&other, &[&shards[0], &shards[1], &shards[2], &shards[1]], &[]);
    assert!(message.contains("is in two shards"), "{message}");
    let message = merge_fails(&other, &[&shards[0], &shards[1], &shards[2]], &["--seed", "7"]);
    assert!(message.contains("not a shard of this run") && message.contains("--seed 2017"), "{message}");
    std::fs::remove_dir_all(&base).unwrap();
}
