//! `evoi serve`: elicitation in a browser. A small synchronous HTTP server of ours (`http.rs`,
//! bounded in every size and time) serves one page, plain HTML, CSS and JavaScript with no
//! external requests, and a JSON API over the same [`evoi_session::Session`] the terminal uses. It binds to the
//! loopback address unless told otherwise, and every request must carry a random token that the
//! printed address holds.

mod api;
mod http;
mod page;
mod sessions;
mod view;

use std::sync::atomic::AtomicBool;
use std::time::Duration;

use evoi_session::{SessionSettings, Transcript};

pub use api::{ApiError, App, Request, Response, Verb};
pub use http::{HEAD_LIMIT, Listener, REQUEST_TIME};
pub use view::{MAX_DRAWN_CELLS, MAX_PATH_STATES, MAX_REWARD_VALUES};

/// Largest request body read, in bytes (an answer is a few dozen).
pub const BODY_LIMIT: usize = 4096;

/// How the server's sessions run.
#[derive(Debug, Clone)]
pub struct ServeOptions {
    /// Each session's settings: k, method, seed, operator model, rounds and minimum EVOI.
    pub settings: SessionSettings,
    /// A transcript every new session resumes from (its settings are `settings`, but for the
    /// rounds and the minimum EVOI, which may differ).
    pub resume: Option<Transcript>,
    /// At most this many sessions at once.
    pub max_sessions: usize,
    /// A session unused for this long is dropped.
    pub idle: Duration,
}

/// `bytes` random bytes from the operating system, as hex.
pub(crate) fn random_hex(bytes: usize) -> Result<String, String> {
    let mut buf = vec![0u8; bytes];
    getrandom::fill(&mut buf).map_err(|e| format!("the operating system gave no random bytes: {e}"))?;
    Ok(buf.iter().map(|b| format!("{b:02x}")).collect())
}

/// A new session token: 128 random bits from the operating system, as hex.
pub fn new_token() -> anyhow::Result<String> {
    random_hex(16).map_err(anyhow::Error::msg)
}

/// `evoi serve`: binds, prints the address to open, and answers requests until the process is
/// stopped. Any host but a loopback address is warned about.
pub fn serve(app: &App<'_>, host: &str, port: u16, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let listener = Listener::bind(host, port)?;
    if !listener.addr().ip().is_loopback() {
        eprintln!(
            "evoi serve: warning: listening on {}, which other machines may reach; anyone who has the \
             printed address (its token included) can answer this session's questions",
            listener.addr()
        );
    }
    // One write, so that a reader who takes the address and closes the pipe stops nothing.
    let text = format!(
        "evoi serve: {}. Open this address in a browser:\n  {}\nPress Ctrl-C to stop. Download each session's transcript from the page before stopping.\n",
        app.describe(),
        listener.url(app.token())
    );
    out.write_all(text.as_bytes())?;
    out.flush()?;
    listener.run(app, 4, &AtomicBool::new(false))?;
    Ok(())
}
