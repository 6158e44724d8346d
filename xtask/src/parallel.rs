//! GNU parallel for the test of docs/CLUSTER.md's parallel lines: `parallel` on the PATH, else
//! one an earlier run unpacked, else Debian's `parallel` package: installed with apt-get when
//! running as root, otherwise fetched with `apt-get download` and unpacked with `dpkg-deb -x`
//! into `target/build-tools/parallel` (no root, nothing changed outside the checkout). Without
//! it that part of the test is skipped, except under `CI`, where it fails.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::tools;

/// The executable the test runs: on the PATH (`None`: the test finds it there itself), or the
/// one unpacked under `target/build-tools`, fetched now if `install` allows.
pub(crate) fn ensure(root: &Path, install: bool) -> Option<PathBuf> {
    if is_gnu(Path::new("parallel")) {
        return None;
    }
    let dir = tools::tools_dir(root).join("parallel");
    let unpacked = dir.join("usr").join("bin").join("parallel");
    if unpacked.is_file() {
        return Some(unpacked);
    }
    if install && tools::is_root() && tools::has("apt-get") {
        // As root (CI): Debian's package, as for Chromium.
        let log = tools::tools_dir(root).join("parallel-apt.log");
        eprintln!("xtask: installing Debian's parallel with apt-get for a test (log: {})", log.display());
        let installed = std::fs::create_dir_all(tools::tools_dir(root))
            .map_err(|e| e.to_string())
            .and_then(|()| tools::apt_install(&["parallel"], Some(&log)));
        match installed {
            Ok(()) if is_gnu(Path::new("parallel")) => return None,
            Ok(()) => eprintln!("xtask: apt-get installed parallel, but it is not on the PATH"),
            Err(e) => eprintln!("xtask: installing parallel: {e}"),
        }
    }
    if !(install && tools::has("apt-get") && tools::has("dpkg-deb")) {
        eprintln!(
            "xtask: GNU parallel not found, so the test of docs/CLUSTER.md's parallel lines will be skipped \
             (it fails under CI): install it (Debian/Ubuntu: sudo apt-get install parallel) or set EVOI_PARALLEL"
        );
        return None;
    }
    eprintln!("xtask: fetching Debian's parallel package into {} for a test", dir.display());
    let fetched = fetch(&dir).and_then(|()| {
        if unpacked.is_file() { Ok(unpacked) } else { Err("the package holds no usr/bin/parallel".into()) }
    });
    fetched.map_err(|e| eprintln!("xtask: fetching GNU parallel: {e}")).ok()
}

/// Whether `program` is GNU parallel (moreutils has a `parallel` of other options).
fn is_gnu(program: &Path) -> bool {
    Command::new(program)
        .arg("--version")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).contains("GNU parallel"))
}

/// `apt-get download parallel` in `dir`, then `dpkg-deb -x` of it there.
fn fetch(dir: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let run = |c: &mut Command, what: &str| -> Result<(), String> {
        let status = c.status().map_err(|e| format!("{what}: {e}"))?;
        if status.success() { Ok(()) } else { Err(format!("{what} failed ({status})")) }
    };
    run(
        Command::new("apt-get").args(["download", "--quiet", "parallel"]).current_dir(dir),
        "apt-get download",
    )?;
    let deb = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| p.extension().is_some_and(|x| x == "deb"))
        .ok_or("apt-get download left no .deb")?;
    run(Command::new("dpkg-deb").arg("-x").arg(&deb).arg(dir), "dpkg-deb -x")
}
