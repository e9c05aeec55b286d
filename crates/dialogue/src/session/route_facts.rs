//! The instruction's route phrases, for this mission only (not a strategy: every strategy
//! starts from them): "avoid X" blocks every object the description matches; "through X" marks
//! X passable when it names exactly one object, read back first when the instruction was spoken.

use crate::human::{Claim, Topic};
use crate::prototype::{Prototype, TargetDescription};
use crate::session::context::Ctx;
use crate::session::outcome::{About, Speaker};
use crate::session::safety;
use crate::session::targets::candidates;
use crate::DialogueError;

/// Applies the instruction's route phrases for this mission: "avoid X" blocks every object the
/// description matches; "through X" marks X passable when the description names exactly one
/// object (read back first when the instruction was spoken), and is ignored, with a word from
/// the robot, when it names several. The robot says what it will do.
pub(super) async fn route_facts(
    cx: &mut Ctx<'_>,
    prototype: &Prototype,
) -> Result<(), DialogueError> {
    let scene = cx.scene;
    for c in &prototype.route {
        let target = TargetDescription {
            text: c.description.clone(),
            item: None,
            ..Default::default()
        };
        let (_, cands) = candidates(cx, &target)?;
        let ids: Vec<String> = cands.iter().map(|&i| scene.objects[i].id.clone()).collect();
        if !c.passable {
            for id in &ids {
                cx.route.insert(id.clone(), false);
            }
            let text = format!("I will avoid {}.", cx.list(&cands, "and"));
            cx.say(Speaker::Robot, &text, Some(About::Obstacle))?;
            continue;
        }
        let [only] = cands[..] else {
            let text = format!(
                "You said I can fly through {}, but that could be {}: I will not assume any of them is passable.",
                c.description,
                cx.list(&cands, "or")
            );
            cx.say(Speaker::Robot, &text, Some(About::Obstacle))?;
            continue;
        };
        let vouched = if cx.config.spoken_instruction {
            let q = cx.question(
                format!(
                    "I understood that I can fly through {}. Is that right?",
                    cx.list(&[only], "and")
                ),
                Topic::ReadBack {
                    claim: Claim::Passable {
                        objects: vec![ids[0].clone()],
                    },
                },
                0,
            );
            let reply = cx.ask(&q, 1).await?;
            safety::confirms(&reply)
        } else {
            true
        };
        if vouched {
            cx.route.insert(ids[0].clone(), true);
            let text = format!(
                "As you said, I will treat {} as passable.",
                cx.list(&[only], "and")
            );
            cx.say(Speaker::Robot, &text, Some(About::Obstacle))?;
        }
    }
    Ok(())
}
