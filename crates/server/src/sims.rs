//! Mode-2 episodes: a `coplan_sim::World` stepped at real speed, its frames streamed at 25 Hz, a
//! human the page can drive, and (with `ask`, beyond the paper) the robot's questions about the
//! human's target, answered by the page's operator or by the simulated human.
//!
//! An answer names the question it answers, and is refused unless that question is still open,
//! so a late click can never be taken for the next question. Typed words are read by the
//! dialogue layer's strict reader; the read-back says what the robot will go by, and an unclear
//! answer changes nothing (an answer is evidence for the belief, never an order).

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use axum::body::Bytes;
use axum::extract::ws::WebSocketUpgrade;
use axum::extract::{Path, State};
use axum::http::StatusCode;
use axum::response::Response;
use axum::Json;
use coplan_core::escalate::{Ask, EscalationParams, Reply};
use coplan_core::intent::{Evidence, IntentParams, Policy};
use coplan_core::wire::{completed_ids, IntentReport};
use coplan_dialogue::intent_question::{ask_text, read_back, read_reply};
use coplan_sim::{Answers, Asked, Asking, Episode, Layout, Pattern, SimError, TeamEpisode, World};
use serde::Deserialize;
use serde_json::{json, Value};
use tokio::sync::broadcast;

use crate::app::AppState;
use crate::guard::{bad, json_object, ApiError};
use crate::live::{HumanCommand, Said, Sim};
use crate::missions::stream;
use crate::state::{
    Kind, SimFrame, SimMetrics, SimQuestion, SimReading, SimState, SimStatus, StreamEvent,
};

type St = State<Arc<AppState>>;

impl Sim {
    /// When it finished, if it has.
    pub fn ended(&self) -> Option<Instant> {
        *self.ended.lock().expect("sim lock")
    }
}

/// `ask` of a request: the asking rule's settings (the core's defaults where absent).
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct AskReq {
    /// The operator's distraction by a question, seconds.
    #[serde(default)]
    question_cost: Option<f64>,
    /// The expected time until the answer, seconds.
    #[serde(default)]
    response_delay: Option<f64>,
    /// How long the belief must stay ambiguous before a question, seconds.
    #[serde(default)]
    min_dwell: Option<f64>,
    /// The shortest time between questions, seconds.
    #[serde(default)]
    cooldown: Option<f64>,
    /// How long a question waits for its answer, seconds.
    #[serde(default)]
    answer_timeout: Option<f64>,
    /// `operator` (the page answers; the default) or `simulated` (the simulated human does).
    #[serde(default)]
    answers: Option<String>,
}

impl AskReq {
    fn asking(&self) -> Result<Asking, ApiError> {
        let d = EscalationParams::default();
        let rule = EscalationParams {
            question_cost: self.question_cost.unwrap_or(d.question_cost),
            response_delay: self.response_delay.unwrap_or(d.response_delay),
            min_dwell: self.min_dwell.unwrap_or(d.min_dwell),
            cooldown: self.cooldown.unwrap_or(d.cooldown),
            answer_timeout: self.answer_timeout.unwrap_or(d.answer_timeout),
            ..d
        };
        let answers = match self.answers.as_deref() {
            None | Some("operator") => Answers::Outside,
            Some("simulated") => Answers::Simulated,
            Some(other) => {
                return Err(bad(format!(
                    "`ask.answers` {other:?}: expected operator or simulated"
                )))
            }
        };
        Ok(Asking {
            rule,
            answers,
            ..Asking::default()
        })
    }
}

/// `layout` of a request: a layout the server has, by name, or a whole layout file's JSON
/// (single-agent or team; validated as `coplan sim` validates a file).
#[derive(Deserialize)]
#[serde(untagged)]
enum LayoutReq {
    /// A layout of `GET /api/layouts`, by its name.
    Name(String),
    /// A layout file's JSON object.
    Inline(Box<serde_json::Map<String, Value>>),
}

impl LayoutReq {
    /// The layout, or a 400 naming the field (`layout`, or `layout.humans`, …, for an inline one).
    fn resolve(&self, s: &AppState) -> Result<Layout, ApiError> {
        match self {
            LayoutReq::Name(name) => s
                .config
                .layouts
                .iter()
                .find(|l| &l.name == name)
                .cloned()
                .ok_or_else(|| bad(format!("`layout` {name:?}: no such layout"))),
            LayoutReq::Inline(v) => {
                let text = Value::Object((**v).clone()).to_string();
                Layout::from_json(&text).map_err(|e| bad(layout_error(&e)))
            }
        }
    }
}

