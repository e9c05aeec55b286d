//! The server's wire types: the state of a mission and of an episode (what `GET` returns and a
//! WebSocket's first message carries) and every event a stream sends. `docs/api.md` documents
//! them; the page's `app.js` reads exactly these fields.

use coplan_core::scene::Point;
use coplan_core::wire::IntentReport;
use coplan_dialogue::{Event, Outcome, Question, Strategy, Turn};
use serde::Serialize;

/// Where a mission is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MissionStatus {
    /// The robot is reading, grounding or planning.
    Planning,
    /// A question is open (`question` says which).
    Asking,
    /// A complete plan is ready to execute.
    Done,
    /// Some leg has no safe path under the answers given.
    NoSafePath,
    /// The session failed (`error` says why).
    Failed,
    /// A question went unanswered for the configured time: the mission ended.
    Expired,
    /// The simulated UAV is flying the plan.
    Executing,
    /// The flight is over.
    Executed,
}

/// Which kind of state this is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// A mode-1 mission.
    Mission,
    /// A mode-2 episode.
    Sim,
}

/// A mission's state.
#[derive(Debug, Clone, Serialize)]
pub struct MissionState {
    /// Its id.
    pub id: u64,
    /// Always [`Kind::Mission`].
    pub kind: Kind,
    /// Where it is.
    pub status: MissionStatus,
    /// The instruction.
    pub instruction: String,
    /// The strategy.
    pub strategy: Strategy,
    /// The dialogue so far.
    pub transcript: Vec<Turn>,
    /// The open question, with its id (answers must name it).
    pub question: Option<Question>,
    /// The outcome, once planned.
    pub outcome: Option<Outcome>,
    /// Why it failed.
    pub error: Option<String>,
    /// The simulated UAV's position during execution.
    pub uav: Option<Point>,
}

/// Where an episode is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SimStatus {
    /// Stepping.
    Running,
    /// Every task is done, or the time limit was reached.
    Done,
}

/// One frame of an episode (the `state` event, 25 Hz).
#[derive(Debug, Clone, Serialize)]
pub struct SimFrame {
    /// Simulated time, seconds.
    pub t: f64,
    /// The robot's position.
    pub robot: Point,
    /// The human's position.
    pub human: Point,
    /// The belief, the human's most likely task, the robot's task and why.
    #[serde(flatten)]
    pub intent: IntentReport,
    /// The task the simulated human heads for (ground truth, for display).
    pub human_goal: Option<String>,
    /// Completed task ids.
    pub completed: Vec<String>,
    /// The robot's open question, when the episode asks (beyond the paper) and the operator has
    /// not answered it yet.
    pub question: Option<SimQuestion>,
    /// Questions asked so far.
    pub questions: usize,
    /// On a team layout (several humans or robots, issue 38, beyond the paper): every agent.
    /// Absent on a single-agent layout; on a team layout the fields above are human 0's and
    /// robot 0's, so a reader of one human and one robot still reads a team's first pair.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub team: Option<TeamFrame>,
}

/// Every agent of a team episode in one frame (`state.team`).
#[derive(Debug, Clone, Serialize)]
pub struct TeamFrame {
    /// Every human, in the layout's order.
    pub humans: Vec<TeamHuman>,
    /// Every robot, in the layout's order.
    pub robots: Vec<TeamRobot>,
    /// Every finished task with who finished it, in the order they were finished.
    pub done_by: Vec<TeamDone>,
}

/// One human of a team frame.
#[derive(Debug, Clone, Serialize)]
pub struct TeamHuman {
    /// `human0`, `human1`, … (the simulator's agent names).
    pub id: String,
    /// Its position.
    pub pos: Point,
    /// The task it heads for (ground truth, for display).
    pub goal: Option<String>,
    /// Its own intent belief, per task id (0 once completed).
    pub belief: std::collections::BTreeMap<String, f64>,
    /// Its most likely task.
    pub human_intent: Option<String>,
    /// That task's probability.
    pub confidence: Option<f64>,
}

/// One robot of a team frame.
#[derive(Debug, Clone, Serialize)]
pub struct TeamRobot {
    /// `robot0`, `robot1`, ….
    pub id: String,
    /// Its position.
    pub pos: Point,
    /// The task it heads for.
    pub task: Option<String>,
    /// Why the coordinator chose it.
    pub reason: coplan_core::intent::Reason,
}

