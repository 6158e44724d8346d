//! The `evoi` command on the inputs of the second adversarial sweep (the numbered cases of "No
//! panic, round two"): each once a panic, an abort or gigabytes of memory, now a one-line error.

use std::process::{Command, Stdio};

use crate::common;

use common::evoi;

fn tabular() -> String {
    common::example("tabular.toml").display().to_string()
}

/// No panic and no Rust backtrace: a failure, with one line of error.
fn refused(stderr: &str) -> bool {
    !stderr.contains("panicked") && stderr.starts_with("Error: ") && stderr.trim_end().lines().count() == 1
}

#[test]
fn case_5_sampling_counts_past_the_limit_are_refused_before_any_allocation() {
    for method in ["sampling-18446744073709551615", "sampling-99999999999999", "sampling-pool-1000000000"] {
        // Refused as the argument is read (clap's error format), before anything runs.
        let (_, stderr, ok) = evoi(&["query", &tabular(), "--k", "2", "--method", method], b"");
        assert!(
            !ok && !stderr.contains("panicked") && stderr.contains("at most 100000"),
            "{method}: {stderr}"
        );
    }
    let (stdout, stderr, ok) = evoi(&["query", &tabular(), "--k", "2", "--method", "sampling-100000"], b"");
    assert!(ok, "the limit itself runs: {stderr}");
    assert!(stdout.contains("EVOI"), "{stdout}");
}

#[cfg(unix)]
#[test]
fn case_6_completions_to_a_full_disk_or_a_closed_pipe_are_errors_not_panics() {
    let full = std::fs::File::create("/dev/full").expect("/dev/full");
    let out = Command::new(env!("CARGO_BIN_EXE_evoi"))
        .args(["completions", "bash"])
        .stdout(full)
        .stderr(Stdio::piped())
        .output()
        .expect("evoi runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && refused(&stderr) && stderr.contains("No space left"), "{stderr}");
    // A reader that stops after one byte.
    let mut child = Command::new(env!("CARGO_BIN_EXE_evoi"))
        .args(["completions", "zsh"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("evoi runs");
    let mut stdout = child.stdout.take().expect("a pipe");
    let mut one = [0u8; 1];
    std::io::Read::read_exact(&mut stdout, &mut one).expect("a byte");
    drop(stdout);
    let out = child.wait_with_output().expect("evoi ends");
    let stderr = String::from_utf8_lossy(&out.stderr);
    // Written whole before the reader left (the script fits a pipe), or an error: never a panic.
    assert!(out.status.success() || (out.status.code() == Some(1) && refused(&stderr)), "{stderr}");
}

#[test]
fn case_7_study_sizes_past_the_limits_are_refused_before_anything_runs() {
    let dir = std::env::temp_dir().join(format!("evoi-round-two-{}", std::process::id()));
    let out = dir.to_str().expect("a UTF-8 path");
    for (flag, value, says) in [
        ("--seeds", "18446744073709551615", "at most 4294967296 sessions"),
        ("--rounds", "1000000", "rows: at most 10000000"),
        ("--threads", "100000", "1 to 1024 threads"),
    ] {
        let args = ["simulate", &tabular(), "--k", "2", "--methods", "greedy", flag, value, "--out", out];
        let (_, stderr, ok) = evoi(&args, b"");
        assert!(!ok && refused(&stderr) && stderr.contains(says), "{flag} {value}: {stderr}");
    }
    assert!(!dir.join("simulate.csv").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[cfg(unix)]
#[test]
fn case_9_endless_inputs_stop_at_their_limit() {
    let (_, stderr, ok) = evoi(&["query", "/dev/zero", "--k", "2"], b"");
    assert!(!ok && refused(&stderr) && stderr.contains("longer than 1073741824 bytes"), "{stderr}");
    let (_, stderr, ok) = evoi(&["elicit", &tabular(), "--k", "2", "--belief", "/dev/zero"], b"");
    assert!(!ok && refused(&stderr) && stderr.contains("longer than 1073741824 bytes"), "{stderr}");
    let (_, stderr, ok) = evoi(&["elicit", &tabular(), "--resume", "/dev/zero"], b"");
    assert!(!ok && refused(&stderr) && stderr.contains("longer than 1073741824 bytes"), "{stderr}");
}

#[test]
fn minor_numbers_in_errors_are_shown_in_their_shortest_form() {
    // Once 340 characters for -5e-324 (every digit of the decimal expansion).
    for (flag, says) in [
        ("--beta=-5e-324", "--beta -5e-324:"),
        ("--about-equal=-5e-324", "--about-equal -5e-324:"),
        ("--time-limit=-1e300", "--time-limit -1e300:"),
    ] {
        let (_, stderr, ok) = evoi(&["query", &tabular(), "--k", "2", flag], b"");
        assert!(!ok && refused(&stderr) && stderr.contains(says) && stderr.len() < 160, "{flag}: {stderr}");
    }
    let (_, stderr, ok) = evoi(&["elicit", &tabular(), "--k", "2", "--belief", "[-5e-324, 1]"], b"");
    assert!(!ok && refused(&stderr) && stderr.contains(": -5e-324 is not") && stderr.len() < 160, "{stderr}");
}

#[test]
fn minor_a_bidirectional_override_in_a_name_is_shown_escaped() {
    let text = std::fs::read_to_string(common::example("tabular.toml")).expect("the example");
    let renamed = text.replace("name = \"speed\"", "name = \"sp\u{202e}eed\"");
    assert_ne!(renamed, text, "the example names a candidate \"speed\"");
    let path = std::env::temp_dir().join(format!("evoi-bidi-{}.toml", std::process::id()));
    std::fs::write(&path, renamed).expect("a temporary file");
    let file = path.to_str().expect("a UTF-8 path");
    // In JSON the backslash is itself escaped.
    for (args, shown) in [
        (vec!["elicit", file, "--k", "2", "--rounds", "1"], r"sp\u{202e}eed"),
        (vec!["solve", file], r"sp\u{202e}eed"),
        (vec!["query", file, "--k", "2", "--format", "json"], r"sp\\u{202e}eed"),
    ] {
        let (stdout, stderr, ok) = evoi(&args, b"1\n");
        assert!(ok, "{args:?}: {stderr}");
        assert!(!stdout.contains('\u{202e}') && stdout.contains(shown), "{args:?}: {stdout}");
    }
    let _ = std::fs::remove_file(&path);
}
