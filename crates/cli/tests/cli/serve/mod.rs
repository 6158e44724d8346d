//! `evoi serve`: its HTTP API in process (a whole session against the library's posteriors,
//! every kind of bad request, the token, the session limit and idle expiry, and a downloaded
//! transcript that `evoi elicit --resume` accepts), and the page in headless Chromium.

use crate::common;

mod browser;
mod cdp;
mod http;
mod ranking;

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use common::{evoi, example, floats};
use evoi_domain_file::{Domain, load};
use evoi_methods::Settings;
use evoi_query::posterior;
use evoi_serve::{App, BODY_LIMIT, Listener, ServeOptions};
use evoi_session::{Reply, Session, SessionSettings, Status};
use http::{Reply as HttpReply, request};
use serde_json::{Value, json};

/// The session settings `evoi serve FILE --k K --beta BETA` uses: the library's defaults of a
/// session a person answers (about-equal 0.02, seed 0, the default method for the domain).
fn options_of(domain: &Domain, k: usize, beta: Option<f64>) -> SessionSettings {
    let base = SessionSettings::new(domain);
    SessionSettings { k, options: Settings { beta, ..base.options.clone() }, ..base }
}

/// A server running in this process on a free loopback port, stopped when dropped.
struct TestServer {
    base: String,
    token: String,
    domain: &'static Domain,
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl TestServer {
    fn start(
        file: &str,
        session: impl FnOnce(&Domain) -> SessionSettings,
        max_sessions: usize,
        idle: Duration,
    ) -> Self {
        let domain: &'static Domain = Box::leak(Box::new(load(&example(file)).expect("the example loads")));
        let options = ServeOptions { settings: session(domain), resume: None, max_sessions, idle };
        let token = evoi_serve::new_token().expect("a token");
        let app: &'static App<'static> =
            Box::leak(Box::new(App::new(domain, options, token.clone()).expect("the server starts")));
        let listener: &'static Listener =
            Box::leak(Box::new(Listener::bind("127.0.0.1", 0).expect("a free port")));
        let base = format!("http://{}", listener.addr());
        let stop = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&stop);
        let thread = std::thread::spawn(move || listener.run(app, 2, &flag).expect("the server runs"));
        Self { base, token, domain, stop, thread: Some(thread) }
    }

    /// A request carrying the token in its header.
    fn call(&self, method: &str, path: &str, body: Option<&Value>) -> HttpReply {
        let body = body.map(|b| b.to_string().into_bytes()).unwrap_or_default();
        request(&self.base, method, path, &[("X-Evoi-Token", &self.token)], &body)
    }
}

