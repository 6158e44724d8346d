//! A 2-candidate, 2-policy query with every number worked out by hand.

use evoi_mdp::{ActionId, MdpBuilder, Policy, Reward, StateId};
use evoi_query::{
    Belief, OperatorModel, QueryError, QuerySize, ResponseModel, RewardUncertainMdp, conditional_entropy,
    epu, eus, eus_noiseless, evoi, posterior, response_probabilities, score_policy_query,
};

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

/// One decision, then the end. V_r^{pi_j}: r0 = (3, 1), r1 = (0, 2); psi = (0.6, 0.4).
fn example() -> (RewardUncertainMdp, [Policy; 2]) {
    let (s0, end) = (StateId::new(0), StateId::new(1));
    let mut b = MdpBuilder::new(2, 2);
    b.transition(s0, ActionId::new(0), &[(end, 1.0)])
        .transition(s0, ActionId::new(1), &[(end, 1.0)])
        .terminal(end)
        .start(s0);
    let mdp = b.build().unwrap();
    let r0 = Reward::new(&mdp, vec![3.0, 1.0, 0.0, 0.0]).unwrap();
    let r1 = Reward::new(&mdp, vec![0.0, 2.0, 0.0, 0.0]).unwrap();
    let policies = [0, 1].map(|a| Policy::new(&mdp, vec![ActionId::new(a); 2]).unwrap());
    let model = RewardUncertainMdp::new(mdp, &[r0, r1], Belief::new(vec![0.6, 0.4]).unwrap()).unwrap();
    (model, policies)
}

#[test]
fn noiseless_numbers() {
    let (model, q) = example();
    let psi = model.prior().clone();
    // Mean reward: a0 = 0.6 * 3 = 1.8, a1 = 0.6 + 0.8 = 1.4, so V*(psi) = 1.8.
    assert!(close(model.prior_value().unwrap(), 1.8));
    let score = score_policy_query(&model, &psi, &q, OperatorModel::noiseless()).unwrap();
    assert_eq!(score.values.row(0), &[3.0, 1.0]);
    assert_eq!(score.values.row(1), &[0.0, 2.0]);
    // r0 picks pi_0, r1 picks pi_1.
    assert_eq!(score.responses.row(0), &[1.0, 0.0]);
    assert_eq!(score.responses.row(1), &[0.0, 1.0]);
    assert_eq!(response_probabilities(&psi, &score.responses).unwrap(), vec![0.6, 0.4]);
    assert_eq!(posterior(&psi, &score.responses, 0).unwrap().unwrap().probabilities(), &[1.0, 0.0]);
    assert_eq!(posterior(&psi, &score.responses, 1).unwrap().unwrap().probabilities(), &[0.0, 1.0]);
    // EUS = 0.6 * 3 + 0.4 * 2 = 2.6 = EPU; EVOI = 2.6 - 1.8 = 0.8.
    assert!(close(score.eus, 2.6) && close(score.epu, 2.6) && close(score.evoi, 0.8), "{score:?}");
    assert!(close(eus_noiseless(&psi, &score.values).unwrap(), 2.6));
    // The answer reveals the candidate, so it leaves no doubt about itself.
    assert!(close(conditional_entropy(&psi, &score.responses, &score.responses).unwrap(), 0.0));
}

#[test]
fn a_query_of_one_policy_is_worth_nothing() {
    let (model, q) = example();
    let score = score_policy_query(&model, model.prior(), &q[..1], OperatorModel::noiseless()).unwrap();
    assert!(close(score.eus, 1.8) && close(score.epu, 1.8) && close(score.evoi, 0.0));
}

#[test]
fn boltzmann_numbers() {
    let (model, q) = example();
    let psi = model.prior().clone();
    let score = score_policy_query(&model, &psi, &q, OperatorModel::boltzmann(1.0).unwrap()).unwrap();
    // P(0 | r0) = e^3 / (e^3 + e) = 0.8807970779778824; P(0 | r1) = 1 / (1 + e^2) = 0.11920292202211755.
    assert!(close(score.responses.likelihood(0, 0), 0.8807970779778824));
    assert!(close(score.responses.likelihood(1, 0), 0.11920292202211755));
    let p = response_probabilities(&psi, &score.responses).unwrap();
    assert!(close(p[0], 0.5761594155955764) && close(p[1], 1.0 - 0.5761594155955764));
    let post0 = posterior(&psi, &score.responses, 0).unwrap().unwrap();
    assert!(close(post0.probabilities()[0], 0.9172430971043684));
    let post1 = posterior(&psi, &score.responses, 1).unwrap().unwrap();
    assert!(close(post1.probabilities()[0], 0.16874682568157595));
    // Each posterior still prefers the policy of its answer, so EPU = EUS = 2.361594155955765.
    assert!(close(score.eus, 2.361594155955765) && close(score.epu, 2.361594155955765), "{score:?}");
    assert!(close(score.evoi, 2.361594155955765 - 1.8));
    // beta = 0: answers say nothing.
    let random = score_policy_query(&model, &psi, &q, OperatorModel::boltzmann(0.0).unwrap()).unwrap();
    assert!(close(random.evoi, 0.0));
}

