//! A session against the library's own numbers and its rules: each answer's posterior is
//! `posterior` of the question's response model, "about equal" goes through the operator
//! model's no-preference response, undo restores the earlier belief exactly and asks the same
//! question again, a session resumed from its transcript continues to the same questions and
//! final belief, and it stops, counts answers and takes them back by one set of rules.

use evoi_domain::Domain;
use evoi_methods::{Method, Settings};
use evoi_query::{Belief, posterior};
use evoi_rock::{RewardSetting, RockConfig};
use evoi_session::{
    Answered, Reply, Session, SessionError, SessionSettings, Status, Stop, Transcript, Undone,
};

fn rock(n: usize, setting: RewardSetting, seed: u64) -> Domain {
    RockConfig::paper(n, setting).domain(seed).unwrap().0
}

fn settings(method: Method, beta: Option<f64>, about_equal: Option<f64>) -> SessionSettings {
    SessionSettings {
        k: 2,
        seed: 3,
        rounds: 50,
        min_evoi: None,
        options: Settings { beta, about_equal, ..Settings::default() },
        ..SessionSettings::with_method(method)
    }
}

#[test]
fn answers_follow_bayes_rule_and_undo_restores_the_belief_exactly() {
    let domain = rock(5, RewardSetting::HalfTwo, 11);
    let prior = domain.model().prior().clone();
    for method in [Method::Greedy, Method::QueryProjection] {
        let mut s = Session::new(&domain, settings(method, Some(2.0), None), prior.clone()).unwrap();
        assert_eq!(s.answer(Reply::Option(0)).unwrap_err(), SessionError::NoQuestion);
        assert_eq!(s.advance().unwrap(), Status::Asking);
        let q = s.question().unwrap().clone();
        assert_eq!(q.options(), 2);
        assert_eq!(q.scores.len(), 5);
        let expected = posterior(&q.belief, &q.result.responses, 1).unwrap().unwrap();
        assert!(matches!(s.answer(Reply::Option(2)), Err(SessionError::OutOfRange { given: 3, options: 2 })));
        assert!(matches!(s.answer(Reply::NoPreference), Err(SessionError::NoPreferenceUnavailable)));
        assert_eq!(s.answer(Reply::Option(1)).unwrap(), Answered::Counted);
        assert_eq!(s.rounds()[0].after, expected);
        assert_eq!(s.belief(), &expected);
        s.advance().unwrap();
        let second = s.question().unwrap().clone();
        s.answer(Reply::Option(0)).unwrap();
        // Undo twice: back to the prior bit for bit, with the first question open again.
        let Some(Undone::Answer(undone)) = s.undo() else { panic!("an answer to take back") };
        assert_eq!(undone.before, expected);
        assert_eq!(s.question().unwrap().result.epu.to_bits(), second.result.epu.to_bits());
        s.undo().unwrap();
        assert_eq!(s.belief(), &prior);
        assert_eq!(s.question().unwrap().result.evoi.to_bits(), q.result.evoi.to_bits());
        assert!(s.undo().is_none());
    }
}

#[test]
fn about_equal_uses_the_no_preference_response() {
    let domain = rock(5, RewardSetting::One, 2);
    // A fraction large enough that some candidate rates the two options about equal.
    let mut s =
        Session::new(&domain, settings(Method::Greedy, None, Some(0.5)), domain.model().prior().clone())
            .unwrap();
    s.advance().unwrap();
    let q = s.question().unwrap().clone();
    assert!(q.allows_no_preference());
    let k = q.options();
    assert_eq!(q.result.responses.num_responses(), k + 1);
    let expected = posterior(&q.belief, &q.result.responses, k).unwrap();
    assert_eq!(s.answer(Reply::NoPreference).unwrap(), Answered::Counted);
    let round = s.rounds()[0].clone();
    let post = expected.expect("some candidate rates the two options about equal at this fraction");
    assert!(round.informative);
    assert_eq!(round.after, post);
    // The candidates left are exactly those that could answer "about equal".
    for (r, p) in round.after.probabilities().iter().enumerate() {
        let could = q.result.responses.likelihood(r, k) > 0.0 && q.belief.probabilities()[r] > 0.0;
        assert_eq!(*p > 0.0, could, "candidate {r}");
    }
}

