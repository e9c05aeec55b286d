//! The JSON the nodes publish on `std_msgs/String` topics: one typed event per thing that can
//! happen (the planner's and the sim's `status`) and the mode-2 intent message. Documented in
//! `docs/ros2.md`; the JSON is the `"event"`-tagged form of these types. Both nodes rate-limit
//! their error events with [`Throttle`]s, the planner one per [`Refusal`] kind ([`Refusals`]).

use coplan_core::scene::Point;
use coplan_core::wire::IntentReport;
use coplan_dialogue::PlanSummary;
use serde::Serialize;

/// Where a dialogue plans from.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PlanFrom {
    /// The last robot pose received.
    RobotPose(Point),
    /// The scene file's start (no robot pose yet).
    SceneStart(Point),
}

/// One event on the planner's `status` topic.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum PlannerEvent {
    /// An instruction arrived while a dialogue runs.
    Busy {
        /// The instruction (its echo: [`crate::limits::echo`]).
        instruction: String,
        /// Why it was refused.
        message: String,
        /// `busy` events not said since the last one (at most one a second is).
        #[serde(skip_serializing_if = "Option::is_none")]
        suppressed: Option<u64>,
    },
    /// Something was refused or failed.
    Error {
        /// What kind of refusal, for those that are rate-limited (one a second per kind).
        #[serde(skip_serializing_if = "Option::is_none")]
        kind: Option<Refusal>,
        /// The instruction concerned, if any (its echo: [`crate::limits::echo`]).
        #[serde(skip_serializing_if = "Option::is_none")]
        instruction: Option<String>,
        /// What went wrong.
        message: String,
        /// Errors of the same kind not reported since the last one (at most one a second is).
        #[serde(skip_serializing_if = "Option::is_none")]
        suppressed: Option<u64>,
    },
    /// Live parameters were set (`ros2 param set`): each one's new value, `null` for one
    /// unset; they take effect from the next dialogue (costs, `tau`) or human pose (the
    /// intent parameters).
    Parameters {
        /// Name → new value.
        changed: std::collections::BTreeMap<String, serde_json::Value>,
    },
    /// A dialogue started.
    Session {
        /// Where it plans from.
        from: Option<PlanFrom>,
    },
    /// An answer arrived with no question open.
    Ignored {
        /// The answer (its echo: [`crate::limits::echo`]).
        answer: String,
        /// Why it was ignored.
        message: String,
        /// `ignored` events not said since the last one (at most one a second is).
        #[serde(skip_serializing_if = "Option::is_none")]
        suppressed: Option<u64>,
    },
    /// A new scene was accepted.
    Scene {
        /// Its number of objects.
        objects: usize,
        /// `now`, or `to the next instruction` while a dialogue runs.
        applies: &'static str,
    },
    /// The robot reached the end of a leg.
    LegReached {
        /// The leg's index.
        leg: usize,
        /// Where the robot was.
        at: Point,
    },
    /// The last leg is reached.
    MissionComplete {
        /// The number of legs.
        legs: usize,
    },
    /// Human poses arrive again after a hold.
    Resume {
        /// In words.
        message: String,
    },
    /// The planner waits for its first robot pose.
    Waiting {
        /// In words.
        message: String,
    },
    /// The task status names a new epoch: the simulator (or the task tracker) restarted, so the
    /// belief, the coordinator and any hold start afresh.
    Restart {
        /// The new epoch.
        epoch: String,
        /// The one before.
        previous: String,
    },
    /// The watchdog holds the robot.
    Hold {
        /// In words.
        message: String,
        /// The hold point.
        at: Point,
    },
    /// The dialogue ended without a safe path for some leg.
    NoSafePath {
        /// The plan.
        #[serde(flatten)]
        summary: PlanSummary,
        /// In words.
        message: String,
    },
    /// Mode 2 asks the human which task it is taking (beyond the paper): the question also goes
    /// out on `question`.
    IntentQuestion {
        /// The question in words.
        question: String,
        /// The task ids it names.
        tasks: Vec<String>,
        /// The expected seconds knowing the answer saves.
        saving: f64,
    },
    /// The answer to a mode-2 question, as read (evidence for the belief, never an order).
    IntentAnswer {
        /// The answer as given (its echo: [`crate::limits::echo`]).
        answer: String,
        /// How it was read.
        reading: String,
    },
    /// A peer's QoS does not match one of our topics' (no data flows between the two); the
    /// simulator reports its own with this event too.
    QosIncompatible(crate::transport::QosMismatch),
    /// The dialogue ended with a plan (its legs follow on `plan`).
    Plan {
        /// The plan.
        #[serde(flatten)]
        summary: PlanSummary,
    },
}