/// An inline layout's error with its field under `layout.`.
fn layout_error(e: &SimError) -> String {
    match e {
        SimError::Invalid { field, reason } => format!("`layout.{field}`: {reason}"),
        SimError::Parse { path, message } if !path.is_empty() && path != "." => {
            format!("`layout.{path}`: {message}")
        }
        other => format!("`layout`: {other}"),
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SimReq {
    layout: LayoutReq,
    human: String,
    #[serde(default = "one")]
    operator: u8,
    policy: String,
    #[serde(default)]
    seed: u64,
    /// The intent parameters; each absent one is the server's (`coplan serve --alpha`, …).
    #[serde(default)]
    alpha: Option<f64>,
    #[serde(default)]
    beta: Option<f64>,
    #[serde(default)]
    gamma: Option<f64>,
    #[serde(default)]
    epsilon: Option<f64>,
    /// `raw` (the paper's formula) or `normalised`.
    #[serde(default)]
    evidence: Option<String>,
    #[serde(default)]
    tau_intent: Option<f64>,
    /// Beyond the paper: let the robot ask about the human's target (`{}` for the defaults).
    #[serde(default)]
    ask: Option<AskReq>,
}

fn one() -> u8 {
    1
}

impl SimReq {
    /// The request's intent parameters over the server's (checked by the episode, in the core).
    fn intent(&self, base: IntentParams) -> Result<IntentParams, ApiError> {
        let evidence = match &self.evidence {
            None => base.evidence,
            Some(e) => e
                .parse::<Evidence>()
                .map_err(|e| bad(format!("`evidence`: {e}")))?,
        };
        Ok(IntentParams {
            alpha: self.alpha.unwrap_or(base.alpha),
            beta: self.beta.unwrap_or(base.beta),
            gamma: self.gamma.unwrap_or(base.gamma),
            epsilon: self.epsilon.unwrap_or(base.epsilon),
            evidence,
            tau_intent: self.tau_intent.unwrap_or(base.tau_intent),
        })
    }
}

/// `POST /api/sims`: starts an episode at real speed (a team episode on a team layout).
pub async fn start(State(s): St, body: Bytes) -> Result<Json<Value>, ApiError> {
    let req: SimReq = json_object(&body)?;
    let layout = req.layout.resolve(&s)?;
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
    let intent = req.intent(s.config.intent)?;
    if layout.is_team() {
        let ep = team_episode(&req, &layout, pattern, policy, intent, manual)?;
        let (id, sim, _) = register(&s, &layout)?;
        tokio::spawn(crate::team::run(ep, sim, task_ids(&layout)));
        return Ok(Json(json!({"id": id})));
    }
    let ep = Episode::new(&layout, pattern, req.operator, policy, req.seed)
        .and_then(|ep| ep.with_intent(intent))
        .map_err(|e| bad(e.to_string()))?;
    let ep =
        match &req.ask {
            None => ep,
            Some(a) if manual && a.answers.as_deref() == Some("simulated") => return Err(bad(
                "`ask.answers` simulated: a manual human has no simulated answers (use operator)",
            )),
            Some(a) => ep
                .with_asking(a.asking()?)
                .map_err(|e| bad(format!("`ask`: {e}")))?,
        };
    let (id, sim, rx) = register(&s, &layout)?;
    tokio::spawn(run(ep, sim, task_ids(&layout), manual, rx));
    Ok(Json(json!({"id": id})))
}

fn task_ids(layout: &Layout) -> Vec<String> {
    layout.tasks.iter().map(|t| t.id.clone()).collect()
}

/// A team layout's episode: every human with the request's pattern; the one-human features
/// (a manual human, the robot's questions) refused by name.
fn team_episode(
    req: &SimReq,
    layout: &Layout,
    pattern: Pattern,
    policy: Policy,
    intent: IntentParams,
    manual: bool,
) -> Result<TeamEpisode, ApiError> {
    let (h, r) = (layout.human_starts().len(), layout.robot_starts().len());
    if manual {
        return Err(bad(format!(
            "`human` manual: layout {:?} is a team ({h} humans, {r} robots) whose humans are \
             simulated; give a behaviour (rational-a, rational-b, ambiguous)",
            layout.name
        )));
    }
    if req.ask.is_some() {
        return Err(bad(format!(
            "`ask`: the robot's questions are for one human and one robot; layout {:?} is a \
             team ({h} humans, {r} robots)",
            layout.name
        )));
    }
    TeamEpisode::new(layout, pattern, req.operator, policy, req.seed)
        .and_then(|ep| ep.with_intent(intent))
        .map_err(|e| bad(e.to_string()))
}

type Commands = tokio::sync::mpsc::Receiver<HumanCommand>;

/// Registers a new episode on `layout` (429 beyond the cap of running ones): its id, its
/// handle, and the receiver of its commands.
fn register(s: &AppState, layout: &Layout) -> Result<(u64, Arc<Sim>, Commands), ApiError> {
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
        layout: layout.clone(),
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
    Ok((id, sim, rx))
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
    let mut talk = Talk::default();
    loop {
        tick.tick().await;
        while let Ok(cmd) = rx.try_recv() {
            match cmd {
                HumanCommand::Goal(g) => w.set_human_goal(g),
                HumanCommand::Point(p) => w.set_human_point(p),
                HumanCommand::Answer { number, said, done } => {
                    let r = operator_answer(&mut w, &ids, number, said);
                    if let Ok(reading) = &r {
                        let ev = StreamEvent::SimAnswer {
                            question_id: number,
                            reading: reading.clone(),
                        };
                        let _ = sim.events.send(ev.text());
                    }
                    let _ = done.send(r);
                }
            }
        }
        w.step();
        k += 1;
        for ev in talk.events(&w, &ep, &ids) {
            let _ = sim.events.send(ev.text());
        }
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
                question: w
                    .open_question()
                    .map(|(n, q)| question_view(n, &q, &ep, &ids)),
                questions: w.questions().len(),
                team: None,
            };
            sim.publish_frame(frame, done);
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
                questions: r.questions.len(),
                robot_distances: None,
                human_distances: None,
            };
            sim.finish(metrics);
            return;
        }
    }
}

