//! The server probed as an attacker on the same machine and as an operator with two tabs open,
//! against a real server on 127.0.0.1: every route and WebSocket without or with a wrong token,
//! `Host` and `Origin`, security headers, answers bound to their question, half-sent requests,
//! hundreds of waiting missions, caps, expiry, retention, oversized and wrong-shaped bodies, and
//! the external programs with text that looks like their options.

use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::time::{Duration, Instant};

use coplan_server::{default_scene, serve_listener, ServerConfig, Stt, Tts};
use serde_json::{json, Value};

const TOKEN: &str = "security-token";

/// The thread-count test must not see other tests start their servers: it takes this lock for
/// writing, every other test for reading.
static EXCLUSIVE: std::sync::RwLock<()> = std::sync::RwLock::new(());

fn shared() -> std::sync::RwLockReadGuard<'static, ()> {
    EXCLUSIVE.read().unwrap_or_else(|e| e.into_inner())
}

fn start(config: ServerConfig) -> String {
    let l = TcpListener::bind("127.0.0.1:0").expect("bind loopback");
    let addr = l.local_addr().expect("addr");
    l.set_nonblocking(true).expect("nonblocking");
    std::thread::spawn(move || {
        tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()
            .expect("runtime")
            .block_on(async move {
                let listener = tokio::net::TcpListener::from_std(l).expect("listener");
                serve_listener(listener, config).await.expect("serve");
            });
    });
    format!("127.0.0.1:{}", addr.port())
}

fn config() -> ServerConfig {
    ServerConfig::new(default_scene(), TOKEN)
}

/// One raw HTTP/1.1 exchange; returns (status, headers in lower case, body).
fn raw(addr: &str, request: &str) -> (u16, String, String) {
    let mut s = TcpStream::connect(addr).expect("connect");
    s.set_read_timeout(Some(Duration::from_secs(15)))
        .expect("timeout");
    s.write_all(request.as_bytes()).expect("send");
    let mut out = Vec::new();
    let _ = s.read_to_end(&mut out);
    let text = String::from_utf8_lossy(&out).to_string();
    let (head, body) = text.split_once("\r\n\r\n").unwrap_or((&text, ""));
    let status = head
        .split_whitespace()
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or(0);
    (status, head.to_lowercase(), body.to_string())
}

fn request(
    addr: &str,
    method: &str,
    path: &str,
    token: Option<&str>,
    body: &str,
) -> (u16, String, String) {
    let auth = token.map_or(String::new(), |t| format!("Authorization: Bearer {t}\r\n"));
    raw(
        addr,
        &format!(
            "{method} {path} HTTP/1.1\r\nHost: {addr}\r\n{auth}Content-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
            body.len()
        ),
    )
}

fn json_of(body: &str) -> Value {
    // A chunked body: the JSON is the line that parses.
    body.lines()
        .find_map(|l| serde_json::from_str(l.trim()).ok())
        .unwrap_or(Value::Null)
}

fn post(addr: &str, path: &str, body: Value) -> (u16, Value) {
    let (c, _, b) = request(addr, "POST", path, Some(TOKEN), &body.to_string());
    (c, json_of(&b))
}

fn get(addr: &str, path: &str) -> (u16, Value) {
    let (c, _, b) = request(addr, "GET", path, Some(TOKEN), "");
    (c, json_of(&b))
}