impl PlannerEvent {
    /// An error event without an instruction.
    pub fn error(message: impl Into<String>) -> PlannerEvent {
        PlannerEvent::Error {
            kind: None,
            instruction: None,
            message: message.into(),
            suppressed: None,
        }
    }

    /// An error event of a rate-limited `kind`.
    pub fn refused(kind: Refusal, message: impl Into<String>) -> PlannerEvent {
        PlannerEvent::Error {
            kind: Some(kind),
            instruction: None,
            message: message.into(),
            suppressed: None,
        }
    }

    /// The kind it is rate-limited by, if it is: refusals, `busy` and `ignored`.
    pub fn refusal(&self) -> Option<Refusal> {
        match self {
            PlannerEvent::Error { kind, .. } => *kind,
            PlannerEvent::Busy { .. } => Some(Refusal::Busy),
            PlannerEvent::Ignored { .. } => Some(Refusal::Ignored),
            _ => None,
        }
    }

    /// Sets the count of events of its kind not said since the last one (none for 0).
    fn set_suppressed(&mut self, n: u64) {
        if let PlannerEvent::Error { suppressed, .. }
        | PlannerEvent::Busy { suppressed, .. }
        | PlannerEvent::Ignored { suppressed, .. } = self
        {
            *suppressed = (n > 0).then_some(n);
        }
    }

    /// The event as JSON text.
    pub fn text(&self) -> String {
        serde_json::to_string(self).expect("status events serialise")
    }

    /// Its `/rosout` level: errors at ERROR; holds, refusals, QoS mismatches and missing safe
    /// paths at WARN; the rest at INFO.
    pub fn level(&self) -> u8 {
        use crate::msg::Log;
        match self {
            PlannerEvent::Error { .. } => Log::ERROR,
            PlannerEvent::Hold { .. }
            | PlannerEvent::Busy { .. }
            | PlannerEvent::Ignored { .. }
            | PlannerEvent::NoSafePath { .. }
            | PlannerEvent::QosIncompatible(_) => Log::WARN,
            _ => Log::INFO,
        }
    }
}

/// The planner's mode-2 `intent` message.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IntentMsg {
    /// The stamp of the pose it answers (of the hold goal while holding), seconds.
    pub stamp: f64,
    /// The belief, the human's most likely task, the robot's task and why.
    #[serde(flatten)]
    pub intent: IntentReport,
    /// Whether the watchdog holds the robot.
    pub holding: bool,
    /// Completed task ids.
    pub completed: Vec<String>,
}

impl IntentMsg {
    /// The message as JSON text.
    pub fn text(&self) -> String {
        serde_json::to_string(self).expect("intent messages serialise")
    }
}

/// The typed twin of an `intent` message: the belief `p` over the tasks named `ids` as a
/// `std_msgs/Float64MultiArray` for plotting and `ros2 topic echo --field data`, tasks in id
/// order (as the JSON lists them), one dimension labelled `tasks:<id>,<id>,…` so a reader knows
/// which value is which; the robot's task and the reason stay in the JSON.
pub fn belief_array(ids: &[String], p: &[f64]) -> crate::msg::Float64MultiArray {
    use crate::msg::{Float64MultiArray, MultiArrayDimension, MultiArrayLayout};
    let mut order: Vec<usize> = (0..ids.len().min(p.len())).collect();
    order.sort_by(|&a, &b| ids[a].cmp(&ids[b]));
    let label: Vec<&str> = order.iter().map(|&i| ids[i].as_str()).collect();
    let n = u32::try_from(order.len()).unwrap_or(u32::MAX);
    Float64MultiArray {
        layout: MultiArrayLayout {
            dim: vec![MultiArrayDimension {
                label: format!("tasks:{}", label.join(",")),
                size: n,
                stride: n,
            }],
            data_offset: 0,
        },
        data: order.iter().map(|&i| p[i]).collect(),
    }
}

