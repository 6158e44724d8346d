//! `evoi elicit`'s answers against the library: `=` gives the session's no-preference
//! posterior, `u` restores the earlier belief exactly and asks its question again, `?` prints
//! the library's values, and `--resume` after a session that stopped part way continues to the
//! same final belief as an uninterrupted one. `--belief` starts from a given belief.

use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Stdio};

use evoi_domain_file::load;
use evoi_methods::{Method, MethodOptions, Settings};
use evoi_query::Belief;
use evoi_session::{Reply, Session, SessionSettings};

use crate::common;

use common::{evoi, example, floats};

fn scratch(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("evoi-answers-{}-{name}", std::process::id()))
}

fn read_json(path: &PathBuf) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

const FRACTION: f64 = 0.3;

/// The library's session with the CLI's settings for `--method greedy --k 2 --seed 0
/// --about-equal 0.3`.
fn library_session(domain: &evoi_domain::Domain, start: Belief) -> Session<'_> {
    let settings = SessionSettings {
        k: 2,
        seed: 0,
        options: Settings { about_equal: Some(FRACTION), ..Settings::default() },
        ..SessionSettings::with_method(Method::Greedy)
    };
    Session::new(domain, settings, start).unwrap()
}

const ARGS: [&str; 9] = ["--k", "2", "--method", "greedy", "--seed", "0", "--about-equal", "0.3", "--rounds"];

#[test]
fn about_equal_and_values_answer_as_the_library_does() {
    let file = example("rock-collection.toml");
    let domain = load(&file).unwrap();
    let transcript = scratch("answers.json");
    let mut args = vec!["elicit", file.to_str().unwrap()];
    args.extend(ARGS);
    args.extend(["3", "--transcript", transcript.to_str().unwrap()]);
    let (stdout, stderr, ok) = evoi(&args, "?\n=\nq\n");
    assert!(ok, "{stderr}");
    let mut lib = library_session(&domain, domain.model().prior().clone());
    lib.advance().unwrap();
    let q1 = lib.question().unwrap().clone();
    // `?` prints each candidate's value of each option, as the library computes them.
    assert!(stdout.contains("How each candidate with weight rates each option"), "{stdout}");
    for (r, name) in domain.candidate_names().iter().enumerate() {
        let row: String = q1.scores[r].iter().map(|v| format!("  {v:>10.4}")).collect();
        assert!(
            stdout.lines().any(|l| l.starts_with(&format!("  {name}")) && l.ends_with(&row)),
            "{name}{row}\n{stdout}"
        );
    }
    // "About equal" through the no-preference response: here only one candidate would say it.
    lib.answer(Reply::NoPreference).unwrap();
    let round = lib.rounds()[0].clone();
    assert!(round.informative);
    let t = read_json(&transcript);
    std::fs::remove_file(&transcript).unwrap();
    assert_eq!(t["schema"], "evoi-transcript/2");
    let rounds = t["rounds"].as_array().unwrap();
    assert_eq!(rounds.len(), 1, "{t}");
    assert_eq!(rounds[0]["answer"], "=");
    assert_eq!(floats(&rounds[0]["posterior"]), round.after.probabilities());
    assert_eq!(floats(&t["final_belief"]), lib.belief().probabilities());
}

#[test]
fn undo_restores_the_belief_and_asks_again() {
    let file = example("rock-collection.toml");
    let domain = load(&file).unwrap();
    let transcript = scratch("undo.json");
    let mut args = vec!["elicit", file.to_str().unwrap()];
    args.extend(ARGS);
    args.extend(["3", "--transcript", transcript.to_str().unwrap()]);
    // Answer 1, take it back at the next question, answer 2, then the input ends.
    let (stdout, stderr, ok) = evoi(&args, "1\nu\n2\n");
    assert!(ok, "{stderr}");
    assert!(stdout.contains("Took back the answer of round 1; its question again:"), "{stdout}");
    let mut lib = library_session(&domain, domain.model().prior().clone());
    lib.advance().unwrap();
    lib.answer(Reply::Option(1)).unwrap();
    let t = read_json(&transcript);
    std::fs::remove_file(&transcript).unwrap();
    let rounds = t["rounds"].as_array().unwrap();
    // The undone answer left no trace.
    assert_eq!(rounds.len(), 1, "{t}");
    assert_eq!(rounds[0]["answer"], 2);
    assert_eq!(floats(&rounds[0]["before"]), domain.model().prior().probabilities());
    assert_eq!(floats(&rounds[0]["posterior"]), lib.belief().probabilities());
}

