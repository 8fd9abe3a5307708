//! A minimal Chrome DevTools Protocol client: Debian's `chromium`, headless,
//! spoken to over `--remote-debugging-pipe` (JSON messages ended by NUL on
//! file descriptors 3 and 4), so no websocket and no crate beyond libc.
//! A page is opened in its own target with the network emulated offline;
//! console errors, exceptions, log errors and every request are recorded.

use std::fs::File;
use std::io::{BufRead, BufReader, Write};
use std::os::fd::{FromRawFd, RawFd};
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::{Value, json};

/// The browser on PATH, when there is one.
pub fn chromium() -> Option<std::path::PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join("chromium"))
        .find(|p| p.is_file())
}

/// `Some(browser)`, or `None` after saying why the test is skipped; with
/// `ARMCHECK_BROWSER=1` (set by `.ci/run`) a missing browser fails.
pub fn browser_or_skip(test: &str) -> Option<Browser> {
    match chromium() {
        Some(path) => Some(Browser::launch(&path)),
        None if std::env::var("ARMCHECK_BROWSER").is_ok_and(|v| v == "1") => {
            panic!("ARMCHECK_BROWSER=1 but no chromium on PATH (apt-get install chromium)")
        }
        None => {
            eprintln!(
                "{test}: skipped: no chromium on PATH (apt-get install chromium; CI sets ARMCHECK_BROWSER=1)"
            );
            None
        }
    }
}

/// A running headless chromium.
pub struct Browser {
    child: Child,
    to: File,
    from: BufReader<File>,
    next: u64,
    /// Events received and not yet read.
    events: Vec<Value>,
    _profile: tempfile::TempDir,
}

/// A pipe's two ends, both close-on-exec, above the descriptors the child will use.
fn pipe() -> (RawFd, RawFd) {
    let mut fds = [0; 2];
    // SAFETY: `fds` has room for the two descriptors pipe2 writes.
    assert_eq!(unsafe { libc::pipe2(fds.as_mut_ptr(), libc::O_CLOEXEC) }, 0);
    // SAFETY: F_DUPFD_CLOEXEC on descriptors we own.
    let high = fds.map(|fd| unsafe {
        let h = libc::fcntl(fd, libc::F_DUPFD_CLOEXEC, 10);
        libc::close(fd);
        h
    });
    (high[0], high[1])
}

