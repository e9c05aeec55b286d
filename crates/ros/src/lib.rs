//! coplan as ROS 2 nodes: the planner (mode 1 dialogue over topics, mode 2 intent-aware task
//! selection at 100 Hz) and a simulated world, speaking standard ROS 2 messages over DDS through
//! `ros2-client` (pure Rust over RustDDS: RTPS discovery and CDR encoding, no ROS installation).
//!
//! Only this crate links DDS. The nodes are split in two layers: a pure state machine
//! ([`planner::PlannerCore`], [`simnode::SimCore`]) that turns received messages into messages
//! to publish, tested without any network, and a thin event loop ([`planner::run_planner`],
//! [`simnode::run_sim`]) that moves messages between the state machine and DDS.
//!
//! Topics, QoS, frame and domain are in [`config`]; the messages in [`msg`]; `docs/ros2.md` has
//! the table of every topic and how to connect Gazebo or a flight controller.

pub mod config;
pub mod cyclone;
pub mod events;
pub mod latency;
pub mod planner;
pub mod simnode;
pub mod transport;

use thiserror::Error;

pub use config::{RosConfig, TopicKey};
/// The messages, from `coplan-record` (which holds them so that recording needs no DDS).
pub use coplan_record::msg;
pub use transport::Ros;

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
