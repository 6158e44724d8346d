//! Finding, or installing, the two build tools HiGHS needs: cmake (to build it) and libclang
//! (for bindgen to generate its bindings).
//!
//! In order: tools already there (`CMAKE` or `cmake` on PATH; `LIBCLANG_PATH` or a libclang
//! where bindgen looks), tools an earlier run installed under `target/build-tools`, the PyPI
//! wheels `cmake` and `libclang` installed there with `python3 -m pip install --target` (no
//! root, nothing changed outside the checkout), Debian's packages through apt-get when running
//! as root, and otherwise an error naming the commands to run.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Environment variables that point the build at tools found outside the default places.
pub(crate) type Env = Vec<(String, PathBuf)>;

/// Where this checkout keeps the tools it installs.
pub(crate) fn tools_dir(root: &Path) -> PathBuf {
    root.join("target").join("build-tools")
}

/// Makes sure cmake and libclang can be found, installing what is missing unless `install` is
/// false, and returns the variables to set for cargo.
pub(crate) fn ensure(root: &Path, install: bool) -> Result<Env, String> {
    let dir = tools_dir(root);
    let mut env = Env::new();
    let mut cmake = find_cmake(&dir);
    let mut clang = find_libclang(&dir);
    let missing: Vec<&str> = [("cmake", cmake.is_none()), ("libclang", clang.is_none())]
        .into_iter()
        .filter_map(|(name, absent)| absent.then_some(name))
        .collect();
    if !missing.is_empty() {
        if !install {
            return Err(format!(
                "{} not found and --no-install was given.\n{}",
                missing.join(" and "),
                manual_instructions()
            ));
        }
        eprintln!(
            "xtask: installing {} (HiGHS is built from source with cmake, and its bindings are generated with libclang) \
             into {} with pip; pass --no-install to stop this",
            missing.join(" and "),
            dir.display()
        );
        let pip_ok = pip_install(&dir, &missing);
        cmake = cmake.or_else(|| find_cmake(&dir));
        clang = clang.or_else(|| find_libclang(&dir));
        if (cmake.is_none() || clang.is_none()) && is_root() && has("apt-get") {
            eprintln!(
                "xtask: {}; installing Debian's cmake and libclang-dev with apt-get instead",
                if pip_ok {
                    "the wheels did not provide every tool"
                } else {
                    "pip could not install the wheels"
                }
            );
            apt_install(&["cmake", "libclang-dev"], None)?;
            cmake = cmake.or_else(|| find_cmake(&dir));
            clang = clang.or_else(|| find_libclang(&dir));
        }
    }
    match cmake {
        Some(Found::Default) => {}
        Some(Found::At(path)) => env.push(("CMAKE".into(), path)),
        None => return Err(format!("cmake is still missing.\n{}", manual_instructions())),
    }
    match clang {
        Some(Found::Default) => {}
        Some(Found::At(path)) => env.push(("LIBCLANG_PATH".into(), path)),
        None => return Err(format!("libclang is still missing.\n{}", manual_instructions())),
    }
    record(&dir, &env)?;
    Ok(env)
}

/// The file `.cargo/config.toml` includes (when it exists), so that plain cargo commands run in
/// this checkout see the tools the xtask found, as the xtask's own cargo runs do: the same
/// `CMAKE` and `LIBCLANG_PATH`, so that HiGHS is not rebuilt. A variable set in the shell still
/// wins (cargo's `[env]` does not override the environment).
pub(crate) const CARGO_ENV: &str = "cargo-env.toml";