/// The question as the page shows it.
fn question_view(number: usize, q: &Asked, ep: &Episode, ids: &[String]) -> SimQuestion {
    let timeout = ep.asking.map_or(0.0, |a| a.rule.answer_timeout);
    SimQuestion {
        id: number,
        text: ask_text(q.ask, ids),
        kind: match q.ask {
            Ask::Confirm(_) => "confirm",
            Ask::Choose(..) => "choose",
        },
        tasks: q
            .ask
            .tasks()
            .into_iter()
            .flatten()
            .map(|i| ids[i].clone())
            .collect(),
        asked_at: q.t,
        open_until: q.t + timeout,
    }
}

/// How `reply` to `answer` reads (`None`: no answer came in time).
fn reading(answer: Option<&str>, reply: Option<Reply>, ids: &[String]) -> SimReading {
    let (reading, task, text) = match reply {
        None => (
            "timeout",
            None,
            "No answer in time, so nothing changes: I will go by how you move.".to_string(),
        ),
        Some(r) => {
            let (kind, task) = match r {
                Reply::Taking(i) => ("taking", Some(ids[i].clone())),
                Reply::NotTaking(i) => ("not_taking", Some(ids[i].clone())),
                Reply::DontKnow => ("dont_know", None),
            };
            (kind, task, read_back(r, ids))
        }
    };
    SimReading {
        answer: answer.map(String::from),
        reading,
        task,
        text,
    }
}

/// Enters the operator's answer to question `number`, read against the question it answers;
/// anything but the open question is refused by the world.
fn operator_answer(
    w: &mut World<'_>,
    ids: &[String],
    number: usize,
    said: Said,
) -> Result<SimReading, String> {
    let ask = w
        .open_question()
        .filter(|(n, _)| *n == number)
        .map(|(_, q)| q.ask);
    let (answer, reply) = match (said, ask) {
        (Said::Text(t), Some(ask)) => {
            let r = read_reply(ask, &t, ids);
            (t, r)
        }
        (Said::Text(t), None) => (t, Reply::DontKnow),
        (Said::Task(i), _) => (ids[i].clone(), Reply::Taking(i)),
    };
    w.answer_question(number, reply)
        .map_err(|e| e.to_string())?;
    Ok(reading(Some(&answer), Some(reply), ids))
}

/// What the episode has said about questions so far, to announce each question once, the
/// simulated human's answers when they arrive, and a question that timed out unanswered.
#[derive(Default)]
struct Talk {
    /// Questions announced.
    announced: usize,
    /// Questions whose fate (answer or timeout) was announced.
    settled: usize,
}

impl Talk {
    fn events(&mut self, w: &World<'_>, ep: &Episode, ids: &[String]) -> Vec<StreamEvent> {
        let mut out = Vec::new();
        let qs = w.questions();
        let Some(asking) = ep.asking else {
            return out;
        };
        while self.announced < qs.len() {
            let q = qs[self.announced];
            self.announced += 1;
            out.push(StreamEvent::SimQuestion {
                question: question_view(self.announced, &q, ep, ids),
            });
        }
        while self.settled < qs.len() {
            let n = self.settled + 1;
            let q = qs[self.settled];
            let open = w.open_question().is_some_and(|(m, _)| m == n);
            let ev = match (asking.answers, q.reply) {
                // The simulated human speaks after the response delay.
                (Answers::Simulated, Some(r)) if w.time() >= q.t + asking.rule.response_delay => {
                    let said = match r {
                        Reply::Taking(i) => ids[i].clone(),
                        Reply::NotTaking(i) => format!("not {}", ids[i]),
                        Reply::DontKnow => "I don't know yet".into(),
                    };
                    Some(StreamEvent::SimAnswer {
                        question_id: n,
                        reading: reading(Some(&said), Some(r), ids),
                    })
                }
                // The operator's answer was announced when it came.
                (Answers::Outside, Some(_)) => None,
                (Answers::Outside, None) if !open => Some(StreamEvent::SimAnswer {
                    question_id: n,
                    reading: reading(None, None, ids),
                }),
                _ => break,
            };
            out.extend(ev);
            self.settled += 1;
        }
        out
    }
}

