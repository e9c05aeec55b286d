//! The bodies of every server route that takes one, through the real router
//! (`coplan_server::router`: guards, body limits, each route's own parsing and checks), in
//! process with `tower::ServiceExt::oneshot`. The first byte picks the route, the rest is the
//! body. Every answer is a status below 500 (or 503: speech is off, `--tts browser`), and every
//! error answer is a JSON object with an `error` string. `PUT /api/scene` goes to a router of
//! its own, so the other routes always see the shipped scene. WAV uploads are the `wav`
//! target's (with speech recognition off the route refuses before reading the body). Shared by
//! the `http` fuzz target and the server's stable replay.

use std::sync::OnceLock;
use std::time::Duration;

use axum::body::Body;
use axum::http::{header, Method, Request};
use coplan_server::{default_scene, router, ServerConfig};
use tower::ServiceExt;

/// The routes with bodies, by the first byte of an input (modulo their number).
pub const ROUTES: &[(&str, &str)] = &[
    ("PUT", "/api/scene"),
    ("POST", "/api/candidates"),
    ("POST", "/api/missions"),
    ("POST", "/api/missions/1/answer"),
    ("POST", "/api/sims"),
    ("POST", "/api/sims/1/human"),
    ("POST", "/api/sims/1/answer"),
    ("POST", "/api/speech/synthesize"),
];

const TOKEN: &str = "fuzz-token";
const HOST: &str = "fuzz.local";

struct Fixture {
    rt: tokio::runtime::Runtime,
    app: axum::Router,
    scenes: axum::Router,
}

fn config() -> ServerConfig {
    let mut c = ServerConfig::new(default_scene(), TOKEN);
    // Few and short-lived missions and episodes, so a long campaign holds little state.
    c.max_live_missions = 4;
    c.max_live_sims = 2;
    c.max_kept = 8;
    c.retention = Duration::from_millis(10);
    c.answer_timeout = Some(Duration::from_millis(50));
    c.session_threads = 1;
    c
}

fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let rt = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .enable_all()
            .build()
            .expect("a runtime");
        let _guard = rt.enter();
        let app = router(config(), vec![HOST.to_string()]);
        let scenes = router(config(), vec![HOST.to_string()]);
        Fixture { rt, app, scenes }
    })
}

/// Runs one input; panics only on a broken invariant.
pub fn run(data: &[u8]) {
    let Some((&pick, body)) = data.split_first() else {
        return;
    };
    let (method, path) = ROUTES[usize::from(pick) % ROUTES.len()];
    let f = fixture();
    let app = if path == "/api/scene" {
        &f.scenes
    } else {
        &f.app
    };
    let req = Request::builder()
        .method(Method::from_bytes(method.as_bytes()).expect("a method"))
        .uri(path)
        .header(header::HOST, HOST)
        .header(header::AUTHORIZATION, format!("Bearer {TOKEN}"))
        .header(header::CONTENT_TYPE, "application/json")
        .header(header::CONTENT_LENGTH, body.len())
        .body(Body::from(body.to_vec()))
        .expect("a request");
    let (status, bytes) = f.rt.block_on(async {
        let resp = app.clone().oneshot(req).await.expect("the router answers");
        let status = resp.status();
        let bytes = axum::body::to_bytes(resp.into_body(), 1 << 20)
            .await
            .expect("a body");
        (status, bytes)
    });
    assert!(
        status.as_u16() < 500 || status.as_u16() == 503,
        "{method} {path}: {status} {}",
        String::from_utf8_lossy(&bytes)
    );
    if status.is_client_error() || status.is_server_error() {
        let v: serde_json::Value = serde_json::from_slice(&bytes).expect("a JSON error");
        assert!(
            v.get("error").is_some_and(|e| e.is_string()),
            "{method} {path}: {v}"
        );
    }
}
