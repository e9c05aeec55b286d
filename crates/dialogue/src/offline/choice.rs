//! A "which one?" answer → a choice among the offered candidates.
//!
//! The answer is read by composition, in scopes: only what follows the operator's last
//! correction counts; an exclusion ("not the red one", "anything but", "neither … nor", "rather
//! than", "the one that isn't behind the van") removes the candidates its words pick out, by
//! name or on the geometry; what is left is told apart by what the positive words say: a count
//! from a side, a relation to an anchor or a superlative measured from one (`frame`, the frame
//! convention), a name (id, colour, a label no other open candidate has), a comparison among the
//! open candidates (left/right as seen from the robot, nearest, biggest …), or the order in which
//! the question offered them. Ties and near-ties are asked again.
//!
//! Coverage decides whether the robot relies on the reading: a choice is *hedged* (read back
//! before the robot relies on it) when the operator hedged, ended on a question mark, or used a
//! word the reading does not explain (not a structure word, not a word of the chosen, excluded
//! or anchor objects): a new way of saying something is read back, never taken as certain.

use coplan_core::lexicon::{
    canonical_colour, canonical_label, has_phrase, object_label, words, AFFIRMATIVE, ANY_PHRASES,
    NEGATIVE, ORDINALS, UNKNOWN_PHRASES,
};
use coplan_core::scene::{distance, Point};
use coplan_core::Scene;

use super::frame::{self, close_metres, close_ratio, least, left_to_right};
use super::names::{mention_score, mentions};
use super::phrases::{after_correction, has_question_mark, marked_clause, HEDGE, HEDGES, UNKNOWN};
use crate::backend::{Choice, ChoiceReading};

/// Ways of saying "all of them except X", each turned into "except".
const EXCLUDING: &[&str] = &[
    "anything but",
    "anything other than",
    "anything apart from",
    "anything besides",
    "anything except",
    "any but",
    "any except",
    "any other than",
    "any one but",
    "anyone but",
    "everything but",
    "everything except",
    "all but",
    "all except",
    "whichever but",
    "whatever but",
    "any of them but",
    "any of them except",
    "rather than",
    "instead of",
    "other than",
    "apart from",
    "but not",
    "excluding",
    "except for",
    "save for",
];

/// Words that open an exclusion's scope (after [`EXCLUDING`] became "except").
fn opens_exclusion(w: &str) -> bool {
    matches!(
        w,
        "not" | "except" | "neither" | "nor" | "never" | "without"
    ) || (w.ends_with("n't") && w != "n't")
}

/// Words an answer holds that carry nothing for the choice.
const STOP: &[&str] = &[
    "the",
    "a",
    "an",
    "one",
    "ones",
    "that",
    "this",
    "which",
    "who",
    "whichever",
    "is",
    "are",
    "it",
    "its",
    "it's",
    "that's",
    "i",
    "i'd",
    "i'm",
    "mean",
    "meant",
    "want",
    "take",
    "choose",
    "pick",
    "go",
    "for",
    "please",
    "with",
    "of",
    "in",
    "inside",
    "on",
    "at",
    "there",
    "thanks",
    "thank",
    "you",
    "ok",
    "okay",
    "yes",
    "yeah",
    "to",
    "one's",
    "that",
    "then",
    "so",
    "just",
    "only",
    "sorry",
    "wait",
    "oh",
    "um",
    "uh",
    "er",
    "well",
    "hmm",
    "let's",
    "lets",
    "use",
    "has",
    "have",
    "got",
    "holds",
    "in",
    "item",
    "thing",
    "object",
    "would",
    "be",
    "should",
    "obviously",
    "clearly",
    "definitely",
    "course",
    "one",
    "other",
    "but",
    "except",
    "not",
    "neither",
    "nor",
    "rather",
    "than",
    "instead",
    "apart",
    "from",
    "besides",
    "excluding",
    "save",
    "any",
    "anything",
    "all",
    "everything",
    "whatever",
    "them",
    "those",
    "unknown",
    // The question's own list ("the first you said", "the second one you mentioned"): the
    // order is the ordinal's, these words add nothing.
    "said",
    "mentioned",
    "named",
    "listed",
    "offered",
    "gave",
];

/// Comparison words among the open candidates and the key each sorts by (least first).
#[derive(Clone, Copy)]
enum By {
    Left,
    Right,
    Nearest,
    Farthest,
    Largest,
    Smallest,
    North,
    South,
    West,
    East,
}

