//! `evoi-reproduce`: the paper's figures as CSVs, SVGs and a claims table (what
//! `cargo xtask reproduce-figures` runs once the build tools are in place).

use std::path::PathBuf;

use clap::Parser;

#[derive(Parser)]
#[command(name = "evoi-reproduce", about = "Regenerate Figures 3, 5, 6 and 7 of the paper")]
struct Cli {
    #[command(flatten)]
    args: evoi_reproduce::Args,
}

fn main() -> anyhow::Result<()> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap_or_else(|_| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../.."));
    evoi_reproduce::run(Cli::parse().args, &root)
}
