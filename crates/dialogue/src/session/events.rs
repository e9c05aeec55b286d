//! What a session records and streams: its header, the turns, the questions, the knowledge base
//! after each change and the final plan, as typed [`Event`]s, and the [`Recorder`] seam they go
//! through (the `--record` file, a web page, the ROS status topic).

use coplan_core::approach::StandOff;
use serde::{Deserialize, Serialize};

use crate::human::Question;
use crate::kb::KnowledgeBase;
use crate::prototype::Prototype;
use crate::session::config::Strategy;
use crate::session::outcome::{LegOut, Metrics, ResolvedTarget, Turn};
use crate::DialogueError;

/// The session's header event: what was run, on which scene, with which settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SessionInfo {
    /// Digest of the scene ([`crate::scene_digest`]).
    pub scene_digest: String,
    /// The instruction.
    pub instruction: String,
    /// The strategy.
    pub strategy: Strategy,
    /// The language backend's name.
    pub backend: String,
    /// τ.
    pub tau: f64,
    /// λ1.
    pub query_cost: f64,
    /// λ2.
    pub verify_cost: f64,
    /// μ, the price on distance, when the session has one (value of information).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distance_cost: Option<f64>,
    /// Seed of the random-choice tool.
    pub seed: u64,
    /// Which stand-off point a tall object's legs end at; left out when it is the default
    /// (`nearest`), so recordings made before the rule existed read the same.
    #[serde(default, skip_serializing_if = "StandOff::is_nearest")]
    pub stand_off: StandOff,
    /// How much farther out a covered stand-off ring may be widened, metres; left out when it
    /// is the default ([`coplan_core::approach::STAND_OFF_REACH`]), as `stand_off` is.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stand_off_reach: Option<f64>,
}

/// One event of a session, as recorded (`--record`: one JSON object per line, tagged by
/// `"event"`) and streamed (the web API, the ROS status topic).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum Event {
    /// The session starts.
    Session(SessionInfo),
    /// Someone spoke.
    Turn(Turn),
    /// The plan prototype.
    Prototype {
        /// The prototype.
        prototype: Prototype,
    },
    /// A question, with its topic, as it is asked.
    Question {
        /// The question.
        question: Question,
    },
    /// The knowledge base after a change.
    Kb {
        /// The knowledge base.
        kb: KnowledgeBase,
    },
    /// The final plan.
    Plan {
        /// The legs.
        legs: Vec<LegOut>,
        /// The targets.
        targets: Vec<ResolvedTarget>,
        /// The counters.
        metrics: Metrics,
    },
}

/// Receives every event of a session as it happens (the `--record` file, a web page).
pub trait Recorder {
    /// Records one event; implementations flush before returning.
    fn record(&mut self, event: &Event) -> Result<(), DialogueError>;
}

/// A recorder that drops everything.
pub struct NoRecord;

impl Recorder for NoRecord {
    fn record(&mut self, _event: &Event) -> Result<(), DialogueError> {
        Ok(())
    }
}