const COMPARISONS: &[(&[&str], By)] = &[
    (&["left", "leftmost", "left-hand"], By::Left),
    (&["right", "rightmost", "right-hand"], By::Right),
    (
        &["nearest", "closest", "nearer", "closer", "near"],
        By::Nearest,
    ),
    (
        &["farthest", "furthest", "farther", "further", "far"],
        By::Farthest,
    ),
    (
        &[
            "biggest", "largest", "bigger", "larger", "big", "large", "huge",
        ],
        By::Largest,
    ),
    (
        &["smallest", "smaller", "small", "little", "tiny", "littlest"],
        By::Smallest,
    ),
    (
        &["top", "upper", "north", "northern", "northernmost"],
        By::North,
    ),
    (
        &["bottom", "lower", "south", "southern", "southernmost"],
        By::South,
    ),
    // Compass words are the map's axes, not the robot's view.
    (&["west", "western", "westernmost"], By::West),
    (&["east", "eastern", "easternmost"], By::East),
];

/// The answer split into its positive words and its excluded phrases.
struct Scopes {
    all: Vec<String>,
    positive: Vec<String>,
    excluded: Vec<Vec<String>>,
}

/// Splits `text` into scopes: an exclusion word opens an excluded phrase that lasts to the end of
/// its clause or to a "but" that turns positive again ("not the red one but the green one").
fn scopes(text: &str) -> Scopes {
    let clauses: Vec<String> = text
        .split([',', ';', '.', '!', ':'])
        .map(|c| {
            let mut t = format!(" {} ", words(c).join(" "));
            for p in EXCLUDING {
                t = t.replace(&format!(" {p} "), " except ");
            }
            // Idioms whose negation opens no exclusion ("doesn't matter", "I don't know").
            for (phrases, as_word) in [(ANY_PHRASES, "any"), (UNKNOWN_PHRASES, "unknown")] {
                for p in phrases.iter().filter(|p| p.split(' ').any(opens_exclusion)) {
                    t = t.replace(&format!(" {p} "), &format!(" {as_word} "));
                }
            }
            t
        })
        .collect();
    let mut s = Scopes {
        all: words(text),
        positive: Vec::new(),
        excluded: Vec::new(),
    };
    for clause in &clauses {
        let mut neg: Option<Vec<String>> = None;
        for w in clause.split_whitespace() {
            if opens_exclusion(w) {
                if let Some(n) = neg.take().filter(|n| !n.is_empty()) {
                    s.excluded.push(n);
                }
                neg = Some(Vec::new());
                continue;
            }
            match &mut neg {
                Some(n) if w == "but" => {
                    s.excluded.push(std::mem::take(n));
                    neg = None;
                }
                // "not the leftmost or the rightmost": a negation scopes over the alternatives
                // an "or" joins, so each is excluded on its own (as after "nor").
                Some(n) if w == "or" && !n.is_empty() => {
                    s.excluded.push(std::mem::take(n));
                }
                Some(n) => n.push(w.to_string()),
                None => s.positive.push(w.to_string()),
            }
        }
        if let Some(n) = neg.filter(|n| !n.is_empty()) {
            s.excluded.push(n);
        }
    }
    s
}

/// The candidates an excluded phrase removes: those a relation phrase in it picks out, or those
/// it names (an id or a colour, or a label that only one candidate has); `Err` when it holds a
/// relation that cannot be evaluated; the anchors it used.
fn excluded_by(
    phrase: &[String],
    cands: &[usize],
    scene: &Scene,
    robot: Point,
    anchors: &mut Vec<usize>,
) -> Result<Vec<usize>, ()> {
    if let Some(r) = frame::related(phrase, cands, scene, robot) {
        let r = r?;
        anchors.extend(&r.anchors);
        if r.fit.is_empty() {
            return Err(());
        }
        return Ok(r.fit);
    }
    match compare(phrase, cands, false, cands, scene, robot) {
        Some(Choice::Object(o)) => return Ok(vec![o]),
        Some(_) => return Err(()),
        None => {}
    }
    let labelled = |c: usize| mentions(phrase, &scene.objects[c]).2;
    let by_label = cands.iter().filter(|&&d| labelled(d)).count() == 1;
    Ok(cands
        .iter()
        .copied()
        .filter(|&c| {
            let (id, colour, label) = mentions(phrase, &scene.objects[c]);
            id || colour || (label && by_label)
        })
        .collect())
}

