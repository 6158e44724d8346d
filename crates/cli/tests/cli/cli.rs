//! The `evoi` command end to end (scripted stdin, JSON output) and the elicitation loop with
//! simulated operators on seeded rock collection instances.

use std::path::PathBuf;

use evoi_cli::{Operator, choose, elicit, runner};
use evoi_domain_file::{Domain, load};
use evoi_methods::{Method, MethodOptions, Settings};
use evoi_policy_query::GreedyOptions;
use evoi_query::posterior;
use evoi_session::{Session, SessionSettings};

use crate::common;

use common::{evoi, example};

#[test]
fn elicit_reads_scripted_answers_and_rejects_bad_ones() {
    let file = example("tabular.toml");
    let transcript = std::env::temp_dir().join(format!("evoi-transcript-{}.json", std::process::id()));
    let (stdout, _, ok) = evoi(
        &[
            "elicit",
            file.to_str().unwrap(),
            "--k",
            "2",
            "--rounds",
            "3",
            "--transcript",
            transcript.to_str().unwrap(),
            "--about-equal",
            "off",
        ],
        "abc\n7\n=\nu\n2\n",
    );
    assert!(ok, "{stdout}");
    assert!(
        stdout.contains("Please answer with a number from 1 to 2, or one of = u ? q (got \"abc\")"),
        "{stdout}"
    );
    assert!(stdout.contains("\"About equal\" is off for this session"), "{stdout}");
    assert!(stdout.contains("There is no answer to take back yet."), "{stdout}");
    assert!(stdout.contains("(got \"7\")"));
    let t: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&transcript).unwrap()).unwrap();
    std::fs::remove_file(&transcript).unwrap();
    // The expected posterior after answer 2, from the library.
    let domain = load(&file).unwrap();
    let runner = runner(&domain, MethodOptions::default());
    let chosen = choose(&runner, domain.model().prior(), 2, Method::Greedy, 1).unwrap().result;
    let expected = posterior(domain.model().prior(), &chosen.responses, 1).unwrap().unwrap();
    let rounds = t["rounds"].as_array().unwrap();
    assert_eq!(rounds.len(), 1, "one answer, then the belief is certain or input ended");
    assert_eq!(rounds[0]["answer"], 2);
    let got: Vec<f64> =
        rounds[0]["posterior"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    assert_eq!(got, expected.probabilities());
    assert_eq!(t["status"], "the belief is certain");
    assert_eq!(t["stopped"]["reason"], "certain");
}

#[test]
fn end_of_input_stops_cleanly() {
    let (stdout, stderr, ok) =
        evoi(&["elicit", example("custom-world.toml").to_str().unwrap(), "--k", "2"], "");
    assert!(ok, "{stderr}");
    assert!(stdout.contains("Stopped: the operator stopped."), "{stdout}");
    assert!(stdout.contains("Final belief: fountain 0.500, garden 0.500"));
}

#[test]
fn query_json_matches_the_library() {
    let file = example("rock-collection.toml");
    for method in ["greedy", "optimal", "query-projection"] {
        let (stdout, stderr, ok) = evoi(
            &[
                "query",
                file.to_str().unwrap(),
                "--k",
                "3",
                "--method",
                method,
                "--format",
                "json",
                "--seed",
                "4",
            ],
            "",
        );
        assert!(ok, "{stderr}");
        let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        let domain = load(&file).unwrap();
        let m: Method = method.parse().unwrap();
        let runner = runner(&domain, MethodOptions::default());
        let chosen = choose(&runner, domain.model().prior(), 3, m, 4).unwrap().result;
        assert_eq!(v["schema"], "evoi-query/2");
        assert_eq!(v["evoi"].as_f64().unwrap(), chosen.evoi);
        assert_eq!(v["epu"].as_f64().unwrap(), chosen.epu);
        assert_eq!(v["eus"].as_f64(), chosen.eus);
        assert_eq!(v["options"].as_array().unwrap().len(), 3);
        assert_eq!(v["responses"].as_array().unwrap().len(), 5);
        let total: f64 =
            v["answer_probabilities"].as_array().unwrap().iter().map(|p| p.as_f64().unwrap()).sum();
        assert!((total - 1.0).abs() < 1e-12);
    }
}

