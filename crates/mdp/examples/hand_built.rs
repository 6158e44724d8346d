//! Build an MDP by hand, solve it (dynamic programming, and the occupancy LP as a check), and
//! evaluate another policy. Run: `cargo run -p evoi-mdp --example hand_built`.

use evoi_lp::SolverOptions;
use evoi_mdp::{ActionId, Criterion, MdpBuilder, Policy, Reward, StateId, evaluate, solve, solve_lp};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // A corridor 0 - 1 - 2, discounted by 0.9. `go` moves right but slips back 10% of the time;
    // `wait` stays. Waiting at 1 pays 0.5 a step; arriving at 2 pays 10 and ends the episode.
    let s = StateId::new;
    let (go, wait) = (ActionId::new(0), ActionId::new(1));
    let mut b = MdpBuilder::new(3, 2);
    b.transition(s(0), go, &[(s(1), 0.9), (s(0), 0.1)])
        .transition(s(0), wait, &[(s(0), 1.0)])
        .transition(s(1), go, &[(s(2), 0.9), (s(1), 0.1)])
        .transition(s(1), wait, &[(s(1), 1.0)])
        .terminal(s(2))
        .start(s(0))
        .criterion(Criterion::Discounted(0.9));
    let mdp = b.build()?;
    // One reward per (state, action), state-major: r(0, go), r(0, wait), r(1, go), ...
    let reward = Reward::new(&mdp, vec![0.0, 0.0, 9.0, 0.5, 0.0, 0.0])?;

    let solution = solve(&mdp, &reward)?;
    println!(
        "optimal policy: {:?}",
        mdp.states().map(|x| solution.policy.action(x).index()).collect::<Vec<_>>()
    );
    println!("its value from the start: {:.6}", solution.start_value(&mdp));
    // By hand: going on from 1 is worth V(1) = 9 + 0.9 x 0.1 V(1) = 9 / 0.91, more than waiting
    // there (0.5 / (1 - 0.9) = 5); from 0, V(0) = 0.9 (0.9 V(1) + 0.1 V(0)) = 7.29 / 0.8281.
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
    assert_eq!(solution.policy.action(s(1)), go);
    assert!(close(solution.start_value(&mdp), 7.29 / 0.8281), "{}", solution.start_value(&mdp));

    // The occupancy LP (Eq. 3) reaches the same value.
    let lp = solve_lp(&mdp, &reward, &SolverOptions::default())?;
    let objective = lp.objective.ok_or("the LP was not solved")?;
    assert!(
        (objective - solution.start_value(&mdp)).abs() <= 1e-9 * solution.start_value(&mdp),
        "LP {objective}"
    );

    // Going to 1 and waiting there: 5 at 1, so 0.9 x 0.9 x 5 / 0.91 = 4.05 / 0.91 from 0.
    let lazy = Policy::new(&mdp, vec![go, wait, go])?;
    let value = evaluate(&mdp, &lazy, &reward)?;
    println!("value of going to 1 and waiting there: {value:.6}");
    assert!(close(value, 4.05 / 0.91), "{value}");
    Ok(())
}
