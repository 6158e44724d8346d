//! Chromium for the browser test of `evoi serve`: found where the test looks (`EVOI_CHROMIUM`,
//! else `chromium`, `chromium-browser`, `google-chrome` or `google-chrome-stable` on the PATH),
//! or installed from Debian's `chromium` package with apt-get when running as root, in the
//! background while the tests compile.

use std::path::{Path, PathBuf};
use std::thread::JoinHandle;

use crate::tools;

/// Chromium's executable, where the browser test finds it (`crates/cli/tests/cli/serve/cdp.rs`,
/// which xtask cannot share code with: it builds without the workspace's crates).
fn find() -> Option<PathBuf> {
    if let Some(path) = std::env::var_os("EVOI_CHROMIUM") {
        return Some(PathBuf::from(path));
    }
    let dirs = std::env::var_os("PATH")?;
    ["chromium", "chromium-browser", "google-chrome", "google-chrome-stable"]
        .iter()
        .find_map(|name| std::env::split_paths(&dirs).map(|d| d.join(name)).find(|p| p.is_file()))
}

/// Whether Chromium is where the browser test looks.
pub(crate) fn found() -> bool {
    find().is_some()
}

/// Starts installing Chromium if it is missing and can be installed; the handle says how it
/// went. Without Chromium the browser test is skipped, except under `CI`, where it fails.
pub(crate) fn ensure_in_background(root: &Path, install: bool) -> Option<JoinHandle<Result<(), String>>> {
    if find().is_some() {
        return None;
    }
    if !(install && tools::is_root() && tools::has("apt-get")) {
        eprintln!(
            "xtask: Chromium not found, so the browser test of `evoi serve` will be skipped (it fails under CI): \
             install it (Debian/Ubuntu: sudo apt-get install chromium) or set EVOI_CHROMIUM"
        );
        return None;
    }
    let dir = tools::tools_dir(root);
    let log = dir.join("chromium-apt.log");
    eprintln!(
        "xtask: installing Debian's chromium with apt-get for the browser test, while the tests compile \
         (log: {}); pass --no-install to stop this",
        log.display()
    );
    Some(std::thread::spawn(move || {
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        tools::apt_install(&["chromium"], Some(&log))?;
        if find().is_none() {
            return Err(format!(
                "apt-get installed chromium, but it is not on the PATH (see {})",
                log.display()
            ));
        }
        Ok(())
    }))
}
