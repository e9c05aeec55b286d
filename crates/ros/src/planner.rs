//! The planner node: mode 1 (an instruction and the operator's answers over `std_msgs/String`
//! become a plan per leg as `nav_msgs/Path`, flown leg by leg from the robot's pose) and mode 2
//! (the human's pose drives the intent belief and the coordinator, whose goal is published at
//! the pose rate, 100 Hz from the simulator), with a watchdog that holds the robot when the
//! human's pose stops arriving.
//!
//! [`PlannerCore`] is the node without DDS: inputs in, messages to publish out, time passed in
//! as seconds so tests drive it deterministically. The dialogue runs on its own thread (a
//! session blocks while it waits for an answer); its questions and its outcome come back over a
//! channel that [`PlannerCore::poll_session`] drains. [`run_planner`] is the event loop: it wakes
//! on any subscription (so a human pose is answered with a goal at once, not at the next tick)
//! and at least every 10 ms for the watchdog and the session.

use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use coplan_core::intent::{
    CoordParams, Coordinator, IntentBelief, IntentParams, Policy, Reason, Task,
};
use coplan_core::scene::{distance, Point};
use coplan_core::Scene;
use coplan_dialogue::{
    run_session, Config, DialogueError, Human, KnowledgeBase, LanguageModel, NoRecord, Outcome,
    Question,
};
use coplan_sim::Layout;
use mio::{Events, Poll, PollOpt, Ready, Token};
use serde::Deserialize;
use serde_json::{json, Value};

use crate::config::{RosConfig, TopicKey};
use crate::msg::{Path, PoseStamped, StringMsg, Time};
use crate::transport::Ros;
use crate::RosError;

/// A language model the session thread can own.
pub type Model = Box<dyn LanguageModel + Send>;

/// What the planner receives.
#[derive(Debug, Clone)]
pub enum Input {
    /// An instruction in words.
    Instruction(String),
    /// An answer in words.
    Answer(String),
    /// A semantic-map update (scene JSON).
    Scene(String),
    /// The robot's pose.
    RobotPose(PoseStamped),
    /// The human's pose.
    HumanPose(PoseStamped),
    /// Task status JSON: `{"completed": [task ids]}`.
    TaskStatus(String),
}

/// What the planner publishes.
#[derive(Debug, Clone, PartialEq)]
pub enum Output {
    /// A question in words.
    Question(String),
    /// One leg of a new plan (published in leg order).
    PlanLeg(Path),
    /// The leg to fly now.
    Path(Path),
    /// The current goal.
    Goal(PoseStamped),
    /// Mode-2 belief and chosen task, JSON.
    Intent(String),
    /// An event, JSON.
    Status(String),
}

/// Settings of the planner node.
pub struct PlannerOptions {
    /// The map for mode 1 (instructions are refused without one until a scene arrives).
    pub scene: Option<Scene>,
    /// The tasks for mode 2 (no coordination without one).
    pub layout: Option<Layout>,
    /// The mode-2 policy.
    pub policy: Policy,
    /// Session settings (strategy, τ, λ1/λ2, limits).
    pub session: Config,
    /// The language model.
    pub model: Model,
    /// How long a question waits for its answer before the session gives up, seconds.
    pub answer_timeout: f64,
    /// How close the robot must come to a leg's end for the next leg to start, metres.
    pub arrive_radius: f64,
}

enum SessionEvent {
    Question(String),
    Done(Box<Result<Outcome, DialogueError>>),
}

/// Answers questions from the answer topic: the question goes out through the event channel,
/// the answer comes back through `answers`.
struct TopicHuman {
    events: Sender<SessionEvent>,
    answers: Receiver<String>,
    timeout: Duration,
    answer_topic: String,
}

impl Human for TopicHuman {
    fn ask(&mut self, q: &Question) -> Result<String, DialogueError> {
        self.events
            .send(SessionEvent::Question(q.text.clone()))
            .map_err(|_| DialogueError::Human("the planner node stopped".into()))?;
        match self.answers.recv_timeout(self.timeout) {
            Ok(a) => Ok(a),
            Err(RecvTimeoutError::Timeout) => Err(DialogueError::Human(format!(
                "no answer on {} within {} s",
                self.answer_topic,
                self.timeout.as_secs_f64()
            ))),
            Err(RecvTimeoutError::Disconnected) => {
                Err(DialogueError::Human("the planner node stopped".into()))
            }
        }
    }
}

