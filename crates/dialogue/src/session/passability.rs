//! Asking about obstacles: one question about a batch of objects, its answer through the answer
//! rule ([`crate::session::safety`]), the read-back of every passable that is not a plain typed
//! yes, and what is learnt. Every strategy asks through here.

use coplan_core::Answer;

use crate::human::{Claim, Reply, Topic};
use crate::session::config::MAX_REPHRASE;
use crate::session::context::Ctx;
use crate::session::outcome::{About, Speaker};
use crate::session::safety::{self, Decision};
use crate::DialogueError;

/// Asks about `objects` until each is settled, through the answer rule
/// ([`safety::judge_passability`]): unreadable ones are asked again in other words (at most
/// [`MAX_REPHRASE`] times); passables that are not a plain typed yes are read back, naming each
/// object of the answer with its reading; whatever stays unsettled, or the operator cannot
/// judge, is treated as blocked, which the robot says.
pub(crate) async fn ask_passability(
    cx: &mut Ctx<'_>,
    objects: &[usize],
) -> Result<Vec<Answer>, DialogueError> {
    let mut settled: Vec<Option<Answer>> = vec![None; objects.len()];
    let mut attempt: u8 = 0;
    // A correction given in reply to a read-back, read as the next answer.
    let mut correction: Option<(String, Reply)> = None;
    while attempt <= MAX_REPHRASE {
        let open: Vec<usize> = (0..objects.len())
            .filter(|&k| settled[k].is_none())
            .collect();
        if open.is_empty() {
            break;
        }
        let objs: Vec<usize> = open.iter().map(|&k| objects[k]).collect();
        let corrected = correction.is_some();
        let (text, reply) = match correction.take() {
            Some(c) => c,
            None => ask_once(cx, &objs, attempt).await?,
        };
        let decisions =
            safety::judge_passability(cx.model, &text, &reply.text, reply.spoken, &objs, cx.scene)?;
        let mut read_back = Vec::new();
        let mut blocked_now = Vec::new();
        for (&k, d) in open.iter().zip(decisions) {
            match d {
                // A correction's yes is read back like any other that is not a first plain yes.
                Decision::Passable if corrected => read_back.push(k),
                Decision::Passable => settled[k] = Some(Answer::Passable),
                Decision::Blocked => {
                    settled[k] = Some(Answer::Blocked);
                    blocked_now.push(objects[k]);
                }
                Decision::Unknown => settled[k] = Some(Answer::Unknown),
                Decision::ReadBack => read_back.push(k),
                Decision::AskAgain => {}
            }
        }
        if !read_back.is_empty() {
            let objs: Vec<usize> = read_back.iter().map(|&k| objects[k]).collect();
            match read_back_passable(cx, &objs, &blocked_now, attempt).await? {
                None => {
                    for k in read_back {
                        settled[k] = Some(Answer::Passable);
                    }
                }
                // Not confirmed: a correction in the reply is read next ("no, the tarp is
                // blocked"); otherwise the objects stay open and are asked again.
                Some(reply) => {
                    correction = crate::offline::correction(&reply.text).map(|said| {
                        (
                            text.clone(),
                            Reply {
                                text: said,
                                ..reply
                            },
                        )
                    });
                }
            }
        }
        attempt += 1;
    }
    treat_unsettled(cx, objects, settled)
}

/// The answers once asking is over: whatever is still unsettled is treated as blocked, which
/// the robot says.
fn treat_unsettled(
    cx: &mut Ctx<'_>,
    objects: &[usize],
    settled: Vec<Option<Answer>>,
) -> Result<Vec<Answer>, DialogueError> {
    let answers: Vec<Answer> = settled
        .into_iter()
        .map(|a| a.unwrap_or(Answer::Unknown))
        .collect();
    let unknown: Vec<usize> = objects
        .iter()
        .zip(&answers)
        .filter(|(_, a)| **a == Answer::Unknown)
        .map(|(&o, _)| o)
        .collect();
    if !unknown.is_empty() {
        let text = format!("I'll treat {} as blocked.", cx.list(&unknown, "and"));
        cx.say(Speaker::Robot, &text, Some(About::Obstacle))?;
    }
    Ok(answers)
}

/// Asks whether the robot can pass through `objs` (in other words on later attempts); the
/// question's text and the reply.
async fn ask_once(
    cx: &mut Ctx<'_>,
    objs: &[usize],
    attempt: u8,
) -> Result<(String, Reply), DialogueError> {
    let list = cx.list(objs, "and");
    let text = match attempt {
        0 => format!("Can I fly through {list}?"),
        1 => format!(
            "Sorry, I did not understand. Is it safe to fly through {list}? Please answer yes or no{}.",
            if objs.len() > 1 { " for each" } else { "" }
        ),
        _ => format!(
            "Just yes or no{}: can I pass through {list}?",
            if objs.len() > 1 { ", one per object" } else { "" }
        ),
    };
    let ids: Vec<String> = objs
        .iter()
        .map(|&i| cx.scene.objects[i].id.clone())
        .collect();
    let q = cx.question(text.clone(), Topic::Passability { objects: ids }, attempt);
    let reply = cx.ask(&q, objs.len()).await?;
    Ok((text, reply))
}

/// Reads back an answer's readings, each object with its own ("I understood: the window is
/// blocked, the tarp is passable. Is that right?"); `None` when a plain yes confirms the
/// passable ones, else the reply. The blocked ones stay blocked whatever the reply: blocking
/// needs no confirmation.
async fn read_back_passable(
    cx: &mut Ctx<'_>,
    passable: &[usize],
    blocked: &[usize],
    attempt: u8,
) -> Result<Option<Reply>, DialogueError> {
    let mut parts: Vec<String> = blocked
        .iter()
        .map(|&o| format!("{} is blocked", cx.name(o, &[o])))
        .collect();
    parts.extend(
        passable
            .iter()
            .map(|&o| format!("{} is passable", cx.name(o, passable))),
    );
    let text = if blocked.is_empty() && passable.len() == 1 {
        format!(
            "I understood that I can fly through {}. Is that right?",
            cx.list(passable, "and")
        )
    } else {
        format!("I understood: {}. Is that right?", parts.join(", "))
    };
    let claim = Claim::Passable {
        objects: passable
            .iter()
            .map(|&i| cx.scene.objects[i].id.clone())
            .collect(),
    };
    let q = cx.question(text, Topic::ReadBack { claim }, attempt);
    let reply = cx.ask(&q, passable.len()).await?;
    Ok((!safety::confirms(&reply)).then_some(reply))
}

pub(crate) fn learn(cx: &mut Ctx<'_>, objects: &[usize], answers: &[Answer]) {
    for (&o, a) in objects.iter().zip(answers) {
        let id = cx.scene.objects[o].id.clone();
        match a {
            Answer::Passable => {
                cx.kb.passable.insert(id, true);
            }
            Answer::Blocked => {
                cx.kb.passable.insert(id, false);
            }
            Answer::Unknown => {
                if !cx.kb.unknown.contains(&id) {
                    cx.kb.unknown.push(id);
                }
            }
        }
    }
}
