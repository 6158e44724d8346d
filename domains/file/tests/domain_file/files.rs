//! Domain files: the shipped examples load, generated instances round-trip to the identical
//! model, every kind of bad field is reported with its file, field, value and expectation, and
//! arbitrary input never panics.

use std::path::PathBuf;

use evoi_domain_file::{DomainFile, DomainFileError, cell_values, load, load_str, to_toml};
use evoi_driving::{DRIVERS, DrivingConfig};
use evoi_rock::{RewardSetting, RockConfig};
use proptest::prelude::*;

fn examples() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/domains")
}

fn same_model(a: &evoi_query::RewardUncertainMdp, b: &evoi_query::RewardUncertainMdp) -> bool {
    a.mdp() == b.mdp()
        && a.prior() == b.prior()
        && a.num_candidates() == b.num_candidates()
        && (0..a.num_candidates()).all(|r| a.rewards().reward(r) == b.rewards().reward(r))
}

#[test]
fn generated_rock_and_driving_instances_round_trip() {
    for seed in 0..5 {
        let config = RockConfig::paper(5, RewardSetting::ALL[seed as usize % 3]);
        let inst = config.generate(seed).unwrap();
        let names: Vec<String> = (0..5).map(|i| format!("candidate {i}")).collect();
        let values = cell_values(&inst.model).unwrap();
        let file = DomainFile::grid_world(
            &config.grid_spec(),
            &names.into_iter().zip(values).collect::<Vec<_>>(),
            inst.model.prior().probabilities(),
            Some(format!("rock collection, seed {seed}")),
        );
        let text = to_toml(&file).unwrap();
        let loaded = load_str(&text, "rock.toml").unwrap();
        assert!(same_model(&inst.model, loaded.model()), "rock seed {seed}");
        assert_eq!(loaded.geometry(), Some(inst.geometry));

        let config = DrivingConfig::default();
        let inst = config.generate(seed).unwrap();
        let values = cell_values(&inst.model).unwrap();
        let file = DomainFile::grid_world(
            &config.grid_spec(),
            &DRIVERS.iter().map(|d| d.to_string()).zip(values).collect::<Vec<_>>(),
            inst.model.prior().probabilities(),
            None,
        );
        let loaded = load_str(&to_toml(&file).unwrap(), "driving.toml").unwrap();
        assert!(same_model(&inst.model, loaded.model()), "driving seed {seed}");
        assert_eq!(loaded.candidate_names(), DRIVERS);
    }
}

#[test]
fn shipped_examples_load() {
    let rock = load(&examples().join("rock-collection.toml")).unwrap();
    assert_eq!(rock.model().num_candidates(), 5);
    assert_eq!(rock.model().mdp().num_states(), 150);
    // The shipped rock file is the generator's instance of seed 42, written by the same code.
    let inst = RockConfig::paper(5, RewardSetting::One).generate(42).unwrap();
    assert!(same_model(&inst.model, rock.model()));
    let driving = load(&examples().join("driving.toml")).unwrap();
    assert_eq!(driving.candidate_names(), DRIVERS);
    let custom = load(&examples().join("custom-world.toml")).unwrap();
    assert_eq!(custom.model().num_candidates(), 2);
    assert!(custom.geometry().is_some());
    let tabular = load(&examples().join("tabular.toml")).unwrap();
    assert_eq!(tabular.model().mdp().num_states(), 4);
    assert_eq!(tabular.model().prior().probabilities(), &[0.75, 0.25]);
}

const SMALL_GRID: &str = r#"
[grid]
width = 3
height = 4
start = [1, 0]
noise = 0.1
off_grid = "north"
terminal_rows = [3]
moves = [
  { name = "north", offset = [0, 1] },
  { name = "north-east", offset = [1, 1] },
  { name = "north-west", offset = [-1, 1] },
]

[features]
gold = [[0, 2], [2, 2]]

[[candidates]]
name = "likes gold"
weights = { gold = 1.0 }

[[candidates]]
name = "likes the middle"
cells = [{ at = [1, 2], value = 2.0 }]
"#;

fn expect_field(text: &str, field: &str) {
    match load_str(text, "bad.toml") {
        Err(DomainFileError::Field { file, field: f, .. }) => {
            assert_eq!(file, "bad.toml");
            assert_eq!(f, field, "in {text}");
        }
        other => panic!("expected a field error on {field}, got {other:?}"),
    }
}

#[test]
fn small_grid_loads_with_features_and_cells() {
    let d = load_str(SMALL_GRID, "small.toml").unwrap();
    let values = cell_values(d.model()).unwrap();
    assert_eq!(values[0][6], 1.0);
    assert_eq!(values[0][8], 1.0);
    assert_eq!(values[1][7], 2.0);
    assert_eq!(d.action_names(), vec!["north", "north-east", "north-west"]);
}

