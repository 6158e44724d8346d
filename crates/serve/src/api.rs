//! The server's requests and answers, apart from HTTP itself: the token check, the routes, and
//! errors as JSON with a 4xx status (5xx only for a fault of ours).

use serde::Deserialize;

use crate::sessions::{Entry, Sessions};
use crate::view::DomainView;
use crate::{ServeError, ServeOptions};
use evoi_domain::Domain;
use evoi_session::AnswerRecord;

/// An error answered to a request.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ApiError {
    /// The HTTP status.
    pub status: u16,
    /// What went wrong, for a person.
    pub message: String,
    /// The session's state, for an answer to a question no longer open: the question that is.
    pub state: Option<serde_json::Value>,
}

impl ApiError {
    pub(crate) fn new(status: u16, message: impl Into<String>) -> Self {
        Self { status, message: message.into(), state: None }
    }

    /// The error with the session's state (sent as `"state"`).
    pub(crate) fn with_state(mut self, state: &impl serde::Serialize) -> Self {
        self.state = serde_json::to_value(state).ok();
        self
    }

    pub(crate) fn internal(message: impl Into<String>) -> Self {
        Self::new(500, message)
    }
}

/// A request's method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verb {
    /// GET (and HEAD).
    Get,
    /// POST.
    Post,
    /// DELETE.
    Delete,
    /// Anything else.
    Other,
}

/// A request, read.
#[derive(Debug, Clone)]
pub struct Request<'r> {
    /// Its method.
    pub verb: Verb,
    /// Its path and query, as sent.
    pub url: &'r str,
    /// Its `X-Evoi-Token` header.
    pub token: Option<&'r str>,
    /// Its body (at most [`super::BODY_LIMIT`] bytes: the HTTP layer refuses longer ones).
    pub body: &'r [u8],
}

/// An answer to a request.
#[derive(Debug, Clone)]
pub struct Response {
    /// The HTTP status.
    pub status: u16,
    /// Its content type.
    pub content_type: &'static str,
    /// Its body.
    pub body: Vec<u8>,
    /// For a download, the file name it is saved under.
    pub download: Option<String>,
}

impl Response {
    fn json(status: u16, value: &impl serde::Serialize) -> Self {
        match serde_json::to_vec(value) {
            Ok(body) => Self { status, content_type: "application/json", body, download: None },
            Err(e) => Self::error(&ApiError::internal(e.to_string())),
        }
    }

    /// An error as `{"error": message, "status": status}`.
    pub fn error(e: &ApiError) -> Self {
        let mut body = serde_json::json!({ "error": e.message, "status": e.status });
        if let Some(state) = &e.state {
            body["state"] = state.clone();
        }
        Self {
            status: e.status,
            content_type: "application/json",
            body: body.to_string().into_bytes(),
            download: None,
        }
    }
}

/// The server's state: the domain, the settings, the token and the sessions.
pub struct App<'a> {
    domain: &'a Domain,
    options: ServeOptions,
    token: String,
    page: String,
    domain_view: Vec<u8>,
    sessions: Sessions<'a>,
}

impl std::fmt::Debug for App<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("App")
            .field("options", &self.options)
            .field("sessions", &self.sessions)
            .finish_non_exhaustive()
    }
}

/// The body of an answer: `{"answer": 2, "round": 3}` (an option, 1-based, to the question of
/// round 3), `{"answer": "=", "round": 3}` or a ranking, `{"answer": [2, 3, 1], "round": 3}`. The round makes an answer sent to a question
/// that has since been answered (from another tab) a 409, never an answer to the next one.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct AnswerBody {
    answer: AnswerRecord,
    round: usize,
}

