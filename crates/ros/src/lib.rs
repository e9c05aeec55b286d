//! coplan as ROS 2 nodes: the planner (mode 1 dialogue over topics, mode 2 intent-aware task
//! selection at 100 Hz) and a simulated world, speaking standard ROS 2 messages over DDS through
//! `ros2-client` (pure Rust over RustDDS: RTPS discovery and CDR encoding, no ROS installation).
//!
//! Only this crate links DDS. The nodes are split in two layers: a pure state machine
//! ([`planner::PlannerCore`], [`simnode::SimCore`]) that turns received messages into messages
//! to publish, tested without any network, and a thin event loop ([`planner::node::run_planner`],
//! [`simnode::run_sim`]) that moves messages between the state machine and DDS.
//!
//! Topics, QoS, frame and domain are in [`config`]; the messages in [`msg`]; `docs/ros2.md` has
//! the table of every topic and how to connect Gazebo or a flight controller.

pub mod config;
pub mod cyclone;
mod error;
pub mod events;
#[cfg(test)]
mod fuzz_replay;
pub mod latency;
pub mod limits;
pub mod param_server;
pub mod params;
pub mod planner;
pub mod service;
pub mod simnode;
pub mod teamsim;
pub mod transport;

pub use config::{RosConfig, TopicKey};
/// The messages, from `coplan-record` (which holds them so that recording needs no DDS).
pub use coplan_record::msg;
pub use error::RosError;
pub use transport::Ros;
