//! HTTP/1.1 for `evoi serve`, bounded everywhere: one request per connection (`Connection:
//! close`), a head of at most 16 KiB parsed by httparse within [`HEAD_TIME`] (1 s) of the
//! connection, a body of at most [`BODY_LIMIT`] bytes read only after the token is checked and
//! only when its declared length fits, 10 s for the whole request, and at most a few
//! connections queued before new ones are turned away with a 503.
//!
//! Two stages of threads: [`HEAD_READERS`] threads read heads and check the token, and only a
//! request with the token reaches the workers that read its body and answer it. A client that
//! trickles its head, or sends nothing, holds a head reader for at most a second and never a
//! worker, so twenty such clients leave the workers free. (Threads rather than an event loop:
//! the waiting is bounded by the deadline, and a head reader costs a stack and 16 KiB.)
//!
//! A general-purpose server was not used: tiny_http 0.12, the light one, allocates the
//! declared length of a body it drains, which one request can turn into an abort.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use crate::api::{ApiError, App, Request, Response, Verb};
use crate::{BODY_LIMIT, ServeError};

/// Largest request head (request line and headers) read, in bytes.
pub const HEAD_LIMIT: usize = 16 * 1024;

/// Most headers a request may have.
const MAX_HEADERS: usize = 64;

/// Time a client has to send its whole request.
pub const REQUEST_TIME: Duration = Duration::from_secs(10);

/// Time a client has to send its request's head (with the token), from the connection.
pub const HEAD_TIME: Duration = Duration::from_secs(1);

/// Threads reading request heads; as many connections may wait for one (a burst), more are
/// answered 503 at once.
pub const HEAD_READERS: usize = 64;

/// Requests with the token waiting for a worker, at most; more are answered 503 at once.
const QUEUED: usize = 16;

/// A bound listener.
#[derive(Debug)]
pub struct Listener {
    socket: TcpListener,
    addr: SocketAddr,
}

impl Listener {
    /// Listens on `host:port` (port 0: any free port).
    pub fn bind(host: &str, port: u16) -> Result<Self, ServeError> {
        let socket = TcpListener::bind((host, port)).map_err(|source| ServeError::System {
            what: format!(
                "listening on {host}:{port} (if another program has the port, pass --port 0 for any free one)"
            ),
            source,
        })?;
        let addr = socket
            .local_addr()
            .map_err(|source| ServeError::System { what: "the address listened on".into(), source })?;
        Ok(Self { socket, addr })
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

    /// Answers requests with `workers` threads (behind [`HEAD_READERS`] threads that read
    /// heads) until `stop` is set (checked every 50 ms).
    pub fn run(&self, app: &App<'_>, workers: usize, stop: &AtomicBool) -> Result<(), ServeError> {
        self.socket
            .set_nonblocking(true)
            .map_err(|source| ServeError::System { what: "a non-blocking listener".into(), source })?;
        // A connection and when it was accepted.
        type Accepted = (TcpStream, Instant);
        let (accepted, heads): (SyncSender<Accepted>, Receiver<Accepted>) = sync_channel(HEAD_READERS);
        let heads = Arc::new(Mutex::new(heads));
        let (authorised, requests): (SyncSender<Authorised>, Receiver<Authorised>) = sync_channel(QUEUED);
        let requests = Arc::new(Mutex::new(requests));
        std::thread::scope(|scope| {
            for _ in 0..workers.max(1) {
                let requests = Arc::clone(&requests);
                scope.spawn(move || {
                    loop {
                        let next = requests.lock().unwrap_or_else(PoisonError::into_inner).recv();
                        match next {
                            Ok(request) => answer(app, request),
                            Err(_) => break, // the head readers stopped
                        }
                    }
                });
            }
            for _ in 0..HEAD_READERS {
                let (heads, authorised) = (Arc::clone(&heads), authorised.clone());
                scope.spawn(move || {
                    loop {
                        let next = heads.lock().unwrap_or_else(PoisonError::into_inner).recv();
                        let Ok((stream, accepted_at)) = next else { break }; // the listener stopped
                        if let Some(request) = read_request_head(app, stream, accepted_at)
                            && let Err(TrySendError::Full(request)) = authorised.try_send(request)
                        {
                            let busy = ApiError::new(503, "the server is busy; try again in a moment");
                            refuse(request.stream, &Response::error(&busy));
                        }
                    }
                });
            }
            drop(authorised);
            while !stop.load(Ordering::Relaxed) {
                match self.socket.accept() {
                    Ok((stream, _)) => {
                        if let Err(TrySendError::Full((stream, _))) =
                            accepted.try_send((stream, Instant::now()))
                        {
                            let busy = ApiError::new(503, "the server is busy; try again in a moment");
                            refuse(stream, &Response::error(&busy));
                        }
                    }
                    Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                        std::thread::sleep(Duration::from_millis(50));
                    }
                    // A connection that failed before it was accepted; the next may not.
                    Err(_) => std::thread::sleep(Duration::from_millis(50)),
                }
            }
            drop(accepted);
        });
        Ok(())
    }
}