#[test]
fn a_resumed_session_continues_to_the_same_questions_and_final_belief() {
    let domain = rock(5, RewardSetting::OneFive, 4);
    let prior = domain.model().prior().clone();
    let replies = [Reply::Option(1), Reply::Option(0), Reply::Option(1), Reply::Option(0)];
    let run = |s: &mut Session<'_>, replies: &[Reply]| {
        for &r in replies {
            if s.advance().unwrap() == Status::Stopped {
                break;
            }
            s.answer(r).unwrap();
        }
    };
    let opts = settings(Method::Greedy, Some(1.0), None);
    let mut whole = Session::new(&domain, opts.clone(), prior.clone()).unwrap();
    run(&mut whole, &replies);
    assert_eq!(whole.rounds().len(), 4, "Boltzmann answers never make the belief certain");
    // Interrupted after two rounds: its transcript, written and read back, resumes.
    let mut first = Session::new(&domain, opts, prior).unwrap();
    run(&mut first, &replies[..2]);
    let text = first.transcript().to_json();
    let saved = Transcript::from_json(&text, "t.json").unwrap();
    assert_eq!(saved, first.transcript());
    let mut resumed = Session::resume(&domain, &saved).unwrap();
    assert_eq!(resumed.rounds().len(), 2);
    run(&mut resumed, &replies[2..]);
    assert_eq!(resumed.belief(), whole.belief());
    for (a, b) in resumed.rounds().iter().zip(whole.rounds()).skip(2) {
        let (qa, qb) = (a.question.as_ref().unwrap(), b.question.as_ref().unwrap());
        assert_eq!(qa.result.evoi.to_bits(), qb.result.evoi.to_bits(), "round {}", a.round);
    }
    // The transcripts agree but for the seconds spent choosing.
    let strip = |t: Transcript| -> Vec<_> {
        t.rounds
            .into_iter()
            .map(|mut r| {
                r.query.seconds = 0.0;
                r
            })
            .collect()
    };
    assert_eq!(strip(resumed.transcript()), strip(whole.transcript()));
    // Undo reaches back into the resumed rounds, whose questions are not kept: round 2's is
    // chosen again, the one the uninterrupted session asked.
    resumed.undo();
    resumed.undo();
    resumed.undo();
    assert_eq!(resumed.belief(), &whole.rounds()[0].after);
    assert_eq!(resumed.advance().unwrap(), Status::Asking);
    let again = resumed.question().unwrap();
    let asked = whole.rounds()[1].question.as_ref().unwrap();
    assert_eq!(again.round, 2);
    assert_eq!(again.result.responses, asked.result.responses);
    assert_eq!(again.result.evoi.to_bits(), asked.result.evoi.to_bits());
}

#[test]
fn a_transcript_written_before_the_budget_and_the_backend_were_kept_still_resumes() {
    let domain = rock(5, RewardSetting::One, 2);
    let prior = domain.model().prior().clone();
    let mut s = Session::new(&domain, settings(Method::Greedy, Some(1.0), None), prior).unwrap();
    for reply in [Reply::Option(0), Reply::Option(1)] {
        assert_eq!(s.advance().unwrap(), Status::Asking);
        s.answer(reply).unwrap();
    }
    let mut json: serde_json::Value = serde_json::from_str(&s.transcript().to_json()).unwrap();
    // As an earlier version wrote it: no `budget` among the settings, no `backend` per query.
    let options = json["settings"]["options"].as_object_mut().unwrap();
    assert!(options.remove("budget").is_some(), "{json}");
    for round in json["rounds"].as_array_mut().unwrap() {
        assert!(round["query"].as_object_mut().unwrap().remove("backend").is_some(), "{round}");
    }
    let old = Transcript::from_json(&json.to_string(), "old.json").unwrap();
    assert_eq!(old.settings.options.budget, Settings::default().budget);
    assert!(old.rounds.iter().all(|r| r.query.backend.is_none()));
    let resumed = Session::resume(&domain, &old).unwrap();
    assert_eq!(resumed.rounds().len(), 2);
    assert_eq!(resumed.belief(), s.belief());
}

