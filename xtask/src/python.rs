//! The Python package's tests: a virtual environment in `target/python-venv`, the package built
//! into it with pip (maturin, in the shared dev profile and with the same build tools, so that
//! nothing compiled for `cargo test` compiles again but the extension module), then pytest.

use std::path::Path;
use std::process::Command;

use crate::tools::Env;

fn run(command: &mut Command, what: &str) -> Result<(), String> {
    let status = command.status().map_err(|e| format!("{what}: {e}"))?;
    if status.success() { Ok(()) } else { Err(format!("{what} failed ({status})")) }
}

/// Builds and installs the package, then runs pytest on `python/tests`.
pub(crate) fn test(root: &Path, env: &Env) -> Result<(), String> {
    let venv = root.join("target").join("python-venv");
    let python = venv.join("bin").join("python");
    if !python.exists() {
        let system = if crate::tools::has("python3") { "python3" } else { "python" };
        run(Command::new(system).args(["-m", "venv"]).arg(&venv), "creating target/python-venv")?;
    }
    let pip = |args: &[&str]| {
        let mut c = Command::new(&python);
        c.current_dir(root)
            .args(["-m", "pip", "install", "--quiet", "--disable-pip-version-check", "--no-input"])
            .args(args);
        for (key, value) in env {
            c.env(key, value);
        }
        c
    };
    // scipy, for the test of scipy.sparse transitions; gymnasium and seals, for the tests of
    // from_gymnasium and from_seals.
    let packages = ["numpy", "pytest", "scipy", "gymnasium>=1.0", "seals>=0.2.1"];
    run(&mut pip(&packages), &format!("pip install {}", packages.join(" ")))?;
    // The version does not change between builds: reinstall what was just built.
    run(&mut pip(&["--force-reinstall", "--no-deps", "./python"]), "pip install ./python")?;
    let mut pytest = Command::new(&python);
    pytest.current_dir(root).args(["-m", "pytest", "-q", "python/tests"]);
    pytest.env("EVOI_BIN", root.join("target").join("debug").join("evoi"));
    run(&mut pytest, "pytest python/tests")
}
