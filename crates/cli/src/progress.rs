//! A progress line on standard error for work that runs longer than a second.

use std::sync::mpsc;
use std::time::{Duration, Instant};

/// Runs `work`; if it is still running after a second, writes `evoi: {label}... N s` to standard
/// error, and again every five seconds, until it returns.
pub(crate) fn while_running<T>(label: &str, work: impl FnOnce() -> T) -> T {
    let (done, finished) = mpsc::channel::<()>();
    let label = label.to_string();
    let start = Instant::now();
    let reporter = std::thread::spawn(move || {
        let mut wait = Duration::from_secs(1);
        while let Err(mpsc::RecvTimeoutError::Timeout) = finished.recv_timeout(wait) {
            eprintln!("evoi: {label}... {} s", start.elapsed().as_secs());
            wait = Duration::from_secs(5);
        }
    });
    let out = work();
    // The reporter ends when it sees the message or the closed channel.
    let _ = done.send(());
    let _ = reporter.join();
    out
}
