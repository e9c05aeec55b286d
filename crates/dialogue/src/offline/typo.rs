//! Typo correction, only against the scene's and the lexicon's words: a word the reader does
//! not know is corrected to the nearest word of the vocabulary (the verbs, the lexicon's kinds
//! and colours, the grammar's relation and ordinal words, the scene's labels and id parts)
//! within one edit (two for words of eight letters or more; a three-letter word only by
//! swapping two letters). When several words are equally near, the context decides: a colour
//! that an object of the neighbouring word's kind has ("gren crate" → "green", when the scene
//! has a green crate and no grey one), or a kind that has the neighbouring colour; else the one
//! of the same length ("balck" → "black", not "back"); else nothing is corrected. Every
//! correction is a guess: the plan is read back.

use coplan_core::lexicon::{
    canonical_colour, canonical_label, object_label, words, COLOURS, KINDS,
};
use coplan_core::Scene;

/// The grammar's own words a misspelling may be corrected to.
const GRAMMAR: &[&str] = &[
    "deliver",
    "return",
    "person",
    "back",
    "avoid",
    "left",
    "right",
    "behind",
    "front",
    "between",
    "nearest",
    "closest",
    "farthest",
    "furthest",
    "biggest",
    "largest",
    "smallest",
    "second",
    "third",
    "fourth",
    "last",
    "hover",
    "seconds",
    "minutes",
    "other",
    "neither",
    "leftmost",
    "rightmost",
    "middle",
    "except",
];

/// Common words that are never corrected (they lie within an edit of a label, a colour or a
/// verb: "will" of "wall", "mind" of "find").
const COMMON: &[&str] = &[
    "spend",
    "well",
    "like",
    "look",
    "will",
    "would",
    "could",
    "should",
    "can",
    "may",
    "might",
    "must",
    "mind",
    "just",
    "way",
    "make",
    "instead",
    "directly",
    "exactly",
    "right",
    "left",
    "then",
    "when",
    "once",
    "also",
    "too",
    "very",
    "really",
    "again",
    "there",
    "here",
    "where",
    "what",
    "which",
    "while",
    "with",
    "without",
    "into",
    "onto",
    "upon",
    "about",
    "along",
    "away",
    "back",
    "off",
    "out",
    "was",
    "were",
    "has",
    "had",
    "did",
    "does",
    "done",
    "got",
    "get",
    "let",
    "lets",
    "let's",
    "its",
    "their",
    "them",
    "they",
    "those",
    "these",
    "each",
    "every",
    "other",
    "another",
    "same",
    "over",
    "under",
    "near",
    "next",
    "past",
    "side",
    "hand",
    "end",
    "top",
    "ones",
    "middle",
    "centre",
    "center",
    "whichever",
    "whatever",
    "either",
    "neither",
    "nor",
    "than",
    "most",
    "more",
    "less",
    "least",
    "bit",
    "way",
    "once",
    "twice",
    "took",
    "came",
    "from",
    // Words of place and manner the referring expressions drop ("located", "coloured"), and
    // the words of courtesy and urgency, which lie within an edit of a verb or a label.
    "located",
    "positioned",
    "placed",
    "parked",
    "standing",
    "sitting",
    "lying",
    "situated",
    "coloured",
    "colored",
    "painted",
    "kind",
    "favour",
    "favor",
    "chance",
    "ready",
    "great",
    "task",
    "need",
    "want",
    "like",
    "time",
    "short",
    "much",
    "thanks",
    "good",
    "fine",
    "nice",
    "sure",
    "ahead",
    "tell",
    "told",
    "said",
    "say",
    "think",
    "know",
    "guess",
    "see",
    "seen",
    "look",
    "looks",
    "thing",
    "stuff",
    "lot",
    "bunch",
    "busy",
    "today",
    "now",
    "soon",
    "later",
    "quick",
    "fast",
    "slow",
    "slowly",
    "safe",
    "safely",
    // The words of indifference ("I don't care which", "it doesn't matter"): "care" is an
    // edit from "case", "matter" two from "mattress".
    "care",
    "matter",
    "matters",
    "choice",
    "call",
    "decide",
    "choose",
    "fussy",
    "picky",
];

/// Whether `w` is a common word, never corrected.
pub fn is_common(w: &str) -> bool {
    COMMON.contains(&w)
}

