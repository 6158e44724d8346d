//! Project task runner: makes sure the build tools are there, then runs the real work.
//!
//! - `cargo xtask reproduce-figures [ARGS]`: the paper's figures (`evoi-reproduce ARGS`);
//! - `cargo xtask test`: the test suite (with Chromium for the browser test, installed if
//!   missing, and GNU parallel for the cluster docs' test, unpacked if missing), the Python package's tests (pytest, in `target/python-venv`) and the figures'
//!   regression check;
//! - `cargo xtask clippy`: the lints (clippy on the workspace, clippy on the libraries without
//!   the HiGHS features, and rustdoc with warnings as errors), with the same tools;
//! - `cargo xtask bench [ARGS]`: `cargo bench ARGS` (criterion), with the same tools;
//! - `cargo xtask wheel`: the Python package's abi3 wheel, into `target/wheels`.
//!
//! It depends on no crate that builds HiGHS, so it compiles on a machine without cmake or
//! libclang, and runs everything in the one `dev` profile (its `test` twin for the tests), so HiGHS compiles once.

mod browser;
mod parallel;
mod python;
mod tools;

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

const USAGE: &str = "\
usage: cargo xtask [--no-install] <task> [ARGS]

tasks:
  reproduce-figures [ARGS]  Figures 3, 5, 6 and 7 as CSVs, SVGs and a claims table (and,
                            with --figures, our scaling figure and criteria study)
                            (ARGS: see `cargo xtask reproduce-figures --help`)
  test                      cargo test --workspace, the Python package's pytest (in a venv,
                            target/python-venv), then reproduce-figures --check (installs
                            Chromium for the browser test and GNU parallel for the cluster
                            docs' test when missing)
  clippy                    cargo clippy --workspace --all-targets -- -D warnings, clippy on
                            the libraries without the HiGHS features, and cargo doc --no-deps
                            --workspace with RUSTDOCFLAGS=-D warnings
  bench [ARGS]              cargo bench ARGS (for example: bench -p evoi-policy-query)
  wheel                     the Python package's abi3 wheel, into target/wheels (`test`
                            also installs it into a fresh venv without Rust and runs the
                            quickstart there)

Each task first makes sure cmake and libclang (needed to build HiGHS) can be found, and
installs what is missing into target/build-tools (PyPI wheels with pip, or Debian's packages
with apt-get when running as root). --no-install (or XTASK_NO_INSTALL=1) turns installing off.";

/// The repository root: the parent of this crate's manifest directory.
fn project_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).parent().map_or_else(|| PathBuf::from("."), Path::to_path_buf)
}

fn cargo(root: &Path, env: &tools::Env, args: &[&str]) -> Result<(), String> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut command = Command::new(cargo);
    command.current_dir(root).args(args);
    for (key, value) in env {
        command.env(key, value);
    }
    let status = command.status().map_err(|e| format!("running cargo {}: {e}", args.join(" ")))?;
    if status.success() { Ok(()) } else { Err(format!("cargo {} failed ({status})", args.join(" "))) }
}

