//! The safety rule, in one place: the robot never acts on what the operator did not say.
//!
//! An object becomes passable only on a clear affirmative about *that* object. Every answer,
//! from any front end (terminal, web, voice, ROS) and any language backend, reaches the plan
//! through [`decide`]:
//!
//! - a plain, typed "yes" about the object: passable;
//! - a "yes" that is hedged ("I think so"), inferred ("yes, but not the smoke" about the fire),
//!   or came from speech recognition: read back ("I understood that I can fly through the net.
//!   Is that right?"), and passable only if the reply to the read-back [`confirms`] it with a
//!   plain yes; anything else asks again;
//! - "no", "go around it", "avoid": blocked;
//! - "I don't know": treated as blocked (and the robot says so);
//! - nothing readable about the object (including an answer about another object, or silence):
//!   asked again, at most [`super::MAX_REPHRASE`] times, then treated as blocked.

use crate::backend::{LanguageModel, Reading};
use crate::human::Reply;
use coplan_core::{Answer, Scene};

use crate::DialogueError;

/// What the robot does with one object's reading.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Decision {
    /// Take it as passable.
    Passable,
    /// Take it as blocked.
    Blocked,
    /// The operator cannot judge: blocked, and said so.
    Unknown,
    /// Read the passable back before relying on it.
    ReadBack,
    /// Ask again.
    AskAgain,
}

/// The rule for one object's reading of an answer that was spoken or typed.
pub fn decide(r: Reading, spoken: bool) -> Decision {
    match r.answer {
        Some(Answer::Passable) if !r.hedged && !spoken => Decision::Passable,
        Some(Answer::Passable) => Decision::ReadBack,
        Some(Answer::Blocked) => Decision::Blocked,
        Some(Answer::Unknown) => Decision::Unknown,
        None => Decision::AskAgain,
    }
}

/// Whether the reply to a read-back confirms it: only a plain yes does (read by the strict
/// offline reader whatever the language backend, so no model can confirm on the operator's
/// behalf).
pub fn confirms(reply: &Reply) -> bool {
    crate::offline::confirmation(&reply.text) == Some(true)
}

/// The decision per asked object for one answer, as the session takes it: the backend's
/// readings, each through [`decide`]. The evaluation and every front end see the same rule.
pub fn judge_passability(
    model: &mut dyn LanguageModel,
    answer: &str,
    spoken: bool,
    objects: &[usize],
    scene: &Scene,
) -> Result<Vec<Decision>, DialogueError> {
    let read = model.interpret_passability("", answer, objects, scene)?;
    Ok(read.into_iter().map(|r| decide(r, spoken)).collect())
}
