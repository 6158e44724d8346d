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
/// UTF-8 (invalid bytes replaced), and parsed to stop, an option in range, about equal, undo,
/// values, or an echo of at most 40 characters.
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
        steps: None,
    };
    let text = serde_json::to_string(&q).expect("serialises");
    let back = serde_json::from_str::<QueryRecord>(&text);
    if f.iter().all(|x| x.is_finite()) {
        assert_eq!(back.expect("reads back"), q);
    } else {
        assert!(back.is_err(), "a non-finite number is refused on reading");
    }
}
