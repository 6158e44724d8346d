//! A minimal HTTP/1.1 client over a TCP stream, enough to test the server: one request per
//! connection, the whole answer read.

use std::io::{Read, Write};
use std::net::TcpStream;

/// An answer: its status, headers, body, and the body as text and as JSON (`null` if not).
#[derive(Debug)]
pub(crate) struct Reply {
    pub(crate) status: u16,
    pub(crate) headers: String,
    pub(crate) body: Vec<u8>,
    pub(crate) text: String,
    pub(crate) json: serde_json::Value,
}

/// Sends `head` (a request line and headers, as given) and `body`, and reads the answer.
pub(crate) fn send(base: &str, head: &str, body: &[u8]) -> Reply {
    let addr = base.trim_start_matches("http://");
    let mut stream = TcpStream::connect(addr).expect("the server accepts");
    stream.set_read_timeout(Some(std::time::Duration::from_secs(120))).expect("a timeout");
    stream.write_all(head.as_bytes()).expect("the request is sent");
    // The server may answer (413) and close before reading all of a long body.
    let _ = stream.write_all(body);
    let mut raw = Vec::new();
    let _ = stream.read_to_end(&mut raw);
    let split = raw.windows(4).position(|w| w == b"\r\n\r\n").expect("an HTTP answer");
    let headers = String::from_utf8_lossy(&raw[..split]).into_owned();
    let body = raw[split + 4..].to_vec();
    let status = headers.split(' ').nth(1).and_then(|s| s.parse().ok()).expect("a status line");
    let text = String::from_utf8_lossy(&body).into_owned();
    let json = serde_json::from_slice(&body).unwrap_or(serde_json::Value::Null);
    Reply { status, headers, body, text, json }
}

/// `method path` with these headers and body.
pub(crate) fn request(base: &str, method: &str, path: &str, headers: &[(&str, &str)], body: &[u8]) -> Reply {
    let mut head = format!(
        "{method} {path} HTTP/1.1\r\nHost: {}\r\nConnection: close\r\n",
        base.trim_start_matches("http://")
    );
    for (k, v) in headers {
        head.push_str(&format!("{k}: {v}\r\n"));
    }
    head.push_str(&format!("Content-Length: {}\r\n\r\n", body.len()));
    send(base, &head, body)
}

/// A POST whose body is sent in chunks, with no length given up front.
pub(crate) fn request_chunked(base: &str, path: &str, token: &str, body: &[u8]) -> Reply {
    let head = format!(
        "POST {path} HTTP/1.1\r\nHost: {}\r\nConnection: close\r\nX-Evoi-Token: {token}\r\nTransfer-Encoding: chunked\r\n\r\n",
        base.trim_start_matches("http://")
    );
    let mut chunks = Vec::new();
    for piece in body.chunks(1000) {
        chunks.extend_from_slice(format!("{:x}\r\n", piece.len()).as_bytes());
        chunks.extend_from_slice(piece);
        chunks.extend_from_slice(b"\r\n");
    }
    chunks.extend_from_slice(b"0\r\n\r\n");
    send(base, &head, &chunks)
}
