//! `[tabular.features]`: candidates given by weights over named pair features load in the
//! linear form with the values of the same rewards written out pair by pair, `[sampled]` draws
//! over them, and bad features are field errors.

use evoi_domain_file::{DomainFileError, load_str};
use evoi_mdp::Policy;

/// The safe-or-risky model of `examples/domains/tabular.toml` with two pair features and the
/// given candidate lines.
fn tabular(features: &str, candidates: &str) -> String {
    format!(
        "[tabular]\nstates = 4\nactions = 2\nstart = 0\nterminal = [3]\ncriterion = \"episodic\"\n\
         transitions = [\n\
         {{ state = 0, action = 0, to = [{{ state = 1, p = 1.0 }}] }},\n\
         {{ state = 0, action = 1, to = [{{ state = 2, p = 0.9 }}, {{ state = 3, p = 0.1 }}] }},\n\
         {{ state = 1, action = 0, to = [{{ state = 3, p = 1.0 }}] }},\n\
         {{ state = 1, action = 1, to = [{{ state = 3, p = 1.0 }}] }},\n\
         {{ state = 2, action = 0, to = [{{ state = 3, p = 1.0 }}] }},\n\
         {{ state = 2, action = 1, to = [{{ state = 3, p = 1.0 }}] }},\n]\n\
         [tabular.features]\n{features}\n{candidates}"
    )
}

const FEATURES: &str = "risk = [{ state = 0, action = 1, value = 0.9 }, { state = 2, action = 1, value = 1.0 }]\n\
    step = [{ state = 0, action = 0, value = 1.0 }, { state = 0, action = 1, value = 1.0 }, \
    { state = 1, action = 0, value = 1.0 }, { state = 1, action = 1, value = 1.0 }, \
    { state = 2, action = 0, value = 1.0 }, { state = 2, action = 1, value = 1.0 }, \
    { state = 2, action = 1, value = 0.5 }]";

#[test]
fn weights_over_pair_features_equal_the_rewards_written_pair_by_pair() {
    let by_weights = load_str(
        &tabular(
            FEATURES,
            "[[candidates]]\nname = \"bold\"\nweights = { risk = 2.0, step = -0.5 }\n\
             [[candidates]]\nname = \"careful\"\nweights = { risk = -3.0 }\n",
        ),
        "weights.toml",
    )
    .unwrap();
    // The same rewards: risk x w_risk + step x w_step at each pair (state 2, action 1 lists
    // step twice: 1.5 in all).
    let by_pairs = load_str(
        &tabular(
            FEATURES,
            "[[candidates]]\nname = \"bold\"\npairs = [{ state = 0, action = 0, value = -0.5 }, \
             { state = 0, action = 1, value = 1.3 }, { state = 1, action = 0, value = -0.5 }, \
             { state = 1, action = 1, value = -0.5 }, { state = 2, action = 0, value = -0.5 }, \
             { state = 2, action = 1, value = 1.25 }]\n\
             [[candidates]]\nname = \"careful\"\npairs = [{ state = 0, action = 1, value = -2.7 }, \
             { state = 2, action = 1, value = -3.0 }]\n",
        ),
        "pairs.toml",
    )
    .unwrap();
    assert!(by_weights.model().rewards().linear_parts().is_some(), "weights alone load in the linear form");
    assert!(by_pairs.model().rewards().linear_parts().is_none());
    let mdp = by_weights.model().mdp();
    for actions in [[0, 0, 0, 0], [1, 0, 1, 0], [0, 1, 0, 0], [1, 1, 1, 1]] {
        let policy = Policy::new(mdp, actions.iter().map(|&a| evoi_mdp::ActionId::new(a)).collect()).unwrap();
        let (a, b) = (by_weights.model().values(&policy).unwrap(), by_pairs.model().values(&policy).unwrap());
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() <= 1e-12 * x.abs().max(1.0), "{actions:?}: {a:?} vs {b:?}");
        }
    }
    assert_eq!(by_weights.candidate_names(), ["bold", "careful"]);
}

#[test]
fn sampled_candidates_draw_over_pair_features() {
    let text = tabular(
        FEATURES,
        "[sampled]\ncount = 5\nseed = 1\n[sampled.weights]\n\
         risk = { distribution = \"normal\", mean = 0.0, sd = 1.0 }\nstep = { distribution = \"fixed\", value = -0.1 }\n",
    );
    let domain = load_str(&text, "sampled.toml").unwrap();
    assert_eq!(domain.model().num_candidates(), 5);
    let (_, weights) = domain.model().rewards().linear_parts().unwrap();
    assert_eq!(weights.len(), 5);
    assert!(weights.iter().all(|w| w.len() == 2 && w[1] == -0.1), "step is fixed: {weights:?}");
    // The same seed draws the same candidates.
    let again = load_str(&text, "sampled.toml").unwrap();
    assert_eq!(again.model().rewards().linear_parts().unwrap().1, weights);
}

#[test]
fn bad_pair_features_are_field_errors() {
    let field = |text: String| match load_str(&text, "bad.toml") {
        Err(DomainFileError::Field { field, .. }) => field,
        other => panic!("expected a field error, got {other:?}"),
    };
    let one = "[[candidates]]\nweights = { risk = 1.0 }\n";
    assert_eq!(
        field(tabular("risk = [{ state = 3, action = 0, value = 1.0 }]", one)),
        "tabular.features.risk[0].state"
    );
    assert_eq!(
        field(tabular("risk = [{ state = 9, action = 0, value = 1.0 }]", one)),
        "tabular.features.risk[0].state"
    );
    assert_eq!(
        field(tabular("risk = [{ state = 0, action = 2, value = 1.0 }]", one)),
        "tabular.features.risk[0].action"
    );
    assert_eq!(
        field(tabular(
            "risk = [{ state = 0, action = 0, value = 1.0 }]",
            "[[candidates]]\nweights = { speed = 1.0 }\n"
        )),
        "candidates[0].weights.speed"
    );
    assert_eq!(
        field(tabular(
            "risk = [{ state = 0, action = 0, value = 1.0 }]",
            "[[candidates]]\ncells = [{ at = [0, 0], value = 1.0 }]\n"
        )),
        "candidates[0]"
    );
}
