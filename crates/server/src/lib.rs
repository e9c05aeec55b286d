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

pub mod child;
mod conn;
pub mod guard;
mod missions;
pub mod pool;
mod routes;
mod sims;
pub mod speech;
pub mod state;
pub mod token_file;
pub mod wav;
pub mod ws;

use std::collections::BTreeMap;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use axum::extract::DefaultBodyLimit;
use axum::http::header;
use axum::middleware::{from_fn, from_fn_with_state};
use axum::routing::{get, post};
use axum::Router;
use coplan_core::Scene;
use coplan_sim::Layout;

pub use guard::ApiError;
pub use speech::{Stt, Tts};

/// Longest instruction or answer text, characters (bytes of UTF-8).
pub const MAX_TEXT: usize = 2000;
/// Largest JSON request body, bytes.
pub const MAX_JSON_BODY: usize = 64 * 1024;
/// Largest audio upload, bytes.
pub const MAX_AUDIO_BODY: usize = 8 * 1024 * 1024;
/// Largest scene (`PUT /api/scene`), bytes: room for thousands of objects with embeddings.
pub const MAX_SCENE_BODY: usize = 4 * 1024 * 1024;

/// Server settings. [`ServerConfig::new`] documents every default.
#[derive(Debug, Clone)]
pub struct ServerConfig {
    /// The scene missions plan on.
    pub scene: Scene,
    /// Bearer token for every `/api/` route.
    pub token: String,
    /// Layouts offered for cooperation, by name.
    pub layouts: Vec<Layout>,
    /// Text to speech.
    pub tts: Tts,
    /// Speech to text.
    pub stt: Stt,
    /// How long a mission's question waits for its answer; then the mission expires.
    pub answer_timeout: Option<Duration>,
    /// Worker threads that run mission sessions (and candidate searches).
    pub session_threads: usize,
    /// `Host` values accepted besides the bound address (and `localhost` when bound to
    /// loopback), e.g. `robot.lan:8080` behind a reverse proxy.
    pub allowed_hosts: Vec<String>,
    /// Missions planning or waiting for an answer at once; beyond it new ones get 429.
    pub max_live_missions: usize,
    /// Episodes running at once; beyond it new ones get 429.
    pub max_live_sims: usize,
    /// How long a finished mission or episode stays readable.
    pub retention: Duration,
    /// Most missions and episodes kept (finished ones are forgotten oldest first past it).
    pub max_kept: usize,
    /// Most objects a scene may have (`PUT /api/scene`).
    pub max_scene_objects: usize,
    /// Time to receive and handle one request.
    pub request_timeout: Duration,
    /// Time to receive a request's headers.
    pub header_timeout: Duration,
    /// Episodes' intent parameters unless a request gives them (`alpha`, …, `tau_intent`).
    pub intent: coplan_core::intent::IntentParams,
    /// Missions' λ1, λ2 and μ unless a request gives them (`query_cost`, `verify_cost`,
    /// `distance_cost`; μ `None` is the paper's policy, see [`coplan_core::Costs::distance`]).
    pub costs: coplan_core::Costs,
    /// Missions' exact limit unless a request gives `exact_limit`.
    pub exact_limit: usize,
    /// Speech jobs (syntheses and transcriptions) running at once; beyond it 429 with
    /// `Retry-After`. Each holds at most one child process and one blocking thread.
    pub max_speech_jobs: usize,
    /// WebSockets open at once; beyond it 429 with `Retry-After`.
    pub max_sockets: usize,
    /// Where transcriptions keep their files (a fresh folder each, removed when it ends).
    pub temp_dir: std::path::PathBuf,
}

impl ServerConfig {
    /// A configuration on `scene` with access token `token`, and defaults: the built-in
    /// layouts, speech in the browser, answers waited for 30 minutes, 2 session threads, no
    /// extra allowed hosts, 500 live missions, 16 live episodes, finished ones kept 10 minutes
    /// and at most 1000 of them, scenes of at most 2000 objects, 8 s per request and 5 s for
    /// its headers, the core's default intent parameters and costs (the paper's belief and
    /// query policy, no price on distance), 2 speech jobs at once, 32 WebSockets open at once,
    /// the system's temp folder.
    pub fn new(scene: Scene, token: impl Into<String>) -> ServerConfig {
        ServerConfig {
            scene,
            token: token.into(),
            layouts: builtin_layouts(),
            tts: Tts::Browser,
            stt: Stt::Browser,
            answer_timeout: Some(Duration::from_secs(30 * 60)),
            session_threads: 2,
            allowed_hosts: Vec::new(),
            max_live_missions: 500,
            max_live_sims: 16,
            retention: Duration::from_secs(600),
            max_kept: 1000,
            max_scene_objects: 2000,
            request_timeout: Duration::from_secs(8),
            header_timeout: Duration::from_secs(5),
            intent: coplan_core::intent::IntentParams::default(),
            costs: coplan_core::Costs::default(),
            exact_limit: coplan_core::policy::DEFAULT_EXACT_LIMIT,
            max_speech_jobs: 2,
            max_sockets: 32,
            temp_dir: std::env::temp_dir(),
        }
    }
}

