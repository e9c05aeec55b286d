//! The dialogue's error types (a session's, and a human's who could not be asked), in its own file so that the modules that return it and the
//! crate root that re-exports them do not import each other.

use thiserror::Error;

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
    #[error("the plan does not make sense: {reason} (plan: {})", if plan.is_empty() { "nothing before it" } else { plan.as_str() })]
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

/// Why a human could not be asked.
#[derive(Debug, Error)]
pub enum HumanError {
    /// No answer came within the time-out.
    #[error("no answer within {seconds} s")]
    Timeout {
        /// The time-out, seconds.
        seconds: f64,
    },
    /// Nobody can answer any more (input closed, page gone, node stopped).
    #[error("{0}")]
    Closed(String),
    /// Reading the answer failed.
    #[error("{what}: {source}")]
    Io {
        /// What was being read.
        what: String,
        /// The error.
        #[source]
        source: std::io::Error,
    },
    /// Scripted or recorded answers cannot answer this question.
    #[error("{0}")]
    Script(String),
}
