//! Description → priors over the scene's objects and the tool its words call for.
//!
//! The description is read in two parts: the *main* part names the target (label, colour,
//! id, size and direction words), and an optional *reference* part after "near", "next to",
//! "by", "closest to", "farthest from" names what a distance is measured from ("the box near
//! the net"; "closest to you" is the robot). Negation has scope: after "not", "non-",
//! "except", "other than", "apart from", the next colour, label or id is *excluded* ("the crate
//! that is not blue", "the box, not the yellow one"). "Far left" and "far right" are directions,
//! not distances. Priors: a label match scores 1 (an object named by id 1 and every other 0), a
//! wanted colour that does not match multiplies by 0.02 (an object of unknown colour by 0.3),
//! an excluded object scores 0; knowledge-base facts override.

use coplan_core::lexicon::{canonical_colour, canonical_label, kind_of_word, object_label, words};
use coplan_core::Scene;

use crate::backend::Tool;
use crate::kb::KnowledgeBase;
use crate::prototype::TargetDescription;

/// Articles and determiners that carry no meaning for grounding.
const STOP: &[&str] = &[
    "the", "a", "an", "some", "your", "my", "our", "this", "that", "one",
];

/// What a reference phrase measures from.
#[derive(Debug, Clone, PartialEq)]
enum Reference {
    /// The robot ("closest to you").
    Robot,
    /// The operator ("closest to me"): the robot does not know where they are.
    Operator,
    /// An object, in words.
    Phrase(String),
}

/// Attributes read from a target description.
#[derive(Debug, Clone, Default, PartialEq)]
struct Attributes {
    label: Option<String>,
    id: Option<String>,
    colours: Vec<String>,
    not_colours: Vec<String>,
    not_labels: Vec<String>,
    not_ids: Vec<String>,
    tool: Option<ToolWord>,
    reference: Option<Reference>,
    any: bool,
    /// "a box": any box will do, when no item is to be picked up there.
    indefinite: bool,
    /// Objects whose full multi-word label the description uses.
    full_label: Vec<String>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum ToolWord {
    Nearest,
    Farthest,
    Largest,
    Smallest,
    Leftmost,
    Rightmost,
    Westmost,
    Eastmost,
    Topmost,
    Bottommost,
}

/// Words that open a reference phrase after the main noun, and the tool they imply.
const REFERENCES: &[(&[&str], ToolWord)] = &[
    (&["next", "to"], ToolWord::Nearest),
    (&["close", "to"], ToolWord::Nearest),
    (&["closest", "to"], ToolWord::Nearest),
    (&["nearest", "to"], ToolWord::Nearest),
    (&["closer", "to"], ToolWord::Nearest),
    (&["nearer", "to"], ToolWord::Nearest),
    (&["farthest", "from"], ToolWord::Farthest),
    (&["furthest", "from"], ToolWord::Farthest),
    (&["far", "from"], ToolWord::Farthest),
    (&["away", "from"], ToolWord::Farthest),
    (&["nearest"], ToolWord::Nearest),
    (&["closest"], ToolWord::Nearest),
    (&["near"], ToolWord::Nearest),
    (&["beside"], ToolWord::Nearest),
    (&["by"], ToolWord::Nearest),
    (&["at"], ToolWord::Nearest),
];

/// Words that open an exclusion.
const NEGATIONS: &[&[&str]] = &[
    &["other", "than"],
    &["apart", "from"],
    &["except", "for"],
    &["except"],
    &["excluding"],
    &["besides"],
    &["not"],
    &["but", "not"],
];

fn starts(ws: &[String], at: usize, p: &[&str]) -> bool {
    at + p.len() <= ws.len() && ws[at..at + p.len()].iter().zip(p).all(|(a, b)| a == b)
}

fn is_label(w: &str, scene: &Scene) -> bool {
    canonical_label(w).is_some()
        || scene
            .objects
            .iter()
            .any(|o| o.label.eq_ignore_ascii_case(w))
}

fn is_id(w: &str, scene: &Scene) -> Option<String> {
    scene
        .objects
        .iter()
        .find(|o| o.id.eq_ignore_ascii_case(w))
        .map(|o| o.id.clone())
}

fn attributes(text: &str, scene: &Scene) -> Attributes {
    let ws = words(text);
    let mut a = Attributes::default();
    let main_end = reference_part(&ws, scene, &mut a);
    let main = &ws[..main_end];
    let excluded_at = exclusions(main, scene, &mut a);
    word_attributes(main, &excluded_at, scene, &mut a);
    a.indefinite = main.first().is_some_and(|w| w == "a" || w == "an") && a.colours.is_empty();
    // Objects whose whole label of several words the description uses ("the injured person"
    // for the label "injured person").
    let joined = main.join(" ");
    a.full_label = scene
        .objects
        .iter()
        .filter(|o| {
            let l = words(&o.label);
            l.len() > 1 && coplan_core::lexicon::has_phrase(&joined, &l.join(" "))
        })
        .map(|o| o.id.clone())
        .collect();
    // "the fire extinguisher": a whole label of several words is the label, whatever kind a
    // word of it names alone.
    let full: Vec<String> = a
        .full_label
        .iter()
        .filter_map(|id| scene.object(id).ok().map(object_label))
        .collect();
    if full.first().is_some_and(|l| full.iter().all(|x| x == l)) && a.id.is_none() {
        a.label = full.first().cloned();
    }
    if a.label.is_none() && a.id.is_none() {
        // An unknown noun: the last word that is not a stop, attribute or grammar word.
        a.label = main
            .iter()
            .enumerate()
            .rev()
            .find(|(i, w)| {
                !excluded_at.contains(i)
                    && !STOP.contains(&w.as_str())
                    && canonical_colour(w).is_none()
                    && ![
                        "where", "is", "are", "nearest", "closest", "big", "small", "left",
                        "right", "any", "not", "far", "on", "in", "of", "that", "which",
                        "farthest", "furthest", "top", "bottom", "side", "corner", "end",
                    ]
                    .contains(&w.as_str())
            })
            .map(|(_, w)| w.clone());
    }
    a
}

/// The reference part: after a reference word that follows a label or id ("the box near the
/// net"); returns where the main part ends.
fn reference_part(ws: &[String], scene: &Scene, a: &mut Attributes) -> usize {
    let mut main_end = ws.len();
    'find: for i in 1..ws.len() {
        let noun_before = ws[..i]
            .iter()
            .any(|w| is_label(w, scene) || is_id(w, scene).is_some());
        if !noun_before {
            continue;
        }
        for (p, tool) in REFERENCES {
            if !starts(ws, i, p) {
                continue;
            }
            let mut j = i + p.len();
            while j < ws.len() && ["to", "the", "a", "from", "of"].contains(&ws[j].as_str()) {
                j += 1;
            }
            if j >= ws.len() {
                continue;
            }
            let phrase = ws[j..].join(" ");
            a.reference = Some(match phrase.as_str() {
                "you"
                | "yourself"
                | "robot"
                | "drone"
                | "your position"
                | "where you are"
                | "your current position"
                | "uav" => Reference::Robot,
                "me" | "us" | "my position" | "where i am" => Reference::Operator,
                _ => Reference::Phrase(phrase),
            });
            a.tool = Some(*tool);
            main_end = i;
            break 'find;
        }
    }
    main_end
}

