//! A small Chrome DevTools Protocol client for the browser tests: launches headless Chromium
//! with a fresh profile, attaches to one page and sends it commands over the browser's
//! WebSocket. Events are kept, so a test can ask for console errors and exceptions.

use futures_util::{SinkExt, StreamExt};
use serde_json::{json, Value};
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use tokio_tungstenite::tungstenite::Message;

type Socket = tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

/// The environment variable that skips the browser tests when Chromium is missing.
pub const SKIP_VAR: &str = "RCF_SKIP_BROWSER_TESTS";

/// The Chromium binary: `$RCF_CHROMIUM`, else the first of `chromium`, `chromium-browser`,
/// `google-chrome` on the PATH.
pub fn find_chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("RCF_CHROMIUM").filter(|p| !p.is_empty()) {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    for dir in std::env::split_paths(&path) {
        for name in ["chromium", "chromium-browser", "google-chrome"] {
            let p = dir.join(name);
            if p.is_file() {
                return Some(p);
            }
        }
    }
    None
}

/// Chromium, or `None` when it is missing and the tests are skipped on purpose
/// (`RCF_SKIP_BROWSER_TESTS=1`). Panics with the fix when it is missing otherwise: a browser test
/// that cannot run must not pass.
pub fn chromium_or_skip(test: &str) -> Option<PathBuf> {
    match find_chromium() {
        Some(p) => Some(p),
        None if std::env::var(SKIP_VAR).is_ok_and(|v| v == "1") => {
            // Straight to stderr, past the test harness's capture, so that the skip shows.
            let line = format!("SKIPPED {test}: Chromium not found and {SKIP_VAR}=1\n");
            if std::io::Write::write_all(&mut std::io::stderr(), line.as_bytes()).is_err() {
                panic!("{line}(and stderr is closed)");
            }
            None
        }
        None => panic!(
            "{test}: Chromium not found (looked for $RCF_CHROMIUM, then chromium, chromium-browser, google-chrome \
             on the PATH). Install it with `.ci/install-browser` (Debian: apt-get install chromium), or set \
             {SKIP_VAR}=1 to skip the browser tests."
        ),
    }
}

/// A headless Chromium with one page attached.
pub struct Browser {
    child: Child,
    profile: PathBuf,
    socket: Socket,
    session: String,
    next_id: u64,
    /// Events received so far (method and params).
    pub events: Vec<Value>,
}

impl Drop for Browser {
    fn drop(&mut self) {
        if let Err(e) = self.child.kill() {
            eprintln!("stopping chromium: {e}");
        }
        if self.child.wait().is_err() {
            eprintln!("chromium did not exit");
        }
        if std::fs::remove_dir_all(&self.profile).is_err() {
            eprintln!("could not remove {}", self.profile.display());
        }
    }
}

