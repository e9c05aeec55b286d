//! The coplan web interface: one page (map, dialogue, cooperation view, voice) served with a REST
//! and WebSocket API (documented in `docs/api.md`).
//!
//! Mode-1 missions run the dialogue of `coplan-dialogue` as futures on a small worker pool
//! ([`pool`]); each mission's `Human` is the dialogue's channel human: a question is published
//! (REST state and WebSocket event) and the session waits, holding no thread, until `POST
//! …/answer` answers that very question. Mode-2 episodes step a `coplan_sim::World` at real speed
//! and stream its state at 25 Hz. Mutating endpoints need the bearer token `coplan serve`
//! prints; bodies are size limited and validated, and every error is JSON `{"error": "…"}`. The
//! shapes of every state and event are in [`state`].

pub mod pool;
pub mod speech;
pub mod state;

use std::collections::BTreeMap;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use axum::extract::rejection::JsonRejection;
use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::extract::{DefaultBodyLimit, Path, State};
use axum::http::{header, HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::{Json, Router};
use coplan_core::intent::Policy;
use coplan_core::wire::{completed_ids, IntentReport, LegCandidates};
use coplan_core::{Endpoint, PlanLimits, Scene};
use coplan_dialogue::{
    channel, session, AnswerRejected, Answerer, Config, DialogueError, Event, KnowledgeBase,
    Offline, Recorder, Reply, Strategy,
};
use coplan_sim::{Episode, Layout, Pattern, World};
use serde::Deserialize;
use serde_json::{json, Value};
use tokio::sync::broadcast;

pub use speech::{Stt, Tts};
use state::{
    Kind, MissionState, MissionStatus, SimFrame, SimMetrics, SimState, SimStatus, StreamEvent,
};

/// Largest JSON request body, bytes.
pub const MAX_JSON_BODY: usize = 64 * 1024;
/// Largest audio upload, bytes.
pub const MAX_AUDIO_BODY: usize = 8 * 1024 * 1024;

/// An API error: a status and a message, sent as JSON.
#[derive(Debug)]
pub struct ApiError(pub StatusCode, pub String);

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        (self.0, Json(json!({"error": self.1}))).into_response()
    }
}

fn bad(msg: impl Into<String>) -> ApiError {
    ApiError(StatusCode::BAD_REQUEST, msg.into())
}

fn body<T>(r: Result<Json<T>, JsonRejection>) -> Result<T, ApiError> {
    r.map(|Json(v)| v)
        .map_err(|e| ApiError(e.status(), e.body_text()))
}

/// Server settings.
#[derive(Debug, Clone)]
pub struct ServerConfig {
    /// The scene missions plan on.
    pub scene: Scene,
    /// Bearer token for mutating endpoints.
    pub token: String,
    /// Layouts offered for cooperation, by name.
    pub layouts: Vec<Layout>,
    /// Text to speech.
    pub tts: Tts,
    /// Speech to text.
    pub stt: Stt,
    /// How long a mission's question waits for its answer before the mission fails (default
    /// 30 minutes; `None` waits forever).
    pub answer_timeout: Option<Duration>,
    /// Worker threads that run mission sessions (default 2).
    pub session_threads: usize,
}

impl ServerConfig {
    /// A configuration on `scene` with access token `token`, the built-in layouts, speech in the
    /// browser, and the defaults documented on each field.
    pub fn new(scene: Scene, token: impl Into<String>) -> ServerConfig {
        ServerConfig {
            scene,
            token: token.into(),
            layouts: builtin_layouts(),
            tts: Tts::Browser,
            stt: Stt::Browser,
            answer_timeout: Some(Duration::from_secs(30 * 60)),
            session_threads: 2,
        }
    }
}

struct Mission {
    state: Mutex<MissionState>,
    events: broadcast::Sender<String>,
    answers: Answerer,
}

struct Sim {
    layout: String,
    state: Mutex<SimState>,
    events: broadcast::Sender<String>,
    commands: tokio::sync::mpsc::Sender<HumanCommand>,
}

/// A command for a manually driven human.
#[derive(Debug, Clone, Copy)]
enum HumanCommand {
    /// Head for this task (or stop).
    Goal(Option<usize>),
    /// Head for this point.
    Point([f64; 2]),
}

