//! Project task runner: `cargo xtask reproduce-figures` regenerates the paper's evaluation.

// A binary exports nothing: `pub` inside it only marks the modules' interfaces.
#![allow(unreachable_pub)]

mod figures;

use std::path::PathBuf;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "xtask", about = "Project tasks")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Regenerate Figures 3, 5, 6 and 7 of the paper as CSVs, SVG plots and a claims table.
    ReproduceFigures(figures::Args),
}

/// The repository root: the parent of this crate's manifest directory.
fn project_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).parent().expect("xtask lives in the repository").to_path_buf()
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::ReproduceFigures(args) => figures::run(args, &project_root()),
    }
}
