//! The knowledge base K: facts learnt from the human, reused and never asked again.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// What the robot knows from earlier answers.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, Default)]
pub struct KnowledgeBase {
    /// Item → the object it is in ("the medicine is in the black box").
    #[serde(default)]
    pub item_location: BTreeMap<String, String>,
    /// Item → objects it is known not to be in.
    #[serde(default)]
    pub item_not_in: BTreeMap<String, Vec<String>>,
    /// Target description → the object it means (when no item is involved).
    #[serde(default)]
    pub target: BTreeMap<String, String>,
    /// Descriptions for which the human said any candidate will do.
    #[serde(default)]
    pub any_will_do: Vec<String>,
    /// Object → whether the robot can pass through it.
    #[serde(default)]
    pub passable: BTreeMap<String, bool>,
    /// Objects the human said they cannot judge (treated as blocked, not asked again).
    #[serde(default)]
    pub unknown: Vec<String>,
}

impl KnowledgeBase {
    /// The facts in words, one per entry, sorted.
    pub fn facts(&self) -> Vec<String> {
        let mut out = Vec::new();
        for (item, o) in &self.item_location {
            out.push(format!("the {item} is in `{o}`"));
        }
        for (item, os) in &self.item_not_in {
            for o in os {
                out.push(format!("the {item} is not in `{o}`"));
            }
        }
        for (d, o) in &self.target {
            out.push(format!("\"{d}\" means `{o}`"));
        }
        for d in &self.any_will_do {
            out.push(format!("any object matching \"{d}\" will do"));
        }
        for (o, p) in &self.passable {
            out.push(format!(
                "`{o}` is {}",
                if *p { "passable" } else { "not passable" }
            ));
        }
        for o in &self.unknown {
            out.push(format!("nobody knows whether `{o}` is passable"));
        }
        out
    }
}