/// Exclusions: the colour, label or id after a negation, within three words; returns the
/// positions excluded.
fn exclusions(main: &[String], scene: &Scene, a: &mut Attributes) -> Vec<usize> {
    let mut excluded_at: Vec<usize> = Vec::new();
    for i in 0..main.len() {
        if let Some(c) = main[i].strip_prefix("non-").and_then(canonical_colour) {
            a.not_colours.push(c.to_string());
            excluded_at.push(i);
            continue;
        }
        let len = match NEGATIONS.iter().find(|p| starts(main, i, p)) {
            Some(p) => p.len(),
            // "isn't", "aren't" when the words were not expanded.
            None if main[i].ends_with("n't") => 1,
            None => continue,
        };
        let mut j = i + len;
        let stop = (j + 4).min(main.len());
        while j < stop {
            let w = main[j].as_str();
            if let Some(c) = canonical_colour(w) {
                a.not_colours.push(c.to_string());
                excluded_at.push(j);
                break;
            }
            if let Some(id) = is_id(w, scene) {
                a.not_ids.push(id);
                excluded_at.push(j);
                break;
            }
            if let Some(l) = canonical_label(w) {
                // "not the yellow one" has a colour; "not a box" a label.
                a.not_labels.push(l.to_string());
                excluded_at.push(j);
                break;
            }
            j += 1;
        }
    }
    excluded_at
}

