//! Mode-1 missions: a dialogue session per mission on the session pool, its questions bound to
//! their answers by id, its state and stream, and the simulated flight of its plan.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use axum::body::Bytes;
use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::extract::{Path, State};
use axum::http::StatusCode;
use axum::response::Response;
use axum::Json;
use coplan_core::Costs;
use coplan_dialogue::{
    channel, session, AnswerRejected, Answerer, Claim, Config, DialogueError, Event, HumanError,
    KnowledgeBase, Offline, Outcome, Recorder, Reply, Strategy, Topic,
};
use serde::Deserialize;
use serde_json::{json, Value};
use tokio::sync::broadcast;

use crate::app::AppState;
use crate::guard::{bad, json_object, ApiError};
use crate::live::MissionRun;
use crate::state::{Kind, MissionState, MissionStatus, StreamEvent};

type St = State<Arc<AppState>>;

impl MissionRun {
    /// When it stopped needing anything (planned, failed, expired, flown), if it has.
    pub fn ended(&self) -> Option<Instant> {
        *self.ended.lock().expect("mission lock")
    }

    fn end(&self) {
        *self.ended.lock().expect("mission lock") = Some(Instant::now());
    }

    fn live(&self) -> bool {
        matches!(
            self.state.lock().expect("mission lock").status,
            MissionStatus::Planning | MissionStatus::Asking
        )
    }
}

fn publish(m: &MissionRun, event: &StreamEvent) {
    let _ = m.events.send(event.text());
}

/// Forwards the session's events to the page and keeps the transcript.
struct Forward(Arc<MissionRun>);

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

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MissionReq {
    instruction: String,
    #[serde(default)]
    strategy: Option<String>,
    /// The instruction came from speech recognition (a "through X" in it is read back).
    #[serde(default)]
    spoken: bool,
    /// λ1, the cost of one question; absent: the server's (`coplan serve --query-cost`).
    #[serde(default)]
    query_cost: Option<f64>,
    /// λ2, the cost of verifying one object; absent: the server's.
    #[serde(default)]
    verify_cost: Option<f64>,
    /// μ, the price of flying per metre of path cost (value of information); absent: the
    /// server's default (`coplan serve --distance-cost`).
    #[serde(default)]
    distance_cost: Option<f64>,
    /// The exact solver's limit on relevant objects; absent: the server's.
    #[serde(default)]
    exact_limit: Option<usize>,
}

impl MissionReq {
    /// The request's costs over the server's, checked by the core.
    fn costs(&self, base: Costs) -> Result<Costs, ApiError> {
        let costs = Costs {
            query: self.query_cost.unwrap_or(base.query),
            verify: self.verify_cost.unwrap_or(base.verify),
            distance: self.distance_cost.or(base.distance),
        };
        costs.validate().map_err(|e| bad(e.to_string()))?;
        Ok(costs)
    }
}

impl MissionReq {
    /// The instruction checked and the strategy read (the proposed one when absent).
    fn strategy(&self) -> Result<Strategy, ApiError> {
        if self.instruction.trim().is_empty() {
            return Err(bad("`instruction` must not be empty"));
        }
        if self.instruction.len() > crate::MAX_TEXT {
            return Err(bad(format!(
                "`instruction` is longer than {} characters",
                crate::MAX_TEXT
            )));
        }
        Ok(match self.strategy.as_deref() {
            None => Strategy::Proposed,
            Some(n) => n
                .parse::<Strategy>()
                .map_err(|e| bad(format!("`strategy`: {e}")))?,
        })
    }
}

/// Forgets expired missions, then refuses a new one (429) when the live ones are at the limit.
fn check_capacity(s: &AppState) -> Result<(), ApiError> {
    s.sweep();
    let live = s
        .missions
        .lock()
        .expect("missions lock")
        .values()
        .filter(|m| m.live())
        .count();
    if live >= s.config.max_live_missions {
        return Err(ApiError(
            StatusCode::TOO_MANY_REQUESTS,
            format!(
                "{live} missions are already planning or waiting for answers (the limit): answer or let them expire first"
            ),
        ));
    }
    Ok(())
}

impl MissionRun {
    /// Mission `id` planning `instruction` with `strategy`, its answers going to `answers`.
    fn new(id: u64, instruction: String, strategy: Strategy, answers: Answerer) -> MissionRun {
        let (events, _) = broadcast::channel(256);
        MissionRun {
            state: Mutex::new(MissionState {
                id,
                kind: Kind::Mission,
                status: MissionStatus::Planning,
                instruction,
                strategy,
                transcript: Vec::new(),
                question: None,
                outcome: None,
                error: None,
                uav: None,
            }),
            events,
            answers,
            ended: Mutex::new(None),
        }
    }

