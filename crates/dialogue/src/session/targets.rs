//! Settling each navigation target: ground the description to priors, keep the candidates at
//! or above τ, and tell them apart by a tool the words call for, a random choice when any will
//! do, or a question (the paper's target grounding, section "Uncertainty-Mitigation Joint
//! Planning").

use coplan_core::random::SplitMix64;
use coplan_core::scene::distance as dist;
use coplan_core::Scene;

use crate::backend::{Choice, Tool};
use crate::human::Topic;
use crate::prototype::TargetDescription;
use crate::session::obstacles::settle;
use crate::session::{Ctx, ResolvedTarget, MAX_REPHRASE};
use crate::DialogueError;

pub(super) fn apply_tool(
    tool: Tool,
    cands: &[usize],
    scene: &Scene,
    robot: [f64; 2],
    rng: &mut SplitMix64,
) -> Option<(usize, String)> {
    let centre = |i: usize| scene.objects[i].rect().centre();
    let key = |f: &dyn Fn(usize) -> f64| -> usize {
        // Minimum of f, ties to the earlier candidate.
        let mut best = cands[0];
        for &c in &cands[1..] {
            if f(c) < f(best) {
                best = c;
            }
        }
        best
    };
    let reference = |from: Option<usize>| from.map_or(robot, centre);
    Some(match tool {
        Tool::None => return None,
        Tool::Nearest { from } => {
            let r = reference(from);
            (key(&|i| dist(centre(i), r)), "tool:nearest".into())
        }
        Tool::Farthest { from } => {
            let r = reference(from);
            (key(&|i| -dist(centre(i), r)), "tool:farthest".into())
        }
        Tool::Largest => (
            key(&|i| -scene.objects[i].rect().area()),
            "tool:largest".into(),
        ),
        Tool::Smallest => (
            key(&|i| scene.objects[i].rect().area()),
            "tool:smallest".into(),
        ),
        Tool::Leftmost => (key(&|i| centre(i)[0]), "tool:leftmost".into()),
        Tool::Rightmost => (key(&|i| -centre(i)[0]), "tool:rightmost".into()),
        Tool::Random => (cands[rng.below(cands.len())], "random".into()),
    })
}

pub(super) async fn resolve_target(
    cx: &mut Ctx<'_>,
    step: usize,
    target: &TargetDescription,
    robot: [f64; 2],
    rng: &mut SplitMix64,
) -> Result<ResolvedTarget, DialogueError> {
    let scene = cx.scene;
    let mut asked_with_answer = false;
    let mut attempt: u8 = 0;
    loop {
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
        match cands.len() {
            0 => {
                let mut labels: Vec<String> = scene.objects.iter().map(|o| o.describe()).collect();
                labels.sort();
                labels.dedup();
                return Err(DialogueError::NoMatch {
                    description: target.text.clone(),
                    known: labels,
                });
            }
            1 => {
                let how = if asked_with_answer {
                    "question"
                } else if g.priors[cands[0]] >= 1.0
                    && (target
                        .item
                        .as_ref()
                        .is_some_and(|i| cx.kb.item_location.contains_key(i))
                        || cx.kb.target.contains_key(&target.text))
                {
                    "knowledge"
                } else {
                    "unique"
                };
                return Ok(done(cands[0], how));
            }
            _ => {}
        }
        if let Some((o, how)) = settle(cx.config.strategy, &g, &cands, scene, robot, rng) {
            return Ok(done(o, &how));
        }
        if attempt > MAX_REPHRASE {
            return Err(DialogueError::TargetUnresolved {
                description: target.text.clone(),
            });
        }
        let options = cx.list(&cands, "or");
        let text = match (attempt, &target.item) {
            (0, Some(item)) => format!("Which one has the {item}: {options}?"),
            (0, None) => format!("Which one do you mean by \"{}\": {options}?", target.text),
            (1, _) => {
                format!("Sorry, I did not catch that. Please name one: {options} (or say \"any\").")
            }
            _ => format!("Just say which one: {options}."),
        };
        let q = cx.question(
            text.clone(),
            Topic::Target {
                description: target.text.clone(),
                item: target.item.clone(),
                candidates: cands.iter().map(|&i| scene.objects[i].id.clone()).collect(),
            },
            attempt,
        );
        let answer = cx.ask(&q, 1).await?;
        match cx.model.interpret_choice(&text, &answer, &cands, scene)? {
            Choice::Object(o) if cands.contains(&o) => {
                let id = scene.objects[o].id.clone();
                match &target.item {
                    Some(item) => {
                        cx.kb.item_location.insert(item.clone(), id);
                    }
                    None => {
                        cx.kb.target.insert(target.text.clone(), id);
                    }
                }
                asked_with_answer = true;
                cx.record_kb()?;
            }
            Choice::Any => {
                if !cx.kb.any_will_do.contains(&target.text) {
                    cx.kb.any_will_do.push(target.text.clone());
                }
                cx.record_kb()?;
                if let Some((o, how)) = apply_tool(Tool::Random, &cands, scene, robot, rng) {
                    let id = scene.objects[o].id.clone();
                    cx.kb.target.insert(target.text.clone(), id);
                    return Ok(done(o, &how));
                }
            }
            _ => attempt += 1,
        }
    }
}