struct Session {
    events: Receiver<SessionEvent>,
    answers: Sender<String>,
    waiting: bool,
}

struct Mission {
    legs: Vec<Vec<Point>>,
    current: usize,
}

struct Mode2 {
    ids: Vec<String>,
    positions: Vec<Point>,
    belief: IntentBelief,
    coord: Coordinator,
    completed: Vec<bool>,
    /// Receipt time (node seconds) and stamp of the last human pose.
    last_human: Option<(f64, Time)>,
    holding: Option<Point>,
    last_publish: f64,
    target: Option<usize>,
    reason: Reason,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TaskStatusMsg {
    completed: Vec<String>,
    #[serde(default)]
    #[allow(dead_code)]
    t: Option<f64>,
}

/// The planner node's state.
pub struct PlannerCore {
    config: RosConfig,
    scene: Option<Scene>,
    session_cfg: Config,
    model: Arc<Mutex<Option<Model>>>,
    kb: Arc<Mutex<KnowledgeBase>>,
    answer_timeout: Duration,
    arrive_radius: f64,
    session: Option<Session>,
    mission: Option<Mission>,
    mode2: Option<Mode2>,
    robot: Option<Point>,
    started_waiting: bool,
}

/// The period of the mode-2 goal stream and the watchdog check, seconds.
pub const PERIOD: f64 = 0.01;

fn status(v: Value) -> Output {
    Output::Status(v.to_string())
}

impl PlannerCore {
    /// A planner with `options`, publishing per `config`.
    pub fn new(config: RosConfig, options: PlannerOptions) -> Result<PlannerCore, RosError> {
        config.validate()?;
        if !(options.answer_timeout.is_finite() && options.answer_timeout > 0.0) {
            return Err(RosError::Config {
                field: "answer timeout".into(),
                reason: format!(
                    "{} must be a positive number of seconds",
                    options.answer_timeout
                ),
            });
        }
        if !(options.arrive_radius.is_finite() && options.arrive_radius > 0.0) {
            return Err(RosError::Config {
                field: "arrive radius".into(),
                reason: format!(
                    "{} must be a positive number of metres",
                    options.arrive_radius
                ),
            });
        }
        let mode2 = options.layout.map(|layout| {
            let tasks: Vec<Task> = layout.core_tasks();
            let positions: Vec<Point> = tasks.iter().map(|t| t.pos).collect();
            Mode2 {
                ids: layout.tasks.iter().map(|t| t.id.clone()).collect(),
                belief: IntentBelief::new(&positions, IntentParams::default()),
                coord: Coordinator::new(
                    &tasks,
                    options.policy,
                    CoordParams {
                        r_commit: layout.r_commit,
                        wait_timeout: layout.wait_timeout,
                        arrive_radius: layout.completion_radius,
                        ..CoordParams::default()
                    },
                ),
                completed: vec![false; tasks.len()],
                positions,
                last_human: None,
                holding: None,
                last_publish: f64::NEG_INFINITY,
                target: None,
                reason: Reason::Keep,
            }
        });
        Ok(PlannerCore {
            config,
            scene: options.scene,
            session_cfg: options.session,
            model: Arc::new(Mutex::new(Some(options.model))),
            kb: Arc::new(Mutex::new(KnowledgeBase::default())),
            answer_timeout: Duration::from_secs_f64(options.answer_timeout),
            arrive_radius: options.arrive_radius,
            session: None,
            mission: None,
            mode2,
            robot: None,
            started_waiting: false,
        })
    }

    /// Whether a dialogue is running.
    pub fn in_session(&self) -> bool {
        self.session.is_some()
    }

    /// Whether a mode-1 mission is being flown.
    pub fn flying_mission(&self) -> bool {
        self.mission.is_some()
    }

    /// Whether the mode-2 watchdog holds the robot.
    pub fn holding(&self) -> bool {
        self.mode2.as_ref().is_some_and(|m| m.holding.is_some())
    }

    /// Handles one input received at `now` (node seconds).
    pub fn handle(&mut self, input: Input, now: f64) -> Vec<Output> {
        match input {
            Input::Instruction(text) => self.instruction(text),
            Input::Answer(text) => self.answer(text),
            Input::Scene(text) => self.scene_update(&text),
            Input::RobotPose(p) => self.robot_pose(p),
            Input::HumanPose(p) => self.human_pose(p, now),
            Input::TaskStatus(text) => self.task_status(&text),
        }
    }