/// Shared server state.
pub struct AppState {
    config: ServerConfig,
    pool: pool::SessionPool,
    scene: Mutex<Scene>,
    missions: Mutex<BTreeMap<u64, Arc<Mission>>>,
    sims: Mutex<BTreeMap<u64, Arc<Sim>>>,
    next: AtomicU64,
}

impl AppState {
    fn authorise(&self, headers: &HeaderMap) -> Result<(), ApiError> {
        let want = format!("Bearer {}", self.config.token);
        match headers
            .get(header::AUTHORIZATION)
            .and_then(|v| v.to_str().ok())
        {
            Some(v) if v == want => Ok(()),
            Some(_) => Err(ApiError(
                StatusCode::UNAUTHORIZED,
                "wrong bearer token".into(),
            )),
            None => Err(ApiError(
                StatusCode::UNAUTHORIZED,
                "this endpoint needs `Authorization: Bearer <token>` (printed by coplan serve)"
                    .into(),
            )),
        }
    }
}

const INDEX: &str = include_str!("../static/index.html");
const APP_JS: &str = include_str!("../static/app.js");
const STYLE: &str = include_str!("../static/style.css");

/// The router for a configuration.
pub fn router(config: ServerConfig) -> Router {
    let state = Arc::new(AppState {
        scene: Mutex::new(config.scene.clone()),
        pool: pool::SessionPool::new(config.session_threads),
        config,
        missions: Mutex::new(BTreeMap::new()),
        sims: Mutex::new(BTreeMap::new()),
        next: AtomicU64::new(1),
    });
    let audio = Router::new()
        .route("/api/speech/transcribe", post(transcribe))
        .layer(DefaultBodyLimit::max(MAX_AUDIO_BODY));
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
        .route("/api/config", get(get_config))
        .route("/api/scene", get(get_scene).put(put_scene))
        .route("/api/layouts", get(get_layouts))
        .route("/api/candidates", post(candidates))
        .route("/api/missions", post(start_mission))
        .route("/api/missions/:id", get(get_mission))
        .route("/api/missions/:id/answer", post(answer))
        .route("/api/missions/:id/execute", post(execute))
        .route("/api/missions/:id/ws", get(mission_ws))
        .route("/api/sims", post(start_sim))
        .route("/api/sims/:id", get(get_sim))
        .route("/api/sims/:id/human", post(sim_human))
        .route("/api/sims/:id/ws", get(sim_ws))
        .route("/api/speech/synthesize", post(synthesize))
        .layer(DefaultBodyLimit::max(MAX_JSON_BODY))
        .merge(audio)
        .fallback(|| async { ApiError(StatusCode::NOT_FOUND, "no such endpoint".into()) })
        .with_state(state)
}

/// Serves until the process ends.
pub async fn serve(addr: SocketAddr, config: ServerConfig) -> std::io::Result<()> {
    let listener = tokio::net::TcpListener::bind(addr).await?;
    axum::serve(listener, router(config)).await
}

type St = State<Arc<AppState>>;

async fn get_config(State(s): St) -> Json<Value> {
    Json(json!({
        "backend": "offline",
        "tts": s.config.tts.name(),
        "stt": s.config.stt.name(),
        "limits": {"json_body": MAX_JSON_BODY, "audio_body": MAX_AUDIO_BODY},
    }))
}

async fn get_scene(State(s): St) -> Json<Value> {
    let scene = s.scene.lock().expect("scene lock").clone();
    Json(serde_json::to_value(scene).expect("a scene serialises"))
}

async fn put_scene(
    State(s): St,
    headers: HeaderMap,
    text: String,
) -> Result<Json<Value>, ApiError> {
    s.authorise(&headers)?;
    let scene = Scene::from_json(&text).map_err(|e| bad(format!("scene: {e}")))?;
    *s.scene.lock().expect("scene lock") = scene;
    Ok(Json(json!({"ok": true})))
}

