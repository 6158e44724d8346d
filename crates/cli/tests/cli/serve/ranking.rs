//! Ranked answers through `evoi serve`'s API: a list of option numbers, best first, gives the
//! library's posterior for that ranking; a bad one or one to a two-option question is a 422.
//! (The page's ranking, clicked in headless Chromium, is tested in `browser.rs`.)

use std::time::Duration;

use evoi_methods::Method;
use evoi_session::{Answered, Session, SessionSettings, Status};
use serde_json::json;

use super::common::floats;
use super::{TestServer, options_of};

/// `evoi serve rock-collection.toml --k 3 --method greedy`'s session settings.
pub(super) fn greedy_of_three(domain: &evoi_domain::Domain) -> SessionSettings {
    SessionSettings { method: Method::Greedy, ..options_of(domain, 3, None) }
}

/// The order of the open question's options by candidate 0's scores, best first (ties to the
/// lower option): a ranking the noiseless operator gives when she holds candidate 0's reward.
pub(super) fn own_order(session: &Session<'_>) -> Vec<usize> {
    let scores = &session.question().expect("open").scores[0];
    let mut order: Vec<usize> = (0..scores.len()).collect();
    order.sort_by(|&a, &b| scores[b].total_cmp(&scores[a]));
    order
}

#[test]
fn the_api_takes_a_ranking_and_gives_the_librarys_posterior() {
    let server = TestServer::start("rock-collection.toml", greedy_of_three, 2, Duration::from_secs(600));
    let created = server.call("POST", "/api/sessions", None);
    assert_eq!(created.json["question"]["ranking"], true, "{}", created.text);
    let id = created.json["session"].as_str().expect("an id").to_string();
    let path = format!("/api/sessions/{id}/answer");
    for (bad, says) in [
        (json!([1, 1, 2]), "a ranking orders each of the question's 3 options once"),
        (json!([1, 2]), "a ranking orders each of the question's 3 options once"),
        (json!([1, 2, 3, 4]), "a ranking orders each of the question's 3 options once"),
        (json!([0, 1, 2]), "answer [0, 1, 2]: options are numbered from 1"),
    ] {
        let refused = server.call("POST", &path, Some(&json!({ "answer": bad, "round": 1 })));
        assert_eq!(refused.status, 422, "{bad}: {}", refused.text);
        assert!(refused.json["error"].as_str().is_some_and(|e| e.contains(says)), "{}", refused.text);
    }
    let mut library =
        Session::new(server.domain, greedy_of_three(server.domain), server.domain.model().prior().clone())
            .expect("a library session");
    assert_eq!(library.advance().expect("a question"), Status::Asking);
    let order = own_order(&library);
    let numbers: Vec<usize> = order.iter().map(|j| j + 1).collect();
    let answered = server.call("POST", &path, Some(&json!({ "answer": numbers, "round": 1 })));
    assert_eq!(answered.status, 200, "{}", answered.text);
    let reply = library.question().expect("open").ranking_reply(&order).expect("a ranking");
    assert_eq!(library.answer(reply).expect("answered"), Answered::Counted);
    assert_ne!(library.belief(), server.domain.model().prior(), "the ranking moves the belief");
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&floats(&answered.json["belief"])), bits(library.belief().probabilities()));
    assert_eq!(answered.json["history"][0]["answer"], json!(numbers));

    // A question of two options takes no ranking.
    let two = TestServer::start(
        "rock-collection.toml",
        |d| SessionSettings { method: Method::Greedy, ..options_of(d, 2, None) },
        2,
        Duration::from_secs(600),
    );
    let created = two.call("POST", "/api/sessions", None);
    assert_eq!(created.json["question"]["ranking"], false, "{}", created.text);
    let id = created.json["session"].as_str().expect("an id").to_string();
    let refused = two.call(
        "POST",
        &format!("/api/sessions/{id}/answer"),
        Some(&json!({ "answer": [2, 1], "round": 1 })),
    );
    assert_eq!(refused.status, 422, "{}", refused.text);
}
