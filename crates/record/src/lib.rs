//! Recording for coplan, with no DDS in it: the ROS 2 messages ([`msg`]), their one CDR encoder
//! ([`cdr`]) and the recorder of MCAP and JSON lines files ([`Recording`]).
//!
//! The messages and the encoder live here rather than in the ROS bridge so that the commands
//! that only record (`coplan plan --record`, `coplan sim --record`) do not link a DDS stack,
//! and so that a recording holds exactly the bytes a DDS carrier sends: both use [`cdr::encode`].

pub mod cdr;
mod error;
pub mod msg;
mod recording;

pub use error::RecordError;
pub use recording::{now_ns, schema, Recording, FLUSH_INTERVAL};