#[test]
fn a_transcript_is_checked_before_a_session_resumes_from_it() {
    let domain = rock(5, RewardSetting::One, 6);
    let mut s =
        Session::new(&domain, settings(Method::Greedy, Some(3.0), None), domain.model().prior().clone())
            .unwrap();
    s.advance().unwrap();
    s.answer(Reply::Option(0)).unwrap();
    let good = s.transcript();
    // A posterior one ulp off Bayes' rule.
    let mut bad = good.clone();
    bad.rounds[0].posterior[0] = f64::from_bits(bad.rounds[0].posterior[0].to_bits() + 1);
    let e = Session::resume(&domain, &bad).unwrap_err();
    assert!(matches!(e, SessionError::Round { round: 1, .. }), "{e}");
    // Another domain's candidates.
    let other = rock(6, RewardSetting::One, 6);
    let e = Session::resume(&other, &good).unwrap_err();
    assert!(e.to_string().contains("another model") && e.to_string().contains("6"), "{e}");
    // The same candidates' names on another model (other rewards): its fingerprint differs.
    let same_names = rock(5, RewardSetting::One, 7);
    assert_ne!(same_names.model().digest(), domain.model().digest());
    let e = Session::resume(&same_names, &good).unwrap_err().to_string();
    assert!(e.contains("its model's fingerprint is"), "{e}");
    assert_eq!(good.model_digest.as_deref(), Some(domain.model().digest()));
    // An earlier version is named.
    let old = good.to_json().replace("evoi-transcript/2", "evoi-transcript/1");
    let e = Transcript::from_json(&old, "old.json").unwrap_err().to_string();
    assert!(
        e.contains("old.json") && e.contains("evoi-transcript/1") && e.contains("evoi-transcript/2"),
        "{e}"
    );
    let e = Transcript::from_json("{\"schema\": 3}", "x.json").unwrap_err().to_string();
    assert!(e.contains("x.json"), "{e}");
}

#[test]
fn a_session_stops_by_its_rules_and_undo_takes_back_what_it_may() {
    let domain = rock(5, RewardSetting::One, 9);
    let prior = domain.model().prior().clone();
    // Its rounds.
    let mut s = Session::new(
        &domain,
        SessionSettings { rounds: 1, ..settings(Method::Greedy, None, None) },
        prior.clone(),
    )
    .unwrap();
    s.advance().unwrap();
    s.answer(Reply::Option(0)).unwrap();
    assert_eq!(s.advance().unwrap(), Status::Stopped);
    assert_eq!(s.stopped(), Some(&Stop::AllRounds { rounds: 1 }));
    assert!(s.question().is_none());
    // Undo takes back the answer, and the session asks again.
    assert!(matches!(s.undo(), Some(Undone::Answer(_))));
    assert_eq!(s.advance().unwrap(), Status::Asking);
    // A question worth less than the minimum.
    let mut s = Session::new(
        &domain,
        SessionSettings { min_evoi: Some(1e9), ..settings(Method::Greedy, None, None) },
        prior.clone(),
    )
    .unwrap();
    assert_eq!(s.advance().unwrap(), Status::Stopped);
    assert!(matches!(s.stopped(), Some(Stop::LowEvoi { .. })), "{:?}", s.stopped());
    // The operator finishes; undo resumes.
    let mut s = Session::new(&domain, settings(Method::Greedy, None, None), prior.clone()).unwrap();
    s.advance().unwrap();
    s.finish();
    assert_eq!(s.advance().unwrap(), Status::Stopped);
    assert!(s.can_undo());
    assert!(matches!(s.undo(), Some(Undone::Resumed)));
    assert_eq!(s.advance().unwrap(), Status::Asking);
    // A certain belief.
    let one = Belief::from_weights(vec![0.0, 1.0, 0.0, 0.0, 0.0]).unwrap();
    let mut s = Session::new(&domain, settings(Method::Greedy, None, None), one).unwrap();
    assert_eq!(s.advance().unwrap(), Status::Stopped);
    assert_eq!(s.stopped(), Some(&Stop::Certain));
    assert!(!s.can_undo());
    // A method that fails stops the session with its message, and returns the error.
    let long = SessionSettings {
        options: Settings { length: 500, ..Settings::default() },
        ..settings(Method::QueryProjection, None, None)
    };
    let mut s = Session::new(&domain, long, prior).unwrap();
    assert!(s.advance().is_err());
    assert!(matches!(s.stopped(), Some(Stop::Failed { .. })));
    assert!(s.stopped().unwrap().to_string().contains("no start state has 500 steps"));
}