    fn instruction(&mut self, text: String) -> Vec<Output> {
        if self.session.is_some() {
            return vec![status(json!({"event": "busy", "instruction": text,
                "message": "a dialogue is running; answer its question first"}))];
        }
        let Some(scene) = &self.scene else {
            return vec![status(
                json!({"event": "error", "instruction": text, "message": format!(
                "no scene yet: start the planner with --scene or publish the scene JSON on {}",
                self.config.topic(TopicKey::Scene).name)}),
            )];
        };
        let mut scene = scene.clone();
        if let Some(p) = self.robot {
            // Plan from where the robot is, not from where the map file says it started.
            scene.robot.start = p;
        }
        let (ev_tx, ev_rx) = mpsc::channel();
        let (ans_tx, ans_rx) = mpsc::channel();
        let mut human = TopicHuman {
            events: ev_tx.clone(),
            answers: ans_rx,
            timeout: self.answer_timeout,
            answer_topic: self.config.topic(TopicKey::Answer).name.clone(),
        };
        let model = Arc::clone(&self.model);
        let kb = Arc::clone(&self.kb);
        let cfg = self.session_cfg;
        let spawned = std::thread::Builder::new()
            .name("dialogue".into())
            .spawn(move || {
                let mut slot = model.lock().unwrap_or_else(|e| e.into_inner());
                let result = match slot.as_mut() {
                    Some(m) => {
                        let start_kb = kb.lock().unwrap_or_else(|e| e.into_inner()).clone();
                        let r = run_session(
                            &scene,
                            &text,
                            m.as_mut(),
                            &mut human,
                            &mut NoRecord,
                            cfg,
                            start_kb,
                        );
                        if let Ok(o) = &r {
                            // Facts the operator gave stay known for the next instruction.
                            *kb.lock().unwrap_or_else(|e| e.into_inner()) = o.kb.clone();
                        }
                        r
                    }
                    None => Err(DialogueError::Backend("no language model".into())),
                };
                let _ = ev_tx.send(SessionEvent::Done(Box::new(result)));
            });
        if let Err(e) = spawned {
            return vec![status(
                json!({"event": "error", "message": format!("starting the dialogue: {e}")}),
            )];
        }
        self.session = Some(Session {
            events: ev_rx,
            answers: ans_tx,
            waiting: false,
        });
        // A new instruction replaces the mission being flown.
        self.mission = None;
        vec![status(
            json!({"event": "session", "from": scene_start(&self.robot, &self.scene)}),
        )]
    }

    fn answer(&mut self, text: String) -> Vec<Output> {
        match &mut self.session {
            Some(s) if s.waiting => {
                s.waiting = false;
                let _ = s.answers.send(text);
                Vec::new()
            }
            _ => vec![status(json!({"event": "ignored", "answer": text,
                "message": "no question is waiting for an answer"}))],
        }
    }

    fn scene_update(&mut self, text: &str) -> Vec<Output> {
        match Scene::from_json(text) {
            Ok(s) => {
                let n = s.objects.len();
                self.scene = Some(s);
                // Facts about the old map may not hold in the new one.
                *self.kb.lock().unwrap_or_else(|e| e.into_inner()) = KnowledgeBase::default();
                vec![status(json!({"event": "scene", "objects": n,
                    "applies": if self.session.is_some() { "to the next instruction" } else { "now" }}))]
            }
            Err(e) => vec![status(json!({"event": "error",
                "message": format!("scene update rejected, the previous map stays: {e}")}))],
        }
    }

    fn robot_pose(&mut self, p: PoseStamped) -> Vec<Output> {
        if !p.finite() {
            return vec![status(
                json!({"event": "error", "message": "robot pose with a non-finite position dropped"}),
            )];
        }
        let xy = p.xy();
        self.robot = Some(xy);
        let mut out = Vec::new();
        if let Some(m) = &mut self.mission {
            let end = *m.legs[m.current].last().expect("legs have points");
            if distance(xy, end) <= self.arrive_radius {
                out.push(status(
                    json!({"event": "leg_reached", "leg": m.current, "at": xy}),
                ));
                m.current += 1;
                if m.current == m.legs.len() {
                    out.push(status(
                        json!({"event": "mission_complete", "legs": m.legs.len()}),
                    ));
                    self.mission = None;
                } else {
                    let leg = m.legs[m.current].clone();
                    out.extend(self.leg_outputs(&leg, Time::now()));
                }
            }
        }
        out
    }

