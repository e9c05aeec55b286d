//! The planner node: mode 1 (an instruction and the operator's answers over `std_msgs/String`
//! become a plan per leg as `nav_msgs/Path`, flown leg by leg from the robot's pose) and mode 2
//! (the human's pose drives the intent belief and the coordinator, whose goal is published at
//! the pose rate, 100 Hz from the simulator), with a watchdog that holds the robot when the
//! human's pose stops arriving.
//!
//! [`PlannerCore`] is the node without DDS: inputs in, messages to publish out, time passed in
//! as seconds so tests drive it deterministically. This module dispatches each [`Input`] to its
//! concept and holds what both modes share (the robot's pose, refusals, the clock): `mode1`
//! the dialogue session, legs and leg-following; `mode2` the belief, the coordinator, the
//! questions and the pose watchdog; [`node`] the event loop over DDS
//! ([`node::run_planner`]), whose endpoint table the simulator shares; [`io`] the inputs and
//! outputs all of them share, so imports point one way (`node` → this module → `mode1`,
//! `mode2` → `io`). Status events and intent messages stay typed ([`PlannerEvent`],
//! [`crate::events::IntentMsg`]) until the edge serialises them.

pub mod io;
mod mode1;
mod mode2;
pub mod node;
pub mod team;

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use coplan_core::escalate::EscalationParams;
use coplan_core::intent::{IntentParams, Policy};
use coplan_core::scene::Point;
use coplan_core::Scene;
use coplan_dialogue::Config;
use coplan_sim::Layout;

use crate::config::RosConfig;
use crate::events::{PlannerEvent, Refusal, Refusals};
use crate::limits;
use crate::msg::PoseStamped;
use crate::params::live::Live;
use crate::params::{Changes, Params, Value};
use crate::RosError;
use io::{status, Clock};
pub use io::{Input, Model, Output, PERIOD};
use mode1::Mode1;
use mode2::{Feeds, Mode2};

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
    /// Beyond the paper: in mode 2, a goal never nearer than this to the human's pose, metres
    /// (`mode2::keep_clear`); 0: the paper's goal, the task's point, wherever the human is.
    pub human_clearance: f64,
    /// Beyond the paper: in mode 2, ask the human which task it is taking when the motion cues
    /// stay ambiguous and it pays (`coplan_core::escalate`); `None`: never ask (the paper).
    pub ask: Option<EscalationParams>,
    /// Stamp plans, paths and mission goals with the time on `/clock` (0 until it is heard), as
    /// a ROS node with `use_sim_time` does; else with the wall clock. Mode-2 goals always carry
    /// the stamp of the pose they answer.
    pub use_sim_time: bool,
}

/// `Some(event)` refusing `input` when it is beyond its limit ([`crate::limits`]), before it is
/// read.
fn oversized(input: &Input) -> Option<PlannerEvent> {
    let (kind, what, len, limit, name) = match input {
        Input::Instruction(t) => (
            Refusal::InstructionTooLong,
            "instruction",
            t.len(),
            limits::MAX_INSTRUCTION,
            "MAX_INSTRUCTION",
        ),
        Input::Answer(t) => (
            Refusal::AnswerTooLong,
            "answer",
            t.len(),
            limits::MAX_ANSWER,
            "MAX_ANSWER",
        ),
        Input::Scene(t) => (
            Refusal::SceneTooLarge,
            "scene",
            t.len(),
            limits::MAX_SCENE,
            "MAX_SCENE",
        ),
        Input::TaskStatus(t) => (
            Refusal::TaskStatusTooLarge,
            "task status",
            t.len(),
            limits::MAX_TASK_STATUS,
            "MAX_TASK_STATUS",
        ),
        _ => return None,
    };
    if len <= limit {
        return None;
    }
    let mut e = PlannerEvent::refused(kind, limits::refused(what, len, limit, name));
    if let (Input::Instruction(t), PlannerEvent::Error { instruction, .. }) = (input, &mut e) {
        *instruction = Some(limits::echo(t));
    }
    Some(e)
}

/// The planner node's state.
pub struct PlannerCore {
    config: RosConfig,
    /// The language model: the dialogue thread's, and the reader of mode-2 answers.
    model: Arc<Mutex<Option<Model>>>,
    mode1: Mode1,
    mode2: Option<Mode2>,
    robot: Option<Point>,
    /// Receipt time (node seconds) of the last robot pose.
    robot_at: Option<f64>,
    /// Rate-limits the refusals, one event per kind a second.
    refusals: Refusals,
    clock: Clock,
    /// The live parameters as they stand.
    live: Live,
}

