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
mod error;
pub mod human;
pub mod intent_question;
pub mod kb;
pub mod offline;
pub mod openai;
pub mod prototype;
pub mod session;
pub mod wait;

pub use backend::{Choice, ChoiceReading, Grounding, LanguageModel, Reading, Tool, Usage};
pub use error::{DialogueError, HumanError};
pub use human::{
    channel, AnswerRejected, Answerer, ChannelHuman, Claim, Human, ImmediateHuman, Question, Reply,
    ScriptedHuman, Topic, Truth,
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