/// Colours, id, label, "any" and the tool words of the main part.
fn word_attributes(main: &[String], excluded_at: &[usize], scene: &Scene, a: &mut Attributes) {
    for (i, w) in main.iter().enumerate() {
        let w = w.as_str();
        if excluded_at.contains(&i) {
            continue;
        }
        if let Some(c) = canonical_colour(w) {
            a.colours.push(c.to_string());
        }
        if a.id.is_none() {
            a.id = is_id(w, scene);
        }
        if a.label.is_none() {
            a.label = canonical_label(w).map(str::to_string).or_else(|| {
                scene
                    .objects
                    .iter()
                    .find(|o| {
                        // "the drum" for an "oil drum": a label's head noun names it.
                        o.label.eq_ignore_ascii_case(w)
                            || words(&o.label).last().is_some_and(|h| h == w)
                    })
                    .map(object_label)
            });
        }
        if ["any", "either", "whichever", "whatever"].contains(&w) {
            a.any = true;
        }
        let next = main.get(i + 1).map(String::as_str);
        let tool = match w {
            "far" | "farthest" | "furthest" if next == Some("left") => Some(ToolWord::Leftmost),
            "far" | "farthest" | "furthest" if next == Some("right") => Some(ToolWord::Rightmost),
            "nearest" | "closest" | "near" | "nearer" | "closer" => Some(ToolWord::Nearest),
            "farthest" | "furthest" | "far" | "farther" | "further" => Some(ToolWord::Farthest),
            "big" | "bigger" | "biggest" | "large" | "larger" | "largest" | "huge" => {
                Some(ToolWord::Largest)
            }
            "small" | "smaller" | "smallest" | "little" | "tiny" | "tiniest" | "littlest" => {
                Some(ToolWord::Smallest)
            }
            "left" | "leftmost" | "left-hand" => Some(ToolWord::Leftmost),
            "right" | "rightmost" | "right-hand" => Some(ToolWord::Rightmost),
            // Compass words are the map's axes, not the robot's view.
            "westernmost" | "west" | "western" => Some(ToolWord::Westmost),
            "easternmost" | "east" | "eastern" => Some(ToolWord::Eastmost),
            "top" | "topmost" | "upper" | "north" | "northernmost" => Some(ToolWord::Topmost),
            "bottom" | "bottommost" | "lower" | "south" | "southernmost" => {
                Some(ToolWord::Bottommost)
            }
            _ => None,
        };
        if tool.is_some() && a.tool.is_none() {
            a.tool = tool;
        }
    }
}

/// Offline priors: a label match scores 1, a colour mismatch multiplies by 0.02 (an object of
/// unknown colour by 0.3), an excluded object scores 0, and knowledge-base facts override (the
/// known object 1, others 0).
pub fn offline_priors(target: &TargetDescription, scene: &Scene, kb: &KnowledgeBase) -> Vec<f64> {
    let a = attributes(&target.text, scene);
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
            if !target.denotes.is_empty() {
                // The reader resolved the description on the geometry (`super::locate`).
                return if target.denotes.contains(&o.id) {
                    1.0
                } else {
                    0.0
                };
            }
            let label = object_label(o);
            let colour = o.color.as_deref().and_then(canonical_colour);
            let excluded = a.not_ids.contains(&o.id)
                || a.not_labels.contains(&label)
                || colour.is_some_and(|c| a.not_colours.iter().any(|n| n == c));
            if excluded {
                return 0.0;
            }
            if let Some(id) = &a.id {
                return if *id == o.id { 1.0 } else { 0.0 };
            }
            // "the injured person" prefers the object labelled so over other persons.
            if !a.full_label.is_empty()
                && !a.full_label.contains(&o.id)
                && a.label.as_deref() == Some(label.as_str())
            {
                return 0.3;
            }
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
                    // "the red one": any object of the colour. With no kind, colour or id at all
                    // ("the left", "the biggest one") the words name no object: walls and doors
                    // would be candidates as much as anything.
                    None if a.colours.is_empty() => 0.0,
                    None => 0.6,
                }
            };
            if !a.colours.is_empty() {
                s *= match colour {
                    Some(c) if a.colours.iter().any(|w| w == c) => 1.0,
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
        ..Default::default()
    };
    let p = offline_priors(&t, scene, &KnowledgeBase::default());
    let best = p.iter().cloned().fold(0.0f64, f64::max);
    let winners: Vec<usize> = (0..p.len())
        .filter(|&i| p[i] == best && best > 0.5)
        .collect();
    (winners.len() == 1).then(|| winners[0])
}

/// Tool for a description, from its words and the knowledge base. A distance measured from
/// something the robot cannot place (the operator, an ambiguous or unknown object) is no tool:
/// the robot asks rather than measure from itself.
pub fn offline_tool(target: &TargetDescription, scene: &Scene, kb: &KnowledgeBase) -> Tool {
    let a = attributes(&target.text, scene);
    if a.any || (a.indefinite && target.item.is_none()) || kb.any_will_do.contains(&target.text) {
        return Tool::Random;
    }
    if !target.denotes.is_empty() {
        // Resolved by the reader: one object, or a tie the operator settles.
        return Tool::None;
    }
    let from = match &a.reference {
        None | Some(Reference::Robot) => None,
        Some(Reference::Operator) => return Tool::None,
        Some(Reference::Phrase(r)) => match reference_object(r, scene) {
            Some(o) => Some(o),
            None => return Tool::None,
        },
    };
    match a.tool {
        Some(ToolWord::Nearest) => Tool::Nearest { from },
        Some(ToolWord::Farthest) => Tool::Farthest { from },
        Some(ToolWord::Largest) => Tool::Largest,
        Some(ToolWord::Smallest) => Tool::Smallest,
        Some(ToolWord::Leftmost) => Tool::Leftmost,
        Some(ToolWord::Rightmost) => Tool::Rightmost,
        Some(ToolWord::Westmost) => Tool::Westmost,
        Some(ToolWord::Eastmost) => Tool::Eastmost,
        Some(ToolWord::Topmost) => Tool::Topmost,
        Some(ToolWord::Bottommost) => Tool::Bottommost,
        None => Tool::None,
    }
}