impl Drop for TestServer {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn rows(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().expect("a list of rows").iter().map(floats).collect()
}

#[test]
fn a_session_of_three_rounds_has_the_librarys_questions_and_posteriors_and_resumes_at_a_terminal() {
    // Beta 0.5: under a sharper operator the paths built for her settle the belief before a
    // fourth round.
    let server = TestServer::start(
        "rock-collection.toml",
        |d| options_of(d, 2, Some(0.5)),
        4,
        Duration::from_secs(600),
    );
    let domain = server.domain;
    let mut library = Session::new(domain, options_of(domain, 2, Some(0.5)), domain.model().prior().clone())
        .expect("a library session");
    let created = server.call("POST", "/api/sessions", None);
    assert_eq!(created.status, 201, "{}", created.text);
    let id = created.json["session"].as_str().expect("an id").to_string();
    let mut state = created.json;
    let answers = [json!(1), json!("="), json!(2)];
    for (round, answer) in answers.iter().enumerate() {
        assert_eq!(library.advance().expect("a question"), Status::Asking);
        let question = library.question().expect("open").clone();
        let shown = &state["question"];
        assert_eq!(shown["round"], round + 1);
        assert_eq!(state["belief"], json!(library.belief().probabilities()), "round {}", round + 1);
        let summary = library.belief().summary(0);
        assert_eq!(state["belief_summary"]["support"], json!(summary.support));
        assert_eq!(state["belief_summary"]["effective_size"], json!(summary.effective_size));
        assert_eq!(state["belief_summary"]["entropy"], json!(summary.entropy));
        let responses: Vec<Vec<f64>> =
            (0..domain.model().num_candidates()).map(|r| question.result.responses.row(r).to_vec()).collect();
        assert_eq!(rows(&shown["responses"]), responses, "round {}: the question's responses", round + 1);
        assert_eq!(rows(&shown["scores"]), question.scores);
        assert_eq!(shown["evoi"].as_f64(), Some(question.result.evoi));
        let reply = match answer.as_u64() {
            Some(j) => Reply::Option(j as usize - 1),
            None => Reply::NoPreference,
        };
        let index = match reply {
            Reply::Option(j) => j,
            Reply::NoPreference => question.options(),
            Reply::Ranking(_) => unreachable!("this test answers single options"),
        };
        let expected = posterior(&question.belief, &question.result.responses, index)
            .expect("a valid answer")
            .expect("an answer some candidate gives");
        library.answer(reply).expect("answered");
        assert_eq!(library.belief(), &expected);
        let answered = server.call(
            "POST",
            &format!("/api/sessions/{id}/answer"),
            Some(&json!({ "answer": answer, "round": round + 1 })),
        );
        assert_eq!(answered.status, 200, "{}", answered.text);
        state = answered.json;
        assert_eq!(floats(&state["belief"]), expected.probabilities(), "round {}: the posterior", round + 1);
        assert_eq!(state["answered"], round + 1);
        assert_eq!(state["history"][round]["answer"], *answer);
    }
    // Undo restores the belief before the last answer exactly and asks its question again.
    let undone = server.call("POST", &format!("/api/sessions/{id}/undo"), None);
    assert_eq!(undone.status, 200, "{}", undone.text);
    library.undo().expect("a round to take back");
    assert_eq!(floats(&undone.json["belief"]), library.belief().probabilities());
    assert_eq!(undone.json["question"]["round"], 3);
    let again =
        server.call("POST", &format!("/api/sessions/{id}/answer"), Some(&json!({ "answer": 2, "round": 3 })));
    assert_eq!(again.json["belief"], state["belief"], "the same answer again gives the same posterior");
    // A second tab's answer to round 3, sent before it saw the first's: 409 with round 4's
    // question, and nothing recorded.
    let stale =
        server.call("POST", &format!("/api/sessions/{id}/answer"), Some(&json!({ "answer": 1, "round": 3 })));
    assert_eq!(stale.status, 409, "{}", stale.text);
    assert!(stale.json["error"].as_str().is_some_and(|e| e.contains("round 3") && e.contains("round 4")));
    assert_eq!(stale.json["state"]["question"]["round"], 4, "{}", stale.text);
    assert_eq!(stale.json["state"]["answered"], 3);

    // The transcript downloads as `evoi-transcript/2`, and the terminal continues it alone.
    let got = server.call("GET", &format!("/api/sessions/{id}/transcript"), None);
    assert_eq!(got.status, 200);
    assert!(got.headers.to_ascii_lowercase().contains("content-disposition: attachment"), "{}", got.headers);
    assert_eq!(got.json["schema"], "evoi-transcript/2");
    assert_eq!(got.json["rounds"].as_array().map(Vec::len), Some(3));
    let path = std::env::temp_dir().join(format!("evoi-serve-{}-transcript.json", std::process::id()));
    std::fs::write(&path, &got.body).expect("a scratch file");
    let file = example("rock-collection.toml");
    let (stdout, stderr, ok) = evoi(
        &["elicit", file.to_str().expect("a UTF-8 path"), "--resume", path.to_str().expect("UTF-8")],
        b"q\n",
    );
    let _ = std::fs::remove_file(&path);
    assert!(ok, "{stdout}\n{stderr}");
    assert!(stdout.contains("Resumed after 3 answered rounds"), "{stdout}");

    // Finishing shows the plan optimal for the final belief, with its values.
    let finished = server.call("POST", &format!("/api/sessions/{id}/finish"), None);
    assert_eq!(finished.json["status"], "done");
    let belief = evoi_query::Belief::new(floats(&finished.json["belief"])).expect("a belief");
    let plan = domain.model().optimal_for(&belief).expect("a plan").policy;
    assert_eq!(floats(&finished.json["plan"]["values"]), domain.model().values(&plan).expect("values"));
    let late =
        server.call("POST", &format!("/api/sessions/{id}/answer"), Some(&json!({ "answer": 1, "round": 4 })));
    assert_eq!(late.status, 409, "{}", late.text);
}

#[test]
fn the_token_is_required_on_every_route() {
    let server =
        TestServer::start("custom-world.toml", |d| options_of(d, 2, None), 4, Duration::from_secs(600));
    for path in ["/", "/api/domain", "/api/sessions/x", "/nothing"] {
        let none = request(&server.base, "GET", path, &[], b"");
        assert_eq!(none.status, 403, "{path}: {}", none.text);
        assert!(none.json["error"].as_str().is_some_and(|e| e.contains("token")), "{}", none.text);
        let wrong = request(&server.base, "GET", path, &[("X-Evoi-Token", "0123")], b"");
        assert_eq!(wrong.status, 403, "{path}");
        let near = format!("{}0", server.token);
        assert_eq!(request(&server.base, "GET", &format!("{path}?token={near}"), &[], b"").status, 403);
    }
    let post = request(&server.base, "POST", "/api/sessions", &[], b"");
    assert_eq!(post.status, 403);
    let page = request(&server.base, "GET", &format!("/?token={}", server.token), &[], b"");
    assert_eq!(page.status, 200);
    assert!(page.headers.contains("Content-Security-Policy: default-src 'none';"), "{}", page.headers);
    // The SVG namespace is a name, not an address; nothing else names another host.
    let text = page.text.replace("http://www.w3.org/2000/svg", "");
    assert!(
        !text.contains("http://") && !text.contains("https://") && !text.contains("//cdn"),
        "the page requests nothing outside"
    );
    assert!(!text.contains(" src=") && !text.contains("stylesheet"), "the page loads no further file");
    assert_eq!(server.call("GET", "/api/domain", None).json["grid"]["width"], 4);

    // A real session cannot be driven, read or closed without the token.
    let id = server.call("POST", "/api/sessions", None).json["session"].as_str().expect("an id").to_string();
    for (method, path, body) in [
        ("POST", format!("/api/sessions/{id}/answer"), &b"{\"answer\": 1, \"round\": 1}"[..]),
        ("POST", format!("/api/sessions/{id}/undo"), b""),
        ("POST", format!("/api/sessions/{id}/finish"), b""),
        ("GET", format!("/api/sessions/{id}/transcript"), b""),
        ("GET", format!("/api/sessions/{id}"), b""),
        ("DELETE", format!("/api/sessions/{id}"), b""),
    ] {
        let refused = request(&server.base, method, &path, &[("X-Evoi-Token", "nope")], body);
        assert_eq!(refused.status, 403, "{method} {path}");
    }
    let state = server.call("GET", &format!("/api/sessions/{id}"), None);
    assert_eq!((state.json["answered"].clone(), state.json["status"].clone()), (json!(0), json!("asking")));
}

#[test]
fn a_huge_or_slow_request_is_refused_and_the_server_keeps_answering() {
    let server =
        TestServer::start("custom-world.toml", |d| options_of(d, 2, None), 4, Duration::from_secs(600));
    let host = server.base.trim_start_matches("http://").to_string();
    for length in ["18446744073709551615", "4611686018427387904", "99999999999999999999999"] {
        for token in [server.token.as_str(), "wrong"] {
            let head = format!(
                "POST /api/sessions/x/answer HTTP/1.1\r\nHost: {host}\r\nX-Evoi-Token: {token}\r\nContent-Length: {length}\r\n\r\n"
            );
            let reply = http::send(&server.base, &head, b"{\"answer\": 1}");
            let expected = match (token == server.token, length.len() > 20) {
                (_, true) => 400,
                (true, false) => 413,
                (false, false) => 403,
            };
            assert_eq!(reply.status, expected, "Content-Length {length}, token {token}: {}", reply.text);
        }
    }
    // Without the token, a declared body is not waited for.
    let start = std::time::Instant::now();
    let head = format!("POST /api/sessions HTTP/1.1\r\nHost: {host}\r\nContent-Length: 1000\r\n\r\n");
    assert_eq!(http::send(&server.base, &head, b"").status, 403);
    assert!(start.elapsed() < evoi_serve::REQUEST_TIME, "refused at once");
    // A head that never ends is cut at its limit.
    let long = format!(
        "GET /?token={} HTTP/1.1\r\nX-Long: {}\r\n",
        server.token,
        "a".repeat(evoi_serve::HEAD_LIMIT)
    );
    assert_eq!(http::send(&server.base, &long, b"").status, 431);
    // Not HTTP at all.
    assert_eq!(http::send(&server.base, "\x01\x02 nonsense\r\n\r\n", b"").status, 400);
    // Still serving.
    assert_eq!(server.call("GET", "/api/domain", None).status, 200);
    assert_eq!(server.call("POST", "/api/sessions", None).status, 201);
}

#[test]
fn bad_requests_get_json_errors_with_4xx_statuses() {
    let server =
        TestServer::start("custom-world.toml", |d| options_of(d, 2, Some(1.0)), 4, Duration::from_secs(600));
    let id = server.call("POST", "/api/sessions", None).json["session"].as_str().expect("an id").to_string();
    let answer = format!("/api/sessions/{id}/answer");
    let raw = |method: &str, path: &str, body: &[u8]| {
        request(&server.base, method, path, &[("X-Evoi-Token", &server.token)], body)
    };
    let cases: Vec<(&str, HttpReply, u16)> = vec![
        ("malformed JSON", raw("POST", &answer, b"{\"answer\": "), 400),
        ("not an answer", raw("POST", &answer, b"{\"answer\": \"maybe\", \"round\": 1}"), 400),
        ("an unknown field", raw("POST", &answer, b"{\"answer\": 1, \"round\": 1, \"x\": 2}"), 400),
        ("no round", raw("POST", &answer, b"{\"answer\": 1}"), 400),
        ("a negative option", raw("POST", &answer, b"{\"answer\": -1, \"round\": 1}"), 400),
        ("option 0", raw("POST", &answer, b"{\"answer\": 0, \"round\": 1}"), 422),
        ("option 3 of 2", raw("POST", &answer, b"{\"answer\": 3, \"round\": 1}"), 422),
        ("another round's question", raw("POST", &answer, b"{\"answer\": 1, \"round\": 2}"), 409),
        ("a top-level array", raw("POST", &answer, b"[1, 1]"), 400),
        ("a body over the limit", raw("POST", &answer, &vec![b' '; BODY_LIMIT + 1]), 413),
        (
            "an unknown session",
            raw("POST", "/api/sessions/0000/answer", b"{\"answer\": 1, \"round\": 1}"),
            404,
        ),
        ("an unknown route", raw("GET", "/api/nothing", b""), 404),
        ("a wrong method", raw("PUT", &format!("/api/sessions/{id}"), b""), 405),
        ("an unknown session route", raw("POST", &format!("/api/sessions/{id}/nothing"), b""), 404),
        ("undo before any answer", raw("POST", &format!("/api/sessions/{id}/undo"), b""), 409),
    ];
    for (what, reply, status) in cases {
        assert_eq!(reply.status, status, "{what}: {}", reply.text);
        assert_eq!(reply.json["status"], status, "{what}");
        assert!(reply.json["error"].as_str().is_some_and(|e| !e.is_empty()), "{what}: {}", reply.text);
    }
    // None of them changed the session.
    let state = server.call("GET", &format!("/api/sessions/{id}"), None);
    assert_eq!(state.json["answered"], 0);
    assert_eq!(state.json["belief"], json!([0.5, 0.5]));
    let chunked = http::request_chunked(&server.base, &answer, &server.token, &vec![b' '; 3 * BODY_LIMIT]);
    assert_eq!(chunked.status, 411, "a chunked body: {}", chunked.text);
    assert_eq!(server.call("GET", &format!("/api/sessions/{id}"), None).json["answered"], 0);
}

#[test]
fn about_equal_is_refused_when_it_is_off() {
    let off = TestServer::start(
        "custom-world.toml",
        |d| {
            let mut o = options_of(d, 2, None);
            o.options.about_equal = None;
            o
        },
        2,
        Duration::from_secs(600),
    );
    let created = off.call("POST", "/api/sessions", None);
    assert_eq!(created.json["question"]["about_equal"], false, "{}", created.text);
    let id = created.json["session"].as_str().expect("an id").to_string();
    let refused =
        off.call("POST", &format!("/api/sessions/{id}/answer"), Some(&json!({ "answer": "=", "round": 1 })));
    assert_eq!(refused.status, 422, "{}", refused.text);
    assert_eq!(off.call("GET", &format!("/api/sessions/{id}"), None).json["answered"], 0);
}

#[test]
fn sessions_are_bounded_in_number_and_expire_when_idle() {
    let server =
        TestServer::start("tabular.toml", |d| options_of(d, 2, Some(1.0)), 2, Duration::from_secs(3));
    let a = server.call("POST", "/api/sessions", None);
    let b = server.call("POST", "/api/sessions", None);
    assert_eq!((a.status, b.status), (201, 201));
    // A tabular model's options are state sequences, with no cells.
    let option = &a.json["question"]["options"][0];
    assert!(
        option["cells"].is_null() && option["states"].as_array().is_some_and(|s| !s.is_empty()),
        "{option}"
    );
    assert!(server.call("GET", "/api/domain", None).json["grid"].is_null());
    let full = server.call("POST", "/api/sessions", None);
    assert_eq!(full.status, 429, "{}", full.text);
    std::thread::sleep(Duration::from_millis(3500));
    let id = a.json["session"].as_str().expect("an id");
    let gone = server.call("GET", &format!("/api/sessions/{id}"), None);
    assert_eq!(gone.status, 404, "an idle session expires: {}", gone.text);
    let c = server.call("POST", "/api/sessions", None);
    assert_eq!(c.status, 201, "expired sessions free their room");
    // Closing a session frees its room at once.
    let id = c.json["session"].as_str().expect("an id");
    assert_eq!(server.call("POST", "/api/sessions", None).status, 201, "b expired too");
    assert_eq!(server.call("POST", "/api/sessions", None).status, 429);
    assert_eq!(server.call("DELETE", &format!("/api/sessions/{id}"), None).status, 200);
    assert_eq!(server.call("GET", &format!("/api/sessions/{id}"), None).status, 404);
    assert_eq!(server.call("POST", "/api/sessions", None).status, 201);
}

#[test]
fn undo_after_finish_asks_again_without_losing_an_answer() {
    let server =
        TestServer::start("custom-world.toml", |d| options_of(d, 2, Some(1.0)), 2, Duration::from_secs(600));
    let id = server.call("POST", "/api/sessions", None).json["session"].as_str().expect("an id").to_string();
    let finished = server.call("POST", &format!("/api/sessions/{id}/finish"), None);
    assert_eq!(
        (finished.json["status"].clone(), finished.json["can_undo"].clone()),
        (json!("done"), json!(true))
    );
    let again = server.call("POST", &format!("/api/sessions/{id}/undo"), None);
    assert_eq!(again.json["status"], "asking", "{}", again.text);
    assert_eq!(again.json["question"]["round"], 1);
    let answered =
        server.call("POST", &format!("/api/sessions/{id}/answer"), Some(&json!({ "answer": 1, "round": 1 })));
    let belief = answered.json["belief"].clone();
    server.call("POST", &format!("/api/sessions/{id}/finish"), None);
    let resumed = server.call("POST", &format!("/api/sessions/{id}/undo"), None);
    assert_eq!((resumed.json["answered"].clone(), resumed.json["belief"].clone()), (json!(1), belief));
    assert_eq!(resumed.json["question"]["round"], 2);
    let undone = server.call("POST", &format!("/api/sessions/{id}/undo"), None);
    assert_eq!(undone.json["answered"], 0);
    assert_eq!(undone.json["belief"], json!([0.5, 0.5]));
}

/// `count` connections that send the first byte of a head, then nothing.
fn tricklers(base: &str, count: usize) -> Vec<std::net::TcpStream> {
    use std::io::Write as _;
    let addr = base.trim_start_matches("http://");
    (0..count)
        .map(|_| {
            let mut s = std::net::TcpStream::connect(addr).expect("a connection");
            s.write_all(b"G").expect("one byte");
            s
        })
        .collect()
}

#[test]
fn clients_that_trickle_without_the_token_hold_no_worker() {
    use std::io::Read as _;
    // Two workers; twenty connections that trickle a head once held both for 10 s each, and
    // queued the rest, so that valid requests got 503 or waited.
    let server =
        TestServer::start("custom-world.toml", |d| options_of(d, 2, None), 4, Duration::from_secs(600));
    let slow = tricklers(&server.base, 20);
    std::thread::sleep(Duration::from_millis(200));
    for _ in 0..5 {
        let reply = server.call("GET", "/api/domain", None);
        assert_eq!(reply.status, 200, "{}", reply.text);
    }
    // Their head time over, the server dropped them (end of file, or a reset).
    for mut s in slow {
        s.set_read_timeout(Some(evoi_serve::HEAD_TIME * 5)).expect("a timeout");
        let mut byte = [0u8; 1];
        let read = s.read(&mut byte);
        assert!(
            matches!(read, Ok(0))
                || read.as_ref().is_err_and(|e| e.kind() != std::io::ErrorKind::WouldBlock
                    && e.kind() != std::io::ErrorKind::TimedOut),
            "{read:?}"
        );
    }
}

/// A soak (run by hand: `EVOI_SOAK_SECONDS=60 cargo test -p evoi-cli --test cli -- --ignored
/// serve::soak --nocapture`): 20 connections trickling heads without the token, renewed as
/// the server drops them, and two clients racing to answer one session, while a third times
/// valid requests; prints the latencies' percentiles and checks that no valid request failed.
#[test]
#[ignore = "a soak of a minute; run by hand"]
fn soak() {
    use std::time::Instant;
    let seconds: u64 = std::env::var("EVOI_SOAK_SECONDS").ok().and_then(|s| s.parse().ok()).unwrap_or(10);
    let server =
        TestServer::start("custom-world.toml", |d| options_of(d, 2, None), 64, Duration::from_secs(600));
    let end = Instant::now() + Duration::from_secs(seconds);
    let id = server.call("POST", "/api/sessions", None).json["session"].as_str().expect("an id").to_string();
    let (conflicts, answers) =
        (std::sync::atomic::AtomicUsize::new(0), std::sync::atomic::AtomicUsize::new(0));
    let latencies = std::thread::scope(|scope| {
        scope.spawn(|| {
            while Instant::now() < end {
                let batch = tricklers(&server.base, 20);
                std::thread::sleep(evoi_serve::HEAD_TIME + Duration::from_millis(100));
                drop(batch);
            }
        });
        for _ in 0..2 {
            scope.spawn(|| {
                while Instant::now() < end {
                    let state = server.call("GET", &format!("/api/sessions/{id}"), None).json;
                    let Some(round) = state["question"]["round"].as_u64() else {
                        server.call("POST", &format!("/api/sessions/{id}/undo"), None);
                        continue;
                    };
                    let body = json!({ "answer": 1, "round": round });
                    let reply = server.call("POST", &format!("/api/sessions/{id}/answer"), Some(&body));
                    match reply.status {
                        200 => answers.fetch_add(1, Ordering::Relaxed),
                        409 => conflicts.fetch_add(1, Ordering::Relaxed),
                        other => panic!("a racing answer got {other}: {}", reply.text),
                    };
                }
            });
        }
        let mut latencies = Vec::new();
        while Instant::now() < end {
            let start = Instant::now();
            let reply = server.call("GET", "/api/domain", None);
            latencies.push(start.elapsed());
            assert_eq!(reply.status, 200, "{}", reply.text);
            std::thread::sleep(Duration::from_millis(20));
        }
        latencies
    });
    let mut sorted = latencies.clone();
    sorted.sort();
    let at = |q: f64| sorted[((sorted.len() - 1) as f64 * q) as usize];
    println!(
        "{} valid requests in {seconds} s: p50 {:?}, p99 {:?}, max {:?}; racing answers: {} counted, {} refused 409",
        sorted.len(),
        at(0.5),
        at(0.99),
        sorted[sorted.len() - 1],
        answers.load(Ordering::Relaxed),
        conflicts.load(Ordering::Relaxed)
    );
    assert!(at(0.99) < Duration::from_secs(1), "p99 {:?}", at(0.99));
}
