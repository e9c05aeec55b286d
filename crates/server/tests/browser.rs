//! A real browser against the real server: headless Chromium through ChromeDriver (WebDriver over
//! HTTP on 127.0.0.1) opens the page, types the paper's first command, answers the robot's two
//! questions, waits for the plan, and checks the DOM and that the map canvas is drawn.

use std::net::TcpListener;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use coplan_server::{default_scene, serve_listener, ServerConfig};
use serde_json::{json, Value};

struct Kill(Child);
impl Drop for Kill {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .expect("bind")
        .local_addr()
        .expect("addr")
        .port()
}

fn start_server() -> String {
    let l = TcpListener::bind("127.0.0.1:0").expect("bind loopback");
    let addr = l.local_addr().expect("addr");
    l.set_nonblocking(true).expect("nonblocking");
    let config = ServerConfig::new(default_scene(), "browser-token");
    std::thread::spawn(move || {
        tokio::runtime::Runtime::new()
            .expect("rt")
            .block_on(async move {
                let listener = tokio::net::TcpListener::from_std(l).expect("listener");
                serve_listener(listener, config).await.expect("serve");
            })
    });
    format!("http://{addr}")
}

struct Driver {
    base: String,
    session: String,
}

impl Driver {
    fn call(&self, method: &str, path: &str, body: Option<Value>) -> Value {
        let url = format!("{}/session/{}{path}", self.base, self.session);
        let req = ureq::request(method, &url).set("Content-Type", "application/json");
        let r = match body {
            Some(b) => req.send_string(&b.to_string()),
            None => req.call(),
        };
        match r {
            Ok(r) => r.into_json::<Value>().expect("json")["value"].clone(),
            Err(ureq::Error::Status(c, r)) => panic!(
                "webdriver {path}: HTTP {c}: {}",
                r.into_string().unwrap_or_default()
            ),
            Err(e) => panic!("webdriver {path}: {e}"),
        }
    }

    fn js(&self, script: &str) -> Value {
        self.call(
            "POST",
            "/execute/sync",
            Some(json!({"script": script, "args": []})),
        )
    }

    fn element(&self, css: &str) -> String {
        let v = self.call(
            "POST",
            "/element",
            Some(json!({"using": "css selector", "value": css})),
        );
        v.as_object()
            .and_then(|o| o.values().next())
            .and_then(|v| v.as_str())
            .expect("element id")
            .to_string()
    }

    fn type_and_send(&self, text: &str) {
        let input = self.element("#input");
        self.call(
            "POST",
            &format!("/element/{input}/value"),
            Some(json!({"text": text})),
        );
        let send = self.element("#send");
        self.call("POST", &format!("/element/{send}/click"), Some(json!({})));
    }