    fn human_pose(&mut self, p: PoseStamped, now: f64) -> Vec<Output> {
        if !p.finite() {
            return vec![status(
                json!({"event": "error", "message": "human pose with a non-finite position dropped"}),
            )];
        }
        let PlannerCore {
            mode2,
            config,
            robot,
            mission,
            ..
        } = self;
        let Some(m) = mode2 else {
            return Vec::new();
        };
        let xy = p.xy();
        let stamp = p.header.stamp;
        // dt from the stamps (the sender's clock ticks evenly even when DDS delivers in bursts),
        // falling back to receipt times; clamped so one lost stretch does not look like a leap.
        let dt = match m.last_human {
            Some((t0, s0)) => {
                let ds = stamp.seconds() - s0.seconds();
                let d = if ds > 0.0 { ds } else { now - t0 };
                d.clamp(1e-4, 0.1)
            }
            None => PERIOD,
        };
        let mut out = Vec::new();
        if m.holding.take().is_some() {
            out.push(status(
                json!({"event": "resume", "message": "human pose is back"}),
            ));
        }
        m.last_human = Some((now, stamp));
        m.belief.update(xy, dt, &m.completed);
        // Mode 1 owns the goal while a mission is flown; the belief keeps tracking meanwhile.
        let Some(r) = *robot else {
            return out;
        };
        if mission.is_some() {
            return out;
        }
        let (target, reason) = m.coord.step(r, xy, &m.belief, &m.completed, dt);
        m.target = target;
        m.reason = reason;
        let goal = target.map_or(r, |i| m.positions[i]);
        // The goal carries the stamp of the pose it answers (the ROS convention for derived
        // data), which is also how the latency probe matches goals to poses.
        out.push(Output::Goal(PoseStamped::at(
            goal,
            config.height,
            0.0,
            &config.frame,
            stamp,
        )));
        out.push(Output::Intent(intent_json(m, stamp, false)));
        m.last_publish = now;
        out
    }

    fn task_status(&mut self, text: &str) -> Vec<Output> {
        let Some(m) = &mut self.mode2 else {
            return Vec::new();
        };
        let msg: TaskStatusMsg = match serde_json::from_str(text) {
            Ok(v) => v,
            Err(e) => {
                return vec![status(json!({"event": "error", "message": format!(
                    "task status rejected (expected {{\"completed\": [task ids]}}): {e}")}))]
            }
        };
        let mut out = Vec::new();
        for id in &msg.completed {
            match m.ids.iter().position(|x| x == id) {
                Some(i) => m.completed[i] = true,
                None => out.push(status(json!({"event": "error", "message": format!(
                    "task status names `{id}`, which is not a task of the layout ({})", m.ids.join(", "))}))),
            }
        }
        out
    }

    /// Periodic work at `now`: the watchdog, the hold goal stream.
    pub fn tick(&mut self, now: f64) -> Vec<Output> {
        let PlannerCore {
            mode2,
            config,
            robot,
            mission,
            started_waiting,
            ..
        } = self;
        let mut out = Vec::new();
        let Some(m) = mode2 else {
            return out;
        };
        if mission.is_some() {
            return out;
        }
        let Some(r) = *robot else {
            if !*started_waiting {
                *started_waiting = true;
                out.push(status(json!({"event": "waiting", "message": format!(
                    "no robot pose yet on {}", config.topic(TopicKey::RobotPose).name)})));
            }
            return out;
        };
        let Some((last, _)) = m.last_human else {
            return out;
        };
        let age = now - last;
        let limit = config.human_timeout;
        if age > limit && m.holding.is_none() {
            m.holding = Some(r);
            out.push(status(json!({"event": "hold", "message": format!(
                "no human pose on {} for {age:.2} s (limit {limit} s): holding the robot where it is",
                config.topic(TopicKey::HumanPose).name),
                "at": r})));
        }
        if let Some(h) = m.holding {
            if now - m.last_publish >= PERIOD - 1e-9 {
                let stamp = Time::now();
                out.push(Output::Goal(PoseStamped::at(
                    h,
                    config.height,
                    0.0,
                    &config.frame,
                    stamp,
                )));
                out.push(Output::Intent(intent_json(m, stamp, true)));
                m.last_publish = now;
            }
        }
        out
    }

