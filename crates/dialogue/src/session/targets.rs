//! Settling each navigation target: ground the description to priors, keep the candidates at
//! or above τ, and tell them apart by a tool the words call for, a random choice when any will
//! do, or a question (the paper's target grounding, section "Uncertainty-Mitigation Joint
//! Planning").

use coplan_core::random::SplitMix64;
use coplan_core::scene::distance as dist;
use coplan_core::Scene;

use crate::backend::{Choice, Grounding, Tool};
use crate::human::{Claim, Topic};
use crate::kb::KnowledgeBase;
use crate::prototype::TargetDescription;
use crate::session::config::MAX_REPHRASE;
use crate::session::context::Ctx;
use crate::session::outcome::ResolvedTarget;
use crate::session::safety;
use crate::session::strategy::settle;
use crate::session::tools::apply_tool;
use crate::DialogueError;

/// Grounds `target` and keeps its candidates (prior ≥ τ), checking the backend's priors.
pub(crate) fn candidates(
    cx: &mut Ctx<'_>,
    target: &TargetDescription,
) -> Result<(Grounding, Vec<usize>), DialogueError> {
    let scene = cx.scene;
    let g = cx.model.ground(target, scene, &cx.kb)?;
    if g.priors.len() != scene.objects.len()
        || g.priors
            .iter()
            .any(|p| !p.is_finite() || *p < 0.0 || *p > 1.0)
    {
        return Err(DialogueError::Backend(format!(
            "grounding of \"{}\" returned {} priors for {} objects (or a value outside [0, 1])",
            target.text,
            g.priors.len(),
            scene.objects.len()
        )));
    }
    let cands: Vec<usize> = (0..scene.objects.len())
        .filter(|&i| g.priors[i] >= cx.config.tau)
        .collect();
    if cands.is_empty() {
        let mut labels: Vec<String> = scene.objects.iter().map(|o| o.describe()).collect();
        labels.sort();
        labels.dedup();
        return Err(DialogueError::NoMatch {
            description: target.text.clone(),
            known: labels,
        });
    }
    Ok((g, cands))
}

/// What one answer to "which one?" settled.
enum Step {
    /// The target is chosen, and how.
    Chosen(usize, String),
    /// A fact was learnt: ground again.
    Learnt,
    /// Nothing usable: ask again.
    Again,
}

/// Settles one navigation target: the only candidate, a tool, a random choice when any will do,
/// or questions (read back when hedged or spoken).
pub(super) async fn resolve_target(
    cx: &mut Ctx<'_>,
    step: usize,
    target: &TargetDescription,
    robot: [f64; 2],
    rng: &mut SplitMix64,
    pre: Option<((Grounding, Vec<usize>), KnowledgeBase)>,
) -> Result<ResolvedTarget, DialogueError> {
    let scene = cx.scene;
    let mut asked_with_answer = false;
    let mut attempt: u8 = 0;
    // The check before the first question grounded this target already; that grounding holds
    // while the knowledge base is what it was then.
    let mut pre = pre;
    loop {
        let (g, cands) = match pre.take() {
            Some((g, kb)) if kb == cx.kb => g,
            _ => candidates(cx, target)?,
        };
        let listed: Vec<(String, f64)> = cands
            .iter()
            .map(|&i| (scene.objects[i].id.clone(), g.priors[i]))
            .collect();
        let done = |object: usize, how: &str| ResolvedTarget {
            step,
            description: target.text.clone(),
            item: target.item.clone(),
            object: scene.objects[object].id.clone(),
            how: how.into(),
            candidates: listed.clone(),
        };
        if let [only] = cands[..] {
            let known = g.priors[only] >= 1.0
                && (target
                    .item
                    .as_ref()
                    .is_some_and(|i| cx.kb.item_location.contains_key(i))
                    || cx.kb.target.contains_key(&target.text));
            let how = match (asked_with_answer, known) {
                (true, _) => "question",
                (false, true) => "knowledge",
                (false, false) => "unique",
            };
            return Ok(done(only, how));
        }
        if let Some((o, how)) = settle(cx.config.strategy, &g, &cands, scene, robot, rng) {
            return Ok(done(o, &how));
        }
        if attempt > MAX_REPHRASE {
            return Err(DialogueError::TargetUnresolved {
                description: target.text.clone(),
            });
        }
        match ask_which(cx, target, &cands, attempt, robot, rng).await? {
            Step::Chosen(o, how) => return Ok(done(o, &how)),
            Step::Learnt => asked_with_answer = true,
            Step::Again => attempt += 1,
        }
    }
}

