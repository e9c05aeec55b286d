//! The plan prototype: a sequence of steps from a fixed action list.
//!
//! The paper's first stage ("the LLM drafts a plan prototype based on I, M and K. Each step is
//! selected from an available action list. If the action is navigation, a target description in
//! natural language will be added"). The action list, documented in `docs/dialogue.md`:
//!
//! | action | meaning |
//! | --- | --- |
//! | `navigate` | fly to the object a target description names |
//! | `pick_up` | pick up an item at the current target |
//! | `drop_off` | drop off the carried item(s) at the current target |
//! | `return_to_start` | fly back to the robot's start position |
//! | `hover` | hover in place |
//! | `land` | land |

use serde::{Deserialize, Serialize};

/// A description of a navigation target, in words and as parsed attributes.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, Default)]
pub struct TargetDescription {
    /// The words, as the instruction gave them ("the black box").
    pub text: String,
    /// The item to pick up there, if any ("medicine"): what the knowledge base's location facts
    /// are about.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub item: Option<String>,
    /// What the offline reader resolved the whole description to on the scene's geometry
    /// (`offline::denote`), every content word accounted for: one object id, or the objects
    /// that fit equally (the robot asks which). Empty when the reader left the description to
    /// grounding. Never read from a model's reply (not deserialised), so only the offline
    /// reader's own reading can spare a read-back.
    #[serde(default, skip_deserializing, skip_serializing_if = "Vec::is_empty")]
    pub denotes: Vec<String>,
    /// The offline reader parsed the whole description but could not place it yet: it is
    /// measured from a target still to be settled ("left of the van" after "the box", which
    /// the robot must ask about). The session evaluates it again once that target is settled
    /// (`offline::relocate`). Never read from a model's reply.
    #[serde(
        default,
        skip_deserializing,
        skip_serializing_if = "std::ops::Not::not"
    )]
    pub deferred: bool,
}

/// One step of a plan prototype.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "action", rename_all = "snake_case")]
pub enum Step {
    /// Fly to the target the description names.
    Navigate {
        /// The target in words.
        target: TargetDescription,
    },
    /// Pick up an item at the current position.
    PickUp {
        /// The item.
        item: String,
    },
    /// Drop off carried items at the current position.
    DropOff {
        /// The items.
        items: Vec<String>,
    },
    /// Fly back to the start.
    ReturnToStart,
    /// Hover in place, for a duration when the instruction gives one ("for ten seconds").
    Hover {
        /// The duration in seconds, if said.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        seconds: Option<u32>,
    },
    /// Land.
    Land,
}

impl Step {
    /// The action's name in the documented list.
    pub fn action(&self) -> &'static str {
        match self {
            Step::Navigate { .. } => "navigate",
            Step::PickUp { .. } => "pick_up",
            Step::DropOff { .. } => "drop_off",
            Step::ReturnToStart => "return_to_start",
            Step::Hover { .. } => "hover",
            Step::Land => "land",
        }
    }

    /// Whether the step moves the robot somewhere.
    pub fn moves(&self) -> bool {
        matches!(self, Step::Navigate { .. } | Step::ReturnToStart)
    }
}

/// Every action name a prototype may use, in order.
pub const ACTIONS: [&str; 6] = [
    "navigate",
    "pick_up",
    "drop_off",
    "return_to_start",
    "hover",
    "land",
];

/// What the operator said about the route: "avoid the fire", "go around the net" (blocked for
/// this mission), "fly through the smoke", "via the net" (the operator vouches that it is
/// passable). "Past X" and "by X" say nothing about passability and are not recorded.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RouteConstraint {
    /// The object in words ("the fire").
    pub description: String,
    /// True for through/via, false for avoid/around.
    pub passable: bool,
    /// Said as a state of the object ("the tarp is fine"), not as a route: an indirect word,
    /// read back before the robot relies on it when it is passable.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub indirect: bool,
}

/// A plan prototype.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, Default)]
pub struct Prototype {
    /// The steps in order.
    pub steps: Vec<Step>,
    /// Route constraints the instruction states.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub route: Vec<RouteConstraint>,
    /// What the reader had to guess ("vna → van": a typo corrected to a real word): the plan is
    /// then read back before the robot flies.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub guesses: Vec<String>,
}

impl Prototype {
    /// Checks that the steps make a plan the robot can carry out: it moves somewhere, picks up
    /// only after flying to a target, and drops off only what it carries. The error says what
    /// is wrong in words.
    pub fn validate(&self) -> Result<(), String> {
        if !self.steps.iter().any(Step::moves) {
            return Err("it never moves the robot (no navigate or return step)".into());
        }
        let mut navigated = false;
        let mut carried: Vec<&str> = Vec::new();
        for s in &self.steps {
            match s {
                Step::Navigate { .. } | Step::ReturnToStart => navigated = true,
                Step::PickUp { item } => {
                    if !navigated {
                        return Err(format!("it picks up the {item} before flying anywhere"));
                    }
                    carried.push(item);
                }
                Step::DropOff { items } => {
                    if items.is_empty() {
                        return Err("it drops off nothing (no item is carried)".into());
                    }
                    if !navigated {
                        return Err("it drops off before flying anywhere".into());
                    }
                    for i in items {
                        match carried.iter().position(|c| c == i) {
                            Some(k) => {
                                carried.remove(k);
                            }
                            None => {
                                return Err(format!(
                                    "it drops off the {i}, which it does not carry"
                                ))
                            }
                        }
                    }
                }
                Step::Hover { .. } | Step::Land => {}
            }
        }
        Ok(())
    }

    /// A one-line summary: "navigate(the box) → pick_up(medicine) → …".
    pub fn summary(&self) -> String {
        self.steps
            .iter()
            .map(|s| match s {
                Step::Navigate { target } => format!("navigate({})", target.text),
                Step::PickUp { item } => format!("pick_up({item})"),
                Step::DropOff { items } => format!("drop_off({})", items.join(", ")),
                Step::Hover { seconds: Some(t) } => format!("hover({t} s)"),
                other => other.action().to_string(),
            })
            .collect::<Vec<_>>()
            .join(" → ")
    }
}