    /// The session's result into the state (done, no safe path, expired or failed); returns
    /// the state then.
    fn settle(&self, r: Result<Outcome, DialogueError>) -> MissionState {
        let mut st = self.state.lock().expect("mission lock");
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
            Err(DialogueError::Human(HumanError::Timeout { seconds })) => {
                st.status = MissionStatus::Expired;
                st.error = Some(format!("no answer within {seconds} s: the mission expired"));
            }
            Err(e) => {
                st.status = MissionStatus::Failed;
                st.error = Some(e.to_string());
            }
        }
        st.clone()
    }
}

/// `POST /api/missions`: starts the dialogue.
pub async fn start(State(s): St, body: Bytes) -> Result<Json<Value>, ApiError> {
    let req: MissionReq = json_object(&body)?;
    let strategy = req.strategy()?;
    let costs = req.costs(s.config.costs)?;
    let exact_limit = req.exact_limit.unwrap_or(s.config.exact_limit);
    check_capacity(&s)?;
    let id = s.next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let (human, answers) = channel(s.config.answer_timeout);
    let mission = Arc::new(MissionRun::new(
        id,
        req.instruction.clone(),
        strategy,
        answers,
    ));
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
                costs,
                exact_limit,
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
            let snapshot = mission.settle(r);
            mission.end();
            publish(&mission, &StreamEvent::Finished { state: snapshot });
        })
    }));
    Ok(Json(json!({"id": id})))
}

fn mission(s: &AppState, id: u64) -> Result<Arc<MissionRun>, ApiError> {
    s.missions
        .lock()
        .expect("missions lock")
        .get(&id)
        .cloned()
        .ok_or_else(|| ApiError(StatusCode::NOT_FOUND, format!("no mission {id}")))
}

/// `GET /api/missions/{id}`.
pub async fn get(State(s): St, Path(id): Path<u64>) -> Result<Json<Value>, ApiError> {
    let st = mission(&s, id)?.state.lock().expect("mission lock").clone();
    Ok(Json(json!(st)))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AnswerReq {
    text: String,
    /// The question this answers (`question.id`).
    question_id: u64,
    /// The answer came from speech recognition: a passable it gives is read back.
    #[serde(default)]
    spoken: bool,
}

/// `POST /api/missions/{id}/answer`: answers question `question_id`; 409 for any other.
pub async fn answer(
    State(s): St,
    Path(id): Path<u64>,
    body: Bytes,
) -> Result<Json<Value>, ApiError> {
    let req: AnswerReq = json_object(&body)?;
    let m = mission(&s, id)?;
    if req.text.len() > crate::MAX_TEXT {
        return Err(bad(format!(
            "`text` is longer than {} characters",
            crate::MAX_TEXT
        )));
    }
    let qid = req.question_id;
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

/// `POST /api/missions/{id}/execute`: flies a simulated UAV along the plan at 1 m/s, streaming
/// its position at 25 Hz.
pub async fn execute(State(s): St, Path(id): Path<u64>) -> Result<Json<Value>, ApiError> {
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
    // Flying: not finished while it flies.
    *m.ended.lock().expect("mission lock") = None;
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
        m.end();
        publish(&m, &StreamEvent::Executed);
    });
    Ok(Json(json!({"ok": true})))
}

/// Sends `snapshot`, then every event of `rx`, until either side closes.
pub async fn stream(mut socket: WebSocket, snapshot: String, mut rx: broadcast::Receiver<String>) {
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

/// `GET /api/missions/{id}/ws`.
pub async fn ws(
    State(s): St,
    Path(id): Path<u64>,
    ws: WebSocketUpgrade,
) -> Result<Response, ApiError> {
    let m = mission(&s, id)?;
    let state = m.state.lock().expect("mission lock").clone();
    let snapshot = StreamEvent::MissionSnapshot { state }.text();
    let rx = m.events.subscribe();
    crate::ws::upgrade(&s, ws, move |socket| stream(socket, snapshot, rx))
}

impl MissionRun {
    /// The objects the open question is about, and whether it takes a yes or no (not a
    /// "which one?"), if a question is open.
    pub(crate) fn open_question_objects(&self) -> Option<(Vec<String>, bool)> {
        let st = self.state.lock().expect("mission lock");
        st.question.as_ref().map(|q| {
            let yes_no = !matches!(q.topic, Topic::Target { .. });
            (question_objects(&q.topic), yes_no)
        })
    }
}

/// The objects a question is about (its candidates, or the objects whose passability or
/// identity it asks), for the recogniser's per-question grammar.
pub fn question_objects(topic: &Topic) -> Vec<String> {
    match topic {
        Topic::Target { candidates, .. } => candidates.clone(),
        Topic::Passability { objects } => objects.clone(),
        Topic::ReadBack { claim } => match claim {
            Claim::Passable { objects } => objects.clone(),
            Claim::Target { object, .. } => vec![object.clone()],
            Claim::MayChoose { candidates, .. } => candidates.clone(),
            Claim::Plan { stops } => stops.iter().filter(|s| *s != "start").cloned().collect(),
        },
    }
}