impl Browser {
    /// Launches `chromium` headless (window 1280×800) with a fresh profile under `scratch`, and
    /// attaches to a blank page.
    pub async fn launch(chromium: &Path, scratch: &Path) -> Browser {
        let profile = scratch.join(format!("chromium-profile-{}-{}", std::process::id(), unique()));
        std::fs::create_dir_all(&profile).expect("creating the Chromium profile directory");
        let mut child = Command::new(chromium)
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--enable-unsafe-swiftshader",
                "--window-size=1280,800",
                "--remote-debugging-port=0",
            ])
            .arg(format!("--user-data-dir={}", profile.display()))
            .arg("about:blank")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap_or_else(|e| panic!("starting {}: {e}", chromium.display()));
        let url = devtools_url(&mut child);
        let (socket, _) = tokio_tungstenite::connect_async(url.as_str()).await.expect("connecting to DevTools");
        let mut b = Browser { child, profile, socket, session: String::new(), next_id: 0, events: Vec::new() };
        let target = b.browser_call("Target.createTarget", json!({ "url": "about:blank" })).await;
        let target_id = target["targetId"].as_str().expect("a target id").to_string();
        let attached = b.browser_call("Target.attachToTarget", json!({ "targetId": target_id, "flatten": true })).await;
        b.session = attached["sessionId"].as_str().expect("a session id").to_string();
        for m in ["Runtime.enable", "Page.enable", "Log.enable"] {
            b.call(m, json!({})).await;
        }
        b
    }

    async fn send(&mut self, msg: Value) -> Value {
        self.next_id += 1;
        let id = self.next_id;
        let mut msg = msg;
        msg["id"] = json!(id);
        self.socket.send(Message::Text(msg.to_string())).await.expect("sending to DevTools");
        let deadline = Instant::now() + Duration::from_secs(60);
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let next = tokio::time::timeout(left, self.socket.next()).await;
            let text = match next {
                Ok(Some(Ok(Message::Text(t)))) => t,
                Ok(Some(Ok(_))) => continue,
                other => panic!("DevTools connection: no answer to {msg} ({other:?})"),
            };
            let v: Value = serde_json::from_str(&text).expect("DevTools sends JSON");
            if v["id"] == json!(id) {
                if let Some(e) = v.get("error") {
                    panic!("DevTools refused {msg}: {e}");
                }
                return v["result"].clone();
            }
            if v.get("method").is_some() {
                self.events.push(v);
            }
        }
    }

    async fn browser_call(&mut self, method: &str, params: Value) -> Value {
        self.send(json!({ "method": method, "params": params })).await
    }

    /// A command to the page.
    pub async fn call(&mut self, method: &str, params: Value) -> Value {
        let session = self.session.clone();
        self.send(json!({ "method": method, "params": params, "sessionId": session })).await
    }

    /// Opens `url` in the page.
    pub async fn navigate(&mut self, url: &str) {
        self.call("Page.navigate", json!({ "url": url })).await;
    }

    /// The value of the JavaScript expression `expr` (promises awaited).
    pub async fn eval(&mut self, expr: &str) -> Value {
        let r = self
            .call("Runtime.evaluate", json!({ "expression": expr, "returnByValue": true, "awaitPromise": true }))
            .await;
        if let Some(e) = r.get("exceptionDetails") {
            panic!("evaluating `{expr}` threw: {e}");
        }
        r["result"]["value"].clone()
    }

    /// Waits until `expr` is true (polling every 100 ms), at most `seconds`.
    pub async fn wait_for(&mut self, expr: &str, seconds: f64) {
        let deadline = Instant::now() + Duration::from_secs_f64(seconds);
        loop {
            let v = self
                .call("Runtime.evaluate", json!({ "expression": format!("!!({expr})"), "returnByValue": true }))
                .await;
            if v["result"]["value"] == json!(true) {
                return;
            }
            assert!(Instant::now() < deadline, "waited {seconds} s for `{expr}`; errors: {:?}", self.errors());
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
    }

    /// A key press (down and up) as the keyboard would send it.
    pub async fn press(&mut self, key: &str, code: &str) {
        let text = if key.chars().count() == 1 { key } else { "" };
        for kind in ["keyDown", "keyUp"] {
            self.call("Input.dispatchKeyEvent", json!({ "type": kind, "key": key, "code": code, "text": text })).await;
        }
    }

    /// A left click at the centre of the element with id `id`.
    pub async fn click(&mut self, id: &str) {
        let r = self
            .eval(&format!(
                "(() => {{ const r = document.getElementById('{id}').getBoundingClientRect(); \
                 return [r.x + r.width / 2, r.y + r.height / 2]; }})()"
            ))
            .await;
        let (x, y) = (r[0].as_f64().expect("x"), r[1].as_f64().expect("y"));
        for kind in ["mousePressed", "mouseReleased"] {
            self.call(
                "Input.dispatchMouseEvent",
                json!({ "type": kind, "x": x, "y": y, "button": "left", "clickCount": 1 }),
            )
            .await;
        }
    }

    /// A PNG screenshot of the page, written to `path`.
    pub async fn screenshot(&mut self, path: &Path) -> usize {
        use base64::Engine as _;
        let r = self.call("Page.captureScreenshot", json!({ "format": "png" })).await;
        let png = base64::engine::general_purpose::STANDARD
            .decode(r["data"].as_str().expect("screenshot data"))
            .expect("screenshot base64");
        std::fs::write(path, &png).unwrap_or_else(|e| panic!("writing {}: {e}", path.display()));
        png.len()
    }

    /// The console errors, exceptions and error log entries seen so far.
    pub fn errors(&self) -> Vec<String> {
        self.events
            .iter()
            .filter_map(|e| match e["method"].as_str()? {
                "Runtime.exceptionThrown" => Some(format!("exception: {}", e["params"]["exceptionDetails"])),
                "Runtime.consoleAPICalled" if e["params"]["type"] == "error" => {
                    Some(format!("console.error: {}", e["params"]["args"]))
                }
                "Log.entryAdded" if e["params"]["entry"]["level"] == "error" => {
                    Some(format!("log: {}", e["params"]["entry"]["text"]))
                }
                _ => None,
            })
            .collect()
    }
}

/// A number distinct for each call in this process.
fn unique() -> u64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    static N: AtomicU64 = AtomicU64::new(0);
    N.fetch_add(1, Ordering::Relaxed)
}

/// Reads Chromium's stderr until it prints its DevTools address (at most 30 s); the rest of
/// stderr is drained on a thread.
fn devtools_url(child: &mut Child) -> String {
    let stderr = child.stderr.take().expect("piped stderr");
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let mut sent = false;
        for line in BufReader::new(stderr).lines() {
            let Ok(line) = line else { break };
            if !sent {
                if let Some(i) = line.find("ws://") {
                    sent = tx.send(line[i..].trim().to_string()).is_ok();
                }
            }
        }
    });
    rx.recv_timeout(Duration::from_secs(30)).expect("Chromium printed no DevTools address within 30 s")
}
