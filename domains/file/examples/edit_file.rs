//! Load a domain file, change it (more slip, a new candidate), write it back as TOML and load
//! the result. Run: `cargo run -p evoi-domain-file --example edit_file`.

use std::path::PathBuf;

use evoi_domain_file::{CandidateSection, load, parse_str, to_toml};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/domains/custom-world.toml");
    let original = load(&path)?;
    println!("{}: {} candidates", path.display(), original.candidate_names().len());

    // The file's fields, unchecked: change what you like.
    let mut file = parse_str(&std::fs::read_to_string(&path)?, "custom-world.toml")?;
    if let Some(grid) = file.grid.as_mut() {
        grid.noise = 0.2;
    }
    file.candidates.push(CandidateSection {
        name: Some("puddle lover".into()),
        weights: [("puddle".to_string(), 1.0)].into(),
        ..CandidateSection::default()
    });
    file.prior = None; // uniform over the three

    // Written back as TOML, it loads like any file.
    let text = to_toml(&file)?;
    let out = std::env::temp_dir().join(format!("evoi-edited-{}.toml", std::process::id()));
    std::fs::write(&out, &text)?;
    let edited = load(&out)?;
    std::fs::remove_file(&out)?;
    println!("{}: {:?}", out.display(), edited.candidate_names());
    assert_eq!(edited.candidate_names(), ["fountain", "garden", "puddle lover"]);
    assert_eq!(edited.model().prior().probabilities(), [1.0 / 3.0; 3]);
    // More slip lowers the fountain candidate's best value.
    let v = |d: &evoi_domain_file::Domain| -> Result<f64, Box<dyn std::error::Error>> {
        Ok(d.model().candidate_optima()?.max_values()[0])
    };
    println!("the fountain's best value: {:.4} before, {:.4} after", v(&original)?, v(&edited)?);
    assert!(v(&edited)? < v(&original)?);
    Ok(())
}
