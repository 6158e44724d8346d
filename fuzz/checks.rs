//! The checks of the fuzz targets, shared with the workspace test that replays the corpora
//! (`crates/cli/tests/cli/fuzz_corpus.rs`), so that CI runs them on stable Rust.

/// The domain-file loader on any text: a model or a typed error, never a panic, an abort or a
/// hang (the size budget bounds what an accepted file may cost).
pub(crate) fn domain_file(data: &[u8]) {
    if let Ok(text) = std::str::from_utf8(data)
        && let Ok(domain) = evoi_domain_file::load_str(text, "fuzz.toml")
    {
        assert_eq!(domain.candidate_names().len(), domain.model().num_candidates());
    }
}

/// The answer reader and parser on any bytes: each line is kept to a bounded length, read as
/// UTF-8 (invalid bytes replaced), and parsed to stop, an option in range, several in range
/// (a ranking, which the question checks), about equal, undo, values, or an echo of at most 40
/// characters.
pub(crate) fn answer(data: &[u8]) {
    let Some((&m, rest)) = data.split_first() else { return };
    let m = usize::from(m % 9) + 1;
    let mut input = std::io::Cursor::new(rest);
    let mut lines = 0;
    while let Some(line) = evoi_cli::read_answer(&mut input).expect("reading from memory") {
        lines += 1;
        assert!(line.len() <= 3 * evoi_cli::MAX_ANSWER_BYTES, "a kept line is bounded");
        match evoi_cli::parse_answer(&line, m) {
            evoi_cli::Answer::Stop => assert!(line.trim().eq_ignore_ascii_case("q")),
            evoi_cli::Answer::Option(j) => assert!(j < m),
            evoi_cli::Answer::Ranking(order) => assert!(order.len() >= 2 && order.iter().all(|&j| j < m)),
            evoi_cli::Answer::AboutEqual => assert_eq!(line.trim(), "="),
            evoi_cli::Answer::Undo => assert!(line.trim().eq_ignore_ascii_case("u")),
            evoi_cli::Answer::Values => assert_eq!(line.trim(), "?"),
            evoi_cli::Answer::Invalid(echo) => assert!(echo.chars().count() <= 2 + 10 * 40 + 3),
        }
    }
    assert!(lines <= rest.len());
}

/// The query record's round trip: a record with arbitrary names and numbers serialises, and
/// reads back into the same record when its numbers are finite (the library's always are); a
/// non-finite number is written as null and refused on reading, never read as another number.
pub(crate) fn json_round_trip(data: &[u8]) {
    use evoi_session::{OperatorRecord, OptionRecord, QueryRecord};
    let (floats, text) = data.split_at(data.len().min(64));
    let f: Vec<f64> = floats.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect();
    let get = |i: usize| f.get(i).copied().unwrap_or(0.0);
    let name = String::from_utf8_lossy(text).into_owned();
    let q = QueryRecord {
        schema: evoi_session::QUERY_SCHEMA.to_string(),
        method: evoi_methods::Method::Greedy,
        kind: evoi_methods::QueryKind::Policy,
        k: 1,
        asked_for: 2,
        fewer_note: Some(name.clone()),
        seed: 7,
        operator: OperatorRecord {
            beta: None,
            about_equal_threshold: Some(get(0)),
            description: name.clone(),
        },
        candidates: vec![name.clone(), name.chars().rev().collect()],
        belief: vec![get(0), get(1)],
        start: None,
        options: vec![OptionRecord {
            number: 1,
            subset: Some(vec![0]),
            states: vec![0, 1],
            cells: None,
            moves: Some(vec![name.clone()]),
        }],
        responses: vec![vec![get(2)], vec![get(3)]],
        answer_probabilities: vec![get(4)],
        eus: Some(get(5)),
        epu: get(6),
        evoi: get(7),
        value_without_asking: 0.0,
        seconds: 0.0,
        epu_upper_bound: None,
        relative_gap: None,
        evoi_upper_bound: Some(get(6)),
        certified_fraction: None,
        criterion_value: Some(get(7)),
        noiseless_built_epu: None,
        steps: None,
        backend: None,
    };
    let text = serde_json::to_string(&q).expect("serialises");
    let back = serde_json::from_str::<QueryRecord>(&text);
    if f.iter().all(|x| x.is_finite()) {
        assert_eq!(back.expect("reads back"), q);
    } else {
        assert!(back.is_err(), "a non-finite number is refused on reading");
    }
}

/// The domain-file loader on any text read as JSON (the form large models use): a model or a
/// typed error, never a panic; a key given twice is an error, as in TOML.
pub(crate) fn domain_file_json(data: &[u8]) {
    if let Ok(text) = std::str::from_utf8(data)
        && let Ok(domain) = evoi_domain_file::load_str(text, "fuzz.json")
    {
        assert_eq!(domain.candidate_names().len(), domain.model().num_candidates());
    }
}

/// One served session on the tabular example, made once per process.
fn served() -> &'static (evoi_serve::App<'static>, String, String) {
    static APP: std::sync::OnceLock<(evoi_serve::App<'static>, String, String)> = std::sync::OnceLock::new();
    APP.get_or_init(|| {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/domains/tabular.toml");
        let path = if path.exists() {
            path
        } else {
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/domains/tabular.toml")
        };
        let domain: &'static evoi_domain_file::Domain =
            Box::leak(Box::new(evoi_domain_file::load(&path).expect("the tabular example")));
        let options = evoi_serve::ServeOptions {
            settings: evoi_session::SessionSettings::new(domain),
            resume: None,
            max_sessions: 4,
            idle: std::time::Duration::from_secs(3600),
        };
        let token = "0123456789abcdef0123456789abcdef".to_string();
        let app = evoi_serve::App::new(domain, options, token.clone()).expect("the server");
        let created = app.handle(&evoi_serve::Request {
            verb: evoi_serve::Verb::Post,
            url: "/api/sessions",
            token: Some(&token),
            body: b"",
        });
        let state: serde_json::Value = serde_json::from_slice(&created.body).expect("a session");
        let id = state["session"].as_str().expect("its id").to_string();
        (app, token, id)
    })
}

/// The server's request parsing on any bytes: the head parser gives a head, "incomplete" only
/// under the head limit, or a 4xx; the head's request, and the bytes as the body of an answer
/// to a real session, get a JSON answer with a status below 500, never a panic.
pub(crate) fn serve_request(data: &[u8]) {
    let (app, token, id) = served();
    match evoi_serve::parse_head(data) {
        Ok(None) => assert!(data.len() < evoi_serve::HEAD_LIMIT),
        Ok(Some(head)) => {
            assert!(head.rest.len() <= data.len());
            let request = evoi_serve::Request {
                verb: head.verb,
                url: &head.url,
                token: head.token.as_deref(),
                body: &head.rest,
            };
            let status = app.handle(&request).status;
            assert!((200..500).contains(&status), "status {status}");
        }
        Err(e) => assert!((400..500).contains(&e.status), "status {}", e.status),
    }
    let url = format!("/api/sessions/{id}/answer");
    let answer =
        evoi_serve::Request { verb: evoi_serve::Verb::Post, url: &url, token: Some(token), body: data };
    let reply = app.handle(&answer);
    assert!([200, 400, 409, 422].contains(&reply.status), "status {}", reply.status);
    assert!(serde_json::from_slice::<serde_json::Value>(&reply.body).is_ok());
}
