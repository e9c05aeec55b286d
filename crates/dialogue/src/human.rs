//! Who answers the robot's questions in words: the seam for a terminal, a web page, a simulated
//! human or a ROS topic; and a scripted human that answers from a truth file.

use std::collections::BTreeMap;

use coplan_core::Scene;
use serde::{Deserialize, Serialize};

use crate::DialogueError;

/// What a question is about, for sources that answer from structure (the scripted human) or
/// render it (a web page can highlight the objects).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Topic {
    /// Which of these objects does a description mean?
    Target {
        /// The description in words.
        description: String,
        /// The item to pick up there, if any.
        item: Option<String>,
        /// Candidate object ids.
        candidates: Vec<String>,
    },
    /// Can the robot pass through these objects?
    Passability {
        /// Object ids.
        objects: Vec<String>,
    },
}

/// A question in words, with its topic.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Question {
    /// The words the robot says.
    pub text: String,
    /// What it is about.
    pub topic: Topic,
    /// 0 the first time, 1 and 2 for re-phrasings after an unreadable answer.
    pub attempt: u8,
}

/// Someone who answers in words.
pub trait Human {
    /// Asks `q`, returns the answer text.
    fn ask(&mut self, q: &Question) -> Result<String, DialogueError>;
}

/// The truth a scripted human knows (`--answers FILE`, documented in `docs/dialogue.md`).
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Truth {
    /// Item → the object it is in.
    #[serde(default)]
    pub items: BTreeMap<String, String>,
    /// Target description (as the instruction words it) → the object meant.
    #[serde(default)]
    pub targets: BTreeMap<String, String>,
    /// Object → whether the robot can pass through it.
    #[serde(default)]
    pub passable: BTreeMap<String, bool>,
}

impl Truth {
    /// Checks every id names a scene object.
    pub fn validate(&self, scene: &Scene) -> Result<(), DialogueError> {
        let ids = self
            .items
            .values()
            .chain(self.targets.values())
            .chain(self.passable.keys());
        for id in ids {
            scene.object(id).map_err(DialogueError::Scene)?;
        }
        Ok(())
    }

    /// The object a target question is really about, if the truth says.
    pub fn target_of(&self, description: &str, item: Option<&str>) -> Option<&str> {
        item.and_then(|i| self.items.get(i))
            .or_else(|| self.targets.get(description))
            .map(String::as_str)
    }
}

/// A simulated human answering from a [`Truth`] in words, so the interpreter is exercised: "the
/// black box", "the net no, the yellow box yes", "no, neither", "I don't know".
pub struct ScriptedHuman<'s> {
    truth: Truth,
    scene: &'s Scene,
}

impl<'s> ScriptedHuman<'s> {
    /// A scripted human over `scene`.
    pub fn new(truth: Truth, scene: &'s Scene) -> Self {
        ScriptedHuman { truth, scene }
    }

    fn name(&self, id: &str) -> String {
        self.scene
            .object(id)
            .map(|o| format!("the {}", o.describe()))
            .unwrap_or_else(|_| id.to_string())
    }
}

impl Human for ScriptedHuman<'_> {
    fn ask(&mut self, q: &Question) -> Result<String, DialogueError> {
        Ok(match &q.topic {
            Topic::Target {
                description,
                item,
                candidates,
            } => match self.truth.target_of(description, item.as_deref()) {
                Some(id) if candidates.iter().any(|c| c == id) => {
                    // Name it by colour and label when that is unique among the candidates,
                    // else by id.
                    let o = self.scene.object(id).map_err(DialogueError::Scene)?;
                    let same = candidates
                        .iter()
                        .filter_map(|c| self.scene.object(c).ok())
                        .filter(|c| c.describe() == o.describe())
                        .count();
                    if same == 1 {
                        format!("It's {}.", self.name(id))
                    } else {
                        format!("It's {id}.")
                    }
                }
                Some(_) => "None of those.".into(),
                None => "I don't know.".into(),
            },
            Topic::Passability { objects } => {
                let says: Vec<Option<bool>> = objects
                    .iter()
                    .map(|o| self.truth.passable.get(o).copied())
                    .collect();
                if says.iter().all(|s| s.is_none()) {
                    "I don't know.".into()
                } else if says.iter().all(|s| *s == Some(true)) {
                    if objects.len() == 1 {
                        "Yes, you can.".into()
                    } else {
                        "Yes, all of them.".into()
                    }
                } else if says.iter().all(|s| *s == Some(false)) {
                    if objects.len() == 1 {
                        "No, you can't.".into()
                    } else if objects.len() == 2 {
                        "No, neither.".into()
                    } else {
                        "No, none of them.".into()
                    }
                } else {
                    // Objects that look alike are named by id, as the robot named them.
                    let look = |o: &str| self.scene.object(o).map(|x| x.describe()).ok();
                    let parts: Vec<String> = objects
                        .iter()
                        .zip(&says)
                        .map(|(o, s)| {
                            let w = match s {
                                Some(true) => "yes",
                                Some(false) => "no",
                                None => "I don't know",
                            };
                            let alike = objects.iter().filter(|x| look(x) == look(o)).count();
                            if alike > 1 {
                                format!("{o} {w}")
                            } else {
                                format!("{} {w}", self.name(o))
                            }
                        })
                        .collect();
                    parts.join(", ")
                }
            }
        })
    }
}
