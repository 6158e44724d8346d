//! `[samples]`: posterior samples read from `.npy` arrays, repeats merged with their weights
//! summed; merging changes no number (query, EVOI, posteriors) against the same samples listed
//! one candidate each; and a field error for each bad input.

use std::path::{Path, PathBuf};

use evoi_domain_file::{DomainFileError, load, load_str};
use evoi_methods::{Asked, Method, MethodOptions, Runner};
use evoi_query::posteriors;
use evoi_testkit::write_npy;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const GRID: &str = "[grid]\nwidth = 5\nheight = 4\nstart = [0, 0]\nterminal_rows = [3]\noff_grid = \"north\"\n\
    moves = [{ name = \"north\", offset = [0, 1] }, { name = \"east\", offset = [1, 1] }, { name = \"west\", offset = [-1, 1] }]\n\
    [features]\na = [[1, 1], [3, 2]]\nb = [[2, 2], [1, 3]]\nc = [[0, 2], [4, 1]]\n";

fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("evoi-samples-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A domain file in `dir` reading `weights.npy` (and `log.npy` when `log`), columns c, a, b.
fn domain(dir: &Path, extra: &str) -> PathBuf {
    let path = dir.join("domain.toml");
    let text =
        format!("{GRID}[samples]\nweights = \"weights.npy\"\nfeatures = [\"c\", \"a\", \"b\"]\n{extra}");
    std::fs::write(&path, text).unwrap();
    path
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1e-300)
}

#[test]
fn repeats_merge_with_their_weights_summed_in_order_of_first_row() {
    let dir = folder("merge");
    // Rows 0, 2 and 5 repeat (row 5 with -0.0 for 0.0); so do 1 and 4.
    let rows = [
        [1.0, 0.0, 2.0],
        [0.5, 0.5, 0.5],
        [1.0, 0.0, 2.0],
        [3.0, -1.0, 0.0],
        [0.5, 0.5, 0.5],
        [1.0, -0.0, 2.0],
    ];
    write_npy(&dir.join("weights.npy"), &[6, 3], &rows.concat()).unwrap();
    write_npy(&dir.join("log.npy"), &[6], &[0.0, 1.0, 0.0, 2.0, 1.0, 0.0]).unwrap();
    let d = load(&domain(&dir, "log_weights = \"log.npy\"\nname_prefix = \"draw\"\n")).unwrap();
    assert_eq!(d.candidate_names(), ["draw 0", "draw 1", "draw 3"]);
    assert_eq!(d.samples_read(), Some(6));
    let e = std::f64::consts::E;
    let total = 3.0 + 2.0 * e + e * e;
    let expected = [3.0 / total, 2.0 * e / total, e * e / total];
    for (p, q) in d.model().prior().probabilities().iter().zip(expected) {
        assert!(close(*p, q), "{p} vs {q}");
    }
    // Columns are named by samples.features: weight 2.0 of row 0 is feature b's.
    let (_, weights) = d.model().rewards().linear_parts().unwrap();
    assert_eq!(weights[0], [0.0, 2.0, 1.0], "features in name order a, b, c");
}

