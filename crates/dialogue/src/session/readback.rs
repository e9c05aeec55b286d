//! The read-back of an uncertain instruction (issue 30, deliverable 2): when the reading is not
//! certain ([`super::coverage`]), or it is a correction, the robot reads its plan back in one
//! sentence naming the stops, and flies only on a plain yes. A no, or a correction, is read
//! again: the operator's correction ("no, the white crate", "no — go to the shelf") becomes the
//! instruction (a bare description replaces the target of a one-target plan) and is read back in
//! turn. A plain no, a correction that cannot be read, or [`MAX_REPHRASE`] refused read-backs end
//! the session with nothing flown ([`DialogueError::PlanNotConfirmed`], whose message asks for
//! the instruction in other words).

use crate::human::{Claim, Reply, Topic};
use crate::offline::correction;
use crate::prototype::{Prototype, Step};
use crate::session::config::MAX_REPHRASE;
use crate::session::context::Ctx;
use crate::session::coverage;
use crate::session::events::Event;
use crate::session::outcome::ResolvedTarget;
use crate::session::safety;
use crate::DialogueError;

/// What the read-back settled.
pub(super) enum Checked {
    /// The plan stands (certain, or confirmed).
    Confirmed,
    /// The operator refused the plan read back; the reply.
    Refused {
        /// The plan as read back.
        plan: String,
        /// What the operator said.
        reply: Reply,
    },
}

/// Reads the plan back when the instruction's reading is not certain ([`coverage`]: spoken, a
/// word guessed, or a content word the chosen objects do not explain) or when `corrected` (a
/// correction is always read back). One sentence names the stops ("I'll fly to the yellow
/// ladder, then back to the start. Is that right?"); only a plain yes confirms it.
pub(super) async fn read_back_plan(
    cx: &mut Ctx<'_>,
    prototype: &Prototype,
    targets: &[ResolvedTarget],
    corrected: u8,
) -> Result<Checked, DialogueError> {
    // A target the offline reader resolved on the geometry, every word placed, is explained
    // by that reading (`TargetDescription::denotes`, never taken from a model's reply).
    let read: Vec<&[String]> = prototype
        .steps
        .iter()
        .filter_map(|s| match s {
            Step::Navigate { target } => Some(target.denotes.as_slice()),
            _ => None,
        })
        .collect();
    let unexplained: Vec<String> = targets
        .iter()
        .enumerate()
        .filter(|(k, t)| !matches!(read.get(*k), Some([only]) if *only == t.object))
        .flat_map(|(_, t)| coverage::unexplained(t, cx.scene))
        .collect();
    let certain =
        !cx.config.spoken_instruction && prototype.guesses.is_empty() && unexplained.is_empty();
    if certain && corrected == 0 {
        return Ok(Checked::Confirmed);
    }
    let (plan, stops) = plan_in_words(cx, prototype, targets);
    let q = cx.question(
        format!("{plan}. Is that right?"),
        Topic::ReadBack {
            claim: Claim::Plan { stops },
        },
        corrected,
    );
    let reply = cx.ask(&q, 0).await?;
    if safety::confirms(&reply) {
        return Ok(Checked::Confirmed);
    }
    Ok(Checked::Refused { plan, reply })
}

/// The plan in one sentence, every step in it ("I'll fly to the white van, then pick up the
/// kit, then fly back to the start, then drop off the kit"), and its stops. A step the reading
/// added or lost (a hover, a landing, a pick-up) is there for the operator to catch.
fn plan_in_words(
    cx: &Ctx<'_>,
    prototype: &Prototype,
    targets: &[ResolvedTarget],
) -> (String, Vec<String>) {
    let mut stops = Vec::new();
    let mut names = Vec::new();
    let mut k = 0;
    for step in &prototype.steps {
        match step {
            Step::Navigate { .. } => {
                let Some(t) = targets.get(k) else { break };
                k += 1;
                let i = cx
                    .scene
                    .object_index(&t.object)
                    .expect("resolved to a scene object");
                // Named so that the operator can tell it from any other object that looks
                // the same ("the nurse `nurse-2` at (4.0, 1.5)" when there are two nurses).
                let all: Vec<usize> = (0..cx.scene.objects.len()).collect();
                names.push(format!("fly to {}", cx.name(i, &all)));
                stops.push(t.object.clone());
            }
            Step::ReturnToStart => {
                names.push("fly back to the start".into());
                stops.push("start".into());
            }
            Step::PickUp { item } => names.push(format!("pick up the {item}")),
            Step::DropOff { items } => names.push(format!("drop off the {}", items.join(" and "))),
            Step::Hover { seconds: Some(s) } => names.push(format!("hover there for {s} s")),
            Step::Hover { seconds: None } => names.push("hover there".into()),
            Step::Land => names.push("land there".into()),
        }
    }
    (format!("I'll {}", names.join(", then ")), stops)
}

/// The prototype to read next after a refused read-back: the correction in the reply read as an
/// instruction, or, when it is only a description ("no, the white one"), that description in
/// place of the target of a one-target plan. A plain no, or a correction that is neither, ends
/// the session. `attempt` counts the refusals so far.
pub(super) fn corrected(
    cx: &mut Ctx<'_>,
    previous: &Prototype,
    plan: String,
    reply: &Reply,
    attempt: u8,
) -> Result<Prototype, DialogueError> {
    let refused = || DialogueError::PlanNotConfirmed { plan: plan.clone() };
    if attempt > MAX_REPHRASE {
        return Err(refused());
    }
    let said = correction(&reply.text).ok_or_else(refused)?;
    if let Ok(p) = read_instruction(cx, &said) {
        return Ok(p);
    }
    let navigations = previous
        .steps
        .iter()
        .filter(|s| matches!(s, Step::Navigate { .. }))
        .count();
    if navigations != 1 {
        return Err(refused());
    }
    let mut p = previous.clone();
    p.guesses.clear();
    for s in p.steps.iter_mut() {
        if let Step::Navigate { target } = s {
            target.text = said.clone();
        }
    }
    cx.recorder.record(&Event::Prototype {
        prototype: p.clone(),
    })?;
    Ok(p)
}

/// The backend's prototype of `text`, recorded, then validated: whatever the backend, a plan
/// that cannot be carried out is refused before anything else.
pub(super) fn read_instruction(cx: &mut Ctx<'_>, text: &str) -> Result<Prototype, DialogueError> {
    let prototype = cx.model.prototype(text, cx.scene, &cx.kb)?;
    cx.recorder.record(&Event::Prototype {
        prototype: prototype.clone(),
    })?;
    prototype
        .validate()
        .map_err(|reason| DialogueError::BadPlan {
            reason,
            plan: prototype.summary(),
        })?;
    cx.said = text.to_string();
    Ok(prototype)
}
