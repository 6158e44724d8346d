//! A world in which a candidate's best plan takes millions of steps on average is refused,
//! naming the candidate, where that plan lingers and the fixes; the same world discounted, or
//! with a step cost, loads.

use evoi_domain_file::load_str;

/// A new user's garden: episodic, with noise, positive rewards, and a shed to end at.
const GARDEN: &str = include_str!("../../../../tests/data/garden.toml");

#[test]
fn a_garden_whose_best_plans_take_millions_of_steps_is_refused_naming_where_they_linger() {
    let e = load_str(GARDEN, "garden.toml").expect_err("refused").to_string();
    for says in [
        "garden.toml",
        "best plan takes",
        "steps on average",
        "more than the 1e6",
        "at cell (",
        "discount < 1",
        "step cost",
        "less noise",
    ] {
        assert!(e.contains(says), "{says:?} in {e}");
    }
}

#[test]
fn the_same_garden_discounted_or_with_only_costs_loads() {
    let discounted =
        GARDEN.replace("noise = 0.05", "noise = 0.05\ncriterion = \"discounted\"\ndiscount = 0.9");
    let domain = load_str(&discounted, "garden.toml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(domain.model().num_candidates(), 5);
    // Every reward but the shed's a cost: every best plan heads for the shed.
    let costs = GARDEN
        .replace("roses = 1.0", "roses = -1.0")
        .replace("vegetables = 1.0", "vegetables = -1.0")
        .replace("roses = 0.2", "roses = -0.2")
        .replace("pond = 0.8", "pond = -0.8");
    let domain = load_str(&costs, "garden.toml").unwrap_or_else(|e| panic!("{e}"));
    let optima = domain.model().candidate_optima().expect("solved");
    let (_, steps) = optima.longest_optimum();
    assert!(steps > 12.0 && steps <= evoi_domain::MAX_PLAN_STEPS, "{steps}");
}