/// Shared server state.
pub struct AppState {
    config: ServerConfig,
    /// Every `Host` value the server answers to.
    allowed_hosts: Vec<String>,
    pool: pool::SessionPool,
    scene: Mutex<Scene>,
    missions: Mutex<BTreeMap<u64, Arc<missions::MissionRun>>>,
    sims: Mutex<BTreeMap<u64, Arc<sims::Sim>>>,
    tickets: guard::Tickets,
    next: AtomicU64,
    /// One permit per speech job that may run.
    speech: Arc<tokio::sync::Semaphore>,
    /// One permit per WebSocket that may be open.
    sockets: Arc<tokio::sync::Semaphore>,
}

impl AppState {
    fn allowed_host(&self, host: &str) -> bool {
        let h = host.to_ascii_lowercase();
        self.allowed_hosts.contains(&h)
    }

    fn take_ticket(&self, t: &str) -> bool {
        self.tickets.take(t)
    }

    /// Forgets finished missions and episodes past their retention, then the oldest finished
    /// ones past the cap.
    fn sweep(&self) {
        let now = Instant::now();
        let keep = self.config.retention;
        let cap = self.config.max_kept;
        let mut ms = self.missions.lock().expect("missions lock");
        ms.retain(|_, m| m.ended().is_none_or(|t| now.duration_since(t) < keep));
        let ended: Vec<u64> = ms
            .iter()
            .filter(|(_, m)| m.ended().is_some())
            .map(|(id, _)| *id)
            .collect();
        for id in ended.iter().take(ms.len().saturating_sub(cap)) {
            ms.remove(id);
        }
        drop(ms);
        let mut ss = self.sims.lock().expect("sims lock");
        ss.retain(|_, s| s.ended().is_none_or(|t| now.duration_since(t) < keep));
        let ended: Vec<u64> = ss
            .iter()
            .filter(|(_, s)| s.ended().is_some())
            .map(|(id, _)| *id)
            .collect();
        for id in ended.iter().take(ss.len().saturating_sub(cap)) {
            ss.remove(id);
        }
    }
}

/// 128 random bits, from the operating system (for tokens, tickets and file names).
pub fn random_u64() -> u64 {
    use std::io::Read;
    let mut b = [0u8; 8];
    if std::fs::File::open("/dev/urandom")
        .and_then(|mut f| f.read_exact(&mut b))
        .is_ok()
    {
        return u64::from_le_bytes(b);
    }
    // Not a Unix-like system: time and a counter, hashed (never used for the token itself,
    // which the CLI reads from the OS or the environment).
    static N: AtomicU64 = AtomicU64::new(0);
    let t = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(0);
    coplan_dialogue::fnv1a64(&format!("{t}-{}", N.fetch_add(1, Ordering::Relaxed)))
}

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
    routes(app_state(config, hosts))
}

fn app_state(config: ServerConfig, hosts: Vec<String>) -> Arc<AppState> {
    let speech = Arc::new(tokio::sync::Semaphore::new(config.max_speech_jobs.max(1)));
    let sockets = Arc::new(tokio::sync::Semaphore::new(config.max_sockets.max(1)));
    Arc::new(AppState {
        scene: Mutex::new(config.scene.clone()),
        pool: pool::SessionPool::new(config.session_threads),
        allowed_hosts: hosts,
        config,
        missions: Mutex::new(BTreeMap::new()),
        sims: Mutex::new(BTreeMap::new()),
        tickets: guard::Tickets::default(),
        next: AtomicU64::new(1),
        speech,
        sockets,
    })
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
    let state = app_state(config, hosts);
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

/// The layouts shipped in `examples/layouts/`, compiled in.
pub fn builtin_layouts() -> Vec<Layout> {
    coplan_sim::example_layouts()
}

/// The paper's real-world arena, compiled in (the default scene).
pub fn default_scene() -> Scene {
    Scene::from_json(include_str!("../../../examples/scenes/paper-arena.json"))
        .expect("the shipped scene is valid")
}
