//! Instruction → plan prototype: the instruction is split into clauses at sequencing words,
//! each clause read by its verb (fetch, deliver, go, return, hover, land) into steps.

use coplan_core::lexicon::{canonical_label, object_label, words};
use coplan_core::Scene;

use super::{strip_articles, STOP};
use crate::prototype::{Prototype, Step, TargetDescription};
use crate::DialogueError;

/// Phrases that stand for the items already carried.
const PRONOUNS: &[&str] = &[
    "it",
    "them",
    "both",
    "both of them",
    "all of them",
    "everything",
    "all",
    "these",
    "those",
    "the items",
    "the things",
];

fn is_pronoun(phrase: &str) -> bool {
    let p = phrase.trim();
    PRONOUNS.contains(&p) || p.is_empty()
}

/// A clause split out of an instruction.
fn clauses(instruction: &str) -> Vec<String> {
    let mut text = format!(" {} ", instruction.to_lowercase());
    for p in [".", ";", "!", "?"] {
        text = text.replace(p, " , ");
    }
    for sep in [
        " and then ",
        ", then ",
        " then ",
        " after that ",
        " afterwards ",
        " and finally ",
        " finally ",
        ", and ",
        " and ",
    ] {
        text = text.replace(sep, " , ");
    }
    text.split(',')
        .map(|c| c.split_whitespace().collect::<Vec<_>>().join(" "))
        .filter(|c| !c.is_empty() && c != "please")
        .collect()
}

fn phrase_after<'a>(clause: &'a str, word: &str) -> Option<(&'a str, &'a str)> {
    let pat = format!(" {word} ");
    let padded = clause;
    let i = format!(" {padded} ").find(&pat)?;
    // Indices into the padded string map back by one.
    let before = clause.get(..i.saturating_sub(1).min(clause.len()))?;
    let after = clause.get((i + pat.len() - 1).min(clause.len())..)?;
    Some((before.trim(), after.trim()))
}

fn item_name(phrase: &str) -> String {
    strip_articles(&words(phrase)).join(" ")
}

fn description(phrase: &str) -> String {
    let p = phrase.trim();
    let ws = words(p);
    if ws.first().is_some_and(|w| STOP.contains(&w.as_str())) {
        ws.join(" ")
    } else {
        format!("the {}", ws.join(" "))
    }
}

