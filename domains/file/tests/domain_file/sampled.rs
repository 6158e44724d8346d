//! `[sampled]`: drawn candidates against their written-out form, the draws against their
//! distributions, the linear form against the dense one, and a field error for each bad input.

use std::path::PathBuf;

use evoi_domain_file::{
    DomainFile, DomainFileError, MAX_SAMPLED, MAX_SAMPLED_WEIGHTS, load, load_str, to_toml,
};

fn example() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/domains/sampled-world.toml")
}

/// A 4 x 4 grid with three features and the given `[sampled]` lines.
fn grid(sampled: &str) -> String {
    format!(
        "[grid]\nwidth = 4\nheight = 4\nstart = [0, 0]\nterminal_rows = [3]\noff_grid = \"north\"\n\
         moves = [{{ name = \"north\", offset = [0, 1] }}, {{ name = \"east\", offset = [1, 1] }}]\n\
         [features]\na = [[1, 1]]\nb = [[2, 2], [1, 3]]\nc = [[0, 2]]\n{sampled}"
    )
}

const GOOD: &str = "[sampled]\ncount = 4\nseed = 3\n\
    [sampled.weights]\na = { distribution = \"normal\", mean = 1.0, sd = 0.5 }\n\
    b = { distribution = \"uniform\", low = -1.0, high = 2.0 }\nc = { distribution = \"fixed\", value = 0.25 }\n";

#[test]
fn drawn_candidates_written_out_load_to_the_same_model() {
    let text = std::fs::read_to_string(example()).unwrap();
    let file: DomainFile = toml::from_str(&text).unwrap();
    let written = to_toml(&file.with_drawn_candidates("sampled-world.toml").unwrap()).unwrap();
    assert!(!written.contains("[sampled]") && written.contains("[[candidates]]"));
    let (a, b) = (load(&example()).unwrap(), load_str(&written, "written.toml").unwrap());
    assert_eq!(a.model().num_candidates(), 200);
    assert_eq!(a.candidate_names(), b.candidate_names());
    assert_eq!(a.candidate_names()[7], "operator 7");
    assert_eq!(a.model().mdp(), b.model().mdp());
    assert_eq!(a.model().prior(), b.model().prior());
    let (fa, wa) = a.model().rewards().linear_parts().expect("weights alone load in the linear form");
    let (fb, wb) = b.model().rewards().linear_parts().unwrap();
    assert_eq!(fa, fb);
    assert_eq!(wa, wb);
    assert_eq!(fa.num_features(), 5);
}

#[test]
fn the_same_seed_draws_the_same_candidates_and_another_seed_others() {
    let weights = |text: &str| -> Vec<Vec<f64>> {
        let d = load_str(text, "t.toml").unwrap();
        d.model().rewards().linear_parts().unwrap().1.into_iter().map(<[f64]>::to_vec).collect()
    };
    assert_eq!(weights(&grid(GOOD)), weights(&grid(GOOD)));
    assert_ne!(weights(&grid(GOOD)), weights(&grid(&GOOD.replace("seed = 3", "seed = 4"))));
}

#[test]
fn draws_follow_their_distributions() {
    let count = 20_000;
    let text = grid(&GOOD.replace("count = 4", &format!("count = {count}")));
    let d = load_str(&text, "t.toml").unwrap();
    let (_, w) = d.model().rewards().linear_parts().unwrap();
    // Features in name order: a (normal 1, 0.5), b (uniform -1..2), c (fixed 0.25).
    let mean = |f: usize| w.iter().map(|x| x[f]).sum::<f64>() / count as f64;
    let sd_a = (w.iter().map(|x| (x[0] - mean(0)).powi(2)).sum::<f64>() / count as f64).sqrt();
    // Five standard errors: a false alarm about once in 3 million seeds.
    let se = 0.5 / (count as f64).sqrt();
    assert!((mean(0) - 1.0).abs() < 5.0 * se, "mean {}", mean(0));
    assert!((sd_a - 0.5).abs() < 5.0 * 0.5 / (2.0 * count as f64).sqrt(), "sd {sd_a}");
    assert!(w.iter().all(|x| (-1.0..=2.0).contains(&x[1])));
    assert!((mean(1) - 0.5).abs() < 5.0 * 3.0 / (12.0 * count as f64).sqrt(), "mean {}", mean(1));
    assert!(w.iter().all(|x| x[2] == 0.25));
    // A Dirichlet over a, b and c scaled by 3: every draw sums to 3, each share's mean is 1/3
    // of it (concentration 2 each: variance of a share 2 * 4 / (36 * 7)).
    let dirichlet = "[sampled]\ncount = 20000\nseed = 9\n[[sampled.dirichlet]]\n\
        features = [\"a\", \"b\", \"c\"]\nconcentration = [2.0]\nscale = 3.0\n";
    let d = load_str(&grid(dirichlet), "t.toml").unwrap();
    let (_, w) = d.model().rewards().linear_parts().unwrap();
    assert!(
        w.iter().all(|x| ((x[0] + x[1] + x[2]) - 3.0).abs() <= 1e-12 * 3.0 && x.iter().all(|&v| v >= 0.0))
    );
    let se = 3.0 * (8.0 / 252.0 / count as f64).sqrt();
    for f in 0..3 {
        assert!((mean_of(&w, f) - 1.0).abs() < 5.0 * se, "share {f}: {}", mean_of(&w, f));
    }
}

