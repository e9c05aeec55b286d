//! The API against the real server on 127.0.0.1: a whole mode-1 dialogue to a plan, the token
//! on mutating calls, bad bodies, WebSocket streams watched by several clients, a mode-2
//! episode, and the offline voice path (espeak-ng → server recogniser → dialogue).

use std::net::TcpListener;
use std::time::{Duration, Instant};

use coplan_server::{default_scene, serve_listener, ServerConfig, Stt, Tts};
use serde_json::{json, Value};

pub(crate) const TOKEN: &str = "test-token";

pub(crate) fn start(stt: Stt) -> String {
    let std_listener = TcpListener::bind("127.0.0.1:0").expect("bind loopback");
    let addr = std_listener.local_addr().expect("addr");
    std_listener.set_nonblocking(true).expect("nonblocking");
    let scene = default_scene();
    // The recogniser expects what `coplan serve` tells it to: the lexicon's words for this scene.
    let stt = match stt {
        Stt::PocketSphinx { .. } => Stt::PocketSphinx {
            vocabulary: coplan_core::lexicon::recogniser_vocabulary(&scene),
        },
        s => s,
    };
    let config = ServerConfig {
        tts: Tts::EspeakNg,
        stt,
        ..ServerConfig::new(scene, TOKEN)
    };
    std::thread::spawn(move || {
        let rt = tokio::runtime::Runtime::new().expect("runtime");
        rt.block_on(async move {
            let listener = tokio::net::TcpListener::from_std(std_listener).expect("listener");
            serve_listener(listener, config).await.expect("serve");
        });
    });
    format!("http://{addr}")
}

pub(crate) fn post(base: &str, path: &str, body: Value, token: Option<&str>) -> (u16, Value) {
    let mut req = ureq::post(&format!("{base}{path}")).set("Content-Type", "application/json");
    if let Some(t) = token {
        req = req.set("Authorization", &format!("Bearer {t}"));
    }
    match req.send_string(&body.to_string()) {
        Ok(r) => (r.status(), r.into_json().unwrap_or(Value::Null)),
        Err(ureq::Error::Status(code, r)) => (code, r.into_json().unwrap_or(Value::Null)),
        Err(e) => panic!("transport: {e}"),
    }
}

pub(crate) fn get(base: &str, path: &str) -> Value {
    ureq::get(&format!("{base}{path}"))
        .set("Authorization", &format!("Bearer {TOKEN}"))
        .call()
        .expect("get")
        .into_json()
        .expect("json")
}

/// Answers the question mission `id` asks now, naming its id.
fn answer(base: &str, id: u64, text: &str) -> u16 {
    let s = get(base, &format!("/api/missions/{id}"));
    let qid = s["question"]["id"].as_u64().unwrap_or(0);
    post(
        base,
        &format!("/api/missions/{id}/answer"),
        json!({"text": text, "question_id": qid}),
        Some(TOKEN),
    )
    .0
}

