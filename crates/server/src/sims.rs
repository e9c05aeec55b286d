//! Mode-2 episodes: a `coplan_sim::World` stepped at real speed, its frames streamed at 25 Hz, a
//! human the page can drive.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use axum::body::Bytes;
use axum::extract::ws::WebSocketUpgrade;
use axum::extract::{Path, State};
use axum::http::StatusCode;
use axum::response::Response;
use axum::Json;
use coplan_core::intent::{Evidence, IntentParams, Policy};
use coplan_core::wire::{completed_ids, IntentReport};
use coplan_sim::{Episode, Pattern, World};
use serde::Deserialize;
use serde_json::{json, Value};
use tokio::sync::broadcast;

use crate::guard::{bad, json_object, ApiError};
use crate::missions::stream;
use crate::state::{Kind, SimFrame, SimMetrics, SimState, SimStatus, StreamEvent};
use crate::AppState;

type St = State<Arc<AppState>>;

/// One episode.
pub struct Sim {
    layout: String,
    state: Mutex<SimState>,
    events: broadcast::Sender<String>,
    commands: tokio::sync::mpsc::Sender<HumanCommand>,
    ended: Mutex<Option<Instant>>,
}

impl Sim {
    /// When it finished, if it has.
    pub fn ended(&self) -> Option<Instant> {
        *self.ended.lock().expect("sim lock")
    }
}

/// A command for a manually driven human.
#[derive(Debug, Clone, Copy)]
enum HumanCommand {
    /// Head for this task (or stop).
    Goal(Option<usize>),
    /// Head for this point.
    Point([f64; 2]),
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
    /// `raw` (the paper's formula) or `normalised`; the server's `--evidence` by default.
    #[serde(default)]
    evidence: Option<String>,
}

fn one() -> u8 {
    1
}

/// `POST /api/sims`: starts an episode at real speed.
pub async fn start(State(s): St, body: Bytes) -> Result<Json<Value>, ApiError> {
    let req: SimReq = json_object(&body)?;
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
    let evidence = match &req.evidence {
        None => s.config.evidence,
        Some(e) => e
            .parse::<Evidence>()
            .map_err(|e| bad(format!("`evidence`: {e}")))?,
    };
    let ep = Episode::new(&layout, pattern, req.operator, policy, req.seed)
        .and_then(|ep| {
            let intent = IntentParams {
                evidence,
                ..ep.intent
            };
            ep.with_intent(intent)
        })
        .map_err(|e| bad(e.to_string()))?;
    s.sweep();
    let running = s
        .sims
        .lock()
        .expect("sims lock")
        .values()
        .filter(|x| x.ended().is_none())
        .count();
    if running >= s.config.max_live_sims {
        return Err(ApiError(
            StatusCode::TOO_MANY_REQUESTS,
            format!("{running} episodes are already running (the limit): wait for one to finish"),
        ));
    }
    let id = s.next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let (events, _) = broadcast::channel(512);
    let (tx, rx) = tokio::sync::mpsc::channel(16);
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
        ended: Mutex::new(None),
    });
    s.sims.lock().expect("sims lock").insert(id, sim.clone());
    let ids: Vec<String> = layout.tasks.iter().map(|t| t.id.clone()).collect();
    tokio::spawn(run(ep, sim, ids, manual, rx));
    Ok(Json(json!({"id": id})))
}

/// Steps the world every 10 ms and publishes a frame every 40 ms, until the episode ends.
async fn run(
    ep: Episode,
    sim: Arc<Sim>,
    ids: Vec<String>,
    manual: bool,
    mut rx: tokio::sync::mpsc::Receiver<HumanCommand>,
) {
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
            *sim.ended.lock().expect("sim lock") = Some(Instant::now());
            let _ = sim.events.send(StreamEvent::Done(metrics).text());
            return;
        }
    }
}

fn sim(s: &AppState, id: u64) -> Result<Arc<Sim>, ApiError> {
    s.sims
        .lock()
        .expect("sims lock")
        .get(&id)
        .cloned()
        .ok_or_else(|| ApiError(StatusCode::NOT_FOUND, format!("no episode {id}")))
}

/// `GET /api/sims/{id}`.
pub async fn get(State(s): St, Path(id): Path<u64>) -> Result<Json<Value>, ApiError> {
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

/// `POST /api/sims/{id}/human`: drives the human.
pub async fn human(
    State(s): St,
    Path(id): Path<u64>,
    body: Bytes,
) -> Result<Json<Value>, ApiError> {
    let req: HumanReq = json_object(&body)?;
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

/// `GET /api/sims/{id}/ws`.
pub async fn ws(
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
