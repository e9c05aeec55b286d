//! Reading a `--record` file back for `coplan plan --replay`: its JSON lines parsed into
//! [`Event`]s, and the last session in it taken apart into its instruction, the digest of its
//! scene and the human's answers in order. It takes the file's text, so that the CLI's file
//! reader and the `replay` fuzz target (docs/fuzzing.md) run the same code.
//!
//! Bounds: at most [`MAX_RECORDING_BYTES`] of text; each line is one JSON value, nested no
//! deeper than serde_json's recursion limit (128), so memory follows the input's size.

use thiserror::Error;

use crate::session::events::Event;
use crate::session::outcome::Speaker;

/// The largest recording replayed, in bytes (a session of a few dozen turns is some 100 KB).
pub const MAX_RECORDING_BYTES: usize = 64 << 20;

/// Why a recording cannot be replayed.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum ReplayError {
    /// The text is larger than [`MAX_RECORDING_BYTES`].
    #[error("{bytes} bytes, more than the {MAX_RECORDING_BYTES} a recording may hold")]
    TooLarge {
        /// Its size.
        bytes: usize,
    },
    /// A line is not an event.
    #[error("line {line}: {reason}")]
    BadLine {
        /// The line's number, from 1.
        line: usize,
        /// What is wrong with it (serde's message, with its column).
        reason: String,
    },
    /// No `session` event: nothing says what was run.
    #[error("no session event found")]
    NoSession,
}

/// What a recording replays: its last session's instruction, scene digest and answers.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Replayed {
    /// The instruction.
    pub instruction: String,
    /// The digest of the scene it ran on ([`crate::scene_digest`]).
    pub scene_digest: String,
    /// The human's answers to questions, in order.
    pub answers: Vec<String>,
}

/// Every event of a recording's text, in order; blank lines are skipped.
pub fn events(text: &str) -> Result<Vec<Event>, ReplayError> {
    if text.len() > MAX_RECORDING_BYTES {
        return Err(ReplayError::TooLarge { bytes: text.len() });
    }
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, line)| {
            serde_json::from_str(line).map_err(|e| ReplayError::BadLine {
                line: i + 1,
                reason: e.to_string(),
            })
        })
        .collect()
}

/// The last session of a recording's text. Only turns the human spoke about a question count
/// as answers; the robot's turns, and human turns about nothing asked, are left out.
pub fn replayed(text: &str) -> Result<Replayed, ReplayError> {
    let mut last: Option<Replayed> = None;
    for event in events(text)? {
        match event {
            // The last session in the file is the one replayed.
            Event::Session(info) => {
                last = Some(Replayed {
                    instruction: info.instruction,
                    scene_digest: info.scene_digest,
                    answers: Vec::new(),
                });
            }
            Event::Turn(t) if t.speaker == Speaker::Human && t.about.is_some() => {
                if let Some(r) = last.as_mut() {
                    r.answers.push(t.text);
                }
            }
            _ => {}
        }
    }
    last.ok_or(ReplayError::NoSession)
}