/// Parses an instruction into a prototype, or says what it understood.
pub fn parse_instruction(instruction: &str, scene: &Scene) -> Result<Prototype, DialogueError> {
    if instruction.trim().is_empty() {
        return Err(DialogueError::EmptyInstruction);
    }
    let labels: Vec<String> = scene.objects.iter().map(object_label).collect();
    let names_map_object = |phrase: &str| {
        strip_articles(&words(phrase)).iter().any(|w| {
            canonical_label(w).is_some_and(|c| labels.iter().any(|l| l == c)) || labels.contains(w)
        })
    };
    // Where to fetch an item named without a place: the object itself when the words name a
    // kind of map object ("get the box"), else wherever the item is ("get the medicine").
    let fetch_target = |phrase: &str, item: &str| TargetDescription {
        text: if names_map_object(phrase) {
            description(phrase)
        } else {
            format!("where the {item} is")
        },
        item: Some(item.to_string()),
    };
    let mut steps: Vec<Step> = Vec::new();
    let mut carried: Vec<String> = Vec::new();
    for clause in clauses(instruction) {
        let ws: Vec<&str> = clause.split_whitespace().collect();
        let first = ws.first().copied().unwrap_or("");
        let rest_from = |n: usize| ws[n.min(ws.len())..].join(" ");
        // Returning.
        let returning = clause.contains("initial position")
            || clause.contains("starting position")
            || clause.contains("start position")
            || clause.contains("back to start")
            || clause.contains("back to the start")
            || clause.contains("return home")
            || clause.contains("go home")
            || clause.contains("come back")
            || clause.contains("fly back")
            || clause.contains("go back")
            || clause.starts_with("return")
            || clause.starts_with("back to");
        if returning {
            steps.push(Step::ReturnToStart);
            continue;
        }
        match first {
            "land" => {
                steps.push(Step::Land);
                continue;
            }
            "hover" | "wait" => {
                steps.push(Step::Hover);
                continue;
            }
            _ => {}
        }
        let (verb_len, kind) = if ws.len() >= 2 && ws[0] == "pick" && ws[1] == "up" {
            (2, "pick")
        } else {
            match first {
                "get" | "take" | "grab" | "fetch" | "collect" | "retrieve" | "pick" | "bring"
                | "carry" => (1, "pick"),
                "deliver" | "give" | "drop" | "hand" | "leave" | "put" => (1, "deliver"),
                "go" | "fly" | "move" | "navigate" | "head" | "travel" | "proceed" => (1, "go"),
                _ => (0, "unknown"),
            }
        };
        let rest = rest_from(verb_len);
        let rest = rest.strip_suffix(" up").unwrap_or(&rest).to_string();
        match kind {
            "pick" | "deliver" => {
                if let Some((obj, from)) = phrase_after(&rest, "from") {
                    let item = item_name(obj);
                    if item.is_empty() {
                        return Err(not_understood(&steps, &clause));
                    }
                    // "take the water from the box to the person": both legs in one clause.
                    let (from, to) = match phrase_after(from, "to") {
                        Some((f, t)) if !t.is_empty() => (f, Some(t)),
                        _ => (from, None),
                    };
                    steps.push(Step::Navigate {
                        target: TargetDescription {
                            text: description(from),
                            item: Some(item.clone()),
                        },
                    });
                    steps.push(Step::PickUp { item: item.clone() });
                    carried.push(item.clone());
                    if let Some(to) = to {
                        steps.push(Step::Navigate {
                            target: TargetDescription {
                                text: description(to),
                                item: None,
                            },
                        });
                        carried.retain(|c| *c != item);
                        steps.push(Step::DropOff { items: vec![item] });
                    }
                } else if let Some((obj, to)) = phrase_after(&rest, "to") {
                    let obj = obj.trim();
                    if !is_pronoun(obj) {
                        let item = item_name(obj);
                        if !carried.contains(&item) {
                            // "take the medicine to the person": fetch it first.
                            steps.push(Step::Navigate {
                                target: fetch_target(obj, &item),
                            });
                            steps.push(Step::PickUp { item: item.clone() });
                            carried.push(item);
                        }
                    }
                    if to.is_empty() {
                        return Err(not_understood(&steps, &clause));
                    }
                    steps.push(Step::Navigate {
                        target: TargetDescription {
                            text: description(to),
                            item: None,
                        },
                    });
                    let items = if is_pronoun(obj) {
                        std::mem::take(&mut carried)
                    } else {
                        let item = item_name(obj);
                        carried.retain(|c| *c != item);
                        vec![item]
                    };
                    steps.push(Step::DropOff { items });
                } else if kind == "pick" && !rest.trim().is_empty() && !is_pronoun(&rest) {
                    // "get the medicine": where it is, grounding will find out.
                    let item = item_name(&rest);
                    steps.push(Step::Navigate {
                        target: fetch_target(&rest, &item),
                    });
                    steps.push(Step::PickUp { item: item.clone() });
                    carried.push(item);
                } else {
                    return Err(not_understood(&steps, &clause));
                }
            }
            "go" => {
                let to = rest
                    .strip_prefix("to ")
                    .or_else(|| rest.strip_prefix("over to "))
                    .unwrap_or(&rest);
                if to.trim().is_empty() {
                    return Err(not_understood(&steps, &clause));
                }
                steps.push(Step::Navigate {
                    target: TargetDescription {
                        text: description(to),
                        item: None,
                    },
                });
            }
            _ => return Err(not_understood(&steps, &clause)),
        }
    }
    if steps.is_empty() {
        return Err(not_understood(&steps, instruction));
    }
    Ok(Prototype { steps })
}

fn not_understood(steps: &[Step], clause: &str) -> DialogueError {
    DialogueError::NotUnderstood {
        understood: Prototype {
            steps: steps.to_vec(),
        }
        .summary(),
        unparsed: clause.to_string(),
    }
}
