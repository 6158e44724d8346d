//! Ranked answers at the terminal: the answer line's forms (one number, several separated by
//! spaces or commas), and `evoi elicit` answered "3 1 2" against the library's session
//! answered with the same ranking, bit for bit, with a bad ranking refused and asked again.

use evoi_cli::{Answer, parse_answer};
use evoi_domain_file::load;
use evoi_methods::Method;
use evoi_session::{Answered, Reply, Session, SessionSettings, Status};

use crate::common::{evoi, example, floats};

#[test]
fn an_answer_line_of_several_numbers_is_a_ranking() {
    let cases: [(&str, usize, Answer); 9] = [
        ("2", 3, Answer::Option(1)),
        ("2 1 3", 3, Answer::Ranking(vec![1, 0, 2])),
        ("2,3,1", 3, Answer::Ranking(vec![1, 2, 0])),
        (" 3 , 1  2 ", 3, Answer::Ranking(vec![2, 0, 1])),
        // The question checks that each option comes once.
        ("1 1 2", 3, Answer::Ranking(vec![0, 0, 1])),
        ("1 4 2", 3, Answer::Invalid("\"1 4 2\"".into())),
        ("0 1", 3, Answer::Invalid("\"0 1\"".into())),
        ("x 1", 3, Answer::Invalid("\"x 1\"".into())),
        (",", 3, Answer::Invalid("\",\"".into())),
    ];
    for (line, m, expected) in cases {
        assert_eq!(parse_answer(line, m), expected, "{line:?}");
    }
}

#[test]
fn elicit_takes_a_ranking_as_the_library_does() {
    let file = example("rock-collection.toml");
    let domain = load(&file).unwrap();
    let transcript = std::env::temp_dir().join(format!("evoi-ranking-{}.json", std::process::id()));
    let _ = std::fs::remove_file(&transcript);
    let args = [
        "elicit",
        file.to_str().unwrap(),
        "--k",
        "3",
        "--method",
        "greedy",
        "--rounds",
        "1",
        "--transcript",
        transcript.to_str().unwrap(),
    ];
    let (stdout, stderr, ok) = evoi(&args, "1 1 2\n3 1 2\n");
    assert!(ok, "{stderr}");
    assert!(stdout.contains("or all 3 in order such as 3 2 1"), "{stdout}");
    assert!(
        stdout.contains("a ranking orders each of the question's 3 options once, best first."),
        "{stdout}"
    );
    assert!(stdout.contains("Answer: 3 1 2 (best first)."), "{stdout}");
    // The library's session with elicit's defaults, answered with the same ranking.
    let settings = SessionSettings { k: 3, ..SessionSettings::new(&domain) };
    let settings = SessionSettings { method: Method::Greedy, ..settings };
    let mut library = Session::new(&domain, settings, domain.model().prior().clone()).unwrap();
    assert_eq!(library.advance().unwrap(), Status::Asking);
    let reply = library.question().unwrap().ranking_reply(&[2, 0, 1]).unwrap();
    assert!(matches!(reply, Reply::Ranking(_)));
    assert_eq!(library.answer(reply).unwrap(), Answered::Counted, "a ranking some candidate gives");
    assert_ne!(library.belief(), domain.model().prior());
    let saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&transcript).unwrap()).unwrap();
    let _ = std::fs::remove_file(&transcript);
    assert_eq!(saved["rounds"][0]["answer"], serde_json::json!([3, 1, 2]));
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&floats(&saved["final_belief"])), bits(library.belief().probabilities()));
}

