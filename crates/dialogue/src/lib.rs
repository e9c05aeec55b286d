//! Mode 1 end to end: from a spoken or typed instruction to a waypoint plan, asking the human
//! only what changes the plan (the paper's "Uncertainty-Mitigation Joint Planning").
//!
//! A [`LanguageModel`] drafts a plan prototype of steps from a fixed action list, assigns every
//! object a prior of being each step's target, and reads the human's answers. Targets with
//! several candidates (prior ≥ τ) are told apart by a tool the words call for (size, distance,
//! direction), a random choice when any will do, or a question; answers become knowledge-base
//! facts reused for the rest of the session. Then the mission's legs go to the core's joint
//! query policy, whose batches become questions in words.
//!
//! ```
//! use coplan_core::Scene;
//! use coplan_dialogue::{run_session, Config, KnowledgeBase, NoRecord, Offline, ScriptedHuman, Truth};
//!
//! let scene = Scene::from_json(&std::fs::read_to_string(
//!     concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/scenes/paper-arena.json")).unwrap()).unwrap();
//! let truth: Truth = serde_json::from_str(
//!     r#"{"items": {"medicine": "black-box"}, "passable": {"net": false, "yellow-box": false}}"#).unwrap();
//! let mut human = ScriptedHuman::new(truth, &scene);
//! let out = run_session(&scene, "Get the medicine from the box and deliver it to the person",
//!     &mut Offline::new(), &mut human, &mut NoRecord, Config::default(), KnowledgeBase::default()).unwrap();
//! assert_eq!(out.targets[0].object, "black-box");
//! assert!(out.complete());
//! ```

pub mod backend;
pub mod human;
pub mod intent_question;
pub mod kb;
pub mod offline;
pub mod openai;
pub mod prototype;
pub mod session;
pub mod wait;

use thiserror::Error;

pub use backend::{Choice, ChoiceReading, Grounding, LanguageModel, Reading, Tool, Usage};
pub use human::{
    channel, AnswerRejected, Answerer, ChannelHuman, Claim, Human, HumanError, ImmediateHuman,
    Question, Reply, ScriptedHuman, Topic, Truth,
};
pub use kb::KnowledgeBase;
pub use offline::Offline;
pub use openai::{OpenAi, OpenAiConfig};
pub use prototype::{Prototype, Step, TargetDescription, ACTIONS};
pub use session::{
    evaluate, fnv1a64, run_session, scene_digest, session, About, Config, Evaluation, Event,
    LegOut, Metrics, NoRecord, Outcome, PathOut, PlanSummary, Recorder, ResolvedTarget,
    SessionInfo, Speaker, Strategy, Turn,
};

/// Errors of a dialogue session.
#[derive(Debug, Error)]
pub enum DialogueError {
    /// The instruction is empty.
    #[error("the instruction is empty; say what the robot should do, e.g. \"get the medicine from the box and deliver it to the person\"")]
    EmptyInstruction,
    /// The offline parser did not understand part of the instruction.
    #[error("the offline parser did not understand \"{unparsed}\" (understood so far: {}); rephrase with get/pick up/take X from Y, deliver/bring it to Z, go to Z, back to your initial position, hover, land — or select a language model with --backend openai --base-url URL --model NAME", if understood.is_empty() { "nothing" } else { understood.as_str() })]
    NotUnderstood {
        /// The steps parsed before the failure.
        understood: String,
        /// The text that was not understood.
        unparsed: String,
    },
    /// No object in the map matches a target description.
    #[error("no object in the map matches \"{description}\"; the map has: {}", known.join(", "))]
    NoMatch {
        /// The description.
        description: String,
        /// What the map has.
        known: Vec<String>,
    },
    /// The human's answers never settled a target.
    #[error("could not tell which object \"{description}\" means after asking three times; nothing to fly")]
    TargetUnresolved {
        /// The description.
        description: String,
    },
    /// The operator does not know which object a description means, and did not let the robot
    /// choose.
    #[error("the operator does not know which object \"{description}\" means and did not let the robot choose; nothing to fly")]
    OperatorUnsure {
        /// The description.
        description: String,
    },
    /// The operator says none of the candidates is meant.
    #[error("the operator says none of {} is \"{description}\"; nothing else in the map matches, so there is nothing to fly", candidates.join(", "))]
    TargetRejected {
        /// The description.
        description: String,
        /// The candidates offered.
        candidates: Vec<String>,
    },
    /// The operator did not confirm the read-back of an uncertain reading.
    #[error("you did not confirm the plan (\"{plan}\"); nothing is flown: say the instruction again in other words")]
    PlanNotConfirmed {
        /// The plan as read back.
        plan: String,
    },
    /// The plan prototype cannot be executed as it stands.
    #[error("the plan does not make sense: {reason} (plan: {plan})")]
    BadPlan {
        /// What is wrong.
        reason: String,
        /// The prototype's summary.
        plan: String,
    },
    /// The human (terminal, web, …) could not be asked.
    #[error("asking the human failed: {0}")]
    Human(HumanError),
    /// A language-model backend failed or replied out of shape.
    #[error("language model: {0}")]
    Backend(String),
    /// The scene does not allow the plan (target inside an obstacle, grid too large, …).
    #[error("{0}")]
    Plan(coplan_core::PlanError),
    /// The query policy could not be set up.
    #[error("{0}")]
    Policy(coplan_core::PolicyError),
    /// A scene lookup failed (an unknown id in a truth file).
    #[error("{0}")]
    Scene(coplan_core::SceneError),
    /// Recording the session failed.
    #[error("recording the session: {0}")]
    Record(String),
}

// By hand rather than `#[from]`: the message already includes the human's error, and a source
// would print it twice in an error chain.
impl From<HumanError> for DialogueError {
    fn from(e: HumanError) -> Self {
        DialogueError::Human(e)
    }
}
