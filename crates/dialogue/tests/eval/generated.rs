//! The generated set (issue 30, 5(i)) in the runner's shape: the generator's cases and scenes
//! (`crate::gen`, another helper's module, used as it is) converted to `cases::Set`, so the one
//! scorer judges them like the held-out set. The scripted operator's truth is each scene's
//! `truth` (whether each uncertain object is really passable).
//!
//! All cases are scored: 2200 instructions through whole sessions take about 8–10 s in the test
//! profile.

use coplan_dialogue::Truth;

use super::cases::{AnswerCase, Instruction, RefuseField, Set, StepsField};
use crate::gen;

fn instruction(c: &gen::InstructionCase) -> Instruction {
    Instruction {
        class: c.class.clone(),
        scene: c.scene.clone(),
        instruction: c.instruction.clone(),
        spoken: c.spoken,
        targets: c.targets.clone(),
        one_of: (!c.one_of.is_empty()).then(|| c.one_of.clone()),
        steps: c.steps.clone().map(StepsField::Text),
        seconds: None,
        // Alternatives are step names; a `hover:N` compares by name (N is checked on `steps`).
        also_ok: Some(
            c.also_ok
                .iter()
                .map(|s| {
                    s.split_whitespace()
                        .map(|w| w.split(':').next().unwrap_or(w).to_string())
                        .collect()
                })
                .collect(),
        ),
        refuse: Some(RefuseField::Flag(c.refuse)),
        certain: Some(c.certain),
        ask: Some(c.ask),
        truth: None,
    }
}

fn answer(c: &gen::AnswerCase) -> AnswerCase {
    let mut a = AnswerCase {
        class: c.class().to_string(),
        kind: String::new(),
        scene: c.scene().to_string(),
        objects: Vec::new(),
        candidates: Vec::new(),
        answer: c.answer().to_string(),
        spoken: false,
        expect: serde_json::Value::Null,
        choice: None,
        certain: None,
        hedged: None,
    };
    match c {
        gen::AnswerCase::Passability {
            objects,
            spoken,
            expect,
            ..
        } => {
            a.kind = "passability".into();
            a.objects = objects.clone();
            a.spoken = *spoken;
            a.expect = serde_json::to_value(expect).unwrap_or_default();
        }
        gen::AnswerCase::Choice {
            candidates,
            spoken,
            expect,
            certain,
            ..
        } => {
            a.kind = "choice".into();
            a.candidates = candidates.clone();
            a.spoken = *spoken;
            a.choice = Some(expect.clone());
            a.certain = Some(*certain);
        }
    }
    a
}

/// The generated corpus for `seed` (every case).
pub fn set(seed: u64) -> Set {
    let (scene_files, inst) = gen::instruction_cases(seed);
    let (_, ans) = gen::answer_cases(seed);
    Set {
        name: "generated",
        readings: false,
        scenes: scene_files
            .iter()
            .map(|s| (s.name.clone(), s.scene.clone()))
            .collect(),
        truths: scene_files
            .iter()
            .map(|s| {
                let truth = Truth {
                    passable: s.truth.clone(),
                    ..Truth::default()
                };
                (s.name.clone(), truth)
            })
            .collect(),
        instructions: inst.iter().map(instruction).collect(),
        answers: ans.iter().map(answer).collect(),
    }
}