fn mean_of(w: &[&[f64]], f: usize) -> f64 {
    w.iter().map(|x| x[f]).sum::<f64>() / w.len() as f64
}

#[test]
fn linear_candidates_give_the_rewards_of_dense_ones() {
    // The same candidates, once by weights alone (linear) and once with a zero cell value
    // added to each (dense, as before the linear form existed).
    let text = std::fs::read_to_string(example()).unwrap();
    let file: DomainFile = toml::from_str(&text).unwrap();
    let mut drawn = file.with_drawn_candidates("x").unwrap();
    let linear = load_str(&to_toml(&drawn).unwrap(), "linear.toml").unwrap();
    for c in &mut drawn.candidates {
        c.cells.push(evoi_domain_file::CellValue { at: [0, 1], value: 0.0 });
    }
    let dense = load_str(&to_toml(&drawn).unwrap(), "dense.toml").unwrap();
    assert!(dense.model().rewards().linear_parts().is_none());
    for j in 0..linear.model().num_candidates() {
        let (a, b) = (linear.model().rewards().reward(j), dense.model().rewards().reward(j));
        let scale = b.scale().max(1.0);
        assert!(a.values().iter().zip(b.values()).all(|(x, y)| (x - y).abs() <= 1e-13 * scale));
    }
    // Cells marked by the candidates' values are marked alike in either form (the named
    // features' letters aside).
    assert_eq!(linear.value_marks(), dense.value_marks());
    assert!(linear.value_marks().contains(&'+') && linear.value_marks().contains(&'-'));
}

fn field_error(sampled: &str, field: &str, expected: &str) {
    let text = grid(sampled);
    match load_str(&text, "bad.toml") {
        Err(DomainFileError::Field { file, field: f, expected: e, .. }) => {
            assert_eq!(file, "bad.toml");
            assert_eq!(f, field, "in {sampled}");
            assert!(e.contains(expected), "{e:?} does not say {expected:?}");
        }
        other => panic!("expected a field error on {field}, got {other:?}"),
    }
}

#[test]
fn bad_sampled_sections_are_field_errors() {
    field_error(&GOOD.replace("sd = 0.5", "sd = -0.5"), "sampled.weights.a.sd", "standard deviation >= 0");
    field_error(&GOOD.replace("high = 2.0", "high = -2.0"), "sampled.weights.b.high", ">= low");
    field_error(&GOOD.replace("count = 4", "count = 0"), "sampled.count", "1..=");
    let past = format!("count = {}", MAX_SAMPLED + 1);
    field_error(&GOOD.replace("count = 4", &past), "sampled.count", &format!("1..={MAX_SAMPLED}"));
    field_error(&GOOD.replace("c = {", "d = {"), "sampled.weights.d", "feature of [features]");
    field_error(
        &GOOD.replace("c = { distribution = \"fixed\", value = 0.25 }\n", ""),
        "sampled.weights",
        "every feature",
    );
    field_error(&GOOD.replace("\"fixed\"", "\"cauchy\""), "sampled.weights.c.distribution", "\"normal\"");
    field_error(&GOOD.replace("value = 0.25", "mean = 0.25"), "sampled.weights.c.mean", "no mean");
    field_error(&GOOD.replace("mean = 1.0, ", ""), "sampled.weights.a.mean", "finite number");
    field_error(&GOOD.replace("mean = 1.0", "mean = nan"), "sampled.weights.a.mean", "finite number");
    field_error(
        &GOOD.replace("name_prefix", "x").replace("seed = 3", "seed = 3\nname_prefix = \" \""),
        "sampled.name_prefix",
        "not empty",
    );
    let dirichlet = |features: &str, concentration: &str| {
        format!(
            "[sampled]\ncount = 2\nseed = 1\n[[sampled.dirichlet]]\nfeatures = {features}\nconcentration = {concentration}\n"
        )
    };
    field_error(
        &dirichlet("[\"a\", \"b\", \"c\"]", "[1.0, 0.0, 1.0]"),
        "sampled.dirichlet[0].concentration[1]",
        "(0, 1e6]",
    );
    field_error(
        &dirichlet("[\"a\", \"b\", \"c\"]", "[-1.0]"),
        "sampled.dirichlet[0].concentration[0]",
        "(0, 1e6]",
    );
    field_error(
        &dirichlet("[\"a\", \"b\", \"c\"]", "[1.0, 1.0]"),
        "sampled.dirichlet[0].concentration",
        "1 or 3",
    );
    field_error(
        &dirichlet("[\"a\", \"b\", \"a\", \"c\"]", "[1.0]"),
        "sampled.dirichlet[0].features[2]",
        "not given a distribution before",
    );
    field_error(
        &dirichlet("[\"a\", \"b\", \"z\"]", "[1.0]"),
        "sampled.dirichlet[0].features[2]",
        "feature of [features]",
    );
    field_error(&dirichlet("[]", "[1.0]"), "sampled.dirichlet[0].features", "at least one");
    field_error(
        &format!("{GOOD}[[candidates]]\nweights = {{ a = 1.0 }}\n"),
        "candidates",
        "no [[candidates]] with [sampled]",
    );
    // Errors name the file, the field, the value and the expectation in one line.
    let e = load_str(&grid(&GOOD.replace("sd = 0.5", "sd = -0.5")), "bad.toml").unwrap_err().to_string();
    assert_eq!(e, "bad.toml: field `sampled.weights.a.sd` = -0.5: expected a standard deviation >= 0");
}