    fn wait_js(&self, script: &str, what: &str) -> Value {
        let t0 = Instant::now();
        loop {
            let v = self.js(script);
            if v.as_bool() == Some(true) || v.as_u64().is_some_and(|n| n > 0) {
                return v;
            }
            assert!(
                t0.elapsed() < Duration::from_secs(30),
                "timed out waiting for {what}"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}

#[test]
#[ignore = "needs Debian's chromium and chromium-driver: scripts/test installs them"]
fn paper_command_in_a_real_browser() {
    let (chromium, chromedriver) = ("/usr/bin/chromium", "/usr/bin/chromedriver");
    for tool in [chromium, chromedriver] {
        if !std::path::Path::new(tool).exists() {
            // One line that says what is missing, not a failure deep inside the test.
            panic!("{tool} is not installed (scripts/test installs chromium and chromium-driver)");
        }
    }
    let site = start_server();
    let port = free_port();
    let _driver = Kill(
        Command::new(chromedriver)
            .arg(format!("--port={port}"))
            .arg("--allowed-ips=127.0.0.1")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("chromedriver starts"),
    );
    let base = format!("http://127.0.0.1:{port}");
    let t0 = Instant::now();
    while ureq::get(&format!("{base}/status")).call().is_err() {
        assert!(
            t0.elapsed() < Duration::from_secs(15),
            "chromedriver did not start"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    let profile = std::env::temp_dir().join(format!("coplan-chromium-{}", std::process::id()));
    let caps = json!({"capabilities": {"alwaysMatch": {"browserName": "chrome", "goog:chromeOptions": {
        "binary": chromium,
        "args": ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 format!("--user-data-dir={}", profile.display()), "--window-size=1500,950"]}}}});
    let resp: Value = ureq::post(&format!("{base}/session"))
        .set("Content-Type", "application/json")
        .send_string(&caps.to_string())
        .expect("a browser session")
        .into_json()
        .expect("json");
    let session = resp["value"]["sessionId"]
        .as_str()
        .expect("session id")
        .to_string();
    let d = Driver {
        base: base.clone(),
        session,
    };
    d.call(
        "POST",
        "/url",
        Some(json!({"url": format!("{site}/#token=browser-token")})),
    );
    d.wait_js(
        "return document.querySelectorAll('.msg.system').length",
        "the page to load",
    );
    d.type_and_send("Get the medicine from the box and deliver it to the person");
    d.wait_js(
        "return document.querySelectorAll('.msg.robot.question').length >= 1",
        "the first question",
    );
    let q = d.js("return document.querySelector('.msg.robot.question').textContent");
    assert!(
        q.as_str()
            .expect("text")
            .contains("Which one has the medicine"),
        "{q}"
    );
    // A click on an object the robot does not ask about answers nothing: a hint, the
    // question stays open.
    let click = |id: &str| {
        d.js(&format!(
            "const p = coplanObjectPixel('{id}'); document.getElementById('map').dispatchEvent(new MouseEvent('click', {{clientX: p[0], clientY: p[1], bubbles: true}})); return true;"
        ));
    };
    click("net");
    d.wait_js(
        "return document.querySelectorAll('.msg.system.hint').length >= 1",
        "a hint for a click on an object not offered",
    );
    assert_eq!(
        d.js("return document.querySelectorAll('.msg.human').length"),
        json!(1),
        "the click sent no answer"
    );
    d.type_and_send("the black one");
    d.wait_js(
        "return document.querySelectorAll('.msg.robot.question').length >= 2",
        "the second question",
    );
    // Asked about the net: a click on the yellow box is ignored; a click on the net opens an
    // explicit yes / no choice, and "No" answers.
    click("yellow-box");
    d.wait_js(
        "return document.querySelectorAll('.msg.system.hint').length >= 2",
        "a hint for a click on an object not asked about",
    );
    assert_eq!(
        d.js("return document.getElementById('choice').hidden"),
        json!(true)
    );
    click("net");
    d.wait_js(
        "return !document.getElementById('choice').hidden",
        "the yes / no choice for the net",
    );
    d.js("document.getElementById('choice-no').click(); return true;");
    d.wait_js(
        "return document.querySelectorAll('#plan li.leg').length == 2",
        "the plan",
    );
    let legs = d
        .js("return Array.from(document.querySelectorAll('#plan li.leg')).map(e => e.textContent)");
    let legs: Vec<String> = serde_json::from_value(legs).expect("strings");
    assert!(legs[0].contains("start → black-box"), "{legs:?}");
    assert!(legs[1].contains("black-box → person"), "{legs:?}");
    // The canvas is drawn: many non-white pixels, including the chosen path's blue.
    let stats = d.js(
        "const c = document.getElementById('map'); const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
         let ink = 0, blue = 0; for (let i = 0; i < d.length; i += 4) {
           if (d[i] < 240 || d[i+1] < 240 || d[i+2] < 240) ink++;
           if (d[i] < 60 && d[i+1] > 90 && d[i+1] < 130 && d[i+2] > 220) blue++; }
         return [ink, blue];",
    );
    let ink = stats[0].as_u64().expect("n");
    let blue = stats[1].as_u64().expect("n");
    assert!(
        ink > 2000 && blue > 50,
        "canvas ink {ink}, path pixels {blue}"
    );
    // A screenshot of the whole page.
    let shot = d.call("GET", "/screenshot", None);
    let b64 = shot.as_str().expect("base64");
    assert!(
        b64.len() > 20_000,
        "screenshot of {} base64 bytes",
        b64.len()
    );
    if let Ok(dir) = std::env::var("COPLAN_SCREENSHOT") {
        let bytes = decode_base64(b64);
        std::fs::write(dir, bytes).expect("write screenshot");
    }
    d.call("DELETE", "", None);
    let _ = std::fs::remove_dir_all(&profile);
}

fn decode_base64(s: &str) -> Vec<u8> {
    let val = |c: u8| match c {
        b'A'..=b'Z' => Some(c - b'A'),
        b'a'..=b'z' => Some(c - b'a' + 26),
        b'0'..=b'9' => Some(c - b'0' + 52),
        b'+' => Some(62),
        b'/' => Some(63),
        _ => None,
    };
    let mut out = Vec::new();
    let mut acc = 0u32;
    let mut bits = 0;
    for c in s.bytes().filter_map(val) {
        acc = acc << 6 | c as u32;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
        }
    }
    out
}
