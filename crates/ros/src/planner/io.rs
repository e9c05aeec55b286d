//! What goes into and out of the planner: the [`Input`]s it receives, the [`Output`]s it
//! publishes (status and intent still typed: the edge, `node`, serialises them once), and the
//! `Clock` that stamps what it publishes. Both modes and the event loop share these, so they
//! live here and every import in `planner/` points one way: `mod.rs`, `mode1`, `mode2` and
//! `node` use this module, and it uses none of them.

use coplan_dialogue::LanguageModel;

use crate::events::{IntentMsg, PlannerEvent};
use crate::msg::{Float64MultiArray, Path, PoseStamped, Time};

/// A language model the session thread can own.
pub type Model = Box<dyn LanguageModel + Send>;

/// The period of the mode-2 goal stream and the watchdog check, seconds.
pub const PERIOD: f64 = 0.01;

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
    Belief(Float64MultiArray),
    /// An event (JSON on the wire, and on `/rosout` at its level).
    Status(PlannerEvent),
}

/// A status output.
pub(super) fn status(e: PlannerEvent) -> Output {
    Output::Status(e)
}

/// The time plans, paths and mission goals are stamped with.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Clock {
    /// Stamp with `/clock`'s time (as a ROS node with `use_sim_time`), else the wall clock.
    pub(super) use_sim_time: bool,
    /// The latest `/clock` time.
    pub(super) clock: Option<Time>,
}

impl Clock {
    /// The stamp for what the planner publishes now: `/clock`'s time with `use_sim_time` (0
    /// before the first), else the wall clock.
    pub(super) fn now(&self) -> Time {
        if self.use_sim_time {
            self.clock.unwrap_or_default()
        } else {
            Time::now()
        }
    }
}
