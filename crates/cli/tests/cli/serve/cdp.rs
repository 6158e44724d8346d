//! A small client of the Chrome DevTools protocol: starts headless Chromium with a fresh
//! profile and no network of its own, attaches to one page over a WebSocket (tungstenite), and
//! navigates, evaluates script, clicks with the mouse and takes screenshots.

use std::io::{BufRead, BufReader};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::{Value, json};
use tungstenite::{Message, WebSocket};

/// Chromium's executable: `EVOI_CHROMIUM`, else `chromium`, `chromium-browser`, `google-chrome`
/// or `google-chrome-stable` on the PATH (`xtask/src/browser.rs` looks in the same places,
/// to install it when it is missing).
pub(crate) fn find_chromium() -> Option<PathBuf> {
    if let Some(path) = std::env::var_os("EVOI_CHROMIUM") {
        return Some(PathBuf::from(path));
    }
    let dirs = std::env::var_os("PATH")?;
    ["chromium", "chromium-browser", "google-chrome", "google-chrome-stable"]
        .iter()
        .find_map(|name| std::env::split_paths(&dirs).map(|d| d.join(name)).find(|p| p.is_file()))
}

/// A headless Chromium and the one page it is attached to; closed when dropped.
pub(crate) struct Browser {
    child: Child,
    socket: WebSocket<TcpStream>,
    session: String,
    next: u64,
    profile: PathBuf,
}

