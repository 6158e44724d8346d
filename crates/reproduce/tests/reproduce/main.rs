//! The integration tests of `crates/reproduce`, in one test binary (each module was a test file),
//! so that the suite links fewer executables.

mod claims;
mod criteria;
mod end_to_end;
mod scale;
mod shards;

use std::path::{Path, PathBuf};

use clap::Parser;

#[derive(Parser)]
struct Cli {
    #[command(flatten)]
    args: evoi_reproduce::Args,
}

/// The repository's root.
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap()
}

/// Runs `reproduce-figures --out OUT ARGS` through the library.
fn reproduce(out: &Path, args: &[&str]) {
    let mut argv = vec!["t", "--out", out.to_str().unwrap()];
    argv.extend_from_slice(args);
    evoi_reproduce::run(Cli::parse_from(argv).args, &root()).unwrap();
}