#[test]
fn bad_arguments_are_clear_errors() {
    let (_, stderr, ok) = evoi(
        &["query", example("tabular.toml").to_str().unwrap(), "--k", "2", "--method", "disagreement"],
        "",
    );
    // Tabular models take trajectory queries (with their 0/1 distance), but this one's paths are
    // shorter than the default 4 steps: the error says what to change.
    assert!(!ok && stderr.contains("try shorter trajectories"), "{stderr}");
    // More options than candidates: asked as `elicit` asks them, one per candidate, and said so.
    let (stdout, stderr, ok) = evoi(&["query", example("tabular.toml").to_str().unwrap(), "--k", "5"], "");
    assert!(
        ok && stdout
            .contains("Only 2 candidate rewards have weight, so 2 plans are asked about rather than 5."),
        "{stderr}{stdout}"
    );
    let (_, stderr, ok) = evoi(&["query", example("tabular.toml").to_str().unwrap(), "--k", "0"], "");
    assert!(!ok && stderr.contains("k = 0"), "{stderr}");
    let (_, stderr, ok) = evoi(&["solve", "/nonexistent.toml"], "");
    assert!(!ok && stderr.contains("/nonexistent.toml"), "{stderr}");
    let (_, stderr, ok) =
        evoi(&["elicit", example("tabular.toml").to_str().unwrap(), "--k", "2", "--operator", "robot"], "");
    assert!(!ok && stderr.contains("expected `human` or `candidate:I`"), "{stderr}");
}

fn rock_domain(seed: u64) -> Domain {
    let inst = evoi_rock::RockConfig::paper(5, evoi_rock::RewardSetting::ALL[seed as usize % 3])
        .generate(seed)
        .unwrap();
    let cells = evoi_domain_file::cell_values(&inst.model).unwrap();
    Domain::new(inst.model)
        .with_candidate_names((0..5).map(|i| format!("c{i}")).collect())
        .unwrap()
        .with_grid(inst.geometry, vec!["north".into(), "north-east".into(), "north-west".into()])
        .unwrap()
        .with_cell_values(cells)
        .unwrap()
}

/// A session of a simulated operator holding `truth`, asking `rounds` rounds of k = 2.
fn simulated(
    domain: &Domain,
    method: Method,
    rounds: usize,
    seed: u64,
    beta: Option<f64>,
    truth: usize,
) -> Session<'_> {
    let settings = SessionSettings {
        k: 2,
        rounds,
        seed,
        options: Settings { beta, ..Settings::default() },
        ..SessionSettings::with_method(method)
    };
    Session::new(domain, settings, domain.model().prior().clone())
        .unwrap()
        .with_simulated_operator(truth)
        .unwrap()
}

#[test]
fn simulated_noiseless_operators_lower_regret() {
    let (mut before, mut after) = (0.0, 0.0);
    let trials = 24;
    for seed in 0..trials {
        let domain = rock_domain(seed);
        let truth = seed as usize % 5;
        let method = if seed % 2 == 0 { Method::Greedy } else { Method::QueryProjection };
        let mut session = simulated(&domain, method, 3, seed, None, truth);
        let mut op: Operator<std::io::Empty, std::io::Sink> = Operator::Simulated;
        let style = evoi_cli::Style::plain();
        let t = elicit(&mut session, None, &mut op, &style, false, &mut std::io::sink()).unwrap();
        for r in &t.rounds {
            assert!(r.posterior[truth] > 0.0, "the true candidate keeps positive mass");
            if r.posterior[truth] == 1.0 {
                assert!(r.regret.unwrap().abs() < 1e-9, "a certain belief plans optimally for the truth");
            }
        }
        before += t.initial_regret.unwrap();
        after += t.rounds.last().and_then(|r| r.regret).unwrap_or(t.initial_regret.unwrap());
        let belief = evoi_query::Belief::new(t.final_belief.clone()).unwrap();
        assert!(
            (domain.model().regret(&belief, truth).unwrap()
                - t.rounds.last().map_or(t.initial_regret.unwrap(), |r| r.regret.unwrap()))
            .abs()
                < 1e-12
        );
    }
    println!(
        "mean regret over {trials} instances: before {:.4}, after 3 rounds {:.4}",
        before / trials as f64,
        after / trials as f64
    );
    assert!(after < before);
}

#[test]
fn boltzmann_operators_are_modelled() {
    let domain = rock_domain(3);
    let mut session = simulated(&domain, Method::Greedy, 2, 3, Some(2.0), 1);
    let mut op: Operator<std::io::Empty, std::io::Sink> = Operator::Simulated;
    let t =
        elicit(&mut session, None, &mut op, &evoi_cli::Style::plain(), false, &mut std::io::sink()).unwrap();
    // A noisy answer moves the belief but never rules a candidate out.
    for r in &t.rounds {
        assert!(r.posterior.iter().all(|&p| p > 0.0), "{:?}", r.posterior);
    }
    assert!(!t.rounds.is_empty());
}

