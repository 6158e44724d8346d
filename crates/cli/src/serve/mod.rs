//! `evoi serve`: elicitation in a browser. A small synchronous HTTP server (tiny_http: no async
//! runtime to build) serves one page, plain HTML, CSS and JavaScript with no external requests,
//! and a JSON API over the same [`evoi_session::Session`] the terminal uses. It binds to the
//! loopback address unless told otherwise, and every request must carry a random token that the
//! printed address holds.

mod api;
mod page;
mod sessions;
mod view;

use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::Context as _;
use evoi_session::SessionOptions;

pub use api::{ApiError, App, Request, Response, Verb};
pub use view::{MAX_DRAWN_CELLS, MAX_PATH_STATES, MAX_REWARD_VALUES};

/// Largest request body read, in bytes (an answer is a few dozen).
pub const BODY_LIMIT: usize = 4096;

/// How the server's sessions run.
#[derive(Debug, Clone)]
pub struct ServeOptions {
    /// Each session's k, method, seed and operator models.
    pub session: SessionOptions,
    /// At most this many rounds per session.
    pub rounds: usize,
    /// A session stops when its next question's EVOI falls below this.
    pub min_evoi: f64,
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

/// A bound HTTP listener.
pub struct Listener {
    http: tiny_http::Server,
    addr: SocketAddr,
}

impl std::fmt::Debug for Listener {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Listener").field("addr", &self.addr).finish_non_exhaustive()
    }
}

impl Listener {
    /// Listens on `host:port` (port 0: any free port).
    pub fn bind(host: &str, port: u16) -> anyhow::Result<Self> {
        let http = tiny_http::Server::http((host, port))
            .map_err(|e| anyhow::anyhow!("listening on {host}:{port}: {e}"))?;
        let addr = http
            .server_addr()
            .to_ip()
            .with_context(|| format!("listening on {host}:{port}: not an IP address"))?;
        Ok(Self { http, addr })
    }

    /// The address bound.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The address to open, token included (the loopback address when bound to every
    /// interface).
    pub fn url(&self, token: &str) -> String {
        let mut addr = self.addr;
        if addr.ip().is_unspecified() {
            addr.set_ip(std::net::Ipv4Addr::LOCALHOST.into());
        }
        format!("http://{addr}/?token={token}")
    }

    /// Answers requests with `workers` threads until `stop` is set (checked every 100 ms).
    pub fn run(&self, app: &App<'_>, workers: usize, stop: &AtomicBool) {
        std::thread::scope(|scope| {
            for _ in 0..workers.max(1) {
                scope.spawn(|| {
                    while !stop.load(Ordering::Relaxed) {
                        match self.http.recv_timeout(Duration::from_millis(100)) {
                            Ok(Some(request)) => respond(app, request),
                            Ok(None) => {}
                            Err(_) => break,
                        }
                    }
                });
            }
        });
    }
}

/// Reads one request (its body up to [`BODY_LIMIT`]), answers it, and never panics: a fault of
/// ours becomes a 500 JSON error.
fn respond(app: &App<'_>, mut request: tiny_http::Request) {
    use std::io::Read as _;
    let verb = match request.method() {
        tiny_http::Method::Get | tiny_http::Method::Head => Verb::Get,
        tiny_http::Method::Post => Verb::Post,
        _ => Verb::Other,
    };
    let url = request.url().to_string();
    let token = request
        .headers()
        .iter()
        .find(|h| h.field.equiv("X-Evoi-Token"))
        .map(|h| h.value.as_str().to_string());
    let mut body = Vec::new();
    let fits = request.body_length().is_none_or(|n| n <= BODY_LIMIT)
        && request.as_reader().take(BODY_LIMIT as u64 + 1).read_to_end(&mut body).is_ok()
        && body.len() <= BODY_LIMIT;
    let read = Request { verb, url: &url, token: token.as_deref(), body: fits.then_some(&body[..]) };
    let answer = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| app.handle(&read)))
        .unwrap_or_else(|_| Response::error(&ApiError::internal("the server failed on this request")));
    let header = |k: &str, v: &str| tiny_http::Header::from_bytes(k.as_bytes(), v.as_bytes()).ok();
    let mut response = tiny_http::Response::from_data(answer.body).with_status_code(answer.status);
    let headers = [
        header("Content-Type", answer.content_type),
        header("Cache-Control", "no-store"),
        header("X-Content-Type-Options", "nosniff"),
        header("Referrer-Policy", "no-referrer"),
        header(
            "Content-Security-Policy",
            "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; connect-src 'self'; img-src 'self' data: blob:; base-uri 'none'; form-action 'none'; frame-ancestors 'none'",
        ),
        answer
            .download
            .and_then(|name| header("Content-Disposition", &format!("attachment; filename=\"{name}\""))),
    ];
    for h in headers.into_iter().flatten() {
        response.add_header(h);
    }
    // A client that went away cannot be answered; nothing is lost.
    let _ = request.respond(response);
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
    writeln!(out, "evoi serve: {}. Open this address in a browser:", app.describe())?;
    writeln!(out, "  {}", listener.url(app.token()))?;
    writeln!(out, "Press Ctrl-C to stop. Download each session's transcript from the page before stopping.")?;
    out.flush()?;
    listener.run(app, 4, &AtomicBool::new(false));
    Ok(())
}