#[test]
fn an_answer_no_candidate_with_weight_gives_counts_only_when_simulated() {
    // Candidates 0 and 1 have weight; "about equal" within 0 ties only, which neither gives.
    let belief = Belief::from_weights(vec![1.0, 1.0, 0.0, 0.0, 0.0]).unwrap();
    let domain = rock(5, RewardSetting::One, 9);
    let mut s = Session::new(&domain, settings(Method::Greedy, None, Some(0.0)), belief.clone()).unwrap();
    s.advance().unwrap();
    let q = s.question().unwrap().clone();
    assert_eq!(posterior(&q.belief, &q.result.responses, q.options()).unwrap(), None);
    assert_eq!(s.answer(Reply::NoPreference).unwrap(), Answered::NotCounted);
    assert!(s.rounds().is_empty() && s.question().is_some());
    // A simulated operator's answer always counts, with the belief unchanged when it tells
    // nothing, and the round records her regret: candidate t without weight, "about equal"
    // within a fraction f that she rates the plans within and candidates 0 and 1 do not.
    let mut found = 0;
    for seed in 0..10 {
        let domain = rock(5, RewardSetting::One, seed);
        for f in [0.01, 0.03, 0.1, 0.3] {
            let mut s =
                Session::new(&domain, settings(Method::Greedy, None, Some(f)), belief.clone()).unwrap();
            s.advance().unwrap();
            let q = s.question().unwrap().clone();
            for truth in 2..5 {
                let Some(Reply::NoPreference) = q.simulated_reply(truth, 3, false) else { continue };
                if posterior(&q.belief, &q.result.responses, q.options()).unwrap().is_some() {
                    continue;
                }
                let mut s = Session::new(&domain, settings(Method::Greedy, None, Some(f)), belief.clone())
                    .unwrap()
                    .with_simulated_operator(truth)
                    .unwrap();
                s.advance().unwrap();
                assert_eq!(s.answer_simulated().unwrap(), Reply::NoPreference);
                let round = &s.rounds()[0];
                assert!(!round.informative);
                assert_eq!(round.after, belief);
                assert_eq!(round.record.regret, Some(domain.model().regret(&belief, truth).unwrap()));
                found += 1;
            }
        }
    }
    assert!(found > 0, "an instance where a simulated operator's answer tells nothing");
}

