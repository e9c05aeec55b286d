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
use super::refexp::{parse_text, RefExp};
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

/// Where the robot is at a step, and what was named before it.
#[derive(Debug, Clone)]
struct At {
    /// The robot's position, if known.
    robot: Option<Point>,
    /// The target of the step before, if placed.
    previous: Option<usize>,
    /// Every object placed so far (for "the other").
    named: Vec<usize>,
    /// Where the robot was before its position at this step.
    before: Option<Point>,
}

/// The pass: marks what the reader resolved, and returns the guesses it had to make.
pub fn locate(steps: &mut [Step], scene: &Scene) -> Vec<String> {
    let mut guesses = Vec::new();
    let mut at = At {
        robot: Some(scene.robot.start),
        previous: None,
        named: Vec::new(),
        before: None,
    };
    let mut previous: Option<TargetDescription> = None;
    for step in steps.iter_mut() {
        match step {
            Step::Navigate { target } => {
                if PLACE_PRONOUNS.contains(&target.text.as_str()) {
                    if let Some(p) = &previous {
                        if distinct(&at.named) > 1 {
                            // "then back to it" after two places: which one is a guess (the
                            // last one), read back.
                            guesses.push(format!(
                                "\"{}\" → {} (the last place named)",
                                target.text, p.text
                            ));
                        }
                        target.text = p.text.clone();
                        target.denotes = p.denotes.clone();
                        target.deferred = p.deferred;
                    }
                }
                let placed = place(target, scene, &at, &mut guesses);
                if let Some(o) = placed {
                    at.named.push(o);
                }
                at.before = at.robot;
                at.robot = placed.map(|o| scene.objects[o].rect().centre());
                at.previous = placed;
                previous = Some(target.clone());
            }
            Step::ReturnToStart => {
                at.before = at.robot;
                at.robot = Some(scene.robot.start);
            }
            _ => {}
        }
    }
    guesses
}

/// Evaluates a deferred target ([`TargetDescription::deferred`]) again once the targets before
/// it are settled: the robot at `robot`, the target before it `previous`, `named` the objects
/// settled so far. Returns the target as the reader now reads it, and the guesses it made.
pub fn relocate(
    target: &TargetDescription,
    scene: &Scene,
    robot: Point,
    before: Option<Point>,
    previous: Option<usize>,
    named: &[usize],
) -> (TargetDescription, Vec<String>) {
    let mut t = TargetDescription {
        denotes: Vec::new(),
        deferred: false,
        ..target.clone()
    };
    let at = At {
        robot: Some(robot),
        previous,
        named: named.to_vec(),
        before,
    };
    let mut guesses = Vec::new();
    place(&mut t, scene, &at, &mut guesses);
    (t, guesses)
}

/// How many different objects `named` holds.
fn distinct(named: &[usize]) -> usize {
    let mut v = named.to_vec();
    v.sort_unstable();
    v.dedup();
    v.len()
}

/// Whether the description negates a colour the chosen object has ("not the red ones and not
/// the blue one" read as the blue one): the reading contradicts the plain words, so it is a
/// guess. A colour further from the negation (an anchor's: "not left of the red van") does not
/// count.
fn contradicts_negation(text: &str, o: &coplan_core::Object) -> bool {
    use coplan_core::lexicon::{canonical_colour, words};
    let Some(own) = o.color.as_deref().and_then(canonical_colour) else {
        return false;
    };
    let ws = words(text);
    (0..ws.len()).any(|i| {
        let negator = matches!(
            ws[i].as_str(),
            "not" | "isn't" | "except" | "excluding" | "besides" | "neither" | "nor" | "than"
        );
        negator
            && ws[i + 1..]
                .iter()
                .take(2)
                .any(|w| canonical_colour(w) == Some(own))
    })
}

