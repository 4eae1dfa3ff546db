//! A headless Chromium for one test and the little of the Chrome DevTools Protocol the test
//! speaks over its WebSocket: attach to the page, navigate, evaluate, take a screenshot.
//!
//! The browser runs in a process group of its own (with `PR_SET_PDEATHSIG`, so it dies with
//! the test even when the test is killed); the guard SIGKILLs that group by the browser's
//! pid, reaps it and removes its profile directory on drop, so it never outlives the test.

use std::net::TcpStream;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::{json, Value};
use tungstenite::{Message, WebSocket};

/// The browser to use: `$SWARM_BROWSER`, or the first of the usual names on `PATH`.
pub fn find_browser() -> Option<PathBuf> {
    if let Some(b) = std::env::var_os("SWARM_BROWSER") {
        return Some(PathBuf::from(b));
    }
    let path = std::env::var_os("PATH")?;
    for name in [
        "chromium",
        "chromium-browser",
        "google-chrome",
        "google-chrome-stable",
    ] {
        for dir in std::env::split_paths(&path) {
            let candidate = dir.join(name);
            if candidate.is_file() {
                return Some(candidate);
            }
        }
    }
    None
}

/// A running headless browser; killed with its whole process group on drop.
pub struct Browser {
    child: Child,
    profile: PathBuf,
}