/// Polls the mission until `pred` holds.
fn wait(base: &str, id: u64, pred: impl Fn(&Value) -> bool) -> Value {
    let t0 = Instant::now();
    loop {
        let s = get(base, &format!("/api/missions/{id}"));
        if pred(&s) {
            return s;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(20),
            "timed out; state {s}"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Starts a mission with request `body`; its id.
fn start_mission(base: &str, body: Value) -> u64 {
    let (code, r) = post(base, "/api/missions", body, Some(TOKEN));
    assert_eq!(code, 200, "{r}");
    r["id"].as_u64().expect("id")
}

/// [`asking_episode`] with free questions (`extra` settings added), its stream, and its first
/// question.
fn asked(base: &str, extra: Value) -> (u64, Socket, Value) {
    let mut ask = json!({"question_cost": 0.0, "response_delay": 0.0, "min_dwell": 0.3});
    for (k, v) in extra.as_object().expect("settings") {
        ask[k] = v.clone();
    }
    let id = asking_episode(base, ask);
    let mut sock = ws(base, &format!("/api/sims/{id}/ws"));
    let q = until(&mut sock, "sim_question", 10)["question"].clone();
    (id, sock, q)
}

fn asking(s: &Value) -> bool {
    !s["question"].is_null()
}

#[test]
fn whole_mode1_dialogue_over_the_api() {
    let base = start(Stt::Browser);
    let page = ureq::get(&base)
        .call()
        .expect("page")
        .into_string()
        .expect("html");
    assert!(page.contains("<canvas id=\"map\""));
    let id = start_mission(
        &base,
        json!({"instruction": "Get the medicine from the box and deliver it to the person"}),
    );
    let s = wait(&base, id, asking);
    assert_eq!(s["question"]["topic"]["kind"], "target");
    assert_eq!(answer(&base, id, "the black one"), 200);
    let s = wait(&base, id, |s| {
        asking(s) && s["question"]["topic"]["kind"] == "passability"
    });
    assert_eq!(s["question"]["topic"]["objects"], json!(["net"]));
    assert_eq!(answer(&base, id, "no"), 200);
    let s = wait(&base, id, |s| s["status"] == "done");
    let legs = s["outcome"]["legs"].as_array().expect("legs");
    assert_eq!(legs.len(), 2);
    assert_eq!(s["outcome"]["targets"][0]["object"], "black-box");
    assert!(legs.iter().all(|l| l["path"]["waypoints"].is_array()));
    // Answering now is a conflict; executing flies the UAV.
    assert_eq!(answer(&base, id, "yes"), 409);
    assert_eq!(
        post(
            &base,
            &format!("/api/missions/{id}/execute"),
            json!({}),
            Some(TOKEN)
        )
        .0,
        200
    );
    std::thread::sleep(Duration::from_millis(300));
    let s = get(&base, &format!("/api/missions/{id}"));
    assert!(s["uav"].is_array(), "{s}");
    // Candidate paths of a leg, for drawing.
    let (code, c) = post(
        &base,
        "/api/candidates",
        json!({"from": "black-box", "to": "person"}),
        Some(TOKEN),
    );
    assert_eq!(code, 200);
    assert!(c["candidates"].as_array().expect("c").len() >= 2);
}

#[test]
fn a_mission_with_a_price_on_distance_flies_around_the_net_without_asking() {
    let base = start(Stt::Browser);
    let instruction = "Get the medicine from the box and deliver it to the person";
    let (code, r) = post(
        &base,
        "/api/missions",
        json!({"instruction": instruction, "distance_cost": -1}),
        Some(TOKEN),
    );
    assert_eq!(code, 400, "{r}");
    let id = start_mission(
        &base,
        json!({"instruction": instruction, "distance_cost": 1}),
    );
    let s = wait(&base, id, asking);
    assert_eq!(s["question"]["topic"]["kind"], "target");
    assert_eq!(answer(&base, id, "the black one"), 200);
    // The detour around the net is 8 cm: at μ = 1 a question (11) is not worth it.
    let s = wait(&base, id, |s| {
        s["status"] != "planning" && s["status"] != "asking"
    });
    assert_eq!(s["status"], "done", "{s}");
    let transcript = s["transcript"].to_string();
    assert!(!transcript.contains("passab"), "{transcript}");
    let legs = s["outcome"]["legs"].as_array().expect("legs");
    assert!(
        legs.iter().all(|l| !l.to_string().contains("\"net\"")),
        "{s}"
    );
}

#[test]
fn token_limits_and_errors() {
    let base = start(Stt::Browser);
    let instr = json!({"instruction": "Fly to the person"});
    let (code, r) = post(&base, "/api/missions", instr.clone(), None);
    assert_eq!(code, 401);
    assert!(r["error"].as_str().expect("msg").contains("Bearer"));
    assert_eq!(
        post(&base, "/api/missions", instr.clone(), Some("wrong")).0,
        401
    );
    assert_eq!(
        post(
            &base,
            "/api/sims",
            json!({"layout": "line", "human": "manual", "policy": "proposed"}),
            None
        )
        .0,
        401
    );
    // Oversized body: refused on its declared length, before it is read (so the server may
    // close the connection while the client still sends; read the answer first).
    {
        use std::io::{Read, Write};
        let addr = base.trim_start_matches("http://");
        let mut s = std::net::TcpStream::connect(addr).expect("connect");
        s.write_all(format!("POST /api/missions HTTP/1.1\r\nHost: {addr}\r\nAuthorization: Bearer {TOKEN}\r\nContent-Type: application/json\r\nContent-Length: 100000\r\n\r\n").as_bytes()).expect("send");
        let mut buf = [0u8; 1024];
        let n = s.read(&mut buf).expect("answer");
        let text = String::from_utf8_lossy(&buf[..n]);
        assert!(text.starts_with("HTTP/1.1 413"), "{text}");
        assert!(text.contains("{\"error\""), "{text}");
    }
    // Malformed and wrong-shaped bodies.
    let raw = ureq::post(&format!("{base}/api/missions"))
        .set("Content-Type", "application/json")
        .set("Authorization", &format!("Bearer {TOKEN}"))
        .send_string("{not json");
    match raw {
        Err(ureq::Error::Status(code, r)) => {
            assert_eq!(code, 400);
            let v: Value = r.into_json().expect("json error");
            assert!(v["error"]
                .as_str()
                .expect("msg")
                .to_lowercase()
                .contains("json"));
        }
        other => panic!("expected 400, got {other:?}"),
    }
    let (code, r) = post(
        &base,
        "/api/missions",
        json!({"instructions": "typo"}),
        Some(TOKEN),
    );
    assert_eq!(code, 422, "{r}");
    assert!(r["error"].as_str().expect("msg").contains("instruction"));
    let (code, r) = post(
        &base,
        "/api/missions",
        json!({"instruction": "   "}),
        Some(TOKEN),
    );
    assert_eq!(code, 400);
    assert!(r["error"].as_str().expect("msg").contains("empty"));
    let (code, _) = post(
        &base,
        "/api/missions/999/answer",
        json!({"text": "yes", "question_id": 1}),
        Some(TOKEN),
    );
    assert_eq!(code, 404);
    let (code, r) = post(
        &base,
        "/api/sims",
        json!({"layout": "nope", "human": "manual", "policy": "proposed"}),
        Some(TOKEN),
    );
    assert_eq!(code, 400);
    assert!(r["error"].as_str().expect("msg").contains("nope"));
    let (code, r) = post(
        &base,
        "/api/sims",
        json!({"layout": "line", "human": "rational-a", "policy": "lookahead", "evidence": "bogus"}),
        Some(TOKEN),
    );
    assert_eq!(code, 400);
    let msg = r["error"].as_str().expect("msg");
    assert!(
        msg.contains("`evidence`") && msg.contains("normalised"),
        "{msg}"
    );
    let (code, r) = post(
        &base,
        "/api/sims",
        json!({"layout": "line", "human": "rational-a", "policy": "lookahead", "evidence": "normalised"}),
        Some(TOKEN),
    );
    assert_eq!(code, 200, "{r}");
    assert!(r["id"].as_u64().is_some());
    // A mission whose instruction the offline parser refuses fails with its message.
    let (_, r) = post(
        &base,
        "/api/missions",
        json!({"instruction": "sing a song"}),
        Some(TOKEN),
    );
    let id = r["id"].as_u64().expect("id");
    let s = wait(&base, id, |s| s["status"] == "failed");
    assert!(s["error"]
        .as_str()
        .expect("msg")
        .contains("did not understand"));
}

/// A test's WebSocket client.
pub(crate) type Socket =
    tungstenite::WebSocket<tungstenite::stream::MaybeTlsStream<std::net::TcpStream>>;

pub(crate) fn ws(base: &str, path: &str) -> Socket {
    // A WebSocket carries a one-time ticket, as the page's do.
    let (_, t) = post(base, "/api/tickets", json!({}), Some(TOKEN));
    let ticket = t["ticket"].as_str().expect("ticket");
    let url = format!(
        "{}{path}?ticket={ticket}",
        base.replacen("http://", "ws://", 1)
    );
    let (sock, _) = tungstenite::connect(url).expect("ws connect");
    if let tungstenite::stream::MaybeTlsStream::Plain(s) = sock.get_ref() {
        s.set_read_timeout(Some(Duration::from_secs(10)))
            .expect("timeout");
    }
    sock
}

pub(crate) fn next_json(sock: &mut Socket) -> Value {
    loop {
        match sock.read().expect("ws message") {
            tungstenite::Message::Text(t) => return serde_json::from_str(&t).expect("json"),
            _ => continue,
        }
    }
}

#[test]
fn websocket_streams_reach_every_tab() {
    let base = start(Stt::Browser);
    let (_, r) = post(
        &base,
        "/api/missions",
        json!({"instruction": "Get the medicine from the box and deliver it to the person"}),
        Some(TOKEN),
    );
    let id = r["id"].as_u64().expect("id");
    let mut a = ws(&base, &format!("/api/missions/{id}/ws"));
    let mut b = ws(&base, &format!("/api/missions/{id}/ws"));
    assert_eq!(next_json(&mut a)["type"], "snapshot");
    assert_eq!(next_json(&mut b)["type"], "snapshot");
    wait(&base, id, asking);
    answer(&base, id, "the black box");
    // Both tabs see the next question.
    for sock in [&mut a, &mut b] {
        loop {
            let ev = next_json(sock);
            if ev["type"] == "question" && ev["question"]["topic"]["kind"] == "passability" {
                break;
            }
        }
    }
}

#[test]
fn mode2_episode_streams_belief_and_follows_the_human() {
    let base = start(Stt::Browser);
    let (code, r) = post(
        &base,
        "/api/sims",
        json!({"layout": "line", "human": "manual", "policy": "proposed"}),
        Some(TOKEN),
    );
    assert_eq!(code, 200, "{r}");
    let id = r["id"].as_u64().expect("id");
    let mut sock = ws(&base, &format!("/api/sims/{id}/ws"));
    assert_eq!(
        post(
            &base,
            &format!("/api/sims/{id}/human"),
            json!({"target": "supply-2"}),
            Some(TOKEN)
        )
        .0,
        200
    );
    let t0 = Instant::now();
    let mut states = 0;
    let mut last_t = 0.0;
    while t0.elapsed() < Duration::from_secs(3) {
        let ev = next_json(&mut sock);
        if ev["type"] == "state" {
            states += 1;
            let b: f64 = ev["belief"]
                .as_object()
                .expect("belief")
                .values()
                .map(|v| v.as_f64().expect("p"))
                .sum();
            assert!((b - 1.0).abs() < 1e-6 || ev["completed"].as_array().expect("c").len() == 3);
            last_t = ev["t"].as_f64().expect("t");
            if ev["human_goal"] == "supply-2" && last_t > 2.0 {
                break;
            }
        }
    }
    // About real time: ~25 states a second.
    assert!(states >= 20, "{states} states in {:?}", t0.elapsed());
    assert!(
        last_t > 1.0 && last_t < t0.elapsed().as_secs_f64() + 0.5,
        "simulated {last_t} s in {:?}",
        t0.elapsed()
    );
    let (code, _) = post(
        &base,
        &format!("/api/sims/{id}/human"),
        json!({"target": "nowhere"}),
        Some(TOKEN),
    );
    assert_eq!(code, 400);
    // Arrow-key driving: head for a point near the human; outside the arena is refused.
    let (code, r) = post(
        &base,
        &format!("/api/sims/{id}/human"),
        json!({"point": [50.0, 1.0]}),
        Some(TOKEN),
    );
    assert_eq!(code, 400, "{r}");
    let here = loop {
        let ev = next_json(&mut sock);
        if ev["type"] == "state" {
            break [
                ev["human"][0].as_f64().expect("x"),
                ev["human"][1].as_f64().expect("y"),
            ];
        }
    };
    let goal = [(here[0] - 1.5).max(0.5), here[1]];
    assert_eq!(
        post(
            &base,
            &format!("/api/sims/{id}/human"),
            json!({"point": goal}),
            Some(TOKEN)
        )
        .0,
        200
    );
    let t1 = Instant::now();
    loop {
        let ev = next_json(&mut sock);
        if ev["type"] == "state" {
            let h = &ev["human"];
            let d = ((h[0].as_f64().expect("x") - goal[0]).powi(2)
                + (h[1].as_f64().expect("y") - goal[1]).powi(2))
            .sqrt();
            if d < 0.2 {
                break;
            }
        }
        assert!(
            t1.elapsed() < Duration::from_secs(15),
            "the human reaches the point"
        );
    }
}

fn have(cmd: &str) -> bool {
    std::process::Command::new("sh")
        .arg("-c")
        .arg(format!("command -v {cmd}"))
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false)
}

/// The offline voice tools, named in one line when one is missing (not a failure deep inside the
/// test).
fn require_voice_tools() {
    for tool in ["espeak-ng", "sox", "pocketsphinx_continuous"] {
        assert!(
            have(tool),
            "{tool} is not installed (scripts/test installs espeak-ng, sox and pocketsphinx)"
        );
    }
}

/// `text` spoken by the server (espeak-ng), as WAV.
fn synthesize(base: &str, text: &str) -> Vec<u8> {
    let wav = ureq::post(&format!("{base}/api/speech/synthesize"))
        .set("Content-Type", "application/json")
        .set("Authorization", &format!("Bearer {TOKEN}"))
        .send_string(&json!({ "text": text }).to_string())
        .expect("tts");
    let mut audio = Vec::new();
    std::io::Read::read_to_end(&mut wav.into_reader(), &mut audio).expect("wav");
    audio
}

/// What the server hears in `audio`; `query` is the transcribe endpoint's query string.
fn transcribe(base: &str, query: &str, audio: &[u8]) -> Value {
    ureq::post(&format!("{base}/api/speech/transcribe{query}"))
        .set("Authorization", &format!("Bearer {TOKEN}"))
        .send_bytes(audio)
        .expect("stt")
        .into_json()
        .expect("json")
}

#[test]
#[ignore = "needs espeak-ng, sox and pocketsphinx: scripts/test installs them"]
fn offline_voice_answer_moves_the_dialogue_on() {
    require_voice_tools();
    let base = start(Stt::PocketSphinx {
        vocabulary: Vec::new(),
    });
    let (_, r) = post(
        &base,
        "/api/missions",
        json!({"instruction": "Get the medicine from the black box and deliver it to the person"}),
        Some(TOKEN),
    );
    let id = r["id"].as_u64().expect("id");
    wait(&base, id, |s| {
        asking(s) && s["question"]["topic"]["kind"] == "passability"
    });
    // The server speaks the answer "no" (espeak-ng), then transcribes the recording.
    let audio = synthesize(&base, "no");
    assert!(audio.starts_with(b"RIFF"));
    let t = transcribe(&base, "", &audio);
    let text = t["text"].as_str().expect("text").to_string();
    assert!(!text.is_empty(), "heard nothing");
    // The transcription is the answer, as if typed.
    assert_eq!(answer(&base, id, &text), 200);
    let s = wait(&base, id, |s| {
        s["status"] == "done" || (asking(s) && s["question"]["attempt"].as_u64() > Some(0))
    });
    let heard = s["transcript"]
        .as_array()
        .expect("t")
        .iter()
        .any(|t| t["speaker"] == "human" && t["text"] == text.as_str());
    assert!(heard, "the recognised words are in the transcript: {s}");
    if s["status"] == "done" {
        // "no" read as blocked: the path goes around the net.
        assert!(s["outcome"]["kb"]["passable"]["net"] == false, "{s}");
    }
}

#[test]
fn openai_compatible_audio_endpoints() {
    use std::io::{BufRead, BufReader, Read, Write};
    let listener = TcpListener::bind("127.0.0.1:0").expect("bind");
    let base = format!("http://{}/v1", listener.local_addr().expect("addr"));
    let seen = std::sync::Arc::new(std::sync::Mutex::new(Vec::<(String, Vec<u8>)>::new()));
    let seen2 = seen.clone();
    std::thread::spawn(move || {
        for _ in 0..2 {
            let Ok((stream, _)) = listener.accept() else {
                return;
            };
            let mut r = BufReader::new(stream.try_clone().expect("clone"));
            let mut first = String::new();
            r.read_line(&mut first).expect("request line");
            let mut len = 0;
            loop {
                let mut l = String::new();
                r.read_line(&mut l).expect("header");
                if l.trim().is_empty() {
                    break;
                }
                if let Some(v) = l.to_ascii_lowercase().strip_prefix("content-length:") {
                    len = v.trim().parse().expect("len");
                }
            }
            let mut body = vec![0; len];
            r.read_exact(&mut body).expect("body");
            let (ctype, reply): (&str, Vec<u8>) = if first.contains("/audio/speech") {
                // A streamed WAV: its header claims far more data than it holds.
                let mut w = coplan_server::wav::pcm16_wav(16_000, 1, &[0u8; 3200]);
                w[40..44].copy_from_slice(&0x7FFF_F000u32.to_le_bytes());
                ("audio/wav", w)
            } else {
                ("application/json", br#"{"text": "the black box"}"#.to_vec())
            };
            seen2.lock().expect("lock").push((first, body));
            let mut s = stream;
            write!(s, "HTTP/1.1 200 OK\r\nContent-Type: {ctype}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n", reply.len()).expect("w");
            s.write_all(&reply).expect("w");
        }
    });
    let api = |model: &str| coplan_server::speech::AudioApi {
        base_url: base.clone(),
        model: model.into(),
        api_key: Some("k".into()),
        voice: "alloy".into(),
    };
    let rt = tokio::runtime::Runtime::new().expect("runtime");
    let wav = rt
        .block_on(Tts::OpenAi(api("tts-1")).synthesize("Can I fly through the net?", ()))
        .expect("speech");
    // Passed on with the sizes of what it holds.
    assert_eq!(wav, coplan_server::wav::pcm16_wav(16_000, 1, &[0u8; 3200]));
    // Not a WAV: refused before the service is asked.
    assert!(rt
        .block_on(Stt::OpenAi(api("whisper-1")).transcribe(b"RIFFaudio"))
        .is_err());
    let recording = coplan_server::wav::pcm16_wav(16_000, 1, &[1u8; 1600]);
    let text = rt
        .block_on(Stt::OpenAi(api("whisper-1")).transcribe(&recording))
        .expect("transcription");
    assert_eq!(text, "the black box");
    let seen = seen.lock().expect("lock");
    let speech: Value = serde_json::from_slice(&seen[0].1).expect("json body");
    assert_eq!(speech["input"], "Can I fly through the net?");
    assert_eq!(speech["model"], "tts-1");
    let multipart = String::from_utf8_lossy(&seen[1].1);
    assert!(
        multipart.contains("name=\"model\"")
            && multipart.contains("whisper-1")
            && seen[1].1.windows(recording.len()).any(|w| w == recording),
        "{multipart}"
    );
}

#[test]
fn a_spoken_yes_is_read_back_before_the_robot_relies_on_it() {
    let base = start(Stt::Browser);
    let (_, r) = post(
        &base,
        "/api/missions",
        json!({"instruction": "Get the medicine from the black box and deliver it to the person"}),
        Some(TOKEN),
    );
    let id = r["id"].as_u64().expect("id");
    let s = wait(&base, id, |s| {
        asking(s) && s["question"]["topic"]["kind"] == "passability"
    });
    let qid = s["question"]["id"].as_u64().expect("question id");
    let (code, _) = post(
        &base,
        &format!("/api/missions/{id}/answer"),
        json!({"text": "yes", "question_id": qid, "spoken": true}),
        Some(TOKEN),
    );
    assert_eq!(code, 200);
    let s = wait(&base, id, |s| {
        asking(s) && s["question"]["topic"]["kind"] == "read_back"
    });
    assert_eq!(
        s["question"]["text"],
        "I understood that I can fly through the net. Is that right?"
    );
    assert_eq!(s["question"]["topic"]["claim"]["claim"], "passable");
    // Not confirmed: asked again, and a typed "no" settles it.
    let qid = s["question"]["id"].as_u64().expect("id");
    post(
        &base,
        &format!("/api/missions/{id}/answer"),
        json!({"text": "hmm", "question_id": qid}),
        Some(TOKEN),
    );
    let s = wait(&base, id, |s| {
        asking(s) && s["question"]["topic"]["kind"] == "passability"
    });
    let qid = s["question"]["id"].as_u64().expect("id");
    post(
        &base,
        &format!("/api/missions/{id}/answer"),
        json!({"text": "no", "question_id": qid}),
        Some(TOKEN),
    );
    let s = wait(&base, id, |s| s["status"] == "done");
    assert_eq!(s["outcome"]["legs"][1]["path"]["hypothesis"], json!([]));
}

/// Reads a stream until an event of `kind`, within `secs` seconds.
pub(crate) fn until(sock: &mut Socket, kind: &str, secs: u64) -> Value {
    let t0 = Instant::now();
    while t0.elapsed() < Duration::from_secs(secs) {
        let ev = next_json(sock);
        if ev["type"] == kind {
            return ev;
        }
        assert_ne!(ev["type"], "done", "the episode ended before a {kind}");
    }
    panic!("no {kind} event in {secs} s");
}

/// The paper arena with a manual human standing at its start, between the person and the blue
/// box: the belief stays split between them, and a free question pays at once.
fn asking_episode(base: &str, ask: Value) -> u64 {
    let (code, r) = post(
        base,
        "/api/sims",
        json!({"layout": "paper-arena", "human": "manual", "policy": "proposed", "ask": ask}),
        Some(TOKEN),
    );
    assert_eq!(code, 200, "{r}");
    r["id"].as_u64().expect("id")
}

#[test]
fn a_mode2_question_is_shown_answered_by_the_operator_and_read_back() {
    let base = start(Stt::Browser);
    let (id, mut sock, q) = asked(&base, json!({}));
    let qid = q["id"].as_u64().expect("id");
    assert_eq!(qid, 1, "{q}");
    let text = q["text"].as_str().expect("text");
    assert!(text.ends_with('?'), "{text}");
    let tasks: Vec<&str> = q["tasks"]
        .as_array()
        .expect("tasks")
        .iter()
        .map(|t| t.as_str().expect("id"))
        .collect();
    assert!(tasks.contains(&"blue-box"), "{q}");
    // Frames carry the open question while it waits.
    let frame = until(&mut sock, "state", 5);
    assert_eq!(frame["question"]["id"], qid, "{frame}");
    assert_eq!(frame["questions"], 1);
    let before = frame["belief"]["blue-box"].as_f64().expect("p");
    // An answer must name the open question: another id is refused, and so is a bad body.
    let path = format!("/api/sims/{id}/answer");
    let (code, r) = post(
        &base,
        &path,
        json!({"question_id": 2, "text": "the blue box"}),
        Some(TOKEN),
    );
    assert_eq!(code, 409, "{r}");
    let (code, _) = post(
        &base,
        &path,
        json!({"question_id": 1, "text": "the blue box", "task": "blue-box"}),
        Some(TOKEN),
    );
    assert_eq!(code, 400);
    let (code, _) = post(
        &base,
        &path,
        json!({"question_id": 1, "task": "nowhere"}),
        Some(TOKEN),
    );
    assert_eq!(code, 400);
    let (code, _) = post(
        &base,
        &path,
        json!({"question_id": 1, "text": "the blue box"}),
        None,
    );
    assert_eq!(code, 401, "answers need the token");
    // The words are read by the dialogue layer and read back.
    let (code, r) = post(
        &base,
        &path,
        json!({"question_id": 1, "text": "I'm taking the blue box"}),
        Some(TOKEN),
    );
    assert_eq!(code, 200, "{r}");
    assert_eq!(r["reading"], "taking", "{r}");
    assert_eq!(r["task"], "blue-box", "{r}");
    assert_eq!(r["text"], "Understood: you are taking the blue box.");
    let ev = until(&mut sock, "sim_answer", 5);
    assert_eq!(ev["question_id"], 1, "{ev}");
    assert_eq!(ev["reading"], "taking", "{ev}");
    // The answer is strong evidence: the belief moves to the blue box, and the question closes.
    let frame = until(&mut sock, "state", 5);
    assert!(frame["question"].is_null(), "{frame}");
    let after = frame["belief"]["blue-box"].as_f64().expect("p");
    assert!(after > 0.8 && after > before, "{before} → {after}");
    // Answered once: the same answer again is refused.
    let (code, _) = post(
        &base,
        &path,
        json!({"question_id": 1, "task": "blue-box"}),
        Some(TOKEN),
    );
    assert_eq!(code, 409);
    let st = get(&base, &format!("/api/sims/{id}"));
    assert_eq!(st["state"]["questions"], 1, "{st}");
}

#[test]
fn an_unclear_or_missing_mode2_answer_changes_nothing() {
    let base = start(Stt::Browser);
    // An unclear answer: read as "don't know", the belief is not moved by it.
    let (id, _sock, q) = asked(&base, json!({}));
    let (code, r) = post(
        &base,
        &format!("/api/sims/{id}/answer"),
        json!({"question_id": q["id"], "text": "maybe the blue box or the person"}),
        Some(TOKEN),
    );
    assert_eq!(code, 200, "{r}");
    assert_eq!(r["reading"], "dont_know", "{r}");
    assert!(r["task"].is_null(), "{r}");
    let (code, r) = post(
        &base,
        &format!("/api/sims/{id}/answer"),
        json!({"question_id": q["id"], "text": "the blue box ".repeat(200)}),
        Some(TOKEN),
    );
    assert_eq!(code, 400, "an answer has a length limit: {r}");
    // No answer within the timeout: the question closes and the stream says so.
    let (id, mut sock, _) = asked(&base, json!({"answer_timeout": 0.5}));
    let ev = until(&mut sock, "sim_answer", 5);
    assert_eq!(ev["reading"], "timeout", "{ev}");
    assert!(ev["answer"].is_null(), "{ev}");
    let (code, _) = post(
        &base,
        &format!("/api/sims/{id}/answer"),
        json!({"question_id": 1, "text": "the blue box"}),
        Some(TOKEN),
    );
    assert_eq!(code, 409, "a late answer is refused");
    // Bad settings name the field.
    let (code, r) = post(
        &base,
        "/api/sims",
        json!({"layout": "paper-arena", "human": "manual", "policy": "proposed",
               "ask": {"question_cost": -1.0}}),
        Some(TOKEN),
    );
    assert_eq!(code, 400);
    assert!(r.to_string().contains("question_cost"), "{r}");
    let (code, r) = post(
        &base,
        "/api/sims",
        json!({"layout": "paper-arena", "human": "manual", "policy": "proposed",
               "ask": {"answers": "simulated"}}),
        Some(TOKEN),
    );
    assert_eq!(code, 400, "{r}");
}

#[test]
fn a_simulated_human_answers_the_robot_in_a_web_episode() {
    let base = start(Stt::Browser);
    let (code, r) = post(
        &base,
        "/api/sims",
        json!({"layout": "paper-arena", "human": "ambiguous", "policy": "proposed",
               "ask": {"question_cost": 0.0, "response_delay": 0.5, "min_dwell": 0.3,
                       "answers": "simulated"}}),
        Some(TOKEN),
    );
    assert_eq!(code, 200, "{r}");
    let id = r["id"].as_u64().expect("id");
    let mut sock = ws(&base, &format!("/api/sims/{id}/ws"));
    let q = until(&mut sock, "sim_question", 10);
    let ev = until(&mut sock, "sim_answer", 5);
    assert_eq!(ev["question_id"], q["question"]["id"], "{ev}");
    assert!(
        ["taking", "not_taking", "dont_know"].contains(&ev["reading"].as_str().unwrap_or("")),
        "{ev}"
    );
    let done = until(&mut sock, "done", 40);
    assert!(done["questions"].as_u64().expect("n") >= 1, "{done}");
}

/// A spoken answer to a mode-2 question: with `?sim=ID` the recogniser expects the question's
/// words (a grammar of its tasks, and yes/no to a confirmation); the words are then an answer
/// like typed ones.
#[test]
#[ignore = "needs espeak-ng, sox and pocketsphinx: scripts/test installs them"]
fn a_spoken_mode2_answer_is_recognised_against_the_questions_words() {
    require_voice_tools();
    let base = start(Stt::PocketSphinx {
        vocabulary: Vec::new(),
    });
    let (id, mut sock, q) = asked(&base, json!({"answer_timeout": 120.0}));
    // A frame carries the question before the recogniser is asked for it.
    until(&mut sock, "state", 5);
    let audio = synthesize(&base, "the blue box");
    let t = transcribe(&base, &format!("?sim={id}"), &audio);
    assert_eq!(
        t["grammar"], "question",
        "the question's grammar was used: {t}"
    );
    let text = t["text"].as_str().expect("text").to_string();
    assert!(text.contains("blue"), "heard {text:?}");
    let (code, r) = post(
        &base,
        &format!("/api/sims/{id}/answer"),
        json!({"question_id": q["id"], "text": text}),
        Some(TOKEN),
    );
    assert_eq!(code, 200, "{r}");
    assert_eq!(r["task"], "blue-box", "{r}");
}

/// The parameters reach missions and episodes by the core's names (the names of the CLI's
/// flags and the ROS parameters): a bad value of each is refused naming it, a misspelt name is
/// refused, and every name at its default starts a mission or an episode.
#[test]
fn missions_and_episodes_take_every_parameter_by_its_core_name() {
    let base = start(Stt::Browser);
    let instruction = "Get the medicine from the box and deliver it to the person";
    let refused = |path: &str, body: Value, name: &str| {
        let (code, r) = post(&base, path, body, Some(TOKEN));
        assert!(code == 400 || code == 422, "{name}: {code} {r}");
        assert!(
            r["error"].as_str().unwrap_or("").contains(name),
            "{name}: {r}"
        );
    };
    for name in coplan_core::Costs::NAMES {
        let mut body = json!({"instruction": instruction});
        body[name] = json!(-1);
        refused("/api/missions", body, name);
    }
    let sim = json!({"layout": "line", "human": "manual", "policy": "proposed"});
    for name in coplan_core::intent::IntentParams::NAMES {
        let mut body = sim.clone();
        body[name] = if name == "evidence" {
            json!("loud")
        } else {
            json!(-1)
        };
        refused("/api/sims", body, name);
    }
    let mut misspelt = sim.clone();
    misspelt["alpah"] = json!(0.3);
    refused("/api/sims", misspelt, "alpah");

    let d = coplan_core::Costs::default();
    let mission = json!({"instruction": instruction, "query_cost": d.query,
        "verify_cost": d.verify, "distance_cost": 1.0,
        "exact_limit": coplan_core::policy::DEFAULT_EXACT_LIMIT});
    start_mission(&base, mission);
    let p = coplan_core::intent::IntentParams::default();
    let mut episode = sim;
    for (name, v) in [
        ("alpha", p.alpha),
        ("beta", p.beta),
        ("gamma", p.gamma),
        ("epsilon", p.epsilon),
        ("tau_intent", p.tau_intent),
    ] {
        episode[name] = json!(v);
    }
    episode["evidence"] = json!(p.evidence.name());
    let (code, r) = post(&base, "/api/sims", episode, Some(TOKEN));
    assert_eq!(code, 200, "{r}");
}