/// Reads a "which one" answer; `candidates` in the order the question offered them, `robot`
/// where the robot is (for "the nearest one", and the frame of relations).
pub fn offline_choice(
    answer: &str,
    candidates: &[usize],
    scene: &Scene,
    robot: Point,
) -> ChoiceReading {
    let (text, guessed) = spelt(&after_correction(answer), scene, candidates);
    let all = words(&text);
    if answer.trim() == "?" || all.is_empty() {
        return ChoiceReading::clear(if all.is_empty() && answer.trim() != "?" {
            Choice::Unreadable
        } else {
            Choice::Unknown
        });
    }
    let marked = marked_clause(&text);
    let hedged = marked.iter().any(|w| w == HEDGE) || has_question_mark(&text);
    let unknown = marked.iter().any(|w| w == UNKNOWN);
    let s = scopes(&text);
    // An "or" that only joins excluded alternatives ("not the leftmost or the rightmost") is
    // the exclusion's structure, explained by it; one among the positive words is not.
    let all: Vec<String> = if s.positive.iter().any(|w| w == "or") {
        all
    } else {
        all.into_iter().filter(|w| w != "or").collect()
    };
    let mut involved: Vec<usize> = Vec::new();
    let mut excluded: Vec<usize> = Vec::new();
    for phrase in &s.excluded {
        match excluded_by(phrase, candidates, scene, robot, &mut involved) {
            Ok(e) => excluded.extend(e),
            Err(()) => {
                return ChoiceReading {
                    choice: Choice::Unreadable,
                    hedged,
                }
            }
        }
    }
    involved.extend(&excluded);
    let open: Vec<usize> = candidates
        .iter()
        .copied()
        .filter(|c| !excluded.contains(c))
        .collect();
    let choice = positive(&s, &open, candidates, scene, robot, unknown, &mut involved);
    // A relation with a candidate near its diagonal is a close call: read back.
    let close = matches!(
        frame::related(&s.positive, &open, scene, robot),
        Some(Ok(r)) if r.close
    );
    let unexplained = match choice {
        Choice::Object(o) => {
            involved.push(o);
            !covered(&all, &involved, candidates, scene)
        }
        _ => false,
    };
    ChoiceReading {
        choice,
        hedged: hedged
            || ((unknown || guessed || close) && matches!(choice, Choice::Object(_)))
            || unexplained,
    }
}

/// What the positive words choose among the `open` candidates (see the module's documentation).
fn positive(
    s: &Scopes,
    open: &[usize],
    candidates: &[usize],
    scene: &Scene,
    robot: Point,
    unknown: bool,
    involved: &mut Vec<usize>,
) -> Choice {
    let ws = &s.positive;
    let t = ws.join(" ");
    let excluding = open.len() < candidates.len();
    if let Some(c) = frame::ordinal_from_side(ws, open, scene, robot) {
        return c;
    }
    if let Some(c) = frame::middle(ws, open, scene, robot) {
        return c;
    }
    if let Some(r) = frame::related(ws, open, scene, robot) {
        let Ok(mut r) = r else {
            return Choice::Unreadable;
        };
        // "the red one nearest the truck": the names before the relation narrow the candidates
        // it is measured among.
        if let Some(pool) = named_among(&ws[..r.at], open, scene).filter(|p| p.len() < open.len()) {
            if let Some(Ok(again)) = frame::related(ws, &pool, scene, robot) {
                r = again;
            }
        }
        involved.extend(&r.anchors);
        // "the red one next to the van": the head's names narrow the relation's result.
        let fit = named_among(&ws[..r.at], &r.fit, scene).unwrap_or(r.fit);
        return match fit[..] {
            [one] => Choice::Object(one),
            _ => Choice::Unreadable,
        };
    }
    let named = named_among(ws, open, scene);
    let pool = named.clone().unwrap_or_else(|| open.to_vec());
    if let Some(c) = compare(
        ws,
        &pool,
        open.len() == candidates.len(),
        candidates,
        scene,
        robot,
    ) {
        return c;
    }
    match named.as_deref() {
        Some([one]) => return Choice::Object(*one),
        Some([_, _, ..]) if strongly_named(ws, open, scene) => return Choice::Unreadable,
        _ => {}
    }
    if unknown {
        return Choice::Unknown;
    }
    if excluding {
        // What an exclusion leaves, when exactly one is left; never "any" of the candidates,
        // which would include the excluded one.
        return match open {
            [one] => Choice::Object(*one),
            _ => Choice::Unreadable,
        };
    }
    if ANY_PHRASES.iter().any(|p| has_phrase(&t, p)) {
        return Choice::Any;
    }
    if none_of_them(&s.all) {
        return Choice::NoneOfThem;
    }
    ORDINALS
        .iter()
        .find(|&&(w, k)| ws.iter().any(|x| x == w) && k < candidates.len())
        .map_or(Choice::Unreadable, |&(_, k)| Choice::Object(candidates[k]))
}

