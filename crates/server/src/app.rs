//! The server's shared state and settings: [`ServerConfig`] (every default documented),
//! [`AppState`] (the scene, the live missions and episodes, the session pool, the WebSocket
//! tickets, the permits for speech jobs and sockets) and the request limits. Every handler
//! takes the state; the state names only the types the handlers' modules keep in it (`live`).

use std::collections::BTreeMap;
use std::sync::atomic::AtomicU64;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use coplan_core::Scene;
use coplan_sim::Layout;

use crate::live::{MissionRun, Sim};
use crate::pool::SessionPool;
use crate::random::random_u64;
use crate::speech::{Stt, Tts};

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
    pub(crate) config: ServerConfig,
    /// Every `Host` value the server answers to.
    pub(crate) allowed_hosts: Vec<String>,
    pub(crate) pool: SessionPool,
    pub(crate) scene: Mutex<Scene>,
    pub(crate) missions: Mutex<BTreeMap<u64, Arc<MissionRun>>>,
    pub(crate) sims: Mutex<BTreeMap<u64, Arc<Sim>>>,
    pub(crate) tickets: Tickets,
    pub(crate) next: AtomicU64,
    /// One permit per speech job that may run.
    pub(crate) speech: Arc<tokio::sync::Semaphore>,
    /// One permit per WebSocket that may be open.
    pub(crate) sockets: Arc<tokio::sync::Semaphore>,
}

impl AppState {
    pub(crate) fn allowed_host(&self, host: &str) -> bool {
        let h = host.to_ascii_lowercase();
        self.allowed_hosts.contains(&h)
    }

    pub(crate) fn take_ticket(&self, t: &str) -> bool {
        self.tickets.take(t)
    }

    /// Forgets finished missions and episodes past their retention, then the oldest finished
    /// ones past the cap.
    pub(crate) fn sweep(&self) {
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

pub(crate) fn app_state(config: ServerConfig, hosts: Vec<String>) -> Arc<AppState> {
    let speech = Arc::new(tokio::sync::Semaphore::new(config.max_speech_jobs.max(1)));
    let sockets = Arc::new(tokio::sync::Semaphore::new(config.max_sockets.max(1)));
    Arc::new(AppState {
        scene: Mutex::new(config.scene.clone()),
        pool: SessionPool::new(config.session_threads),
        allowed_hosts: hosts,
        config,
        missions: Mutex::new(BTreeMap::new()),
        sims: Mutex::new(BTreeMap::new()),
        tickets: Tickets::default(),
        next: AtomicU64::new(1),
        speech,
        sockets,
    })
}

/// One-time WebSocket tickets.
#[derive(Default)]
pub struct Tickets {
    live: std::sync::Mutex<std::collections::BTreeMap<String, Instant>>,
}

/// How long a ticket stays valid.
pub const TICKET_LIFETIME: Duration = Duration::from_secs(30);

impl Tickets {
    /// A new ticket.
    pub fn issue(&self) -> String {
        let t = format!("{:016x}{:016x}", random_u64(), random_u64());
        let mut live = self.live.lock().expect("tickets lock");
        let now = Instant::now();
        live.retain(|_, at| now.duration_since(*at) < TICKET_LIFETIME);
        live.insert(t.clone(), now);
        t
    }

    /// Takes `t` if it is live: a ticket is good once.
    pub fn take(&self, t: &str) -> bool {
        let mut live = self.live.lock().expect("tickets lock");
        match live.remove(t) {
            Some(at) => at.elapsed() < TICKET_LIFETIME,
            None => false,
        }
    }
}

/// The layouts shipped in `examples/layouts/`, then the team layout of `examples/teams/`,
/// compiled in.
pub fn builtin_layouts() -> Vec<Layout> {
    let mut layouts = coplan_sim::example_layouts();
    layouts.push(
        Layout::from_json(include_str!("../../../examples/teams/depot-2h2r.json"))
            .expect("the shipped team layout is valid"),
    );
    layouts
}

/// The paper's real-world arena, compiled in (the default scene).
pub fn default_scene() -> Scene {
    Scene::from_json(include_str!("../../../examples/scenes/paper-arena.json"))
        .expect("the shipped scene is valid")
}
