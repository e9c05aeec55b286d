//! The ROS crate's one error type: what a node's settings, DDS, a scene or layout, a
//! recording or a wait can fail with, each naming the field or the step.

use thiserror::Error;

/// Errors of the bridge.
#[derive(Debug, Error)]
pub enum RosError {
    /// A configuration value is wrong.
    #[error("{field}: {reason}")]
    Config {
        /// Which value (file and path, flag, or topic key).
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// DDS could not create an entity or send.
    #[error("DDS: {what}: {message}")]
    Dds {
        /// What was being done.
        what: String,
        /// RustDDS's message.
        message: String,
    },
    /// The scene given to the planner is invalid.
    #[error("scene: {0}")]
    Scene(String),
    /// Writing the `--record` file, or encoding a message, failed.
    #[error(transparent)]
    Record(#[from] coplan_record::RecordError),
    /// The layout given to the planner or simulator is invalid.
    #[error("layout: {0}")]
    Layout(String),
    /// Waiting for something over DDS took too long.
    #[error("timed out after {seconds} s waiting for {what}")]
    Timeout {
        /// What was awaited.
        what: String,
        /// How long.
        seconds: f64,
    },
}

impl RosError {
    pub(crate) fn dds(what: impl Into<String>, e: impl std::fmt::Debug) -> RosError {
        RosError::Dds {
            what: what.into(),
            message: format!("{e:?}"),
        }
    }
}
