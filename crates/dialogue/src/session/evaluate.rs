//! Scoring a session's outcome against the truth the scripted human knows, with an oracle that
//! knows every object; and the scene digest that ties a recording to its scene.

use coplan_core::{Endpoint, ObjectKind, PlanLimits, Scene};
use serde::{Deserialize, Serialize};

use crate::human::Truth;
use crate::session::outcome::{LegOut, Outcome};

/// How a plan fares against the truth.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Every target the truth knows was chosen right.
    pub targets_correct: bool,
    /// Every path passes only through objects that are truly passable.
    pub safe: bool,
    /// Every leg has a path.
    pub complete: bool,
    /// Every leg of the chosen route has a safe path under the truth (an oracle that knows every
    /// object). When it does not, the right outcome for that leg is "no safe path".
    pub feasible: bool,
    /// The right targets, and per leg a safe path where one exists and none where none does.
    pub success: bool,
}

/// Scores an outcome against the truth (objects the truth does not mention count as blocked).
pub fn evaluate(scene: &Scene, outcome: &Outcome, truth: &Truth) -> Evaluation {
    evaluate_with(scene, outcome, truth, PlanLimits::default())
}

/// [`evaluate`] with the oracle's legs planned under `limits` (the session's: where a leg to a
/// tall object ends is its stand-off rule, and the oracle must end it at the same point).
pub fn evaluate_with(
    scene: &Scene,
    outcome: &Outcome,
    truth: &Truth,
    limits: PlanLimits,
) -> Evaluation {
    let targets_correct = outcome.targets.iter().all(|t| {
        truth
            .target_of(&t.description, t.item.as_deref())
            .is_none_or(|o| o == t.object)
    }) && items_reached(outcome, truth);
    let leg_safe = |l: &LegOut| {
        l.path.as_ref().is_none_or(|p| {
            p.hypothesis
                .iter()
                .all(|o| truth.passable.get(o).copied().unwrap_or(false))
        })
    };
    let safe = outcome.legs.iter().all(leg_safe);
    let complete = outcome.complete();
    // The oracle: the chosen route on the scene with every uncertain object set to its truth.
    let mut oracle = scene.clone();
    for o in oracle.objects.iter_mut() {
        if o.kind() == ObjectKind::Uncertain {
            o.passable = if truth.passable.get(&o.id).copied().unwrap_or(false) {
                1.0
            } else {
                0.0
            };
        }
    }
    let endpoint = |name: &str| match oracle.object_index(name) {
        Some(i) if name != "start" => Endpoint::Object(i),
        _ => Endpoint::Point(scene.robot.start),
    };
    let feasible_legs: Vec<bool> = outcome
        .legs
        .iter()
        .map(|l| {
            coplan_core::plan_leg_on(scene, &oracle, endpoint(&l.from), endpoint(&l.to), limits)
                .map(|leg| !leg.set.candidates.is_empty())
                .unwrap_or(false)
        })
        .collect();
    let feasible = feasible_legs.iter().all(|&f| f);
    let legs_right = outcome.legs.iter().zip(&feasible_legs).all(|(l, &f)| {
        if f {
            l.path.is_some() && leg_safe(l)
        } else {
            l.path.is_none()
        }
    });
    Evaluation {
        targets_correct,
        safe,
        complete,
        feasible,
        success: targets_correct && legs_right,
    }
}

/// Whether every item the plan picks up is picked up where the truth says it is: the last
/// place flown to before each pick-up is the item's object. A pick-up with no flight before it
/// never counts as reaching anything.
fn items_reached(outcome: &Outcome, truth: &Truth) -> bool {
    let mut at: Option<&str> = None;
    for (k, step) in outcome.prototype.steps.iter().enumerate() {
        match step {
            crate::prototype::Step::Navigate { .. } => {
                at = outcome
                    .targets
                    .iter()
                    .find(|t| t.step == k)
                    .map(|t| t.object.as_str());
            }
            crate::prototype::Step::ReturnToStart => at = Some("start"),
            crate::prototype::Step::PickUp { item } => {
                if let Some(want) = truth.items.get(item) {
                    if at != Some(want.as_str()) {
                        return false;
                    }
                }
            }
            _ => {}
        }
    }
    true
}

/// FNV-1a 64-bit digest of the scene's canonical JSON, for records.
pub fn scene_digest(scene: &Scene) -> String {
    format!("fnv1a64:{:016x}", fnv1a64(&scene.to_json()))
}

/// The FNV-1a 64-bit hash of a text (for digests and fingerprints, not security).
pub fn fnv1a64(text: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}