    /// Drains the dialogue thread: questions to publish, and the outcome when it ends.
    pub fn poll_session(&mut self) -> Vec<Output> {
        let mut out = Vec::new();
        let Some(s) = &mut self.session else {
            return out;
        };
        let mut done = None;
        while let Ok(ev) = s.events.try_recv() {
            match ev {
                SessionEvent::Question(q) => {
                    s.waiting = true;
                    out.push(Output::Question(q));
                }
                SessionEvent::Done(r) => done = Some(*r),
            }
        }
        if let Some(r) = done {
            self.session = None;
            out.extend(self.finish(r));
        }
        out
    }

    /// Waits (up to `timeout`) until the dialogue thread has something, for tests.
    pub fn wait_session(&mut self, timeout: Duration) -> Vec<Output> {
        let deadline = Instant::now() + timeout;
        loop {
            let out = self.poll_session();
            if !out.is_empty() || self.session.is_none() || Instant::now() >= deadline {
                return out;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
    }

    fn finish(&mut self, r: Result<Outcome, DialogueError>) -> Vec<Output> {
        let o = match r {
            Ok(o) => o,
            Err(e) => return vec![status(json!({"event": "error", "message": e.to_string()}))],
        };
        let legs_json: Vec<Value> = o
            .legs
            .iter()
            .map(|l| {
                json!({"from": l.from, "to": l.to,
                    "length": l.path.as_ref().map(|p| p.length),
                    "hypothesis": l.path.as_ref().map(|p| p.hypothesis.clone())})
            })
            .collect();
        let summary = json!({
            "instruction": o.instruction,
            "targets": o.targets.iter().map(|t| json!({"description": t.description, "object": t.object, "how": t.how})).collect::<Vec<_>>(),
            "legs": legs_json,
            "questions": o.metrics.queries(),
            "interaction_cost": o.metrics.interaction_cost,
            "exact": o.metrics.exact,
            "note": o.note,
        });
        if !o.complete() {
            let mut v = summary;
            v["event"] = "no_safe_path".into();
            v["message"] =
                "no leg-by-leg safe path exists under the answers given; nothing to fly".into();
            return vec![status(v)];
        }
        let legs: Vec<Vec<Point>> = o
            .legs
            .iter()
            .filter_map(|l| l.path.as_ref())
            .map(|p| p.waypoints.clone())
            .filter(|w| !w.is_empty())
            .collect();
        let stamp = Time::now();
        let mut out: Vec<Output> = legs
            .iter()
            .map(|l| {
                Output::PlanLeg(Path::through(
                    l,
                    self.config.height,
                    &self.config.frame,
                    stamp,
                ))
            })
            .collect();
        let mut v = summary;
        v["event"] = "plan".into();
        out.push(status(v));
        if legs.is_empty() {
            return out;
        }
        out.extend(self.leg_outputs(&legs[0], stamp));
        self.mission = Some(Mission { legs, current: 0 });
        out
    }

    fn leg_outputs(&self, leg: &[Point], stamp: Time) -> Vec<Output> {
        let end = *leg.last().expect("legs have points");
        let yaw = match leg {
            [.., a, b] => (b[1] - a[1]).atan2(b[0] - a[0]),
            _ => 0.0,
        };
        vec![
            Output::Path(Path::through(
                leg,
                self.config.height,
                &self.config.frame,
                stamp,
            )),
            Output::Goal(PoseStamped::at(
                end,
                self.config.height,
                yaw,
                &self.config.frame,
                stamp,
            )),
        ]
    }
}

fn scene_start(robot: &Option<Point>, scene: &Option<Scene>) -> Value {
    match (robot, scene) {
        (Some(p), _) => json!({"robot_pose": p}),
        (None, Some(s)) => json!({"scene_start": s.robot.start}),
        _ => Value::Null,
    }
}

fn intent_json(m: &Mode2, stamp: Time, holding: bool) -> String {
    let belief: serde_json::Map<String, Value> = m
        .ids
        .iter()
        .zip(m.belief.probabilities())
        .map(|(id, p)| (id.clone(), json!(p)))
        .collect();
    json!({
        "stamp": stamp.seconds(),
        "belief": belief,
        "task": m.target.map(|i| m.ids[i].clone()),
        "reason": format!("{:?}", m.reason),
        "holding": holding,
        "completed": m.ids.iter().zip(&m.completed).filter(|(_, c)| **c).map(|(id, _)| id.clone()).collect::<Vec<_>>(),
    })
    .to_string()
}

/// Runs the planner node until `stop` returns true (checked every period).
pub fn run_planner(
    config: &RosConfig,
    options: PlannerOptions,
    mut stop: impl FnMut() -> bool,
) -> Result<(), RosError> {
    let mut core = PlannerCore::new(config.clone(), options)?;
    let mut ros = Ros::new(config, "planner")?;
    // Creation order is discovery order (see `transport`): what the control loop needs first.
    let human = ros.subscription::<PoseStamped>(TopicKey::HumanPose)?;
    let robot = ros.subscription::<PoseStamped>(TopicKey::RobotPose)?;
    let goal_pub = ros.publisher::<PoseStamped>(TopicKey::Goal)?;
    let path_pub = ros.publisher::<Path>(TopicKey::Path)?;
    let instr = ros.subscription::<StringMsg>(TopicKey::Instruction)?;
    let answer = ros.subscription::<StringMsg>(TopicKey::Answer)?;
    let question_pub = ros.publisher::<StringMsg>(TopicKey::Question)?;
    let tasks = ros.subscription::<StringMsg>(TopicKey::TaskStatus)?;
    let status_pub = ros.publisher::<StringMsg>(TopicKey::Status)?;
    let plan_pub = ros.publisher::<Path>(TopicKey::Plan)?;
    let intent_pub = ros.publisher::<StringMsg>(TopicKey::Intent)?;
    let scene = ros.subscription::<StringMsg>(TopicKey::Scene)?;

    let poll = Poll::new().map_err(|e| RosError::dds("creating the poller", e))?;
    let subs: [(&dyn mio::Evented, usize); 6] = [
        (instr.evented(), 0),
        (answer.evented(), 1),
        (scene.evented(), 2),
        (robot.evented(), 3),
        (human.evented(), 4),
        (tasks.evented(), 5),
    ];
    for (s, t) in subs {
        poll.register(s, Token(t), Ready::readable(), PollOpt::edge())
            .map_err(|e| RosError::dds("registering a subscription", e))?;
    }
    let started = Instant::now();
    let mut events = Events::with_capacity(16);
    let mut next_tick = 0.0;
    let publish = |out: Vec<Output>| {
        for o in out {
            let r = match o {
                Output::Question(q) => question_pub.publish(StringMsg { data: q }),
                Output::PlanLeg(p) => plan_pub.publish(p),
                Output::Path(p) => path_pub.publish(p),
                Output::Goal(g) => goal_pub.publish(g),
                Output::Intent(s) => intent_pub.publish(StringMsg { data: s }),
                Output::Status(s) => {
                    eprintln!("coplan ros planner: {s}");
                    status_pub.publish(StringMsg { data: s })
                }
            };
            if let Err(e) = r {
                eprintln!("coplan ros planner: publishing failed: {e}");
            }
        }
    };
    eprintln!(
        "coplan ros planner: domain {}, mode 1 {}, mode 2 {}",
        config.domain,
        if core.scene.is_some() {
            "ready"
        } else {
            "waiting for a scene"
        },
        if core.mode2.is_some() {
            "on"
        } else {
            "off (no --layout)"
        }
    );
    loop {
        let now = started.elapsed().as_secs_f64();
        let wait = (next_tick - now).max(0.0);
        poll.poll(&mut events, Some(Duration::from_secs_f64(wait)))
            .map_err(|e| RosError::dds("polling", e))?;
        let now = started.elapsed().as_secs_f64();
        // Edge-triggered: drain every subscription that fired (and cheaply the rest).
        for m in robot.drain() {
            publish(core.handle(Input::RobotPose(m), now));
        }
        for m in tasks.drain() {
            publish(core.handle(Input::TaskStatus(m.data), now));
        }
        for m in human.drain() {
            publish(core.handle(Input::HumanPose(m), now));
        }
        for m in scene.drain() {
            publish(core.handle(Input::Scene(m.data), now));
        }
        for m in instr.drain() {
            publish(core.handle(Input::Instruction(m.data), now));
        }
        for m in answer.drain() {
            publish(core.handle(Input::Answer(m.data), now));
        }
        if now >= next_tick {
            publish(core.poll_session());
            publish(core.tick(now));
            next_tick = now + PERIOD;
            if stop() {
                return Ok(());
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests;
