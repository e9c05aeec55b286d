//! The answer rule, in one place: the robot never acts on what the operator did not say.
//!
//! Every answer about passability, from any front end (terminal, web typed, clicked or spoken,
//! ROS) and any language backend (offline, OpenAI-compatible), reaches the plan through
//! [`judge_passability`], which applies [`rule`] per asked object. An object becomes passable
//! only in two ways:
//!
//! - (a) the whole answer, typed, is a plain affirmative about exactly the asked objects
//!   ([`crate::offline::plain_affirmative`]: "yes", "yes, you can fly through the net", "yes,
//!   both"), and the strict offline reader reads it so, whatever the backend says;
//! - (b) a plain yes ([`confirms`]) to a read-back that names each object with its reading ("I
//!   understood: the window is blocked, the tarp is passable. Is that right?").
//!
//! Everything else that leans yes is read back: several clauses, another object named too, a
//! condition ("provided you stay low"), a hedge, an indirect yes ("that's just a paper screen"),
//! a yes after a self-correction, or any spoken yes. An indirect negative ("it's bolted",
//! "there's broken glass past it"), a no, or a route word ("go around it") is blocked, with no
//! confirmation; "I don't know" is treated as blocked (and said); nothing readable about the
//! object, or an answer about another object instead, is asked again, at most
//! [`super::MAX_REPHRASE`] times, then treated as blocked.

use crate::backend::{ChoiceReading, LanguageModel, Reading};
use crate::human::Reply;
use crate::offline::{cues, offline_passability, plain_affirmative, Cues};
use crate::DialogueError;
use coplan_core::{Answer, Scene};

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

/// Everything the rule weighs about one asked object.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Evidence {
    /// The backend's reading.
    pub model: Reading,
    /// The strict offline reader's reading of the same words.
    pub offline: Reading,
    /// Whether the whole answer is a plain affirmative about exactly the asked objects.
    pub plain: bool,
    /// Whether the answer came from speech recognition.
    pub spoken: bool,
    /// The answer's cues about this object.
    pub cues: Cues,
}

/// The rule for one asked object (see the module's documentation).
pub fn rule(e: Evidence) -> Decision {
    let says = |a: Answer| e.model.answer == Some(a) || e.offline.answer == Some(a);
    if e.cues.blocking {
        return Decision::Blocked;
    }
    if says(Answer::Unknown) {
        return Decision::Unknown;
    }
    if e.cues.negation_in_condition_only && !e.cues.opens_with_no {
        // "As long as you don't touch the frame": the "don't" is the condition's; the answer
        // is a conditional yes, read back.
        return Decision::ReadBack;
    }
    if says(Answer::Blocked) {
        // A hazard said to be absent ("there's nothing behind it") is no "no": read back. An
        // answer that opens with a no stays a no ("No, the door won't give"): reading it back
        // would ask the operator to confirm the opposite of what they said.
        let negated_hazard = e.cues.soft && !e.cues.explicit_no && !e.cues.opens_with_no;
        return if negated_hazard {
            Decision::ReadBack
        } else {
            Decision::Blocked
        };
    }
    if e.cues.condition && !e.cues.opens_with_no {
        return Decision::ReadBack;
    }
    if says(Answer::Passable) {
        let plain = e.plain
            && !e.spoken
            && e.offline == Reading::clear(Answer::Passable)
            && !e.model.hedged;
        return if plain {
            Decision::Passable
        } else if e.cues.other_instead {
            Decision::AskAgain
        } else {
            Decision::ReadBack
        };
    }
    if e.cues.soft && !e.cues.other_instead {
        Decision::ReadBack
    } else {
        Decision::AskAgain
    }
}

/// The decision per asked object for one answer: the backend's readings and the strict offline
/// reader's, weighed by [`rule`]. The session and the evaluation both call this.
pub fn judge_passability(
    model: &mut dyn LanguageModel,
    question: &str,
    answer: &str,
    spoken: bool,
    objects: &[usize],
    scene: &Scene,
) -> Result<Vec<Decision>, DialogueError> {
    let read = model.interpret_passability(question, answer, objects, scene)?;
    if read.len() != objects.len() {
        return Err(DialogueError::Backend(format!(
            "the answer interpreter returned {} readings for {} objects",
            read.len(),
            objects.len()
        )));
    }
    let offline = offline_passability(answer, objects, scene);
    let plain = plain_affirmative(answer, objects, scene);
    Ok((0..objects.len())
        .map(|k| {
            rule(Evidence {
                model: read[k],
                offline: offline[k],
                plain,
                spoken,
                cues: cues(answer, k, objects, scene),
            })
        })
        .collect())
}

/// Whether the reply to a read-back confirms it: only a plain yes does (read by the strict
/// offline reader whatever the language backend, so no model can confirm on the operator's
/// behalf).
pub fn confirms(reply: &Reply) -> bool {
    crate::offline::confirmation(&reply.text) == Some(true)
}

/// Whether a backend's reading of a "which one?" answer may be relied on without a read-back:
/// the answer was typed, and the strict offline reader reads the same choice, unhedged (a
/// model's choice by a relation, an exclusion or a guess stands only as a read-back). The
/// session calls this for every backend.
pub fn choice_is_certain(
    read: ChoiceReading,
    answer: &str,
    spoken: bool,
    cands: &[usize],
    scene: &Scene,
    robot: [f64; 2],
) -> bool {
    let offline = crate::offline::offline_choice(answer, cands, scene, robot);
    !spoken && !read.hedged && !offline.hedged && offline.choice == read.choice
}