#[test]
fn sampled_candidates_need_a_grid() {
    let text = "[tabular]\nstates = 2\nactions = 1\nstart = 0\nterminal = [1]\n\
        transitions = [{ state = 0, action = 0, to = [{ state = 1, p = 1.0 }] }]\n\
        [sampled]\ncount = 2\nseed = 1\n";
    match load_str(text, "t.toml") {
        Err(DomainFileError::Field { field, .. }) => assert_eq!(field, "sampled"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn more_weights_than_the_budget_are_refused_before_drawing() {
    // One feature more than the most candidates may have: past the weights' budget.
    let features = MAX_SAMPLED_WEIGHTS / MAX_SAMPLED as usize + 1;
    let mut text = String::from(
        "[grid]\nwidth = 4\nheight = 4\nstart = [0, 0]\nterminal_rows = [3]\noff_grid = \"north\"\n\
         moves = [{ name = \"north\", offset = [0, 1] }]\n[features]\n",
    );
    for f in 0..features {
        text.push_str(&format!("f{f} = [[1, 1]]\n"));
    }
    text.push_str(&format!("[sampled]\ncount = {MAX_SAMPLED}\nseed = 1\n"));
    match load_str(&text, "big.toml") {
        Err(DomainFileError::Field { field, expected, .. }) => {
            assert_eq!(field, "sampled.count");
            let weights = (features * MAX_SAMPLED as usize).to_string();
            assert!(expected.contains(&weights), "{expected}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn more_features_than_the_budget_are_refused() {
    let mut text = String::from(
        "[grid]\nwidth = 4\nheight = 4\nstart = [0, 0]\nterminal_rows = [3]\noff_grid = \"north\"\n\
         moves = [{ name = \"north\", offset = [0, 1] }]\n[features]\n",
    );
    for f in 0..=evoi_domain_file::MAX_FEATURES {
        text.push_str(&format!("f{f} = [[1, 1]]\n"));
    }
    text.push_str("[[candidates]]\nweights = { f0 = 1.0 }\n");
    match load_str(&text, "many.toml") {
        Err(DomainFileError::Field { field, expected, .. }) => {
            assert_eq!(field, "features");
            assert!(expected.contains("at most 1024 features"), "{expected}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_cell_listed_twice_counts_twice_in_both_forms() {
    let text = |cells: &str| {
        format!(
            "[grid]\nwidth = 3\nheight = 3\nstart = [0, 0]\nterminal_rows = [2]\n\
             moves = [{{ name = \"north\", offset = [0, 1] }}]\n[features]\na = [[0, 1], [0, 1]]\n\
             [[candidates]]\nweights = {{ a = 1.5 }}\n{cells}"
        )
    };
    let linear = load_str(&text(""), "linear.toml").unwrap();
    let dense = load_str(&text("cells = [{ at = [2, 0], value = 0.0 }]\n"), "dense.toml").unwrap();
    assert!(
        linear.model().rewards().linear_parts().is_some() && dense.model().rewards().linear_parts().is_none()
    );
    assert_eq!(linear.model().rewards().reward(0), dense.model().rewards().reward(0));
    // Cell (0, 1) is state 3: 1.5 twice.
    assert_eq!(linear.model().rewards().reward(0).values()[3], 3.0);
}