/// A chain of `steps` binary choices; candidate i likes choice i mod 2^steps... spread as
/// state rewards, so that many candidates have distinct optimal plans.
fn many_candidates_file(n: usize) -> PathBuf {
    let states = 1 + 2 * 6 + 1;
    let mut text = String::from("name = \"many\"\n[tabular]\n");
    text.push_str(&format!("states = {states}\nactions = 2\nstart = 0\nterminal = [{}]\ncriterion = \"episodic\"\ntransitions = [\n", states - 1));
    // Layer l has states 1 + 2l and 2 + 2l; each action picks one state of the next layer.
    for from in 0..states - 1 {
        let layer = if from == 0 { 0 } else { (from - 1) / 2 + 1 };
        for a in 0..2 {
            let to = if layer == 6 { states - 1 } else { 1 + 2 * layer + a };
            text.push_str(&format!(
                "  {{ state = {from}, action = {a}, to = [{{ state = {to}, p = 1.0 }}] }},\n"
            ));
        }
    }
    text.push_str("]\n");
    for i in 0..n {
        let values: Vec<String> = (0..states)
            .map(|s| {
                if s == 0 || s == states - 1 {
                    "0.0".into()
                } else {
                    format!("{:.3}", ((i * 7 + s * 13) % 11) as f64 / 10.0 - 0.4)
                }
            })
            .collect();
        text.push_str(&format!("[[candidates]]\nname = \"c{i}\"\nstate_rewards = [{}]\n", values.join(", ")));
    }
    let path = std::env::temp_dir().join(format!("evoi-many-{n}-{}.toml", std::process::id()));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn many_candidates_best_known_and_backends() {
    let file = many_candidates_file(40);
    let f = file.to_str().unwrap();
    // optimal refuses above its limit and names the method to use instead.
    let (_, stderr, ok) = evoi(&["query", f, "--k", "3", "--method", "optimal"], "");
    assert!(!ok && stderr.contains("use best-known"), "{stderr}");
    for (method, backend) in
        [("greedy", "ascent"), ("greedy", "auto"), ("best-known", "auto"), ("greedy", "milp")]
    {
        let (stdout, stderr, ok) = evoi(
            &[
                "query",
                f,
                "--k",
                "3",
                "--method",
                method,
                "--backend",
                backend,
                "--time-limit",
                "20",
                "--format",
                "json",
            ],
            "",
        );
        assert!(ok, "{method} {backend}: {stderr}");
        let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        let (epu, bound) = (v["epu"].as_f64().unwrap(), v["epu_upper_bound"].as_f64().unwrap());
        assert!(bound >= epu, "{bound} < {epu}");
        let gap = v["relative_gap"].as_f64().unwrap();
        assert!((gap - (bound - epu) / bound.abs().max(epu.abs())).abs() <= 1e-12, "{gap}");
        let steps = v["steps"].as_array().unwrap();
        assert_eq!(steps.len() + 1, v["k"].as_u64().unwrap() as usize);
        for st in steps {
            assert!(st["upper_bound"].as_f64().unwrap() >= st["gain"].as_f64().unwrap() - 1e-12);
            if let Some(lp) = st["lp_bound"].as_f64() {
                assert!(lp <= st["cheap_bound"].as_f64().unwrap() + 1e-12);
            }
            assert_eq!(st["milp_status"].is_null(), backend != "milp", "{st}");
        }
        // The library gives the same numbers.
        let domain = load(&file).unwrap();
        let m: Method = method.parse().unwrap();
        let options = evoi_policy_query::GreedyOptions {
            backend: match backend {
                "ascent" => evoi_policy_query::GreedyBackend::Ascent,
                "milp" => evoi_policy_query::GreedyBackend::Milp,
                _ => evoi_policy_query::GreedyBackend::Auto,
            },
            warm_start: true,
            ..GreedyOptions::default()
        };
        let runner = runner(&domain, MethodOptions { greedy: options, ..MethodOptions::default() });
        let chosen = choose(&runner, domain.model().prior(), 3, m, 0).unwrap().result;
        assert_eq!(v["evoi"].as_f64().unwrap(), chosen.evoi, "{method} {backend}");
    }
    let (_, stderr, ok) = evoi(&["query", f, "--k", "3", "--time-limit", "-1"], "");
    assert!(!ok && stderr.contains("--time-limit"), "{stderr}");
    let (stdout, _, ok) = evoi(&["query", f, "--k", "3", "--method", "best-known"], "");
    assert!(ok && stdout.contains("No 3-option policy query has EPU above"), "{stdout}");
    std::fs::remove_file(&file).unwrap();
}

#[test]
fn auto_says_which_backend_ran_and_why_and_the_budget_moves_it() {
    // Sixteen sampled candidates on the 12 x 10 grid of four moves: the enumeration of their
    // 65,535 subsets is predicted at 0.33 s, over the default budget of 0.1 s.
    let text =
        std::fs::read_to_string(example("sampled-world.toml")).unwrap().replace("count = 200", "count = 16");
    let mut file = tempfile::Builder::new().suffix(".toml").tempfile().unwrap();
    std::io::Write::write_all(&mut file, text.as_bytes()).unwrap();
    let path = file.path().to_str().unwrap();
    let json_of = |method: &str, extra: &[&str]| -> serde_json::Value {
        let mut args = vec!["query", path, "--k", "4", "--method", method, "--format", "json"];
        args.extend_from_slice(extra);
        let (stdout, stderr, ok) = evoi(&args, "");
        assert!(ok, "{stderr}");
        serde_json::from_str(&stdout).unwrap()
    };
    let json = |extra: &[&str]| json_of("greedy", extra);
    let by_default = json(&[]);
    let backend = &by_default["backend"];
    assert_eq!(backend["ran"], "ascent", "{backend}");
    let reason = backend["reason"].as_str().unwrap();
    assert!(reason.contains("is over the budget of 0.1 s"), "{reason}");
    assert!(backend["predicted_enumeration_seconds"].as_f64().unwrap() > 0.1, "{backend}");
    let given = json(&["--budget", "1"]);
    assert_eq!(given["backend"]["ran"], "enumeration", "{}", given["backend"]);
    assert!(given["backend"]["reason"].as_str().unwrap().contains("within the budget of 1 s"));
    // The terminal says it in words, and a bad budget names its flag.
    let (stdout, _, ok) = evoi(&["query", path, "--k", "4", "--method", "greedy"], "");
    assert!(ok && stdout.contains("Greedy steps: auto: the ascent, predicted"), "{stdout}");
    let (_, stderr, ok) = evoi(&["query", path, "--k", "4", "--budget", "-1"], "");
    assert!(!ok && stderr.contains("--budget -1"), "{stderr}");
    // A method with no greedy step has no backend.
    assert!(json_of("random", &[])["backend"].is_null());
    // Query projection projects a greedy query: its backend is said too.
    assert_eq!(json_of("query-projection", &[])["backend"]["ran"], "ascent");
}

#[test]
fn a_belief_over_many_candidates_is_shown_as_its_most_likely_and_a_summary() {
    // The sampled world's 200 candidates, one round answered by `?` then option 1.
    let file = example("sampled-world.toml");
    let (stdout, stderr, ok) = evoi(
        &["elicit", file.to_str().unwrap(), "--k", "2", "--method", "greedy", "--rounds", "1"],
        "?\n1\n",
    );
    assert!(ok, "{stderr}");
    let line =
        stdout.lines().find(|l| l.contains("Answer 1. Belief: ")).unwrap_or_else(|| panic!("{stdout}"));
    let belief = line.split("Answer 1. Belief: ").nth(1).unwrap_or_default();
    assert!(belief.contains(" more with weight (effective sample size "), "{belief}");
    assert!(belief.contains(" of 200 candidates, entropy "), "{belief}");
    assert_eq!(belief.matches(", ").count(), evoi_cli::BELIEF_LISTED + 1, "{belief}");
    // The `?` table lists the most likely only, and says so.
    assert!(
        stdout.contains(&format!("(the {} most likely of 200 with weight)", evoi_cli::BELIEF_LISTED)),
        "{stdout}"
    );
    // The final plan: its value under the most likely, then over all of them.
    assert!(
        stdout.contains("under the 12 most likely candidates:")
            && stdout.contains("over all 200 candidates: from "),
        "{stdout}"
    );
    assert!(stdout.lines().all(|l| l.chars().count() < 400), "no line lists every candidate");
    assert!(stdout.contains("Stopped: asked its one round."), "{stdout}");
}