/// The vocabulary: `verbs`, the grammar's words, the lexicon's kinds and colours, and the
/// scene's labels and id parts.
pub fn vocabulary(verbs: &[&str], scene: &Scene) -> Vec<String> {
    let mut v: Vec<String> = verbs.iter().chain(GRAMMAR).map(|w| w.to_string()).collect();
    for k in KINDS {
        v.extend(k.words.iter().map(|w| w.to_string()));
    }
    v.extend(COLOURS.iter().map(|(c, _)| c.to_string()));
    for o in &scene.objects {
        v.extend(words(&o.label));
        v.extend(o.id.split(['-', '_']).map(str::to_lowercase));
    }
    v.sort();
    v.dedup();
    v
}

/// The vocabulary's words nearest `word` within the edit limit, with their distance.
fn nearest<'v>(word: &str, vocab: &'v [String]) -> Vec<&'v String> {
    let n = word.chars().count();
    let limit = if n >= 8 { 2 } else { 1 };
    let mut best = usize::MAX;
    let mut out: Vec<&String> = Vec::new();
    for v in vocab {
        let d = osa_distance(word, v);
        if d > limit || (n == 3 && !swapped(word, v)) {
            continue;
        }
        if d < best {
            best = d;
            out.clear();
        }
        if d == best {
            out.push(v);
        }
    }
    out
}

/// Whether `b` is `a` with two neighbouring letters swapped.
fn swapped(a: &str, b: &str) -> bool {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    a.len() == b.len()
        && (0..a.len().saturating_sub(1)).any(|i| {
            a[i] == b[i + 1]
                && a[i + 1] == b[i]
                && (0..a.len()).all(|j| j == i || j == i + 1 || a[j] == b[j])
        })
}

/// Whether candidate `c` fits a neighbouring word in the scene: a colour some object of the
/// neighbour's kind has, or a kind some object of the neighbour's colour is.
fn fits(c: &str, neighbours: &[&str], scene: &Scene) -> bool {
    scene.objects.iter().any(|o| {
        let colour = o.color.as_deref().and_then(canonical_colour);
        let label = object_label(o);
        let names_kind = |w: &str| {
            canonical_label(w).is_some_and(|k| k == label) || words(&o.label).iter().any(|l| l == w)
        };
        neighbours.iter().any(|n| {
            (canonical_colour(c).is_some() && colour == canonical_colour(c) && names_kind(n))
                || (names_kind(c) && colour.is_some() && colour == canonical_colour(n))
        })
    })
}

/// Corrects `word` (which the reader does not know), its neighbours giving the context.
pub fn correct(word: &str, neighbours: &[&str], vocab: &[String], scene: &Scene) -> Option<String> {
    let n = word.chars().count();
    if n < 3 || word.chars().any(|c| !c.is_alphabetic()) || vocab.iter().any(|v| v == word) {
        return None;
    }
    // A short word whose first letter is changed is most often another real word ("wash",
    // "dash"), not a slip of the keys: a word of four letters or fewer keeps its first letter.
    let near: Vec<&String> = nearest(word, vocab)
        .into_iter()
        .filter(|v| n > 4 || v.chars().next() == word.chars().next())
        .collect();
    if let [one] = near[..] {
        return Some(one.clone());
    }
    let in_context: Vec<&&String> = near.iter().filter(|c| fits(c, neighbours, scene)).collect();
    if let [one] = in_context[..] {
        return Some((*one).clone());
    }
    let same_length: Vec<&&String> = near.iter().filter(|c| c.chars().count() == n).collect();
    match same_length[..] {
        [one] => Some((*one).clone()),
        _ => None,
    }
}

/// The optimal-string-alignment distance (Levenshtein with adjacent transpositions).
pub fn osa_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let (n, m) = (a.len(), b.len());
    if n.abs_diff(m) > 2 {
        return usize::MAX;
    }
    let mut d = vec![vec![0usize; m + 1]; n + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, cell) in d[0].iter_mut().enumerate() {
        *cell = j;
    }
    for i in 1..=n {
        for j in 1..=m {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            d[i][j] = (d[i - 1][j] + 1)
                .min(d[i][j - 1] + 1)
                .min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                d[i][j] = d[i][j].min(d[i - 2][j - 2] + 1);
            }
        }
    }
    d[n][m]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn osa_distance_counts_transpositions() {
        assert_eq!(osa_distance("delievr", "deliver"), 1);
        assert_eq!(osa_distance("persn", "person"), 1);
        assert_eq!(osa_distance("box", "box"), 0);
        assert!(swapped("fyl", "fly"));
        assert!(!swapped("got", "go"));
    }
}