/// Whether two strings are equal, in time independent of where they differ.
fn same(a: &str, b: &str) -> bool {
    a.len() == b.len() && a.bytes().zip(b.bytes()).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

impl<'a> App<'a> {
    /// The server of `domain` with these settings; requests must carry `token`.
    pub fn new(domain: &'a Domain, options: ServeOptions, token: String) -> Result<Self, ServeError> {
        if options.max_sessions == 0 {
            return Err(ServeError::NoSessions);
        }
        if options.idle.is_zero() {
            return Err(ServeError::NoIdleTime);
        }
        // The settings are checked as a session checks them, before any request.
        evoi_session::Session::new(domain, options.settings.clone(), domain.model().prior().clone())?;
        if let Some(t) = &options.resume {
            evoi_session::Session::resume(domain, t)?;
        }
        let s = &options.settings;
        let view = DomainView::new(domain, s.method.name(), s.k, s.rounds);
        // The view is strings, numbers and lists: it always serialises.
        let domain_view = serde_json::to_vec(&view).unwrap_or_default();
        let page = crate::page::html();
        let sessions = Sessions::new(options.max_sessions, options.idle);
        Ok(Self { domain, options, token, page, domain_view, sessions })
    }

    /// What it serves, in a line: the domain, its candidates and the questions.
    pub fn describe(&self) -> String {
        let name = self.domain.name().map_or_else(String::new, |n| format!("{n:?}, "));
        let s = &self.options.settings;
        format!(
            "{name}{} candidate rewards, {} questions of up to {} options",
            self.domain.model().num_candidates(),
            s.method,
            s.k
        )
    }

    /// The token requests must carry.
    pub fn token(&self) -> &str {
        &self.token
    }

    /// Answers a request.
    pub fn handle(&self, request: &Request<'_>) -> Response {
        match self.route(request) {
            Ok(response) => response,
            Err(e) => Response::error(&e),
        }
    }

    /// Whether a request to `url` with this `X-Evoi-Token` header carries the token (in the
    /// header, or as the query parameter `token`).
    pub fn authorise(&self, url: &str, header: Option<&str>) -> Result<(), ApiError> {
        let query = url.split_once('?').map_or("", |(_, q)| q);
        let given = header.or_else(|| query.split('&').find_map(|kv| kv.strip_prefix("token=")));
        if given.is_some_and(|t| same(t, &self.token)) {
            Ok(())
        } else {
            Err(ApiError::new(
                403,
                "missing or wrong token: open the address that `evoi serve` printed, token included",
            ))
        }
    }

    fn route(&self, request: &Request<'_>) -> Result<Response, ApiError> {
        self.authorise(request.url, request.token)?;
        let path = request.url.split_once('?').map_or(request.url, |(p, _)| p);
        let body = request.body;
        let parts: Vec<&str> = path.trim_matches('/').split('/').collect();
        let verb = request.verb;
        match (verb, parts.as_slice()) {
            (Verb::Get, [""] | ["index.html"]) => Ok(Response {
                status: 200,
                content_type: "text/html; charset=utf-8",
                body: self.page.as_bytes().to_vec(),
                download: None,
            }),
            (Verb::Get, ["api", "domain"]) => Ok(Response {
                status: 200,
                content_type: "application/json",
                body: self.domain_view.clone(),
                download: None,
            }),
            (Verb::Post, ["api", "sessions"]) => {
                let (_, view) = self.sessions.open(|| Entry::new(self.domain, &self.options))?;
                Ok(Response::json(201, &view))
            }
            (Verb::Get, ["api", "sessions", id]) => {
                let view = self.sessions.with(id, |e| e.view(id, None))?;
                Ok(Response::json(200, &view))
            }
            (Verb::Post, ["api", "sessions", id, "answer"]) => {
                // serde would read a struct from an array too ([1, 1] as answer 1, round 1).
                if !body.trim_ascii_start().starts_with(b"{") {
                    return Err(ApiError::new(400, "expected a JSON object, {\"answer\": N, \"round\": R}"));
                }
                let parsed: AnswerBody = serde_json::from_slice(body).map_err(|e| {
                    ApiError::new(
                        400,
                        format!(
                            "expected {{\"answer\": N, \"round\": R}}, {{\"answer\": \"=\", \"round\": R}} or a ranking, {{\"answer\": [N, ...], \"round\": R}}: {e}"
                        ),
                    )
                })?;
                let numbered_from_1 = || ApiError::new(422, "answer 0: options are numbered from 1");
                let view = self.sessions.with(id, |e| {
                    e.check_round(parsed.round).map_err(|stale| match e.view(id, None) {
                        Ok(now) => stale.with_state(&now),
                        Err(_) => stale,
                    })?;
                    // A ranking is checked by the question, as at the terminal and in Python.
                    let reply = match &parsed.answer {
                        AnswerRecord::Ranking(numbers) => {
                            let order: Option<Vec<usize>> =
                                numbers.iter().map(|&j| j.checked_sub(1)).collect();
                            let order = order.ok_or_else(|| {
                                ApiError::new(422, format!("answer {numbers:?}: options are numbered from 1"))
                            })?;
                            e.ranking_reply(&order)?
                        }
                        other => other.reply().ok_or_else(numbered_from_1)?,
                    };
                    let notice = e.answer(reply)?;
                    e.view(id, notice)
                })?;
                Ok(Response::json(200, &view))
            }
            (Verb::Post, ["api", "sessions", id, "undo"]) => {
                let view = self.sessions.with(id, |e| {
                    let notice = e.undo()?;
                    e.view(id, notice)
                })?;
                Ok(Response::json(200, &view))
            }
            (Verb::Post, ["api", "sessions", id, "finish"]) => {
                let view = self.sessions.with(id, |e| {
                    e.finish();
                    e.view(id, None)
                })?;
                Ok(Response::json(200, &view))
            }
            (Verb::Get, ["api", "sessions", id, "transcript"]) => {
                let transcript = self.sessions.with(id, |e| Ok(e.transcript()))?;
                let body =
                    serde_json::to_vec_pretty(&transcript).map_err(|e| ApiError::internal(e.to_string()))?;
                Ok(Response {
                    status: 200,
                    content_type: "application/json",
                    body,
                    download: Some(format!("evoi-transcript-{id}.json")),
                })
            }
            (Verb::Delete, ["api", "sessions", id]) => {
                self.sessions.close(id)?;
                Ok(Response::json(200, &serde_json::json!({ "closed": id })))
            }
            (
                _,
                ["" | "index.html"]
                | ["api", "domain" | "sessions"]
                | ["api", "sessions", _]
                | ["api", "sessions", _, "answer" | "undo" | "finish" | "transcript"],
            ) => Err(ApiError::new(405, format!("{path} does not take this method"))),
            _ => Err(ApiError::new(404, format!("no such page or API route: {path}"))),
        }
    }
}