impl Browser {
    fn launch(path: &Path) -> Browser {
        let (cmd_read, cmd_write) = pipe();
        let (out_read, out_write) = pipe();
        let profile = tempfile::tempdir().unwrap();
        let mut command = Command::new(path);
        command
            .args([
                "--headless",
                "--no-sandbox",
                "--remote-debugging-pipe",
                "--enable-unsafe-swiftshader",
                "--use-angle=swiftshader",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-extensions",
                "--hide-scrollbars",
                "--mute-audio",
                "about:blank",
            ])
            .arg(format!("--user-data-dir={}", profile.path().display()))
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null());
        // SAFETY: only async-signal-safe calls (dup2) between fork and exec.
        unsafe {
            command.pre_exec(move || {
                if libc::dup2(cmd_read, 3) < 0 || libc::dup2(out_write, 4) < 0 {
                    return Err(std::io::Error::last_os_error());
                }
                Ok(())
            });
        }
        let child = command.spawn().expect("start chromium");
        // SAFETY: the parent's ends, owned from here on; the child's ends closed.
        let (to, from) = unsafe {
            libc::close(cmd_read);
            libc::close(out_write);
            (File::from_raw_fd(cmd_write), File::from_raw_fd(out_read))
        };
        Browser {
            child,
            to,
            from: BufReader::new(from),
            next: 0,
            events: Vec::new(),
            _profile: profile,
        }
    }

    /// Sends `method` (in `session`, if any) and returns its result; events
    /// read meanwhile are kept.
    pub fn call(&mut self, session: Option<&str>, method: &str, params: Value) -> Value {
        self.next += 1;
        let id = self.next;
        let mut msg = json!({"id": id, "method": method, "params": params});
        if let Some(s) = session {
            msg["sessionId"] = json!(s);
        }
        let mut bytes = serde_json::to_vec(&msg).unwrap();
        bytes.push(0);
        self.to.write_all(&bytes).unwrap();
        loop {
            let mut buf = Vec::new();
            let n = self.from.read_until(0, &mut buf).unwrap();
            assert!(n > 0, "chromium closed the pipe during {method}");
            buf.pop();
            let v: Value = serde_json::from_slice(&buf).unwrap();
            if v["id"] == json!(id) {
                assert!(v.get("error").is_none(), "{method}: {}", v["error"]);
                return v["result"].clone();
            }
            self.events.push(v);
        }
    }

    /// Opens `file` in a new `width` × `height` tab, offline, and waits until
    /// the page says it is ready.
    pub fn open(&mut self, file: &Path, width: u32, height: u32) -> Tab {
        let target = self.call(None, "Target.createTarget", json!({"url": "about:blank"}));
        let attached = self.call(
            None,
            "Target.attachToTarget",
            json!({"targetId": target["targetId"], "flatten": true}),
        );
        let session = attached["sessionId"].as_str().unwrap().to_string();
        let s = Some(session.as_str());
        for m in [
            "Runtime.enable",
            "Log.enable",
            "Network.enable",
            "Page.enable",
        ] {
            self.call(s, m, json!({}));
        }
        self.call(
            s,
            "Network.emulateNetworkConditions",
            json!({"offline": true, "latency": 0, "downloadThroughput": -1, "uploadThroughput": -1}),
        );
        self.call(
            s,
            "Emulation.setDeviceMetricsOverride",
            json!({"width": width, "height": height, "deviceScaleFactor": 1, "mobile": false}),
        );
        let url = format!("file://{}", file.canonicalize().unwrap().display());
        self.call(s, "Page.navigate", json!({"url": url}));
        let tab = Tab { session, url };
        let start = Instant::now();
        while tab.eval(self, "!!(window.armcheck && window.armcheck.ready)") != json!(true) {
            assert!(
                start.elapsed() < Duration::from_secs(60),
                "{} never became ready; problems: {:?}",
                file.display(),
                tab.problems(self)
            );
            std::thread::sleep(Duration::from_millis(50));
        }
        tab.eval(self, "armcheck.drawn()");
        tab
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// One open page.
pub struct Tab {
    session: String,
    url: String,
}

impl Tab {
    /// The value of JavaScript `expression` (awaited when a promise).
    pub fn eval(&self, b: &mut Browser, expression: &str) -> Value {
        let r = b.call(
            Some(&self.session),
            "Runtime.evaluate",
            json!({"expression": expression, "returnByValue": true, "awaitPromise": true}),
        );
        assert!(
            r.get("exceptionDetails").is_none(),
            "{expression}: {}",
            r["exceptionDetails"]
        );
        r["result"]["value"].clone()
    }

    /// A PNG screenshot of the viewport, decoded to RGBA rows.
    pub fn screenshot(&self, b: &mut Browser) -> Screenshot {
        let r = b.call(
            Some(&self.session),
            "Page.captureScreenshot",
            json!({"format": "png"}),
        );
        let png = decode_base64(r["data"].as_str().unwrap());
        let decoder = png::Decoder::new(std::io::Cursor::new(png.clone()));
        let mut reader = decoder.read_info().unwrap();
        let mut rgba = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut rgba).unwrap();
        let channels = match info.color_type {
            png::ColorType::Rgba => 4,
            png::ColorType::Rgb => 3,
            other => panic!("a screenshot of colour type {other:?}"),
        };
        Screenshot {
            width: info.width,
            height: info.height,
            channels,
            rgba,
            png,
        }
    }

    /// Console errors and warnings, uncaught exceptions, log errors, and
    /// requests for anything but the page itself, in this tab.
    pub fn problems(&self, b: &mut Browser) -> Vec<String> {
        b.call(
            Some(&self.session),
            "Runtime.evaluate",
            json!({"expression": "0"}),
        );
        let mut out = Vec::new();
        for e in &b.events {
            if e["sessionId"].as_str() != Some(self.session.as_str()) {
                continue;
            }
            let p = &e["params"];
            match e["method"].as_str().unwrap_or("") {
                "Runtime.consoleAPICalled"
                    if matches!(p["type"].as_str(), Some("error" | "warning" | "assert")) =>
                {
                    out.push(format!("console {}: {}", p["type"], p["args"]))
                }
                "Runtime.exceptionThrown" => {
                    out.push(format!("exception: {}", p["exceptionDetails"]))
                }
                "Log.entryAdded"
                    if matches!(p["entry"]["level"].as_str(), Some("error" | "warning")) =>
                {
                    out.push(format!("log: {}", p["entry"]["text"]))
                }
                "Network.requestWillBeSent"
                    if p["request"]["url"].as_str() != Some(self.url.as_str()) =>
                {
                    out.push(format!("request: {}", p["request"]["url"]))
                }
                _ => {}
            }
        }
        out
    }
}