/// "None of them", "neither (of them)", "nowhere": said when nothing was excluded or named.
fn none_of_them(all: &[String]) -> bool {
    let t = all.join(" ");
    all.iter()
        .any(|w| w == "neither" || w == "none" || w == "nowhere")
        || ["not there", "not any of them", "not any"]
            .iter()
            .any(|p| has_phrase(&t, p))
}

/// The open candidates the words name best (an id beats a colour, a colour a bare label), if
/// they name any.
fn named_among(ws: &[String], open: &[usize], scene: &Scene) -> Option<Vec<usize>> {
    let scores: Vec<(usize, u8)> = open
        .iter()
        .map(|&c| (c, mention_score(ws, &scene.objects[c])))
        .collect();
    let best = scores.iter().map(|s| s.1).max().unwrap_or(0);
    (best > 0).then(|| scores.iter().filter(|s| s.1 == best).map(|s| s.0).collect())
}

/// Whether two or more open candidates are named by more than their kind ("the black one or
/// the blue one").
fn strongly_named(ws: &[String], open: &[usize], scene: &Scene) -> bool {
    open.iter()
        .filter(|&&c| mention_score(ws, &scene.objects[c]) >= 4)
        .count()
        > 1
}

/// A comparison among the `pool` ("the bigger one", "the one on the left", "the nearest"), or
/// `None` when the words make none; a close call between the best two reads as unreadable.
fn compare(
    ws: &[String],
    pool: &[usize],
    whole: bool,
    candidates: &[usize],
    scene: &Scene,
    robot: Point,
) -> Option<Choice> {
    if pool.is_empty() {
        return None;
    }
    let has = |w: &[&str]| w.iter().any(|x| ws.iter().any(|y| y == x));
    if has(&["last"]) && whole && !has(&["from"]) {
        return candidates.last().map(|&c| Choice::Object(c));
    }
    let by = COMPARISONS.iter().find(|(w, _)| has(w)).map(|&(_, b)| b)?;
    let centre = |i: usize| scene.objects[i].rect().centre();
    let area = |i: usize| scene.objects[i].rect().area();
    let side = |left: bool| {
        let order = left_to_right(pool, scene, robot);
        let lat = |i: usize| {
            let l = order.iter().find(|x| x.1 == i).map_or(0.0, |x| x.0);
            if left {
                -l
            } else {
                l
            }
        };
        least(pool, &lat, &close_metres)
    };
    let chosen = match by {
        By::Left => side(true),
        By::Right => side(false),
        By::Nearest => least(pool, &|i| distance(centre(i), robot), &close_ratio),
        By::Farthest => least(pool, &|i| -distance(centre(i), robot), &close_ratio),
        By::Largest => least(pool, &|i| -area(i), &close_ratio),
        By::Smallest => least(pool, &|i| area(i), &close_ratio),
        By::North => least(pool, &|i| -centre(i)[1], &close_metres),
        By::South => least(pool, &|i| centre(i)[1], &close_metres),
        By::West => least(pool, &|i| centre(i)[0], &close_metres),
        By::East => least(pool, &|i| -centre(i)[0], &close_metres),
    };
    Some(chosen.map_or(Choice::Unreadable, Choice::Object))
}

/// Whether every word of the answer is explained: a stop word, a structure word of the frame, a
/// comparison or ordinal word, a marker, or a word of one of the `involved` objects (chosen,
/// excluded, anchors) or of the candidates' kind.
fn covered(all: &[String], involved: &[usize], candidates: &[usize], scene: &Scene) -> bool {
    let kinds: Vec<String> = candidates
        .iter()
        .map(|&c| object_label(&scene.objects[c]))
        .collect();
    all.iter().all(|w| {
        let w = w.strip_suffix("'s").unwrap_or(w);
        STOP.contains(&w)
            || frame::STRUCTURE.contains(&w)
            || COMPARISONS.iter().any(|(ws, _)| ws.contains(&w))
            || ORDINALS.iter().any(|(o, _)| *o == w)
            || opens_exclusion(w)
            || canonical_label(w).is_some_and(|k| kinds.iter().any(|x| *x == k))
            || involved.iter().any(|&o| own_word(w, scene, o))
    })
}

/// Whether `w` is one of object `o`'s own words (label, id part, colour) or names its kind.
fn own_word(w: &str, scene: &Scene, o: usize) -> bool {
    let ob = &scene.objects[o];
    words(&ob.label).iter().any(|x| x == w)
        || ob.id.to_lowercase().split(['-', '_']).any(|x| x == w)
        || ob.id.to_lowercase() == w
        || ob
            .color
            .as_deref()
            .and_then(canonical_colour)
            .is_some_and(|c| canonical_colour(w) == Some(c))
        || canonical_label(w).is_some_and(|k| k == object_label(ob))
}