#[test]
fn a_resumed_session_ends_where_an_uninterrupted_one_does() {
    let file = example("rock-collection.toml");
    let (whole, part) = (scratch("whole.json"), scratch("part.json"));
    let run = |transcript: &PathBuf, extra: &[&str], stdin: &str| {
        let mut args = vec!["elicit", file.to_str().unwrap()];
        args.extend(ARGS);
        args.extend(["4", "--transcript", transcript.to_str().unwrap()]);
        args.extend_from_slice(extra);
        let (stdout, stderr, ok) = evoi(&args, stdin);
        assert!(ok, "{stderr}\n{stdout}");
        stdout
    };
    run(&whole, &[], "1\n2\n1\n2\n");
    // Stopped after two answers (the end of input), then resumed from the transcript alone.
    run(&part, &[], "1\n2\n");
    assert_eq!(read_json(&part)["rounds"].as_array().unwrap().len(), 2);
    let resumed = run(&part, &["--resume", part.to_str().unwrap()], "1\n2\n");
    assert!(resumed.contains("Resumed after 2 answered rounds."), "{resumed}");
    let (a, b) = (read_json(&whole), read_json(&part));
    assert_eq!(b["rounds"].as_array().unwrap().len(), a["rounds"].as_array().unwrap().len());
    assert_eq!(floats(&a["final_belief"]), floats(&b["final_belief"]));
    for (x, y) in a["rounds"].as_array().unwrap().iter().zip(b["rounds"].as_array().unwrap()) {
        assert_eq!(x["query"]["evoi"], y["query"]["evoi"]);
        assert_eq!(x["posterior"], y["posterior"]);
    }
    // A flag that contradicts the transcript is refused, naming both values; --resume alone
    // continues it with the transcript's settings.
    let args = ["elicit", file.to_str().unwrap(), "--k", "3", "--resume", part.to_str().unwrap()];
    let (_, stderr, ok) = evoi(&args, "");
    assert!(
        !ok && stderr.contains("--k 3 contradicts the transcript, which was made with --k 2"),
        "{stderr}"
    );
    let (stdout, stderr, ok) =
        evoi(&["elicit", file.to_str().unwrap(), "--resume", part.to_str().unwrap()], "");
    let n = b["rounds"].as_array().unwrap().len();
    assert!(ok && stdout.contains(&format!("Resumed after {n} answered rounds.")), "{stderr}{stdout}");
    assert_eq!(read_json(&part)["settings"]["k"], 2);
    std::fs::remove_file(&whole).unwrap();
    std::fs::remove_file(&part).unwrap();
}

#[test]
fn a_given_belief_is_the_start() {
    let file = example("rock-collection.toml");
    let domain = load(&file).unwrap();
    let n = domain.model().num_candidates();
    let transcript = scratch("belief.json");
    let weights: Vec<String> = (0..n).map(|r| if r < 2 { "1".into() } else { "0".into() }).collect();
    let belief = format!("[{}]", weights.join(", "));
    let mut args = vec!["elicit", file.to_str().unwrap()];
    args.extend(ARGS);
    args.extend(["1", "--belief", &belief, "--transcript", transcript.to_str().unwrap()]);
    let (stdout, stderr, ok) = evoi(&args, "1\n");
    assert!(ok, "{stderr}");
    let t = read_json(&transcript);
    std::fs::remove_file(&transcript).unwrap();
    let start = floats(&t["start_belief"]);
    assert_eq!(start[..2], [0.5, 0.5]);
    assert!(start[2..].iter().all(|&p| p == 0.0));
    let mut lib = library_session(&domain, Belief::new(start).unwrap());
    lib.advance().unwrap();
    lib.answer(Reply::Option(0)).unwrap();
    assert_eq!(floats(&t["final_belief"]), lib.belief().probabilities(), "{stdout}");
    let (_, stderr, ok) = evoi(&["elicit", file.to_str().unwrap(), "--k", "2", "--belief", "[1, 2]"], "");
    assert!(!ok && stderr.contains(&format!("2 weights given for {n} candidates")), "{stderr}");
}