/// A decoded screenshot.
pub struct Screenshot {
    pub width: u32,
    pub height: u32,
    /// Bytes per pixel: 3 (RGB) or 4 (RGBA).
    channels: usize,
    rgba: Vec<u8>,
    /// The PNG as the browser sent it.
    pub png: Vec<u8>,
}

impl Screenshot {
    /// Red, green, blue at pixel (x, y).
    pub fn at(&self, x: u32, y: u32) -> [u8; 3] {
        let i = (y * self.width + x) as usize * self.channels;
        [self.rgba[i], self.rgba[i + 1], self.rgba[i + 2]]
    }
}

fn decode_base64(s: &str) -> Vec<u8> {
    let value = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        _ => 63,
    };
    let digits: Vec<u8> = s.bytes().filter(|c| *c != b'=').map(value).collect();
    let mut out = Vec::with_capacity(digits.len() * 3 / 4);
    for chunk in digits.chunks(4) {
        let n = chunk
            .iter()
            .enumerate()
            .fold(0u32, |n, (k, d)| n | u32::from(*d) << (18 - 6 * k));
        for k in 0..chunk.len().saturating_sub(1) {
            out.push((n >> (16 - 8 * k)) as u8);
        }
    }
    out
}

/// The pixel where the page's camera (`armcheck.camera()`, in CSS pixels,
/// canvas at the page's top left) puts world point `p`: OpenGL's lookAt
/// and perspective, written out here independently of the page's code.
pub fn project(camera: &Value, p: [f64; 3]) -> (f64, f64) {
    let v = |k: &str| -> [f64; 3] { [0, 1, 2].map(|i| camera[k][i].as_f64().unwrap()) };
    let (eye, target, up) = (v("eye"), v("target"), v("up"));
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let unit = |a: [f64; 3]| {
        let l = dot(a, a).sqrt();
        a.map(|c| c / l)
    };
    let back = unit(sub(eye, target));
    let right = unit(cross(up, back));
    let upward = cross(back, right);
    let d = sub(p, eye);
    let (x, y, z) = (dot(d, right), dot(d, upward), -dot(d, back));
    let f = 1.0 / (camera["fovy"].as_f64().unwrap() / 2.0).tan();
    let (w, h) = (
        camera["width"].as_f64().unwrap(),
        camera["height"].as_f64().unwrap(),
    );
    let (nx, ny) = (f * x / z / (w / h), f * y / z);
    ((nx + 1.0) / 2.0 * w, (1.0 - ny) / 2.0 * h)
}
