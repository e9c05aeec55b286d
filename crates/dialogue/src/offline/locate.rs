//! Locating a prototype's targets on the scene: the reader's last pass. It walks the steps
//! with the robot's position (the start, then each target it could place, the start again
//! after a return), resolves the pronouns that stand for a place already named ("it", "there",
//! "the same place"), and evaluates each compositional description (a relation, an ordinal, a
//! superlative, an exclusion) with [`super::denote`]. A description it resolves to one object
//! is marked so (`TargetDescription::denotes`), and grounding takes it as it is; one that fits
//! several objects equally is marked with all of them, and the robot asks which; a close call
//! is recorded as a guess, so the plan is read back. What it cannot evaluate it leaves to
//! grounding, word by word, as before.

use coplan_core::scene::Point;
use coplan_core::Scene;

use super::denote::{denote, Context, Denotation, CLOSE_RATIO, TIE_RATIO};
use super::refexp::parse_text;
use crate::prototype::{Step, TargetDescription};

/// Descriptions that stand for the place of the target named before.
const PLACE_PRONOUNS: &[&str] = &[
    "it",
    "there",
    "that",
    "them",
    "that place",
    "the same place",
    "the same spot",
    "that spot",
    "it again",
    "there again",
];

/// The pass: marks what the reader resolved, and returns the guesses it had to make.
pub fn locate(steps: &mut [Step], scene: &Scene) -> Vec<String> {
    let mut guesses = Vec::new();
    let mut robot: Option<Point> = Some(scene.robot.start);
    let mut named: Vec<usize> = Vec::new();
    let mut previous: Option<TargetDescription> = None;
    for step in steps.iter_mut() {
        match step {
            Step::Navigate { target } => {
                if PLACE_PRONOUNS.contains(&target.text.as_str()) {
                    if let Some(p) = &previous {
                        target.text = p.text.clone();
                        target.denotes = p.denotes.clone();
                    }
                }
                robot = place(target, scene, robot, &mut named, &mut guesses);
                previous = Some(target.clone());
            }
            Step::ReturnToStart => robot = Some(scene.robot.start),
            _ => {}
        }
    }
    guesses
}

/// Evaluates one target; returns where the robot will be after it, if known.
fn place(
    target: &mut TargetDescription,
    scene: &Scene,
    robot: Option<Point>,
    named: &mut Vec<usize>,
    guesses: &mut Vec<String>,
) -> Option<Point> {
    if !target.denotes.is_empty() {
        // Copied from the target named before.
        let i = scene.object_index(target.denotes.first()?)?;
        return (target.denotes.len() == 1).then(|| scene.objects[i].rect().centre());
    }
    let e = parse_text(&target.text, scene)?;
    let tie = if e.is_compositional() {
        CLOSE_RATIO
    } else {
        TIE_RATIO
    };
    let d = denote(&e, scene, Context { robot, named, tie });
    let ids =
        |v: &[usize]| -> Vec<String> { v.iter().map(|&i| scene.objects[i].id.clone()).collect() };
    match d {
        Denotation::One { object, close } => {
            if e.is_compositional() {
                target.denotes = ids(&[object]);
                if close {
                    guesses.push(format!(
                        "\"{}\" → {} (a close call)",
                        target.text, scene.objects[object].id
                    ));
                }
            }
            named.push(object);
            Some(scene.objects[object].rect().centre())
        }
        Denotation::Several(v) => {
            let before: Vec<usize> = v.iter().copied().filter(|i| named.contains(i)).collect();
            if let ([one], false) = (&before[..], e.indefinite) {
                // "then back to the barrel": the one of them named before.
                target.denotes = ids(&[*one]);
                return Some(scene.objects[*one].rect().centre());
            }
            if e.is_compositional() || e.superlative.is_some() {
                // A superlative tie ("the nearest box" of two equally near) asks.
                target.denotes = ids(&v);
            }
            None
        }
        Denotation::Nothing | Denotation::Unplaceable => None,
    }
}
