//! Elicitation in a browser (`evoi serve`): a small synchronous HTTP server of ours (`http.rs`,
//! bounded in every size and time) serves one page, plain HTML, CSS and JavaScript with no
//! external requests, and a JSON API over the same [`evoi_session::Session`] the terminal
//! uses. It binds to the loopback address unless told otherwise, and every request must carry a
//! random token that the printed address holds.
//!
//! ```
//! use evoi_serve::{App, Request, ServeOptions, Verb};
//! use evoi_session::SessionSettings;
//! let domain = evoi_domain_file::load_str(
//!     r#"
//! [tabular]
//! states = 2
//! actions = 2
//! start = 0
//! terminal = [1]
//! transitions = [
//!   { state = 0, action = 0, to = [{ state = 1, p = 1.0 }] },
//!   { state = 0, action = 1, to = [{ state = 1, p = 1.0 }] },
//! ]
//! [[candidates]]
//! pairs = [{ state = 0, action = 0, value = 1.0 }]
//! [[candidates]]
//! pairs = [{ state = 0, action = 1, value = 1.0 }]
//! "#,
//!     "two.toml",
//! )
//! .unwrap();
//! let settings = SessionSettings::new(&domain);
//! let idle = std::time::Duration::from_secs(60);
//! let app = App::new(&domain, ServeOptions { settings, resume: None, max_sessions: 2, idle }, "t0k3n".into()).unwrap();
//! // Without the token nothing is answered; with it, a session opens at its first question.
//! let refused = app.handle(&Request { verb: Verb::Post, url: "/api/sessions", token: None, body: b"" });
//! assert_eq!(refused.status, 403);
//! let opened = app.handle(&Request { verb: Verb::Post, url: "/api/sessions", token: Some("t0k3n"), body: b"" });
//! assert_eq!(opened.status, 201);
//! let state: serde_json::Value = serde_json::from_slice(&opened.body).unwrap();
//! assert_eq!(state["question"]["round"], 1);
//! ```

mod api;
mod http;
mod page;
mod sessions;
mod view;

use std::sync::atomic::AtomicBool;
use std::time::Duration;

use evoi_session::{SessionError, SessionSettings, Transcript};

pub use api::{ApiError, App, Request, Response, Verb};
pub use http::{HEAD_LIMIT, HEAD_READERS, HEAD_TIME, Head, Listener, REQUEST_TIME, parse_head};
pub use view::{MAX_DRAWN_CELLS, MAX_PATH_STATES, MAX_REWARD_VALUES};

/// What can keep the server from starting or serving.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ServeError {
    /// Room for no session.
    #[error("at most 0 sessions: the server needs room for one")]
    NoSessions,
    /// An idle time of 0.
    #[error("an idle time of 0: every session would expire between two requests")]
    NoIdleTime,
    /// The sessions' settings, or the transcript they resume.
    #[error(transparent)]
    Session(#[from] SessionError),
    /// The operating system refused a socket or gave no random bytes.
    #[error("{what}: {source}")]
    System {
        /// What was being done.
        what: String,
        /// Why it failed.
        source: std::io::Error,
    },
}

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
pub fn new_token() -> Result<String, ServeError> {
    random_hex(16)
        .map_err(|e| ServeError::System { what: "a token".into(), source: std::io::Error::other(e) })
}

/// `evoi serve`: binds, prints the address to open, and answers requests until the process is
/// stopped. Any host but a loopback address is warned about.
pub fn serve(app: &App<'_>, host: &str, port: u16, out: &mut dyn std::io::Write) -> Result<(), ServeError> {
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
    let printing = |source| ServeError::System { what: "printing the address".into(), source };
    out.write_all(text.as_bytes()).map_err(printing)?;
    out.flush().map_err(printing)?;
    listener.run(app, 4, &AtomicBool::new(false))
}