#[test]
fn bad_fields_are_named() {
    expect_field(&SMALL_GRID.replace("width = 3", "width = 0"), "grid.width");
    expect_field(&SMALL_GRID.replace("start = [1, 0]", "start = [3, 0]"), "grid.start");
    expect_field(&SMALL_GRID.replace("noise = 0.1", "noise = 1.5"), "grid.noise");
    expect_field(&SMALL_GRID.replace("noise = 0.1", "noise = nan"), "grid.noise");
    expect_field(&SMALL_GRID.replace("off_grid = \"north\"", "off_grid = \"up\""), "grid.off_grid");
    expect_field(&SMALL_GRID.replace("terminal_rows = [3]", "terminal_rows = [4]"), "grid.terminal_rows[0]");
    expect_field(
        &SMALL_GRID.replace("gold = [[0, 2], [2, 2]]", "gold = [[0, 2], [2, -1]]"),
        "features.gold[1]",
    );
    expect_field(
        &SMALL_GRID.replace("weights = { gold = 1.0 }", "weights = { silver = 1.0 }"),
        "candidates[0].weights.silver",
    );
    expect_field(&SMALL_GRID.replace("value = 2.0", "value = inf"), "candidates[1].cells[0].value");
    expect_field(&SMALL_GRID.replace("[1, 2], value", "[9, 2], value"), "candidates[1].cells[0].at");
    expect_field(&format!("prior = [0.5]\n{SMALL_GRID}"), "prior");
    expect_field(&format!("prior = [0.5, 0.6]\n{SMALL_GRID}"), "prior");
    expect_field(&format!("prior = [1.5, -0.5]\n{SMALL_GRID}"), "prior[1]");
    expect_field(
        &SMALL_GRID.replace("terminal_rows = [3]", "terminal_rows = [3]\ncriterion = \"discounted\""),
        "grid.discount",
    );
    expect_field(
        &SMALL_GRID.replace("terminal_rows = [3]", "terminal_rows = [3]\ncriterion = \"sometimes\""),
        "grid.criterion",
    );
    expect_field(
        &SMALL_GRID.replace("terminal_rows = [3]", "terminal_rows = [3]\nhorizon = 5"),
        "grid.horizon",
    );
    let no_candidates = SMALL_GRID.split("[features]").next().unwrap().to_string();
    expect_field(&no_candidates, "candidates");
}

#[test]
fn parse_errors_and_model_errors_name_the_file() {
    // Unknown field, wrong type, missing field, broken TOML.
    for text in [
        SMALL_GRID.replace("noise = 0.1", "noise = 0.1\ncolour = 3"),
        SMALL_GRID.replace("width = 3", "width = \"three\""),
        SMALL_GRID.replace("width = 3\n", ""),
        "[grid\nwidth = 3".to_string(),
    ] {
        match load_str(&text, "bad.toml") {
            Err(e @ DomainFileError::Parse { .. }) => assert!(e.to_string().starts_with("bad.toml: "), "{e}"),
            other => panic!("expected a parse error, got {other:?}"),
        }
    }
    // No terminal row: every policy loops at the top forever.
    let looping = SMALL_GRID.replace("terminal_rows = [3]", "terminal_rows = []");
    assert!(matches!(load_str(&looping, "loop.toml"), Err(DomainFileError::Model { .. })));
    assert!(matches!(load(std::path::Path::new("/nonexistent/file.toml")), Err(DomainFileError::Io { .. })));
}

const TABULAR: &str = r#"
[tabular]
states = 3
actions = 2
start = 0
terminal = [2]
transitions = [
  { state = 0, action = 0, to = [{ state = 1, p = 1.0 }] },
  { state = 0, action = 1, to = [{ state = 2, p = 1.0 }] },
  { state = 1, action = 0, to = [{ state = 2, p = 1.0 }] },
  { state = 1, action = 1, to = [{ state = 2, p = 1.0 }] },
]

[[candidates]]
state_rewards = [0.0, 1.0, 0.0]

[[candidates]]
pairs = [{ state = 0, action = 1, value = 2.0 }]
"#;

#[test]
fn tabular_files() {
    let d = load_str(TABULAR, "t.toml").unwrap();
    assert_eq!(d.model().rewards().reward(0).values(), &[0.0, 0.0, 1.0, 1.0, 0.0, 0.0]);
    assert_eq!(d.model().rewards().reward(1).values(), &[0.0, 2.0, 0.0, 0.0, 0.0, 0.0]);
    assert_eq!(d.candidate_names(), vec!["candidate 0", "candidate 1"]);
    expect_field(&TABULAR.replace("start = 0", "start = 5"), "tabular.start");
    expect_field(
        &TABULAR.replace("{ state = 1, action = 1,", "{ state = 1, action = 2,"),
        "tabular.transitions[3].action",
    );
    expect_field(
        &TABULAR.replace("{ state = 1, action = 1,", "{ state = 1, action = 0,"),
        "tabular.transitions[3]",
    );
    expect_field(&TABULAR.replace("[0.0, 1.0, 0.0]", "[0.0, 1.0]"), "candidates[0].state_rewards");
    expect_field(
        &TABULAR.replace("state = 0, action = 1, value", "state = 7, action = 1, value"),
        "candidates[1].pairs[0].state",
    );
    // Probabilities that do not sum to one are the model's error, with state and action named.
    let bad = TABULAR.replace(
        "{ state = 0, action = 0, to = [{ state = 1, p = 1.0 }] }",
        "{ state = 0, action = 0, to = [{ state = 1, p = 0.5 }] }",
    );
    match load_str(&bad, "t.toml") {
        Err(DomainFileError::Model { message, .. }) => {
            assert!(message.contains("state 0, action 0"), "{message}")
        }
        other => panic!("{other:?}"),
    }
}

