//! What the CLI's test binaries share: the example domains' paths and running the `evoi` binary.
#![allow(dead_code, unreachable_pub)]

use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Stdio};

/// The path of a shipped example domain.
pub fn example(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/domains").join(name)
}

/// Runs `evoi ARGS` with `stdin` as its input (written from another thread, so a command that
/// prints before it reads never blocks) and extra environment: (stdout, stderr, success).
pub fn evoi_env(args: &[&str], stdin: impl AsRef<[u8]>, env: &[(&str, &str)]) -> (String, String, bool) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_evoi"));
    cmd.args(args).stdin(Stdio::piped()).stdout(Stdio::piped()).stderr(Stdio::piped());
    for (k, v) in env {
        cmd.env(k, v);
    }
    let mut child = cmd.spawn().expect("the evoi binary runs");
    let mut input = child.stdin.take().expect("a piped stdin");
    let bytes = stdin.as_ref().to_vec();
    // A command that exits before reading all its input closes the pipe; that is not a failure.
    let writer = std::thread::spawn(move || {
        let _ = input.write_all(&bytes);
    });
    let out = child.wait_with_output().expect("the evoi binary finishes");
    let _ = writer.join();
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        out.status.success(),
    )
}

/// [`evoi_env`] with no extra environment.
pub fn evoi(args: &[&str], stdin: impl AsRef<[u8]>) -> (String, String, bool) {
    evoi_env(args, stdin, &[])
}

/// A JSON list of numbers.
pub fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array().expect("a list").iter().map(|x| x.as_f64().expect("a number")).collect()
}