impl Browser {
    /// Starts `chromium` with a new profile directory `profile` and a `width` x `height` window.
    pub(crate) fn launch(chromium: &Path, profile: &Path, width: u32, height: u32) -> Result<Self, String> {
        std::fs::create_dir_all(profile).map_err(|e| format!("profile {}: {e}", profile.display()))?;
        let mut child = Command::new(chromium)
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--disable-dev-shm-usage",
                "--remote-debugging-port=0",
                &format!("--user-data-dir={}", profile.display()),
                &format!("--window-size={width},{height}"),
                "about:blank",
            ])
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| format!("starting {}: {e}", chromium.display()))?;
        // Chromium prints the browser's WebSocket address on standard error; the rest of its
        // output is drained so that it never blocks on a full pipe.
        let stderr = child.stderr.take().ok_or("no stderr")?;
        let (found, address) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let mut sent = false;
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                if !sent && let Some(at) = line.find("ws://") {
                    let _ = found.send(line[at..].trim().to_string());
                    sent = true;
                }
            }
        });
        let ws = match address.recv_timeout(Duration::from_secs(60)) {
            Ok(ws) => ws,
            Err(_) => {
                let _ = child.kill();
                return Err("Chromium did not print its DevTools address within 60 s".into());
            }
        };
        let host = ws.trim_start_matches("ws://").split('/').next().ok_or("a host")?.to_string();
        let stream = TcpStream::connect(&host).map_err(|e| format!("DevTools at {host}: {e}"))?;
        stream.set_read_timeout(Some(Duration::from_secs(120))).map_err(|e| e.to_string())?;
        let (socket, _) =
            tungstenite::client(ws.as_str(), stream).map_err(|e| format!("DevTools handshake: {e}"))?;
        let mut browser =
            Self { child, socket, session: String::new(), next: 0, profile: profile.to_path_buf() };
        let target = browser.send(None, "Target.createTarget", json!({ "url": "about:blank" }))?;
        let id = target["targetId"].as_str().ok_or("a target id")?.to_string();
        let attached =
            browser.send(None, "Target.attachToTarget", json!({ "targetId": id, "flatten": true }))?;
        browser.session = attached["sessionId"].as_str().ok_or("a session id")?.to_string();
        browser.call(
            "Emulation.setDeviceMetricsOverride",
            json!({ "width": width, "height": height, "deviceScaleFactor": 1, "mobile": false }),
        )?;
        Ok(browser)
    }

    fn send(&mut self, session: Option<&str>, method: &str, params: Value) -> Result<Value, String> {
        self.next += 1;
        let id = self.next;
        let mut message = json!({ "id": id, "method": method, "params": params });
        if let Some(s) = session {
            message["sessionId"] = json!(s);
        }
        self.socket.send(Message::text(message.to_string())).map_err(|e| format!("{method}: {e}"))?;
        loop {
            let reply = self.socket.read().map_err(|e| format!("{method}: {e}"))?;
            let Message::Text(text) = reply else { continue };
            let value: Value = serde_json::from_str(text.as_str()).map_err(|e| format!("{method}: {e}"))?;
            if value["id"] != json!(id) {
                continue; // an event
            }
            if let Some(error) = value.get("error") {
                return Err(format!("{method}: {error}"));
            }
            return Ok(value["result"].clone());
        }
    }

    /// A command to the page.
    pub(crate) fn call(&mut self, method: &str, params: Value) -> Result<Value, String> {
        let session = self.session.clone();
        self.send(Some(&session), method, params)
    }

    /// Opens `url`.
    pub(crate) fn navigate(&mut self, url: &str) -> Result<(), String> {
        self.call("Page.navigate", json!({ "url": url })).map(drop)
    }

    /// The value of a JavaScript expression (promises awaited); a thrown exception is an error.
    pub(crate) fn eval(&mut self, expression: &str) -> Result<Value, String> {
        let out = self.call(
            "Runtime.evaluate",
            json!({ "expression": expression, "returnByValue": true, "awaitPromise": true }),
        )?;
        if let Some(e) = out.get("exceptionDetails") {
            return Err(format!("{expression}: {e}"));
        }
        Ok(out["result"]["value"].clone())
    }

    /// Waits until `expression` is true, for at most `limit` (an exception, as while the page
    /// loads, counts as not yet).
    pub(crate) fn wait_for(&mut self, expression: &str, limit: Duration) -> Result<(), String> {
        let start = Instant::now();
        loop {
            let last = match self.eval(expression) {
                Ok(Value::Bool(true)) => return Ok(()),
                Ok(v) => v.to_string(),
                Err(e) => e,
            };
            if start.elapsed() > limit {
                return Err(format!("waited {} s for {expression}; last: {last}", limit.as_secs()));
            }
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// Clicks the middle of the element `selector` with the mouse, as a person would.
    pub(crate) fn click(&mut self, selector: &str) -> Result<(), String> {
        let found = self.eval(&format!(
            "(() => {{ const e = document.querySelector({selector:?}); if (!e) return null; \
             e.scrollIntoView({{ block: 'center' }}); const r = e.getBoundingClientRect(); \
             return [r.left + r.width / 2, r.top + r.height / 2]; }})()"
        ))?;
        let (x, y) = match (found[0].as_f64(), found[1].as_f64()) {
            (Some(x), Some(y)) => (x, y),
            _ => return Err(format!("no element {selector}")),
        };
        for kind in ["mouseMoved", "mousePressed", "mouseReleased"] {
            self.call(
                "Input.dispatchMouseEvent",
                json!({ "type": kind, "x": x, "y": y, "button": "left", "clickCount": 1 }),
            )?;
        }
        Ok(())
    }

    /// A PNG of the whole page, saved at `path`.
    pub(crate) fn screenshot(&mut self, path: &Path) -> Result<Vec<u8>, String> {
        let shot =
            self.call("Page.captureScreenshot", json!({ "format": "png", "captureBeyondViewport": true }))?;
        let data = shot["data"].as_str().ok_or("no screenshot data")?;
        let png = data_encoding::BASE64.decode(data.as_bytes()).map_err(|e| format!("screenshot: {e}"))?;
        std::fs::write(path, &png).map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(png)
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = self.send(None, "Browser.close", json!({}));
        let deadline = Instant::now() + Duration::from_secs(5);
        while Instant::now() < deadline && matches!(self.child.try_wait(), Ok(None)) {
            std::thread::sleep(Duration::from_millis(50));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
        let _ = std::fs::remove_dir_all(&self.profile);
    }
}