/// One event on the simulator's `sim_status` topic.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum SimEvent {
    /// A command was refused.
    Error {
        /// What was wrong with it.
        message: String,
        /// Errors not reported since the last one (at most one a second is, in simulated time).
        #[serde(skip_serializing_if = "Option::is_none")]
        suppressed: Option<u64>,
    },
    /// A goal or path the robot cannot fly: it stops where it is.
    Unreachable {
        /// The goal, or the first point of the path outside the arena.
        goal: Point,
        /// Why.
        message: String,
    },
    /// The human's pose is withheld from now (`--human-pose-outage`).
    HumanPoseOutage {
        /// Simulated time, seconds.
        t: f64,
    },
    /// The human's pose is published again.
    HumanPoseBack {
        /// Simulated time, seconds.
        t: f64,
    },
    /// A task was completed.
    Completed(SimCompletion),
    /// The episode ended: its result.
    Finished {
        /// Whether it hit the time limit.
        timed_out: bool,
        /// Simulated seconds until the last task was done (or the limit).
        completion_time: f64,
        /// Metres the robot flew.
        robot_distance: f64,
        /// Metres the human walked.
        human_distance: f64,
        /// Every completion, in time order.
        completions: Vec<SimCompletion>,
    },
    /// A peer's QoS does not match one of the simulator's topics'.
    QosIncompatible(crate::transport::QosMismatch),
    /// On a team layout (issue 38): a task was completed, by these agents.
    TeamCompleted(TeamCompletion),
    /// On a team layout: the episode ended.
    TeamFinished {
        /// Whether it hit the time limit.
        timed_out: bool,
        /// Simulated seconds until the last task was done (or the limit).
        completion_time: f64,
        /// Metres each robot flew, in the layout's order.
        robot_distances: Vec<f64>,
        /// Metres each human walked.
        human_distances: Vec<f64>,
        /// Every completion, in time order.
        completions: Vec<TeamCompletion>,
    },
}

/// A team task's completion, by task id and agent names.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TeamCompletion {
    /// The task id.
    pub task: String,
    /// Simulated time, seconds.
    pub t: f64,
    /// The agents who did it (`robot0`, `human1`, …), robots first.
    pub by: Vec<String>,
}

/// A task's completion, by task id.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimCompletion {
    /// The task id.
    pub task: String,
    /// Simulated time, seconds.
    pub t: f64,
    /// `robot`, `human` or `both`.
    pub by: &'static str,
}

impl SimEvent {
    /// An error event, with the number suppressed since the last one when that is not 0.
    pub fn error(message: impl Into<String>, suppressed: u64) -> SimEvent {
        SimEvent::Error {
            message: message.into(),
            suppressed: (suppressed > 0).then_some(suppressed),
        }
    }

    /// The event as JSON text.
    pub fn text(&self) -> String {
        serde_json::to_string(self).expect("status events serialise")
    }

    /// Its `/rosout` level: errors at ERROR; QoS mismatches, unreachable goals and pose
    /// outages at WARN; the rest at INFO.
    pub fn level(&self) -> u8 {
        use crate::msg::Log;
        match self {
            SimEvent::Error { .. } => Log::ERROR,
            SimEvent::Unreachable { .. }
            | SimEvent::HumanPoseOutage { .. }
            | SimEvent::QosIncompatible(_) => Log::WARN,
            _ => Log::INFO,
        }
    }
}

