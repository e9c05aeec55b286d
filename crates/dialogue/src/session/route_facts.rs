//! The instruction's route phrases, for this mission only (not a strategy: every strategy
//! starts from them): "avoid X" blocks every object the description matches; "through X" marks
//! X passable when it names exactly one object, read back first when the instruction was spoken
//! or is not plain (a hedge, a condition, a question mark, an ellipsis, a wink: "through the
//! curtain if it's safe" is not a clear yes about the curtain).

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
        let o = &scene.objects[only];
        let living = coplan_core::lexicon::is_living(&o.label);
        if living || o.kind() == coplan_core::scene::ObjectKind::Obstacle {
            // "fly through the receptionist": never through a person, an animal or what the
            // map holds solid, whatever was said.
            let what = if living {
                "a person or an animal"
            } else {
                "solid on the map"
            };
            let text = format!(
                "I will not fly through {}: it is {what}.",
                cx.list(&[only], "and")
            );
            cx.say(Speaker::Robot, &text, Some(About::Obstacle))?;
            continue;
        }
        let vouched = if cx.config.spoken_instruction || c.indirect || unsure(&cx.said) {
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

/// Whether the text's word about the route is not plain: a hedge ("I think", "maybe"), a
/// condition ("if it's safe", "but slowly", "as long as"), a question mark, an ellipsis or a
/// wink anywhere in it. An outside probe found "through the curtain if it's safe", "…, I think"
/// and "through the curtain?" clearing the curtain with no question.
fn unsure(text: &str) -> bool {
    use crate::offline::phrases::{hedged, ironic_or_trailing};
    let condition = coplan_core::lexicon::words(text)
        .iter()
        .any(|w| coplan_core::lexicon::CONDITIONS.contains(&w.as_str()));
    hedged(text) || ironic_or_trailing(text) || condition
}
