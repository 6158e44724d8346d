//! A session against the library's own numbers: each answer's posterior is `posterior` of the
//! question's response model, "about equal" goes through the operator model's no-preference
//! response, undo restores the earlier belief exactly and asks the same question again, and a
//! session restored from its rounds continues to the same questions and final belief.

use evoi_methods::{Method, MethodOptions};
use evoi_query::{Belief, OperatorModel, posterior};
use evoi_rock::{RewardSetting, RockConfig};
use evoi_session::{Reply, Session, SessionError, SessionOptions, Status};

fn options(method: Method, operator: OperatorModel) -> SessionOptions {
    SessionOptions { k: 2, method, seed: 3, methods: MethodOptions { operator, ..MethodOptions::default() } }
}

#[test]
fn answers_follow_bayes_rule_and_undo_restores_the_belief_exactly() {
    let inst = RockConfig::paper(5, RewardSetting::HalfTwo).generate(11).unwrap();
    for method in [Method::Greedy, Method::QueryProjection] {
        let opts = options(method, OperatorModel::boltzmann(2.0).unwrap());
        let mut s =
            Session::new(&inst.model, Some(&inst.geometry), opts, inst.model.prior().clone()).unwrap();
        assert_eq!(s.answer(Reply::Option(0)).unwrap_err(), SessionError::NoQuestion);
        assert_eq!(s.prepare().unwrap(), Status::Asking);
        let q = s.question().unwrap().clone();
        assert_eq!(q.options(), 2);
        assert_eq!(q.scores.len(), 5);
        let expected = posterior(&q.belief, &q.result.responses, 1).unwrap().unwrap();
        assert!(matches!(s.answer(Reply::Option(2)), Err(SessionError::OutOfRange { given: 3, options: 2 })));
        assert!(matches!(s.answer(Reply::NoPreference), Err(SessionError::NoPreferenceUnavailable)));
        let round = s.answer(Reply::Option(1)).unwrap();
        assert_eq!(round.after, expected);
        assert_eq!(s.belief(), &expected);
        s.prepare().unwrap();
        let second = s.question().unwrap().clone();
        s.answer(Reply::Option(0)).unwrap();
        // Undo twice: back to the prior bit for bit, with the first question open again.
        let undone = s.undo().unwrap();
        assert_eq!(undone.before, expected);
        assert_eq!(s.question().unwrap().result.epu.to_bits(), second.result.epu.to_bits());
        s.undo().unwrap();
        assert_eq!(s.belief(), inst.model.prior());
        assert_eq!(s.question().unwrap().result.evoi.to_bits(), q.result.evoi.to_bits());
        assert!(s.undo().is_none());
    }
}

#[test]
fn about_equal_uses_the_no_preference_response() {
    let inst = RockConfig::paper(5, RewardSetting::One).generate(2).unwrap();
    let scale = inst.model.candidate_optima().unwrap().value_scale();
    // A threshold large enough that some candidate rates the two options about equal.
    let operator = OperatorModel::noiseless().with_no_preference(0.5 * scale).unwrap();
    let mut s =
        Session::new(&inst.model, None, options(Method::Greedy, operator), inst.model.prior().clone())
            .unwrap();
    s.prepare().unwrap();
    let q = s.question().unwrap().clone();
    assert!(q.allows_no_preference());
    let k = q.options();
    assert_eq!(q.result.responses.num_responses(), k + 1);
    let expected = posterior(&q.belief, &q.result.responses, k).unwrap();
    let round = s.answer(Reply::NoPreference).unwrap().clone();
    let post = expected.expect("some candidate rates the two options about equal at this threshold");
    assert!(round.informative);
    assert_eq!(round.after, post);
    // The candidates left are exactly those that could answer "about equal".
    for (r, p) in round.after.probabilities().iter().enumerate() {
        let could = q.result.responses.likelihood(r, k) > 0.0 && q.belief.probabilities()[r] > 0.0;
        assert_eq!(*p > 0.0, could, "candidate {r}");
    }
}

#[test]
fn a_restored_session_continues_to_the_same_questions_and_final_belief() {
    let inst = RockConfig::paper(5, RewardSetting::OneFive).generate(4).unwrap();
    let opts = options(Method::Greedy, OperatorModel::boltzmann(1.0).unwrap());
    let replies = [Reply::Option(1), Reply::Option(0), Reply::Option(1), Reply::Option(0)];
    let run = |s: &mut Session<'_>, replies: &[Reply]| {
        for &r in replies {
            if s.prepare().unwrap() == Status::Certain {
                break;
            }
            s.answer(r).unwrap();
        }
    };
    let mut whole = Session::new(&inst.model, None, opts.clone(), inst.model.prior().clone()).unwrap();
    run(&mut whole, &replies);
    assert_eq!(whole.rounds().len(), 4, "Boltzmann answers never make the belief certain");
    // Interrupted after two rounds: restore them from their beliefs alone.
    let mut first = Session::new(&inst.model, None, opts.clone(), inst.model.prior().clone()).unwrap();
    run(&mut first, &replies[..2]);
    let saved: Vec<(Reply, Belief, Belief)> =
        first.rounds().iter().map(|r| (r.reply, r.before.clone(), r.after.clone())).collect();
    let mut resumed = Session::new(&inst.model, None, opts, inst.model.prior().clone()).unwrap();
    resumed.restore(saved).unwrap();
    assert_eq!(resumed.rounds().len(), 2);
    run(&mut resumed, &replies[2..]);
    assert_eq!(resumed.belief(), whole.belief());
    for (a, b) in resumed.rounds().iter().zip(whole.rounds()).skip(2) {
        let (qa, qb) = (a.question.as_ref().unwrap(), b.question.as_ref().unwrap());
        assert_eq!(qa.result.evoi.to_bits(), qb.result.evoi.to_bits(), "round {}", a.round);
    }
    // Undo reaches back into the restored rounds.
    resumed.undo();
    resumed.undo();
    resumed.undo();
    assert_eq!(resumed.belief(), &whole.rounds()[0].after);
}

#[test]
fn fewer_options_than_asked_are_explained() {
    let inst = RockConfig::paper(5, RewardSetting::One).generate(9).unwrap();
    let opts = SessionOptions { k: 8, ..options(Method::Optimal, OperatorModel::noiseless()) };
    let mut belief = vec![0.0; 5];
    belief[1] = 0.5;
    belief[3] = 0.5;
    let mut s = Session::new(&inst.model, None, opts, Belief::from_weights(belief).unwrap()).unwrap();
    s.prepare().unwrap();
    let q = s.question().unwrap();
    assert!(q.options() <= 2);
    let note = q.fewer_note().unwrap();
    assert!(note.contains("have weight") || note.contains("distinct"), "{note}");
    assert!(matches!(
        Session::new(
            &inst.model,
            None,
            SessionOptions { k: 0, ..s.options().clone() },
            inst.model.prior().clone()
        ),
        Err(SessionError::NoOptions)
    ));
}
