//! Recording for coplan, with no DDS in it: the ROS 2 messages ([`msg`]), their one CDR encoder
//! ([`cdr`]) and the recorder of MCAP and JSON lines files ([`Recording`]).
//!
//! The messages and the encoder live here rather than in the ROS bridge so that the commands
//! that only record (`coplan plan --record`, `coplan sim --record`) do not link a DDS stack,
//! and so that a recording holds exactly the bytes a DDS carrier sends: both use [`cdr::encode`].

pub mod cdr;
pub mod msg;
mod recording;

use thiserror::Error;

pub use recording::{now_ns, schema, Recording};

/// Errors of recording and of the CDR encoding.
#[derive(Debug, Error)]
pub enum RecordError {
    /// The file cannot be made (bad extension, cannot create, cannot start the format).
    #[error("--record {path}: {reason}")]
    Create {
        /// The file.
        path: String,
        /// What is wrong.
        reason: String,
    },
    /// Writing to a recording failed.
    #[error("recording: {path}: {message}")]
    Write {
        /// The file.
        path: String,
        /// What failed.
        message: String,
    },
    /// A message could not be CDR-encoded or decoded.
    #[error("CDR: {ros_type}: {message}")]
    Cdr {
        /// The ROS 2 type (`geometry_msgs/msg/PoseStamped`), or `sample` when decoding.
        ros_type: String,
        /// The encoder's message.
        message: String,
    },
}