/// Answers a connection turned away, without reading from it.
fn refuse(mut stream: TcpStream, response: &Response) {
    let _ = stream.set_nonblocking(false);
    let _ = stream.set_write_timeout(Some(Duration::from_secs(1)));
    let _ = write_response(&mut stream, response, false);
    linger(stream);
}

/// The reason phrase of the statuses the server uses.
fn reason(status: u16) -> &'static str {
    match status {
        200 => "OK",
        201 => "Created",
        400 => "Bad Request",
        403 => "Forbidden",
        404 => "Not Found",
        405 => "Method Not Allowed",
        408 => "Request Timeout",
        409 => "Conflict",
        411 => "Length Required",
        413 => "Content Too Large",
        422 => "Unprocessable Content",
        429 => "Too Many Requests",
        431 => "Request Header Fields Too Large",
        503 => "Service Unavailable",
        _ => "Internal Server Error",
    }
}

/// Writes `response`, with the page's security headers; the body is left out for HEAD.
fn write_response(stream: &mut TcpStream, response: &Response, head_only: bool) -> std::io::Result<()> {
    let mut head = format!(
        "HTTP/1.1 {} {}\r\nContent-Type: {}\r\nContent-Length: {}\r\nConnection: close\r\n\
         Cache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\nReferrer-Policy: no-referrer\r\n\
         Content-Security-Policy: default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; \
         connect-src 'self'; img-src 'self' data: blob:; base-uri 'none'; form-action 'none'; frame-ancestors 'none'\r\n",
        response.status,
        reason(response.status),
        response.content_type,
        response.body.len()
    );
    if let Some(name) = &response.download {
        head.push_str(&format!("Content-Disposition: attachment; filename=\"{name}\"\r\n"));
    }
    head.push_str("\r\n");
    stream.write_all(head.as_bytes())?;
    if !head_only {
        stream.write_all(&response.body)?;
    }
    stream.flush()
}

/// Reads more of the request into `buf`, within the request's deadline; `Ok(0)` at the end.
fn read_some(stream: &mut TcpStream, buf: &mut [u8], deadline: Instant) -> std::io::Result<usize> {
    let left = deadline.saturating_duration_since(Instant::now());
    if left.is_zero() {
        return Err(std::io::ErrorKind::TimedOut.into());
    }
    stream.set_read_timeout(Some(left))?;
    stream.read(buf)
}

/// A request's head, parsed: its method, path, token and declared body, and whatever of the
/// body came with it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Head {
    /// The method.
    pub verb: Verb,
    /// HEAD (answered without a body).
    pub head_only: bool,
    /// The path and query, as sent.
    pub url: String,
    /// The `X-Evoi-Token` header.
    pub token: Option<String>,
    /// The `Content-Length` header.
    pub length: Option<usize>,
    /// Whether a `Transfer-Encoding` header came (refused: bodies need a length).
    pub chunked: bool,
    /// Bytes after the head (the start of the body).
    pub rest: Vec<u8>,
}

/// Parses the bytes of a request read so far: `Ok(None)` while the head is incomplete (and
/// under [`HEAD_LIMIT`]), the head once it is whole, or the error to answer (431 past the limit,
/// 400 for what is not HTTP or a `Content-Length` that is no length). Pure, so that it can be
/// fuzzed.
pub fn parse_head(bytes: &[u8]) -> Result<Option<Head>, ApiError> {
    let mut headers = [httparse::EMPTY_HEADER; MAX_HEADERS];
    let mut request = httparse::Request::new(&mut headers);
    let parsed = match request.parse(bytes) {
        Ok(httparse::Status::Partial) if bytes.len() >= HEAD_LIMIT => {
            return Err(ApiError::new(431, format!("the request head is over {HEAD_LIMIT} bytes")));
        }
        Ok(httparse::Status::Partial) => return Ok(None),
        Ok(httparse::Status::Complete(n)) => n,
        Err(e) => return Err(ApiError::new(400, format!("not an HTTP request: {e}"))),
    };
    let method = request.method.unwrap_or("");
    let header = |name: &str| {
        request
            .headers
            .iter()
            .find(|h| h.name.eq_ignore_ascii_case(name))
            .map(|h| String::from_utf8_lossy(h.value).trim().to_string())
    };
    let length = match header("Content-Length") {
        Some(v) => Some(
            v.parse::<usize>()
                .map_err(|_| ApiError::new(400, format!("Content-Length {v:?} is not a length")))?,
        ),
        None => None,
    };
    Ok(Some(Head {
        verb: match method {
            "GET" | "HEAD" => Verb::Get,
            "POST" => Verb::Post,
            "DELETE" => Verb::Delete,
            _ => Verb::Other,
        },
        head_only: method == "HEAD",
        url: request.path.unwrap_or("/").to_string(),
        token: header("X-Evoi-Token"),
        length,
        chunked: header("Transfer-Encoding").is_some(),
        rest: bytes[parsed..].to_vec(),
    }))
}