fn wait(addr: &str, id: u64, pred: impl Fn(&Value) -> bool) -> Value {
    let t0 = Instant::now();
    loop {
        let (_, s) = get(addr, &format!("/api/missions/{id}"));
        if pred(&s) {
            return s;
        }
        assert!(t0.elapsed() < Duration::from_secs(20), "timed out; {s}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

const CMD: &str = "Get the medicine from the box and deliver it to the person";

fn mission(addr: &str) -> u64 {
    let (c, r) = post(addr, "/api/missions", json!({"instruction": CMD}));
    assert_eq!(c, 200, "{r}");
    r["id"].as_u64().expect("id")
}

#[test]
fn every_api_route_needs_the_token() {
    let _shared = shared();
    let addr = start(config());
    let id = mission(&addr);
    let routes: [(&str, String, &str); 16] = [
        ("GET", "/api/config".into(), ""),
        ("GET", "/api/scene".into(), ""),
        ("PUT", "/api/scene".into(), "{}"),
        ("GET", "/api/layouts".into(), ""),
        (
            "POST",
            "/api/candidates".into(),
            r#"{"from": "start", "to": "person"}"#,
        ),
        (
            "POST",
            "/api/missions".into(),
            r#"{"instruction": "fly to the person"}"#,
        ),
        ("GET", format!("/api/missions/{id}"), ""),
        (
            "POST",
            format!("/api/missions/{id}/answer"),
            r#"{"text": "yes", "question_id": 1}"#,
        ),
        ("POST", format!("/api/missions/{id}/execute"), ""),
        (
            "POST",
            "/api/sims".into(),
            r#"{"layout": "line", "human": "manual", "policy": "proposed"}"#,
        ),
        ("GET", "/api/sims/1".into(), ""),
        ("POST", "/api/sims/1/human".into(), "{}"),
        (
            "POST",
            "/api/speech/synthesize".into(),
            r#"{"text": "hello"}"#,
        ),
        ("POST", "/api/speech/transcribe".into(), "RIFF"),
        ("POST", "/api/tickets".into(), "{}"),
        ("GET", "/api/nothing-here".into(), ""),
    ];
    for (method, path, body) in &routes {
        for token in [None, Some("wrong")] {
            let (c, head, b) = request(&addr, method, path, token, body);
            assert_eq!(c, 401, "{method} {path} with {token:?}: {b}");
            assert!(head.contains("content-type: application/json"), "{head}");
            assert!(json_of(&b)["error"].is_string(), "{b}");
        }
    }
    // A transcript is not readable without the token: nothing of it leaks in the error.
    let (_, _, b) = request(&addr, "GET", &format!("/api/missions/{id}"), None, "");
    assert!(!b.contains("medicine"), "{b}");
}

fn upgrade(addr: &str, path: &str, extra: &str) -> u16 {
    raw(
        addr,
        &format!(
            "GET {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: Upgrade\r\nUpgrade: websocket\r\nSec-WebSocket-Version: 13\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n{extra}\r\n"
        ),
    )
    .0
}

fn upgrade_status(addr: &str, path: &str, extra: &str) -> u16 {
    // A 101 keeps the connection open: read only the status line.
    let mut s = TcpStream::connect(addr).expect("connect");
    s.set_read_timeout(Some(Duration::from_secs(5)))
        .expect("timeout");
    s.write_all(
        format!(
            "GET {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: Upgrade\r\nUpgrade: websocket\r\nSec-WebSocket-Version: 13\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n{extra}\r\n"
        )
        .as_bytes(),
    )
    .expect("send");
    let mut buf = [0u8; 64];
    let n = s.read(&mut buf).unwrap_or(0);
    String::from_utf8_lossy(&buf[..n])
        .split_whitespace()
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or(0)
}

#[test]
fn websockets_need_a_one_time_ticket_and_this_origin() {
    let _shared = shared();
    let addr = start(config());
    let id = mission(&addr);
    let path = format!("/api/missions/{id}/ws");
    assert_eq!(upgrade(&addr, &path, ""), 401, "no credentials, no 101");
    assert_eq!(upgrade(&addr, &format!("{path}?ticket=forged"), ""), 401);
    assert_eq!(upgrade(&addr, &format!("{path}?token={TOKEN}"), ""), 401);
    let ticket = |addr: &str| {
        post(addr, "/api/tickets", json!({})).1["ticket"]
            .as_str()
            .expect("ticket")
            .to_string()
    };
    let t = ticket(&addr);
    assert_eq!(
        upgrade(
            &addr,
            &format!("{path}?ticket={t}"),
            "Origin: http://evil.example\r\n"
        ),
        403
    );
    let t = ticket(&addr);
    let ok = format!("{path}?ticket={t}");
    assert_eq!(
        upgrade_status(&addr, &ok, &format!("Origin: http://{addr}\r\n")),
        101
    );
    // A ticket is good once.
    assert_eq!(upgrade(&addr, &ok, ""), 401);
}

#[test]
fn host_must_name_this_server_and_every_response_has_security_headers() {
    let _shared = shared();
    let addr = start(config());
    let port = addr.rsplit(':').next().expect("port");
    let (c, _, b) = raw(
        &addr,
        &format!("GET /api/config HTTP/1.1\r\nHost: evil.example:{port}\r\nAuthorization: Bearer {TOKEN}\r\nConnection: close\r\n\r\n"),
    );
    assert_eq!(c, 421, "DNS rebinding: {b}");
    assert!(json_of(&b)["error"].is_string());
    let (c, _, _) = raw(
        &addr,
        &format!("GET /api/config HTTP/1.1\r\nHost: localhost:{port}\r\nAuthorization: Bearer {TOKEN}\r\nConnection: close\r\n\r\n"),
    );
    assert_eq!(c, 200);
    for (method, path, token) in [
        ("GET", "/", None),
        ("GET", "/app.js", None),
        ("GET", "/api/config", Some(TOKEN)),
        ("GET", "/api/config", None),
    ] {
        let (_, head, _) = request(&addr, method, path, token, "");
        assert!(
            head.contains("content-security-policy: default-src 'none'; script-src 'self'"),
            "{path}: {head}"
        );
        assert!(head.contains("frame-ancestors 'none'"), "{head}");
        assert!(head.contains("x-frame-options: deny"), "{head}");
        assert!(head.contains("x-content-type-options: nosniff"), "{head}");
    }
}

#[test]
fn answers_are_bound_to_their_question() {
    let _shared = shared();
    let addr = start(config());
    let id = mission(&addr);
    let s = wait(&addr, id, |s| s["status"] == "asking");
    let qid = s["question"]["id"].as_u64().expect("question id");
    let path = format!("/api/missions/{id}/answer");
    // No question id: refused.
    let (c, r) = post(&addr, &path, json!({"text": "the black one"}));
    assert_eq!(c, 422, "{r}");
    // A stale or future question: 409, nothing changes.
    let (c, r) = post(
        &addr,
        &path,
        json!({"text": "the black one", "question_id": qid + 1}),
    );
    assert_eq!(c, 409, "{r}");
    assert_eq!(
        get(&addr, &format!("/api/missions/{id}")).1["question"]["id"],
        qid
    );
    // Two tabs send the same answer at once: exactly one is taken.
    let handles: Vec<_> = (0..8)
        .map(|_| {
            let (addr, path) = (addr.clone(), path.clone());
            std::thread::spawn(move || {
                post(
                    &addr,
                    &path,
                    json!({"text": "the black one", "question_id": qid}),
                )
                .0
            })
        })
        .collect();
    let codes: Vec<u16> = handles
        .into_iter()
        .map(|h| h.join().expect("tab"))
        .collect();
    assert_eq!(codes.iter().filter(|&&c| c == 200).count(), 1, "{codes:?}");
    assert!(codes.iter().all(|&c| c == 200 || c == 409), "{codes:?}");
    // The next question is not answered by the copies.
    let s = wait(&addr, id, |s| {
        s["status"] == "asking" && s["question"]["topic"]["kind"] == "passability"
    });
    let human: Vec<&Value> = s["transcript"]
        .as_array()
        .expect("t")
        .iter()
        .filter(|t| t["speaker"] == "human")
        .collect();
    assert_eq!(human.len(), 2, "the instruction and one answer: {s}");
}

#[test]
fn half_sent_requests_are_closed_within_ten_seconds() {
    let _shared = shared();
    let addr = start(config());
    for partial in [
        format!("GET /api/config HTTP/1.1\r\nHost: {addr}\r\nAuthori"),
        format!("POST /api/missions HTTP/1.1\r\nHost: {addr}\r\nAuthorization: Bearer {TOKEN}\r\nContent-Type: application/json\r\nContent-Length: 200\r\n\r\n{{\"instr"),
    ] {
        let mut s = TcpStream::connect(&addr).expect("connect");
        s.set_read_timeout(Some(Duration::from_secs(20))).expect("timeout");
        s.write_all(partial.as_bytes()).expect("send");
        let t0 = Instant::now();
        let mut buf = Vec::new();
        let _ = s.read_to_end(&mut buf);
        let waited = t0.elapsed();
        assert!(waited < Duration::from_secs(10), "held for {waited:?}");
    }
}

fn threads() -> usize {
    std::fs::read_dir("/proc/self/task").map_or(0, |d| d.count())
}

#[test]
fn hundreds_of_waiting_missions_cost_no_threads() {
    let _alone = EXCLUSIVE.write().unwrap_or_else(|e| e.into_inner());
    let addr = start(ServerConfig {
        max_live_missions: 400,
        ..config()
    });
    let warm = mission(&addr);
    wait(&addr, warm, |s| s["status"] == "asking");
    std::thread::sleep(Duration::from_millis(200));
    let before = threads();
    let ids: Vec<u64> = (0..300).map(|_| mission(&addr)).collect();
    for &id in &ids {
        wait(&addr, id, |s| s["status"] == "asking");
    }
    let after = threads();
    assert!(
        after <= before + 4,
        "{before} threads before, {after} with 300 more missions waiting"
    );
}

#[test]
fn live_missions_are_capped_and_unanswered_ones_expire() {
    let _shared = shared();
    let addr = start(ServerConfig {
        max_live_missions: 2,
        answer_timeout: Some(Duration::from_millis(400)),
        ..config()
    });
    let a = mission(&addr);
    mission(&addr);
    let (c, r) = post(&addr, "/api/missions", json!({"instruction": CMD}));
    assert_eq!(c, 429, "{r}");
    let s = wait(&addr, a, |s| s["status"] == "expired");
    assert!(s["error"].as_str().expect("why").contains("expired"), "{s}");
    // Expired missions are no longer live: a new one starts.
    wait(&addr, a + 1, |s| s["status"] == "expired");
    assert_eq!(
        post(&addr, "/api/missions", json!({"instruction": CMD})).0,
        200
    );
}

#[test]
fn finished_missions_are_forgotten_after_the_retention_time() {
    let _shared = shared();
    let addr = start(ServerConfig {
        retention: Duration::from_millis(300),
        answer_timeout: Some(Duration::from_millis(100)),
        ..config()
    });
    let a = mission(&addr);
    wait(&addr, a, |s| s["status"] == "expired");
    std::thread::sleep(Duration::from_millis(400));
    mission(&addr); // a sweep runs whenever a mission starts (and every 5 s)
    assert_eq!(get(&addr, &format!("/api/missions/{a}")).0, 404);
}

#[test]
fn bodies_are_limited_before_they_are_read() {
    let _shared = shared();
    let addr = start(config());
    for (path, token, want) in [
        ("/api/missions", Some(TOKEN), 413),
        ("/api/speech/transcribe", Some(TOKEN), 413),
        // Without the token: refused before anything is read.
        ("/api/speech/transcribe", None, 401),
    ] {
        let mut s = TcpStream::connect(&addr).expect("connect");
        s.set_read_timeout(Some(Duration::from_secs(5)))
            .expect("timeout");
        let auth = token.map_or(String::new(), |t| format!("Authorization: Bearer {t}\r\n"));
        // Declares 100 MB, sends none of it.
        s.write_all(
            format!(
                "POST {path} HTTP/1.1\r\nHost: {addr}\r\n{auth}Content-Length: 100000000\r\n\r\n"
            )
            .as_bytes(),
        )
        .expect("send");
        let t0 = Instant::now();
        let mut buf = [0u8; 512];
        let n = s.read(&mut buf).expect("an answer before the body");
        let head = String::from_utf8_lossy(&buf[..n]).to_string();
        assert!(
            head.starts_with(&format!("HTTP/1.1 {want}")),
            "{path}: {head}"
        );
        assert!(t0.elapsed() < Duration::from_secs(2));
    }
}

#[test]
fn every_error_is_json_and_bodies_must_be_objects() {
    let _shared = shared();
    let addr = start(config());
    let cases: [(&str, &str, &str, u16); 7] = [
        ("GET", "/api/missions", "", 405),
        ("POST", "/api/missions", "{not json", 400),
        ("POST", "/api/missions", r#"["x"]"#, 422),
        ("POST", "/api/missions", r#""fly to the person""#, 422),
        ("GET", "/api/missions/abc", "", 400),
        ("GET", "/api/missions/999", "", 404),
        (
            "PUT",
            "/api/scene",
            r#"{"arena": {"min": [0, 0], "max": [1000000, 1000000]}, "robot": {"start": [1, 1], "radius": 0.2}, "objects": []}"#,
            422,
        ),
    ];
    for (method, path, body, want) in cases {
        let (c, head, b) = request(&addr, method, path, Some(TOKEN), body);
        assert_eq!(c, want, "{method} {path} {body}: {b}");
        assert!(
            head.contains("content-type: application/json"),
            "{method} {path}: {head}"
        );
        assert!(json_of(&b)["error"].is_string(), "{b}");
    }
    let mut objects = Vec::new();
    for k in 0..2500 {
        let x = 0.1 + (k % 50) as f64 * 0.2;
        let y = 0.1 + (k / 50) as f64 * 0.2;
        objects.push(json!({"id": format!("o{k}"), "label": "box", "min": [x, y], "max": [x + 0.05, y + 0.05], "passable": 0}));
    }
    let crowded = json!({"arena": {"min": [0, 0], "max": [12, 12]}, "robot": {"start": [11.9, 11.9], "radius": 0.05}, "objects": objects});
    let (c, _, b) = request(
        &addr,
        "PUT",
        "/api/scene",
        Some(TOKEN),
        &crowded.to_string(),
    );
    assert_eq!(c, 422, "{b}");
    assert!(json_of(&b)["error"]
        .as_str()
        .expect("msg")
        .contains("2500 objects"));
}

fn have(cmd: &str) -> bool {
    std::process::Command::new("sh")
        .args(["-c", &format!("command -v {cmd}")])
        .output()
        .is_ok_and(|o| o.status.success())
}

#[test]
#[ignore = "needs espeak-ng: scripts/test installs it"]
fn speech_text_that_looks_like_an_option_is_spoken_not_obeyed() {
    let _shared = shared();
    assert!(
        have("espeak-ng"),
        "espeak-ng is not installed (scripts/test installs it)"
    );
    let secret = std::env::temp_dir().join("coplan-secret.txt");
    std::fs::write(&secret, "secret-token-1234 ".repeat(20_000)).expect("secret");
    let addr = start(ServerConfig {
        tts: Tts::EspeakNg,
        ..config()
    });
    for text in [
        format!("-f{}", secret.display()),
        format!("-qxf {}", secret.display()),
        format!("-f {}", secret.display()),
        "--stdout -w /tmp/coplan-owned.wav hello".to_string(),
    ] {
        let (c, head, b) = request(
            &addr,
            "POST",
            "/api/speech/synthesize",
            Some(TOKEN),
            &json!({"text": text}).to_string(),
        );
        assert_eq!(c, 200, "{text}: {b}");
        assert!(head.contains("content-type: audio/wav"), "{head}");
        assert!(b.starts_with("RIFF"), "{text}: not a WAV");
        // The words themselves take a few seconds at most: reading the 380 kB file would take
        // many minutes of audio.
        assert!(b.len() < 2_000_000, "{text}: {} bytes", b.len());
        assert!(!b.contains("secret-token"), "{text}");
    }
    assert!(!std::path::Path::new("/tmp/coplan-owned.wav").exists());
}

#[test]
fn a_failed_transcription_leaks_no_path_pid_or_child_output() {
    let _shared = shared();
    let addr = start(ServerConfig {
        stt: Stt::PocketSphinx {
            vocabulary: Vec::new(),
        },
        ..config()
    });
    let (c, _, b) = request(
        &addr,
        "POST",
        "/api/speech/transcribe",
        Some(TOKEN),
        "this is not audio at all",
    );
    // Refused before any program sees it (issue 35, row 11).
    assert_eq!(c, 400, "{b}");
    let e = json_of(&b)["error"].as_str().expect("msg").to_string();
    assert!(
        !e.contains("/tmp") && !e.contains("coplan-stt") && !e.contains("FAIL"),
        "{e}"
    );
    assert!(!e.contains(&std::process::id().to_string()), "{e}");
}

// ---- Second pass (issue 35): bounded requests, the token, HTTP to the letter. One test per row
// of the issue's table, named after it.

/// A WAV file: a `fmt ` chunk saying `format`, `channels`, `rate` and `bits`, and a `data` chunk
/// of `data` bytes (zeros) whose declared size is `declared` (`None`: the real size).
fn wav_with(
    format: u16,
    channels: u16,
    rate: u32,
    bits: u16,
    data: usize,
    declared: Option<u32>,
) -> Vec<u8> {
    let block = channels * bits / 8;
    let mut w = Vec::with_capacity(44 + data);
    w.extend_from_slice(b"RIFF");
    w.extend_from_slice(&((36 + data) as u32).to_le_bytes());
    w.extend_from_slice(b"WAVEfmt ");
    w.extend_from_slice(&16u32.to_le_bytes());
    w.extend_from_slice(&format.to_le_bytes());
    w.extend_from_slice(&channels.to_le_bytes());
    w.extend_from_slice(&rate.to_le_bytes());
    w.extend_from_slice(&(rate * u32::from(block)).to_le_bytes());
    w.extend_from_slice(&block.to_le_bytes());
    w.extend_from_slice(&bits.to_le_bytes());
    w.extend_from_slice(b"data");
    w.extend_from_slice(&declared.unwrap_or(data as u32).to_le_bytes());
    w.resize(44 + data, 0);
    w
}

fn post_bytes(addr: &str, path: &str, body: &[u8]) -> (u16, String, Value) {
    let mut s = TcpStream::connect(addr).expect("connect");
    s.set_read_timeout(Some(Duration::from_secs(30)))
        .expect("timeout");
    s.write_all(
        format!(
            "POST {path} HTTP/1.1\r\nHost: {addr}\r\nAuthorization: Bearer {TOKEN}\r\nContent-Type: audio/wav\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
            body.len()
        )
        .as_bytes(),
    )
    .expect("send");
    s.write_all(body).expect("send body");
    let mut out = Vec::new();
    let _ = s.read_to_end(&mut out);
    let text = String::from_utf8_lossy(&out).to_string();
    let (head, body) = text.split_once("\r\n\r\n").unwrap_or((&text, ""));
    let status = head
        .split_whitespace()
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or(0);
    (status, head.to_lowercase(), json_of(body))
}

/// The processes whose parent is this test process and whose name is `name`.
fn children(name: &str) -> usize {
    let me = std::process::id().to_string();
    let Ok(dir) = std::fs::read_dir("/proc") else {
        return 0;
    };
    dir.filter_map(|e| e.ok())
        .filter_map(|e| std::fs::read_to_string(e.path().join("stat")).ok())
        .filter(|stat| {
            // pid (comm) state ppid …
            let Some((comm, rest)) = stat.split_once(") ") else {
                return false;
            };
            let comm = comm.split_once(" (").map_or("", |c| c.1);
            let ppid = rest.split_whitespace().nth(1).unwrap_or("");
            // A zombie is already dead: its time and memory are released.
            !rest.starts_with('Z') && ppid == me && name.starts_with(comm)
        })
        .count()
}

/// Resident memory of this process (the server runs in it), bytes.
fn rss() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("VmRSS:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
        })
        .map_or(0, |kb| kb * 1024)
}

/// A temp folder of this test's own (the machine's is shared).
fn own_temp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("coplan-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp folder");
    d
}

/// Bytes under the server's speech folders in `temp`.
fn speech_temp_bytes(temp: &std::path::Path) -> u64 {
    fn size(p: &std::path::Path) -> u64 {
        match std::fs::symlink_metadata(p) {
            Ok(m) if m.is_dir() => std::fs::read_dir(p)
                .map(|d| d.filter_map(|e| e.ok()).map(|e| size(&e.path())).sum())
                .unwrap_or(0),
            Ok(m) => m.len(),
            Err(_) => 0,
        }
    }
    std::fs::read_dir(temp)
        .map(|d| {
            d.filter_map(|e| e.ok())
                .filter(|e| e.file_name().to_string_lossy().starts_with("coplan-stt-"))
                .map(|e| size(&e.path()))
                .sum()
        })
        .unwrap_or(0)
}

fn pocketsphinx() -> ServerConfig {
    ServerConfig {
        stt: Stt::PocketSphinx {
            vocabulary: Vec::new(),
        },
        ..config()
    }
}

#[test]
fn row1_audio_whose_header_claims_hours_is_refused_before_any_work() {
    let _shared = shared();
    let addr = start(pocketsphinx());
    // 1 MiB of samples at 8 Hz: 36 hours by its header.
    let t0 = Instant::now();
    let (c, head, r) = post_bytes(
        &addr,
        "/api/speech/transcribe",
        &wav_with(1, 1, 8, 16, 1 << 20, None),
    );
    assert_eq!(c, 422, "{r}");
    assert!(t0.elapsed() < Duration::from_secs(3), "{:?}", t0.elapsed());
    let e = r["error"].as_str().expect("message");
    assert!(e.contains("sample rate") && e.contains("8 Hz"), "{e}");
    assert!(head.contains("x-content-type-options: nosniff"), "{head}");
    // 16 s at 16 kHz: over the duration cap.
    let (c, _, r) = post_bytes(
        &addr,
        "/api/speech/transcribe",
        &wav_with(1, 1, 16_000, 16, 16 * 32_000, None),
    );
    assert_eq!(c, 422, "{r}");
    assert!(
        r["error"].as_str().expect("message").contains("15 s"),
        "{r}"
    );
    // Nothing was started or stored for either.
    assert_eq!(children("sox") + children("pocketsphinx_continuous"), 0);
}

/// A fake OpenAI-compatible speech endpoint that answers each request after `delay`.
fn slow_speech_endpoint(delay: Duration) -> String {
    let l = TcpListener::bind("127.0.0.1:0").expect("bind");
    let base = format!("http://{}/v1", l.local_addr().expect("addr"));
    std::thread::spawn(move || {
        for stream in l.incoming() {
            let Ok(mut stream) = stream else { return };
            std::thread::spawn(move || {
                let mut buf = [0u8; 4096];
                let _ = stream.read(&mut buf);
                std::thread::sleep(delay);
                let w = wav_with(1, 1, 16_000, 16, 3200, None);
                let _ = write!(stream, "HTTP/1.1 200 OK\r\nContent-Type: audio/wav\r\nContent-Length: {}\r\nConnection: close\r\n\r\n", w.len());
                let _ = stream.write_all(&w);
            });
        }
    });
    base
}

#[test]
fn row2_speech_beyond_the_concurrency_limit_gets_429_with_retry_after() {
    let _shared = shared();
    let base = slow_speech_endpoint(Duration::from_millis(1500));
    let addr = start(ServerConfig {
        tts: Tts::OpenAi(coplan_server::speech::AudioApi {
            base_url: base,
            model: "tts-1".into(),
            api_key: None,
            voice: "alloy".into(),
        }),
        ..config()
    });
    let (_, cfg) = get(&addr, "/api/config");
    let limit = cfg["limits"]["speech_jobs"].as_u64().unwrap_or(2) as usize;
    let handles: Vec<_> = (0..limit + 3)
        .map(|_| {
            let addr = addr.clone();
            std::thread::spawn(move || {
                request(
                    &addr,
                    "POST",
                    "/api/speech/synthesize",
                    Some(TOKEN),
                    r#"{"text": "hello"}"#,
                )
            })
        })
        .collect();
    let out: Vec<(u16, String, String)> = handles
        .into_iter()
        .map(|h| h.join().expect("client"))
        .collect();
    let ok = out.iter().filter(|o| o.0 == 200).count();
    let busy: Vec<_> = out.iter().filter(|o| o.0 == 429).collect();
    assert_eq!(ok, limit, "{out:?}");
    assert_eq!(busy.len(), 3, "{out:?}");
    for (_, head, b) in busy {
        assert!(head.contains("retry-after: "), "{head}");
        assert!(
            json_of(b)["error"]
                .as_str()
                .expect("msg")
                .contains("at once"),
            "{b}"
        );
    }
}

#[test]
#[ignore = "needs espeak-ng: scripts/test installs it"]
fn row2_forty_concurrent_syntheses_are_bounded_and_none_outlives_its_request() {
    let _alone = EXCLUSIVE.write().unwrap_or_else(|e| e.into_inner());
    assert!(
        have("espeak-ng"),
        "espeak-ng is not installed (scripts/test installs it)"
    );
    let addr = start(ServerConfig {
        tts: Tts::EspeakNg,
        request_timeout: Duration::from_secs(2),
        ..config()
    });
    let (_, cfg) = get(&addr, "/api/config");
    let limit = cfg["limits"]["speech_jobs"].as_u64().unwrap_or(2) as usize;
    let text = "Can I fly through the net on the left of the blue box? ".repeat(40);
    let body = json!({ "text": &text[..2000] }).to_string();
    let before = threads();
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let (most_children, most_threads) = {
        let done = stop.clone();
        let watcher = std::thread::spawn(move || {
            let (mut c, mut t) = (0, 0);
            while !done.load(std::sync::atomic::Ordering::Relaxed) {
                c = c.max(children("espeak-ng"));
                t = t.max(threads());
                std::thread::sleep(Duration::from_millis(10));
            }
            (c, t)
        });
        let clients: Vec<_> = (0..40)
            .map(|_| {
                let (addr, body) = (addr.clone(), body.clone());
                std::thread::spawn(move || {
                    request(&addr, "POST", "/api/speech/synthesize", Some(TOKEN), &body).0
                })
            })
            .collect();
        let codes: Vec<u16> = clients
            .into_iter()
            .map(|h| h.join().expect("client"))
            .collect();
        assert!(
            codes.iter().all(|c| [200, 408, 429].contains(c)),
            "{codes:?}"
        );
        assert!(codes.contains(&429), "{codes:?}");
        stop.store(true, std::sync::atomic::Ordering::Relaxed);
        watcher.join().expect("watcher")
    };
    assert!(
        most_children <= limit,
        "{most_children} espeak-ng at once, limit {limit}"
    );
    // The 40 client threads and the watcher are this test's own; the server adds at most one
    // blocking thread per speech job and a few of its own.
    assert!(
        most_threads <= before + 41 + limit + 4,
        "{before} threads before, {most_threads} at most"
    );
    // Every request is over (answered, timed out or refused): no espeak-ng is left running.
    let t0 = Instant::now();
    while children("espeak-ng") > 0 {
        assert!(
            t0.elapsed() < Duration::from_secs(2),
            "espeak-ng left running after its request ended"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// `seconds` of seeded white noise at 16 kHz, as a WAV: PocketSphinx takes a few seconds on it.
fn noise_wav(seconds: usize) -> Vec<u8> {
    let mut x: u32 = 12_345;
    let mut w = wav_with(1, 1, 16_000, 16, seconds * 32_000, None);
    for k in (44..w.len()).step_by(2) {
        x = x.wrapping_mul(1_103_515_245).wrapping_add(12_345);
        let v = ((x >> 16) as i16) / 4;
        w[k..k + 2].copy_from_slice(&v.to_le_bytes());
    }
    w
}

/// Starts a transcription of `wav` and returns its connection once PocketSphinx runs.
fn transcription_running(addr: &str, wav: &[u8]) -> TcpStream {
    let mut s = TcpStream::connect(addr).expect("connect");
    write!(s, "POST /api/speech/transcribe HTTP/1.1\r\nHost: {addr}\r\nAuthorization: Bearer {TOKEN}\r\nContent-Length: {}\r\n\r\n", wav.len()).expect("send");
    s.write_all(wav).expect("body");
    let t0 = Instant::now();
    while children("pocketsphinx_continuous") == 0 {
        assert!(
            t0.elapsed() < Duration::from_secs(5),
            "PocketSphinx never started"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    s
}

fn gone_within(name: &str, limit: Duration, what: &str) {
    let t0 = Instant::now();
    while children(name) > 0 {
        assert!(t0.elapsed() < limit, "{name} kept running after {what}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
#[ignore = "needs pocketsphinx: scripts/test installs it"]
fn row2_a_transcription_stops_when_its_client_leaves_or_its_time_is_up() {
    let _alone = EXCLUSIVE.write().unwrap_or_else(|e| e.into_inner());
    assert!(
        have("pocketsphinx_continuous"),
        "pocketsphinx is not installed (scripts/test installs it)"
    );
    let temp = own_temp("row2");
    // Short enough that PocketSphinx is still reading 14 s of noise when it ends, even on an
    // idle machine (at 1 s the transcription sometimes finished first, with a 200).
    let addr = start(ServerConfig {
        request_timeout: Duration::from_millis(300),
        temp_dir: temp.clone(),
        ..pocketsphinx()
    });
    let wav = noise_wav(14);
    // The client goes away: its PocketSphinx is killed and its files removed.
    let s = transcription_running(&addr, &wav);
    drop(s);
    gone_within(
        "pocketsphinx_continuous",
        Duration::from_secs(1),
        "its client left",
    );
    // The request times out (408): the same.
    let mut s = transcription_running(&addr, &wav);
    s.set_read_timeout(Some(Duration::from_secs(5)))
        .expect("timeout");
    let mut head = [0u8; 12];
    s.read_exact(&mut head).expect("an answer");
    assert_eq!(&head, b"HTTP/1.1 408");
    gone_within(
        "pocketsphinx_continuous",
        Duration::from_millis(500),
        "its request timed out",
    );
    let t0 = Instant::now();
    while speech_temp_bytes(&temp) > 0 {
        assert!(
            t0.elapsed() < Duration::from_secs(1),
            "the recording's folder is left"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn ticket(addr: &str) -> String {
    post(addr, "/api/tickets", json!({})).1["ticket"]
        .as_str()
        .expect("ticket")
        .to_string()
}

/// An open WebSocket (after the 101), as a raw stream.
fn open_socket(addr: &str, path: &str) -> TcpStream {
    let mut s = TcpStream::connect(addr).expect("connect");
    s.set_read_timeout(Some(Duration::from_secs(5)))
        .expect("timeout");
    write!(s, "GET {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: Upgrade\r\nUpgrade: websocket\r\nSec-WebSocket-Version: 13\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n\r\n").expect("send");
    let mut head = Vec::new();
    let mut b = [0u8; 1];
    while !head.ends_with(b"\r\n\r\n") {
        assert_eq!(
            s.read(&mut b).expect("the handshake"),
            1,
            "closed during the handshake"
        );
        head.push(b[0]);
    }
    let head = String::from_utf8_lossy(&head);
    assert!(head.starts_with("HTTP/1.1 101"), "{head}");
    s
}

/// Sends a text message of `fragments` frames of `each` bytes (masked, as a client must);
/// returns how many payload bytes went out before the server closed the connection.
fn send_huge_message(mut s: TcpStream, fragments: usize, each: usize) -> usize {
    s.set_write_timeout(Some(Duration::from_secs(5)))
        .expect("timeout");
    let chunk = vec![b'a'; 64 * 1024];
    let mut sent = 0;
    for k in 0..fragments {
        let opcode: u8 = if k == 0 { 0x1 } else { 0x0 };
        let fin: u8 = if k + 1 == fragments { 0x80 } else { 0 };
        let mut h = vec![fin | opcode, 0x80 | 127];
        h.extend_from_slice(&(each as u64).to_be_bytes());
        h.extend_from_slice(&[0, 0, 0, 0]); // the mask key: payload sent as is
        if s.write_all(&h).is_err() {
            return sent;
        }
        let mut left = each;
        while left > 0 {
            let n = left.min(chunk.len());
            if s.write_all(&chunk[..n]).is_err() {
                return sent;
            }
            sent += n;
            left -= n;
        }
    }
    sent
}

#[test]
fn row3_websocket_messages_are_capped_and_sockets_are_counted() {
    let _alone = EXCLUSIVE.write().unwrap_or_else(|e| e.into_inner());
    let addr = start(config());
    let id = mission(&addr);
    let path = |t: &str| format!("/api/missions/{id}/ws?ticket={t}");
    let before = rss();
    let watchers: Vec<_> = (0..4)
        .map(|_| {
            let s = open_socket(&addr, &path(&ticket(&addr)));
            std::thread::spawn(move || send_huge_message(s, 4, 15 << 20))
        })
        .collect();
    for w in watchers {
        let sent = w.join().expect("watcher");
        assert!(
            sent < 15 << 20,
            "the server read {sent} bytes of one message"
        );
    }
    let grown = rss().saturating_sub(before);
    assert!(
        grown < 32 << 20,
        "resident memory grew by {} MiB",
        grown >> 20
    );
    // At most `limits.websockets` sockets at once: the next one is refused until one closes.
    let (_, cfg) = get(&addr, "/api/config");
    let cap = cfg["limits"]["websockets"].as_u64().expect("websockets") as usize;
    let open: Vec<TcpStream> = (0..cap)
        .map(|_| open_socket(&addr, &path(&ticket(&addr))))
        .collect();
    let t = ticket(&addr);
    let (c, head, b) = raw(&addr, &format!("GET {} HTTP/1.1\r\nHost: {addr}\r\nConnection: Upgrade\r\nUpgrade: websocket\r\nSec-WebSocket-Version: 13\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n\r\n", path(&t)));
    assert_eq!(c, 429, "{b}");
    assert!(head.contains("retry-after: "), "{head}");
    drop(open);
    let t0 = Instant::now();
    loop {
        let t = ticket(&addr);
        if upgrade_status(&addr, &path(&t), "") == 101 {
            break;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(5),
            "closed sockets are not counted off"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn row4_a_token_file_that_is_a_symlink_or_not_a_file_is_refused() {
    let dir = std::env::temp_dir().join(format!("coplan-token-row4-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let victim = dir.join("victim.txt");
    std::fs::write(&victim, "the victim's own data\n").expect("victim");
    let link = dir.join("token");
    std::os::unix::fs::symlink(&victim, &link).expect("symlink");
    let e = coplan_server::token_file::write(&link, "new-token").expect_err("a symlink is refused");
    assert!(e.to_string().contains(&link.display().to_string()), "{e}");
    assert!(e.to_string().contains("symbolic link"), "{e}");
    assert_eq!(
        std::fs::read_to_string(&victim).expect("victim"),
        "the victim's own data\n"
    );
    use std::os::unix::fs::PermissionsExt;
    let mode = std::fs::metadata(&victim)
        .expect("meta")
        .permissions()
        .mode()
        & 0o777;
    assert_ne!(mode, 0o600, "the victim's mode is untouched");
    // A folder (or any other non-file) is refused too.
    let e = coplan_server::token_file::write(&dir, "new-token").expect_err("a folder is refused");
    assert!(e.to_string().contains("not a regular file"), "{e}");
    // A dangling link is refused as well: nothing is created where it points.
    let dangling = dir.join("dangling");
    std::os::unix::fs::symlink(dir.join("planted"), &dangling).expect("symlink");
    assert!(coplan_server::token_file::write(&dangling, "new-token").is_err());
    assert!(!dir.join("planted").exists());
    std::fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn row5_a_descriptor_on_the_old_token_file_never_sees_the_new_token() {
    use std::os::unix::fs::PermissionsExt;
    let dir = std::env::temp_dir().join(format!("coplan-token-row5-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let path = dir.join("token");
    std::fs::write(&path, "old-token\n").expect("old");
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o644)).expect("mode");
    let mut held = std::fs::File::open(&path).expect("a reader opens the old file");
    coplan_server::token_file::write(&path, "new-token").expect("written");
    let mut seen = String::new();
    held.read_to_string(&mut seen).expect("read");
    assert_eq!(seen, "old-token\n", "the old descriptor reads the old file");
    assert_eq!(std::fs::read_to_string(&path).expect("new"), "new-token\n");
    let mode = std::fs::metadata(&path).expect("meta").permissions().mode() & 0o777;
    assert_eq!(mode, 0o600);
    // No temporary file is left beside it.
    let left: Vec<_> = std::fs::read_dir(&dir).expect("dir").collect();
    assert_eq!(left.len(), 1, "{left:?}");
    std::fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn row6_a_ticket_opens_a_websocket_route_and_nothing_else() {
    let _shared = shared();
    let addr = start(config());
    let id = mission(&addr);
    for path in ["/api/scene", "/api/config", &format!("/api/missions/{id}")] {
        let t = ticket(&addr);
        let (c, _, b) = raw(&addr, &format!("GET {path}?ticket={t} HTTP/1.1\r\nHost: {addr}\r\nConnection: Upgrade\r\nUpgrade: websocket\r\nSec-WebSocket-Version: 13\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n\r\n"));
        assert_eq!(c, 401, "{path}: {b}");
        assert!(!b.contains("medicine") && !b.contains("arena"), "{b}");
    }
    // A ticket still opens the mission's stream.
    let t = ticket(&addr);
    assert_eq!(
        upgrade_status(&addr, &format!("/api/missions/{id}/ws?ticket={t}"), ""),
        101
    );
}

#[test]
fn row8_two_host_headers_get_400() {
    let _shared = shared();
    let addr = start(config());
    let (c, head, b) = raw(&addr, &format!("GET /api/config HTTP/1.1\r\nHost: {addr}\r\nHost: other.example\r\nAuthorization: Bearer {TOKEN}\r\nConnection: close\r\n\r\n"));
    assert_eq!(c, 400, "{b}");
    assert!(
        json_of(&b)["error"].as_str().expect("msg").contains("Host"),
        "{b}"
    );
    assert!(head.contains("x-frame-options: deny"), "{head}");
    let (c, _, b) = raw(&addr, &format!("GET /api/config HTTP/1.1\r\nAuthorization: Bearer {TOKEN}\r\nConnection: close\r\n\r\n"));
    assert_eq!(c, 400, "no Host at all: {b}");
}

#[test]
fn row9_an_absolute_form_target_for_another_host_gets_421() {
    let _shared = shared();
    let addr = start(config());
    let port = addr.rsplit(':').next().expect("port");
    let (c, head, b) = raw(&addr, &format!("GET http://other.example:{port}/api/config HTTP/1.1\r\nHost: {addr}\r\nAuthorization: Bearer {TOKEN}\r\nConnection: close\r\n\r\n"));
    assert_eq!(c, 421, "{b}");
    assert!(head.contains("content-security-policy: "), "{head}");
    // The target's own authority governs, whatever the Host says.
    let (c, _, b) = raw(&addr, &format!("GET http://{addr}/api/config HTTP/1.1\r\nHost: {addr}\r\nAuthorization: Bearer {TOKEN}\r\nConnection: close\r\n\r\n"));
    assert_eq!(c, 200, "{b}");
}

#[test]
#[ignore = "needs espeak-ng: scripts/test installs it"]
fn row10_synthesised_wavs_have_true_riff_and_data_sizes() {
    let _shared = shared();
    assert!(
        have("espeak-ng"),
        "espeak-ng is not installed (scripts/test installs it)"
    );
    let addr = start(ServerConfig {
        tts: Tts::EspeakNg,
        ..config()
    });
    let (c, _, _) = request(
        &addr,
        "POST",
        "/api/speech/synthesize",
        Some(TOKEN),
        r#"{"text": "Can I fly through the net?"}"#,
    );
    assert_eq!(c, 200);
    // The body, as bytes.
    let mut s = TcpStream::connect(&addr).expect("connect");
    let body = r#"{"text": "Can I fly through the net?"}"#;
    write!(s, "POST /api/speech/synthesize HTTP/1.1\r\nHost: {addr}\r\nAuthorization: Bearer {TOKEN}\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}", body.len()).expect("send");
    let mut out = Vec::new();
    s.read_to_end(&mut out).expect("read");
    let at = out.windows(4).position(|w| w == b"\r\n\r\n").expect("head") + 4;
    let head = String::from_utf8_lossy(&out[..at]).to_lowercase();
    assert!(!head.contains("transfer-encoding: chunked"), "{head}");
    let wav = &out[at..];
    let u32_at =
        |k: usize| u32::from_le_bytes([wav[k], wav[k + 1], wav[k + 2], wav[k + 3]]) as usize;
    assert_eq!(&wav[..4], b"RIFF");
    assert_eq!(u32_at(4), wav.len() - 8, "RIFF size");
    let data = wav
        .windows(4)
        .position(|w| w == b"data")
        .expect("a data chunk");
    assert_eq!(u32_at(data + 4), wav.len() - data - 8, "data size");
    let rate = u32_at(24);
    let block = u16::from_le_bytes([wav[32], wav[33]]) as usize;
    let seconds = u32_at(data + 4) as f64 / (rate * block) as f64;
    assert!((0.5..10.0).contains(&seconds), "{seconds} s");
}

#[test]
fn row11_a_malformed_upload_gets_a_4xx_naming_the_problem() {
    let _shared = shared();
    let addr = start(pocketsphinx());
    let mut truncated = wav_with(1, 1, 16_000, 16, 100, None);
    truncated.truncate(30);
    let cases: [(Vec<u8>, u16, &str); 5] = [
        (b"this is not audio at all".to_vec(), 400, "RIFF"),
        (truncated, 400, "fmt"),
        (wav_with(85, 1, 16_000, 16, 3200, None), 422, "format"),
        (wav_with(1, 3, 16_000, 16, 3200, None), 422, "channels"),
        (wav_with(1, 1, 16_000, 12, 3200, None), 422, "bits"),
    ];
    for (body, want, names) in cases {
        let (c, head, r) = post_bytes(&addr, "/api/speech/transcribe", &body);
        assert_eq!(c, want, "{names}: {r}");
        assert!(head.contains("content-type: application/json"), "{head}");
        let e = r["error"].as_str().expect("message");
        assert!(e.contains(names), "{names}: {e}");
        assert!(!e.contains("/tmp") && !e.contains("sox"), "{e}");
    }
}

#[test]
fn requests_the_server_cannot_parse_get_json_errors_with_the_security_headers() {
    let _shared = shared();
    let addr = start(config());
    for bad in [
        "GARBAGE\r\n\r\n".to_string(),
        format!("GET /api/config HTTP/1.1\r\nHost: {addr}\r\nNo colon here\r\n\r\n"),
        format!(
            "GET /{} HTTP/1.1\r\nHost: {addr}\r\n\r\n",
            "a".repeat(70_000)
        ),
        format!(
            "GET / HTTP/1.1\r\nHost: {addr}\r\nX-Big: {}\r\n\r\n",
            "b".repeat(500_000)
        ),
    ] {
        let (c, head, b) = raw(&addr, &bad);
        assert!((400..500).contains(&c), "{c}: {head}");
        assert!(head.contains("x-frame-options: deny"), "{head}");
        assert!(
            head.contains("content-security-policy: default-src 'none'"),
            "{head}"
        );
        assert!(head.contains("x-content-type-options: nosniff"), "{head}");
        assert!(head.contains("referrer-policy: no-referrer"), "{head}");
        assert!(json_of(&b)["error"].is_string(), "{head} {b}");
    }
}

/// What the soak test saw at most while it ran.
#[derive(Debug, Default, Clone, Copy)]
struct Peaks {
    rss: u64,
    temp: u64,
    children: usize,
    server_threads: usize,
}

/// Runs one legitimate mission to its plan (the paper's command, the black box, not through the
/// net), counting its requests; returns its final status.
fn legit_mission(addr: &str, requests: &std::sync::atomic::AtomicUsize) -> String {
    use std::sync::atomic::Ordering::Relaxed;
    let (c, r) = post(addr, "/api/missions", json!({"instruction": CMD}));
    requests.fetch_add(1, Relaxed);
    assert_eq!(c, 200, "a legitimate mission was refused: {r}");
    let id = r["id"].as_u64().expect("id");
    let t0 = Instant::now();
    loop {
        let (_, s) = get(addr, &format!("/api/missions/{id}"));
        requests.fetch_add(1, Relaxed);
        match s["status"].as_str().unwrap_or("") {
            "asking" => {
                let text = if s["question"]["topic"]["kind"] == "target" {
                    "the black one"
                } else {
                    "no"
                };
                let qid = s["question"]["id"].clone();
                let path = format!("/api/missions/{id}/answer");
                post(addr, &path, json!({"text": text, "question_id": qid}));
                requests.fetch_add(1, Relaxed);
            }
            "planning" => {}
            other => return other.to_string(),
        }
        assert!(
            t0.elapsed() < Duration::from_secs(30),
            "mission {id} stuck: {s}"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// POSTs `body` and returns the status, reading the reply away without keeping it (so the
/// soak's clients, which share the server's process, hold next to no memory).
fn status_only(addr: &str, path: &str, body: &str) -> u16 {
    let mut s = TcpStream::connect(addr).expect("connect");
    s.set_read_timeout(Some(Duration::from_secs(15)))
        .expect("timeout");
    write!(s, "POST {path} HTTP/1.1\r\nHost: {addr}\r\nAuthorization: Bearer {TOKEN}\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}", body.len()).expect("send");
    let mut head = [0u8; 12];
    if s.read_exact(&mut head).is_err() {
        return 0;
    }
    let _ = std::io::copy(&mut s, &mut std::io::sink());
    String::from_utf8_lossy(&head[9..12]).parse().unwrap_or(0)
}

/// One abusive request of the issue-35 table (by `k`), as an attacker with the token would send
/// it; returns how many requests it took. Each checks the answer it must get.
fn abuse(k: usize, addr: &str, noise: &[u8]) -> usize {
    let port = addr.rsplit(':').next().expect("port");
    let long = "Can I fly through the net on the left of the blue box? ".repeat(40);
    match k % 9 {
        // Row 1: 36 hours by its header.
        0 => {
            let (c, _, r) = post_bytes(
                addr,
                "/api/speech/transcribe",
                &wav_with(1, 1, 8, 16, 1 << 20, None),
            );
            assert_eq!(c, 422, "{r}");
            1
        }
        // Rows 2 and 10: 2000 characters of speech.
        1 => {
            let body = json!({ "text": &long[..2000] }).to_string();
            let c = status_only(addr, "/api/speech/synthesize", &body);
            assert!(c == 200 || c == 429, "{c}");
            1
        }
        // Row 2: a 10 s transcription whose client leaves after 300 ms.
        2 => {
            let mut s = TcpStream::connect(addr).expect("connect");
            let _ = write!(s, "POST /api/speech/transcribe HTTP/1.1\r\nHost: {addr}\r\nAuthorization: Bearer {TOKEN}\r\nContent-Length: {}\r\n\r\n", noise.len());
            let _ = s.write_all(noise);
            std::thread::sleep(Duration::from_millis(300));
            1
        }
        // Row 3: a 15 MiB frame on a watcher's socket.
        3 => match post(addr, "/api/missions", json!({"instruction": CMD})) {
            (200, r) => {
                let id = r["id"].as_u64().expect("id");
                let t = ticket(addr);
                let (c, _, _) = raw(addr, &format!("GET /api/missions/{id}/ws?ticket=forged HTTP/1.1\r\nHost: {addr}\r\nConnection: Upgrade\r\nUpgrade: websocket\r\nSec-WebSocket-Version: 13\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n\r\n"));
                assert_eq!(c, 401);
                let sent = send_huge_message(
                    open_socket(addr, &format!("/api/missions/{id}/ws?ticket={t}")),
                    1,
                    15 << 20,
                );
                assert!(sent < 15 << 20, "{sent}");
                5
            }
            (c, r) => panic!("{c}: {r}"),
        },
        // Row 6: a ticket on a route that is not a WebSocket's.
        4 => {
            let t = ticket(addr);
            let (c, _, _) = raw(addr, &format!("GET /api/scene?ticket={t} HTTP/1.1\r\nHost: {addr}\r\nConnection: Upgrade\r\nUpgrade: websocket\r\nSec-WebSocket-Version: 13\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n\r\n"));
            assert_eq!(c, 401);
            2
        }
        // Row 8: two Host headers.
        5 => {
            let (c, _, _) = raw(addr, &format!("GET /api/config HTTP/1.1\r\nHost: {addr}\r\nHost: other.example\r\nAuthorization: Bearer {TOKEN}\r\nConnection: close\r\n\r\n"));
            assert_eq!(c, 400);
            1
        }
        // Row 9: an absolute-form target for another host.
        6 => {
            let (c, _, _) = raw(addr, &format!("GET http://other.example:{port}/api/config HTTP/1.1\r\nHost: {addr}\r\nAuthorization: Bearer {TOKEN}\r\nConnection: close\r\n\r\n"));
            assert_eq!(c, 421);
            1
        }
        // Row 11: a malformed upload.
        7 => {
            let (c, _, _) = post_bytes(
                addr,
                "/api/speech/transcribe",
                b"RIFF\x10\x00\x00\x00WAVEjunkjunk",
            );
            assert_eq!(c, 400);
            1
        }
        // A request the server cannot parse.
        _ => {
            let (c, head, _) = raw(addr, "GARBAGE\r\n\r\n");
            assert_eq!(c, 400);
            assert!(head.contains("x-frame-options: deny"), "{head}");
            1
        }
    }
}

/// The issue's soak test: for at most 60 s and 2000 requests, legitimate missions mixed with
/// every abusive request of the table (and a burst of 40 syntheses), while a sampler checks the
/// ceilings: resident memory at most 64 MiB above the idle server's; the temp folder at most the
/// per-transcription cap times the speech-job limit; child processes at most that limit; the
/// server's threads at most the idle server's (the session pool, the runtime, the timer) plus
/// one blocking thread per speech job plus [`SOAK_THREAD_SLACK`]. Every legitimate mission
/// must complete with a plan.
#[test]
#[ignore = "needs espeak-ng and pocketsphinx: scripts/test installs them"]
fn soak_abuse_mixed_with_missions() {
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering::Relaxed};
    use std::sync::Arc;
    let _alone = EXCLUSIVE.write().unwrap_or_else(|e| e.into_inner());
    for tool in ["espeak-ng", "pocketsphinx_continuous"] {
        assert!(
            have(tool),
            "{tool} is not installed (scripts/test installs espeak-ng and pocketsphinx)"
        );
    }
    let temp = own_temp("soak");
    let addr = start(ServerConfig {
        tts: Tts::EspeakNg,
        temp_dir: temp.clone(),
        ..pocketsphinx()
    });
    let (_, cfg) = get(&addr, "/api/config");
    let jobs = cfg["limits"]["speech_jobs"].as_u64().expect("speech_jobs") as usize;
    let per_upload = cfg["limits"]["speech_temp_bytes"]
        .as_u64()
        .expect("temp cap");
    let requests = Arc::new(AtomicUsize::new(1));
    // The idle server, warmed up by one mission.
    assert_eq!(legit_mission(&addr, &requests), "done");
    std::thread::sleep(Duration::from_millis(300));
    let (idle_rss, idle_threads) = (rss(), threads());
    let clients = Arc::new(AtomicUsize::new(0));
    let stop = Arc::new(AtomicBool::new(false));
    let sampler = {
        let (stop, clients, temp) = (stop.clone(), clients.clone(), temp.clone());
        std::thread::spawn(move || {
            let mut p = Peaks::default();
            while !stop.load(Relaxed) {
                p.rss = p.rss.max(rss());
                p.temp = p.temp.max(speech_temp_bytes(&temp));
                p.children = p
                    .children
                    .max(children("espeak-ng") + children("pocketsphinx_continuous"));
                // This sampler and the clients alive are the test's own threads.
                let server = threads().saturating_sub(clients.load(Relaxed) + 1);
                p.server_threads = p.server_threads.max(server);
                std::thread::sleep(Duration::from_millis(20));
            }
            p
        })
    };
    let noise = Arc::new(noise_wav(10));
    let t0 = Instant::now();
    let spawn = |f: Box<dyn FnOnce() + Send>| {
        let clients = clients.clone();
        clients.fetch_add(1, Relaxed);
        std::thread::spawn(move || {
            f();
            clients.fetch_sub(1, Relaxed);
        })
    };
    // The burst of row 2: 40 syntheses of 2000 characters at once.
    let burst: Vec<_> = (0..40)
        .map(|_| {
            let (addr, requests) = (addr.clone(), requests.clone());
            spawn(Box::new(move || {
                requests.fetch_add(abuse(1, &addr, &[]), Relaxed);
            }))
        })
        .collect();
    // Six clients: each round a legitimate mission, then the next abusive request.
    let done = Arc::new(AtomicUsize::new(0));
    let workers: Vec<_> = (0..6)
        .map(|w| {
            let (addr, requests, noise, done) =
                (addr.clone(), requests.clone(), noise.clone(), done.clone());
            spawn(Box::new(move || {
                let mut k = w;
                while t0.elapsed() < Duration::from_secs(40) && requests.load(Relaxed) < 1800 {
                    assert_eq!(legit_mission(&addr, &requests), "done");
                    done.fetch_add(1, Relaxed);
                    requests.fetch_add(abuse(k, &addr, &noise), Relaxed);
                    k += 1;
                }
            }))
        })
        .collect();
    for h in burst.into_iter().chain(workers) {
        h.join().expect("a client failed");
    }
    stop.store(true, Relaxed);
    let p = sampler.join().expect("sampler");
    let took = t0.elapsed();
    let n = requests.load(Relaxed);
    eprintln!(
        "soak: {n} requests in {:.1} s, {} legitimate missions done; idle {} MiB and {idle_threads} threads; peaks: +{} MiB resident, {} temp bytes (cap {}), {} children (cap {jobs}), {} server threads",
        took.as_secs_f64(),
        done.load(Relaxed),
        idle_rss >> 20,
        p.rss.saturating_sub(idle_rss) >> 20,
        p.temp,
        per_upload * jobs as u64,
        p.children,
        p.server_threads,
    );
    assert!(
        took < Duration::from_secs(60) && n <= 2000,
        "{n} requests in {took:?}"
    );
    assert!(done.load(Relaxed) >= 6, "every client completed missions");
    assert!(
        p.rss <= idle_rss + (64 << 20),
        "resident memory {} MiB over idle",
        (p.rss - idle_rss) >> 20
    );
    assert!(p.temp <= per_upload * jobs as u64, "{} temp bytes", p.temp);
    assert!(p.children <= jobs, "{} children at once", p.children);
    assert!(
        p.server_threads <= idle_threads + jobs + SOAK_THREAD_SLACK,
        "{} server threads; idle {idle_threads}",
        p.server_threads
    );
    gone_within(
        "pocketsphinx_continuous",
        Duration::from_secs(2),
        "the soak",
    );
    let _ = std::fs::remove_dir_all(&temp);
}

/// Threads the server may add beyond its idle count and one per speech job during the soak, a
/// fixed number whatever the load: tokio's blocking pool, which also carries the request path's
/// file work (the upload's temp files), keeps a finished thread alive for up to 10 s before it
/// ends, and a sample may count client threads that are starting or ending. Measured: 10
/// threads at the peak on a loaded machine, 19 (idle 8) on an idle one, where more requests
/// overlap; before the fix, 40 concurrent syntheses alone made 126.
const SOAK_THREAD_SLACK: usize = 16;
