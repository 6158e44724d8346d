//! The test kit's hand-written rock grid (`north_grid`, used by the MDP crate's tests and
//! benchmarks) is the same MDP as `GridSpec::northward`, which the rock domain builds.

use evoi_grid::{Cell, GridSpec};
use evoi_mdp::Mdp;

/// Each state-action's successor distribution, merged by state and sorted.
fn rows(mdp: &Mdp) -> Vec<Vec<(u32, f64)>> {
    let mut out = Vec::new();
    for s in mdp.states() {
        for a in mdp.actions() {
            let (succ, probs) = mdp.successors(s, a);
            let mut row: Vec<(u32, f64)> = Vec::new();
            for (&t, &p) in succ.iter().zip(probs) {
                match row.iter_mut().find(|(u, _)| *u == t) {
                    Some(e) => e.1 += p,
                    None => row.push((t, p)),
                }
            }
            row.retain(|&(_, p)| p > 0.0);
            row.sort_by_key(|&(t, _)| t);
            out.push(if mdp.is_terminal(s) { Vec::new() } else { row });
        }
    }
    out
}

#[test]
fn the_test_kits_rock_grid_is_gridspec_northward() {
    for (width, height, noise) in [(5, 30, 0.05), (3, 3, 0.3), (4, 6, 0.0), (1, 4, 0.2), (7, 2, 1.0)] {
        let kit = evoi_testkit::north_grid(width, height, noise);
        let spec = GridSpec::northward(width, height, Cell::new(width / 2, 0), noise).build().unwrap();
        let (ours, _) = spec.into_parts();
        assert_eq!((kit.num_states(), kit.num_actions()), (ours.num_states(), ours.num_actions()));
        assert_eq!(
            kit.start_distribution().collect::<Vec<_>>(),
            ours.start_distribution().collect::<Vec<_>>()
        );
        for s in kit.states() {
            assert_eq!(kit.is_terminal(s), ours.is_terminal(s), "{width}x{height}: state {s:?}");
        }
        for (i, (a, b)) in rows(&kit).iter().zip(rows(&ours)).enumerate() {
            assert_eq!(a.len(), b.len(), "{width}x{height} noise {noise}: pair {i}: {a:?} vs {b:?}");
            for (x, y) in a.iter().zip(&b) {
                assert_eq!(x.0, y.0, "pair {i}");
                assert!((x.1 - y.1).abs() <= 1e-12, "pair {i}: {a:?} vs {b:?}");
            }
        }
    }
}
