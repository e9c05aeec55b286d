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
#[ignore = "needs sox and pocketsphinx: scripts/test installs them"]
fn a_failed_transcription_leaks_no_path_pid_or_child_output() {
    let _shared = shared();
    assert!(
        have("sox"),
        "sox is not installed (scripts/test installs it)"
    );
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
    assert_eq!(c, 503, "{b}");
    let e = json_of(&b)["error"].as_str().expect("msg").to_string();
    assert!(
        !e.contains("/tmp") && !e.contains("coplan-stt") && !e.contains("FAIL"),
        "{e}"
    );
    assert!(!e.contains(&std::process::id().to_string()), "{e}");
}