#[test]
fn fewer_options_than_asked_are_explained_and_bad_settings_named() {
    let domain = rock(5, RewardSetting::One, 9);
    let belief = Belief::from_weights(vec![0.0, 0.5, 0.0, 0.5, 0.0]).unwrap();
    let opts = SessionSettings { k: 8, ..settings(Method::Optimal, None, None) };
    let mut s = Session::new(&domain, opts.clone(), belief).unwrap();
    s.advance().unwrap();
    let q = s.question().unwrap();
    assert_eq!(q.options(), 2);
    assert_eq!(q.result.fewer, Some(evoi_methods::Fewer::Support { support: 2 }));
    let note = q.fewer_note().unwrap();
    assert_eq!(note, "Only 2 candidate rewards have weight, so 2 plans are asked about rather than 8.");
    let prior = domain.model().prior().clone();
    for (bad, name) in [
        (SessionSettings { k: 0, ..opts.clone() }, "k"),
        (SessionSettings { min_evoi: Some(f64::NAN), ..opts.clone() }, "min_evoi"),
    ] {
        let e = Session::new(&domain, bad, prior.clone()).unwrap_err();
        assert!(matches!(e, SessionError::Setting { name: n, .. } if n == name), "{e}");
    }
    let e = Session::new(
        &domain,
        SessionSettings { options: Settings { beta: Some(-2.0), ..Settings::default() }, ..opts },
        prior,
    )
    .unwrap_err();
    assert!(e.to_string().contains("beta"), "{e}");
}