/// `evoi simulate --rank`: the simulated operators rank the three options. At round 1 the
/// question is the same either way and the truths are weighted as the prior, so the mean regret
/// is the mean best value less the question's EPU: no higher when they rank (a ranking refines
/// a choice), and here lower.
#[test]
fn simulated_operators_who_rank_leave_no_more_regret_after_the_first_question() {
    let file = example("rock-collection.toml");
    let regret_after_one = |rank: bool| -> f64 {
        let out = std::env::temp_dir().join(format!("evoi-rank-study-{}-{rank}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        let mut args = vec![
            "simulate",
            file.to_str().unwrap(),
            "--k",
            "3",
            "--methods",
            "greedy",
            "--rounds",
            "1",
            "--seeds",
            "1",
        ];
        args.extend(["--out", out.to_str().unwrap()]);
        if rank {
            args.push("--rank");
        }
        let (_, stderr, ok) = evoi(&args, "");
        assert!(ok, "{stderr}");
        let summary = std::fs::read_to_string(out.join("simulate-summary.csv")).unwrap();
        let _ = std::fs::remove_dir_all(&out);
        let row = summary.lines().find(|l| l.starts_with("greedy,1,")).expect("round 1's row");
        row.split(',').nth(2).unwrap().parse().unwrap()
    };
    let (choice, ranked) = (regret_after_one(false), regret_after_one(true));
    assert!(ranked <= choice + 1e-12 * choice.abs().max(1.0), "ranked {ranked}, choice {choice}");
    assert!(ranked < choice, "on this example ranking tells more: {ranked} against {choice}");
}

/// `evoi elicit --operator candidate:I --rank`: the simulated operator's answers are rankings,
/// the transcript says so and resumes with them; --rank for a person, or against a transcript
/// whose operator picks, is refused.
#[test]
fn elicit_with_a_simulated_operator_who_ranks() {
    let file = example("rock-collection.toml");
    let transcript = std::env::temp_dir().join(format!("evoi-elicit-rank-{}.json", std::process::id()));
    let _ = std::fs::remove_file(&transcript);
    // (The paper's construction, without "about equal": three plans each round.)
    let base = [
        "elicit",
        file.to_str().unwrap(),
        "--k",
        "3",
        "--method",
        "greedy",
        "--beta",
        "0.5",
        "--objective",
        "noiseless",
        "--about-equal",
        "off",
    ];
    let mut args = base.to_vec();
    args.extend([
        "--operator",
        "candidate:1",
        "--rank",
        "--rounds",
        "2",
        "--transcript",
        transcript.to_str().unwrap(),
    ]);
    let (stdout, stderr, ok) = evoi(&args, "");
    assert!(ok, "{stderr}");
    assert!(stdout.contains("(best first)"), "{stdout}");
    let saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&transcript).unwrap()).unwrap();
    assert_eq!(saved["settings"]["ranked_answers"], true);
    assert!(saved["rounds"][0]["answer"].as_array().is_some_and(|a| a.len() == 3), "{}", saved["rounds"][0]);
    let again = ["elicit", file.to_str().unwrap(), "--resume", transcript.to_str().unwrap(), "--rounds", "3"];
    let (_, stderr, ok) = evoi(&again, "");
    assert!(ok, "{stderr}");
    let resumed: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&transcript).unwrap()).unwrap();
    assert!(
        resumed["rounds"][2]["answer"].as_array().is_some_and(|a| a.len() == 3),
        "{}",
        resumed["rounds"][2]
    );
    // A transcript whose simulated operator picks: --rank on resuming it is refused.
    let mut picks = base.to_vec();
    picks.extend([
        "--operator",
        "candidate:1",
        "--rounds",
        "1",
        "--transcript",
        transcript.to_str().unwrap(),
        "--overwrite",
    ]);
    assert!(evoi(&picks, "").2);
    let contradicting =
        ["elicit", file.to_str().unwrap(), "--resume", transcript.to_str().unwrap(), "--rank"];
    let (_, stderr, ok) = evoi(&contradicting, "");
    assert!(!ok && stderr.contains("--rank contradicts the transcript"), "{stderr}");
    let _ = std::fs::remove_file(&transcript);
    let mut person = base.to_vec();
    person.push("--rank");
    let (_, stderr, ok) = evoi(&person, "");
    assert!(!ok && stderr.contains("--rank: a simulated --operator candidate:I ranks"), "{stderr}");
}
