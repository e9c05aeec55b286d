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
    start_server_with(ServerConfig::new(default_scene(), "browser-token"))
}

fn start_server_with(config: ServerConfig) -> String {
    let l = TcpListener::bind("127.0.0.1:0").expect("bind loopback");
    let addr = l.local_addr().expect("addr");
    l.set_nonblocking(true).expect("nonblocking");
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

    /// Gives the paper's instruction and waits for its first question (which box).
    fn ask_for_the_medicine(&self) {
        self.type_and_send("Get the medicine from the box and deliver it to the person");
        self.wait_js(
            "return document.querySelectorAll('.msg.robot.question').length >= 1",
            "the first question",
        );
    }

    fn wait_js(&self, script: &str, what: &str) -> Value {
        let t0 = Instant::now();
        loop {
            let v = self.js(script);
            if v.as_bool() == Some(true) || v.as_u64().is_some_and(|n| n > 0) {
                return v;
            }
            assert!(
                t0.elapsed() < Duration::from_secs(60),
                "timed out waiting for {what}"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}

/// ChromeDriver and a headless Chromium session with `extra` arguments; closed on drop.
struct Browser {
    driver: Driver,
    profile: std::path::PathBuf,
    _chromedriver: Kill,
    /// One browser at a time: five Chromiums on two cores starve the page's audio processing
    /// (the fake microphone's words came out garbled in one CI run). Dropped last.
    _turn: std::sync::MutexGuard<'static, ()>,
}

/// Held by the one open [`Browser`].
static ONE_BROWSER: std::sync::Mutex<()> = std::sync::Mutex::new(());

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            self.driver.call("DELETE", "", None)
        }));
        let _ = std::fs::remove_dir_all(&self.profile);
    }
}