#[test]
fn solve_reads_standard_input_and_writes_json() {
    let file = example("tabular.toml");
    let text = std::fs::read_to_string(&file).unwrap();
    let (stdout, stderr, ok) = evoi(&["solve", "-", "--format", "json"], &text);
    assert!(ok, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let domain = load(&file).unwrap();
    let plan = domain.model().optimal_for(domain.model().prior()).unwrap().policy;
    let values = domain.model().values(&plan).unwrap();
    assert_eq!(v["schema"], "evoi-solve/1");
    assert_eq!(v["value"].as_f64().unwrap(), domain.model().prior_value().unwrap());
    let got: Vec<f64> =
        v["candidates"].as_array().unwrap().iter().map(|c| c["value"].as_f64().unwrap()).collect();
    assert_eq!(got, values);
    assert_eq!(v["policy"].as_array().unwrap().len(), domain.model().mdp().num_states());
    // The same through a file path, as text.
    let (text_out, _, ok) = evoi(&["solve", file.to_str().unwrap()], "");
    assert!(ok && text_out.contains("The policy optimal under the prior"), "{text_out}");
    // A person cannot answer on the standard input that carries the file.
    let (_, stderr, ok) = evoi(&["elicit", "-", "--k", "2"], &text);
    assert!(!ok && stderr.contains("a person cannot answer there"), "{stderr}");
}

#[test]
fn drawings_have_a_legend_terminal_marks_steps_and_fit_the_width() {
    let file = example("rock-collection.toml");
    for (width, rows) in [(80usize, 1), (200, 1), (30, 2)] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_evoi"))
            .args(["elicit", file.to_str().unwrap(), "--k", "4", "--method", "greedy", "--rounds", "1"])
            .env("COLUMNS", width.to_string())
            .env_remove("NO_COLOR")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        child.stdin.take().unwrap().write_all(b"1\n").unwrap();
        let out = child.wait_with_output().unwrap();
        let stdout = String::from_utf8(out.stdout).unwrap();
        assert!(out.status.success(), "{stdout}");
        // Not a terminal: no colour codes.
        assert!(!stdout.contains('\u{1b}'), "{stdout}");
        let grid: Vec<&str> = stdout.lines().filter(|l| l.starts_with('|')).collect();
        assert!(grid.iter().all(|l| l.chars().count() <= width), "width {width}:\n{stdout}");
        // 4 panels of 11 columns: one row at 200 and at 80 (4 x 14 - 3 = 53), two at 30.
        let titles = stdout.lines().filter(|l| l.starts_with("plan ")).count();
        assert_eq!(titles, rows, "{stdout}");
        assert!(stdout.lines().all(|l| !l.starts_with("Legend") || l.chars().count() <= width), "{stdout}");
        // The start row, then steps 1 and 2 in the rows above it.
        let start = grid.iter().position(|l| l.contains('S')).unwrap();
        assert!(grid[start - 1].contains('1') && grid[start - 2].contains('2'), "{stdout}");
        let legend = if width >= 80 { "Legend: S start; # the episode ends there;" } else { "Legend:" };
        assert!(stdout.contains(legend), "{stdout}");
        // The top row is terminal; the steps 1, 2, 3 leave the start in order.
        assert!(grid[0].contains('#'), "{stdout}");
        assert!(stdout.contains("Which plan would you rather the robot follow?"));
    }
    let coloured = evoi_cli::colourise("title + -\n|S 1 + - #|\n");
    assert!(coloured.starts_with("title + -\n"), "only grid rows are coloured");
    assert!(coloured.contains("\u{1b}[1;36m1\u{1b}[0m") && coloured.contains("\u{1b}[32m+\u{1b}[0m"));
    let entries: Vec<String> = evoi_cli::LEGEND.iter().map(|e| e.to_string()).collect();
    assert!(evoi_cli::legend(&entries, 40).lines().all(|l| l.chars().count() <= 40));
}