/// A ranking answers a question of three options: its posterior is Bayes' rule with the
/// Plackett-Luce likelihoods of the question's scores (noiseless, Boltzmann, and with "about
/// equal"), the transcript records it and resumes to the same belief, and a ranking of the
/// wrong options, of a two-option question, or with tampered likelihoods is refused.
#[test]
fn a_ranking_answers_by_the_plackett_luce_rule_and_resumes() {
    let domain = rock(6, RewardSetting::HalfTwo, 5);
    let prior = domain.model().prior().clone();
    for (beta, about_equal) in [(None, None), (Some(2.0), None), (Some(2.0), Some(0.05))] {
        let opts = SessionSettings { k: 3, ..settings(Method::Greedy, beta, about_equal) };
        let mut s = Session::new(&domain, opts, prior.clone()).unwrap();
        assert_eq!(s.advance().unwrap(), Status::Asking);
        let q = s.question().unwrap().clone();
        assert_eq!(q.options(), 3);
        assert!(q.allows_ranking());
        assert_eq!(q.ranking_reply(&[0, 0, 1]).unwrap_err(), SessionError::NotARanking { options: 3 });
        assert_eq!(q.ranking_reply(&[0, 1]).unwrap_err(), SessionError::NotARanking { options: 3 });
        // The order the first candidate with weight would give noiselessly: it has weight after.
        let scores = &q.scores[0];
        let mut order: Vec<usize> = (0..3).collect();
        order.sort_by(|&a, &b| scores[b].total_cmp(&scores[a]));
        let reply = q.ranking_reply(&order).unwrap();
        let Reply::Ranking(ranking) = reply else { panic!("a ranking") };
        assert_eq!(s.answer(reply).unwrap(), Answered::Counted);
        let likelihoods: Vec<f64> =
            q.scores.iter().map(|row| q.operator.ranking_likelihood(row, &ranking).unwrap()).collect();
        let bayes = evoi_query::posterior_from(&q.belief, &likelihoods).unwrap().unwrap();
        assert_eq!(s.belief(), &bayes);
        let transcript = s.transcript();
        let record = &transcript.rounds[0];
        let numbers: Vec<usize> = order.iter().map(|j| j + 1).collect();
        assert_eq!(record.answer, evoi_session::AnswerRecord::Ranking(numbers));
        assert_eq!(record.ranking_likelihoods.as_deref(), Some(&likelihoods[..]));
        let text = transcript.to_json();
        let resumed = Session::resume(&domain, &Transcript::from_json(&text, "t.json").unwrap()).unwrap();
        assert_eq!(resumed.belief(), s.belief());
        assert_eq!(resumed.rounds()[0].reply, reply);
        // Likelihoods that Bayes' rule does not give the saved posterior from, and none at all.
        let mut bad = transcript.clone();
        let likely = bad.rounds[0].ranking_likelihoods.as_mut().unwrap();
        let r = likely.iter().position(|&l| l > 0.0).unwrap();
        likely[r] /= 2.0;
        assert!(matches!(Session::resume(&domain, &bad), Err(SessionError::Round { round: 1, .. })));
        bad.rounds[0].ranking_likelihoods = None;
        let e = Session::resume(&domain, &bad).unwrap_err().to_string();
        assert!(e.contains("ranking_likelihoods"), "{e}");
        // Malformed rankings, and likelihoods of the wrong length or above the first choice's.
        let malformed = [vec![1, 1, 2], vec![1, 2], vec![1, 2, 3, 4], vec![0, 1, 2]];
        for answer in malformed {
            let mut bad = transcript.clone();
            bad.rounds[0].answer = evoi_session::AnswerRecord::Ranking(answer.clone());
            assert!(
                matches!(Session::resume(&domain, &bad), Err(SessionError::Round { round: 1, .. })),
                "{answer:?}"
            );
        }
        let mut bad = transcript.clone();
        bad.rounds[0].ranking_likelihoods.as_mut().unwrap().pop();
        assert!(matches!(Session::resume(&domain, &bad), Err(SessionError::Round { round: 1, .. })));
        let mut bad = transcript.clone();
        let first = order[0];
        let likely = bad.rounds[0].ranking_likelihoods.as_mut().unwrap();
        let c = (0..likely.len()).find(|&c| record.query.responses[c][first] < 0.5).unwrap_or(0);
        likely[c] =
            (record.query.responses[c][first] * 2.0).min(1.0).max(1e-3 + record.query.responses[c][first]);
        assert!(matches!(Session::resume(&domain, &bad), Err(SessionError::Round { round: 1, .. })));
    }
    // Likelihoods on a round answered with one option.
    let mut s = Session::new(
        &domain,
        SessionSettings { k: 3, ..settings(Method::Greedy, Some(2.0), None) },
        prior.clone(),
    )
    .unwrap();
    s.advance().unwrap();
    s.answer(Reply::Option(0)).unwrap();
    let mut bad = s.transcript();
    bad.rounds[0].ranking_likelihoods = Some(bad.rounds[0].posterior.clone());
    let e = Session::resume(&domain, &bad).unwrap_err().to_string();
    assert!(e.contains("not answered with a ranking"), "{e}");
    // A simulated operator who ranks: her draws are rankings, read as a person's are, and a
    // resumed session goes on to the same answers as an uninterrupted one.
    let ranking = SessionSettings { k: 3, ranked_answers: true, ..settings(Method::Greedy, Some(0.5), None) };
    let run = |s: &mut Session<'_>, rounds: usize| {
        for _ in 0..rounds {
            if s.advance().unwrap() == Status::Stopped {
                break;
            }
            let q = s.question().unwrap().clone();
            let reply = s.answer_simulated().unwrap();
            let Reply::Ranking(r) = reply else { panic!("a ranking, got {reply:?}") };
            let likelihoods: Vec<f64> =
                q.scores.iter().map(|row| q.operator.ranking_likelihood(row, &r).unwrap()).collect();
            assert_eq!(s.belief(), &evoi_query::posterior_from(&q.belief, &likelihoods).unwrap().unwrap());
        }
    };
    let mut whole =
        Session::new(&domain, ranking.clone(), prior.clone()).unwrap().with_simulated_operator(1).unwrap();
    run(&mut whole, 3);
    let mut first =
        Session::new(&domain, ranking, prior.clone()).unwrap().with_simulated_operator(1).unwrap();
    run(&mut first, 1);
    let saved = Transcript::from_json(&first.transcript().to_json(), "t.json").unwrap();
    assert!(saved.settings.ranked_answers);
    let mut resumed = Session::resume(&domain, &saved).unwrap();
    run(&mut resumed, 2);
    assert_eq!(resumed.belief(), whole.belief());
    // Two options: pick one.
    let mut s = Session::new(&domain, settings(Method::Greedy, Some(2.0), None), prior).unwrap();
    s.advance().unwrap();
    let q = s.question().unwrap().clone();
    assert_eq!(q.ranking_reply(&[1, 0]).unwrap_err(), SessionError::RankingUnavailable { options: 2 });
}
