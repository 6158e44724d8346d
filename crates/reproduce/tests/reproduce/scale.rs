//! The scaling figure's quick configuration end to end: its files and columns, one row per
//! point, method and trial where the method runs, and a rerun that resumes every row.

use std::path::Path;

#[test]
fn quick_scaling_figure_writes_its_files_and_resumes() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out = std::env::temp_dir().join(format!("evoi-scale-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let written = evoi_reproduce::scale::run(&root, &out, true, 1, 2017, false).unwrap();
    assert!(written.iter().all(|f| f.exists()), "{written:?}");
    let raw = std::fs::read_to_string(out.join("scale_raw.csv")).unwrap();
    let header = raw.lines().next().unwrap();
    assert!(header.ends_with(",series,states,features"), "{header}");
    // Quick points: n in {5, 10, 20, 50} x k in {2, 4}, and three sizes at n = 100. Methods:
    // ascent, best-known and projection everywhere; enumeration to n = 16; the MILP to n = 10.
    let points = evoi_reproduce::scale::points(true);
    let expected: usize = points.iter().map(|p| 3 + usize::from(p.n <= 16) + usize::from(p.n <= 10)).sum();
    assert_eq!(raw.lines().count() - 1, expected);
    let summary = std::fs::read_to_string(out.join("scale_summary.csv")).unwrap();
    assert_eq!(summary.lines().count() - 1, expected);
    assert!(std::fs::read_to_string(out.join("scale.svg")).unwrap().contains("<svg"));
    let claims = std::fs::read_to_string(out.join("scale_claims.md")).unwrap();
    assert!(claims.contains("| holds |") || claims.contains("| fails |"), "{claims}");
    // A rerun of the same code and settings finds every row and recomputes none: the raw file
    // is unchanged, timings included.
    evoi_reproduce::scale::run(&root, &out, true, 1, 2017, false).unwrap();
    assert_eq!(std::fs::read_to_string(out.join("scale_raw.csv")).unwrap(), raw);
    std::fs::remove_dir_all(&out).unwrap();
}
