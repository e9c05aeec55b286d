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

use std::sync::mpsc::{self, Receiver};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use coplan_core::intent::{
    CoordParams, Coordinator, IntentBelief, IntentParams, LookaheadParams, Policy, Reason, Task,
};
use coplan_core::scene::{distance, Point};
use coplan_core::wire::{completed_ids, IntentReport};
use coplan_core::Scene;
use coplan_dialogue::{
    channel, run_session, Answerer, Config, DialogueError, KnowledgeBase, LanguageModel, NoRecord,
    Outcome,
};
use coplan_sim::Layout;
use mio::{Events, Poll, Token};
use serde::Deserialize;

use crate::config::{RosConfig, TopicKey};
use crate::events::{IntentMsg, PlanFrom, PlannerEvent, Throttle};
use crate::msg::{Path, PoseStamped, StringMsg, Time};
use crate::transport::{QosCheck, Ros};
use crate::RosError;
use coplan_core::escalate::{Ask, Escalation, EscalationParams, Reply, Verdict};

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
    /// The simulated time on `/clock` (only with `use_sim_time`).
    Clock(Time),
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
    /// The same belief as numbers (`std_msgs/Float64MultiArray`), right after each `Intent`.
    Belief(crate::msg::Float64MultiArray),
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
    /// The mode-2 belief's parameters and τ_intent (the core's defaults: the paper's).
    pub intent: IntentParams,
    /// Session settings (strategy, τ, λ1/λ2, limits).
    pub session: Config,
    /// The language model.
    pub model: Model,
    /// How long a question waits for its answer before the session gives up, seconds.
    pub answer_timeout: f64,
    /// How close the robot must come to a leg's end for the next leg to start, metres.
    pub arrive_radius: f64,
    /// Beyond the paper: in mode 2, ask the human which task it is taking when the motion cues
    /// stay ambiguous and it pays (`coplan_core::escalate`); `None`: never ask (the paper).
    pub ask: Option<EscalationParams>,
    /// Stamp plans, paths and mission goals with the time on `/clock` (0 until it is heard), as
    /// a ROS node with `use_sim_time` does; else with the wall clock. Mode-2 goals always carry
    /// the stamp of the pose they answer.
    pub use_sim_time: bool,
}

enum SessionEvent {
    Question(String),
    Done(Box<Result<Outcome, DialogueError>>),
}

struct Session {
    events: Receiver<SessionEvent>,
    answers: Answerer,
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
    /// The hold point (the robot's pose when holding started) and why the robot holds.
    holding: Option<(Point, Stale)>,
    last_publish: f64,
    target: Option<usize>,
    reason: Reason,
    /// The belief's settings, to start it afresh after a restart.
    intent: IntentParams,
    /// The task status's epoch and sequence number last seen.
    epoch: Option<String>,
    seq: Option<u64>,
    /// The asking rule and its open question (beyond the paper; `None` without `--ask`).
    escalation: Option<Escalation>,
    question: Option<Ask>,
}

impl Mode2 {
    /// The asking rule's step at a human pose (robot at `r`, human at `h`, node time `now`):
    /// the question and a status event when it asks.
    fn ask_if_it_pays(&mut self, r: Point, h: Point, now: f64) -> Option<Vec<Output>> {
        let esc = self.escalation.as_mut()?;
        let verdict = esc.step_with(now, r, h, &self.belief, &self.coord, &self.completed);
        let Verdict::Ask { ask, saving } = verdict else {
            return None;
        };
        self.question = Some(ask);
        let text = coplan_dialogue::intent_question::ask_text(ask, &self.ids);
        let tasks = ask
            .tasks()
            .into_iter()
            .flatten()
            .map(|i| self.ids[i].clone())
            .collect();
        Some(vec![
            Output::Question(text.clone()),
            status(PlannerEvent::IntentQuestion {
                question: text,
                tasks,
                saving,
            }),
        ])
    }
}

/// Which pose feed went quiet.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stale {
    Human,
    Robot,
}

/// The kinds of refusal whose error events are rate-limited.
#[derive(Debug, Clone, Copy)]
enum Refusal {
    NonFinite = 0,
    Frame = 1,
}