/// Evaluates one target; returns the object it placed, if one.
fn place(
    target: &mut TargetDescription,
    scene: &Scene,
    at: &At,
    guesses: &mut Vec<String>,
) -> Option<usize> {
    if !target.denotes.is_empty() {
        // Copied from the target named before.
        let i = scene.object_index(target.denotes.first()?)?;
        return (target.denotes.len() == 1).then_some(i);
    }
    if target.deferred {
        return None;
    }
    let Some(e) = expression(target, scene, at) else {
        // A relation the grammar could not parse ("the bed next to the IV stand" with a kind
        // it does not know) is grounded word by word, a guess: read back.
        if super::refexp::has_relation(&target.text) {
            unplaced(target, guesses);
        }
        return None;
    };
    let tie = if e.is_compositional() {
        CLOSE_RATIO
    } else {
        TIE_RATIO
    };
    let cx = Context {
        robot: at.robot,
        named: &at.named,
        tie,
        previous: at.previous,
        before: at.before,
    };
    let ids =
        |v: &[usize]| -> Vec<String> { v.iter().map(|&i| scene.objects[i].id.clone()).collect() };
    match denote(&e, scene, cx) {
        Denotation::One { object, close } => {
            let near_tie = !e.is_compositional()
                && e.superlative.is_some()
                && matches!(
                    denote(
                        &e,
                        scene,
                        Context {
                            tie: CLOSE_RATIO,
                            ..cx
                        }
                    ),
                    Denotation::Several(_)
                );
            if e.is_compositional() {
                target.denotes = ids(&[object]);
            }
            if close || near_tie {
                guesses.push(format!(
                    "\"{}\" → {} (a close call)",
                    target.text, scene.objects[object].id
                ));
            } else if contradicts_negation(&target.text, &scene.objects[object]) {
                guesses.push(format!(
                    "\"{}\" → {} (the words exclude its colour)",
                    target.text, scene.objects[object].id
                ));
            }
            Some(object)
        }
        Denotation::Several(v) => {
            let before: Vec<usize> = v.iter().copied().filter(|i| at.named.contains(i)).collect();
            if let ([one], false) = (&before[..], e.indefinite) {
                // "then back to the barrel": the one of them named before.
                target.denotes = ids(&[*one]);
                return Some(*one);
            }
            if e.is_compositional() || e.superlative.is_some() {
                // A superlative tie ("the nearest box" of two equally near) asks.
                target.denotes = ids(&v);
            }
            None
        }
        Denotation::Unplaceable => {
            // Measured from a target still to be settled: evaluated again once it is.
            target.deferred = at.robot.is_none() || at.previous.is_none();
            if !target.deferred && e.is_compositional() {
                unplaced(target, guesses);
            }
            None
        }
        Denotation::Nothing => {
            if e.is_compositional() {
                unplaced(target, guesses);
            }
            None
        }
    }
}

/// The target's referring expression, with the head a bare "one" stands for filled in ("the
/// other one", "the red one"); `None` when the description does not parse.
fn expression(target: &mut TargetDescription, scene: &Scene, at: &At) -> Option<RefExp> {
    let mut e = parse_text(&target.text, scene)?;
    if e.other && e.one && e.head.is_empty() && e.id.is_none() {
        // "the other one": "one" stands for the kind of the object just named ("go to the
        // yellow door, then the other one" is the other door).
        if let Some(i) = at.previous {
            if let Some(kind) = coplan_core::lexicon::words(&scene.objects[i].label).last() {
                e.head = vec![kind.clone()];
            }
        }
    }
    if let Some((text, with_head)) = one_antecedent(&target.text, &e, scene, at) {
        target.text = text;
        e = with_head;
    }
    Some(e)
}

/// "the green person, then the red one": a "one" with no head of its own stands for the kind
/// of the latest object named whose kind the rest of the description fits (English
/// one-anaphora takes the nearest antecedent that makes sense: "the green crate, the tower,
/// then back to the green one" is the crate). The description with that head, and its text;
/// `None` when no object was named before, or no kind named before fits.
fn one_antecedent(text: &str, e: &RefExp, scene: &Scene, at: &At) -> Option<(String, RefExp)> {
    if e.other || !e.one || !e.head.is_empty() || e.id.is_some() {
        return None;
    }
    let cx = Context {
        robot: at.robot,
        named: &at.named,
        tie: CLOSE_RATIO,
        previous: at.previous,
        before: at.before,
    };
    let latest = at
        .previous
        .into_iter()
        .chain(at.named.iter().rev().copied());
    for i in latest {
        let kind = coplan_core::lexicon::words(&scene.objects[i].label)
            .last()?
            .clone();
        let mut replaced = false;
        let with: Vec<String> = coplan_core::lexicon::words(text)
            .into_iter()
            .map(|w| {
                if w == "one" && !replaced {
                    replaced = true;
                    kind.clone()
                } else {
                    w
                }
            })
            .collect();
        let with = with.join(" ");
        let Some(h) = parse_text(&with, scene) else {
            continue;
        };
        if matches!(
            denote(&h, scene, cx),
            Denotation::One { .. } | Denotation::Several(_)
        ) {
            return Some((with, h));
        }
    }
    None
}

/// A relation, an ordinal or an exclusion the reader parsed but could not place on the map
/// (nothing fits, or the robot stands at the anchor): grounding reads the words one by one,
/// which is a guess, so the plan is read back.
fn unplaced(target: &TargetDescription, guesses: &mut Vec<String>) {
    guesses.push(format!(
        "\"{}\" could not be placed on the map as said",
        target.text
    ));
}