/// The recogniser's grammar for the open question of episode `id` (the tasks' words, and yes
/// and no to a confirmation); `None` without one.
pub(crate) fn question_grammar(s: &AppState, id: u64) -> Option<String> {
    let q = sim(s, id)
        .ok()?
        .state
        .lock()
        .expect("sim lock")
        .state
        .as_ref()?
        .question
        .clone()?;
    // The answer words of every question (yes, no, "don't know", …), no scene object's.
    let mut e = coplan_core::lexicon::expected_answer(&s.scene.lock().expect("scene lock"), &[]);
    for t in &q.tasks {
        let ws: Vec<String> = coplan_core::lexicon::words(&t.replace(['-', '_'], " "));
        e.names.push(ws.join(" "));
        if let Some((noun, rest)) = ws.split_last() {
            e.nouns.push(noun.clone());
            e.colours.extend(rest.iter().cloned());
        }
    }
    e.nouns.sort();
    e.nouns.dedup();
    e.colours.sort();
    e.colours.dedup();
    crate::speech::question_grammar(&e, q.kind == "confirm")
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
    if sm.layout.is_team() {
        return Err(ApiError(
            StatusCode::CONFLICT,
            format!(
                "episode {id} is on a team layout: its humans follow their behaviour models and \
                 cannot be driven"
            ),
        ));
    }
    let layout = &sm.layout;
    let cmd = match (&req.target, req.point) {
        (Some(_), Some(_)) => return Err(bad("give `target` or `point`, not both")),
        (None, Some(p)) => {
            let inside = p.iter().all(|v| v.is_finite()) && layout.arena.contains(p);
            if !inside {
                return Err(bad(format!("`point` {p:?} lies outside the arena")));
            }
            HumanCommand::Point(p)
        }
        (None, None) => HumanCommand::Goal(None),
        (Some(t), None) => HumanCommand::Goal(Some(
            layout
                .task_index(t)
                .ok_or_else(|| bad(format!("`target` {t:?}: no such task")))?,
        )),
    };
    sm.commands
        .send(cmd)
        .await
        .map_err(|_| ApiError(StatusCode::CONFLICT, "the episode has ended".into()))?;
    Ok(Json(json!({"ok": true})))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AnswerReq {
    /// The id of the question answered (its `id`).
    question_id: usize,
    /// The answer in words ("the blue box", "yes", "I don't know yet").
    #[serde(default)]
    text: Option<String>,
    /// Or the task answered, by id (an answer button).
    #[serde(default)]
    task: Option<String>,
}

/// `POST /api/sims/{id}/answer`: the operator answers the robot's open question.
pub async fn answer(
    State(s): St,
    Path(id): Path<u64>,
    body: Bytes,
) -> Result<Json<Value>, ApiError> {
    let req: AnswerReq = json_object(&body)?;
    if req.text.as_ref().is_some_and(|t| t.len() > crate::MAX_TEXT) {
        return Err(bad(format!(
            "`text` is longer than {} characters",
            crate::MAX_TEXT
        )));
    }
    let sm = sim(&s, id)?;
    if sm.layout.is_team() {
        return Err(ApiError(
            StatusCode::CONFLICT,
            format!("episode {id} is on a team layout: its robots ask no questions"),
        ));
    }
    let layout = &sm.layout;
    let said = match (req.text, &req.task) {
        (Some(_), Some(_)) => return Err(bad("give `text` or `task`, not both")),
        (None, None) => return Err(bad("give `text` (the answer in words) or `task`")),
        (Some(t), None) => Said::Text(t),
        (None, Some(t)) => Said::Task(
            layout
                .task_index(t)
                .ok_or_else(|| bad(format!("`task` {t:?}: no such task")))?,
        ),
    };
    let (done, got) = tokio::sync::oneshot::channel();
    let ended = || ApiError(StatusCode::CONFLICT, "the episode has ended".into());
    sm.commands
        .send(HumanCommand::Answer {
            number: req.question_id,
            said,
            done,
        })
        .await
        .map_err(|_| ended())?;
    match got.await.map_err(|_| ended())? {
        Ok(v) => Ok(Json(json!(v))),
        Err(why) => Err(ApiError(StatusCode::CONFLICT, why)),
    }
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
    crate::ws::upgrade(&s, ws, move |socket| stream(socket, snapshot, rx))
}
