//! The seam between the dialogue and a language model.
//!
//! The paper uses GPT with structured output for three jobs: drafting the plan prototype,
//! assigning each object a prior of being the target, and reading the human's answers. Each is a
//! method here, so the offline rule-based backend and any OpenAI-compatible endpoint are
//! interchangeable.

use coplan_core::escalate::{Ask, Reply as IntentReply};
use coplan_core::{Answer, Scene};
use serde::{Deserialize, Serialize};

use crate::kb::KnowledgeBase;
use crate::prototype::{Prototype, TargetDescription};
use crate::DialogueError;

/// Language-model usage, the paper's token metric.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Usage {
    /// Calls made.
    pub calls: u64,
    /// Prompt tokens, from the API's `usage` field.
    pub prompt_tokens: u64,
    /// Completion tokens, from the API's `usage` field.
    pub completion_tokens: u64,
}

/// A comparison the words of a description call for, to tell candidates apart without asking.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Tool {
    /// No tool: ask the human if several candidates remain.
    None,
    /// The candidate nearest the robot, or nearest a reference object (scene index).
    Nearest {
        /// The reference object, or `None` for the robot.
        from: Option<usize>,
    },
    /// The candidate farthest from the robot or a reference object.
    Farthest {
        /// The reference object, or `None` for the robot.
        from: Option<usize>,
    },
    /// The largest footprint.
    Largest,
    /// The smallest footprint.
    Smallest,
    /// The leftmost as seen from the robot: the largest lateral coordinate cross(d0, X − p),
    /// d0 from the robot towards the candidates' centroid (the frame convention).
    Leftmost,
    /// The rightmost as seen from the robot: the smallest lateral coordinate.
    Rightmost,
    /// The smallest x (map view: west, "the westernmost").
    Westmost,
    /// The largest x (map view: east).
    Eastmost,
    /// The largest y (map view: top).
    Topmost,
    /// The smallest y (map view: bottom).
    Bottommost,
    /// Any will do: a seeded random choice.
    Random,
}

/// The result of grounding one target description.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Grounding {
    /// Per scene object, the prior probability that it is the intended target.
    pub priors: Vec<f64>,
    /// The tool the words call for.
    pub tool: Tool,
}

/// How the human's answer to a "which one?" question reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Choice {
    /// This candidate (scene index).
    Object(usize),
    /// Any of them will do.
    Any,
    /// The human does not know.
    Unknown,
    /// None of the candidates is meant.
    NoneOfThem,
    /// The answer could not be read.
    Unreadable,
}

/// A choice and whether it was hedged ("I think the black one"): a hedged choice is read back
/// before the robot relies on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ChoiceReading {
    /// The choice.
    pub choice: Choice,
    /// Whether the operator sounded unsure.
    pub hedged: bool,
}

impl ChoiceReading {
    /// A choice said plainly.
    pub fn clear(choice: Choice) -> Self {
        ChoiceReading {
            choice,
            hedged: false,
        }
    }
}

/// How an answer reads about one asked object: passable, blocked, unknown ("I don't know"), or
/// `None` when it says nothing readable about it; `hedged` when the operator sounded unsure
/// ("I think so", "probably", a yes inferred rather than said about this object). The session's
/// safety rule ([`crate::session::safety`]) decides what the robot does with it: only an unhedged,
/// typed passable is taken as it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Reading {
    /// What the answer says, if anything.
    pub answer: Option<Answer>,
    /// Whether it was hedged.
    pub hedged: bool,
}

impl Reading {
    /// Nothing readable.
    pub const UNREADABLE: Reading = Reading {
        answer: None,
        hedged: false,
    };

    /// A plain reading.
    pub fn clear(answer: Answer) -> Self {
        Reading {
            answer: Some(answer),
            hedged: false,
        }
    }

    /// A hedged reading.
    pub fn hedged(answer: Answer) -> Self {
        Reading {
            answer: Some(answer),
            hedged: true,
        }
    }
}

/// A language backend.
pub trait LanguageModel {
    /// A short name for reports (`offline`, `openai:<model>`).
    fn name(&self) -> String;

    /// Drafts a plan prototype from the instruction, the map and the knowledge base.
    fn prototype(
        &mut self,
        instruction: &str,
        scene: &Scene,
        kb: &KnowledgeBase,
    ) -> Result<Prototype, DialogueError>;

    /// Assigns every scene object a prior of being the target of `target`, and names the tool
    /// its words call for.
    fn ground(
        &mut self,
        target: &TargetDescription,
        scene: &Scene,
        kb: &KnowledgeBase,
    ) -> Result<Grounding, DialogueError>;

    /// Reads the human's answer to a question asking which of `candidates` (in the order the
    /// question offered them) is meant; `robot` is where the robot is ("the nearest one").
    fn interpret_choice(
        &mut self,
        question: &str,
        answer: &str,
        candidates: &[usize],
        scene: &Scene,
        robot: [f64; 2],
    ) -> Result<ChoiceReading, DialogueError>;

    /// Reads the human's answer to a question about whether the robot can pass through each of
    /// `objects`: one reading per object.
    fn interpret_passability(
        &mut self,
        question: &str,
        answer: &str,
        objects: &[usize],
        scene: &Scene,
    ) -> Result<Vec<Reading>, DialogueError>;

    /// Reads the answer to a mode-2 question (beyond the paper) about which task the human is
    /// taking, the tasks named by `ids`. The default is the offline reader
    /// ([`crate::intent_question::read_reply`]); a backend may read it otherwise, under the same
    /// rule: only a clear answer naming one task (or yes/no to a confirmation) counts, anything
    /// else is "don't know".
    fn interpret_intent(
        &mut self,
        ask: Ask,
        _question: &str,
        answer: &str,
        ids: &[String],
    ) -> Result<IntentReply, DialogueError> {
        Ok(crate::intent_question::read_reply(ask, answer, ids))
    }

    /// Usage so far.
    fn usage(&self) -> Usage;
}