async fn get_layouts(State(s): St) -> Json<Value> {
    Json(Value::Array(
        s.config
            .layouts
            .iter()
            .map(|l| serde_json::to_value(l).expect("a layout serialises"))
            .collect(),
    ))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CandidatesReq {
    from: String,
    to: String,
}

fn endpoint(scene: &Scene, name: &str) -> Result<Endpoint, ApiError> {
    Endpoint::parse(scene, name).map_err(|e| bad(e.to_string()))
}

/// The candidate paths of one leg with their hypotheses (for drawing).
async fn candidates(
    State(s): St,
    req: Result<Json<CandidatesReq>, JsonRejection>,
) -> Result<Json<Value>, ApiError> {
    let req = body(req)?;
    let scene = s.scene.lock().expect("scene lock").clone();
    let (from, to) = (endpoint(&scene, &req.from)?, endpoint(&scene, &req.to)?);
    let leg = coplan_core::plan_leg(&scene, from, to, PlanLimits::default())
        .map_err(|e| bad(e.to_string()))?;
    Ok(Json(json!(LegCandidates::new(&scene, &leg))))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MissionReq {
    instruction: String,
    #[serde(default)]
    strategy: Option<String>,
    /// The instruction came from speech recognition (a "through X" in it is read back).
    #[serde(default)]
    spoken: bool,
}

fn publish(m: &Mission, event: &StreamEvent) {
    let _ = m.events.send(event.text());
}

/// Forwards the session's events to the page and keeps the transcript.
struct Forward(Arc<Mission>);

impl Recorder for Forward {
    fn record(&mut self, event: &Event) -> Result<(), DialogueError> {
        if let Event::Turn(t) = event {
            self.0
                .state
                .lock()
                .expect("mission lock")
                .transcript
                .push(t.clone());
        }
        publish(
            &self.0,
            &StreamEvent::Event {
                event: event.clone(),
            },
        );
        Ok(())
    }
}

async fn start_mission(
    State(s): St,
    headers: HeaderMap,
    req: Result<Json<MissionReq>, JsonRejection>,
) -> Result<Json<Value>, ApiError> {
    s.authorise(&headers)?;
    let req = body(req)?;
    if req.instruction.trim().is_empty() {
        return Err(bad("`instruction` must not be empty"));
    }
    if req.instruction.len() > 2000 {
        return Err(bad("`instruction` is longer than 2000 characters"));
    }
    let strategy = match req.strategy.as_deref() {
        None => Strategy::Proposed,
        Some(n) => n
            .parse::<Strategy>()
            .map_err(|e| bad(format!("`strategy`: {e}")))?,
    };
    let id = s.next.fetch_add(1, Ordering::Relaxed);
    let (human, answers) = channel(s.config.answer_timeout);
    let (events, _) = broadcast::channel(256);
    let mission = Arc::new(Mission {
        state: Mutex::new(MissionState {
            id,
            kind: Kind::Mission,
            status: MissionStatus::Planning,
            instruction: req.instruction.clone(),
            strategy,
            transcript: Vec::new(),
            question: None,
            outcome: None,
            error: None,
            uav: None,
        }),
        events,
        answers,
    });
    s.missions
        .lock()
        .expect("missions lock")
        .insert(id, mission.clone());
    let scene = s.scene.lock().expect("scene lock").clone();
    let instruction = req.instruction;
    let spoken_instruction = req.spoken;
    let m = mission.clone();
    let mut human = human.on_ask(move |q| {
        {
            let mut st = m.state.lock().expect("mission lock");
            st.status = MissionStatus::Asking;
            st.question = Some(q.clone());
        }
        publish(
            &m,
            &StreamEvent::Question {
                question: q.clone(),
            },
        );
    });
    s.pool.spawn(Box::new(move || {
        Box::pin(async move {
            let mut rec = Forward(mission.clone());
            let config = Config {
                strategy,
                spoken_instruction,
                ..Config::default()
            };
            let mut model = Offline::new();
            let r = session(
                &scene,
                &instruction,
                &mut model,
                &mut human,
                &mut rec,
                config,
                KnowledgeBase::default(),
            )
            .await;
            drop(human);
            let snapshot = {
                let mut st = mission.state.lock().expect("mission lock");
                st.question = None;
                match r {
                    Ok(o) => {
                        st.status = if o.complete() {
                            MissionStatus::Done
                        } else {
                            MissionStatus::NoSafePath
                        };
                        st.outcome = Some(o);
                    }
                    Err(e) => {
                        st.status = MissionStatus::Failed;
                        st.error = Some(e.to_string());
                    }
                }
                st.clone()
            };
            publish(&mission, &StreamEvent::Finished { state: snapshot });
        })
    }));
    Ok(Json(json!({"id": id})))
}

fn mission(s: &AppState, id: u64) -> Result<Arc<Mission>, ApiError> {
    s.missions
        .lock()
        .expect("missions lock")
        .get(&id)
        .cloned()
        .ok_or_else(|| ApiError(StatusCode::NOT_FOUND, format!("no mission {id}")))
}

async fn get_mission(State(s): St, Path(id): Path<u64>) -> Result<Json<Value>, ApiError> {
    let st = mission(&s, id)?.state.lock().expect("mission lock").clone();
    Ok(Json(json!(st)))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AnswerReq {
    text: String,
    /// The question this answers (`question.id`); without it, the open question.
    #[serde(default)]
    question_id: Option<u64>,
    /// The answer came from speech recognition: a passable it gives is read back.
    #[serde(default)]
    spoken: bool,
}

async fn answer(
    State(s): St,
    headers: HeaderMap,
    Path(id): Path<u64>,
    req: Result<Json<AnswerReq>, JsonRejection>,
) -> Result<Json<Value>, ApiError> {
    s.authorise(&headers)?;
    let req = body(req)?;
    let m = mission(&s, id)?;
    if req.text.len() > 2000 {
        return Err(bad("`text` is longer than 2000 characters"));
    }
    let open = m.answers.question().map(|q| q.id);
    let qid = req.question_id.or(open).ok_or_else(|| {
        ApiError(
            StatusCode::CONFLICT,
            "the robot is not asking anything now".into(),
        )
    })?;
    let reply = Reply {
        text: req.text,
        spoken: req.spoken,
    };
    m.answers.answer(qid, reply).map_err(|e| match e {
        AnswerRejected::Closed => ApiError(StatusCode::CONFLICT, "the mission has ended".into()),
        other => ApiError(StatusCode::CONFLICT, other.to_string()),
    })?;
    {
        // Only if the session has not already opened its next question.
        let mut st = m.state.lock().expect("mission lock");
        if st.question.as_ref().map(|q| q.id) == Some(qid) {
            st.status = MissionStatus::Planning;
            st.question = None;
        }
    }
    Ok(Json(json!({"ok": true})))
}

/// Flies a simulated UAV along the plan at 1 m/s, streaming its position at 25 Hz.
async fn execute(
    State(s): St,
    headers: HeaderMap,
    Path(id): Path<u64>,
) -> Result<Json<Value>, ApiError> {
    s.authorise(&headers)?;
    let m = mission(&s, id)?;
    let pts: Vec<[f64; 2]> = {
        let mut st = m.state.lock().expect("mission lock");
        let legs = match (&st.status, &st.outcome) {
            (MissionStatus::Done, Some(o)) => o.legs.clone(),
            _ => {
                return Err(ApiError(
                    StatusCode::CONFLICT,
                    "there is no complete plan to execute".into(),
                ))
            }
        };
        st.status = MissionStatus::Executing;
        legs.iter()
            .filter_map(|l| l.path.as_ref())
            .flat_map(|p| p.waypoints.iter().copied())
            .collect()
    };
    tokio::spawn(async move {
        let speed = 1.0;
        let dt = 0.04;
        let mut tick = tokio::time::interval(Duration::from_secs_f64(dt));
        for w in pts.windows(2) {
            let len = coplan_core::scene::distance(w[0], w[1]);
            let steps = (len / (speed * dt)).ceil().max(1.0) as usize;
            for k in 1..=steps {
                tick.tick().await;
                let f = k as f64 / steps as f64;
                let p = [
                    w[0][0] + f * (w[1][0] - w[0][0]),
                    w[0][1] + f * (w[1][1] - w[0][1]),
                ];
                m.state.lock().expect("mission lock").uav = Some(p);
                publish(&m, &StreamEvent::Uav { pos: p });
            }
        }
        m.state.lock().expect("mission lock").status = MissionStatus::Executed;
        publish(&m, &StreamEvent::Executed);
    });
    Ok(Json(json!({"ok": true})))
}

async fn stream(mut socket: WebSocket, snapshot: String, mut rx: broadcast::Receiver<String>) {
    if socket.send(Message::Text(snapshot)).await.is_err() {
        return;
    }
    loop {
        tokio::select! {
            ev = rx.recv() => match ev {
                Ok(text) => if socket.send(Message::Text(text)).await.is_err() { return },
                Err(broadcast::error::RecvError::Lagged(_)) => continue,
                Err(broadcast::error::RecvError::Closed) => return,
            },
            msg = socket.recv() => match msg {
                Some(Ok(Message::Close(_))) | None | Some(Err(_)) => return,
                _ => {}
            },
        }
    }
}

async fn mission_ws(
    State(s): St,
    Path(id): Path<u64>,
    ws: WebSocketUpgrade,
) -> Result<Response, ApiError> {
    let m = mission(&s, id)?;
    let state = m.state.lock().expect("mission lock").clone();
    let snapshot = StreamEvent::MissionSnapshot { state }.text();
    let rx = m.events.subscribe();
    Ok(ws.on_upgrade(move |socket| stream(socket, snapshot, rx)))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SimReq {
    layout: String,
    human: String,
    #[serde(default = "one")]
    operator: u8,
    policy: String,
    #[serde(default)]
    seed: u64,
}

fn one() -> u8 {
    1
}

async fn start_sim(
    State(s): St,
    headers: HeaderMap,
    req: Result<Json<SimReq>, JsonRejection>,
) -> Result<Json<Value>, ApiError> {
    s.authorise(&headers)?;
    let req = body(req)?;
    let layout = s
        .config
        .layouts
        .iter()
        .find(|l| l.name == req.layout)
        .cloned()
        .ok_or_else(|| bad(format!("`layout` {:?}: no such layout", req.layout)))?;
    // `manual` is the one name that is not a behaviour pattern: the page drives the human.
    let manual = req.human == "manual";
    let pattern = if manual {
        Pattern::RationalA
    } else {
        req.human
            .parse::<Pattern>()
            .map_err(|e| bad(format!("`human`: {e} (or manual)")))?
    };
    let policy = req
        .policy
        .parse::<Policy>()
        .map_err(|e| bad(format!("`policy`: {e}")))?;
    let ep = Episode::new(&layout, pattern, req.operator, policy, req.seed)
        .map_err(|e| bad(e.to_string()))?;
    let id = s.next.fetch_add(1, Ordering::Relaxed);
    let (events, _) = broadcast::channel(512);
    let (tx, mut rx) = tokio::sync::mpsc::channel(16);
    let sim = Arc::new(Sim {
        layout: layout.name.clone(),
        state: Mutex::new(SimState {
            id,
            kind: Kind::Sim,
            status: SimStatus::Running,
            layout: layout.name.clone(),
            state: None,
            metrics: None,
        }),
        events,
        commands: tx,
    });
    s.sims.lock().expect("sims lock").insert(id, sim.clone());
    let ids: Vec<String> = layout.tasks.iter().map(|t| t.id.clone()).collect();
    tokio::spawn(async move {
        let mut w = World::new(&ep);
        if manual {
            w.set_human_goal(None);
        }
        let mut tick = tokio::time::interval(Duration::from_millis(10));
        let mut k = 0u64;
        loop {
            tick.tick().await;
            while let Ok(cmd) = rx.try_recv() {
                match cmd {
                    HumanCommand::Goal(g) => w.set_human_goal(g),
                    HumanCommand::Point(p) => w.set_human_point(p),
                }
            }
            w.step();
            k += 1;
            let done = w.finished();
            if k % 4 == 0 || done {
                let (task, reason) = w.robot_target();
                let frame = SimFrame {
                    t: w.time(),
                    robot: w.r_agent.pos,
                    human: w.h_agent.pos,
                    intent: IntentReport::new(&ids, w.belief()).with_robot(&ids, task, reason),
                    human_goal: w.human_goal().map(|i| ids[i].clone()),
                    completed: completed_ids(&ids, w.completed()),
                };
                let text = StreamEvent::State(frame.clone()).text();
                {
                    let mut st = sim.state.lock().expect("sim lock");
                    st.state = Some(frame);
                    if done {
                        st.status = SimStatus::Done;
                    }
                }
                let _ = sim.events.send(text);
            }
            if done {
                let r = w.result();
                let metrics = SimMetrics {
                    completion_time: r.completion_time,
                    timed_out: r.timed_out,
                    total_distance: r.total_distance,
                    human_distance: r.human_distance,
                    avg_true_prob: r.intent.avg_true_prob,
                    top1: r.intent.top1,
                };
                sim.state.lock().expect("sim lock").metrics = Some(metrics.clone());
                let _ = sim.events.send(StreamEvent::Done(metrics).text());
                return;
            }
        }
    });
    Ok(Json(json!({"id": id})))
}

fn sim(s: &AppState, id: u64) -> Result<Arc<Sim>, ApiError> {
    s.sims
        .lock()
        .expect("sims lock")
        .get(&id)
        .cloned()
        .ok_or_else(|| ApiError(StatusCode::NOT_FOUND, format!("no episode {id}")))
}

async fn get_sim(State(s): St, Path(id): Path<u64>) -> Result<Json<Value>, ApiError> {
    let st = sim(&s, id)?.state.lock().expect("sim lock").clone();
    Ok(Json(json!(st)))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct HumanReq {
    #[serde(default)]
    target: Option<String>,
    /// A point to head for instead of a task (arrow-key driving).
    #[serde(default)]
    point: Option<[f64; 2]>,
}

async fn sim_human(
    State(s): St,
    headers: HeaderMap,
    Path(id): Path<u64>,
    req: Result<Json<HumanReq>, JsonRejection>,
) -> Result<Json<Value>, ApiError> {
    s.authorise(&headers)?;
    let req = body(req)?;
    let sm = sim(&s, id)?;
    let layout = s.config.layouts.iter().find(|l| l.name == sm.layout);
    let cmd = match (&req.target, req.point) {
        (Some(_), Some(_)) => return Err(bad("give `target` or `point`, not both")),
        (None, Some(p)) => {
            let inside =
                layout.is_some_and(|l| p.iter().all(|v| v.is_finite()) && l.arena.contains(p));
            if !inside {
                return Err(bad(format!("`point` {p:?} lies outside the arena")));
            }
            HumanCommand::Point(p)
        }
        (None, None) => HumanCommand::Goal(None),
        (Some(t), None) => HumanCommand::Goal(Some(
            layout
                .and_then(|l| l.task_index(t))
                .ok_or_else(|| bad(format!("`target` {t:?}: no such task")))?,
        )),
    };
    sm.commands
        .send(cmd)
        .await
        .map_err(|_| ApiError(StatusCode::CONFLICT, "the episode has ended".into()))?;
    Ok(Json(json!({"ok": true})))
}

async fn sim_ws(
    State(s): St,
    Path(id): Path<u64>,
    ws: WebSocketUpgrade,
) -> Result<Response, ApiError> {
    let sm = sim(&s, id)?;
    let state = sm.state.lock().expect("sim lock").clone();
    let snapshot = StreamEvent::SimSnapshot { state }.text();
    let rx = sm.events.subscribe();
    Ok(ws.on_upgrade(move |socket| stream(socket, snapshot, rx)))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SpeakReq {
    text: String,
}

async fn synthesize(
    State(s): St,
    req: Result<Json<SpeakReq>, JsonRejection>,
) -> Result<Response, ApiError> {
    let req = body(req)?;
    if req.text.trim().is_empty() || req.text.len() > 2000 {
        return Err(bad("`text` must be 1 to 2000 characters"));
    }
    let tts = s.config.tts.clone();
    let wav = tokio::task::spawn_blocking(move || tts.synthesize(&req.text))
        .await
        .map_err(|e| ApiError(StatusCode::INTERNAL_SERVER_ERROR, e.to_string()))?
        .map_err(|e| ApiError(StatusCode::SERVICE_UNAVAILABLE, e))?;
    Ok(([(header::CONTENT_TYPE, "audio/wav")], wav).into_response())
}

async fn transcribe(
    State(s): St,
    headers: HeaderMap,
    audio: axum::body::Bytes,
) -> Result<Json<Value>, ApiError> {
    s.authorise(&headers)?;
    if audio.is_empty() {
        return Err(bad("the body must be a WAV recording"));
    }
    let stt = s.config.stt.clone();
    let text = tokio::task::spawn_blocking(move || stt.transcribe(&audio))
        .await
        .map_err(|e| ApiError(StatusCode::INTERNAL_SERVER_ERROR, e.to_string()))?
        .map_err(|e| ApiError(StatusCode::SERVICE_UNAVAILABLE, e))?;
    Ok(Json(json!({"text": text})))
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