/// Writes `dir/cargo-env.toml` with `env` (whole, through a temporary file and a rename).
fn record(dir: &Path, env: &Env) -> Result<(), String> {
    let quoted = |p: &Path| {
        let text = p.display().to_string();
        format!("\"{}\"", text.replace('\\', "\\\\").replace('"', "\\\""))
    };
    let mut text = String::from(
        "# Written by `cargo xtask`: the build tools it found for HiGHS, read by plain cargo commands in\n\
         # this checkout through the `include` of .cargo/config.toml. Rewritten on every xtask run.\n[env]\n",
    );
    for (key, value) in env {
        // A bare program name (`cmake`) is looked up on PATH; a relative path is made absolute.
        let bare = value.components().count() == 1;
        let absolute = if value.is_absolute() || bare {
            value.clone()
        } else {
            std::env::current_dir().map_or(value.clone(), |d| d.join(value))
        };
        text.push_str(&format!("{key} = {}\n", quoted(&absolute)));
    }
    std::fs::create_dir_all(dir).map_err(|e| format!("creating {}: {e}", dir.display()))?;
    let path = dir.join(CARGO_ENV);
    let tmp = dir.join(format!(".{CARGO_ENV}.tmp-{}", std::process::id()));
    std::fs::write(&tmp, text).map_err(|e| format!("writing {}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, &path).map_err(|e| format!("writing {}: {e}", path.display()))
}

/// Where a tool was found.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Found {
    /// Where the build looks by itself.
    Default,
    /// Here, to be passed through the environment.
    At(PathBuf),
}

fn find_cmake(dir: &Path) -> Option<Found> {
    let set = std::env::var_os("CMAKE").map(PathBuf::from);
    if let Some(path) = &set
        && runs(path)
    {
        // Recorded for plain cargo commands, which may run without the variable.
        return Some(Found::At(path.clone()));
    }
    if runs(Path::new("cmake")) {
        // A `CMAKE` that does not run would be used by the build all the same: override it.
        return Some(if set.is_some() { Found::At(PathBuf::from("cmake")) } else { Found::Default });
    }
    let wheel = dir.join("cmake").join("data").join("bin").join("cmake");
    runs(&wheel).then_some(Found::At(wheel))
}

fn runs(program: &Path) -> bool {
    Command::new(program).arg("--version").output().is_ok_and(|o| o.status.success())
}

/// A libclang shared library in `dir` (libclang.so, libclang.so.N, libclang-N.so, or the
/// macOS and Windows names), not libclang-cpp.
fn has_libclang(dir: &Path) -> bool {
    let Ok(entries) = std::fs::read_dir(dir) else { return false };
    entries.filter_map(Result::ok).any(|e| {
        let name = e.file_name().to_string_lossy().to_string();
        let versioned =
            name.strip_prefix("libclang-").is_some_and(|rest| rest.starts_with(|c: char| c.is_ascii_digit()));
        (name.starts_with("libclang.so") || name == "libclang.dylib" || name == "libclang.dll" || versioned)
            && !name.starts_with("libclang-cpp")
    })
}

fn find_libclang(dir: &Path) -> Option<Found> {
    // LIBCLANG_PATH may name the folder or the library itself.
    if let Some(path) = std::env::var_os("LIBCLANG_PATH").map(PathBuf::from)
        && (has_libclang(&path) || path.parent().is_some_and(has_libclang) && path.is_file())
    {
        return Some(Found::At(path));
    }
    // The directories bindgen's clang-sys searches by default on Linux and macOS.
    let mut dirs: Vec<PathBuf> = [
        "/usr/lib",
        "/usr/lib64",
        "/usr/local/lib",
        "/usr/lib/x86_64-linux-gnu",
        "/usr/lib/aarch64-linux-gnu",
    ]
    .into_iter()
    .map(PathBuf::from)
    .collect();
    for base in ["/usr/lib", "/usr/local/opt"] {
        if let Ok(entries) = std::fs::read_dir(base) {
            for e in entries.filter_map(Result::ok) {
                let name = e.file_name().to_string_lossy().to_string();
                if name.starts_with("llvm") {
                    dirs.push(e.path().join("lib"));
                }
            }
        }
    }
    dirs.push(PathBuf::from("/Library/Developer/CommandLineTools/usr/lib"));
    dirs.push(PathBuf::from("/opt/homebrew/opt/llvm/lib"));
    if let Ok(o) = Command::new("llvm-config").arg("--libdir").output()
        && o.status.success()
    {
        dirs.push(PathBuf::from(String::from_utf8_lossy(&o.stdout).trim()));
    }
    if dirs.iter().any(|d| has_libclang(d)) {
        return Some(Found::Default);
    }
    let wheel = dir.join("clang").join("native");
    has_libclang(&wheel).then_some(Found::At(wheel))
}

fn pip_install(dir: &Path, missing: &[&str]) -> bool {
    let python = system_python();
    let status = Command::new(python)
        // Installing into a folder of the checkout as root is what is meant here.
        .env("PIP_ROOT_USER_ACTION", "ignore")
        .args(["-m", "pip", "install", "--quiet", "--disable-pip-version-check", "--no-input", "--target"])
        .arg(dir)
        .args(missing)
        .status();
    matches!(status, Ok(s) if s.success())
}

/// Installs Debian's `packages` with apt-get (as root), its output to `log` if given.
pub(crate) fn apt_install(packages: &[&str], log: Option<&Path>) -> Result<(), String> {
    let run = |args: &[&str]| {
        let mut command = Command::new("apt-get");
        command.args(args).env("DEBIAN_FRONTEND", "noninteractive");
        if let Some(log) = log {
            let file = std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(log)
                .map_err(|e| format!("{}: {e}", log.display()))?;
            let err = file.try_clone().map_err(|e| e.to_string())?;
            command.stdout(file).stderr(err);
        }
        command.status().map_err(|e| format!("apt-get: {e}")).and_then(|s| {
            if s.success() { Ok(()) } else { Err(format!("apt-get {} failed: {s}", args.join(" "))) }
        })
    };
    run(&["update", "-qq"])?;
    let mut install = vec!["install", "-y", "-qq", "--no-install-recommends"];
    install.extend_from_slice(packages);
    run(&install)
}

/// The machine's Python: `python3`, else `python`.
pub(crate) fn system_python() -> &'static str {
    if has("python3") { "python3" } else { "python" }
}

pub(crate) fn has(program: &str) -> bool {
    Command::new(program).arg("--version").output().is_ok()
}

pub(crate) fn is_root() -> bool {
    Command::new("id").arg("-u").output().is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

fn manual_instructions() -> &'static str {
    "Install them, then run the command again:\n  \
     Debian/Ubuntu: sudo apt-get install cmake libclang-dev\n  \
     Fedora:        sudo dnf install cmake clang-devel\n  \
     macOS:         brew install cmake llvm   (then export LIBCLANG_PATH=$(brew --prefix llvm)/lib)\n  \
     any system with Python 3: python3 -m pip install --target target/build-tools cmake libclang"
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn libclang_names() {
        let dir = std::env::temp_dir().join(format!("xtask-libclang-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("libclang-cpp.so.14"), "").unwrap();
        assert!(!has_libclang(&dir), "libclang-cpp is not libclang");
        std::fs::write(dir.join("libclang-14.so.1"), "").unwrap();
        assert!(has_libclang(&dir));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
