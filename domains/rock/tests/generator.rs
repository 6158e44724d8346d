//! The rock generators against the protocol: counts, ranges, partitions, overlapping bonus sets,
//! settings, seeds, bad configurations and the drawing; and the authors' protocol.

use evoi_grid::Cell;
use evoi_rock::{BonusRocks, RewardSetting, RockConfig, RockError};

use std::collections::HashSet;

#[test]
fn counts_ranges_and_partition_follow_the_spec() {
    for (n, setting) in [(5, RewardSetting::One), (10, RewardSetting::HalfTwo), (10, RewardSetting::OneFive)]
    {
        let inst = RockConfig::paper(n, setting).generate(42).unwrap();
        let m = 4 * n;
        assert_eq!(inst.rocks.len(), m);
        assert_eq!(inst.rocks.iter().collect::<HashSet<_>>().len(), m, "rocks are distinct");
        assert!(inst.rocks.iter().all(|c| c.x < 5 && c.y <= 28));
        for i in 0..n {
            assert_eq!(inst.owner.iter().filter(|&&o| o == i).count(), 4, "group sizes are m / n");
        }
        assert_eq!(inst.model.num_candidates(), n);
        assert_eq!(inst.model.prior().probabilities(), vec![1.0 / n as f64; n].as_slice());
        let mdp = inst.model.mdp();
        for i in 0..n {
            let r = inst.model.rewards().reward(i);
            for (rock, &cell) in inst.rocks.iter().enumerate() {
                let s = inst.geometry.state(cell);
                let v = r.values()[mdp.pair(s, evoi_mdp::ActionId::new(0))];
                let expected = if inst.owner[rock] == i { setting.positive_values(n)[i] } else { -1.0 };
                assert_eq!(v, expected);
            }
            let nonzero = r.values().iter().filter(|&&v| v != 0.0).count();
            assert_eq!(nonzero, 3 * m, "only rock cells carry reward (3 actions each)");
        }
    }
}

#[test]
fn independent_bonus_sets_overlap_and_serve_any_n() {
    let config = RockConfig {
        candidates: 1000,
        rocks: Some(145),
        bonus: BonusRocks::Independent { per_candidate: 4 },
        ..RockConfig::default()
    };
    let inst = config.generate(5).unwrap();
    assert_eq!(inst.model.num_candidates(), 1000);
    assert!(inst.bonus.iter().all(|b| b.len() == 4 && b.windows(2).all(|w| w[0] < w[1])));
    let mut count = vec![0; 145];
    for b in &inst.bonus {
        for &rock in b {
            count[rock] += 1;
        }
    }
    assert!(count.iter().any(|&c| c > 1), "1000 sets of 4 among 145 rocks overlap");
    let a = evoi_mdp::ActionId::new(0);
    for (i, b) in inst.bonus.iter().enumerate().take(20) {
        let r = inst.model.rewards().reward(i);
        for (rock, &cell) in inst.rocks.iter().enumerate() {
            let v = r.values()[inst.model.mdp().pair(inst.geometry.state(cell), a)];
            assert_eq!(v, if b.contains(&rock) { 1.0 } else { -1.0 });
        }
    }
    let bad = RockConfig { bonus: BonusRocks::Independent { per_candidate: 200 }, ..config };
    assert!(matches!(bad.generate(0), Err(RockError::TooManyBonusRocks { .. })));
}

#[test]
fn settings_positive_values() {
    assert_eq!(RewardSetting::One.positive_values(3), vec![1.0, 1.0, 1.0]);
    assert_eq!(RewardSetting::HalfTwo.positive_values(5), vec![2.0, 2.0, 1.0, 1.0, 1.0]);
    assert_eq!(RewardSetting::OneFive.positive_values(3), vec![5.0, 1.0, 1.0]);
    assert_eq!(RewardSetting::from_number(2), Some(RewardSetting::HalfTwo));
    assert_eq!(RewardSetting::from_number(4), None);
}

#[test]
fn determinism_per_seed() {
    let c = RockConfig::paper(10, RewardSetting::One);
    let (a, b, other) = (c.generate(7).unwrap(), c.generate(7).unwrap(), c.generate(8).unwrap());
    assert_eq!((&a.rocks, &a.owner), (&b.rocks, &b.owner));
    assert_ne!(a.rocks, other.rocks);
}

#[test]
fn bad_configurations() {
    let c = RockConfig { candidates: 0, ..RockConfig::default() };
    assert_eq!(c.generate(0).unwrap_err(), RockError::NoCandidates);
    let c = RockConfig { rocks: Some(7), ..RockConfig::default() };
    assert!(matches!(c.generate(0), Err(RockError::UnevenPartition { .. })));
    let c = RockConfig { rocks: Some(200), ..RockConfig::default() };
    assert!(matches!(c.generate(0), Err(RockError::TooManyRocks { .. })));
    let c = RockConfig { positive: Some(vec![1.0]), ..RockConfig::default() };
    assert!(matches!(c.generate(0), Err(RockError::PositiveValues { .. })));
    let c = RockConfig { negative: f64::NAN, ..RockConfig::default() };
    assert!(matches!(c.generate(0), Err(RockError::NotFinite { .. })));
    let c = RockConfig { noise: 2.0, ..RockConfig::default() };
    assert!(matches!(c.generate(0), Err(RockError::Grid(_))));
}

#[test]
fn rendering_shows_rocks_start_and_paths() {
    let inst = RockConfig::default().generate(3).unwrap();
    let text = inst.render(&[("path".into(), vec![Cell::new(2, 1)], '*')]);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 31);
    assert!(lines[30].contains('S'));
    assert!(lines[29].contains('*'));
    let rock_marks: usize = lines[1..].iter().map(|l| l.chars().filter(|c| c.is_ascii_digit()).count()).sum();
    // A rock may hide under the start or the path.
    assert!(rock_marks >= 18, "{text}");
}

