//! Description → priors over the scene's objects and the tool its words call for: a label
//! match scores 1, a colour mismatch multiplies by 0.02; size, distance and direction words name
//! a tool; a reference phrase ("nearest the door") names the tool's reference object.

use coplan_core::lexicon::{canonical_colour, canonical_label, kind_of_word, object_label, words};
use coplan_core::Scene;

use super::{normalise_colour, STOP};
use crate::backend::Tool;
use crate::kb::KnowledgeBase;
use crate::prototype::TargetDescription;

/// Attributes read from a target description.
#[derive(Debug, Clone, Default, PartialEq)]
struct Attributes {
    label: Option<String>,
    colours: Vec<String>,
    tool: Option<ToolWord>,
    reference: Option<String>,
    any: bool,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum ToolWord {
    Nearest,
    Farthest,
    Largest,
    Smallest,
    Leftmost,
    Rightmost,
}

fn attributes(text: &str) -> Attributes {
    let ws = words(text);
    let mut a = Attributes::default();
    // "nearest (to) the door" / "closest to the X" / "next to the X" / "by the X": a reference.
    let refs = [
        "nearest", "closest", "next", "near", "beside", "by", "farthest", "furthest",
    ];
    let mut main_end = ws.len();
    for (i, w) in ws.iter().enumerate() {
        if refs.contains(&w.as_str()) {
            let mut j = i + 1;
            while j < ws.len() && ["to", "the", "a", "from", "of"].contains(&ws[j].as_str()) {
                j += 1;
            }
            // A reference follows only if a noun comes after and the main noun came before.
            let before_has_noun = ws[..i]
                .iter()
                .any(|x| canonical_label(x).is_some() || !STOP.contains(&x.as_str()));
            if j < ws.len() && before_has_noun && i > 0 {
                a.reference = Some(ws[j..].join(" "));
                main_end = i;
            }
            break;
        }
    }
    for w in &ws[..main_end.max(ws.len().min(main_end))] {
        let w = w.as_str();
        if canonical_colour(w).is_some() {
            a.colours.push(normalise_colour(w));
        }
        if a.label.is_none() {
            a.label = canonical_label(w).map(str::to_string);
        }
        if ["any", "either", "whichever", "whatever"].contains(&w) {
            a.any = true;
        }
        let tool = match w {
            "nearest" | "closest" | "near" => Some(ToolWord::Nearest),
            "farthest" | "furthest" | "far" => Some(ToolWord::Farthest),
            "big" | "bigger" | "biggest" | "large" | "larger" | "largest" | "huge" => {
                Some(ToolWord::Largest)
            }
            "small" | "smaller" | "smallest" | "little" | "tiny" => Some(ToolWord::Smallest),
            "left" | "leftmost" => Some(ToolWord::Leftmost),
            "right" | "rightmost" => Some(ToolWord::Rightmost),
            _ => None,
        };
        if tool.is_some() && a.tool.is_none() {
            a.tool = tool;
        }
    }
    for w in &ws {
        if ["nearest", "closest", "farthest", "furthest"].contains(&w.as_str()) && a.tool.is_none()
        {
            a.tool = Some(if w == "nearest" || w == "closest" {
                ToolWord::Nearest
            } else {
                ToolWord::Farthest
            });
        }
    }
    if a.label.is_none() {
        // An unknown noun: the last non-stop, non-attribute word.
        a.label = ws[..main_end]
            .iter()
            .rev()
            .find(|w| {
                !STOP.contains(&w.as_str())
                    && canonical_colour(w).is_none()
                    && ![
                        "where", "is", "are", "nearest", "closest", "big", "small", "left",
                        "right", "any",
                    ]
                    .contains(&w.as_str())
            })
            .cloned();
    }
    a
}

/// Offline priors: a label match scores 1, a colour mismatch multiplies by 0.02 (an object of
/// unknown colour by 0.3), and knowledge-base facts override (the known object 1, others 0).
pub fn offline_priors(target: &TargetDescription, scene: &Scene, kb: &KnowledgeBase) -> Vec<f64> {
    let a = attributes(&target.text);
    let item_known = target.item.as_ref().and_then(|i| kb.item_location.get(i));
    let desc_known = kb.target.get(&target.text);
    let not_in: &[String] = target
        .item
        .as_ref()
        .and_then(|i| kb.item_not_in.get(i))
        .map_or(&[], |v| v.as_slice());
    let where_is = target.text.starts_with("where the ");
    scene
        .objects
        .iter()
        .map(|o| {
            if let Some(k) = item_known.or(desc_known) {
                return if *k == o.id { 1.0 } else { 0.0 };
            }
            if not_in.contains(&o.id) {
                return 0.0;
            }
            let label = object_label(o);
            let mut s = if where_is {
                if kind_of_word(&label).is_some_and(|k| k.container) {
                    1.0
                } else {
                    0.0
                }
            } else {
                match &a.label {
                    Some(l) if *l == label || o.id.to_lowercase() == *l => 1.0,
                    Some(_) => 0.0,
                    None => 0.6,
                }
            };
            if !a.colours.is_empty() {
                s *= match &o.color {
                    Some(c) if a.colours.contains(&normalise_colour(c)) => 1.0,
                    Some(_) => 0.02,
                    None => 0.3,
                };
            }
            s
        })
        .collect()
}

/// Finds the object a reference phrase ("the door") names: the best unique label match.
fn reference_object(phrase: &str, scene: &Scene) -> Option<usize> {
    let t = TargetDescription {
        text: phrase.to_string(),
        item: None,
    };
    let p = offline_priors(&t, scene, &KnowledgeBase::default());
    let best = p.iter().cloned().fold(0.0f64, f64::max);
    let winners: Vec<usize> = (0..p.len())
        .filter(|&i| p[i] == best && best > 0.5)
        .collect();
    (winners.len() == 1).then(|| winners[0])
}

/// Tool for a description, from its words and the knowledge base.
pub fn offline_tool(target: &TargetDescription, scene: &Scene, kb: &KnowledgeBase) -> Tool {
    let a = attributes(&target.text);
    if a.any || kb.any_will_do.contains(&target.text) {
        return Tool::Random;
    }
    let from = a
        .reference
        .as_deref()
        .and_then(|r| reference_object(r, scene));
    match a.tool {
        Some(ToolWord::Nearest) => Tool::Nearest { from },
        Some(ToolWord::Farthest) => Tool::Farthest { from },
        Some(ToolWord::Largest) => Tool::Largest,
        Some(ToolWord::Smallest) => Tool::Smallest,
        Some(ToolWord::Leftmost) => Tool::Leftmost,
        Some(ToolWord::Rightmost) => Tool::Rightmost,
        None => Tool::None,
    }
}