#[test]
fn no_preference_answer() {
    let (model, q) = example();
    let psi = model.prior().clone();
    // r0's gap is 2, r1's is 2: a threshold of 2 makes both say "no preference".
    let both = OperatorModel::noiseless().with_no_preference(2.0).unwrap();
    let score = score_policy_query(&model, &psi, &q, both).unwrap();
    assert_eq!(score.responses.num_responses(), 3);
    assert_eq!(response_probabilities(&psi, &score.responses).unwrap(), vec![0.0, 0.0, 1.0]);
    assert!(posterior(&psi, &score.responses, 0).unwrap().is_none());
    // Nothing is learnt; the robot keeps the query's better option under the prior, pi_0 (1.8).
    assert!(close(score.evoi, 0.0) && close(score.eus, 1.8) && close(score.epu, 1.8), "{score:?}");
    // Below the gap the model is the noiseless one plus an unused answer.
    let none = OperatorModel::noiseless().with_no_preference(1.0).unwrap();
    let score = score_policy_query(&model, &psi, &q, none).unwrap();
    assert!(close(score.evoi, 0.8));
    assert!(OperatorModel::noiseless().with_no_preference(-1.0).is_err());
}

#[test]
fn no_preference_keeps_eus_below_epu_with_negative_values() {
    // Both options are worth -1 to the only candidate: she has no preference, the robot keeps
    // one of the options, so EUS = EPU = -1 (crediting the answer with 0 would make EUS > EPU).
    let (s0, end) = (StateId::new(0), StateId::new(1));
    let mut b = MdpBuilder::new(2, 2);
    b.transition(s0, ActionId::new(0), &[(end, 1.0)])
        .transition(s0, ActionId::new(1), &[(end, 1.0)])
        .terminal(end)
        .start(s0);
    let mdp = b.build().unwrap();
    let r = Reward::new(&mdp, vec![-1.0, -1.0, 0.0, 0.0]).unwrap();
    let q = [0, 1].map(|a| Policy::new(&mdp, vec![ActionId::new(a); 2]).unwrap());
    let model = RewardUncertainMdp::new(mdp, &[r], Belief::uniform(1).unwrap()).unwrap();
    let operator = OperatorModel::noiseless().with_no_preference(0.5).unwrap();
    let score = score_policy_query(&model, model.prior(), &q, operator).unwrap();
    assert_eq!(score.responses.row(0), &[0.0, 0.0, 1.0]);
    assert!(close(score.eus, -1.0) && close(score.epu, -1.0), "{score:?}");
}

#[test]
fn bad_inputs_are_typed_errors() {
    assert_eq!(Belief::new(vec![]), Err(QueryError::EmptyBelief));
    assert!(matches!(Belief::new(vec![0.5, 0.6]), Err(QueryError::NotNormalised { .. })));
    assert!(matches!(Belief::new(vec![1.5, -0.5]), Err(QueryError::BadProbability { .. })));
    assert!(matches!(Belief::new(vec![f64::NAN, 1.0]), Err(QueryError::BadProbability { .. })));
    assert_eq!(Belief::from_weights(vec![0.0, 0.0]), Err(QueryError::ZeroBelief));
    assert!(matches!(Belief::from_weights(vec![f64::MAX, f64::MAX]), Err(QueryError::BadProbability { .. })));
    assert_eq!(Belief::from_weights(vec![1.0, 3.0]).unwrap().probabilities(), &[0.25, 0.75]);
    assert_eq!(Belief::uniform(0), Err(QueryError::EmptyBelief));
    assert_eq!(QuerySize::new(0, 5), Err(QueryError::EmptyQuery));
    assert_eq!(QuerySize::new(6, 5), Err(QueryError::QueryTooLarge { k: 6, n: 5 }));
    assert_eq!(QuerySize::new(5, 5).unwrap().get(), 5);
    assert!(OperatorModel::boltzmann(f64::NAN).is_err() && OperatorModel::boltzmann(-1.0).is_err());
    assert_eq!(ResponseModel::from_likelihoods(2, 0, vec![]), Err(QueryError::EmptyQuery));
    assert!(matches!(
        ResponseModel::from_likelihoods(2, 2, vec![1.0, 0.0, 0.5]),
        Err(QueryError::Dimension { .. })
    ));
    assert!(matches!(
        ResponseModel::from_likelihoods(2, 2, vec![1.0, 0.0, 0.5, 0.6]),
        Err(QueryError::NotNormalised { .. })
    ));
    let (model, q) = example();
    // Mismatched dimensions.
    let three = Belief::uniform(3).unwrap();
    assert!(matches!(model.best_value(&three), Err(QueryError::Dimension { .. })));
    let score = score_policy_query(&model, model.prior(), &q, OperatorModel::noiseless()).unwrap();
    assert!(matches!(eus(&three, &score.responses, &score.values), Err(QueryError::Dimension { .. })));
    assert!(matches!(epu(&model, &three, &score.responses), Err(QueryError::Dimension { .. })));
    assert!(matches!(evoi(&model, &three, &score.responses), Err(QueryError::Dimension { .. })));
    assert!(matches!(posterior(model.prior(), &score.responses, 2), Err(QueryError::Dimension { .. })));
    assert!(matches!(
        score_policy_query(&model, model.prior(), &[], OperatorModel::noiseless()),
        Err(QueryError::EmptyQuery)
    ));
    assert!(matches!(model.clone().with_prior(three), Err(QueryError::Dimension { .. })));
}

#[test]
fn errors_are_send_and_sync() {
    fn check<T: Send + Sync + std::error::Error + 'static>() {}
    check::<QueryError>();
}