/// An error event through `throttle`: said, with the count suppressed since, or counted.
fn throttled(throttle: &mut Throttle, now: f64, message: String) -> Vec<Output> {
    match throttle.admit(now) {
        Some(suppressed) => vec![status(PlannerEvent::Error {
            instruction: None,
            message,
            suppressed: (suppressed > 0).then_some(suppressed),
        })],
        None => Vec::new(),
    }
}

/// The task status: a full snapshot of the completed tasks (a task missing from it is not
/// done, so a restart clears completions), with the publisher's epoch (a new one means it
/// restarted) and a sequence number within the epoch (older snapshots are dropped).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TaskStatusMsg {
    completed: Vec<String>,
    #[serde(default)]
    #[allow(dead_code)]
    t: Option<f64>,
    #[serde(default)]
    epoch: Option<String>,
    #[serde(default)]
    seq: Option<u64>,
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
    /// Receipt time (node seconds) of the last robot pose.
    robot_at: Option<f64>,
    started_waiting: bool,
    refusals: [Throttle; 2],
    use_sim_time: bool,
    /// The latest `/clock` time.
    clock: Option<Time>,
}

/// The period of the mode-2 goal stream and the watchdog check, seconds.
pub const PERIOD: f64 = 0.01;

fn status(e: PlannerEvent) -> Output {
    Output::Status(e.text())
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
        if let Some(f) = options.ask.as_ref().and_then(|a| a.validate().err()) {
            return Err(RosError::Config {
                field: format!("ask {f}"),
                reason: "out of range".into(),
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
        let intent = options.intent;
        intent.validate().map_err(|e| RosError::Config {
            field: e.name.into(),
            reason: e.to_string(),
        })?;
        let mode2 = match options.layout {
            None => None,
            Some(layout) => {
                let tasks: Vec<Task> = layout.core_tasks();
                let positions: Vec<Point> = tasks.iter().map(|t| t.pos).collect();
                // The look-ahead plans with path lengths around the layout's obstacles.
                let planner = coplan_sim::Planner::new(&layout).map_err(|e| RosError::Config {
                    field: "layout".into(),
                    reason: e.to_string(),
                })?;
                let distances = coplan_sim::PathDistances::new(&planner, &positions);
                Some((layout, tasks, positions, distances))
            }
        };
        let mode2 = mode2.map(|(layout, tasks, positions, distances)| Mode2 {
            ids: layout.tasks.iter().map(|t| t.id.clone()).collect(),
            belief: IntentBelief::new(&positions, intent),
            coord: Coordinator::new(
                &tasks,
                options.policy,
                CoordParams {
                    tau: intent.tau_intent,
                    r_commit: layout.r_commit,
                    wait_timeout: layout.wait_timeout,
                    arrive_radius: layout.completion_radius,
                },
            )
            .with_distances(Box::new(distances))
            .with_lookahead(LookaheadParams {
                dwell: layout.dwell,
                ..LookaheadParams::default()
            }),
            completed: vec![false; tasks.len()],
            positions,
            last_human: None,
            holding: None,
            last_publish: f64::NEG_INFINITY,
            target: None,
            reason: Reason::Keep,
            intent,
            epoch: None,
            seq: None,
            escalation: options.ask.map(Escalation::new),
            question: None,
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
            robot_at: None,
            started_waiting: false,
            refusals: [Throttle::default(); 2],
            use_sim_time: options.use_sim_time,
            clock: None,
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
            Input::RobotPose(p) => self.robot_pose(p, now),
            Input::HumanPose(p) => self.human_pose(p, now),
            Input::TaskStatus(text) => self.task_status(&text),
            Input::Clock(t) => {
                self.clock = Some(t);
                Vec::new()
            }
        }
    }

    /// The stamp for what the planner publishes now: `/clock`'s time with `use_sim_time` (0
    /// before the first), else the wall clock.
    fn stamp_now(&self) -> Time {
        if self.use_sim_time {
            self.clock.unwrap_or_default()
        } else {
            Time::now()
        }
    }

    fn instruction(&mut self, text: String) -> Vec<Output> {
        if self.session.is_some() {
            return vec![status(PlannerEvent::Busy {
                instruction: text,
                message: "a dialogue is running; answer its question first".into(),
            })];
        }
        let Some(scene) = &self.scene else {
            return vec![status(PlannerEvent::Error {
                message: format!(
                    "no scene yet: start the planner with --scene or publish the scene JSON on {}",
                    self.config.topic(TopicKey::Scene).name
                ),
                instruction: Some(text),
                suppressed: None,
            })];
        };
        let mut scene = scene.clone();
        if let Some(p) = self.robot {
            // Plan from where the robot is, not from where the map file says it started.
            scene.robot.start = p;
        }
        let (ev_tx, ev_rx) = mpsc::channel();
        let (human, answers) = channel(Some(self.answer_timeout));
        let questions = ev_tx.clone();
        let mut human = human.on_ask(move |q| {
            let _ = questions.send(SessionEvent::Question(q.text.clone()));
        });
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
            return vec![status(PlannerEvent::error(format!(
                "starting the dialogue: {e}"
            )))];
        }
        self.session = Some(Session {
            events: ev_rx,
            answers,
        });
        // A new instruction replaces the mission being flown.
        self.mission = None;
        vec![status(PlannerEvent::Session {
            from: plan_from(&self.robot, &self.scene),
        })]
    }

    fn answer(&mut self, text: String) -> Vec<Output> {
        // The topic carries no question id: an answer answers the question open now.
        let taken = self.session.as_ref().and_then(|s| {
            let q = s.answers.question()?;
            s.answers.answer(q.id, text.clone()).ok()
        });
        if taken.is_none() {
            if let Some(out) = self.mode2_answer(&text) {
                return out;
            }
        }
        match taken {
            Some(()) => Vec::new(),
            None => vec![status(PlannerEvent::Ignored {
                answer: text,
                message: "no question is waiting for an answer".into(),
            })],
        }
    }

    /// An answer to the open mode-2 question, if there is one: read by the dialogue layer's
    /// reader and entered into the belief as evidence.
    fn mode2_answer(&mut self, text: &str) -> Option<Vec<Output>> {
        let m = self.mode2.as_mut()?;
        let ask = m.question?;
        let esc = m.escalation.as_mut()?;
        let t = m.last_human.map_or(0.0, |(at, _)| at);
        if !esc.is_open(t) {
            m.question = None;
            return None;
        }
        // The planner's language backend reads it (the offline one by default); while a mode-1
        // session holds the backend, the offline reader does. A backend that fails reads as
        // "don't know": an answer is evidence, and none is used rather than a guess.
        let question = coplan_dialogue::intent_question::ask_text(ask, &m.ids);
        let mut failed = None;
        let reply = match self
            .model
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .as_mut()
        {
            Some(model) => match model.interpret_intent(ask, &question, text, &m.ids) {
                Ok(r) => r,
                Err(e) => {
                    failed = Some(e.to_string());
                    Reply::DontKnow
                }
            },
            None => coplan_dialogue::intent_question::read_reply(ask, text, &m.ids),
        };
        esc.answer(reply, &mut m.belief);
        m.question = None;
        let reading = match reply {
            Reply::Taking(i) => format!("taking {}", m.ids[i]),
            Reply::NotTaking(i) => format!("not taking {}", m.ids[i]),
            Reply::DontKnow => "not clear: nothing changes".to_string(),
        };
        let mut out = Vec::new();
        if let Some(e) = failed {
            out.push(status(PlannerEvent::error(format!(
                "the language backend could not read the answer, so it changes nothing: {e}"
            ))));
        }
        out.push(status(PlannerEvent::IntentAnswer {
            answer: text.to_string(),
            reading,
        }));
        Some(out)
    }

    fn scene_update(&mut self, text: &str) -> Vec<Output> {
        match Scene::from_json(text) {
            Ok(s) => {
                let n = s.objects.len();
                self.scene = Some(s);
                // Facts about the old map may not hold in the new one.
                *self.kb.lock().unwrap_or_else(|e| e.into_inner()) = KnowledgeBase::default();
                vec![status(PlannerEvent::Scene {
                    objects: n,
                    applies: if self.session.is_some() {
                        "to the next instruction"
                    } else {
                        "now"
                    },
                })]
            }
            Err(e) => vec![status(PlannerEvent::error(format!(
                "scene update rejected, the previous map stays: {e}"
            )))],
        }
    }

    /// `None` for a pose the planner can use; else what to say about refusing it (errors
    /// rate-limited): a pose in another frame (the planner has no tf, as the simulator) or with
    /// a non-finite position.
    fn refuse_pose(&mut self, p: &PoseStamped, what: &str, now: f64) -> Option<Vec<Output>> {
        let frame = &p.header.frame_id;
        if *frame != self.config.frame {
            let message = format!(
                "{what} pose in frame `{frame}` dropped: the planner works in `{}` (no tf)",
                self.config.frame
            );
            return Some(throttled(
                &mut self.refusals[Refusal::Frame as usize],
                now,
                message,
            ));
        }
        if !p.finite() {
            let message = format!("{what} pose with a non-finite position dropped");
            return Some(throttled(
                &mut self.refusals[Refusal::NonFinite as usize],
                now,
                message,
            ));
        }
        None
    }

    fn robot_pose(&mut self, p: PoseStamped, now: f64) -> Vec<Output> {
        if let Some(out) = self.refuse_pose(&p, "robot", now) {
            return out;
        }
        let xy = p.xy();
        self.robot = Some(xy);
        self.robot_at = Some(now);
        let mut out = Vec::new();
        // A hold for a quiet robot feed ends when it is back (and the human's is fresh).
        if let Some(m) = &mut self.mode2 {
            let human_fresh = m
                .last_human
                .is_some_and(|(t, _)| now - t <= self.config.human_timeout);
            if matches!(m.holding, Some((_, Stale::Robot))) && human_fresh {
                m.holding = None;
                out.push(status(PlannerEvent::Resume {
                    message: "robot pose is back".into(),
                }));
            }
        }
        if let Some(m) = &mut self.mission {
            let end = *m.legs[m.current].last().expect("legs have points");
            if distance(xy, end) <= self.arrive_radius {
                out.push(status(PlannerEvent::LegReached {
                    leg: m.current,
                    at: xy,
                }));
                m.current += 1;
                if m.current == m.legs.len() {
                    out.push(status(PlannerEvent::MissionComplete { legs: m.legs.len() }));
                    self.mission = None;
                } else {
                    let leg = m.legs[m.current].clone();
                    out.extend(self.leg_outputs(&leg, self.stamp_now()));
                }
            }
        }
        out
    }

    fn human_pose(&mut self, p: PoseStamped, now: f64) -> Vec<Output> {
        if self.mode2.is_none() {
            return Vec::new();
        }
        if let Some(out) = self.refuse_pose(&p, "human", now) {
            return out;
        }
        let PlannerCore {
            mode2,
            config,
            robot,
            robot_at,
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
        let robot_stale = robot_at.is_some_and(|t| now - t > config.robot_timeout);
        if !robot_stale {
            if let Some((_, why)) = m.holding.take() {
                out.push(status(PlannerEvent::Resume {
                    message: match why {
                        Stale::Human => "human pose is back",
                        Stale::Robot => "robot pose is back",
                    }
                    .into(),
                }));
            }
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
        if robot_stale {
            // No goal from where the robot was seconds ago: hold there (the tick streams it).
            if m.holding.is_none() {
                out.extend(start_hold(
                    m,
                    config,
                    r,
                    Stale::Robot,
                    now - robot_at.unwrap_or(now),
                ));
            }
            return out;
        }
        if let Some(ask) = m.ask_if_it_pays(r, xy, now) {
            out.extend(ask);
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
        out.extend(intent_outputs(m, stamp, false));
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
                return vec![status(PlannerEvent::error(format!(
                    "task status rejected (expected {{\"completed\": [task ids], \"epoch\": \"…\", \"seq\": n}}): {e}"
                )))]
            }
        };
        let mut out = Vec::new();
        if let Some(epoch) = &msg.epoch {
            if let Some(previous) = m.epoch.as_ref().filter(|p| *p != epoch) {
                // The publisher restarted: nothing of the old run carries over.
                out.push(status(PlannerEvent::Restart {
                    epoch: epoch.clone(),
                    previous: previous.clone(),
                }));
                m.belief = IntentBelief::new(&m.positions, m.intent);
                m.coord.reset();
                m.holding = None;
                m.last_human = None;
                m.target = None;
                m.reason = Reason::Keep;
                m.seq = None;
            }
            m.epoch = Some(epoch.clone());
        }
        if let (Some(seq), Some(last)) = (msg.seq, m.seq) {
            if seq <= last {
                return out; // an older snapshot, delivered late
            }
        }
        if msg.seq.is_some() {
            m.seq = msg.seq;
        }
        let mut completed = vec![false; m.completed.len()];
        for id in &msg.completed {
            match m.ids.iter().position(|x| x == id) {
                Some(i) => completed[i] = true,
                None => out.push(status(PlannerEvent::error(format!(
                    "task status names `{id}`, which is not a task of the layout ({})",
                    m.ids.join(", ")
                )))),
            }
        }
        // A snapshot: what it does not list is not done.
        m.completed = completed;
        out
    }

    /// Periodic work at `now`: the watchdog, the hold goal stream.
    pub fn tick(&mut self, now: f64) -> Vec<Output> {
        let PlannerCore {
            mode2,
            config,
            robot,
            robot_at,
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
                out.push(status(PlannerEvent::Waiting {
                    message: format!(
                        "no robot pose yet on {}",
                        config.topic(TopicKey::RobotPose).name
                    ),
                }));
            }
            return out;
        };
        let Some((last, last_stamp)) = m.last_human else {
            return out;
        };
        let age = now - last;
        let robot_age = now - robot_at.unwrap_or(now);
        if m.holding.is_none() {
            if robot_age > config.robot_timeout {
                out.extend(start_hold(m, config, r, Stale::Robot, robot_age));
            } else if age > config.human_timeout {
                out.extend(start_hold(m, config, r, Stale::Human, age));
            }
        }
        if let Some((h, _)) = m.holding {
            if now - m.last_publish >= PERIOD - 1e-9 {
                // One clock per topic: the hold goal runs on the clock of the human poses the
                // other goals copy, advanced by the time since the last of them.
                let stamp = last_stamp.plus(age);
                out.push(Output::Goal(PoseStamped::at(
                    h,
                    config.height,
                    0.0,
                    &config.frame,
                    stamp,
                )));
                out.extend(intent_outputs(m, stamp, true));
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
                SessionEvent::Question(q) => out.push(Output::Question(q)),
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
            Err(e) => return vec![status(PlannerEvent::error(e.to_string()))],
        };
        if !o.complete() {
            return vec![status(PlannerEvent::NoSafePath {
                summary: o.summary(),
                message: "no leg-by-leg safe path exists under the answers given; nothing to fly"
                    .into(),
            })];
        }
        let legs: Vec<Vec<Point>> = o
            .legs
            .iter()
            .filter_map(|l| l.path.as_ref())
            .map(|p| p.waypoints.clone())
            .filter(|w| !w.is_empty())
            .collect();
        let stamp = self.stamp_now();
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
        out.push(status(PlannerEvent::Plan {
            summary: o.summary(),
        }));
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

/// Starts holding the robot at `r` (its pose now) because the `why` feed is `age` seconds old.
fn start_hold(m: &mut Mode2, config: &RosConfig, r: Point, why: Stale, age: f64) -> Vec<Output> {
    m.holding = Some((r, why));
    let (key, limit, which) = match why {
        Stale::Human => (TopicKey::HumanPose, config.human_timeout, "human"),
        Stale::Robot => (TopicKey::RobotPose, config.robot_timeout, "robot"),
    };
    vec![status(PlannerEvent::Hold {
        message: format!(
            "no {which} pose on {} for {age:.2} s (limit {limit} s): holding the robot where it is",
            config.topic(key).name
        ),
        at: r,
    })]
}

fn plan_from(robot: &Option<Point>, scene: &Option<Scene>) -> Option<PlanFrom> {
    match (robot, scene) {
        (Some(p), _) => Some(PlanFrom::RobotPose(*p)),
        (None, Some(s)) => Some(PlanFrom::SceneStart(s.robot.start)),
        _ => None,
    }
}

/// The intent message (JSON) and its typed twin, the belief as numbers.
fn intent_outputs(m: &Mode2, stamp: Time, holding: bool) -> [Output; 2] {
    [
        Output::Intent(intent_json(m, stamp, holding)),
        Output::Belief(crate::events::belief_array(
            &m.ids,
            m.belief.probabilities(),
        )),
    ]
}

fn intent_json(m: &Mode2, stamp: Time, holding: bool) -> String {
    let msg = IntentMsg {
        stamp: stamp.seconds(),
        intent: IntentReport::new(&m.ids, m.belief.probabilities())
            .with_robot(&m.ids, m.target, m.reason),
        holding,
        completed: completed_ids(&m.ids, &m.completed),
    };
    serde_json::to_string(&msg).expect("intent messages serialise")
}

/// Runs the planner node until `stop` returns true (checked every period), recording every
/// message it receives and publishes to `record` when given (`--record`; the file is finished
/// when the node stops; a failing write stops the recording and says so, not the node).
pub fn run_planner(
    config: &RosConfig,
    options: PlannerOptions,
    record: Option<crate::record::Recording>,
    mut stop: impl FnMut() -> bool,
) -> Result<(), RosError> {
    let rec = std::cell::RefCell::new(record);
    let note =
        |topic: &str, write: &dyn Fn(&mut crate::record::Recording) -> Result<(), RosError>| {
            let mut slot = rec.borrow_mut();
            if let Some(r) = slot.as_mut() {
                if let Err(e) = write(r) {
                    eprintln!("coplan ros planner: {e}; recording stopped (on {topic})");
                    *slot = None;
                }
            }
        };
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
    let belief_pub = ros.publisher::<crate::msg::Float64MultiArray>(TopicKey::Belief)?;
    let scene = ros.subscription::<StringMsg>(TopicKey::Scene)?;
    let clock = if core.use_sim_time {
        Some(ros.subscription::<crate::msg::Clock>(TopicKey::Clock)?)
    } else {
        None
    };
    ros.join_graph()?;
    let ros = ros;

    let poll = Poll::new().map_err(|e| RosError::dds("creating the poller", e))?;
    for (t, sub) in [&instr, &answer, &scene, &tasks].into_iter().enumerate() {
        sub.register(&poll, Token(t))?;
    }
    robot.register(&poll, Token(4))?;
    human.register(&poll, Token(5))?;
    if let Some(c) = &clock {
        c.register(&poll, Token(6))?;
    }
    let mut endpoints: Vec<&dyn QosCheck> = vec![
        &instr,
        &answer,
        &scene,
        &tasks,
        &robot,
        &human,
        &goal_pub,
        &path_pub,
        &question_pub,
        &status_pub,
        &plan_pub,
        &intent_pub,
        &belief_pub,
    ];
    if let Some(c) = &clock {
        endpoints.push(c);
    }
    let started = Instant::now();
    let mut events = Events::with_capacity(16);
    let mut next_tick: f64 = 0.0;
    let topic = |k: TopicKey| config.topic(k).name.clone();
    let record_msg = |k: TopicKey, o: &Output| {
        let t = crate::record::now_ns();
        let name = topic(k);
        note(&name, &|r| match o {
            Output::Question(q) | Output::Intent(q) | Output::Status(q) => {
                r.write(&name, t, &StringMsg { data: q.clone() })
            }
            Output::PlanLeg(p) | Output::Path(p) => r.write(&name, t, p),
            Output::Goal(g) => r.write(&name, t, g),
            // Recordings keep the JSON intent; its typed twin adds nothing to replay.
            Output::Belief(_) => Ok(()),
        });
    };
    let record_in = |k: TopicKey, input: &Input| {
        let t = crate::record::now_ns();
        let name = topic(k);
        note(&name, &|r| match input {
            Input::Instruction(x) | Input::Answer(x) | Input::Scene(x) | Input::TaskStatus(x) => {
                r.write(&name, t, &StringMsg { data: x.clone() })
            }
            Input::RobotPose(p) | Input::HumanPose(p) => r.write(&name, t, p),
            Input::Clock(c) => r.write(&name, t, &crate::msg::Clock { clock: *c }),
        });
    };
    let publish = |out: Vec<Output>| {
        for o in out {
            let key = match &o {
                Output::Question(_) => TopicKey::Question,
                Output::PlanLeg(_) => TopicKey::Plan,
                Output::Path(_) => TopicKey::Path,
                Output::Goal(_) => TopicKey::Goal,
                Output::Intent(_) => TopicKey::Intent,
                Output::Belief(_) => TopicKey::Belief,
                Output::Status(_) => TopicKey::Status,
            };
            record_msg(key, &o);
            let r = match o {
                Output::Question(q) => question_pub.publish(StringMsg { data: q }),
                Output::PlanLeg(p) => plan_pub.publish(p),
                Output::Path(p) => path_pub.publish(p),
                Output::Goal(g) => goal_pub.publish(g),
                Output::Intent(s) => intent_pub.publish(StringMsg { data: s }),
                Output::Belief(a) => belief_pub.publish(a),
                Output::Status(s) => {
                    eprintln!("coplan ros planner: {s}");
                    ros.log(crate::events::log_level(&s), &s);
                    status_pub.publish(StringMsg { data: s })
                }
            };
            if let Err(e) = r {
                eprintln!("coplan ros planner: publishing failed: {e}");
            }
        }
    };
    eprintln!(
        "coplan ros planner: domain {} on {}, mode 1 {}, mode 2 {}",
        config.domain,
        ros.carrier_name(),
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
    // Bounded work under floods: of the poses that arrived since the last wake only the newest
    // of each feed counts, and a human pose is answered at once only if the last answer is at
    // least half a period old (else at the next wake after that): goals go out at most at twice
    // the control rate however fast poses come, and at once at the simulator's 100 Hz.
    let mut pending_human: Option<PoseStamped> = None;
    let mut last_answer = f64::NEG_INFINITY;
    loop {
        let now = started.elapsed().as_secs_f64();
        let mut due = next_tick;
        if pending_human.is_some() {
            due = due.min(last_answer + PERIOD / 2.0);
        }
        let wait = (due - now).max(0.0);
        poll.poll(&mut events, Some(Duration::from_secs_f64(wait)))
            .map_err(|e| RosError::dds("polling", e))?;
        let now = started.elapsed().as_secs_f64();
        // Edge-triggered: drain every subscription that fired (and cheaply the rest).
        let feed = |k: TopicKey, input: Input, core: &mut PlannerCore| {
            record_in(k, &input);
            publish(core.handle(input, now));
        };
        if let Some(m) = clock.as_ref().and_then(|c| c.drain().pop()) {
            feed(TopicKey::Clock, Input::Clock(m.clock), &mut core);
        }
        if let Some(m) = robot.drain().pop() {
            feed(TopicKey::RobotPose, Input::RobotPose(m), &mut core);
        }
        for m in tasks.drain() {
            feed(TopicKey::TaskStatus, Input::TaskStatus(m.data), &mut core);
        }
        if let Some(m) = human.drain().pop() {
            pending_human = Some(m);
        }
        if now - last_answer >= PERIOD / 2.0 {
            if let Some(m) = pending_human.take() {
                feed(TopicKey::HumanPose, Input::HumanPose(m), &mut core);
                last_answer = now;
            }
        }
        for m in scene.drain() {
            feed(TopicKey::Scene, Input::Scene(m.data), &mut core);
        }
        for m in instr.drain() {
            feed(TopicKey::Instruction, Input::Instruction(m.data), &mut core);
        }
        for m in answer.drain() {
            feed(TopicKey::Answer, Input::Answer(m.data), &mut core);
        }
        if now >= next_tick {
            publish(
                endpoints
                    .iter()
                    .flat_map(|e| e.mismatches())
                    .map(|m| status(PlannerEvent::QosIncompatible(m)))
                    .collect(),
            );
            publish(core.poll_session());
            publish(core.tick(now));
            next_tick = now + PERIOD;
            if stop() {
                if let Some(r) = rec.borrow_mut().take() {
                    r.finish()?;
                }
                return Ok(());
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests;