/// The successors of `cell` under action `a`, as cells with probabilities.
fn successors(inst: &evoi_rock::RockInstance, cell: Cell, a: u32) -> Vec<(Cell, f64)> {
    let (succ, probs) = inst.model.mdp().successors(inst.geometry.state(cell), evoi_mdp::ActionId::new(a));
    let mut row: Vec<(Cell, f64)> =
        succ.iter().zip(probs).map(|(&s, &p)| (inst.geometry.cell(evoi_mdp::StateId::new(s)), p)).collect();
    row.retain(|&(_, p)| p > 0.0);
    row.sort_by_key(|&(c, _)| (c.x, c.y));
    row
}

fn assert_row(got: &[(Cell, f64)], expected: &[(Cell, f64)]) {
    assert_eq!(got.len(), expected.len(), "{got:?} against {expected:?}");
    for ((c, p), (d, q)) in got.iter().zip(expected) {
        assert_eq!(c, d, "{got:?} against {expected:?}");
        assert!((p - q).abs() <= 1e-15, "{got:?} against {expected:?}");
    }
}

#[test]
fn authors_noise_gives_each_other_reachable_cell_its_share() {
    let inst = RockConfig::authors(5, RewardSetting::One).generate(1).unwrap();
    let c = Cell::new;
    // Inner cell, north-east: the three reachable cells differ, 0.9 / 0.05 / 0.05.
    assert_row(&successors(&inst, c(2, 5), 1), &[(c(1, 6), 0.05), (c(2, 6), 0.05), (c(3, 6), 0.9)]);
    // Inner cell, north.
    assert_row(&successors(&inst, c(1, 5), 0), &[(c(0, 6), 0.05), (c(1, 6), 0.9), (c(2, 6), 0.05)]);
    // West border: north-west becomes north, so two cells are reachable: 0.95 / 0.05.
    assert_row(&successors(&inst, c(0, 3), 0), &[(c(0, 4), 0.95), (c(1, 4), 0.05)]);
    assert_row(&successors(&inst, c(0, 3), 2), &[(c(0, 4), 0.95), (c(1, 4), 0.05)]);
    assert_row(&successors(&inst, c(0, 3), 1), &[(c(0, 4), 0.05), (c(1, 4), 0.95)]);
    // East border.
    assert_row(&successors(&inst, c(4, 7), 2), &[(c(3, 8), 0.95), (c(4, 8), 0.05)]);
    assert_row(&successors(&inst, c(4, 7), 1), &[(c(3, 8), 0.05), (c(4, 8), 0.95)]);
    // The paper's rule on the same inner cell: 0.95 + 0.05 / 3 intended, 0.05 / 3 elsewhere.
    let paper = RockConfig::paper(5, RewardSetting::One).generate(1).unwrap();
    let n = 0.05 / 3.0;
    assert_row(&successors(&paper, c(2, 5), 1), &[(c(1, 6), n), (c(2, 6), n), (c(3, 6), 0.95 + n)]);
}

#[test]
fn authors_protocol_starts_in_the_corner_with_overlapping_bonus_sets() {
    let mut overlapped = 0;
    for seed in 0..20 {
        let inst = RockConfig::authors(5, RewardSetting::HalfTwo).generate(seed).unwrap();
        let start: Vec<_> = inst.model.mdp().start_distribution().collect();
        assert_eq!(start.len(), 1);
        assert_eq!(inst.geometry.cell(start[0].0), Cell::new(0, 0));
        assert_eq!(inst.rocks.len(), 20);
        assert!(inst.rocks.iter().all(|c| c.y <= 28), "no rock on the terminal row");
        assert!(inst.bonus.iter().all(|b| b.len() == 4), "m / n = 4 bonus rocks each");
        let mut holders = [0; 20];
        inst.bonus.iter().flatten().for_each(|&r| holders[r] += 1);
        if holders.iter().any(|&h| h > 1) {
            overlapped += 1;
        }
        // Every rock pays in its cell for every action: the candidate's bonus if it is one of
        // its rocks, -1 otherwise; setting #2 gives the first floor(5 / 2) candidates 2.
        let mdp = inst.model.mdp();
        for i in 0..5 {
            let r = inst.model.rewards().reward(i);
            for (rock, &cell) in inst.rocks.iter().enumerate() {
                let own = if i < 2 { 2.0 } else { 1.0 };
                for a in 0..3 {
                    let v = r.values()[mdp.pair(inst.geometry.state(cell), evoi_mdp::ActionId::new(a))];
                    assert_eq!(v, if inst.bonus[i].contains(&rock) { own } else { -1.0 });
                }
            }
            assert_eq!(r.values().iter().filter(|&&v| v != 0.0).count(), 3 * 20);
        }
    }
    // With 5 sets of 4 among 20 rocks, overlaps are the rule: P(all disjoint) is about 1e-5.
    assert!(overlapped >= 15, "{overlapped} of 20 instances had overlapping bonus sets");
}

#[test]
fn authors_protocol_rocks_may_sit_on_the_start_and_unreachable_cells() {
    // From (0, 0) the cells (x, y) with x > y are unreachable; the rocks are drawn from every
    // cell below the top row all the same.
    let (mut on_start, mut unreachable) = (false, false);
    for seed in 0..200 {
        let inst = RockConfig::authors(5, RewardSetting::One).generate(seed).unwrap();
        on_start |= inst.rocks.contains(&Cell::new(0, 0));
        unreachable |= inst.rocks.iter().any(|c| c.x > c.y);
    }
    assert!(on_start && unreachable);
}