#[test]
fn show_rewards_draws_each_named_feature() {
    let (stdout, stderr, ok) = evoi(
        &["elicit", example("custom-world.toml").to_str().unwrap(), "--k", "2", "--show-rewards"],
        "q\n",
    );
    assert!(ok, "{stderr}");
    let domain = load(&example("custom-world.toml")).unwrap();
    assert!(stdout.starts_with("What the rewards mark:\n"), "{stdout}");
    let titles = stdout.lines().nth(1).unwrap();
    for f in domain.features() {
        assert!(titles.contains(&f.name), "{}: {titles}", f.name);
    }
    let marks: usize = stdout.lines().skip(2).take(5).map(|l| l.matches('x').count()).sum();
    assert_eq!(marks, domain.features().iter().map(|f| f.cells.len()).sum::<usize>(), "{stdout}");
}

#[test]
fn trajectory_queries_on_a_tabular_model_count_differing_steps() {
    let file = example("tabular.toml");
    let domain = load(&file).unwrap();
    let args = ["query", file.to_str().unwrap(), "--k", "2", "--method", "query-projection", "--length", "1"];
    let (stdout, stderr, ok) = evoi(&[&args[..], &["--format", "json"]].concat(), "");
    assert!(ok, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let options =
        MethodOptions { length: std::num::NonZeroUsize::new(1).unwrap(), ..MethodOptions::default() };
    let runner = evoi_methods::Runner::new(domain.model(), Some(&evoi_mdp::DiscreteDistance), options);
    let r = runner.run(Method::QueryProjection, domain.model().prior(), 2, 0).unwrap();
    assert_eq!(v["kind"], "trajectory");
    assert_eq!(v["evoi"].as_f64().unwrap(), r.evoi);
    let (text, _, ok) = evoi(&args, "");
    assert!(ok && text.contains("Each option starts at state 0 and visits:"), "{text}");
    use evoi_mdp::{StateDistance, StateId};
    let d = evoi_mdp::DiscreteDistance;
    assert_eq!(
        (d.distance(StateId::new(2), StateId::new(2)), d.distance(StateId::new(1), StateId::new(3))),
        (0.0, 1.0)
    );
}

#[test]
fn completions_cover_every_command() {
    for shell in ["bash", "zsh", "fish"] {
        let (stdout, stderr, ok) = evoi(&["completions", shell], "");
        assert!(ok, "{stderr}");
        for word in ["elicit", "query", "solve", "about-equal", "resume"] {
            assert!(stdout.contains(word), "{shell}: {word}");
        }
    }
    let (_, stderr, ok) = evoi(&["completions", "tcsh"], "");
    assert!(!ok && stderr.contains("tcsh"), "{stderr}");
}

#[test]
fn simulate_is_thread_independent_and_starts_at_the_prior_plans_regret() {
    let file = example("rock-collection.toml");
    let (one, two) = (scratch("sim-one"), scratch("sim-two"));
    let args = |out: &PathBuf, threads: &str| -> Vec<String> {
        [
            "simulate",
            file.to_str().unwrap(),
            "--k",
            "2",
            "--methods",
            "greedy,random",
            "--seeds",
            "3",
            "--rounds",
            "3",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain(
            ["--beta", "2", "--threads", threads, "--out", out.to_str().unwrap()]
                .iter()
                .map(|s| s.to_string()),
        )
        .collect()
    };
    for (out, threads) in [(&one, "1"), (&two, "2")] {
        let a = args(out, threads);
        let (stdout, stderr, ok) = evoi(&a.iter().map(String::as_str).collect::<Vec<_>>(), "");
        assert!(ok && stdout.contains("after 3") && stdout.contains("15 sessions"), "{stderr}{stdout}");
    }
    let csv = std::fs::read_to_string(one.join("simulate.csv")).unwrap();
    for name in ["simulate.csv", "simulate-summary.csv", "simulate-paired.csv", "simulate.svg"] {
        let text = std::fs::read_to_string(one.join(name)).unwrap();
        assert_eq!(text, std::fs::read_to_string(two.join(name)).unwrap(), "{name}: 1 and 2 threads");
    }
    // 2 methods x 5 candidates x 3 seeds x (1 + 3 rounds).
    assert_eq!(csv.lines().count(), 1 + 2 * 5 * 3 * 4);
    let domain = load(&file).unwrap();
    for line in csv.lines().skip(1).filter(|l| l.split(',').nth(3) == Some("0")) {
        let f: Vec<&str> = line.split(',').collect();
        let truth: usize = f[1].parse().unwrap();
        let expected = domain.model().regret(domain.model().prior(), truth).unwrap();
        assert_eq!(f[4], format!("{expected:.9}"), "{line}");
    }
    // Files that are not ours are never replaced.
    std::fs::write(one.join("simulate.csv"), "my own data\n").unwrap();
    let a = args(&one, "1");
    let (_, stderr, ok) = evoi(&a.iter().map(String::as_str).collect::<Vec<_>>(), "");
    assert!(!ok && stderr.contains("was not written by evoi simulate"), "{stderr}");
    assert_eq!(std::fs::read_to_string(one.join("simulate.csv")).unwrap(), "my own data\n");
    std::fs::remove_dir_all(&one).unwrap();
    std::fs::remove_dir_all(&two).unwrap();
}

#[test]
fn a_resumed_simulated_operator_answers_as_an_uninterrupted_one() {
    let file = example("rock-collection.toml");
    let (whole, part) = (scratch("sim-whole.json"), scratch("sim-part.json"));
    let run = |transcript: &PathBuf, rounds: &str, extra: &[&str]| {
        let mut args =
            vec!["elicit", file.to_str().unwrap(), "--k", "3", "--method", "random", "--seed", "5"];
        args.extend(["--operator", "candidate:2", "--beta", "0.5", "--min-evoi", "-1", "--rounds", rounds]);
        args.extend(["--transcript", transcript.to_str().unwrap()]);
        args.extend_from_slice(extra);
        let (stdout, stderr, ok) = evoi(&args, "");
        assert!(ok, "{stderr}\n{stdout}");
    };
    run(&whole, "5", &[]);
    run(&part, "2", &[]);
    run(&part, "5", &["--resume", part.to_str().unwrap()]);
    let answers = |t: &serde_json::Value| -> Vec<serde_json::Value> {
        t["rounds"].as_array().unwrap().iter().map(|r| r["answer"].clone()).collect()
    };
    let (a, b) = (read_json(&whole), read_json(&part));
    assert_eq!(answers(&a).len(), 5);
    assert_eq!(answers(&a), answers(&b));
    assert_eq!(a["final_belief"], b["final_belief"]);
    std::fs::remove_file(&whole).unwrap();
    std::fs::remove_file(&part).unwrap();
}

#[test]
fn resume_refuses_a_transcript_of_another_session_or_a_tampered_one() {
    let file = example("rock-collection.toml");
    let saved = scratch("tamper.json");
    let mut args = vec!["elicit", file.to_str().unwrap()];
    args.extend(ARGS);
    args.extend(["3", "--transcript", saved.to_str().unwrap()]);
    let (_, stderr, ok) = evoi(&args, "1\n2\n");
    assert!(ok, "{stderr}");
    let resume = |domain: &str, extra: &[&str]| {
        let mut args = vec!["elicit", domain];
        args.extend(ARGS);
        args.extend(["3", "--resume", saved.to_str().unwrap()]);
        args.extend_from_slice(extra);
        evoi(&args, "")
    };
    // Another domain with as many candidates.
    let driving = example("driving.toml");
    let (_, stderr, ok) = resume(driving.to_str().unwrap(), &[]);
    assert!(!ok && stderr.contains("made on another model"), "{stderr}");
    // The same file with noisier moves: the same candidates, another model.
    let noisy = scratch("tamper-noisy.toml");
    let text = std::fs::read_to_string(&file).unwrap();
    assert!(text.contains("noise = 0.05"));
    std::fs::write(&noisy, text.replace("noise = 0.05", "noise = 0.3")).unwrap();
    let (_, stderr, ok) = resume(noisy.to_str().unwrap(), &[]);
    assert!(
        !ok && stderr.contains("made on another model: its model's fingerprint is")
            && stderr.contains("other transitions, rewards or prior"),
        "{stderr}"
    );
    std::fs::remove_file(&noisy).unwrap();
    // Other settings.
    let (_, stderr, ok) = resume(file.to_str().unwrap(), &["--beta", "2"]);
    assert!(
        !ok && stderr.contains("--beta 2 contradicts the transcript, which was made with --beta none"),
        "{stderr}"
    );
    let (_, stderr, ok) = resume(file.to_str().unwrap(), &["--belief", "[1, 1, 1, 1, 1]"]);
    assert!(!ok && stderr.contains("give one of them"), "{stderr}");
    // A posterior edited by hand, and an answer out of range.
    let original = std::fs::read_to_string(&saved).unwrap();
    let mut t: serde_json::Value = serde_json::from_str(&original).unwrap();
    t["rounds"][0]["posterior"] = serde_json::json!([1.0, 0.0, 0.0, 0.0, 0.0]);
    t["rounds"][1]["before"] = serde_json::json!([1.0, 0.0, 0.0, 0.0, 0.0]);
    std::fs::write(&saved, serde_json::to_string(&t).unwrap()).unwrap();
    let (_, stderr, ok) = resume(file.to_str().unwrap(), &[]);
    assert!(
        !ok && stderr.contains("round 1 of the transcript: the posterior is not Bayes' rule"),
        "{stderr}"
    );
    let mut t: serde_json::Value = serde_json::from_str(&original).unwrap();
    t["rounds"][1]["answer"] = serde_json::json!(9);
    std::fs::write(&saved, serde_json::to_string(&t).unwrap()).unwrap();
    let (_, stderr, ok) = resume(file.to_str().unwrap(), &[]);
    assert!(!ok && stderr.contains("round 2 of the transcript: answer"), "{stderr}");
    // Without its fingerprint (as written before it was recorded), it resumes on the names.
    let mut t: serde_json::Value = serde_json::from_str(&original).unwrap();
    assert!(t["model_digest"].as_str().is_some_and(|d| d.len() == 16), "{t}");
    t.as_object_mut().unwrap().remove("model_digest");
    std::fs::write(&saved, serde_json::to_string(&t).unwrap()).unwrap();
    let (stdout, stderr, ok) = resume(file.to_str().unwrap(), &[]);
    assert!(ok && stdout.contains("Resumed after 2 answered rounds."), "{stderr}{stdout}");
    // Untouched, it resumes.
    std::fs::write(&saved, &original).unwrap();
    let (stdout, stderr, ok) = resume(file.to_str().unwrap(), &[]);
    assert!(ok && stdout.contains("Resumed after 2 answered rounds."), "{stderr}{stdout}");
    std::fs::remove_file(&saved).unwrap();
}

#[test]
fn a_new_session_does_not_replace_answered_rounds_without_overwrite() {
    let file = example("rock-collection.toml");
    let saved = scratch("overwrite.json");
    let run = |extra: &[&str]| {
        let mut args = vec!["elicit", file.to_str().unwrap()];
        args.extend(ARGS);
        args.extend(["1", "--transcript", saved.to_str().unwrap()]);
        args.extend_from_slice(extra);
        evoi(&args, "1\n")
    };
    let (_, stderr, ok) = run(&[]);
    assert!(ok, "{stderr}");
    let first = std::fs::read_to_string(&saved).unwrap();
    assert_eq!(read_json(&saved)["rounds"].as_array().unwrap().len(), 1);
    // The same command again, without --resume: refused before any question, file untouched.
    let (stdout, stderr, ok) = run(&[]);
    assert!(
        !ok && stderr.contains("holds another session's transcript with 1 answered round(s)")
            && stderr.contains("--overwrite"),
        "{stderr}"
    );
    assert!(!stdout.contains("Option 1"), "{stdout}");
    assert_eq!(std::fs::read_to_string(&saved).unwrap(), first);
    // Resuming it continues it in place; --overwrite replaces it.
    let mut args =
        vec!["elicit", file.to_str().unwrap(), "--resume", saved.to_str().unwrap(), "--rounds", "3"];
    args.extend(["--transcript", saved.to_str().unwrap()]);
    let (_, stderr, ok) = evoi(&args, "2\n");
    assert!(ok, "{stderr}");
    assert_eq!(read_json(&saved)["rounds"].as_array().unwrap().len(), 2);
    let (_, stderr, ok) = run(&["--overwrite"]);
    assert!(ok, "{stderr}");
    assert_eq!(read_json(&saved)["rounds"].as_array().unwrap().len(), 1);
    std::fs::remove_file(&saved).unwrap();
}