impl Browser {
    /// Starts `binary` headless with a fresh profile and a DevTools port of its choosing.
    pub fn start(binary: &Path) -> Self {
        let profile = std::env::temp_dir().join(format!(
            "swarm-chromium-{}-{:?}",
            std::process::id(),
            std::thread::current().id()
        ));
        let _ = std::fs::remove_dir_all(&profile);
        std::fs::create_dir_all(&profile).unwrap();
        let log = std::fs::File::create(profile.join("browser.log")).unwrap();
        let mut cmd = Command::new(binary);
        cmd.args([
            "--headless=new",
            "--remote-debugging-port=0",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--no-first-run",
            "--window-size=1200,1400",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg("about:blank")
        .stdin(Stdio::null())
        .stdout(log.try_clone().unwrap())
        .stderr(log)
        .process_group(0);
        // SAFETY: prctl is async-signal-safe; nothing else runs between fork and exec.
        unsafe {
            cmd.pre_exec(|| {
                libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL);
                Ok(())
            });
        }
        let child = cmd
            .spawn()
            .unwrap_or_else(|e| panic!("start {}: {e}", binary.display()));
        Self { child, profile }
    }

    /// What the browser printed so far.
    pub fn log(&self) -> String {
        std::fs::read_to_string(self.profile.join("browser.log")).unwrap_or_default()
    }

    /// The browser's DevTools WebSocket address, from its stderr line
    /// `DevTools listening on ws://…` (waiting up to 60 s).
    fn devtools_url(&mut self) -> String {
        let start = Instant::now();
        loop {
            let log = self.log();
            if let Some(line) = log.lines().find(|l| l.contains("DevTools listening on ")) {
                let at = line.find("ws://").expect("a ws:// address");
                return line[at..].trim().to_string();
            }
            if let Ok(Some(status)) = self.child.try_wait() {
                panic!("the browser exited ({status}) before listening:\n{log}");
            }
            assert!(
                start.elapsed() < Duration::from_secs(60),
                "the browser did not listen within 60 s:\n{log}"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// Connects to the browser and attaches to its page.
    pub fn page(&mut self) -> Page {
        let url = self.devtools_url();
        let host = url["ws://".len()..].split('/').next().unwrap().to_string();
        let stream = TcpStream::connect(&host).expect("connect to DevTools");
        stream
            .set_read_timeout(Some(Duration::from_secs(60)))
            .unwrap();
        let (socket, _) = tungstenite::client(url.as_str(), stream).expect("WebSocket handshake");
        let mut page = Page {
            socket,
            next_id: 0,
            session: None,
            events: Vec::new(),
        };
        let targets = page.call("Target.getTargets", json!({}));
        let target = targets["targetInfos"]
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["type"] == "page")
            .expect("a page target")["targetId"]
            .clone();
        let attached = page.call(
            "Target.attachToTarget",
            json!({"targetId": target, "flatten": true}),
        );
        page.session = Some(attached["sessionId"].as_str().unwrap().to_string());
        page.call("Page.enable", json!({}));
        page
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        // SAFETY: kill(2) on the process group this guard's child leads.
        unsafe {
            libc::kill(-(self.child.id() as i32), libc::SIGKILL);
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
        if std::thread::panicking() {
            eprintln!("----- browser log -----\n{}", self.log());
        }
        let _ = std::fs::remove_dir_all(&self.profile);
    }
}

/// One page of the browser, driven over the DevTools Protocol.
pub struct Page {
    socket: WebSocket<TcpStream>,
    next_id: u64,
    session: Option<String>,
    /// Events received while waiting for answers.
    events: Vec<Value>,
}

impl Page {
    /// Sends `method` and returns its result, failing the test on a protocol error.
    pub fn call(&mut self, method: &str, params: Value) -> Value {
        self.next_id += 1;
        let id = self.next_id;
        let mut msg = json!({"id": id, "method": method, "params": params});
        if let Some(s) = &self.session {
            msg["sessionId"] = json!(s);
        }
        self.socket
            .send(Message::text(msg.to_string()))
            .expect("send to DevTools");
        loop {
            let v = self.receive();
            if v["id"] == id {
                assert!(v.get("error").is_none(), "{method}: {}", v["error"]);
                return v["result"].clone();
            }
            self.events.push(v);
        }
    }

    fn receive(&mut self) -> Value {
        loop {
            match self.socket.read().expect("read from DevTools") {
                Message::Text(t) => return serde_json::from_str(t.as_str()).unwrap(),
                Message::Close(_) => panic!("DevTools closed the connection"),
                _ => continue,
            }
        }
    }

    /// Loads `file` and waits for its load event.
    pub fn open(&mut self, file: &Path) {
        let url = format!("file://{}", file.display());
        let nav = self.call("Page.navigate", json!({"url": url}));
        assert!(nav.get("errorText").is_none(), "navigate: {nav}");
        let loaded = |v: &Value| v["method"] == "Page.loadEventFired";
        if self.events.iter().any(loaded) {
            self.events.clear();
            return;
        }
        while !loaded(&self.receive()) {}
        self.events.clear();
    }

    /// Evaluates `expression` in the page and returns its value (JSON-serializable).
    pub fn eval(&mut self, expression: &str) -> Value {
        let r = self.call(
            "Runtime.evaluate",
            json!({"expression": expression, "returnByValue": true}),
        );
        assert!(
            r.get("exceptionDetails").is_none(),
            "{expression}: {}",
            r["exceptionDetails"]
        );
        r["result"]["value"].clone()
    }

    /// A PNG of the whole page.
    pub fn screenshot(&mut self) -> Vec<u8> {
        let r = self.call(
            "Page.captureScreenshot",
            json!({"format": "png", "captureBeyondViewport": true}),
        );
        decode_base64(r["data"].as_str().expect("screenshot data"))
    }
}

/// Standard base64 (what DevTools sends binary data as).
fn decode_base64(text: &str) -> Vec<u8> {
    let value = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("not base64: {c}"),
    };
    let digits: Vec<u8> = text.bytes().filter(|&c| c != b'=').map(value).collect();
    let mut out = Vec::with_capacity(digits.len() * 3 / 4);
    for chunk in digits.chunks(4) {
        let v = chunk
            .iter()
            .enumerate()
            .fold(0u32, |v, (k, &d)| v | u32::from(d) << (18 - 6 * k));
        out.extend_from_slice(&v.to_be_bytes()[1..chunk.len()]);
    }
    out
}
