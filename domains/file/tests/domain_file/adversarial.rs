//! Inputs an adversarial user tried, each once a panic, an abort, a hang or a silent wrong
//! number (the numbered rows of the "No panic" issue), now each a clear error or the right
//! number.

use evoi_domain_file::load_str;

/// A 3-wide grid world with one north move and the given extra `[grid]` lines and candidates.
fn grid(extra: &str, candidates: &str) -> String {
    format!(
        "[grid]\nwidth = 3\nheight = 3\nstart = [0, 0]\nterminal_rows = [2]\n{extra}\n\
         [[grid.moves]]\nname = \"north\"\noffset = [0, 1]\n{candidates}"
    )
}

const ONE: &str = "[[candidates]]\nname = \"a\"\ncells = [{ at = [0, 1], value = 1.0 }]\n";

fn error(text: &str) -> String {
    match load_str(text, "t.toml") {
        Ok(_) => panic!("loaded without complaint:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn row_1_an_offset_of_i64_min_is_a_field_error() {
    let text = grid("", ONE).replace("offset = [0, 1]", "offset = [-9223372036854775808, 1]");
    let e = error(&text);
    assert!(e.contains("grid.moves[0].offset") && e.contains("at most 10000"), "{e}");
}

#[test]
fn rows_2_and_3_models_past_the_budget_are_refused_at_load() {
    let big_grid = "[grid]\nwidth = 30\nheight = 30\nstart = [0, 0]\ncriterion = \"finite-horizon\"\nhorizon = 100000\n\
        [[grid.moves]]\nname = \"north\"\noffset = [0, 1]\n[[grid.moves]]\nname = \"east\"\noffset = [1, 0]\n\
        [[candidates]]\nname = \"a\"\ncells = [{ at = [1, 1], value = 1.0 }]\n";
    let e = error(big_grid);
    assert!(e.contains("state-action pairs") && e.contains("33554432"), "{e}");
    let transitions: Vec<String> = (0..1000)
        .map(|s| format!("{{ state = {s}, action = 0, to = [{{ state = {}, p = 1.0 }}] }}", (s + 1) % 1000))
        .collect();
    let chain = format!(
        "[tabular]\nstates = 1000\nactions = 1\nstart = 0\ncriterion = \"finite-horizon\"\nhorizon = 100000\n\
         transitions = [{}]\n[[candidates]]\nname = \"a\"\nstate_rewards = [{}]\n",
        transitions.join(", "),
        vec!["1.0"; 1000].join(", ")
    );
    let e = error(&chain);
    assert!(e.contains("state-action pairs"), "{e}");
}

#[test]
fn row_4_cyclic_models_past_4096_states_are_refused_and_the_limit_loads() {
    let cyclic = |n: usize| {
        format!(
            "[grid]\nwidth = {n}\nheight = {n}\nstart = [0, 0]\ncriterion = \"discounted\"\ndiscount = 0.95\n\
             [[grid.moves]]\nname = \"north\"\noffset = [0, 1]\n[[grid.moves]]\nname = \"south\"\noffset = [0, -1]\n\
             [[candidates]]\nname = \"a\"\ncells = [{{ at = [1, 1], value = 1.0 }}]\n"
        )
    };
    let e = error(&cyclic(65));
    assert!(e.contains("4225 states") && e.contains("4096"), "{e}");
    let domain = load_str(&cyclic(64), "t.toml").unwrap();
    // It answers: one exact solve of the 4096-state cyclic model.
    assert!(domain.model().prior_value().unwrap().is_finite());
}

#[test]
fn row_10_arrays_of_three_are_refused_as_arrays_of_one_are() {
    for (from, to) in [("start = [0, 0]", "start = [0, 0, 5]"), ("offset = [0, 1]", "offset = [0, 1, 5]")] {
        let e = error(&grid("", ONE).replace(from, to));
        assert!(e.contains("expected an array of length 2"), "{e}");
    }
    let e = error(&grid("", &ONE.replace("at = [0, 1]", "at = [0, 1, 7]")));
    assert!(e.contains("expected an array of length 2"), "{e}");
    let e = error(&grid("terminal_cells = [[1, 1, 1]]", ONE));
    assert!(e.contains("expected an array of length 2"), "{e}");
}

#[test]
fn row_11_a_reward_on_a_terminal_cell_is_collected_on_arrival() {
    // The goal is the terminal cell (0, 2): two moves north reach it.
    let goal = "[[candidates]]\nname = \"goal\"\ncells = [{ at = [0, 2], value = 5.0 }]\n";
    let domain = load_str(&grid("", goal), "t.toml").unwrap();
    assert_eq!(domain.model().prior_value().unwrap(), 5.0);
    // With noise the arrival is expected: 0.5 of moves go north, else stay (off the grid: east
    // and west are not moves here), so the goal is reached with probability 1 all the same.
    let noisy = load_str(&grid("noise = 0.5", goal), "t.toml").unwrap();
    assert_eq!(noisy.model().prior_value().unwrap(), 5.0);
    // A tabular terminal state's reward is collected on arrival; a pair on it is an error.
    let tabular = |candidate: &str| {
        format!(
            "[tabular]\nstates = 2\nactions = 1\nstart = 0\nterminal = [1]\n\
             transitions = [{{ state = 0, action = 0, to = [{{ state = 1, p = 1.0 }}] }}]\n{candidate}"
        )
    };
    let d =
        load_str(&tabular("[[candidates]]\nname = \"a\"\nstate_rewards = [0.5, 2.0]\n"), "t.toml").unwrap();
    assert_eq!(d.model().prior_value().unwrap(), 2.5);
    let e =
        error(&tabular("[[candidates]]\nname = \"a\"\npairs = [{ state = 1, action = 0, value = 1.0 }]\n"));
    assert!(e.contains("candidates[0].pairs[0].state") && e.contains("non-terminal"), "{e}");
}

#[test]
fn row_12_repeated_pairs_are_an_error_as_repeated_cells_are() {
    let text = "[tabular]\nstates = 2\nactions = 1\nstart = 0\nterminal = [1]\n\
        transitions = [{ state = 0, action = 0, to = [{ state = 1, p = 1.0 }] }]\n\
        [[candidates]]\nname = \"a\"\npairs = [{ state = 0, action = 0, value = 1.0 }, { state = 0, action = 0, value = 2.0 }]\n";
    let e = error(text);
    assert!(e.contains("candidates[0].pairs[1]") && e.contains("not listed before"), "{e}");
    let cells = ONE.replace(
        "cells = [{ at = [0, 1], value = 1.0 }]",
        "cells = [{ at = [0, 1], value = 1.0 }, { at = [0, 1], value = 2.0 }]",
    );
    let e = error(&grid("", &cells));
    assert!(e.contains("not listed before"), "{e}");
}

#[test]
fn row_13_a_nearly_endless_loop_names_what_to_fix() {
    // State 0 stays with probability 1 - 1e-300 (1.0 in floating point) and ends with 1e-300.
    let text = "[tabular]\nstates = 2\nactions = 1\nstart = 0\nterminal = [1]\n\
        transitions = [{ state = 0, action = 0, to = [{ state = 0, p = 1.0 }, { state = 1, p = 1e-300 }] }]\n\
        [[candidates]]\nname = \"a\"\nstate_rewards = [1.0, 0.0]\n";
    let domain = load_str(text, "t.toml").unwrap();
    let e = domain.model().prior_value().unwrap_err().to_string();
    assert!(e.contains("almost never ends") && e.contains("1e-300"), "{e}");
}

#[test]
fn row_14_rewards_past_1e150_are_field_errors() {
    let e = error(&grid("", &ONE.replace("value = 1.0", "value = 1e308")));
    assert!(
        e.contains("candidates[0].cells[0].value") && e.contains("1e150") && e.contains("= 1e308"),
        "{e}"
    );
}

#[test]
fn row_16_names_are_escaped_and_empty_or_repeated_names_refused() {
    let two = |a: &str, b: &str| {
        format!(
            "[[candidates]]\nname = \"{a}\"\ncells = [{{ at = [0, 1], value = 1.0 }}]\n\
             [[candidates]]\nname = \"{b}\"\ncells = [{{ at = [1, 1], value = 1.0 }}]\n"
        )
    };
    let d = load_str(&grid("", &two("line\\nbreak", "red\\u001b[31m")), "t.toml").unwrap();
    assert_eq!(d.candidate_names(), ["line\\nbreak", "red\\u{1b}[31m"]);
    let e = error(&grid("", &two("same", "same")));
    assert!(e.contains("candidates[1].name") && e.contains("no other candidate"), "{e}");
    let e = error(&grid("", &two("a", " ")));
    assert!(e.contains("candidates[1].name") && e.contains("not empty"), "{e}");
}

#[test]
fn row_18_values_are_shown_as_written() {
    let e = error(&grid("criterion = \"discounted\"\ndiscount = 1e308", ONE));
    assert!(e.contains("= 1e308:") && !e.contains("Some("), "{e}");
    let text = "[tabular]\nstates = 2\nactions = 1\nterminal = [1]\n\
        transitions = [{ state = 0, action = 0, to = [{ state = 1, p = 1.0 }] }]\n\
        [[candidates]]\nname = \"a\"\nstate_rewards = [1.0, 0.0]\n";
    let e = error(text);
    assert!(e.contains("tabular.start") && e.contains("(not given)") && !e.contains("None"), "{e}");
}

#[test]
fn row_19_a_loop_names_its_cell_and_move() {
    let looping = "[grid]\nwidth = 3\nheight = 3\nstart = [0, 0]\nterminal_rows = [2]\n\
        [[grid.moves]]\nname = \"north\"\noffset = [0, 1]\n[[grid.moves]]\nname = \"east\"\noffset = [1, 0]\n\
        [[candidates]]\nname = \"a\"\ncells = [{ at = [0, 1], value = 1.0 }]\n";
    let e = error(looping);
    assert!(e.contains("at cell (2, 1), move \"east\""), "{e}");
}

/// A JSON grid world with features `a` and `b` and one candidate weighting them, its feature
/// and weight maps written by hand (with `features_extra` and `weights_extra` inside them).
fn json_grid(features_extra: &str, weights_extra: &str) -> String {
    format!(
        r#"{{"grid": {{"width": 3, "height": 3, "start": [0, 0], "terminal_rows": [2],
            "moves": [{{"name": "north", "offset": [0, 1]}}]}},
          "features": {{"a": [[0, 1]], "b": [[0, 2]]{features_extra}}},
          "candidates": [{{"name": "one", "weights": {{"a": 1.0, "b": 2.0{weights_extra}}}}}]}}"#
    )
}

#[test]
fn round_two_row_4_json_maps_refuse_a_key_given_twice() {
    load_str(&json_grid("", ""), "t.json").unwrap();
    for (features, weights, key) in [(r#", "a": [[1, 1]]"#, "", "\"a\""), ("", r#", "b": -5.0"#, "\"b\"")] {
        let e = load_str(&json_grid(features, weights), "t.json").unwrap_err().to_string();
        assert!(e.contains(&format!("the key {key} is given twice")), "{e}");
    }
    // A top-level array is no domain (serde would read it as an empty one).
    for text in ["[]", " [1, 2]"] {
        let e = load_str(text, "t.json").unwrap_err().to_string();
        assert!(e.contains("a JSON domain file is one object"), "{e}");
    }
}

#[cfg(unix)]
#[test]
fn round_two_row_9_an_endless_file_stops_at_the_limit() {
    let e = evoi_domain_file::load(std::path::Path::new("/dev/zero")).unwrap_err().to_string();
    assert_eq!(e, "/dev/zero: cannot read: longer than 1073741824 bytes (the most read)");
}
