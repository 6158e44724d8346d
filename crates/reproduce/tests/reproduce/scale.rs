//! The scaling figure's quick configuration end to end, through the same path as the paper's
//! figures: its files and columns, one row per point, method and trial where the method runs,
//! and a rerun that resumes every row, also after another figure ran into the same directory.

use std::path::Path;

fn run(out: &Path, figures: &str) {
    super::reproduce(out, &["--figures", figures, "--quick"]);
}

#[test]
fn quick_scaling_figure_writes_its_files_and_resumes() {
    let out = std::env::temp_dir().join(format!("evoi-scale-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    run(&out, "scale");
    for file in ["scale_raw.csv", "scale_summary.csv", "scale.svg", "scale_claims.md", "manifest.txt"] {
        assert!(out.join(file).exists(), "{file}");
    }
    let raw = std::fs::read_to_string(out.join("scale_raw.csv")).unwrap();
    let header = raw.lines().next().unwrap();
    assert_eq!(
        header,
        "figure,domain,setting,n,k,method,trial,seed,evoi,epu,eus,seconds,certified_fraction,series,states,features"
    );
    // The certified fraction of the best achievable EVOI: in [0, 1] for the methods with a
    // bound, `-` for query projection, which has none.
    for line in raw.lines().skip(1) {
        let fields: Vec<&str> = line.split(',').collect();
        let (method, certified) = (fields[5], fields[12]);
        if method == "query-projection" {
            assert_eq!(certified, "-", "{line}");
        } else {
            let c: f64 = certified.parse().unwrap_or_else(|_| panic!("{line}"));
            assert!((0.0..=1.0).contains(&c), "{line}");
        }
    }
    // Quick points: n in {5, 10, 20, 50} x k in {2, 4}, and three sizes at n = 100, one trial.
    // Methods: ascent, best-known and projection everywhere; enumeration to n = 16; the MILP
    // to n = 10.
    let points: Vec<usize> = [5, 5, 10, 10, 20, 20, 50, 50, 100, 100, 100].into();
    let expected: usize = points.iter().map(|&n| 3 + usize::from(n <= 16) + usize::from(n <= 10)).sum();
    assert_eq!(raw.lines().count() - 1, expected);
    assert!(raw.contains("\nscale,rock-kinds,-,5,2,greedy-enumeration,0,"), "{raw}");
    assert!(raw.contains(",size,3364,20\n"), "the 58 x 58 grid: {raw}");
    let summary = std::fs::read_to_string(out.join("scale_summary.csv")).unwrap();
    assert!(
        summary.starts_with("figure,domain,setting,n,k,method,trials,evoi_mean,evoi_ci95,seconds_mean,seconds_ci95,certified_fraction_mean,certified_fraction_min,series,"),
        "{summary}"
    );
    assert_eq!(summary.lines().count() - 1, expected);
    assert!(std::fs::read_to_string(out.join("scale.svg")).unwrap().contains("<svg"));
    let claims = std::fs::read_to_string(out.join("scale_claims.md")).unwrap();
    assert_eq!(claims.matches("| holds |").count() + claims.matches("| fails |").count(), 3, "{claims}");
    // Another figure into the same directory leaves the scaling figure's rows resumable: a
    // rerun finds every row and recomputes none (the file is unchanged, timings included).
    run(&out, "7");
    run(&out, "scale");
    assert_eq!(std::fs::read_to_string(out.join("scale_raw.csv")).unwrap(), raw);
    let manifest = std::fs::read_to_string(out.join("manifest.txt")).unwrap();
    assert!(
        manifest.contains("\nfigure 7 seed 2017 ") && manifest.contains("\nfigure scale seed 2017 "),
        "{manifest}"
    );
    std::fs::remove_dir_all(&out).unwrap();
}
