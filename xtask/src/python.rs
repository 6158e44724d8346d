//! The Python package's tests: a virtual environment in `target/python-venv`, the package's
//! wheel built with pip (maturin, in the shared dev profile and with the same build tools, so
//! that nothing compiled for `cargo test` compiles again but the extension module) and
//! installed into it, then pytest; then the wheel alone in a fresh venv without Rust.

use std::path::{Path, PathBuf};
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
        let system = crate::tools::system_python();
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
    // from_gymnasium and from_seals; dask's distributed, for the test of studies run as its tasks.
    let packages = ["numpy", "pytest", "scipy", "gymnasium>=1.1", "seals>=0.2.1", "distributed"];
    run(&mut pip(&packages), &format!("pip install {}", packages.join(" ")))?;
    // The wheel users install; the version does not change between builds, so reinstall it.
    let wheel = wheel(root, env)?;
    let wheel_arg = wheel.to_string_lossy().into_owned();
    run(&mut pip(&["--force-reinstall", "--no-deps", &wheel_arg]), "pip install the wheel")?;
    let mut pytest = Command::new(&python);
    pytest.current_dir(root).args(["-m", "pytest", "-q", "python/tests"]);
    pytest.env("EVOI_BIN", root.join("target").join("debug").join("evoi"));
    run(&mut pytest, "pytest python/tests")?;
    check_wheel(root, &wheel)
}

/// Builds the package's abi3 wheel into `target/wheels` (pip through the package's build
/// backend, maturin, in the shared dev profile) and returns its path.
pub(crate) fn wheel(root: &Path, env: &Env) -> Result<PathBuf, String> {
    let dir = root.join("target").join("wheels");
    let system = crate::tools::system_python();
    let mut c = Command::new(system);
    c.current_dir(root)
        .args(["-m", "pip", "wheel", "--quiet", "--disable-pip-version-check", "--no-input", "--no-deps"])
        .arg("--wheel-dir")
        .arg(&dir)
        .arg("./python");
    for (key, value) in env {
        c.env(key, value);
    }
    run(&mut c, "pip wheel ./python")?;
    // The wheel just written: the newest evoi wheel there.
    let newest = std::fs::read_dir(&dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name().is_some_and(|n| n.to_string_lossy().starts_with("evoi-"))
                && p.extension().is_some_and(|x| x == "whl")
        })
        .max_by_key(|p| p.metadata().and_then(|m| m.modified()).ok());
    newest.ok_or_else(|| format!("pip wheel left no evoi wheel in {}", dir.display()))
}

/// Installs `wheel` into a fresh virtual environment made by a plain `python3 -m venv`, with
/// no cargo or rustc on the PATH, and runs the quickstart there; says how long the install
/// took and how large the wheel is.
fn check_wheel(root: &Path, wheel: &Path) -> Result<(), String> {
    let scratch = root.join("target").join("wheel-check");
    let _ = std::fs::remove_dir_all(&scratch);
    let venv = scratch.join("venv");
    let system = crate::tools::system_python();
    // The PATH without a folder that holds cargo or rustc: the wheel needs no Rust.
    let path = std::env::var_os("PATH").unwrap_or_default();
    let rustless: Vec<PathBuf> = std::env::split_paths(&path)
        .filter(|d| !d.join("cargo").exists() && !d.join("rustc").exists())
        .collect();
    let rustless = std::env::join_paths(rustless).map_err(|e| e.to_string())?;
    let bare = |program: &Path| {
        let mut c = Command::new(program);
        c.env("PATH", &rustless).env_remove("CARGO").env_remove("RUSTC").env_remove("CARGO_HOME");
        c
    };
    // The interpreter itself, found on the whole PATH (a shim such as pyenv's needs it).
    let real = Command::new(system)
        .args(["-c", "import sys; print(sys.executable)"])
        .output()
        .map_err(|e| format!("{system}: {e}"))?;
    let real = PathBuf::from(String::from_utf8_lossy(&real.stdout).trim());
    run(bare(&real).args(["-m", "venv"]).arg(&venv), "python3 -m venv")?;
    let python = venv.join("bin").join("python");
    let start = std::time::Instant::now();
    run(
        bare(&python)
            .args(["-m", "pip", "install", "--quiet", "--disable-pip-version-check", "--no-input"])
            .arg(wheel),
        "pip install of the wheel into a fresh venv",
    )?;
    let seconds = start.elapsed().as_secs_f64();
    run(
        bare(&python)
            .current_dir(&scratch)
            .arg(root.join("python").join("examples").join("quickstart.py"))
            .args(["--rounds", "3"]),
        "the quickstart in the fresh venv",
    )?;
    let size = wheel.metadata().map(|m| m.len()).unwrap_or(0);
    eprintln!(
        "xtask: {} ({:.1} MB) installed into a fresh venv without Rust in {seconds:.1} s (numpy with it), and ran the quickstart",
        wheel.display(),
        size as f64 / 1e6
    );
    let _ = std::fs::remove_dir_all(&scratch);
    Ok(())
}
