//! Coverage decides whether to read an instruction back (issue 30, deliverable 2): the robot
//! flies without a read-back only when the instruction was typed, no word had to be guessed (a
//! typo corrected), and every content word of every target description is explained by the
//! object chosen: its label, kind, colour or id, a comparison the grounding tool applied
//! (nearest, largest, leftmost, …), a reference object that tool measured from, or the item
//! fetched there. A target the operator settled in answer to a question is explained by that
//! answer. Anything else (a relation the reader did not evaluate, an ordinal, an exclusion, a
//! word it could not place) makes the plan uncertain: it is read back in one sentence naming
//! the objects chosen, and flown only on a plain yes.

use coplan_core::lexicon::{canonical_colour, canonical_label, object_label, words};
use coplan_core::{Object, Scene};

use crate::session::outcome::ResolvedTarget;

/// Words that carry no content for grounding.
const STOP: &[&str] = &[
    "the",
    "a",
    "an",
    "to",
    "of",
    "on",
    "at",
    "in",
    "one",
    "that",
    "this",
    "is",
    "are",
    "where",
    "it",
    "its",
    "some",
    "any",
    "please",
    "me",
    "my",
    "our",
    "your",
    "there",
    "over",
    "up",
    "which",
    "whichever",
    "who",
    "among",
    "wearing",
    "dressed",
];

/// Comparison words a grounding tool applies.
const COMPARISONS: &[&str] = &[
    "nearest",
    "closest",
    "near",
    "nearer",
    "closer",
    "farthest",
    "furthest",
    "far",
    "farther",
    "further",
    "biggest",
    "largest",
    "big",
    "large",
    "bigger",
    "larger",
    "smallest",
    "tiniest",
    "littlest",
    "away",
    "small",
    "smaller",
    "little",
    "tiny",
    "left",
    "leftmost",
    "right",
    "rightmost",
    "top",
    "topmost",
    "bottom",
    "bottommost",
    "upper",
    "lower",
    "north",
    "south",
    "east",
    "west",
    "side",
    "hand",
    "most",
];

/// Words that measure from a reference object ("the box nearest the net").
const MEASURES: &[&str] = &[
    "near", "nearest", "closest", "next", "beside", "by", "to", "from",
];

/// Whether `w` names object `o`: a word of its label or id, its colour, or its kind.
fn names(w: &str, o: &Object) -> bool {
    words(&o.label).iter().any(|x| x == w)
        || o.id.eq_ignore_ascii_case(w)
        || o.id.to_lowercase().split(['-', '_']).any(|x| x == w)
        || o.color
            .as_deref()
            .and_then(canonical_colour)
            .is_some_and(|c| canonical_colour(w) == Some(c))
        || canonical_label(w).is_some_and(|k| k == object_label(o))
}

/// The content words of the target's description that the choice does not explain.
pub(super) fn unexplained(t: &ResolvedTarget, scene: &Scene) -> Vec<String> {
    let settled_by_operator =
        t.how == "question" || t.how == "knowledge" || t.how.contains("you let me");
    let Ok(chosen) = scene.object(&t.object) else {
        return vec![t.object.clone()];
    };
    if settled_by_operator {
        return Vec::new();
    }
    // "take the book to the librarian": the operator never said where the book is, and the
    // reader's "where the book is" fits one object only because one could hold it (the only
    // table). That is a guess, so the plan is read back.
    if t.description.starts_with("where the ") && t.item.is_some() {
        return vec![t.description.clone()];
    }
    let ws = words(&t.description);
    let item: Vec<String> = t.item.as_deref().map(words).unwrap_or_default();
    let tool = t.how.starts_with("tool:");
    let measured = matches!(t.how.as_str(), "tool:nearest" | "tool:farthest")
        && ws.iter().any(|w| MEASURES.contains(&w.as_str()));
    let negated_other_colour = |i: usize, w: &str| {
        let after_not = ws[..i]
            .iter()
            .rev()
            .take(3)
            .any(|x| matches!(x.as_str(), "not" | "isn't" | "nor" | "neither"));
        after_not && canonical_colour(w).is_some() && !names(w, chosen)
    };
    let negation_explained = ws
        .iter()
        .enumerate()
        .any(|(i, w)| negated_other_colour(i, w));
    ws.iter()
        .enumerate()
        .filter(|(i, w)| !negated_other_colour(*i, w))
        .map(|(_, w)| w.clone())
        .filter(|w| !(negation_explained && matches!(w.as_str(), "not" | "isn't" | "but")))
        .filter(|w| !(tool && matches!(w.as_str(), "you" | "me" | "here")))
        .filter(|w| !STOP.contains(&w.as_str()) && !item.contains(w))
        .filter(|w| !names(w, chosen))
        .filter(|w| !(tool && COMPARISONS.contains(&w.as_str())))
        .filter(|w| {
            !(measured
                && (MEASURES.contains(&w.as_str()) || scene.objects.iter().any(|o| names(w, o))))
        })
        .collect()
}