proptest! {
    #![proptest_config(evoi_testkit::proptest_config(5000))]

    /// Arbitrary text never panics the loader.
    #[test]
    fn arbitrary_text_never_panics(text in ".{0,200}") {
        let _ = load_str(&text, "fuzz.toml");
    }

    /// Valid files with one line replaced by arbitrary text never panic either.
    #[test]
    fn mutated_files_never_panic(line in 0usize..40, replacement in "[ -~]{0,40}", tabular in any::<bool>()) {
        let base = if tabular { TABULAR } else { SMALL_GRID };
        let mut lines: Vec<&str> = base.lines().collect();
        let i = line % lines.len();
        lines[i] = &replacement;
        let _ = load_str(&lines.join("\n"), "fuzz.toml");
    }

    /// Numbers anywhere in range or out of it: errors, not panics.
    #[test]
    fn extreme_numbers_never_panic(w in any::<i64>(), h in any::<i64>(), x in any::<i64>(), noise in any::<f64>()) {
        let text = SMALL_GRID
            .replace("width = 3", &format!("width = {w}"))
            .replace("height = 4", &format!("height = {h}"))
            .replace("start = [1, 0]", &format!("start = [{x}, 0]"))
            .replace("noise = 0.1", &format!("noise = {noise:?}").replace("NaN", "nan"));
        let _ = load_str(&text, "fuzz.toml");
    }
}

/// The shipped rock and driving examples are the generators' instances of seed 42, written by
/// [`DomainFile::grid_world`]; `UPDATE_EXAMPLES=1 cargo test -p evoi-domain-file` rewrites them.
#[test]
fn generated_examples_are_up_to_date() {
    let rock = RockConfig::paper(5, RewardSetting::One);
    let inst = rock.generate(42).unwrap();
    let names: Vec<String> = (0..5).map(|i| format!("candidate {i}")).collect();
    let rock_file = DomainFile::grid_world(
        &rock.grid_spec(),
        &names.into_iter().zip(cell_values(&inst.model).unwrap()).collect::<Vec<_>>(),
        inst.model.prior().probabilities(),
        Some("rock collection: n = 5, setting #1, seed 42".into()),
    );
    let driving = DrivingConfig::default();
    let inst = driving.generate(42).unwrap();
    let driving_file = DomainFile::grid_world(
        &driving.grid_spec(),
        &DRIVERS.iter().map(|d| d.to_string()).zip(cell_values(&inst.model).unwrap()).collect::<Vec<_>>(),
        inst.model.prior().probabilities(),
        Some("driving: seed 42".into()),
    );
    for (name, file) in [("rock-collection.toml", rock_file), ("driving.toml", driving_file)] {
        let text = format!(
            "# Generated by `UPDATE_EXAMPLES=1 cargo test -p evoi-domain-file`.\n{}",
            to_toml(&file).unwrap()
        );
        let path = examples().join(name);
        if std::env::var_os("UPDATE_EXAMPLES").is_some() {
            std::fs::write(&path, &text).unwrap();
        }
        let shipped = std::fs::read_to_string(&path).unwrap_or_default();
        assert_eq!(shipped, text, "{name} is stale: run `UPDATE_EXAMPLES=1 cargo test -p evoi-domain-file`");
    }
}

#[test]
fn json_files_load_to_the_models_of_their_toml() {
    for name in ["rock-collection.toml", "custom-world.toml", "tabular.toml", "sampled-world.toml"] {
        let text = std::fs::read_to_string(examples().join(name)).unwrap();
        let file: DomainFile = toml::from_str(&text).unwrap();
        let json = serde_json::to_string(&file).unwrap();
        let (a, b) = (load_str(&text, name).unwrap(), load_str(&json, "same.json").unwrap());
        assert!(same_model(a.model(), b.model()), "{name}");
        assert_eq!(a.candidate_names(), b.candidate_names());
    }
    match load_str("{\"grid\": {\"width\": 3,\n \"height\": }", "bad.json") {
        Err(DomainFileError::Parse { file, message }) => {
            assert_eq!(file, "bad.json");
            assert!(message.contains("line 2"), "{message}");
        }
        other => panic!("{other:?}"),
    }
}
