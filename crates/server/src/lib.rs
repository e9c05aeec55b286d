//! The coplan web interface: one page (map, dialogue, cooperation view, voice) served with a REST
//! and WebSocket API (documented in `docs/api.md`, with its threat model).
//!
//! Mode-1 missions run the dialogue of `coplan-dialogue` as futures on a small worker pool
//! ([`pool`]); each mission's `Human` is the dialogue's channel human: a question is published
//! (REST state and WebSocket event) and the session waits, holding no thread, until `POST
//! …/answer` answers that very question by its id. Mode-2 episodes step a `coplan_sim::World` at
//! real speed and stream its state at 25 Hz. Every `/api/` route needs the bearer token (a
//! WebSocket a one-time ticket), the `Host` must name this server, bodies are limited before
//! they are read, requests are timed out, live missions and episodes are capped, finished ones
//! are forgotten after a retention time, and every error is JSON `{"error": "…"}` ([`guard`]),
//! hyper's own answers to requests it cannot parse included (the `conn` module). Speech is
//! bounded before any work: uploads are checked and converted in the process ([`wav`]), a few
//! speech jobs run at once, and each child process dies with its request ([`child`]);
//! WebSockets are capped in message size and number ([`ws`]).
//! The shapes of every state and event are in [`state`].

mod app;
pub mod child;
mod conn;
mod error;
pub mod guard;
mod live;
mod missions;
pub mod pool;
mod random;
mod routes;
mod sims;
pub mod speech;
pub mod state;
mod team;
pub mod token_file;
pub mod wav;
pub mod ws;

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

use axum::extract::DefaultBodyLimit;
use axum::http::header;
use axum::middleware::{from_fn, from_fn_with_state};
use axum::routing::{get, post};
use axum::Router;

pub use app::{
    builtin_layouts, default_scene, AppState, ServerConfig, MAX_AUDIO_BODY, MAX_JSON_BODY,
    MAX_SCENE_BODY, MAX_TEXT,
};
pub use error::ApiError;
pub use random::random_u64;
pub use speech::{Stt, Tts};

const INDEX: &str = include_str!("../static/index.html");
const APP_JS: &str = include_str!("../static/app.js");
const STYLE: &str = include_str!("../static/style.css");

/// The `Host` values a server bound to `addr` answers to: the address itself, and `localhost`
/// (and `[::1]`) with the port when it is a loopback address.
pub fn hosts_for(addr: SocketAddr, extra: &[String]) -> Vec<String> {
    let port = addr.port();
    let mut hosts = vec![match addr {
        SocketAddr::V4(a) => format!("{}:{port}", a.ip()),
        SocketAddr::V6(a) => format!("[{}]:{port}", a.ip()),
    }];
    if addr.ip().is_loopback() {
        hosts.push(format!("localhost:{port}"));
        hosts.push(format!("127.0.0.1:{port}"));
        hosts.push(format!("[::1]:{port}"));
    }
    hosts.extend(extra.iter().map(|h| h.to_ascii_lowercase()));
    hosts.sort();
    hosts.dedup();
    hosts
}

/// The router for a configuration, answering to the `Host` values `hosts` (see
/// [`hosts_for`]; [`serve_listener`] computes them from the bound address, and sweeps finished
/// missions; a router used on its own sweeps whenever a mission or episode starts).
pub fn router(config: ServerConfig, hosts: Vec<String>) -> Router {
    routes(app::app_state(config, hosts))
}

fn routes(state: Arc<AppState>) -> Router {
    let audio = Router::new()
        .route("/api/speech/transcribe", post(routes::transcribe))
        .layer(DefaultBodyLimit::max(MAX_AUDIO_BODY));
    let scene = Router::new()
        .route("/api/scene", get(routes::get_scene).put(routes::put_scene))
        .layer(DefaultBodyLimit::max(MAX_SCENE_BODY));
    Router::new()
        .route(
            "/",
            get(|| async { ([(header::CONTENT_TYPE, "text/html; charset=utf-8")], INDEX) }),
        )
        .route(
            "/app.js",
            get(|| async { ([(header::CONTENT_TYPE, "text/javascript")], APP_JS) }),
        )
        .route(
            "/style.css",
            get(|| async { ([(header::CONTENT_TYPE, "text/css")], STYLE) }),
        )
        .route("/api/config", get(routes::get_config))
        .route("/api/tickets", post(routes::ticket))
        .route("/api/layouts", get(routes::get_layouts))
        .route("/api/candidates", post(routes::candidates))
        .route("/api/missions", post(missions::start))
        .route("/api/missions/:id", get(missions::get))
        .route("/api/missions/:id/answer", post(missions::answer))
        .route("/api/missions/:id/execute", post(missions::execute))
        .route("/api/missions/:id/ws", get(missions::ws))
        .route("/api/sims", post(sims::start))
        .route("/api/sims/:id", get(sims::get))
        .route("/api/sims/:id/human", post(sims::human))
        .route("/api/sims/:id/answer", post(sims::answer))
        .route("/api/sims/:id/ws", get(sims::ws))
        .route("/api/speech/synthesize", post(routes::synthesize))
        .layer(DefaultBodyLimit::max(MAX_JSON_BODY))
        .merge(audio)
        .merge(scene)
        .fallback(|| async {
            ApiError(axum::http::StatusCode::NOT_FOUND, "no such endpoint".into())
        })
        .layer(from_fn(guard::length))
        .layer(from_fn_with_state(state.clone(), guard::auth))
        .layer(from_fn(guard::json_errors))
        .layer(from_fn_with_state(state.clone(), guard::timeout))
        .layer(from_fn_with_state(state.clone(), guard::host))
        .layer(from_fn_with_state(state.clone(), guard::headers))
        .with_state(state)
}

/// Binds `addr` and serves until the process ends.
pub async fn serve(addr: SocketAddr, config: ServerConfig) -> std::io::Result<()> {
    let listener = tokio::net::TcpListener::bind(addr).await?;
    serve_listener(listener, config).await
}

/// Serves on `listener` until the process ends: HTTP/1.1, one request per connection (`conn`),
/// with a time limit on every request's headers, upgrades for the WebSockets, and a sweep of
/// finished missions every few seconds.
pub async fn serve_listener(
    listener: tokio::net::TcpListener,
    config: ServerConfig,
) -> std::io::Result<()> {
    let addr = listener.local_addr()?;
    let header_timeout = config.header_timeout;
    let hosts = hosts_for(addr, &config.allowed_hosts);
    let state = app::app_state(config, hosts);
    let sweeper = Arc::downgrade(&state);
    tokio::spawn(async move {
        let mut tick = tokio::time::interval(Duration::from_secs(5));
        loop {
            tick.tick().await;
            match sweeper.upgrade() {
                Some(s) => s.sweep(),
                None => return,
            }
        }
    });
    let app = routes(state);
    loop {
        let (stream, _) = match listener.accept().await {
            Ok(c) => c,
            // Out of file descriptors and the like: wait a little and go on.
            Err(_) => {
                tokio::time::sleep(Duration::from_millis(50)).await;
                continue;
            }
        };
        tokio::spawn(conn::serve(stream, app.clone(), header_timeout));
    }
}