/// The simulator's task status: a full snapshot of the completed task ids at simulated time
/// `t`, with the run's epoch and the snapshot's sequence number (what the planner reads).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TaskSnapshot {
    /// Simulated time, seconds.
    pub t: f64,
    /// The completed task ids, in the layout's order.
    pub completed: Vec<String>,
    /// The run's epoch.
    pub epoch: String,
    /// The snapshot's number within the epoch, from 1.
    pub seq: u64,
}

impl TaskSnapshot {
    /// The snapshot as JSON text.
    pub fn text(&self) -> String {
        serde_json::to_string(self).expect("task snapshots serialise")
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn the_belief_array_lists_tasks_in_id_order() {
        let a = belief_array(&["b".to_string(), "a".to_string()], &[0.25, 0.75]);
        assert_eq!(a.data, vec![0.75, 0.25]);
        assert_eq!(a.layout.dim[0].label, "tasks:a,b");
        assert_eq!(a.layout.dim[0].size, 2);
    }
}

/// The kinds of refusal whose events are rate-limited, one event per kind a second (in an
/// error event's `kind`; `busy` and `ignored` are events of their own).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Refusal {
    /// A pose with a non-finite position.
    NonFinitePose,
    /// A pose in another frame.
    Frame,
    /// An instruction longer than [`crate::limits::MAX_INSTRUCTION`].
    InstructionTooLong,
    /// An answer longer than [`crate::limits::MAX_ANSWER`].
    AnswerTooLong,
    /// A scene larger than [`crate::limits::MAX_SCENE`].
    SceneTooLarge,
    /// A task status larger than [`crate::limits::MAX_TASK_STATUS`].
    TaskStatusTooLarge,
    /// A path longer than [`crate::limits::MAX_PATH_POSES`] (the simulator).
    PathTooLong,
    /// A task status naming ids that are not tasks of the layout.
    UnknownTask,
    /// A task status that is not the expected JSON.
    BadTaskStatus,
    /// A scene that does not parse or validate.
    BadScene,
    /// An instruction with no scene to plan on.
    NoScene,
    /// Samples that did not decode (malformed CDR, too large a sample).
    Undecodable,
    /// An instruction while a dialogue runs (`busy`).
    Busy,
    /// An answer with no question open (`ignored`).
    Ignored,
}

/// One [`Throttle`] per [`Refusal`]: the planner's events go through [`Refusals::pass`].
#[derive(Debug, Clone, Default)]
pub struct Refusals(std::collections::BTreeMap<Refusal, Throttle>);

impl Refusals {
    /// Whether an event of `kind` may go out at `now` ([`Throttle::admit`]).
    pub fn admit(&mut self, kind: Refusal, now: f64) -> Option<u64> {
        self.0.entry(kind).or_default().admit(now)
    }

    /// `event` at `now`, if it goes out: a rate-limited one is either said (with the count
    /// suppressed since its kind was last said) or counted and left out.
    pub fn pass(&mut self, mut event: PlannerEvent, now: f64) -> Option<PlannerEvent> {
        let Some(kind) = event.refusal() else {
            return Some(event);
        };
        let n = self.admit(kind, now)?;
        event.set_suppressed(n);
        Some(event)
    }
}

/// The rate limit of repeated error events, seconds.
pub const THROTTLE: f64 = 1.0;

/// At most one error event of a kind per [`THROTTLE`] seconds; the rest are counted and the
/// count goes out with the next one (a flood of bad input must not push useful events out of a
/// latched status history). Time is the caller's: node seconds for the planner, simulated time
/// for the simulator.
#[derive(Debug, Clone, Copy, Default)]
pub struct Throttle {
    last: Option<f64>,
    suppressed: u64,
}

impl Throttle {
    /// Whether an event may go out at `now`: `Some(n)` with the number suppressed since the
    /// last one, or `None` (then it is counted).
    pub fn admit(&mut self, now: f64) -> Option<u64> {
        if self.last.is_some_and(|t| now - t < THROTTLE) {
            self.suppressed += 1;
            return None;
        }
        self.last = Some(now);
        Some(std::mem::take(&mut self.suppressed))
    }
}