impl PlannerCore {
    /// A planner with `options`, publishing per `config`.
    pub fn new(config: RosConfig, options: PlannerOptions) -> Result<PlannerCore, RosError> {
        config.validate()?;
        validate(&options)?;
        let intent = options.intent;
        intent.validate().map_err(|e| RosError::Config {
            field: e.name.into(),
            reason: e.to_string(),
        })?;
        let live = Live {
            costs: options.session.costs,
            tau: options.session.tau,
            intent,
        };
        let mode2 = match &options.layout {
            None => None,
            Some(layout) => Some(Mode2::new(
                layout,
                options.policy,
                intent,
                options.ask,
                options.human_clearance,
            )?),
        };
        Ok(PlannerCore {
            config,
            model: Arc::new(Mutex::new(Some(options.model))),
            mode1: Mode1::new(
                options.scene,
                options.session,
                Duration::from_secs_f64(options.answer_timeout),
                options.arrive_radius,
            ),
            mode2,
            robot: None,
            robot_at: None,
            refusals: Refusals::default(),
            clock: Clock {
                use_sim_time: options.use_sim_time,
                clock: None,
            },
            live,
        })
    }

    /// Sets live parameters (`ros2 param set`): checked by the core as at start, then taken
    /// for the next dialogue and the next human pose; the `parameters` status event says so.
    /// A refusal names the value and changes nothing.
    pub fn set_live(&mut self, changes: &Changes) -> Result<Vec<Output>, String> {
        let next = self.live.with(changes)?;
        if let Some(m) = self.mode2.as_mut() {
            m.set_intent(next.intent)?;
        }
        self.mode1.set_costs(next.costs, next.tau);
        self.live = next;
        let changed = changes
            .iter()
            .map(|(n, v)| {
                let j = match v {
                    Value::NotSet => serde_json::Value::Null,
                    Value::Bool(b) => serde_json::json!(b),
                    Value::Integer(i) => serde_json::json!(i),
                    Value::Double(d) => serde_json::json!(d),
                    Value::String(s) => serde_json::json!(s),
                };
                (n.clone(), j)
            })
            .collect();
        Ok(vec![status(PlannerEvent::Parameters { changed })])
    }

    /// Whether a dialogue is running.
    pub fn in_session(&self) -> bool {
        self.mode1.in_session()
    }

    /// Whether a mode-1 mission is being flown.
    pub fn flying_mission(&self) -> bool {
        self.mode1.flying()
    }

    /// Whether the mode-2 watchdog holds the robot.
    pub fn holding(&self) -> bool {
        self.mode2.as_ref().is_some_and(Mode2::holding)
    }

    /// Handles one input received at `now` (node seconds): refused unread beyond its limit,
    /// and its refusals rate-limited.
    pub fn handle(&mut self, input: Input, now: f64) -> Vec<Output> {
        let out = match oversized(&input) {
            Some(e) => vec![status(e)],
            None => self.dispatch(input, now),
        };
        self.pass(out, now)
    }

    /// `out` with its rate-limited events through [`Refusals::pass`].
    fn pass(&mut self, out: Vec<Output>, now: f64) -> Vec<Output> {
        out.into_iter()
            .filter_map(|o| match o {
                Output::Status(e) => self.refusals.pass(e, now).map(Output::Status),
                o => Some(o),
            })
            .collect()
    }

    /// `n` samples on `topic` that did not decode since the last report (`why`: the last
    /// reason), as a rate-limited error event.
    pub fn undecodable(&mut self, topic: &str, n: u64, why: &str, now: f64) -> Vec<Output> {
        let e = PlannerEvent::refused(
            Refusal::Undecodable,
            format!(
                "{n} sample(s) on {topic} dropped: they did not decode ({})",
                limits::echo(why)
            ),
        );
        self.pass(vec![status(e)], now)
    }

    /// One input, to its concept.
    fn dispatch(&mut self, input: Input, now: f64) -> Vec<Output> {
        match input {
            Input::Instruction(text) => {
                self.mode1
                    .instruction(text, &self.model, &self.config, self.robot)
            }
            Input::Answer(text) => self.answer(text),
            Input::Scene(text) => self.mode1.scene_update(&text),
            Input::RobotPose(p) => self.robot_pose(p, now),
            Input::HumanPose(p) => self.human_pose(p, now),
            Input::TaskStatus(text) => match &mut self.mode2 {
                Some(m) => m.task_status(&text),
                None => Vec::new(),
            },
            Input::Clock(t) => {
                self.clock.clock = Some(t);
                Vec::new()
            }
        }
    }

    /// An answer: to the dialogue's open question, else to mode 2's, else ignored.
    fn answer(&mut self, text: String) -> Vec<Output> {
        if self.mode1.answer(&text) {
            return Vec::new();
        }
        if let Some(out) = self
            .mode2
            .as_mut()
            .and_then(|m| m.answer(&text, &self.model))
        {
            return out;
        }
        vec![status(PlannerEvent::Ignored {
            answer: limits::echo(&text),
            message: "no question is waiting for an answer".into(),
            suppressed: None,
        })]
    }

    /// Mode 2 (if the node has one) and what it reads of the rest of the node.
    fn mode2_and_feeds(&mut self) -> Option<(&mut Mode2, Feeds<'_>)> {
        let feeds = Feeds {
            config: &self.config,
            robot: self.robot,
            robot_at: self.robot_at,
            flying: self.mode1.flying(),
        };
        self.mode2.as_mut().map(|m| (m, feeds))
    }

