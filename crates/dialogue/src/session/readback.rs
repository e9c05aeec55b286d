//! The read-back of an uncertain instruction (issue 30, deliverable 2): when the reading is not
//! certain ([`super::coverage`]), the robot reads its plan back in one sentence naming the stops,
//! and flies only on a plain yes.

use crate::human::{Claim, Topic};
use crate::prototype::{Prototype, Step};
use crate::session::context::Ctx;
use crate::session::coverage;
use crate::session::outcome::ResolvedTarget;
use crate::session::safety;
use crate::DialogueError;

/// Reads the plan back when the instruction's reading is not certain ([`coverage`]): spoken, a
/// word guessed, or a content word the chosen objects do not explain. One sentence names the
/// stops ("I'll fly to the yellow ladder, then back to the start. Is that right?"); only a plain
/// yes lets the robot fly, anything else ends the session with nothing flown.
pub(super) async fn read_back_plan(
    cx: &mut Ctx<'_>,
    prototype: &Prototype,
    targets: &[ResolvedTarget],
) -> Result<(), DialogueError> {
    let unexplained: Vec<String> = targets
        .iter()
        .flat_map(|t| coverage::unexplained(t, cx.scene))
        .collect();
    if !cx.config.spoken_instruction && prototype.guesses.is_empty() && unexplained.is_empty() {
        return Ok(());
    }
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
                names.push(format!("to {}", cx.name(i, &[i])));
                stops.push(t.object.clone());
            }
            Step::ReturnToStart => {
                names.push("back to the start".into());
                stops.push("start".into());
            }
            _ => {}
        }
    }
    let plan = format!("I'll fly {}", names.join(", then "));
    let q = cx.question(
        format!("{plan}. Is that right?"),
        Topic::ReadBack {
            claim: Claim::Plan { stops },
        },
        0,
    );
    let reply = cx.ask(&q, 0).await?;
    if safety::confirms(&reply) {
        return Ok(());
    }
    Err(DialogueError::PlanNotConfirmed { plan })
}
