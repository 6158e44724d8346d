//! The `evoi` command on inputs an adversarial user tried (the numbered rows of the "No panic"
//! issue): transcripts that never replace what is not ours and keep every answered round, answer
//! lines of any bytes and length, finite thresholds, one-line errors, readable plans, and
//! EUS <= EPU in every output.

use std::io::{BufRead, BufReader, Read, Write};
use std::path::PathBuf;
use std::process::{Command, Stdio};

use crate::common;

use common::{evoi, evoi_env};

/// An example domain's path, as an argument.
fn example(name: &str) -> String {
    common::example(name).display().to_string()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("evoi-adversarial-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn row_5_a_transcript_never_replaces_a_device_or_fifo_and_writes_through_a_link() {
    let tabular = example("tabular.toml");
    let (stdout, stderr, ok) = evoi(&["elicit", &tabular, "--k", "2", "--transcript", "/dev/null"], b"2\n");
    assert!(!ok && stderr.contains("not a regular file") && !stdout.contains("Round"), "{stderr}");
    let fifo = scratch("fifo");
    let _ = std::fs::remove_file(&fifo);
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let (_, stderr, ok) =
        evoi(&["elicit", &tabular, "--k", "2", "--transcript", fifo.to_str().unwrap()], b"2\n");
    assert!(!ok && stderr.contains("not a regular file"), "{stderr}");
    assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo_like());
    // A file that is not a transcript is never replaced.
    let other = scratch("notes.txt");
    std::fs::write(&other, b"my notes").unwrap();
    let (stdout, stderr, ok) =
        evoi(&["elicit", &tabular, "--k", "2", "--transcript", other.to_str().unwrap()], b"2\n");
    assert!(!ok && stderr.contains("is not an evoi transcript") && !stdout.contains("Round"), "{stderr}");
    assert_eq!(std::fs::read(&other).unwrap(), b"my notes");
    // A link to a regular (empty) file: the file gets the transcript and the link stays a link.
    let target = scratch("target.json");
    let link = scratch("link.json");
    std::fs::write(&target, b"").unwrap();
    let _ = std::fs::remove_file(&link);
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let (_, stderr, ok) =
        evoi(&["elicit", &tabular, "--k", "2", "--transcript", link.to_str().unwrap()], b"2\n");
    assert!(ok, "{stderr}");
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
    let t: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&target).unwrap()).unwrap();
    assert_eq!(t["rounds"].as_array().unwrap().len(), 1);
}

trait FifoLike {
    fn is_fifo_like(&self) -> bool;
}

impl FifoLike for std::fs::FileType {
    fn is_fifo_like(&self) -> bool {
        std::os::unix::fs::FileTypeExt::is_fifo(self)
    }
}

#[test]
fn row_6_a_transcript_in_a_missing_directory_fails_before_the_first_question() {
    let (stdout, stderr, ok) = evoi(
        &["elicit", &example("tabular.toml"), "--k", "2", "--transcript", "/nonexistent/dir/t.json"],
        b"2\n",
    );
    assert!(!ok && stderr.contains("/nonexistent/dir") && !stdout.contains("Round"), "{stdout}\n{stderr}");
    assert!(!stderr.contains(".tmp-"), "the user's path is named, not a temporary file: {stderr}");
}

#[test]
fn rows_7_and_8_invalid_utf8_and_endless_lines_re_prompt() {
    let tabular = example("tabular.toml");
    let (stdout, stderr, ok) = evoi(&["elicit", &tabular, "--k", "2"], b"\xff\xfe\n2\n");
    assert!(ok, "{stderr}");
    assert!(
        stdout.contains("Please answer with a number from 1 to 2") && stdout.contains("Answer 2."),
        "{stdout}"
    );
    // Eight megabytes of zeros with no newline: one bounded re-prompt, then end of input.
    let zeros = vec![0u8; 8 << 20];
    let (stdout, stderr, ok) = evoi(&["elicit", &tabular, "--k", "2"], &zeros);
    assert!(ok, "{stderr}");
    let echo = stdout.lines().find(|l| l.contains("Please answer")).unwrap();
    assert!(echo.len() < 400 && echo.contains("..."), "the echo is cut: {} bytes", echo.len());
    assert!(stdout.contains("Stopped: the operator stopped."), "{stdout}");
}