#[test]
fn merging_changes_no_number() {
    let mut rng = ChaCha8Rng::seed_from_u64(35);
    let dir = folder("same");
    let distinct: Vec<[f64; 3]> = (0..6)
        .map(|_| [rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0)])
        .collect();
    // Each sample three times, interleaved, with its own log-weights.
    let order: Vec<usize> = (0..18).map(|i| i % 6).collect();
    let logs: Vec<f64> = (0..18).map(|_| rng.random_range(-1.0..1.0)).collect();
    let rows: Vec<f64> = order.iter().flat_map(|&i| distinct[i]).collect();
    write_npy(&dir.join("weights.npy"), &[18, 3], &rows).unwrap();
    write_npy(&dir.join("log.npy"), &[18], &logs).unwrap();
    let merged = load(&domain(&dir, "log_weights = \"log.npy\"\n")).unwrap();
    assert_eq!((merged.model().num_candidates(), merged.samples_read()), (6, Some(18)));
    // The same 18 samples as 18 candidates, nothing merged.
    let top = logs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let total: f64 = logs.iter().map(|l| (l - top).exp()).sum();
    let mut listed = GRID.to_string();
    for (j, &i) in order.iter().enumerate() {
        let [c, a, b] = distinct[i];
        listed +=
            &format!("[[candidates]]\nname = \"s{j}\"\nweights = {{ a = {a:?}, b = {b:?}, c = {c:?} }}\n");
    }
    let prior: Vec<String> = logs.iter().map(|l| format!("{:?}", (l - top).exp() / total)).collect();
    let listed = format!("prior = [{}]\n{listed}", prior.join(", "));
    let listed = load_str(&listed, "listed.toml").unwrap();
    assert_eq!(listed.model().num_candidates(), 18);
    for k in [2, 3] {
        let run = |d: &evoi_domain::Domain| {
            Runner::new(d.model(), None, MethodOptions::default())
                .run(Method::Greedy, d.model().prior(), k, 0)
                .unwrap()
        };
        let (m, l) = (run(&merged), run(&listed));
        assert!(close(m.evoi, l.evoi) && close(m.epu, l.epu), "k = {k}: EVOI {} vs {}", m.evoi, l.evoi);
        let policies = |a: &Asked| match a {
            Asked::Policies { policies, .. } => policies.clone(),
            Asked::Trajectories { .. } => unreachable!("greedy asks policies"),
        };
        assert_eq!(policies(&m.asked), policies(&l.asked), "k = {k}: the same policies");
        // The merged posterior of each candidate is the sum of its repeats' posteriors.
        let after_m = posteriors(merged.model().prior(), &m.responses).unwrap();
        let after_l = posteriors(listed.model().prior(), &l.responses).unwrap();
        for ((p_m, b_m), (p_l, b_l)) in after_m.iter().zip(&after_l) {
            assert!(close(*p_m, *p_l), "answer probabilities {p_m} vs {p_l}");
            let (Some(b_m), Some(b_l)) = (b_m, b_l) else { continue };
            for (i, q) in b_m.probabilities().iter().enumerate() {
                let summed: f64 = (0..18).filter(|j| order[*j] == i).map(|j| b_l.probabilities()[j]).sum();
                assert!((q - summed).abs() <= 1e-12 * q.max(summed).max(1e-300) + 1e-15, "{q} vs {summed}");
            }
        }
    }
}

#[test]
fn bad_samples_are_field_errors() {
    let dir = folder("bad");
    write_npy(&dir.join("weights.npy"), &[2, 3], &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]).unwrap();
    write_npy(&dir.join("two.npy"), &[2, 2], &[1.0, 2.0, 3.0, 4.0]).unwrap();
    write_npy(&dir.join("log3.npy"), &[3], &[0.0, 0.0, 0.0]).unwrap();
    write_npy(&dir.join("nan.npy"), &[2, 3], &[1.0, f64::NAN, 3.0, 4.0, 5.0, 6.0]).unwrap();
    write_npy(&dir.join("flat.npy"), &[6], &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]).unwrap();
    let cases = [
        ("log_weights = \"log3.npy\"\n", "samples.log_weights", "one log-weight per sample"),
        ("log_weights = \"missing.npy\"\n", "samples.log_weights", "cannot read"),
        ("name_prefix = \" \"\n", "samples.name_prefix", "not empty"),
    ];
    for (extra, field, expected) in cases {
        match load(&domain(&dir, extra)) {
            Err(DomainFileError::Field { field: f, expected: e, .. }) => {
                assert_eq!(f, field, "{extra}");
                assert!(e.contains(expected), "{extra}: {e}");
            }
            other => panic!("{extra}: {other:?}"),
        }
    }
    let replaced = |from: &str, to: &str| {
        let path = domain(&dir, "");
        let text = std::fs::read_to_string(&path).unwrap().replace(from, to);
        std::fs::write(&path, text).unwrap();
        load(&path).unwrap_err().to_string()
    };
    assert!(replaced("weights.npy", "two.npy").contains("one column per feature"));
    assert!(replaced("weights.npy", "nan.npy").contains("samples.weights[0][1]"));
    assert!(replaced("weights.npy", "flat.npy").contains("an array of shape (6,)"));
    assert!(replaced("[\"c\", \"a\", \"b\"]", "[]").contains("1 to 1024 features"));
    assert!(
        replaced("[\"c\", \"a\", \"b\"]", "[\"c\", \"a\", \"a\"]").contains("a feature not listed before")
    );
    assert!(replaced("[\"c\", \"a\", \"b\"]", "[\"c\", \"a\", \"z\"]").contains("the name of a feature"));
    assert!(replaced("[\"c\", \"a\", \"b\"]", "[\"c\", \"a\"]").contains("every feature of [features]"));
    assert!(replaced("[grid]", "prior = [1.0]\n[grid]").contains("no prior"));
}
