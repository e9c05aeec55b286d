//! The recording crate's one error type: creating or writing a recording, and the CDR codec.

use thiserror::Error;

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