#[test]
fn row_15_min_evoi_must_be_finite() {
    for bad in ["nan", "inf", "-inf"] {
        let flag = format!("--min-evoi={bad}");
        let (_, stderr, ok) = evoi(&["elicit", &example("tabular.toml"), "--k", "2", &flag], b"");
        assert!(!ok && stderr.contains("--min-evoi"), "{bad}: {stderr}");
    }
}

#[test]
fn row_17_errors_are_one_line_even_with_rust_backtrace_set() {
    let (_, stderr, ok) = evoi_env(&["solve", "/nonexistent.toml"], b"", &[("RUST_BACKTRACE", "1")]);
    assert!(!ok);
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(stderr.starts_with("Error: /nonexistent.toml"), "{stderr}");
}

#[test]
fn rows_20_and_21_plans_are_told_apart_and_numbered_as_the_user_numbered_states() {
    // Two start states; from the likelier one both plans take the same path (state 0 has one
    // action), and they differ only from state 1.
    let file = scratch("two-starts.toml");
    std::fs::write(
        &file,
        "[tabular]\nstates = 3\nactions = 2\nterminal = [2]\n\
         start_distribution = [{ state = 0, p = 0.75 }, { state = 1, p = 0.25 }]\n\
         criterion = \"finite-horizon\"\nhorizon = 3\n\
         transitions = [\n\
           { state = 0, action = 0, to = [{ state = 2, p = 1.0 }] },\n\
           { state = 0, action = 1, to = [{ state = 2, p = 1.0 }] },\n\
           { state = 1, action = 0, to = [{ state = 2, p = 1.0 }] },\n\
           { state = 1, action = 1, to = [{ state = 0, p = 1.0 }] },\n]\n\
         [[candidates]]\nname = \"a\"\npairs = [{ state = 1, action = 0, value = 1.0 }]\n\
         [[candidates]]\nname = \"b\"\npairs = [{ state = 1, action = 1, value = 1.0 }]\n",
    )
    .unwrap();
    let (stdout, stderr, ok) =
        evoi(&["query", file.to_str().unwrap(), "--k", "2", "--method", "optimal"], b"");
    assert!(ok, "{stderr}");
    assert!(
        stdout.contains("plan 1: states 0 -> 2") && stdout.contains("Plans 1 and 2 follow the same"),
        "{stdout}"
    );
    let (json, _, ok) =
        evoi(&["query", file.to_str().unwrap(), "--k", "2", "--method", "optimal", "--format", "json"], b"");
    assert!(ok);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    for option in v["options"].as_array().unwrap() {
        assert!(option["states"].as_array().unwrap().iter().all(|s| s.as_u64().unwrap() < 3), "{option}");
    }
}

#[test]
fn row_22_eus_never_exceeds_epu_in_the_output() {
    for k in ["2", "3", "4"] {
        let (json, stderr, ok) = evoi(
            &["query", &example("driving.toml"), "--k", k, "--method", "optimal", "--format", "json"],
            b"",
        );
        assert!(ok, "{stderr}");
        let v: serde_json::Value = serde_json::from_str(&json).unwrap();
        assert!(v["eus"].as_f64().unwrap() <= v["epu"].as_f64().unwrap(), "k = {k}: {json}");
    }
}