/// Asks which of `cands` the description means, and acts on the answer.
async fn ask_which(
    cx: &mut Ctx<'_>,
    target: &TargetDescription,
    cands: &[usize],
    attempt: u8,
    robot: [f64; 2],
    rng: &mut SplitMix64,
) -> Result<Step, DialogueError> {
    let scene = cx.scene;
    let options = cx.list(cands, "or");
    let text = match (attempt, &target.item) {
        (0, Some(item)) => format!("Which one has the {item}: {options}?"),
        (0, None) => format!("Which one do you mean by \"{}\": {options}?", target.text),
        (1, _) => {
            format!("Sorry, I did not catch that. Please name one: {options} (or say \"any\").")
        }
        _ => format!("Just say which one: {options}."),
    };
    let ids: Vec<String> = cands.iter().map(|&i| scene.objects[i].id.clone()).collect();
    let q = cx.question(
        text.clone(),
        Topic::Target {
            description: target.text.clone(),
            item: target.item.clone(),
            candidates: ids.clone(),
        },
        attempt,
    );
    let reply = cx.ask(&q, 1).await?;
    let read = cx
        .model
        .interpret_choice(&text, &reply.text, cands, scene, robot)?;
    match read.choice {
        Choice::Object(o) if cands.contains(&o) => {
            let certain =
                safety::choice_is_certain(read, &reply.text, reply.spoken, cands, scene, robot);
            if !certain && !confirm_target(cx, target, o, attempt).await? {
                return Ok(Step::Again);
            }
            learn_target(cx, target, o)?;
            Ok(Step::Learnt)
        }
        Choice::Any => {
            if !cx.kb.any_will_do.contains(&target.text) {
                cx.kb.any_will_do.push(target.text.clone());
            }
            cx.record_kb()?;
            let (o, how) = apply_tool(Tool::Random, cands, scene, robot, rng)
                .expect("a random choice among candidates always exists");
            cx.kb
                .target
                .insert(target.text.clone(), scene.objects[o].id.clone());
            Ok(Step::Chosen(o, how))
        }
        Choice::Unknown => operator_unsure(cx, target, cands, attempt, robot).await,
        Choice::NoneOfThem => Err(DialogueError::TargetRejected {
            description: target.text.clone(),
            candidates: ids,
        }),
        _ => Ok(Step::Again),
    }
}

/// Reads a chosen target back; true when the operator confirms it.
async fn confirm_target(
    cx: &mut Ctx<'_>,
    target: &TargetDescription,
    o: usize,
    attempt: u8,
) -> Result<bool, DialogueError> {
    let name = cx.name(o, &[o]);
    let text = match &target.item {
        Some(item) => format!("I understood that the {item} is in {name}. Is that right?"),
        None => format!("I understood that you mean {name}. Is that right?"),
    };
    let q = cx.question(
        text,
        Topic::ReadBack {
            claim: Claim::Target {
                description: target.text.clone(),
                item: target.item.clone(),
                object: cx.scene.objects[o].id.clone(),
            },
        },
        attempt,
    );
    let reply = cx.ask(&q, 1).await?;
    Ok(safety::confirms(&reply))
}

/// Records that the description (or its item) means object `o`.
fn learn_target(
    cx: &mut Ctx<'_>,
    target: &TargetDescription,
    o: usize,
) -> Result<(), DialogueError> {
    let id = cx.scene.objects[o].id.clone();
    match &target.item {
        Some(item) => {
            cx.kb.item_location.insert(item.clone(), id);
        }
        None => {
            cx.kb.target.insert(target.text.clone(), id);
        }
    }
    cx.record_kb()
}

/// The operator does not know which candidate is meant: the robot says so and offers to choose
/// itself (the nearest); a plain yes lets it, naming a candidate chooses that one, anything else
/// ends the session with a clear message.
async fn operator_unsure(
    cx: &mut Ctx<'_>,
    target: &TargetDescription,
    cands: &[usize],
    attempt: u8,
    robot: [f64; 2],
) -> Result<Step, DialogueError> {
    let scene = cx.scene;
    let what = match &target.item {
        Some(item) => format!("which one has the {item}"),
        None => format!("which one \"{}\" means", target.text),
    };
    let text = format!(
        "All right, you don't know {what}. Shall I choose one myself, the nearest ({})?",
        cx.name(
            nearest(scene, cands, robot),
            &[nearest(scene, cands, robot)]
        )
    );
    let q = cx.question(
        text.clone(),
        Topic::ReadBack {
            claim: Claim::MayChoose {
                description: target.text.clone(),
                item: target.item.clone(),
                candidates: cands.iter().map(|&i| scene.objects[i].id.clone()).collect(),
            },
        },
        attempt,
    );
    let reply = cx.ask(&q, 1).await?;
    if safety::confirms(&reply) {
        return Ok(Step::Chosen(
            nearest(scene, cands, robot),
            "nearest (you let me choose)".into(),
        ));
    }
    let read = cx
        .model
        .interpret_choice(&text, &reply.text, cands, scene, robot)?;
    match read.choice {
        Choice::Object(o)
            if safety::choice_is_certain(read, &reply.text, reply.spoken, cands, scene, robot) =>
        {
            learn_target(cx, target, o)?;
            Ok(Step::Learnt)
        }
        Choice::Any => Ok(Step::Chosen(
            nearest(scene, cands, robot),
            "nearest (you let me choose)".into(),
        )),
        _ => Err(DialogueError::OperatorUnsure {
            description: target.text.clone(),
        }),
    }
}

fn nearest(scene: &Scene, cands: &[usize], robot: [f64; 2]) -> usize {
    let mut best = cands[0];
    for &c in &cands[1..] {
        if dist(scene.objects[c].rect().centre(), robot)
            < dist(scene.objects[best].rect().centre(), robot)
        {
            best = c;
        }
    }
    best
}