fn run(args: &[String]) -> Result<(), String> {
    let mut install = std::env::var_os("XTASK_NO_INSTALL").is_none_or(|v| v.is_empty() || v == "0");
    let mut rest = args;
    while let Some(first) = rest.first() {
        match first.as_str() {
            "--no-install" => install = false,
            "-h" | "--help" | "help" => {
                println!("{USAGE}");
                return Ok(());
            }
            _ => break,
        }
        rest = &rest[1..];
    }
    let Some((task, task_args)) = rest.split_first() else {
        return Err(format!("no task given\n\n{USAGE}"));
    };
    let root = project_root();
    // The figures' binary is built with the whole workspace's features (`cargo run -p` would
    // resolve them for that package alone, and numpy's bindings switch on a feature of a
    // dependency of faer, so everything under faer would compile twice), in `profile`: `dev`
    // for the figures, `test` after the tests (the same settings, but cargo builds the
    // workspace's crates once per profile name).
    let reproduce = |extra: &[&str], env: &tools::Env, profile: &str| {
        cargo(&root, env, &["build", "--quiet", "--workspace", "--bins", "--profile", profile])?;
        let target = std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| root.join("target"), PathBuf::from);
        let binary = target.join("debug").join("evoi-reproduce");
        let status = Command::new(&binary)
            .current_dir(&root)
            .args(extra)
            .status()
            .map_err(|e| format!("running {}: {e}", binary.display()))?;
        if status.success() {
            Ok(())
        } else {
            Err(format!("evoi-reproduce {} failed ({status})", extra.join(" ")))
        }
    };
    match task.as_str() {
        "reproduce-figures" => {
            let env = tools::ensure(&root, install)?;
            let extra: Vec<&str> = task_args.iter().map(String::as_str).collect();
            reproduce(&extra, &env, "dev")
        }
        "test" => {
            let mut env = tools::ensure(&root, install)?;
            // GNU parallel, for the test of docs/CLUSTER.md's parallel lines.
            if let Some(parallel) = parallel::ensure(&root, install) {
                env.push(("EVOI_PARALLEL".into(), parallel));
            }
            // Chromium (for the browser test) installs while the tests compile.
            let chromium = browser::ensure_in_background(&root, install);
            cargo(&root, &env, &["test", "--workspace", "--no-run"])?;
            match chromium.map(|done| done.join()) {
                Some(Ok(Err(e))) => eprintln!("xtask: installing chromium: {e}"),
                Some(Err(_)) => eprintln!("xtask: installing chromium failed"),
                _ => {}
            }
            cargo(&root, &env, &["test", "--workspace"])?;
            // The browser test (ignored by plain `cargo test`): with Chromium, always; without
            // it, a failure under CI and a visible skip elsewhere. With `--workspace`, as above:
            // `-p evoi-cli` would resolve features for that package alone and rebuild its tree.
            if browser::found() || std::env::var_os("CI").is_some() {
                let browser_test =
                    ["test", "--workspace", "--test", "cli", "--", "--ignored", "serve::browser"];
                cargo(&root, &env, &browser_test)?;
            } else {
                eprintln!(
                    "xtask: SKIPPED the browser test of `evoi serve`: Chromium not found (set EVOI_CHROMIUM)"
                );
            }
            python::test(&root, &env)?;
            reproduce(&["--check"], &env, "test")
        }
        "clippy" => {
            let env = tools::ensure(&root, install)?;
            cargo(&root, &env, &["clippy", "--workspace", "--all-targets", "--", "-D", "warnings"])?;
            // The libraries as the Python package builds them, without the HiGHS features
            // (`lp`, `milp`) that the workspace build turns on.
            let without_highs =
                ["-p", "evoi-lp", "-p", "evoi-mdp", "-p", "evoi-policy-query", "-p", "evoi-methods"];
            let mut args = vec!["clippy"];
            args.extend(without_highs);
            args.extend(["-p", "evoi-python", "--", "-D", "warnings"]);
            cargo(&root, &env, &args)?;
            // The API docs, whose broken links are errors.
            let mut docs = env.clone();
            docs.push(("RUSTDOCFLAGS".into(), "-D warnings".into()));
            cargo(&root, &docs, &["doc", "--no-deps", "--workspace"])
        }
        "wheel" => {
            let env = tools::ensure(&root, install)?;
            let wheel = python::wheel(&root, &env)?;
            let size = wheel.metadata().map(|m| m.len()).unwrap_or(0);
            println!(
                "{} ({:.1} MB): pip install it into any Python >= 3.9 on this platform",
                wheel.display(),
                size as f64 / 1e6
            );
            Ok(())
        }
        "bench" => {
            let env = tools::ensure(&root, install)?;
            let mut a = vec!["bench"];
            a.extend(task_args.iter().map(String::as_str));
            cargo(&root, &env, &a)
        }
        other => Err(format!("unknown task {other:?}\n\n{USAGE}")),
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("xtask: {message}");
            ExitCode::FAILURE
        }
    }
}