/// Sends SIGINT to the elicitation after it printed round 3's question: the transcript holds
/// rounds 1 and 2, as answered, and `--resume` from it ends where an uninterrupted session ends.
#[test]
fn an_interrupted_elicitation_keeps_every_answered_round() {
    let transcript = scratch("interrupted.json");
    let _ = std::fs::remove_file(&transcript);
    let mut child = Command::new(env!("CARGO_BIN_EXE_evoi"))
        .args(["elicit", &example("rock-collection.toml"), "--k", "2", "--method", "greedy", "--rounds", "5"])
        .args(["--min-evoi", "-1", "--transcript", transcript.to_str().unwrap()])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut input = child.stdin.take().unwrap();
    let mut output = BufReader::new(child.stdout.take().unwrap());
    let mut seen = String::new();
    let mut answered = 0;
    while answered < 3 {
        let mut chunk = vec![0u8; 1];
        if output.read(&mut chunk).unwrap() == 0 {
            break;
        }
        seen.push(chunk[0] as char);
        if seen.ends_with("or q to stop): ") {
            answered += 1;
            if answered < 3 {
                input.write_all(b"1\n").unwrap();
                input.flush().unwrap();
            }
        }
    }
    assert_eq!(answered, 3, "three questions were asked:\n{seen}");
    // The rounds answered are on disk while the third question waits.
    let before: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&transcript).unwrap()).unwrap();
    assert_eq!(before["rounds"].as_array().unwrap().len(), 2, "{before}");
    assert!(Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap().success());
    // A process started with SIGINT ignored (as background jobs of a shell are) does not stop:
    // then it is killed outright, as a crash would end it.
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(3);
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if std::time::Instant::now() > deadline {
            child.kill().unwrap();
            break child.wait().unwrap();
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    assert!(!status.success(), "it was interrupted");
    let _ = output.fill_buf();
    let t: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&transcript).unwrap()).unwrap();
    let rounds = t["rounds"].as_array().unwrap();
    assert_eq!(rounds.len(), 2, "{t}");
    assert_eq!(rounds[1]["answer"], 1);
    assert!(t["status"].as_str().unwrap().contains("in progress"));
    // Resumed from what the interruption left, it ends where an uninterrupted session ends.
    let rock = example("rock-collection.toml");
    let args =
        ["elicit", rock.as_str(), "--k", "2", "--method", "greedy", "--rounds", "5", "--min-evoi", "-1"];
    let whole = scratch("uninterrupted.json");
    let _ = std::fs::remove_file(&whole);
    let (_, stderr, ok) =
        evoi(&[&args[..], &["--transcript", whole.to_str().unwrap()]].concat(), b"1\n1\n1\n1\n1\n");
    assert!(ok, "{stderr}");
    let (stdout, stderr, ok) =
        evoi(&[&args[..], &["--resume", transcript.to_str().unwrap()]].concat(), b"1\n1\n1\n");
    assert!(ok && stdout.contains("Resumed after 2 answered rounds."), "{stderr}{stdout}");
    let read = |p: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    let (a, b) = (read(&whole), read(&transcript));
    assert_eq!(a["final_belief"], b["final_belief"]);
    let posteriors = |t: &serde_json::Value| -> Vec<serde_json::Value> {
        t["rounds"].as_array().unwrap().iter().map(|r| r["posterior"].clone()).collect()
    };
    assert_eq!(posteriors(&a), posteriors(&b));
    assert_eq!(a["stopped"], b["stopped"]);
}

#[test]
fn row_9_the_tabular_example_scaled_by_1e_minus_12_scales_its_results() {
    let text = std::fs::read_to_string(example("tabular.toml")).unwrap();
    let scaled = text
        .replace("state_rewards = [0.0, 0.2, 1.0, 0.0]", "state_rewards = [0.0, 0.2e-12, 1.0e-12, 0.0]")
        .replace("state_rewards = [0.0, 1.0, -1.0, 0.0]", "state_rewards = [0.0, 1.0e-12, -1.0e-12, 0.0]")
        .replace("value = -0.5", "value = -0.5e-12");
    assert_ne!(scaled, text);
    let file = scratch("scaled.toml");
    std::fs::write(&file, scaled).unwrap();
    for method in ["optimal", "greedy", "best-known"] {
        let (json, stderr, ok) =
            evoi(&["query", file.to_str().unwrap(), "--k", "2", "--method", method, "--format", "json"], b"");
        assert!(ok, "{stderr}");
        let v: serde_json::Value = serde_json::from_str(&json).unwrap();
        let options = v["options"].as_array().unwrap();
        assert_eq!(options.len(), 2, "{method}");
        assert_ne!(options[0]["states"], options[1]["states"], "{method}: two different plans");
        let ratio = v["evoi"].as_f64().unwrap() / 1e-12;
        assert!((ratio - 0.525).abs() <= 1e-9, "{method}: EVOI / scale = {ratio}");
    }
}