/// `text` with each word the choice reader does not know replaced by the one word of the scene or
/// of the reader's vocabulary it is a typo of (one edit away, two for words of seven letters or
/// more; transpositions count one), when exactly one is, the candidates' own words first; and
/// whether any word was (a guess: the choice is then read back).
fn spelt(text: &str, scene: &Scene, candidates: &[usize]) -> (String, bool) {
    let all: Vec<usize> = (0..scene.objects.len()).collect();
    let vocab = vocabulary(scene, &all);
    let own = vocabulary(scene, candidates);
    let mut out = String::with_capacity(text.len());
    let mut word = String::new();
    let mut guessed = false;
    let mut flush = |word: &mut String, out: &mut String| {
        let w = word.to_lowercase();
        let typo = (!known(&w, &vocab))
            .then(|| typo_of(&w, &own).or_else(|| typo_of(&w, &vocab)))
            .flatten();
        match typo {
            Some(v) => {
                out.push_str(v);
                guessed = true;
            }
            None => out.push_str(word),
        }
        word.clear();
    };
    for ch in text.chars() {
        if ch.is_alphanumeric() || ch == '\'' || ch == '-' {
            word.push(ch);
        } else {
            flush(&mut word, &mut out);
            out.push(ch);
        }
    }
    flush(&mut word, &mut out);
    (out, guessed)
}

/// The words a target answer is spelt against: those of `objects` (labels, ids and their parts,
/// colours) and the reader's own (ordinals, comparisons, the frame's phrases).
fn vocabulary(scene: &Scene, objects: &[usize]) -> Vec<String> {
    let mut v: Vec<String> = Vec::new();
    for o in objects.iter().map(|&i| &scene.objects[i]) {
        v.extend(words(&o.label));
        v.push(o.id.to_lowercase());
        v.extend(o.id.to_lowercase().split(['-', '_']).map(str::to_string));
        v.extend(o.color.iter().map(|c| c.to_lowercase()));
    }
    v.extend(ORDINALS.iter().map(|(w, _)| w.to_string()));
    v.extend(
        COMPARISONS
            .iter()
            .flat_map(|(ws, _)| ws.iter().map(|w| w.to_string())),
    );
    v.extend(frame::STRUCTURE.iter().map(|w| w.to_string()));
    v.retain(|w| w.chars().count() >= 4);
    v.sort();
    v.dedup();
    v
}

/// Whether `w` is a word the answer readers know as it is.
fn known(w: &str, vocab: &[String]) -> bool {
    let w = w.strip_suffix("'s").unwrap_or(w);
    let phrase_word = |ps: &[&str]| ps.iter().any(|p| p.split(' ').any(|x| x == w));
    w.chars().count() < 4
        || w.chars().any(|c| c.is_ascii_digit())
        || vocab.iter().any(|v| v == w)
        || STOP.contains(&w)
        || opens_exclusion(w)
        || AFFIRMATIVE.contains(&w)
        || NEGATIVE.contains(&w)
        || phrase_word(EXCLUDING)
        || phrase_word(ANY_PHRASES)
        || phrase_word(UNKNOWN_PHRASES)
        || phrase_word(HEDGES)
        || canonical_colour(w).is_some()
        || canonical_label(w).is_some()
}

/// The one vocabulary word `w` is a typo of, if exactly one is nearest and near enough.
fn typo_of<'v>(w: &str, vocab: &'v [String]) -> Option<&'v str> {
    let limit = if w.chars().count() >= 7 { 2 } else { 1 };
    let near: Vec<(usize, &String)> = vocab
        .iter()
        .map(|v| (edits(w, v), v))
        .filter(|(d, _)| *d <= limit)
        .collect();
    let best = near.iter().map(|n| n.0).min()?;
    let mut at_best = near.iter().filter(|n| n.0 == best);
    match (at_best.next(), at_best.next()) {
        (Some((_, v)), None) => Some(v.as_str()),
        _ => None,
    }
}

/// Optimal string alignment distance: insertions, deletions, substitutions and transpositions
/// of neighbours, each one edit.
fn edits(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, cell) in d[0].iter_mut().enumerate() {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut v = (d[i - 1][j] + 1)
                .min(d[i][j - 1] + 1)
                .min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(d[i - 2][j - 2] + 1);
            }
            d[i][j] = v;
        }
    }
    d[a.len()][b.len()]
}