impl Browser {
    fn open(extra: &[String]) -> Browser {
        let (chromium, chromedriver) = ("/usr/bin/chromium", "/usr/bin/chromedriver");
        for tool in [chromium, chromedriver] {
            if !std::path::Path::new(tool).exists() {
                // One line that says what is missing, not a failure deep inside the test.
                panic!(
                    "{tool} is not installed (scripts/test installs chromium and chromium-driver)"
                );
            }
        }
        // A test that failed while holding the turn poisons it; the next one may still run.
        let turn = ONE_BROWSER.lock().unwrap_or_else(|e| e.into_inner());
        let port = free_port();
        let driver = Kill(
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
        let profile =
            std::env::temp_dir().join(format!("coplan-chromium-{}-{}", std::process::id(), port));
        let mut args: Vec<String> = [
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--window-size=1500,950",
        ]
        .iter()
        .map(|a| a.to_string())
        .collect();
        args.push(format!("--user-data-dir={}", profile.display()));
        args.extend(extra.iter().cloned());
        let caps = json!({"capabilities": {"alwaysMatch": {"browserName": "chrome",
            "goog:chromeOptions": {"binary": chromium, "args": args}}}});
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
        Browser {
            driver: Driver { base, session },
            profile,
            _chromedriver: driver,
            _turn: turn,
        }
    }
}

#[test]
#[ignore = "needs Debian's chromium and chromium-driver: scripts/test installs them"]
fn paper_command_in_a_real_browser() {
    let site = start_server();
    let b = Browser::open(&[]);
    let d = &b.driver;
    open_page(d, &site);
    d.ask_for_the_medicine();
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

fn have(tool: &str) -> bool {
    Command::new("sh")
        .arg("-c")
        .arg(format!("command -v {tool}"))
        .stdout(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// `text` spoken by espeak-ng, padded with silence, as a WAV Chromium's fake microphone plays.
fn spoken_wav(text: &str, dir: &std::path::Path) -> std::path::PathBuf {
    std::fs::create_dir_all(dir).expect("dir");
    let raw = dir.join("raw.wav");
    let wav = dir.join("speech.wav");
    let ok = Command::new("espeak-ng")
        .args(["-s", "150", "-w"])
        .arg(&raw)
        .arg(text)
        .status()
        .expect("espeak-ng runs");
    assert!(ok.success());
    let ok = Command::new("sox")
        .arg(&raw)
        .args(["-r", "48000", "-c", "1", "-b", "16"])
        .arg(&wav)
        .args(["pad", "0.4", "2.0"])
        .status()
        .expect("sox runs");
    assert!(ok.success());
    wav
}

/// A server with the offline recogniser and a browser whose fake microphone says `words`
/// (espeak-ng through sox), played once per recording; `name` keeps the WAVs of tests apart.
fn speaking_operator(words: &str, name: &str) -> (String, Browser, std::path::PathBuf) {
    for tool in ["espeak-ng", "sox", "pocketsphinx_continuous"] {
        assert!(
            have(tool),
            "{tool} is not installed (scripts/test installs espeak-ng, sox and pocketsphinx)"
        );
    }
    let dir = std::env::temp_dir().join(format!("coplan-fake-mic-{name}-{}", std::process::id()));
    let wav = spoken_wav(words, &dir);
    let scene = default_scene();
    let mut config = ServerConfig::new(scene.clone(), "browser-token");
    config.stt = coplan_server::speech::Stt::PocketSphinx {
        vocabulary: coplan_core::lexicon::recogniser_vocabulary(&scene),
    };
    let site = start_server_with(config);
    // The page's own recording path: Chromium's fake microphone plays the WAV once.
    let b = Browser::open(&[
        "--use-fake-ui-for-media-stream".into(),
        "--use-fake-device-for-media-stream".into(),
        format!("--use-file-for-fake-audio-capture={}%noloop", wav.display()),
        "--autoplay-policy=no-user-gesture-required".into(),
    ]);
    (site, b, dir)
}

fn open_page(d: &Driver, site: &str) {
    d.call(
        "POST",
        "/url",
        Some(json!({"url": format!("{site}/#token=browser-token")})),
    );
    d.wait_js(
        "return document.querySelectorAll('.msg.system').length",
        "the page to load",
    );
}

#[test]
#[ignore = "needs chromium, chromium-driver, espeak-ng, sox and pocketsphinx: scripts/test installs them"]
fn an_answer_spoken_into_the_page_is_shown_confirmed_and_moves_the_mission_on() {
    let (site, b, dir) = speaking_operator("the black one", "mission");
    let d = &b.driver;
    open_page(d, &site);
    d.ask_for_the_medicine();
    // PocketSphinx on synthetic speech sits on a knife's edge: the same words, shifted by a few
    // milliseconds of silence, come out as "the black one" or as "up to you" (measured offline
    // on a page recording). So the operator does what the page asks of them: reads what was
    // heard and, when it is wrong, speaks again (each recording opens the fake microphone
    // afresh, which plays the words again). Every attempt must show its words without sending
    // them.
    let mic = d.element("#mic");
    let mut heard = String::new();
    for attempt in 1..=4 {
        let before =
            d.js("return document.querySelectorAll('.msg.system.heard, .msg.system.hint').length");
        d.call("POST", &format!("/element/{mic}/click"), Some(json!({})));
        d.wait_js(
            "return document.getElementById('mic').classList.contains('recording')",
            "the recording indicator",
        );
        d.wait_js(
            &format!(
                "return document.querySelectorAll('.msg.system.heard, .msg.system.hint').length > {before}"
            ),
            "the recognised words",
        );
        heard = d
            .js("return document.getElementById('input').value")
            .as_str()
            .expect("text")
            .to_string();
        assert_eq!(
            d.js("return document.querySelectorAll('.msg.human').length"),
            json!(1),
            "attempt {attempt}: what was heard must not be sent by itself"
        );
        if heard.contains("black") {
            break;
        }
        if attempt == 1 {
            // Keep what the page recorded, to listen to.
            let b64 = d.call("POST", "/execute/async", Some(json!({"script": "const done = arguments[0]; const r = new FileReader(); r.onload = () => done(r.result.split(',')[1]); r.readAsDataURL(window.coplanLastRecording);", "args": []})));
            if let Some(b64) = b64.as_str() {
                let _ = std::fs::write(
                    std::env::temp_dir().join("coplan-page-recording.wav"),
                    decode_base64(b64),
                );
            }
        }
        eprintln!("attempt {attempt} heard {heard:?}; speaking again");
        d.js("document.getElementById('input').value = ''; return true");
    }
    assert!(
        heard.contains("black"),
        "heard {heard:?}; messages: {}",
        d.js("return Array.from(document.querySelectorAll('.msg')).map(e => e.textContent).join(' | ')")
    );
    // Shown, not sent: nothing went to the robot until the operator presses Send.
    assert_eq!(
        d.js("return document.querySelectorAll('.msg.human').length"),
        json!(1)
    );
    let send = d.element("#send");
    d.call("POST", &format!("/element/{send}/click"), Some(json!({})));
    // A spoken reading is read back before the robot relies on it.
    d.wait_js(
        "return document.querySelectorAll('.msg.robot.question').length >= 2",
        "the read-back",
    );
    let readback = d.js("return document.querySelectorAll('.msg.robot.question')[1].textContent");
    let readback = readback.as_str().expect("text").to_string();
    assert!(readback.contains("black box"), "{readback}");
    d.type_and_send("yes");
    // The mission continues with the black box: its next question is about the net on the way.
    d.wait_js(
        "return document.querySelectorAll('.msg.robot.question').length >= 3",
        "the question about the net",
    );
    let net = d.js("return document.querySelectorAll('.msg.robot.question')[2].textContent");
    assert!(net.as_str().expect("text").contains("net"), "{net}");
    d.type_and_send("no");
    d.wait_js(
        "return document.querySelectorAll('#plan li.leg').length == 2",
        "the plan",
    );
    let legs = d
        .js("return Array.from(document.querySelectorAll('#plan li.leg')).map(e => e.textContent)");
    let legs: Vec<String> = serde_json::from_value(legs).expect("strings");
    assert!(legs[0].contains("start → black-box"), "{legs:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
#[ignore = "needs Debian's chromium and chromium-driver: scripts/test installs them"]
fn the_pages_state_follows_what_the_operator_did() {
    let site = start_server();
    let b = Browser::open(&[]);
    let d = &b.driver;
    open_page(d, &site);
    // Execute is off until a complete plan exists.
    assert_eq!(
        d.js("return document.getElementById('execute').disabled"),
        json!(true)
    );
    d.type_and_send("Get the medicine from the black box and deliver it to the person");
    d.wait_js(
        "return document.querySelectorAll('.msg.robot.question').length >= 1",
        "the question about the net",
    );
    assert_eq!(d.js("return coplanKnown('net')"), json!("unknown"));
    d.type_and_send("no");
    d.wait_js(
        "return !document.getElementById('execute').disabled",
        "Execute enabled by the complete plan",
    );
    // The map shows what the operator said, not the prior any more.
    assert_eq!(d.js("return coplanKnown('net')"), json!("blocked"));
    // Flying: Execute is off during the flight and stays off after it.
    let flight = Instant::now();
    d.js("document.getElementById('execute').click(); return true;");
    assert_eq!(
        d.js("return document.getElementById('execute').disabled"),
        json!(true)
    );
    d.wait_js(
        "return Array.from(document.querySelectorAll('.msg.system')).some(e => e.textContent === 'flight finished')",
        "the flight",
    );
    let flight = flight.elapsed();
    assert_eq!(
        d.js("return document.getElementById('execute').disabled"),
        json!(true),
        "a flown plan cannot be flown again by accident"
    );
    // A new mission while an old one flies: the old stream is closed, so its flight never
    // reaches the new mission's page.
    d.type_and_send("Get the medicine from the black box and deliver it to the person");
    d.wait_js(
        "return document.querySelectorAll('.msg.robot.question').length >= 2",
        "the new mission's question",
    );
    d.type_and_send("no");
    d.wait_js(
        "return !document.getElementById('execute').disabled",
        "the second plan",
    );
    d.js("document.getElementById('execute').click(); return true;");
    std::thread::sleep(Duration::from_millis(300));
    d.type_and_send("Get the medicine from the black box and deliver it to the person");
    d.wait_js(
        "return document.querySelectorAll('.msg.robot.question').length >= 3",
        "the third mission's question",
    );
    let finished_before = d.js("return Array.from(document.querySelectorAll('.msg.system')).filter(e => e.textContent === 'flight finished').length");
    // Long enough for the abandoned flight (the same plan) to have finished.
    std::thread::sleep(flight + Duration::from_secs(2));
    let finished_after = d.js("return Array.from(document.querySelectorAll('.msg.system')).filter(e => e.textContent === 'flight finished').length");
    assert_eq!(
        finished_before, finished_after,
        "the abandoned mission's flight reached the new one"
    );
    // The tooltip hides when the pointer leaves the map and when the tab changes.
    d.js("const p = coplanObjectPixel('net'); document.getElementById('map').dispatchEvent(new MouseEvent('mousemove', {clientX: p[0], clientY: p[1], bubbles: true})); return true;");
    assert_eq!(
        d.js("return document.getElementById('tooltip').hidden"),
        json!(false)
    );
    d.js("document.getElementById('tab-coop').click(); return true;");
    assert_eq!(
        d.js("return document.getElementById('tooltip').hidden"),
        json!(true)
    );
    // Start is off while an episode runs.
    d.js("document.getElementById('start-sim').click(); return true;");
    assert_eq!(
        d.js("return document.getElementById('start-sim').disabled"),
        json!(true)
    );
    d.wait_js(
        "return !document.getElementById('start-sim').disabled",
        "the episode's end",
    );
    // Every control has a name a screen reader can say, and none is kept out of the tab order.
    let unnamed = d.js(
        "return Array.from(document.querySelectorAll('button, input, select')).filter(e => {
           const name = (e.getAttribute('aria-label') || e.textContent || '').trim() ||
             (e.labels && e.labels.length ? e.labels[0].textContent.trim() : '') || (e.placeholder || '');
           return !name || e.tabIndex < 0; }).map(e => e.id)",
    );
    assert_eq!(
        unnamed,
        json!([]),
        "controls without a name or out of the tab order"
    );
    // The cooperation view drew the episode and summarised it.
    let status = d.js("return document.getElementById('sim-status').textContent");
    assert!(
        status.as_str().expect("text").starts_with("Finished in"),
        "{status}"
    );
    assert_eq!(
        d.js("return window.coplanErrors"),
        json!([]),
        "script errors"
    );
    // Without a token (a new tab: the token this tab read is kept for its session), the page
    // says where the token comes from.
    d.js("sessionStorage.clear(); return true;");
    d.call("POST", "/url", Some(json!({"url": format!("{site}/")})));
    d.wait_js(
        "return document.querySelectorAll('.msg.system.hint').length >= 1",
        "the token hint",
    );
    let hint = d.js("return document.querySelector('.msg.system.hint').textContent");
    assert!(hint.as_str().expect("text").contains("#token="), "{hint}");
}

fn screenshot(d: &Driver, name: &str) -> usize {
    let shot = d.call("GET", "/screenshot", None);
    let bytes = decode_base64(shot.as_str().expect("base64"));
    if let Ok(dir) = std::env::var("COPLAN_SCREENSHOT_DIR") {
        std::fs::create_dir_all(&dir).expect("screenshot folder");
        std::fs::write(std::path::Path::new(&dir).join(name), &bytes).expect("write screenshot");
    }
    bytes.len()
}

/// The screenshots in docs/screenshots (`scripts/screenshots` regenerates them): the map at two
/// zoom levels, the dialogue with a read-back, the flight, and the cooperation view.
#[test]
#[ignore = "needs Debian's chromium and chromium-driver: scripts/test installs them"]
fn screenshots_of_the_console() {
    let site = start_server();
    let b = Browser::open(&[]);
    let d = &b.driver;
    open_page(d, &site);
    d.ask_for_the_medicine();
    d.type_and_send("the black one");
    d.wait_js(
        "return document.querySelectorAll('.msg.robot.question').length >= 2",
        "the question about the net",
    );
    // A hedged yes is read back before it counts.
    d.type_and_send("probably yes");
    d.wait_js(
        "return document.querySelectorAll('.msg.robot.question').length >= 3",
        "the read-back",
    );
    let readback = d.js("return document.querySelectorAll('.msg.robot.question')[2].textContent");
    assert!(
        readback.as_str().expect("text").contains("Is that right"),
        "{readback}"
    );
    assert!(screenshot(d, "dialogue-read-back.png") > 20_000);
    d.type_and_send("yes");
    d.wait_js(
        "return document.querySelectorAll('#plan li.leg').length == 2",
        "the plan",
    );
    let canvas = "return document.getElementById('map').toDataURL()";
    let whole = d.js(canvas);
    assert!(screenshot(d, "map.png") > 20_000);
    d.js("coplanZoom(2.5); return true;");
    let zoomed = d.js(canvas);
    assert_ne!(whole, zoomed, "zooming changed the map");
    assert!(screenshot(d, "map-zoomed.png") > 20_000);
    d.js("coplanZoom(1); return true;");
    d.js("document.getElementById('execute').click(); return true;");
    std::thread::sleep(Duration::from_secs(4));
    assert!(screenshot(d, "execution.png") > 20_000);
    d.js("document.getElementById('tab-coop').click(); return true;");
    d.js("document.getElementById('start-sim').click(); return true;");
    d.wait_js(
        "return document.getElementById('sim-status').textContent.startsWith('Finished in')",
        "the episode",
    );
    assert!(screenshot(d, "cooperation.png") > 20_000);
    assert_eq!(
        d.js("return window.coplanErrors"),
        json!([]),
        "script errors"
    );
}

/// A team episode (issue 38, beyond the paper) in the cooperation view: one labelled belief bar
/// set per human, a trail per agent, each agent's name on the map, and who finished each task;
/// then a single-agent episode shows its one bar set, unlabelled, as before.
#[test]
#[ignore = "needs Debian's chromium and chromium-driver: scripts/test installs them"]
fn the_cooperation_view_shows_a_team_agent_by_agent() {
    let site = start_server();
    let b = Browser::open(&[]);
    let d = &b.driver;
    open_page(d, &site);
    d.js("document.getElementById('tab-coop').click();
          document.getElementById('layout').value = 'depot-2h2r';
          document.getElementById('start-sim').click(); return true;");
    d.wait_js(
        "return document.querySelectorAll('#bars .bar.head').length == 2",
        "two belief bar sets",
    );
    let heads = d.js("return Array.from(document.querySelectorAll('#bars .bar.head')).map(e => [e.dataset.human, e.textContent])");
    let heads = heads.as_array().expect("heads");
    for (k, h) in heads.iter().enumerate() {
        assert_eq!(h[0], format!("human{k}"), "{h}");
        assert!(
            h[1].as_str()
                .expect("text")
                .contains(&format!("human{k}'s next task")),
            "{h}"
        );
    }
    // Five tasks per human, each row tagged with its human.
    assert_eq!(
        d.js("return document.querySelectorAll('#bars .bar[data-human=\"human1\"]:not(.head)').length"),
        json!(5)
    );
    d.wait_js(
        "return ['robot0','robot1','human0','human1'].every(id => (state.simTrails[id] || []).length > 10)",
        "a trail per agent",
    );
    let status = d.js("return document.getElementById('sim-status').textContent");
    let status = status.as_str().expect("status");
    assert!(
        status.contains("robot0 →") && status.contains("robot1 →"),
        "{status}"
    );
    assert!(screenshot(d, "cooperation-team.png") > 20_000);
    d.wait_js(
        "return document.getElementById('sim-status').textContent.startsWith('Finished in')",
        "the team episode",
    );
    let done = d
        .js("return Array.from(document.querySelectorAll('#timeline li')).map(e => e.textContent)");
    let done = done.as_array().expect("timeline");
    assert_eq!(done.len(), 5, "{done:?}");
    for li in done {
        let li = li.as_str().expect("li");
        assert!(
            li.contains("robot") || li.contains("human"),
            "{li}: not by agent"
        );
    }
    let summary = d.js("return document.getElementById('sim-status').textContent");
    assert!(
        summary.as_str().expect("text").contains("Done by:"),
        "{summary}"
    );
    // A single-agent layout: one bar set, no agent labels, no trails.
    d.js("document.getElementById('layout').value = 'line';
          document.getElementById('start-sim').click(); return true;");
    d.wait_js(
        "return state.simState && !state.simState.team && state.simLayout.name == 'line'",
        "the single-agent episode",
    );
    let heads = d.js("return Array.from(document.querySelectorAll('#bars .bar.head')).map(e => [e.dataset.human || null, e.textContent])");
    let heads = heads.as_array().expect("heads");
    assert_eq!(heads.len(), 1, "{heads:?}");
    assert!(heads[0][0].is_null(), "{heads:?}");
    let head = heads[0][1].as_str().expect("text");
    assert!(
        head.starts_with("belief over the human's next task (the robot switches above τ = "),
        "{head}"
    );
    assert_eq!(d.js("return Object.keys(state.simTrails).length"), json!(0));
    assert_eq!(
        d.js("return window.coplanErrors"),
        json!([]),
        "script errors"
    );
}

/// A recorded mission (`coplan plan --record`) and a simulation trace (`coplan sim --trace`),
/// opened in the page and played back with the slider.
#[test]
#[ignore = "needs Debian's chromium and chromium-driver: scripts/test installs them"]
fn recorded_sessions_replay_on_the_map() {
    let site = start_server();
    let b = Browser::open(&[]);
    let d = &b.driver;
    open_page(d, &site);
    let fixtures = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    let open = |name: &str| {
        let input = d.element("#replay-file");
        d.call(
            "POST",
            &format!("/element/{input}/value"),
            Some(json!({"text": fixtures.join(name).display().to_string()})),
        );
        d.wait_js(
            "return !document.getElementById('replay-controls').hidden && document.getElementById('replay-info').textContent.includes('replaying')",
            "the replay to open",
        );
    };
    open("paper-mission.jsonl");
    // At the start only the instruction; at the end the whole dialogue, the plan and the UAV at
    // the end of its flight.
    let end = d.js("return coplanReplayAt(0)");
    assert!(end.as_f64().expect("seconds") > 10.0, "{end}");
    assert_eq!(
        d.js("return document.querySelectorAll('#plan li.leg').length"),
        json!(0)
    );
    d.js("coplanReplayAt(1e9); return true;");
    assert_eq!(
        d.js("return document.querySelectorAll('#plan li.leg').length"),
        json!(2)
    );
    let robot = d.js("return document.querySelectorAll('.msg.robot').length");
    assert!(robot.as_u64().expect("n") >= 2, "{robot}");
    let time = d.js("return document.getElementById('replay-time').textContent");
    assert!(time.as_str().expect("text").contains('/'), "{time}");
    // Play moves time on.
    d.js("coplanReplayAt(0); document.getElementById('replay-play').click(); return true;");
    std::thread::sleep(Duration::from_millis(700));
    let slider = d.js("return +document.getElementById('replay-slider').value");
    assert!(slider.as_f64().expect("n") > 0.0, "{slider}");
    // A simulation trace switches to the cooperation view on its layout.
    open("triangle-trace.csv");
    d.js("coplanReplayAt(1e9); return true;");
    assert_eq!(
        d.js("return document.getElementById('coop-panel').hidden"),
        json!(false)
    );
    let done = d.js("return document.querySelectorAll('#timeline li').length");
    assert_eq!(done, json!(3), "three completions in the trace");
    // A file that is neither is refused with a message, and nothing breaks.
    let bad = std::env::temp_dir().join(format!("coplan-bad-{}.csv", std::process::id()));
    std::fs::write(&bad, "a,b\n1,2\n").expect("write");
    let input = d.element("#replay-file");
    d.call(
        "POST",
        &format!("/element/{input}/value"),
        Some(json!({"text": bad.display().to_string()})),
    );
    d.wait_js(
        "return Array.from(document.querySelectorAll('.msg.system.hint')).some(e => e.textContent.includes('Cannot replay'))",
        "the refusal",
    );
    let _ = std::fs::remove_file(&bad);
    assert_eq!(
        d.js("return window.coplanErrors"),
        json!([]),
        "script errors"
    );
}

/// Starts, from the cooperation view, a paper-arena episode with a manual human and free
/// questions that wait `timeout` seconds, and waits for the robot's question: the human stands
/// between the person and the blue box, so the robot asks.
fn start_asking_episode(d: &Driver, timeout: u32) {
    d.js(&format!(
        "document.getElementById('tab-coop').click();
         document.getElementById('layout').value = 'paper-arena';
         document.getElementById('human').value = 'manual';
         document.getElementById('sim-ask').checked = true;
         document.getElementById('sim-question-cost').value = '0';
         document.getElementById('sim-response-delay').value = '0';
         document.getElementById('sim-answer-timeout').value = '{timeout}';
         document.getElementById('start-sim').click(); return true;"
    ));
    d.wait_js(
        "return !document.getElementById('sim-question').hidden",
        "the robot's question",
    );
}

/// Beyond the paper: in the cooperation view the robot asks which task the human takes; the
/// question is spoken and shown with answer buttons, the operator answers, and the page shows
/// and says how the answer was read.
#[test]
#[ignore = "needs Debian's chromium and chromium-driver: scripts/test installs them"]
fn the_cooperation_view_asks_speaks_and_reads_the_answer_back() {
    let site = start_server();
    let b = Browser::open(&[]);
    let d = &b.driver;
    open_page(d, &site);
    // What the page says aloud, whatever voice the browser has.
    d.js("window.spokenTexts = []; speechSynthesis.speak = (u) => window.spokenTexts.push(u.text); return true;");
    start_asking_episode(d, 6);
    let text = d.js("return document.getElementById('sim-question-text').textContent");
    let text = text.as_str().expect("text").to_string();
    assert!(
        text.ends_with('?') && text.contains("the blue box"),
        "{text}"
    );
    let buttons = d.js("return Array.from(document.querySelectorAll('#sim-question-buttons button')).map(b => b.textContent)");
    let buttons: Vec<&str> = buttons
        .as_array()
        .expect("buttons")
        .iter()
        .map(|b| b.as_str().expect("label"))
        .collect();
    assert!(buttons.len() >= 3, "{buttons:?}");
    assert!(buttons.contains(&"I don't know"), "{buttons:?}");
    assert!(
        buttons.contains(&"the blue box") || buttons.contains(&"Yes"),
        "{buttons:?}"
    );
    assert_eq!(
        d.js("return window.spokenTexts.includes(document.getElementById('sim-question-text').textContent)"),
        json!(true),
        "the question is spoken"
    );
    // The operator answers in words; the page shows and says what the robot understood.
    let input = d.element("#sim-answer-text");
    d.call(
        "POST",
        &format!("/element/{input}/value"),
        Some(json!({"text": "I am taking the blue box"})),
    );
    d.js("document.getElementById('sim-send').click(); return true;");
    let heard = "Understood: you are taking the blue box.";
    d.wait_js(
        &format!("return document.getElementById('sim-dialogue').textContent.includes({heard:?})"),
        "the read-back",
    );
    assert_eq!(
        d.js("return document.getElementById('sim-question').hidden"),
        json!(true),
        "the answered question closes"
    );
    assert_eq!(
        d.js(&format!("return window.spokenTexts.includes({heard:?})")),
        json!(true),
        "the read-back is spoken"
    );
    // The belief follows the answer: the blue box's bar says it is the most likely task.
    d.wait_js(
        "return Array.from(document.querySelectorAll('#bars .bar')).some(r => r.textContent.startsWith('blue-box') && r.textContent.includes('most likely'))",
        "the belief on the blue box",
    );
    assert_eq!(
        d.js("return window.coplanErrors"),
        json!([]),
        "script errors"
    );
}

/// The cooperation view's question answered by voice: the operator speaks into the page's
/// microphone, what was heard is shown in the answer box and not sent, and only Send makes it
/// count; the recogniser expects the question's words (`?sim=`).
#[test]
#[ignore = "needs chromium, chromium-driver, espeak-ng, sox and pocketsphinx: scripts/test installs them"]
fn a_spoken_answer_to_the_robots_mode2_question_is_shown_then_sent() {
    let (site, b, dir) = speaking_operator("the blue box", "coop");
    let d = &b.driver;
    open_page(d, &site);
    start_asking_episode(d, 120);
    let mic = d.element("#sim-mic");
    let mut heard = String::new();
    // Synthetic speech through PocketSphinx is not always heard right the first time (see the
    // mission's voice test): the operator reads what was heard and speaks again if it is wrong.
    for attempt in 1..=4 {
        let before = d.js("return document.querySelectorAll('#sim-dialogue li').length");
        d.call("POST", &format!("/element/{mic}/click"), Some(json!({})));
        d.wait_js(
            &format!("return document.querySelectorAll('#sim-dialogue li').length > {before}"),
            "the recognised words",
        );
        heard = d
            .js("return document.getElementById('sim-answer-text').value")
            .as_str()
            .expect("text")
            .to_string();
        // Shown, not sent: the question is still open and nothing was read back.
        assert_eq!(
            d.js("return document.getElementById('sim-question').hidden"),
            json!(false),
            "attempt {attempt}: what was heard must not be sent by itself"
        );
        assert_eq!(
            d.js(
                "return document.getElementById('sim-dialogue').textContent.includes('Understood')"
            ),
            json!(false)
        );
        if heard.contains("blue") {
            break;
        }
        eprintln!("attempt {attempt} heard {heard:?}; speaking again");
        d.js("document.getElementById('sim-answer-text').value = ''; return true");
    }
    assert!(
        heard.contains("blue"),
        "heard {heard:?}; {}",
        d.js("return document.getElementById('sim-dialogue').textContent")
    );
    d.js("document.getElementById('sim-send').click(); return true;");
    d.wait_js(
        "return document.getElementById('sim-dialogue').textContent.includes('Understood: you are taking the blue box.')",
        "the read-back of the spoken answer",
    );
    assert_eq!(
        d.js("return window.coplanErrors"),
        json!([]),
        "script errors"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 35, row 7: the token read from `#token=…` leaves the address bar (and so the history
/// and any link copied from it), and stays for this tab's session only.
#[test]
#[ignore = "needs Debian's chromium and chromium-driver: scripts/test installs them"]
fn row7_the_token_leaves_the_address_bar_once_read() {
    let site = start_server();
    let b = Browser::open(&[]);
    let d = &b.driver;
    open_page(d, &site);
    let href = d.js("return location.href");
    let href = href.as_str().expect("href");
    assert!(!href.contains("browser-token"), "{href}");
    assert!(!href.contains('#'), "{href}");
    // The page still works with it: the mission starts, and after a reload of this tab too.
    d.ask_for_the_medicine();
    d.call("POST", "/refresh", Some(json!({})));
    d.wait_js(
        "return document.querySelectorAll('.msg.system').length",
        "the page to load again",
    );
    assert_eq!(
        d.js("return document.getElementById('token').value"),
        json!("browser-token")
    );
    assert_eq!(
        d.js("return (window.coplanErrors || []).length"),
        json!(0),
        "{}",
        d.js("return window.coplanErrors")
    );
}