    /// `None` for a pose the planner can use; else what to say about refusing it (rate-limited
    /// by [`PlannerCore::handle`]): a pose in another frame (the planner has no tf, as the
    /// simulator) or with a non-finite position.
    fn refuse_pose(&self, p: &PoseStamped, what: &str) -> Option<Vec<Output>> {
        let frame = &p.header.frame_id;
        let e = if *frame != self.config.frame {
            PlannerEvent::refused(
                Refusal::Frame,
                format!(
                    "{what} pose in frame `{}` dropped: the planner works in `{}` (no tf)",
                    limits::echo(frame),
                    self.config.frame
                ),
            )
        } else if !p.finite() {
            PlannerEvent::refused(
                Refusal::NonFinitePose,
                format!("{what} pose with a non-finite position dropped"),
            )
        } else {
            return None;
        };
        Some(vec![status(e)])
    }

    fn robot_pose(&mut self, p: PoseStamped, now: f64) -> Vec<Output> {
        if let Some(out) = self.refuse_pose(&p, "robot") {
            return out;
        }
        let xy = p.xy();
        self.robot = Some(xy);
        self.robot_at = Some(now);
        let mut out = Vec::new();
        if let Some(m) = &mut self.mode2 {
            out.extend(m.robot_back(now, self.config.human_timeout));
        }
        out.extend(self.mode1.follow_leg(xy, &self.config, &self.clock));
        out
    }

    fn human_pose(&mut self, p: PoseStamped, now: f64) -> Vec<Output> {
        if self.mode2.is_none() {
            return Vec::new();
        }
        if let Some(out) = self.refuse_pose(&p, "human") {
            return out;
        }
        match self.mode2_and_feeds() {
            Some((m, feeds)) => m.human_pose(p, now, feeds),
            None => Vec::new(),
        }
    }

    /// Periodic work at `now`: the watchdog, the hold goal stream.
    pub fn tick(&mut self, now: f64) -> Vec<Output> {
        match self.mode2_and_feeds() {
            Some((m, feeds)) => m.watchdog(now, feeds),
            None => Vec::new(),
        }
    }

    /// Drains the dialogue thread: questions to publish, and the outcome when it ends.
    pub fn poll_session(&mut self) -> Vec<Output> {
        self.mode1.poll_session(&self.config, &self.clock)
    }

    /// Waits (up to `timeout`) until the dialogue thread has something, for tests.
    pub fn wait_session(&mut self, timeout: Duration) -> Vec<Output> {
        let deadline = Instant::now() + timeout;
        loop {
            let out = self.poll_session();
            if !out.is_empty() || !self.in_session() || Instant::now() >= deadline {
                return out;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
    }
}

/// The options' own checks (the layout's are made when mode 2 is built from it).
/// The planner's parameters: the live ones ([`Live`]), the bridge's settings and the
/// read-only ones it was started with, by the names of its flags.
pub fn parameters(config: &RosConfig, options: &PlannerOptions) -> Params {
    let mut p = Params::new("planner");
    Live {
        costs: options.session.costs,
        tau: options.session.tau,
        intent: options.intent,
    }
    .declare(&mut p);
    p.declare_config(config);
    let s = &options.session;
    let int = |v: u64| Value::Integer(i64::try_from(v).unwrap_or(i64::MAX));
    let fixed = [
        (
            "policy",
            Value::String(options.policy.name().into()),
            "mode-2 policy",
        ),
        (
            "strategy",
            Value::String(s.strategy.name().into()),
            "mode-1 strategy",
        ),
        (
            "exact_limit",
            int(s.exact_limit as u64),
            "largest exact dynamic program",
        ),
        ("seed", int(s.seed), "seed of the random-choice tool"),
        (
            "answer_timeout",
            Value::Double(options.answer_timeout),
            "question time-out, s",
        ),
        (
            "arrive_radius",
            Value::Double(options.arrive_radius),
            "leg end radius, m",
        ),
        (
            "human_clearance",
            Value::Double(options.human_clearance),
            "mode 2: least goal distance from the human, m (beyond the paper)",
        ),
        (
            "use_sim_time",
            Value::Bool(options.use_sim_time),
            "stamp with /clock's time",
        ),
        (
            "ask",
            Value::Bool(options.ask.is_some()),
            "mode 2: ask the human (beyond the paper)",
        ),
    ];
    for (name, v, d) in fixed {
        p.fixed(name, v, d);
    }
    p
}

fn validate(options: &PlannerOptions) -> Result<(), RosError> {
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
    let c = options.human_clearance;
    if !(c.is_finite() && c >= 0.0) {
        return Err(RosError::Config {
            field: "human clearance".into(),
            reason: format!("{c} must be a number of metres, at least 0"),
        });
    }
    if let Some(l) = options.layout.as_ref().filter(|l| c >= l.completion_radius) {
        // A cooperative task needs both within the completion radius of its point: with the
        // human on the point, a robot kept this far away could never complete it.
        return Err(RosError::Config {
            field: "human clearance".into(),
            reason: format!(
                "{c} m must be below the layout's completion_radius ({} m), or a cooperative \
                 task with the human on its point could never be done",
                l.completion_radius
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
    Ok(())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod clearance_tests;
#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod live_tests;
#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests;