/// Reads and parses a request's head.
fn read_head(stream: &mut TcpStream, deadline: Instant) -> Result<Head, Option<ApiError>> {
    let mut buf = vec![0u8; HEAD_LIMIT];
    let mut filled = 0;
    loop {
        if filled == HEAD_LIMIT {
            return Err(Some(ApiError::new(431, format!("the request head is over {HEAD_LIMIT} bytes"))));
        }
        // A client that sends nothing more, or too slowly, is dropped without an answer.
        let n = read_some(stream, &mut buf[filled..], deadline).map_err(|_| None)?;
        if n == 0 {
            return Err(None);
        }
        filled += n;
        if let Some(head) = parse_head(&buf[..filled]).map_err(Some)? {
            return Ok(head);
        }
    }
}

/// A request whose head came in time with the token.
struct Authorised {
    stream: TcpStream,
    head: Head,
    /// The end of the time the client has for its whole request.
    deadline: Instant,
}

/// Reads a request's head within [`HEAD_TIME`] of `accepted_at` and checks its token: the
/// request, or `None` once it has been answered with an error (or dropped, when the client
/// sent nothing in time).
fn read_request_head(app: &App<'_>, mut stream: TcpStream, accepted_at: Instant) -> Option<Authorised> {
    let _ = stream.set_nonblocking(false);
    let _ = stream.set_write_timeout(Some(REQUEST_TIME));
    let head = match read_head(&mut stream, accepted_at + HEAD_TIME) {
        Ok(head) => head,
        Err(Some(e)) => {
            refuse(stream, &Response::error(&e));
            return None;
        }
        Err(None) => return None,
    };
    if let Err(e) = app.authorise(&head.url, head.token.as_deref()) {
        refuse(stream, &Response::error(&e));
        return None;
    }
    Some(Authorised { stream, head, deadline: accepted_at + REQUEST_TIME })
}

/// Reads an authorised request's body and answers it. A body is read only when its declared
/// length is within [`BODY_LIMIT`]. A fault of ours becomes a 500 JSON error, never a panic of
/// the worker.
fn answer(app: &App<'_>, request: Authorised) {
    let Authorised { mut stream, head, deadline } = request;
    let answer = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        if head.chunked {
            return Response::error(&ApiError::new(
                411,
                "send the body with a Content-Length, not in chunks",
            ));
        }
        let length = head.length.unwrap_or(0);
        if length > BODY_LIMIT {
            return Response::error(&ApiError::new(
                413,
                format!("the request body is over {BODY_LIMIT} bytes"),
            ));
        }
        let mut body = head.rest.clone();
        body.truncate(length);
        while body.len() < length {
            let mut chunk = [0u8; 1024];
            let want = (length - body.len()).min(chunk.len());
            match read_some(&mut stream, &mut chunk[..want], deadline) {
                Ok(0) | Err(_) => {
                    return Response::error(&ApiError::new(408, "the request body did not arrive in time"));
                }
                Ok(n) => body.extend_from_slice(&chunk[..n]),
            }
        }
        let request = Request { verb: head.verb, url: &head.url, token: head.token.as_deref(), body: &body };
        app.handle(&request)
    }))
    .unwrap_or_else(|_| Response::error(&ApiError::internal("the server failed on this request")));
    // A client that went away cannot be answered; nothing is lost.
    let _ = write_response(&mut stream, &answer, head.head_only);
    linger(stream);
}

/// Ends a connection: no more writing, then a short, bounded read of what the client still
/// sends (a body that was refused), so that closing does not reset the connection before the
/// client has read the answer.
fn linger(mut stream: TcpStream) {
    let _ = stream.shutdown(std::net::Shutdown::Write);
    let deadline = Instant::now() + Duration::from_millis(200);
    let mut sink = [0u8; 4096];
    for _ in 0..16 {
        match read_some(&mut stream, &mut sink, deadline) {
            Ok(n) if n > 0 => {}
            _ => break,
        }
    }
}
