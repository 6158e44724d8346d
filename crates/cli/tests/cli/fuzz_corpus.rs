//! Replays the fuzz corpora (`fuzz/corpus/`) through the fuzz targets' own checks, on stable
//! Rust: the smoke of the fuzzing that CI runs (the coverage-guided runs need `cargo fuzz`).

#[path = "../../../../fuzz/checks.rs"]
mod checks;

use std::path::PathBuf;

fn corpus(target: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/corpus").join(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    assert!(!files.is_empty(), "{} is empty", dir.display());
    files.into_iter().map(|p| (p.clone(), std::fs::read(&p).unwrap())).collect()
}

/// A fuzz target's name and its check.
type Target = (&'static str, fn(&[u8]));

#[test]
fn the_fuzz_corpora_pass_their_checks() {
    let targets: [Target; 5] = [
        ("domain_file", checks::domain_file),
        ("domain_file_json", checks::domain_file_json),
        ("answer", checks::answer),
        ("json_round_trip", checks::json_round_trip),
        ("serve_request", checks::serve_request),
    ];
    for (target, check) in targets {
        for (path, data) in corpus(target) {
            let result = std::panic::catch_unwind(|| check(&data));
            assert!(result.is_ok(), "{target}: {} fails its check", path.display());
        }
    }
}