/// A finished task of a team episode.
#[derive(Debug, Clone, Serialize)]
pub struct TeamDone {
    /// The task id.
    pub task: String,
    /// When, simulated seconds.
    pub t: f64,
    /// The agents who finished it (`robot0`, `human1`, …), robots first.
    pub by: Vec<String>,
}

/// A mode-2 question waiting for the operator (`--ask`, beyond the paper).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimQuestion {
    /// Its number in the episode, from 1: the answer must name it (`question_id`).
    pub id: usize,
    /// The question in words.
    pub text: String,
    /// `confirm` ("Are you taking …?": answer yes or no) or `choose` (name one of `tasks`).
    pub kind: &'static str,
    /// The task ids it names.
    pub tasks: Vec<String>,
    /// When it was asked, simulated seconds.
    pub asked_at: f64,
    /// Until when it stays open, simulated seconds.
    pub open_until: f64,
}

/// An episode's final metrics (the `done` event).
#[derive(Debug, Clone, Serialize)]
pub struct SimMetrics {
    /// Time of the last completion, seconds.
    pub completion_time: f64,
    /// Whether the time limit was reached first.
    pub timed_out: bool,
    /// Robot plus human distance, metres.
    pub total_distance: f64,
    /// Human distance, metres.
    pub human_distance: f64,
    /// Mean probability of the human's true target.
    pub avg_true_prob: f64,
    /// Share of steps whose most likely task was the true one.
    pub top1: f64,
    /// Questions the robot asked.
    pub questions: usize,
    /// On a team layout: each robot's distance, metres (`total_distance` is robots plus
    /// humans, `human_distance` every human's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot_distances: Option<Vec<f64>>,
    /// On a team layout: each human's distance, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub human_distances: Option<Vec<f64>>,
}

/// An episode's state.
#[derive(Debug, Clone, Serialize)]
pub struct SimState {
    /// Its id.
    pub id: u64,
    /// Always [`Kind::Sim`].
    pub kind: Kind,
    /// Where it is.
    pub status: SimStatus,
    /// The layout's name.
    pub layout: String,
    /// The latest frame.
    pub state: Option<SimFrame>,
    /// The final metrics, once done.
    pub metrics: Option<SimMetrics>,
}

/// How an answer to a mode-2 question was read (the answer endpoint's response, and the
/// `sim_answer` event with the question's id).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimReading {
    /// What was said (`None`: no answer within the timeout).
    pub answer: Option<String>,
    /// `taking`, `not_taking`, `dont_know` or `timeout`.
    pub reading: &'static str,
    /// The task the reading names.
    pub task: Option<String>,
    /// The read-back, to show and say.
    pub text: String,
}

/// One message of a mission's or an episode's WebSocket stream, tagged by `"type"`.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum StreamEvent {
    /// A mission's state when the stream opens.
    #[serde(rename = "snapshot")]
    MissionSnapshot {
        /// The state.
        state: MissionState,
    },
    /// An episode's state when the stream opens.
    #[serde(rename = "snapshot")]
    SimSnapshot {
        /// The state.
        state: SimState,
    },
    /// The robot asks (the question carries the id an answer must name).
    Question {
        /// The question.
        question: Question,
    },
    /// A dialogue event (turns, prototype, knowledge base, plan), as `--record` writes it.
    Event {
        /// The event.
        event: Event,
    },
    /// The mission's session ended (planned, no safe path, or failed).
    Finished {
        /// The final state.
        state: MissionState,
    },
    /// The simulated UAV moved.
    Uav {
        /// Its position.
        pos: Point,
    },
    /// The flight is over.
    Executed,
    /// An episode frame.
    State(SimFrame),
    /// The robot asks the operator about the human's target (sent once; frames carry it while
    /// it is open).
    SimQuestion {
        /// The question.
        question: SimQuestion,
    },
    /// The answer to a mode-2 question as it was read, or that none came in time.
    SimAnswer {
        /// The question's id.
        question_id: usize,
        /// How the answer was read.
        #[serde(flatten)]
        reading: SimReading,
    },
    /// The episode is over.
    Done(SimMetrics),
}

impl StreamEvent {
    /// The event as the JSON text a stream sends.
    pub fn text(&self) -> String {
        serde_json::to_string(self).expect("stream events serialise")
    }
}
