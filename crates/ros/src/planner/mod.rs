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
//! questions and the pose watchdog; [`node`] the event loop over DDS ([`run_planner`]), whose
//! endpoint table the simulator shares. Status events and intent messages stay typed
//! ([`PlannerEvent`], [`IntentMsg`]) until the edge serialises them.

mod mode1;
mod mode2;
pub mod node;

use std::sync::{Arc, Mutex};
use std::time::Duration;

use coplan_core::escalate::EscalationParams;
use coplan_core::intent::{IntentParams, Policy};
use coplan_core::scene::Point;
use coplan_core::Scene;
use coplan_dialogue::{Config, KnowledgeBase, LanguageModel};
use coplan_sim::Layout;

use crate::config::RosConfig;
use crate::events::{IntentMsg, PlannerEvent, Throttle};
use crate::msg::{Path, PoseStamped, Time};
use crate::RosError;
use mode1::{Mission, Session};
use mode2::Mode2;
pub use node::run_planner;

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
    /// Mode-2 belief and chosen task (JSON on the wire).
    Intent(IntentMsg),
    /// The same belief as numbers (`std_msgs/Float64MultiArray`), right after each `Intent`.
    Belief(crate::msg::Float64MultiArray),
    /// An event (JSON on the wire, and on `/rosout` at its level).
    Status(PlannerEvent),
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
    Output::Status(e)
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
        let mode2 = match &options.layout {
            None => None,
            Some(layout) => Some(Mode2::new(layout, options.policy, intent, options.ask)?),
        };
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
        self.mode2.as_ref().is_some_and(Mode2::holding)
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
        if let Some(m) = &mut self.mode2 {
            out.extend(m.robot_back(now, self.config.human_timeout));
        }
        out.extend(self.follow_leg(xy));
        out
    }

    /// Periodic work at `now`: the watchdog, the hold goal stream.
    pub fn tick(&mut self, now: f64) -> Vec<Output> {
        self.watchdog(now)
    }
}

/// The options' own checks (the layout's are made when mode 2 is built from it).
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
mod tests;
