//! Instruction → plan prototype: a small, lexicon-driven reader for the imperative English an
//! operator uses. Its rules, in order (documented in `docs/dialogue.md`):
//!
//! 1. **Words.** Lower-case; contractions expanded ("isn't" → "is not"); misspelt words
//!    corrected to the nearest verb, label, colour or scene word within one edit (two for long
//!    words) when that nearest word is unique and the word is not itself a known word; polite
//!    openers and closers dropped ("please", "could you", "thanks").
//! 2. **Clauses** at punctuation and sequencing words ("then", "after that", "first",
//!    "finally"), and at "and" only when a verb follows, so "the medicine and the bandage" stays
//!    one list. Courtesy clauses ("be careful") are dropped; a clause "not the yellow one" narrows
//!    the previous target.
//! 3. **Route phrases** are taken out of each clause before it is read, and are never targets:
//!    "avoid X", "around X", "stay clear of X" block X for the mission; "through X", "via X"
//!    vouch that X is passable; "past X", "by X" say nothing about X.
//! 4. **Verbs**: fetch (get, pick up, take, grab, …), deliver (deliver, give, drop off, …), go
//!    (go, fly, head, visit, …), return, hover, land. A fetch reads "ITEMS (from | out of | in |
//!    on | at) SOURCE (to DESTINATION)"; items may be a list with a source each; an item without a
//!    source is fetched where it is ("where the medicine is"), or at the place just flown to ("go
//!    to the box and pick up the medicine"). A delivery of an item not carried fetches it first.
//! 5. **Descriptions** keep their words ("the crate that is not blue", "the box on the far
//!    left", "the box near the net"): grounding reads negation, direction and reference from
//!    them. Item names lose articles and stray words ("me", "some").
//!
//! What it cannot read it refuses, saying what it did understand; it never guesses a plan.

use coplan_core::lexicon::{canonical_label, object_label, words};
use coplan_core::Scene;

use super::{discourse, duration, typo};

use crate::prototype::{Prototype, RouteConstraint, Step, TargetDescription};
use crate::DialogueError;

/// Verbs by what they do, with their particles ("pick up", "drop off").
const FETCH: &[&str] = &[
    "get", "pick", "take", "grab", "fetch", "collect", "retrieve", "bring", "carry", "obtain",
    "gather", "load", "recover",
];
const DELIVER: &[&str] = &[
    "deliver",
    "give",
    "drop",
    "hand",
    "leave",
    "put",
    "place",
    "supply",
    "provide",
    "transport",
];
const GO: &[&str] = &[
    "go", "fly", "move", "navigate", "head", "travel", "proceed", "visit", "check", "inspect",
    "approach", "reach", "find", "locate", "look", "pop", "zip", "nip", "scoot", "dash", "rush",
    "hop", "buzz", "zoom", "jet", "whizz", "cruise", "race", "speed", "scout", "survey", "examine",
    "drift", "glide",
];
const HOVER: &[&str] = &[
    "hover", "wait", "hold", "stay", "loiter", "circle", "orbit", "pause", "remain", "linger",
    "idle", "spend", "hang",
];
const LAND: &[&str] = &["land", "touch"];
const RETURN: &[&str] = &["return", "come", "rtb", "rth"];
const PARTICLES: &[&str] = &["up", "off", "over", "down", "out", "at"];

/// Words that open a polite request and carry no meaning for the plan.
const OPENERS: &[&[&str]] = &[
    &["could", "you", "please"],
    &["can", "you", "please"],
    &["would", "you", "please"],
    &["i", "need", "you", "to"],
    &["you", "should"],
    &["you", "need", "to"],
    &["you", "have", "to"],
    &["you", "must"],
    &["you", "ought", "to"],
    &["i", "want", "you", "to"],
    &["i", "would", "like", "you", "to"],
    &["i'd", "like", "you", "to"],
    &["go", "ahead", "and"],
    &["could", "you"],
    &["can", "you"],
    &["would", "you"],
    &["will", "you"],
    &["please"],
    &["kindly"],
    &["hey"],
    &["ok"],
    &["okay"],
    &["now"],
    &["so"],
    &["alright"],
    &["robot"],
    &["drone"],
];

/// Clauses that are courtesy, not steps.
const COURTESY: &[&str] = &[
    "be careful",
    "be",
    "careful",
    "be quick",
    "be safe",
    "take care",
    "thanks",
    "thank you",
    "watch out",
    "hurry",
    "hurry up",
    "quickly",
    "asap",
    "as soon as possible",
    "please",
    "stay safe",
    "good luck",
    "over",
    "right",
    "well",
    "so",
    "again",
    "ready",
    "are you ready",
    "great",
    "perfect",
    "cool",
    "nice",
    "good",
    "excellent",
    "good job",
    "well done",
    "urgent",
    "emergency",
    "priority",
    "attention",
    "task",
    "mission",
    "new mission",
    "next",
    "here we go",
    "let us go",
    "let us do this",
    "off you go",
    "go on",
    "roger",
    "over and out",
    "copy",
    "fast",
    "now",
    "please",
    "pretty please",
    "once there",
    "once you are there",
    "when there",
    "when you get there",
    "when you arrive",
    "when you are there",
    "on arrival",
    "upon arrival",
    "once done",
    "when done",
    "once finished",
    "when finished",
    "once you are done",
    "when you are done",
    "once that is done",
    "okay",
    "ok",
    "alright",
    "got it",
    "understood",
    "is that understood",
    "is that clear",
    "clear",
    "do you copy",
    "copy that",
    "roger that",
    "out",
];

/// Words a clause may end with that carry no meaning.
const TRAILERS: &[&str] = &[
    "please",
    "now",
    "quickly",
    "asap",
    "thanks",
    "immediately",
    "carefully",
    "safely",
    "slowly",
    "gently",
    // Focus words after a noun phrase ("then the shed again", "not the white one either"):
    // they stress what is said and name nothing.
    "again",
    "either",
    "too",
];

/// Phrases that stand for the items already carried.
const PRONOUNS: &[&str] = &[
    "it",
    "them",
    "both",
    "both of them",
    // A pronoun with a floating quantifier after it ("take them both", "them all") is
    // the pronoun.
    "them both",
    "them all",
    "it all",
    "all of them",
    "all of it",
    "everything",
    "all",
    "these",
    "those",
    "the items",
    "the things",
    "the stuff",
    "that",
    "this",
];

/// Articles, determiners and stray words dropped from item names.
const ITEM_STOP: &[&str] = &[
    "the", "a", "an", "some", "your", "my", "our", "this", "that", "me", "us", "any", "few", "of",
    "please",
];

/// Prepositions that introduce the place an item is fetched from.
const SOURCES: &[&[&str]] = &[
    &["out", "of"],
    &["from", "inside"],
    &["from", "within"],
    &["from"],
    &["inside"],
    &["in"],
    &["on"],
    &["at"],
    &["off"],
];

/// Route prepositions: (words, passable: Some(true) vouch, Some(false) block, None no statement).
const ROUTE: &[(&[&str], Option<bool>)] = &[
    (&["without", "going", "through"], Some(false)),
    // The -ing forms read as plain verbs ("without going" is "without go").
    (&["without", "go", "through"], Some(false)),
    (&["without", "fly", "through"], Some(false)),
    (&["without", "fly", "into"], Some(false)),
    (&["do", "not", "go", "through"], Some(false)),
    (&["do", "not", "fly", "through"], Some(false)),
    (&["not", "through"], Some(false)),
    (&["stay", "clear", "of"], Some(false)),
    (&["keep", "clear", "of"], Some(false)),
    (&["steer", "clear", "of"], Some(false)),
    (&["stay", "away", "from"], Some(false)),
    (&["keep", "away", "from"], Some(false)),
    (&["go", "around"], Some(false)),
    (&["fly", "around"], Some(false)),
    (&["go", "round"], Some(false)),
    (&["around"], Some(false)),
    (&["avoiding"], Some(false)),
    (&["avoid"], Some(false)),
    (&["by", "way", "of"], Some(true)),
    (&["through"], Some(true)),
    (&["via"], Some(true)),
    (&["passing"], None),
    (&["past"], None),
    (&["by"], None),
];

/// Words that are never corrected (common English and common item names that lie within an
/// edit of a verb, a label or a colour).
const KNOWN: &[&str] = &[
    "the",
    "a",
    "an",
    "and",
    "then",
    "to",
    "from",
    "of",
    "it",
    "them",
    "with",
    "that",
    "this",
    "is",
    "are",
    "be",
    "in",
    "on",
    "at",
    "off",
    "up",
    "out",
    "over",
    "into",
    "onto",
    "near",
    "next",
    "left",
    "right",
    "back",
    "home",
    "here",
    "there",
    "where",
    "which",
    "what",
    "who",
    "not",
    "no",
    "yes",
    "all",
    "both",
    "first",
    "last",
    "one",
    "two",
    "three",
    "tape",
    "rope",
    "kit",
    "water",
    "food",
    "radio",
    "phone",
    "pills",
    "meds",
    "medicine",
    "medicines",
    "medication",
    "bandage",
    "bandages",
    "blanket",
    "blankets",
    "flare",
    "flares",
    "mask",
    "masks",
    "oxygen",
    "battery",
    "batteries",
    "supplies",
    "tools",
    "tool",
    "torch",
    "flashlight",
    "vest",
    "helmet",
    "map",
    "key",
    "keys",
    "camera",
    "beacon",
    "bottle",
    "bottles",
    "package",
    "parcel",
    "aid",
    "drugs",
    "drug",
    "snacks",
    "gloves",
    "stretcher",
    "defibrillator",
    "splint",
    "sample",
    "samples",
    "insulin",
    "epipen",
    "inhaler",
    "sensor",
    "your",
    "you",
    "me",
    "my",
    "our",
    "us",
    "some",
    "any",
    "take",
    "make",
    "like",
    "have",
    "give",
    "gave",
    "goes",
    "gone",
    "land",
    "hand",
    "find",
    "fine",
    "side",
    "start",
    "base",
    "initial",
    "position",
    "starting",
    "far",
    "farthest",
    "nearest",
    "closest",
    "big",
    "small",
    "large",
    "other",
    "else",
    "except",
    "without",
    "around",
    "through",
    "via",
    "past",
    "by",
    "careful",
    "please",
    "thanks",
    "quickly",
    "safely",
    "carefully",
    "before",
    "after",
    "again",
    "item",
    "items",
    "thing",
    "things",
    "stuff",
    "object",
    "objects",
    "place",
    "area",
    "spot",
    "room",
    "corner",
    "middle",
    "center",
    "centre",
    "north",
    "south",
    "east",
    "west",
    "top",
    "bottom",
    "upper",
    "lower",
    "front",
    "behind",
    "between",
    "beside",
    "across",
    "above",
    "below",
    "under",
    "toward",
    "towards",
    "location",
    "point",
];

/// Expands the contractions the reader cares about.
fn expand(w: &str) -> Vec<String> {
    let out: &[&str] = match w {
        "isn't" => &["is", "not"],
        "aren't" => &["are", "not"],
        "don't" => &["do", "not"],
        "doesn't" => &["does", "not"],
        "can't" | "cannot" => &["can", "not"],
        "won't" => &["will", "not"],
        "it's" => &["it", "is"],
        "that's" => &["that", "is"],
        "there's" => &["there", "is"],
        "what's" => &["what", "is"],
        "i'd" => &["i", "would"],
        "we're" => &["we", "are"],
        "you're" => &["you", "are"],
        "shouldn't" => &["should", "not"],
        "wouldn't" => &["would", "not"],
        "couldn't" => &["could", "not"],
        "didn't" => &["did", "not"],
        "wasn't" => &["was", "not"],
        "i'm" => &["i", "am"],
        "i've" => &["i", "have"],
        "i'll" => &["i", "will"],
        "we'd" => &["we", "would"],
        "we've" => &["we", "have"],
        "we'll" => &["we", "will"],
        "you'd" => &["you", "would"],
        "you'll" => &["you", "will"],
        "it'll" => &["it", "will"],
        // A pronoun's "'d" is "would" ("that'd be great", "it'd help"): the courtesy
        // closers are written with the full words.
        "that'd" => &["that", "would"],
        "it'd" => &["it", "would"],
        "this'd" => &["this", "would"],
        "let's" => &["let", "us"],
        "here's" => &["here", "is"],
        "where's" => &["where", "is"],
        "who's" => &["who", "is"],
        "goto" => &["go", "to"],
        // Text-speak: the words it shortens ("pls can u go to the van").
        "pls" | "plz" | "plss" | "plox" | "pleeze" | "pleez" => &["please"],
        "thx" | "thnx" | "thanx" | "tnx" => &["thanks"],
        _ => return vec![w.to_string()],
    };
    out.iter().map(|s| s.to_string()).collect()
}

/// Rule 1: the instruction's tokens, with "," for clause punctuation (a dash included), the
/// fillers dropped and the corrections applied ([`discourse`]), then the typos corrected
/// ([`typo`]), with the corrections made ("vna → van").
fn tokens(instruction: &str, scene: &Scene) -> (Vec<String>, Vec<String>) {
    let mut text = decimal_points(&instruction.to_lowercase().replace(['’', '‘'], "'"));
    for p in [",", ";", ".", "!", "?", ":", "(", ")", "—", "–", " - "] {
        text = text.replace(p, " , ");
    }
    let mut raw = Vec::new();
    for w in text.split_whitespace() {
        if w == "," {
            raw.push(",".to_string());
            continue;
        }
        for x in words(w) {
            raw.extend(expand(&x).into_iter().map(|e| infinitive(&e)));
        }
    }
    text_speak_to(&mut raw, scene);
    correct_all(discourse::clean(spoken_ids(raw, scene), &is_verb), scene)
}

/// Text-speak's "u", "ur" and "r" for "you", "your" and "are", unless the map names an object
/// so ("go to r"); and its "2" for "to" after a motion ("go 2 the van", "bring it 2 the guard")
/// and before a determiner; any other "2" stays a number ("box 2", "2 seconds").
fn text_speak_to(raw: &mut [String], scene: &Scene) {
    let named = |w: &str| {
        scene
            .objects
            .iter()
            .any(|o| o.id.eq_ignore_ascii_case(w) || words(&o.label).iter().any(|l| l == w))
    };
    for w in raw.iter_mut() {
        let full = match w.as_str() {
            "u" => "you",
            "ur" => "your",
            "r" => "are",
            "n" => "and",
            _ => continue,
        };
        if !named(w) {
            *w = full.to_string();
        }
    }
    for i in 1..raw.len().saturating_sub(1) {
        let after_motion = GO.contains(&raw[i - 1].as_str())
            || DELIVER.contains(&raw[i - 1].as_str())
            || matches!(raw[i - 1].as_str(), "back" | "over" | "way" | "it" | "them");
        let before_np = matches!(
            raw[i + 1].as_str(),
            "the" | "a" | "an" | "my" | "your" | "our" | "that" | "this" | "me" | "us"
        );
        if raw[i] == "2" && after_motion && before_np {
            raw[i] = "to".to_string();
        }
    }
}

/// An object id said in words ("ladder 1", "box two", "door number one" for `door-1`): the id.
fn spoken_ids(raw: Vec<String>, scene: &Scene) -> Vec<String> {
    const NUMBERS: &[&str] = &[
        "zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten",
    ];
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < raw.len() {
        let skip = usize::from(raw.get(i + 1).is_some_and(|w| w == "number"));
        let n = raw.get(i + 1 + skip).and_then(|w| {
            let digits = !w.is_empty() && w.chars().all(|c| c.is_ascii_digit());
            NUMBERS
                .iter()
                .position(|x| x == w)
                .map(|k| k.to_string())
                .or_else(|| digits.then(|| w.clone()))
        });
        let id = n.map(|n| format!("{}-{n}", raw[i]));
        match id.filter(|id| scene.objects.iter().any(|o| o.id.eq_ignore_ascii_case(id))) {
            Some(id) => {
                out.push(id);
                i += 2 + skip;
            }
            None => {
                out.push(raw[i].clone());
                i += 1;
            }
        }
    }
    out
}

/// A full stop between two digits is a decimal point ("1.5 minutes"), not a pause: it is
/// spelt [`duration::DECIMAL_POINT`] so that the word stays whole.
fn decimal_points(text: &str) -> String {
    let cs: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    for (i, &c) in cs.iter().enumerate() {
        let digit = |j: Option<usize>| j.and_then(|j| cs.get(j)).is_some_and(char::is_ascii_digit);
        if c == '.' && digit(i.checked_sub(1)) && digit(Some(i + 1)) {
            out.push_str(duration::DECIMAL_POINT);
        } else {
            out.push(c);
        }
    }
    out
}

/// The plain verb of an -ing form of a known verb ("flying" → "fly", "hovering" → "hover").
fn infinitive(w: &str) -> String {
    let Some(stem) = w.strip_suffix("ing") else {
        return w.to_string();
    };
    let doubled =
        stem.len() > 2 && stem.as_bytes()[stem.len() - 1] == stem.as_bytes()[stem.len() - 2];
    let forms = [
        stem.to_string(),
        format!("{stem}e"),
        if doubled {
            stem[..stem.len() - 1].to_string()
        } else {
            String::new()
        },
    ];
    forms
        .into_iter()
        .find(|f| !f.is_empty() && is_verb(f))
        .unwrap_or_else(|| w.to_string())
}

/// Corrects each word the reader does not know, against the scene's and the lexicon's words.
fn correct_all(raw: Vec<String>, scene: &Scene) -> (Vec<String>, Vec<String>) {
    let verbs: Vec<&str> = FETCH
        .iter()
        .chain(DELIVER)
        .chain(GO)
        .chain(HOVER)
        .chain(LAND)
        .chain(RETURN)
        .copied()
        .collect();
    let vocab = typo::vocabulary(&verbs, scene);
    let mut out = Vec::new();
    let mut guesses = Vec::new();
    for (i, w) in raw.iter().enumerate() {
        // "barrels", "boxes": the plural of a kind or label the reader knows is read as that
        // word (not a typo, not a guess).
        let singular = ["s", "es"].iter().find_map(|suffix| {
            w.strip_suffix(suffix).filter(|stem| {
                stem.len() > 2
                    && !KNOWN.contains(&w.as_str())
                    && (canonical_label(stem).is_some()
                        || scene
                            .objects
                            .iter()
                            .any(|o| words(&o.label).iter().any(|l| l == stem)))
            })
        });
        if let Some(stem) = singular {
            out.push(stem.to_string());
            continue;
        }
        let known = w == ","
            || KNOWN.contains(&w.as_str())
            || discourse::is_discourse_word(w)
            || typo::is_common(w)
            || duration::is_duration_word(w)
            || super::refexp::GARMENTS.contains(&w.as_str())
            || matches!(w.as_str(), "wearing" | "dressed" | "who" | "whose");
        let neighbours: Vec<&str> = [i.checked_sub(1), Some(i + 1)]
            .iter()
            .flatten()
            .filter_map(|&j| raw.get(j))
            .map(String::as_str)
            .collect();
        match (!known)
            .then(|| typo::correct(w, &neighbours, &vocab, scene))
            .flatten()
        {
            Some(c) if c != *w => {
                guesses.push(format!("{w} → {c}"));
                out.push(c);
            }
            _ => out.push(w.clone()),
        }
    }
    (out, guesses)
}

/// Drops polite openers at the start of a clause and meaningless trailers at its end.
fn trim_politeness(mut c: Vec<String>) -> Vec<String> {
    loop {
        let before = c.len();
        for o in OPENERS {
            if c.len() >= o.len() && c[..o.len()].iter().zip(o.iter()).all(|(a, b)| a == b) {
                c.drain(..o.len());
                break;
            }
        }
        while c.last().is_some_and(|w| TRAILERS.contains(&w.as_str())) {
            c.pop();
        }
        if c.len() == before {
            return c;
        }
    }
}

fn is_verb(w: &str) -> bool {
    FETCH.contains(&w)
        || DELIVER.contains(&w)
        || GO.contains(&w)
        || HOVER.contains(&w)
        || LAND.contains(&w)
        || RETURN.contains(&w)
        || w == "avoid"
        || w == "stay"
        || w == "keep"
        || w == "be"
        || w == "then"
        || w == "back"
}

/// Whether a word can open a noun phrase ("and *the* bandage", "and *bandages*"): after "and",
/// such a word continues a list; anything else starts a new clause ("and sing a song").
fn opens_noun_phrase(w: &str, scene: &Scene) -> bool {
    matches!(
        w,
        "the"
            | "a"
            | "an"
            | "some"
            | "my"
            | "your"
            | "our"
            | "this"
            | "that"
            | "these"
            | "those"
            | "both"
            | "all"
            | "one"
            | "two"
            | "three"
            | "any"
            | "another"
            | "its"
            | "their"
    ) || canonical_label(w).is_some()
        || coplan_core::lexicon::canonical_colour(w).is_some()
        || KNOWN.contains(&w)
        || scene
            .objects
            .iter()
            .any(|o| words(&o.label).iter().any(|l| l == w) || o.id.eq_ignore_ascii_case(w))
}

/// Rule 2: clauses.
fn clauses(toks: &[String], scene: &Scene) -> Vec<Vec<String>> {
    let mut out: Vec<Vec<String>> = Vec::new();
    let mut cur: Vec<String> = Vec::new();
    let flush = |cur: &mut Vec<String>, out: &mut Vec<Vec<String>>| {
        // "…, the tarp too": the "too" goes with the trailers, but what it says is kept.
        let again = cur.last().is_some_and(|w| w == "too" || w == "also")
            || cur.ends_with(&["as".to_string(), "well".to_string()]);
        let mut c = trim_politeness(std::mem::take(cur));
        if again && !c.is_empty() {
            c.push(SAME.to_string());
        }
        if !c.is_empty() {
            out.push(c);
        }
    };
    let mut i = 0;
    while i < toks.len() {
        let w = toks[i].as_str();
        let next = toks.get(i + 1).map(String::as_str).unwrap_or("");
        match w {
            // "go to the crate, the left one": an apposition whose noun is the one just named
            // narrows it; it is no step of its own ("…, then the left one" is).
            "," if !cur.is_empty()
                && elided_head(until_pause(&toks[i + 1..]))
                && !cur
                    .iter()
                    .any(|w| ROUTE.iter().any(|(p, _)| p.len() == 1 && p[0] == w)) => {}
            "," => {
                // ", and" / ", then": the conjunction goes with the comma.
                flush(&mut cur, &mut out);
            }
            // A sequencing word ends the step before it wherever it stands ("go to the van
            // then to the tower"); "next" only when it is not the relation "next to".
            "then" | "afterwards" | "finally" | "lastly" => flush(&mut cur, &mut out),
            "next" if cur.is_empty() || next != "to" => flush(&mut cur, &mut out),
            "first" | "firstly" if cur.is_empty() => {}
            // "after visiting the truck, go to …", "once you reach the truck, …": the step
            // said first comes first.
            "after" | "once" | "when" if cur.is_empty() && is_verb(next) => {}
            "once" | "when" | "after"
                if cur.is_empty()
                    && next == "you"
                    && toks.get(i + 2).is_some_and(|v| is_verb(v)) =>
            {
                i += 1;
            }
            // "fly to the van, followed by the tower": a sequence.
            "followed" if next == "by" => {
                flush(&mut cur, &mut out);
                i += 1;
            }
            // "hover there for ten seconds before coming back": X, then Y.
            "before" if is_verb(next) && !cur.is_empty() => flush(&mut cur, &mut out),
            "after" if next == "that" || next == "this" => {
                flush(&mut cur, &mut out);
                i += 1;
            }
            "and" if next == "then" || next == "finally" || next == "after" => {
                flush(&mut cur, &mut out)
            }
            // "the box that is not blue and not yellow": one description.
            "and" if next == "not" => cur.push(w.to_string()),
            // "for two minutes and thirty seconds": one duration.
            "and"
                if i > 0
                    && duration::is_duration_word(&toks[i - 1])
                    && (duration::is_duration_word(next)
                        || next.chars().next().is_some_and(|c| c.is_ascii_digit())) =>
            {
                cur.push(w.to_string())
            }
            "and" if is_verb(next) || !opens_noun_phrase(next, scene) => flush(&mut cur, &mut out),
            _ => cur.push(w.to_string()),
        }
        i += 1;
    }
    flush(&mut cur, &mut out);
    // A leading "and" or "then" left by a split.
    out.into_iter()
        .map(|mut c| {
            while c
                .first()
                .is_some_and(|w| w == "and" || w == "then" || w == "but")
            {
                c.remove(0);
            }
            trim_politeness(c)
        })
        .filter(|c| !c.is_empty())
        .collect()
}

fn join(ws: &[String]) -> String {
    ws.join(" ")
}

fn starts(ws: &[String], at: usize, p: &[&str]) -> bool {
    at + p.len() <= ws.len() && ws[at..at + p.len()].iter().zip(p).all(|(a, b)| a == b)
}

/// Rule 3: takes the route phrases out of a clause.
fn route_phrases(c: &[String], route: &mut Vec<RouteConstraint>) -> Vec<String> {
    let mut out = Vec::new();
    let mut i = 0;
    'outer: while i < c.len() {
        for (p, passable) in ROUTE {
            if !starts(c, i, p) {
                continue;
            }
            // "by" is a route word only when a destination follows ("fly by the net to the
            // person"); otherwise it belongs to a description ("the box by the door").
            let mut j = i + p.len();
            // The phrase's object runs to the destination, the next route phrase, or an "and"
            // that starts a new action; an "and" between objects makes a list ("avoid the fire
            // and the smoke").
            let end = (j..c.len())
                .find(|&k| {
                    c[k] == "to"
                        || c[k] == "then"
                        || (c[k] == "and" && c.get(k + 1).is_some_and(|w| is_verb(w)))
                        || ROUTE.iter().any(|(q, _)| starts(c, k, q))
                })
                .unwrap_or(c.len());
            let destination = end < c.len() && c[end] == "to";
            if *p == ["by"] && !destination {
                break;
            }
            // "past X" after a noun with no destination after it is the noun's relation ("the
            // tree just past the crate"); after the verb ("fly past the van") or before a
            // destination it is the route's.
            let after_verb = i == 0 || is_verb(&c[i - 1]) || PARTICLES.contains(&c[i - 1].as_str());
            if *p == ["past"] && !destination && !after_verb {
                break;
            }
            let object: Vec<String> = c[j..end].to_vec();
            if object.is_empty() {
                break;
            }
            // "do not pass through X", "never go via X", "you must not cross through X": a
            // negated "through" is an avoid, whatever verb it takes; its words go with it.
            let negated = *passable == Some(true) && negation_before(&mut out);
            let passable = if negated { &Some(false) } else { passable };
            if let Some(pass) = passable {
                for o in list(&object) {
                    route.push(RouteConstraint {
                        description: description(&o),
                        passable: *pass,
                        indirect: false,
                    });
                }
            }
            j = end;
            i = j;
            continue 'outer;
        }
        out.push(c[i].clone());
        i += 1;
    }
    out
}

/// Whether the words just before a route word negate it ("do not pass", "never", "you must
/// not go"): a negation with only verbs of motion and auxiliaries between. If so, those words
/// are taken off `out`.
fn negation_before(out: &mut Vec<String>) -> bool {
    const BETWEEN: &[&str] = &[
        "go", "fly", "pass", "move", "travel", "head", "get", "cut", "come", "cross", "ever",
        "please", "you", "should", "must", "can", "will", "do", "does", "did", "try", "to",
        "going", "flying", "passing", "straight", "directly",
    ];
    let k = out
        .iter()
        .rposition(|w| !BETWEEN.contains(&w.as_str()))
        .filter(|&k| matches!(out[k].as_str(), "not" | "never" | "no" | "without"));
    match k {
        Some(k) => {
            // "do not", "you must not": the auxiliary before the negation goes too.
            let mut from = k;
            while from > 0 && BETWEEN.contains(&out[from - 1].as_str()) && !is_verb(&out[from - 1])
            {
                from -= 1;
            }
            out.truncate(from);
            true
        }
        None => false,
    }
}

/// A target description from a noun phrase: its words, with an article.
fn description(np: &[String]) -> String {
    let ws: Vec<&str> = np
        .iter()
        .map(String::as_str)
        .filter(|w| !TRAILERS.contains(w))
        .collect();
    match ws.first() {
        Some(&("the" | "a" | "an" | "any" | "some" | "your" | "my" | "our" | "that" | "this")) => {
            ws.join(" ")
        }
        // "fly over it": the place named before, read by `locate`.
        Some(&("it" | "them" | "him" | "her" | "there")) if ws.len() == 1 => ws.join(" "),
        _ => format!("the {}", ws.join(" ")),
    }
}

/// An item's name: the noun phrase without articles and stray words.
fn item_name(np: &[String]) -> String {
    np.iter()
        .map(String::as_str)
        .filter(|w| !ITEM_STOP.contains(w))
        .collect::<Vec<_>>()
        .join(" ")
}

fn is_pronoun(np: &[String]) -> bool {
    let p = join(np);
    np.is_empty() || PRONOUNS.contains(&p.as_str())
}

/// Splits a noun-phrase list at "and" and ",": "the medicine and the bandage"; an "and not"
/// continues the description before it ("the box that is not blue and not yellow").
fn list(np: &[String]) -> Vec<Vec<String>> {
    let mut out: Vec<Vec<String>> = vec![Vec::new()];
    for (i, w) in np.iter().enumerate() {
        let next = np.get(i + 1).map(String::as_str);
        // "between the van and the tower": one description, not two.
        let part = out.last().map(Vec::as_slice).unwrap_or_default();
        let between = part
            .iter()
            .rposition(|x| x == "between")
            .is_some_and(|b| !part[b..].iter().any(|x| x == "and"));
        // "other than the red and blue ones", "except the red and the green one": the "and"
        // joins what is excluded.
        let excluding = part.iter().enumerate().any(|(k, x)| {
            matches!(x.as_str(), "except" | "excluding" | "besides")
                || (x == "than" && k > 0 && part[k - 1] == "other")
                || (x == "from" && k > 0 && part[k - 1] == "apart")
        });
        if (w == "and" || w == "," || w == "plus")
            && next != Some("not")
            && !(w == "and" && (between || excluding))
        {
            out.push(Vec::new());
        } else {
            out.last_mut().expect("never empty").push(w.clone());
        }
    }
    out.retain(|p| !p.is_empty());
    out
}

/// Splits "X <prep> Y" at the first preposition of `preps`, if any.
fn split_at(np: &[String], preps: &[&[&str]]) -> Option<(Vec<String>, Vec<String>)> {
    for i in 0..np.len() {
        for p in preps {
            if starts(np, i, p) {
                return Some((np[..i].to_vec(), np[i + p.len()..].to_vec()));
            }
        }
    }
    None
}

/// Splits at the last " to " that is followed by something ("the water from the box to the
/// person").
fn split_to(np: &[String]) -> Option<(Vec<String>, Vec<String>)> {
    // "closest to you", "next to the door": a reference, not a destination.
    let reference = |k: usize| {
        let side = starts(np, k + 1, &["the", "left"])
            || starts(np, k + 1, &["the", "right"])
            || starts(np, k + 1, &["its"]);
        side || k > 0
            && matches!(
                np[k - 1].as_str(),
                "closest"
                    | "nearest"
                    | "next"
                    | "close"
                    | "closer"
                    | "nearer"
                    | "due"
                    | "similar"
                    | "adjacent"
            )
    };
    let i = (0..np.len())
        .rev()
        .find(|&k| np[k] == "to" && !reference(k))?;
    if i + 1 >= np.len() {
        return None;
    }
    Some((np[..i].to_vec(), np[i + 1..].to_vec()))
}

/// Why the robot may not come down on what an instruction names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum NoLanding {
    /// A person or an animal.
    Living,
    /// Taller than the robot flies, or of a kind it does not know.
    Tall,
}

/// `scene` with object `o` only, to ask whether words name that object.
fn single(scene: &Scene, o: &coplan_core::Object) -> Scene {
    Scene {
        objects: vec![o.clone()],
        ..scene.clone()
    }
}

/// Whether a noun phrase names a kind of object the map has ("the box").
fn names_map_object(np: &[String], scene: &Scene) -> bool {
    let labels: Vec<String> = scene.objects.iter().map(object_label).collect();
    np.iter().any(|w| {
        canonical_label(w).is_some_and(|c| labels.iter().any(|l| l == c))
            || labels.iter().any(|l| l == w)
            || scene.objects.iter().any(|o| {
                // "the extinguisher" for a "fire extinguisher": the label's head noun.
                o.id.eq_ignore_ascii_case(w) || words(&o.label).last().is_some_and(|h| h == w)
            })
    })
}

/// Whether a noun phrase is only a colour or a direction ("the yellow one"), i.e. narrows the
/// previous description.
fn is_narrowing(np: &[String]) -> bool {
    let appositive = |p: &[&str]| np.len() > p.len() && starts(np, 0, p);
    // "just not the blue one", "but not …", "only not …": the stress goes, the exclusion stays.
    let lead = np
        .iter()
        .take_while(|w| matches!(w.as_str(), "just" | "only" | "but" | "and" | "though"))
        .count();
    let rest = &np[lead..];
    // "not go through the curtain", "never fly over it": a negated order, not an exclusion.
    if rest.len() > 1
        && matches!(rest[0].as_str(), "not" | "never")
        && (GO.contains(&rest[1].as_str())
            || ["pass", "cross", "enter"].contains(&rest[1].as_str()))
    {
        return false;
    }
    let excluding = [
        &["not"][..],
        &["except"],
        &["excluding"],
        &["other", "than"],
        &["apart", "from"],
        &["anything", "but"],
        &["neither"],
    ];
    excluding
        .iter()
        .any(|p| rest.len() > p.len() && starts(rest, 0, p))
        || np.first().is_some_and(|w| w == "but")
        || appositive(&["that", "is"])
        || appositive(&["the", "one"])
        || appositive(&["the", "other", "one"])
        || appositive(&["the", "ones"])
}

/// The mark `clauses` leaves where a clause ended in "too", "also" or "as well" (words it
/// trims): what the clause names is said the same of as the clause before.
const SAME: &str = "§same";

/// "the tarp too" (marked [`SAME`]), "also the steam", "(so) is the steam": the noun phrase a
/// clause says the same of, if it is one.
fn same_state_again(c: &[String]) -> Option<&[String]> {
    let c = match c.first().map(String::as_str) {
        Some("and" | "so") => &c[1..],
        _ => c,
    };
    match c {
        [is, np @ ..] if (is == "is" || is == "are") && !np.is_empty() => Some(np),
        [also, np @ ..] if also == "also" && !np.is_empty() => Some(np),
        [np @ .., same] if same == SAME && !np.is_empty() => Some(np),
        _ => None,
    }
}

/// The words up to the next comma.
fn until_pause(ws: &[String]) -> &[String] {
    &ws[..ws.iter().position(|w| w == ",").unwrap_or(ws.len())]
}

/// "the left one", "the big red one", "that one on the end": a noun phrase whose noun is the
/// target's just named, standing in apposition to it.
fn elided_head(np: &[String]) -> bool {
    // Only "the" + words that describe + "one" at the end ("the left one", "the big red one"):
    // no clause ("that one is not safe"), no "other" or "next" (another object), at most four
    // words.
    const NOT: &[&str] = &[
        "other", "another", "next", "wrong", "not", "is", "are", "was", "too", "also", "first",
        "second", "third", "last",
    ];
    matches!(np.first().map(String::as_str), Some("the"))
        && (2..=4).contains(&np.len())
        && np.last().is_some_and(|w| w == "one" || w == "ones")
        && !np.iter().any(|w| is_verb(w) || NOT.contains(&w.as_str()))
}

/// The reader's state while it walks the clauses.
struct Reader<'s> {
    scene: &'s Scene,
    steps: Vec<Step>,
    carried: Vec<String>,
    route: Vec<RouteConstraint>,
    /// Whether the last clause was a "go": a bare noun phrase then continues it.
    last_go: bool,
    /// The state the last clause said of a map object (passable or not): "the tarp too".
    last_state: Option<bool>,
    /// A request the robot must refuse, and why ("land on the chef").
    refused: Option<String>,
    /// Whether something was fetched for the speaker ("bring me the kit").
    for_speaker: bool,
    /// Readings that are guesses, so the plan is read back ("land on the tower": beside it).
    guesses: Vec<String>,
}

impl Reader<'_> {
    fn navigate(&mut self, text: String, item: Option<String>) {
        self.steps.push(Step::Navigate {
            target: TargetDescription {
                text,
                item,
                ..TargetDescription::default()
            },
        });
    }

    /// Whether a bare noun phrase after an exclusion only names again the target it narrowed
    /// ("the rack — not the desk, the rack").
    fn restated(&self, c: &[String]) -> bool {
        let said = description(c);
        !c.iter().any(|w| is_verb(w))
            && self.steps.iter().rev().find_map(|s| match s {
                Step::Navigate { target } => Some(target.text.starts_with(&format!("{said} "))),
                _ => None,
            }) == Some(true)
    }

    /// The last target is anyone of its matches ("the crate" → "any crate"), after a clause
    /// of indifference; `false` when no target comes before it.
    fn leave_choice(&mut self) -> bool {
        let Some(Step::Navigate { target }) = self
            .steps
            .iter_mut()
            .rev()
            .find(|s| matches!(s, Step::Navigate { .. }))
        else {
            return false;
        };
        let rest = ["the ", "a ", "an "]
            .iter()
            .find_map(|d| target.text.strip_prefix(d));
        if let Some(rest) = rest {
            target.text = format!("any {rest}");
        }
        target.text.starts_with("any ")
    }

    /// "fly to the red crate and pick it up": a pronoun picked up is what was just flown to.
    /// `false` when no object was (or something is already picked up there).
    fn pick_up_here(&mut self) -> bool {
        let Some(Step::Navigate { target }) = self.steps.last_mut() else {
            return false;
        };
        if target.item.is_some() || target.text.starts_with("where ") {
            return false;
        }
        let said: Vec<String> = target.text.split_whitespace().map(str::to_string).collect();
        let item = item_name(&said);
        target.item = Some(item.clone());
        self.steps.push(Step::PickUp { item: item.clone() });
        self.carried.push(item);
        true
    }

    /// Fetches `item`: from `source`, or at the place just flown to, or where it is.
    fn fetch(&mut self, item_np: &[String], source: Option<&[String]>) {
        let item = item_name(item_np);
        match source {
            Some(src) if !src.is_empty() => self.navigate(description(src), Some(item.clone())),
            _ => {
                let here = matches!(
                    self.steps.last(),
                    Some(Step::Navigate { target }) if target.item.is_none()
                );
                if here {
                    // "go to the box and pick up the medicine": the medicine is at the box.
                    if let Some(Step::Navigate { target }) = self.steps.last_mut() {
                        target.item = Some(item.clone());
                    }
                } else if names_map_object(item_np, self.scene) {
                    // "get the box": the object itself.
                    self.navigate(description(item_np), Some(item.clone()));
                } else {
                    self.navigate(format!("where the {item} is"), Some(item.clone()));
                }
            }
        }
        self.steps.push(Step::PickUp { item: item.clone() });
        self.carried.push(item);
    }

    /// Fetches a list of items, each with its source, or one source for all when only the last
    /// names one ("the medicine and the bandage from the box"), or all at the place just flown
    /// to.
    fn fetch_list(&mut self, np: &[String]) {
        let parts: Vec<(Vec<String>, Option<Vec<String>>)> = list(np)
            .into_iter()
            .map(|part| match split_at(&part, SOURCES) {
                Some((item, src)) if !item.is_empty() && !src.is_empty() => (item, Some(src)),
                _ => (part, None),
            })
            .collect();
        let shared = parts.len() > 1
            && parts[..parts.len() - 1].iter().all(|p| p.1.is_none())
            && parts[parts.len() - 1].1.is_some();
        let here = matches!(
            self.steps.last(),
            Some(Step::Navigate { target }) if target.item.is_none()
        );
        if shared || (here && parts.iter().all(|p| p.1.is_none()) && parts.len() > 1) {
            // One place for every item: fly there once, pick up each.
            let src = parts[parts.len() - 1].1.clone();
            self.fetch(&parts[0].0, src.as_deref());
            for (item, _) in &parts[1..] {
                let item = item_name(item);
                self.steps.push(Step::PickUp { item: item.clone() });
                self.carried.push(item);
            }
            return;
        }
        for (item, src) in parts {
            self.fetch(&item, src.as_deref());
        }
    }

    /// Delivers `items` (or whatever is carried, for a pronoun) to `dest`.
    fn deliver(&mut self, items_np: &[String], dest: &[String]) {
        // "hand it over to", "give them back to": the particle goes with the verb.
        let mut items_np = items_np;
        while items_np
            .last()
            .is_some_and(|w| PARTICLES.contains(&w.as_str()) || w == "back")
        {
            items_np = &items_np[..items_np.len() - 1];
        }
        let items: Vec<String> = if is_pronoun(items_np) {
            std::mem::take(&mut self.carried)
        } else {
            let mut out = Vec::new();
            for part in list(items_np) {
                let (np, src) = match split_at(&part, SOURCES) {
                    Some((np, src)) if !np.is_empty() => (np, Some(src)),
                    _ => (part.clone(), None),
                };
                let item = item_name(&np);
                if !self.carried.contains(&item) {
                    // "take the medicine to the person": fetch it first.
                    self.fetch(&np, src.as_deref());
                }
                self.carried.retain(|c| *c != item);
                out.push(item);
            }
            out
        };
        for target in list(dest) {
            if matches!(
                join(&target).as_str(),
                "me" | "us" | "here" | "to me" | "to us"
            ) {
                // "bring it to me": the operator stands where the robot started, so a
                // delivery to the speaker is a return, as "bring it back here" is.
                self.steps.push(Step::ReturnToStart);
            } else {
                self.navigate(description(&target), None);
            }
        }
        self.steps.push(Step::DropOff { items });
    }

    /// A delivery with no place ("drop it off", "leave them there", "hand it over"): what is
    /// carried is dropped off at the target just flown to; `false` when nothing is carried or
    /// the robot has flown nowhere yet.
    fn drop_here(&mut self, obj: &[String]) -> bool {
        let mut np = obj;
        while np.last().is_some_and(|w| {
            PARTICLES.contains(&w.as_str()) || matches!(w.as_str(), "there" | "back" | "again")
        }) {
            np = &np[..np.len() - 1];
        }
        let at_target = matches!(self.steps.last(), Some(Step::Navigate { .. }));
        if !is_pronoun(np) || np.is_empty() || self.carried.is_empty() || !at_target {
            return false;
        }
        let items = std::mem::take(&mut self.carried);
        self.steps.push(Step::DropOff { items });
        true
    }

    /// Where a double object splits ("the person | the medicine"): the first noun phrase names
    /// a map object and the rest does not. The first object of a double object is a bare noun
    /// phrase (determiner, modifiers, head): once a preposition, a relative word or a
    /// superlative's "nearest" has been said ("take the radio from the van nearest the
    /// table"), the words are one object with its modifiers, not two objects.
    fn double_object(&self, obj: &[String]) -> Option<usize> {
        const MODIFYING: &[&str] = &[
            "from", "of", "to", "on", "in", "at", "near", "by", "between", "with", "behind",
            "beside", "next", "that", "which", "who", "is", "are", "nearest", "closest",
            "farthest", "furthest", "not", "except", "than", "front", "past", "beyond",
        ];
        (2..obj.len()).find(|&k| {
            !obj[..k].iter().any(|w| MODIFYING.contains(&w.as_str()))
                && names_map_object(&obj[..k], self.scene)
                && !names_map_object(&obj[k..k + 1], self.scene)
                && matches!(
                    obj[k].as_str(),
                    "the" | "a" | "an" | "some" | "this" | "that"
                )
        })
    }

    /// "hover (over X) (for N seconds)", "land (next to X)": fly there first when a place is
    /// named; "it", "there" and "here" are where the robot already is.
    fn hover_or_land(&mut self, verb: &str, rest: &[String]) -> bool {
        let mut rest: Vec<String> = rest.to_vec();
        let seconds = duration::find(&rest).map(|(a, b, t)| {
            rest.drain(a..b);
            t
        });
        let mut place: &[String] = &rest;
        let onto = [&["on", "top", "of"][..], &["onto"], &["on"], &["upon"]];
        if let Some(p) = onto
            .iter()
            .find(|p| LAND.contains(&verb) && starts(place, 0, p))
        {
            // "land on the left of the chef" is a side of it, not on top of it.
            let side = ["left", "right", "far", "other", "near"];
            let np = &place[p.len()..];
            let on_a_side = np.iter().take(2).any(|w| side.contains(&w.as_str()));
            match self.no_landing_on(np).filter(|_| !on_a_side) {
                Some(NoLanding::Living) => {
                    self.refused = Some(format!(
                        "\"{verb} {}\" would put the robot on a person or an animal; say where beside it to land",
                        join(place)
                    ));
                    return true;
                }
                // Too tall to land on: the robot lands beside it, which is not what was said,
                // so the plan is read back first.
                Some(NoLanding::Tall) => self.guesses.push(format!(
                    "\"{verb} {}\" → beside it (too tall to land on)",
                    join(place)
                )),
                None => {}
            }
        }
        for p in HOVER_PLACES {
            if starts(place, 0, p) {
                place = &place[p.len()..];
                break;
            }
        }
        let waiting = [
            "a",
            "moment",
            "minute",
            "second",
            "bit",
            "while",
            "me",
            "us",
            "now",
            "it",
            "them",
            "there",
            "here",
            "position",
            "place",
            "in",
            "that",
            "spot",
            "the",
            "same",
            "him",
            "her",
            "still",
            "steady",
            "put",
            "around",
            // "hover like 10 secs", "about a minute": the duration's hedges.
            "like",
            "about",
            "roughly",
            "approximately",
            "or",
            "so",
        ];
        if !place.is_empty()
            && !place
                .iter()
                .all(|w| waiting.contains(&w.as_str()) || w.chars().all(|c| c.is_ascii_digit()))
        {
            self.navigate(description(place), None);
        }
        self.steps.push(if LAND.contains(&verb) {
            Step::Land
        } else {
            Step::Hover { seconds }
        });
        true
    }

    /// A clause that is only a duration ("…, not the yellow one, for ten seconds", "hover
    /// there — about a minute") times the hover just read, when that hover has no duration yet;
    /// `true` when it did.
    fn timed_hover(&mut self, c: &[String]) -> bool {
        let Some(Step::Hover { seconds: None }) = self.steps.last() else {
            return false;
        };
        let Some((a, b, t)) = duration::find(c) else {
            return false;
        };
        let around = |ws: &[String]| {
            ws.iter()
                .all(|w| matches!(w.as_str(), "and" | "then" | "please" | "just" | "only"))
        };
        if !(around(&c[..a]) && around(&c[b..])) {
            return false;
        }
        self.steps.pop();
        self.steps.push(Step::Hover { seconds: Some(t) });
        true
    }

    /// "fly through the manager", "go into the dog": a flight into a person or an animal,
    /// never a flight to them, is refused (`true` when it was).
    fn flies_into_the_living(&mut self, c: &[String]) -> bool {
        let into = c.len() > 2
            && GO.contains(&c[0].as_str())
            && matches!(c[1].as_str(), "through" | "thru" | "into");
        if into && self.no_landing_on(&c[2..]) == Some(NoLanding::Living) {
            self.refused = Some(format!(
                "\"{}\" would fly the robot into a person or an animal",
                join(c)
            ));
        }
        self.refused.is_some()
    }

    /// The objects of the map the head noun phrase of `np` names (the words before its first
    /// relation or posture word: "the worker on the dock" names the workers, not the dock).
    fn head_objects(&self, np: &[String]) -> Vec<&coplan_core::Object> {
        const BREAKS: &[&str] = &[
            "on", "onto", "next", "near", "by", "beside", "behind", "in", "at", "lying",
            "standing", "sitting", "that", "who", "which", "with", "left", "right", "between",
            "from", "close", "under", "over", "above", "below", "against", "opposite", "across",
            "nearest", "closest", "farthest", "furthest", "past", "beyond", "inside", "outside",
        ];
        let k = np
            .iter()
            .position(|w| BREAKS.contains(&w.as_str()))
            .unwrap_or(np.len());
        let head = &np[..k];
        self.scene
            .objects
            .iter()
            .filter(|o| names_map_object(head, &single(self.scene, o)))
            .collect()
    }

    /// Why the robot may not come down on what `np` names, if it may not: every object its head
    /// names is a person or an animal (the robot would land on it), or too tall to land on (its
    /// top is above the flight height; an unknown kind counts as tall, so an "intern" or a
    /// "pigeon" of unknown height is never landed on).
    fn no_landing_on(&self, np: &[String]) -> Option<NoLanding> {
        // "fly to the cow and land on it": a pronoun is the target just flown to.
        let pronoun = matches!(
            join(np).as_str(),
            "it" | "him" | "her" | "them" | "that" | "this" | "that one" | "this one"
        );
        let antecedent: Vec<String> = match self.steps.iter().rev().find_map(|s| match s {
            Step::Navigate { target } if pronoun => Some(target.text.clone()),
            _ => None,
        }) {
            Some(text) => text.split_whitespace().map(str::to_string).collect(),
            None => np.to_vec(),
        };
        let named = self.head_objects(&antecedent);
        if named.is_empty() {
            return None;
        }
        if named
            .iter()
            .all(|o| coplan_core::lexicon::is_living(&o.label))
        {
            return Some(NoLanding::Living);
        }
        let beside = |o: &&coplan_core::Object| {
            coplan_core::approach::approach(self.scene, o)
                == coplan_core::approach::Approach::Beside
        };
        named.iter().all(beside).then_some(NoLanding::Tall)
    }

    /// "the tarp is probably fine", "the door is locked": a state said of a map object is a
    /// route fact, not a step; a passable one is indirect, read back before it is relied on.
    fn stated_state(&mut self, c: &[String]) -> bool {
        const PASSABLE: &[&str] = &[
            "fine", "ok", "okay", "safe", "passable", "clear", "open", "harmless", "flimsy",
        ];
        const BLOCKED: &[&str] = &[
            "closed",
            "locked",
            "bolted",
            "blocked",
            "shut",
            "dangerous",
            "unsafe",
            "solid",
            "sealed",
            "jammed",
            "impassable",
        ];
        if let Some(passable) = self.last_state {
            // "the curtain is fine, the tarp too", "… and so is the steam": the same state.
            if let Some(np) = same_state_again(c) {
                if names_map_object(np, self.scene) {
                    self.state_fact(np, passable);
                    return true;
                }
            }
        }
        // "tarp's fine" is "tarp is fine"; "tarp ok", "vines fine" leave the verb out.
        let mut c: Vec<String> = c.to_vec();
        if let Some(k) = c.iter().position(|w| w.ends_with("'s") && w.len() > 2) {
            let w = c[k].trim_end_matches("'s").to_string();
            c.splice(k..=k, [w, "is".to_string()]);
        }
        let is = match c.iter().position(|w| w == "is" || w == "are") {
            Some(is) => is,
            None if c.len() >= 2 && !c.iter().any(|w| w == "not") => {
                c.insert(c.len() - 1, "is".to_string());
                c.len() - 2
            }
            None => return false,
        };
        let (np, rest) = (&c[..is], &c[is + 1..]);
        let Some(state) = rest.last().map(String::as_str) else {
            return false;
        };
        let hedges = [
            "probably",
            "definitely",
            "totally",
            "surely",
            "likely",
            "really",
            "all",
        ];
        let between_ok = rest[..rest.len() - 1]
            .iter()
            .all(|w| hedges.contains(&w.as_str()) || w == "not");
        let known = PASSABLE.contains(&state) || BLOCKED.contains(&state);
        // The subject is a plain noun phrase ("the blue tarp"), not a clause ("go … if it").
        let phrase = !np.is_empty()
            && np.len() <= 5
            && !np.iter().any(|w| {
                is_verb(w) || ["if", "to", "through", "when", "it", "unless"].contains(&w.as_str())
            });
        if !phrase || !between_ok || !known || !names_map_object(np, self.scene) {
            return false;
        }
        let negated = rest.iter().any(|w| w == "not");
        let passable = PASSABLE.contains(&state) != negated;
        self.last_state = Some(passable);
        self.state_fact(np, passable);
        true
    }

    /// A state said of `np`: a route fact, indirect when passable (read back first).
    fn state_fact(&mut self, np: &[String], passable: bool) {
        self.route.push(RouteConstraint {
            description: description(np),
            passable,
            indirect: passable,
        });
    }

    /// [`Reader::clause`], leaving nothing behind when the clause does not read (a clause may
    /// have written some of its parts before failing).
    fn clause_or_nothing(&mut self, c: &[String]) -> bool {
        let before = (self.steps.len(), self.route.len(), self.carried.len());
        let guessed = self.guesses.len();
        if self.clause(c) {
            return true;
        }
        self.steps.truncate(before.0);
        self.route.truncate(before.1);
        self.carried.truncate(before.2);
        self.guesses.truncate(guessed);
        false
    }

    /// "so what I need you to do is fly to the nurse", "ok so like go to the cart", "I guess
    /// go to the nurse": a lead-in that gives no order, then a clause that reads. Only two
    /// kinds: a pseudo-cleft ("what I need (you to do) is …", "what I want is for you to …")
    /// or discourse words and hedges; never a question or a suggestion ("is it ok to …", "can
    /// we …", "you could …"), which are refused. The lead-in is left out; one that hedges has
    /// the plan read back, and any route word after a lead-in is read back too.
    fn after_lead_in(&mut self, c: &[String]) -> bool {
        const FILLER: &[&str] = &[
            "so",
            "ok",
            "okay",
            "well",
            "um",
            "uh",
            "er",
            "erm",
            "hmm",
            "right",
            "alright",
            "now",
            "like",
            "yeah",
            "basically",
            "honestly",
            "actually",
            "just",
            "then",
        ];
        const HEDGE: &[&str] = &["maybe", "perhaps", "i", "guess", "think", "suppose"];
        const CLEFT: &[&str] = &[
            "what", "i", "we", "need", "want", "you", "to", "do", "is", "for", "would", "like",
        ];
        let Some(j) = (1..c.len()).find(|&j| is_verb(&c[j]) && c[j] != "then") else {
            return false;
        };
        let lead: Vec<&str> = c[..j].iter().map(String::as_str).collect();
        let start = lead
            .iter()
            .position(|w| !FILLER.contains(w))
            .unwrap_or(lead.len());
        let rest = &lead[start..];
        let cleft = rest.first() == Some(&"what")
            && rest.last() == Some(&"is")
            && rest.iter().all(|w| CLEFT.contains(w))
            || (rest.len() >= 4
                && rest[0] == "what"
                && rest.ends_with(&["is", "for", "you", "to"])
                && rest.iter().all(|w| CLEFT.contains(w)));
        let hedged = !rest.is_empty() && rest.iter().all(|w| HEDGE.contains(w));
        if !(rest.is_empty() || cleft || hedged) {
            return false;
        }
        let routes = self.route.len();
        if !self.clause_or_nothing(&c[j..]) {
            return false;
        }
        for r in &mut self.route[routes..] {
            r.indirect = true;
        }
        if hedged {
            self.guesses.push(format!("left out \"{}\"", join(&c[..j])));
        }
        true
    }

    /// "go to the gardener, the net too" with no state before it: read as what the clause says
    /// without the "too", a guess (another flight, or a word about the net).
    fn too(&mut self, c: &[String]) -> bool {
        self.guesses
            .push(format!("\"{} too\" read as another step", join(c)));
        self.clause(c)
    }

    /// What is still carried at the end is brought to the speaker ("bring me the kit", "bring
    /// the kit from the table"), only when nothing was said after the pick-up ("bring the kit
    /// from the table and land" lands there).
    fn bring_to_speaker(&mut self) {
        let back_already = matches!(self.steps.last(), Some(Step::ReturnToStart));
        let last_pick_up = matches!(self.steps.last(), Some(Step::PickUp { .. }));
        if self.for_speaker && !self.carried.is_empty() && !back_already && last_pick_up {
            self.steps.push(Step::ReturnToStart);
            let items = std::mem::take(&mut self.carried);
            self.steps.push(Step::DropOff { items });
        }
    }

    /// "…, never mind": the instruction taken back with nothing instead is refused.
    fn taken_back(&mut self, c: &[String]) -> bool {
        let back = c.iter().any(|w| w == super::discourse::TAKEN_BACK);
        if back {
            self.refused = Some(
                "the instruction was taken back (\"never mind\", \"scratch that\") with nothing said instead"
                    .into(),
            );
        }
        back
    }

    /// One clause; `false` when it is not understood.
    fn clause(&mut self, c: &[String]) -> bool {
        if self.taken_back(c) || self.flies_into_the_living(c) || self.stated_state(c) {
            return true;
        }
        if let Some(c) = c.strip_suffix(&[SAME.to_string()]) {
            return self.too(c);
        }
        let joined = join(c);
        if COURTESY.contains(&joined.as_str()) {
            return true;
        }
        // "when you get there, hover": reaching the place just flown to adds no step (the
        // temporal clause's "when you" has gone with `clauses`).
        let arrive = matches!(
            c.first().map(String::as_str),
            Some("get" | "arrive" | "reach" | "are")
        );
        if arrive
            && c.len() == 2
            && matches!(c[1].as_str(), "there" | "here")
            && matches!(self.steps.last(), Some(Step::Navigate { .. }))
        {
            return true;
        }
        if let Some(dest) = back_to_object(c, self.scene) {
            // "then back to the barrel": a place named before, not the start.
            let mut go = vec!["go".to_string(), "to".to_string()];
            go.extend(dest);
            return self.clause(&go);
        }
        if let Some(at) = fetch_then_back(c, self.scene) {
            // "bring the parcel from the truck back to base": the fetch, then the return.
            return self.clause(&c[..at]) && self.clause(&c[at..]);
        }
        if returns(c) || carried_back(c, self.scene) {
            // "fly to the toolbox and bring it back": with nothing carried yet, "it" is the
            // object just flown to, picked up before the return.
            if carried_back(c, self.scene) && self.carried.is_empty() && !self.pick_up_here() {
                return false;
            }
            self.steps.push(Step::ReturnToStart);
            return true;
        }
        let mut c = route_phrases(c, &mut self.route);
        if c.is_empty() {
            return true;
        }
        // "then to the black box", "go around the net to the person": the verb is "go".
        if c[0] == "to" || (c[0] == "over" && c.get(1).is_some_and(|w| w == "to")) {
            c.insert(0, "go".to_string());
        }
        // "fly to the blue box, then the black box": a bare noun phrase after a go continues it.
        if !is_verb(&c[0]) && self.last_go && opens_noun_phrase(&c[0], self.scene) {
            c.insert(0, "go".to_string());
        }
        // "The white crate.", "the drum left of the truck, fly there": an instruction that
        // opens with a noun phrase naming a map object, and no verb, is elliptical for a go
        // (the operator answers "where to?"); a later "go there" is the same place.
        if matches!(c[0].as_str(), "the" | "a" | "an")
            && self.steps.is_empty()
            && !c.iter().any(|w| is_verb(w))
            && names_map_object(&c, self.scene)
        {
            c.splice(0..0, ["go".to_string(), "to".to_string()]);
        }
        // "get to the person", "make it to the person": a go.
        if (c[0] == "get" || c[0] == "make") && c.get(1).is_some_and(|w| w == "to") {
            c[0] = "go".to_string();
        }
        let verb = c[0].as_str();
        self.last_go = GO.contains(&verb);
        if HOVER.contains(&verb) || LAND.contains(&verb) {
            return self.hover_or_land(verb, &c[1..]);
        }
        let mut rest: &[String] = &c[1..];
        while rest.first().is_some_and(|w| {
            PARTICLES.contains(&w.as_str()) && !(verb == "look" && w == "at" && rest.len() == 1)
        }) {
            rest = &rest[1..];
        }
        // "move the net two metres to the left": "move" with a direct object displaces the
        // object, which the robot cannot do; it is a go only towards a place ("move to …").
        if verb == "move"
            && rest.first().is_some_and(|w| {
                matches!(
                    w.as_str(),
                    "the" | "a" | "an" | "this" | "that" | "these" | "those" | "it" | "them"
                ) || names_map_object(&rest[..1], self.scene)
            })
        {
            return false;
        }
        if GO.contains(&verb) || verb == "return" {
            return self.go(rest);
        }
        self.carry(verb, rest)
    }

    /// A go: every destination of the list, a target that holds an item ("the box with the
    /// medicine"); only a route phrase ("go around the net") is a constraint, not a step.
    fn go(&mut self, rest: &[String]) -> bool {
        let mut dest: &[String] = rest;
        // "fly straight to the tower", "head directly over to the van", "fly carefully to
        // the tower": the manner goes, the place stays.
        while dest.first().is_some_and(|w| {
            matches!(
                w.as_str(),
                "straight" | "directly" | "right" | "on" | "fast"
            ) || (w.len() > 4 && w.ends_with("ly") && !names_map_object(&dest[..1], self.scene))
        }) {
            dest = &dest[1..];
        }
        while dest
            .first()
            .is_some_and(|w| PARTICLES.contains(&w.as_str()))
            && dest.get(1).is_some_and(|w| w == "to")
        {
            dest = &dest[1..];
        }
        if dest
            .first()
            .is_some_and(|w| matches!(w.as_str(), "into" | "onto"))
        {
            // "fly into the guard": a collision, not a destination.
            return false;
        }
        for p in [
            &["over", "to"][..],
            &["up", "to"],
            &["to"],
            &["towards"],
            &["toward"],
            &["at"],
            &["for"],
            &["above"],
            &["over"],
        ] {
            if starts(dest, 0, p) {
                dest = &dest[p.len()..];
                break;
            }
        }
        if dest.is_empty() {
            return !self.route.is_empty();
        }
        let holds: &[&[&str]] = &[
            &["with"],
            &["containing"],
            &["that", "has"],
            &["that", "holds"],
        ];
        for t in list(dest) {
            match split_at(&t, holds) {
                Some((place, item))
                    if !place.is_empty()
                        && !item.is_empty()
                        && !names_map_object(&item, self.scene) =>
                {
                    self.navigate(description(&place), Some(item_name(&item)))
                }
                _ => self.navigate(description(&t), None),
            }
        }
        true
    }

    /// A fetch or a delivery: "ITEMS (from SOURCE) (to DESTINATION)", a double object ("give
    /// the person the medicine"), a list of items.
    fn carry(&mut self, verb: &str, rest: &[String]) -> bool {
        let fetch = FETCH.contains(&verb);
        let deliver = DELIVER.contains(&verb);
        if !fetch && !deliver {
            return false;
        }
        // "get me the medicine", "bring us the kit".
        let mut obj: Vec<String> = rest.to_vec();
        if obj.first().is_some_and(|w| w == "me" || w == "us") {
            obj.remove(0);
            // "bring me the kit": for the speaker, who stands where the robot started; what
            // is still carried at the end is brought back there.
            self.for_speaker = true;
        }
        if obj.is_empty() {
            return false;
        }
        // "bring the kit from the truck": with no place to take it to, it is brought to the
        // speaker, where the robot started. ("Fetch" and "retrieve" are read as the pick-up
        // alone, as the generated corpus's own semantics reads them: docs/dialogue.md.)
        if verb == "bring" {
            self.for_speaker = true;
        }
        if fetch && matches!(obj[0].as_str(), "him" | "her") {
            // "bring him back": a person is not carried.
            return false;
        }
        if fetch {
            // "pick it up", "grab them off": the particle goes with the verb.
            while obj.len() > 1 && obj.last().is_some_and(|w| PARTICLES.contains(&w.as_str())) {
                obj.pop();
            }
            if matches!(
                join(&obj).as_str(),
                "it" | "them" | "this" | "that" | "those"
            ) {
                return self.pick_up_here();
            }
        }
        match split_to(&obj) {
            // Per-item sources go with the items ("the water from the box to the person").
            Some((items, dest)) if !dest.is_empty() => self.deliver(&items, &dest),
            // "give the person the medicine": a double object with a map object first.
            _ if ["give", "hand", "bring", "take"].contains(&verb)
                && self.double_object(&obj).is_some() =>
            {
                let k = self.double_object(&obj).expect("checked");
                let (dest, items) = obj.split_at(k);
                self.deliver(items, dest);
            }
            // "drop it off at the tower", "leave the kit with the guard", "put it next to
            // the van": a delivery to the place after the preposition.
            _ if deliver
                && split_at(&obj, DROP_PLACES)
                    .is_some_and(|(i, d)| !i.is_empty() && !d.is_empty()) =>
            {
                let (items, dest) = split_at(&obj, DROP_PLACES).expect("checked");
                self.deliver(&items, &dest);
            }
            // "fly to the guard and drop it off": delivered where the robot is.
            _ if deliver && self.drop_here(&obj) => {}
            _ if deliver || is_pronoun(&obj) => return false,
            _ => self.fetch_list(&obj),
        }
        true
    }
}

/// Where a delivery is dropped: the words before the place ("leave it at the tower").
const DROP_PLACES: &[&[&str]] = &[
    &["next", "to"],
    &["close", "to"],
    &["on", "top", "of"],
    &["beside"],
    &["near"],
    &["by"],
    &["at"],
    &["onto"],
    &["on"],
    &["inside"],
    &["into"],
    &["in"],
    &["with"],
];

/// Where a hover or a landing is: the words before the place.
const HOVER_PLACES: &[&[&str]] = &[
    &["on", "top", "of"],
    &["next", "to"],
    &["close", "to"],
    &["down", "at"],
    &["down", "next", "to"],
    &["down", "near"],
    &["down", "by"],
    &["down"],
    &["over"],
    &["above"],
    &["at"],
    &["by"],
    &["near"],
    &["beside"],
    &["on"],
    &["in", "place"],
    &["here"],
    &["there"],
    &["for"],
];

/// Phrases that return to the start.
const RETURNING: &[&str] = &[
    "initial position",
    "starting position",
    "start position",
    "starting point",
    "back to start",
    "back to the start",
    "back to base",
    "return home",
    "go home",
    "come back",
    "fly back",
    "go back",
    "head back",
    "get back",
    "return to base",
    "return to the start",
    "return to start",
    "where you started",
    "launch point",
    "home base",
    "head home",
    "fly home",
    "come home",
    "back home",
    "get home",
    "go back home",
    "where you took off",
    "where you started from",
    "where you came from",
    "take off point",
    "takeoff point",
    "take-off point",
    "launch pad",
    "launch site",
    "back to me",
    "back here",
    "return to me",
    "home position",
    "origin",
    "where you began",
    "landing pad",
    "start location",
    "starting location",
    "original position",
    "original location",
    "initial location",
    "home point",
    "takeoff position",
    "take-off position",
    "launch position",
    "launch location",
];

/// Whether a clause returns to the start ("return the medicine to the person" is a delivery).
fn returns(c: &[String]) -> bool {
    // "come straight back", "fly right back home": the stress goes.
    let plain: Vec<&str> = c
        .iter()
        .map(String::as_str)
        .filter(|w| {
            !matches!(
                *w,
                "straight" | "right" | "directly" | "immediately" | "again"
            )
        })
        .collect();
    if matches!(
        plain[..],
        ["back"]
            | ["and", "back"]
            | ["then", "back"]
            | ["back", "home"]
            | ["home"]
            | ["to", "base"]
            | ["base"]
            | ["to", "the", "start"]
    ) {
        return true;
    }
    let joined = plain.join(" ");
    let joined = joined.as_str();
    // "the spot you started at", "the place you took off from": a place described by the
    // robot's own starting is the start, whatever noun names it.
    let said_start = plain.windows(2).any(|w| {
        w[0] == "you"
            && matches!(
                w[1],
                "start" | "started" | "begin" | "began" | "launch" | "launched" | "took" | "take"
            )
    });
    let returning = said_start
        || RETURNING
            .iter()
            .any(|p| coplan_core::lexicon::has_phrase(joined, p));
    // "hover a bit and come back" read as one clause would lose the hover: a clause with an
    // action of its own is not only a return.
    let k = c
        .iter()
        .position(|w| matches!(w.as_str(), "back" | "home" | "return" | "start" | "base"))
        .unwrap_or(c.len());
    let other_action = c[..k].iter().any(|w| {
        HOVER.contains(&w.as_str()) || LAND.contains(&w.as_str()) || FETCH.contains(&w.as_str())
    });
    // "don't come back", "no need to come back", "never return": a return refused is no return
    // (the clause is then not understood, and the instruction refused).
    let negated = c[..k]
        .iter()
        .any(|w| matches!(w.as_str(), "not" | "never" | "no" | "without"));
    // "then back to it", "go back there": back to a place named before, not the start.
    let to_a_place = c[k..]
        .iter()
        .any(|w| matches!(w.as_str(), "it" | "that" | "there" | "them" | "him" | "her"));
    if negated || to_a_place {
        return false;
    }
    let returning = returning && !other_action;
    let starts_so =
        returning || c[0] == "return" || (c[0] == "back" && c.get(1).is_some_and(|w| w == "to"));
    starts_so && !(c[0] == "return" && c.iter().any(|w| w == "to") && !returning && c.len() > 3)
}

/// "bring it back", "take them back home", "carry it straight back": a carry verb, a pronoun
/// for what is carried and a return, with no place of its own, is the return ("bring it back
/// here" as well); before, "it back" was read as an item to fetch.
fn carried_back(c: &[String], scene: &Scene) -> bool {
    let carry = ["bring", "take", "carry", "fly", "get"];
    c.len() >= 3
        && carry.contains(&c[0].as_str())
        && is_pronoun(&c[1..2])
        && c[1] != "there"
        && returns(&c[2..])
        // "bring it back to the guard" is a delivery to the guard, not the return.
        && back_to_object(&c[2..], scene).is_none()
        && !names_map_object(&c[2..], scene)
}

/// "bring ITEMS from SOURCE back (to base | here | home …)": where the return begins, after a
/// fetch with its source; `None` for any other clause.
fn fetch_then_back(c: &[String], scene: &Scene) -> Option<usize> {
    if !FETCH.contains(&c.first()?.as_str()) {
        return None;
    }
    // "bring the red ball back to me": with no source, what is fetched comes before "back",
    // and names an object of the map.
    let said_from = c.iter().position(|w| w == "from");
    let from = said_from.unwrap_or(0);
    let back = c[from..].iter().position(|w| w == "back")? + from;
    let fetched = &c[from + 1..back];
    let named = said_from.is_some() || names_map_object(fetched, scene);
    (back > from + 1 && named && returns(&c[back..])).then_some(back)
}

/// "(go | fly | head | come) back to X", "return to X", "then back to X" where X is an object
/// of the map (not the start): the words of X.
fn back_to_object(c: &[String], scene: &Scene) -> Option<Vec<String>> {
    let i = c
        .windows(2)
        .position(|w| (w[0] == "back" || w[0] == "return") && w[1] == "to")?;
    let lead = [
        "go", "fly", "head", "come", "get", "then", "and", "return", "move", "now",
    ];
    if !c[..i].iter().all(|w| lead.contains(&w.as_str())) {
        return None;
    }
    let tail = &c[i + 2..];
    let home = [
        "start", "base", "home", "position", "point", "where", "launch", "initial", "starting",
        "me", "here", "us",
    ];
    // "back to the green one": a place named before, by what told it apart.
    let one = tail.last().is_some_and(|w| w == "one") && tail.len() > 1;
    (!tail.is_empty()
        && (names_map_object(tail, scene) || one)
        && !tail.iter().any(|w| home.contains(&w.as_str())))
    .then(|| tail.to_vec())
}

/// Clauses that only introduce a place ("there's a drum behind the truck", "you see the
/// truck?", "do you see the van") carry no step: the place they introduce is what the next
/// clause's "it" stands for ("…, can you go to it?", "go to the drum behind it"), and, once
/// introduced, it is definite ("a drum" becomes "the drum"). A clause that introduces nothing
/// the map has stays as it is.
fn introductions(cs: Vec<Vec<String>>, scene: &Scene) -> Vec<Vec<String>> {
    let mut out: Vec<Vec<String>> = Vec::new();
    // The place introduced, and the clause that introduced it (kept if nothing takes it up).
    let mut introduced: Option<(Vec<String>, Vec<String>)> = None;
    for c in cs {
        let lead = [
            &["there", "is"][..],
            &["there", "are"],
            &["there", "was"],
            &["do", "you", "see"],
            &["can", "you", "see"],
            &["you", "see"],
            &["see"],
        ]
        .into_iter()
        .find(|p| c.len() > p.len() && starts(&c, 0, p));
        if let Some(p) = lead {
            let mut np = c[p.len()..].to_vec();
            if matches!(np[0].as_str(), "a" | "an") {
                np[0] = "the".to_string();
            }
            if names_map_object(&np, scene) {
                out.extend(introduced.take().map(|(_, said)| said));
                introduced = Some((np, c));
                continue;
            }
        }
        if let Some(said) = predicate_of_last(&c, out.is_empty()) {
            // "fly to the tank, it's right of the tractor": said of the target just named.
            out.push(said);
            continue;
        }
        match introduced.take() {
            Some((np, _)) if c.iter().any(|w| w == "it") => {
                let at = c.iter().position(|w| w == "it").unwrap_or(0);
                let mut with = c[..at].to_vec();
                with.extend(np);
                with.extend_from_slice(&c[at + 1..]);
                out.push(with);
            }
            other => {
                // Taken up by nothing: the clause stays, to be read (or refused) as before.
                out.extend(other.map(|(_, said)| said));
                out.push(c);
            }
        }
    }
    out.extend(introduced.map(|(_, said)| said));
    out
}

/// "…, it's to the right of the tractor", "…, it is the red one": a clause "it is" + a
/// relation, a side or a colour, after a clause that named a place, says where or what that
/// place is: a relative clause of it ("that is to the right of the tractor"), read as a
/// narrowing of the target just named. `None` for any other clause, or with nothing before.
fn predicate_of_last(c: &[String], first: bool) -> Option<Vec<String>> {
    if first || !starts(c, 0, &["it", "is"]) {
        return None;
    }
    let next = c.get(2)?.as_str();
    let predicative = matches!(
        next,
        "to" | "on"
            | "left"
            | "right"
            | "behind"
            | "in"
            | "next"
            | "near"
            | "by"
            | "beside"
            | "between"
            | "past"
            | "beyond"
            | "north"
            | "south"
            | "east"
            | "west"
            | "the"
            | "closest"
            | "nearest"
            | "farthest"
            | "furthest"
            | "just"
            | "directly"
    ) || coplan_core::lexicon::canonical_colour(next).is_some();
    if !predicative {
        return None;
    }
    let mut out = vec!["that".to_string(), "is".to_string()];
    out.extend_from_slice(&c[2..]);
    Some(out)
}

/// "it doesn't matter which one", "I don't care which", "any of them will do", "whichever
/// you like", "your call": a clause that leaves the choice among the target's matches to the
/// robot. It names no object and gives no other order.
fn indifferent(c: &[String], scene: &Scene) -> bool {
    let has = |w: &str| c.iter().any(|x| x == w);
    let negated = has("not") || has("no") || has("never");
    let caring = [
        "matter", "matters", "care", "mind", "fussy", "picky", "bothered",
    ]
    .iter()
    .any(|w| has(w));
    // The words such a clause is made of, beyond its negated "matter" or "care".
    const FREE: &[&str] = &[
        "it",
        "i",
        "we",
        "you",
        "does",
        "do",
        "not",
        "no",
        "never",
        "really",
        "much",
        "which",
        "what",
        "one",
        "ones",
        "of",
        "them",
        "those",
        "is",
        "are",
        "will",
        "would",
        "works",
        "fine",
        "ok",
        "okay",
        "good",
        "like",
        "want",
        "prefer",
        "choose",
        "pick",
        "decide",
        "your",
        "choice",
        "call",
        "up",
        "to",
        "whichever",
        "whatever",
        "any",
        "either",
        "just",
        "matter",
        "matters",
        "care",
        "mind",
        "fussy",
        "picky",
        "bothered",
        "am",
        "all",
        "same",
        "me",
        "for",
        "the",
    ];
    let only_free = c.iter().all(|w| FREE.contains(&w.as_str()));
    let opens_free = matches!(
        c.first().map(String::as_str),
        Some("any" | "whichever" | "whatever" | "either" | "your" | "up")
    );
    let choice = [
        "choice", "call", "choose", "pick", "decide", "like", "want", "prefer",
    ]
    .iter()
    .any(|w| has(w));
    only_free
        && c.len() <= 8
        && !names_map_object(c, scene)
        && ((negated && caring) || (opens_free && (choice || c.len() <= 4)))
}

/// Parses an instruction into a prototype, or says what it understood.
pub fn parse_instruction(instruction: &str, scene: &Scene) -> Result<Prototype, DialogueError> {
    if instruction.trim().is_empty() {
        return Err(DialogueError::EmptyInstruction);
    }
    let (toks, mut guesses) = tokens(instruction, scene);
    let mut r = Reader {
        scene,
        steps: Vec::new(),
        carried: Vec::new(),
        route: Vec::new(),
        last_go: false,
        last_state: None,
        refused: None,
        for_speaker: false,
        guesses: Vec::new(),
    };
    let mut narrowed = false;
    let all = introductions(clauses(&toks, scene), scene);
    for (k, c) in all.clone().into_iter().enumerate() {
        // "hover over A, then, for ten seconds, hover over B": a duration before a hover is
        // that hover's, never the one before.
        let hover_next = all
            .get(k + 1)
            .and_then(|n| n.iter().find(|w| !matches!(w.as_str(), "then" | "and")))
            .is_some_and(|w| HOVER.contains(&w.as_str()));
        if indifferent(&c, scene) && r.leave_choice() {
            continue;
        }
        // "the barrel, not the blue one, the other one": the appositive after an exclusion
        // says again what the exclusion left.
        let restates = matches!(
            join(&c).as_str(),
            "the other one" | "the other" | "the other ones" | "that other one"
        );
        if std::mem::replace(&mut narrowed, is_narrowing(&c)) && (restates || r.restated(&c)) {
            continue;
        }
        if is_narrowing(&c) {
            // "…, not the yellow one, …": narrows the target just named.
            if let Some(Step::Navigate { target }) = r
                .steps
                .iter_mut()
                .rev()
                .find(|s| matches!(s, Step::Navigate { .. }))
            {
                target.text = format!("{} {}", target.text, join(&c));
                continue;
            }
            return Err(not_understood(&r.steps, &join(&c)));
        }
        if !hover_next && r.timed_hover(&c) {
            continue;
        }
        if !r.clause_or_nothing(&c) && !r.after_lead_in(&c) {
            if is_remark(&c, scene) {
                // A remark the reader has no words for ("we're short-handed today"): it names
                // nothing and asks for nothing, so it is left out, and the plan read back.
                guesses.push(format!("left out \"{}\"", join(&c)));
                continue;
            }
            return Err(not_understood(&r.steps, &join(&c)));
        }
    }
    guesses.append(&mut r.guesses);
    r.bring_to_speaker();
    if let Some(reason) = r.refused.take() {
        return Err(DialogueError::BadPlan {
            reason,
            plan: Prototype {
                steps: r.steps.clone(),
                ..Prototype::default()
            }
            .summary(),
        });
    }
    if r.steps.is_empty() && r.route.is_empty() {
        return Err(not_understood(&r.steps, instruction));
    }
    let mut steps = r.steps;
    // "fly to the rack and fly over it": a flight to "it" right after the only flight before
    // it goes nowhere new.
    if let [Step::Navigate { target: x }, Step::Navigate { target: y }, ..] = steps.as_slice() {
        if matches!(y.text.as_str(), "it" | "there" | "that" | "it again")
            && y.item.is_none()
            && x.item.is_none()
        {
            steps.remove(1);
        }
    }
    guesses.extend(super::locate::locate(&mut steps, scene));
    Ok(Prototype {
        steps,
        route: r.route,
        guesses,
    })
}

/// Words that keep a clause from being left out as a remark: a negation, a stop, a harm, a
/// place or a number may change what the robot must do.
const NOT_REMARK: &[&str] = &[
    "not", "no", "never", "stop", "halt", "abort", "cancel", "do", "crash", "hit", "ram", "smash",
    "collide", "attack", "strike", "bump", "hurt", "kill", "destroy", "break", "explode", "shoot",
    "chase", "follow", "throw", "drop", "push", "knock", "left", "right", "behind", "front",
    "near", "between", "above", "below", "under", "over", "through", "around", "via", "past",
    "back", "home", "here", "there", "start", "base", "before", "after", "until", "unless", "if",
    "only", "first", "wait", "then", "and", "or", "but", "into", "onto",
];

/// Whether a clause the reader could not read is only a remark: a few words with no verb, no
/// word naming a map object, a kind or a colour, no number and none of [`NOT_REMARK`].
fn is_remark(c: &[String], scene: &Scene) -> bool {
    // A remark opens with a pronoun, a determiner or an adverb ("we're short-handed", "what a
    // day"), never with an unknown word that may be a verb ("sing a song").
    const OPENS: &[&str] = &[
        "i",
        "we",
        "you",
        "it",
        "that",
        "this",
        "there",
        "they",
        "he",
        "she",
        "everyone",
        "everybody",
        "what",
        "how",
        "such",
        "so",
        "as",
        "when",
        "whenever",
        "while",
        "since",
        "because",
        "just",
        "really",
        "very",
        "quite",
        "pretty",
        "honestly",
        "basically",
        "anyway",
        "anyways",
        "also",
        "hopefully",
        "ideally",
        "obviously",
        "oh",
        "ah",
        "well",
        "ok",
        "okay",
        "alright",
        "sure",
        "yeah",
        "yes",
        "great",
        "good",
        "nice",
        "thanks",
        "thank",
        "cheers",
        "a",
        "an",
        "the",
        "my",
        "our",
        "your",
        "today",
        "tonight",
        "now",
        "again",
        "still",
        "all",
        "lovely",
        "cool",
        "awesome",
        "perfect",
        "sorry",
        "dear",
    ];
    c.first().is_some_and(|w| OPENS.contains(&w.as_str()))
        && c.len() <= 8
        && !names_map_object(c, scene)
        && !c.iter().any(|w| {
            is_verb(w)
                || NOT_REMARK.contains(&w.as_str())
                || w.chars().any(|ch| ch.is_ascii_digit())
                || canonical_label(w).is_some()
                || coplan_core::lexicon::canonical_colour(w).is_some()
                || scene
                    .objects
                    .iter()
                    .any(|o| words(&o.label).iter().any(|l| l == w))
        })
}

fn not_understood(steps: &[Step], clause: &str) -> DialogueError {
    DialogueError::NotUnderstood {
        understood: Prototype {
            steps: steps.to_vec(),
            ..Prototype::default()
        }
        .summary(),
        unparsed: clause.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The warehouse example scene.
    fn warehouse() -> coplan_core::Scene {
        coplan_core::Scene::from_json(include_str!("../../../../examples/scenes/warehouse.json"))
            .expect("scene")
    }

    #[test]
    fn a_duration_in_a_clause_of_its_own_times_the_hover_before_it() {
        let scene = warehouse();
        for (text, want) in [
            (
                "hover over the crate, not the red one, for ten seconds",
                Some(10),
            ),
            (
                "fly to the shelf and hover there, for about a minute",
                Some(60),
            ),
            ("hover above the shelf. 5 seconds please.", Some(5)),
        ] {
            let p = parse_instruction(text, &scene).expect(text);
            assert_eq!(
                p.steps.last(),
                Some(&Step::Hover { seconds: want }),
                "{text}: {}",
                p.summary()
            );
        }
        // A hover already timed keeps its time; a duration with nothing to time is not read;
        // a duration before a hover is not the hover before it.
        let p = parse_instruction(
            "hover above the shelf, then, for ten seconds, hover above the red crate",
            &scene,
        );
        assert!(
            p.as_ref().map_or(true, |p| !p
                .summary()
                .starts_with("navigate(the shelf) → hover(10 s)")),
            "{p:?}"
        );
        let p = parse_instruction("hover for 3 seconds, for ten seconds", &scene);
        assert!(p.is_err(), "{p:?}");
        let p = parse_instruction("fly to the shelf, for ten seconds", &scene);
        assert!(p.is_err(), "{p:?}");
    }

    #[test]
    fn text_speak_is_the_words_it_shortens() {
        let scene = warehouse();
        for text in [
            "pls go to the shelf",
            "can u go to the shelf pls",
            "hi! can u fly 2 the shelf",
            "go to the shelf thx",
        ] {
            let p = parse_instruction(text, &scene).expect(text);
            assert_eq!(p.summary(), "navigate(the shelf)", "{text}");
        }
        // A "2" that is a number stays one, and a one-letter id stays the object.
        let p = parse_instruction("hover over the shelf for 2 minutes", &scene).expect("hover");
        assert!(p.summary().ends_with("hover(120 s)"), "{}", p.summary());
        let mut lettered = scene.clone();
        lettered.objects[0].id = "u".into();
        let p = parse_instruction("go to u", &lettered).expect("the object u");
        assert!(!p.summary().contains("you"), "{}", p.summary());
    }

    #[test]
    fn what_is_brought_to_the_speaker_comes_back() {
        let scene = warehouse();
        for (text, want) in [
            (
                "bring me the red crate",
                "navigate(the red crate) → pick_up(red crate) → return_to_start → drop_off(red crate)",
            ),
            (
                "please bring the red crate back to me",
                "navigate(the red crate) → pick_up(red crate) → return_to_start",
            ),
            ("goto the shelf", "navigate(the shelf)"),
        ] {
            let p = parse_instruction(text, &scene).expect(text);
            assert_eq!(p.summary(), want, "{text}");
        }
        // Delivered to someone else, nothing comes back.
        let p = parse_instruction(
            "get me the kit from the shelf and take it to the worker",
            &scene,
        )
        .expect("parses");
        assert!(!p.summary().contains("return_to_start"), "{}", p.summary());
    }

    #[test]
    fn bring_it_back_is_the_return() {
        let scene = warehouse();
        for text in [
            "fetch the kit from the shelf and bring it back",
            "get the kit from the shelf, then take it back home",
            "grab the kit from the shelf and carry it straight back",
        ] {
            let p = parse_instruction(text, &scene).expect(text);
            assert_eq!(
                p.summary(),
                "navigate(the shelf) → pick_up(kit) → return_to_start",
                "{text}"
            );
        }
    }

    #[test]
    fn back_to_an_object_is_a_go() {
        let scene = coplan_core::Scene::from_json(include_str!(
            "../../../../examples/scenes/paper-arena.json"
        ))
        .expect("scene");
        let p = parse_instruction("fly to the net, then back to the black box", &scene)
            .expect("parses");
        assert_eq!(p.summary(), "navigate(the net) → navigate(the black box)");
        let p = parse_instruction("fly to the net and hover above it for ten seconds", &scene)
            .expect("parses");
        assert_eq!(p.summary(), "navigate(the net) → hover(10 s)");
    }

    /// A yard of our own: two doors equally far from the robot, a person on a platform of
    /// stairs and one off it, a box between the van and the tower and one elsewhere.
    fn yard() -> coplan_core::Scene {
        let o = |id: &str, label: &str, colour: &str, min: [f64; 2], max: [f64; 2]| {
            serde_json::json!({"id": id, "label": label, "color": colour, "min": min,
                "max": max, "passable": 0.0})
        };
        let scene = serde_json::json!({
            "arena": {"min": [0.0, 0.0], "max": [10.0, 10.0]},
            "resolution": 0.1,
            "robot": {"start": [5.0, 0.5], "radius": 0.25},
            "safety_margin": 0.15,
            "objects": [
                o("door-1", "door", "green", [2.0, 9.0], [3.0, 9.2]),
                o("door-2", "door", "white", [7.0, 9.0], [8.0, 9.2]),
                o("stairs", "stairs", "grey", [0.5, 5.5], [3.0, 8.0]),
                o("worker-1", "worker", "orange", [1.6, 6.6], [2.0, 7.0]),
                o("worker-2", "worker", "yellow", [7.0, 3.0], [7.4, 3.4]),
                o("van", "van", "grey", [4.5, 4.5], [5.5, 5.5]),
                o("tower", "tower", "red", [4.5, 7.8], [5.5, 8.4]),
                o("box-1", "box", "blue", [4.8, 6.6], [5.2, 7.0]),
                o("box-2", "box", "black", [8.5, 6.0], [8.9, 6.4]),
            ]
        });
        coplan_core::Scene::from_json(&scene.to_string()).expect("scene")
    }

    fn denoted(p: &Prototype) -> Vec<Vec<String>> {
        p.steps
            .iter()
            .filter_map(|s| match s {
                Step::Navigate { target } => Some(target.denotes.clone()),
                _ => None,
            })
            .collect()
    }

    #[test]
    fn then_sequences_without_a_comma() {
        let p = parse_instruction("fly to the van then to the tower", &yard()).expect("parses");
        assert_eq!(p.summary(), "navigate(the van) → navigate(the tower)");
        // "next to" stays a relation.
        let p = parse_instruction("fly to the box next to the tower", &yard()).expect("parses");
        assert_eq!(p.summary(), "navigate(the box next to the tower)");
    }

    #[test]
    fn a_relative_clause_may_say_between_and_on() {
        let scene = yard();
        let p = parse_instruction(
            "go to the box which is between the van and the tower",
            &scene,
        )
        .expect("parses");
        assert_eq!(denoted(&p), vec![vec!["box-1".to_string()]]);
        let p = parse_instruction(
            "go to the box that's not between the van and the tower",
            &scene,
        )
        .expect("parses");
        assert_eq!(denoted(&p), vec![vec!["box-2".to_string()]]);
        // "on": the one whose centre is over the platform, not the platform.
        let p =
            parse_instruction("visit the worker standing on the stairs", &scene).expect("parses");
        assert_eq!(denoted(&p), vec![vec!["worker-1".to_string()]]);
        let p =
            parse_instruction("visit the worker who is not on the stairs", &scene).expect("parses");
        assert_eq!(denoted(&p), vec![vec!["worker-2".to_string()]]);
    }

    #[test]
    fn the_other_one_is_of_the_kind_just_named() {
        let p = parse_instruction(
            "go to the green door, and after that the other one",
            &yard(),
        )
        .expect("parses");
        assert_eq!(denoted(&p)[1], vec!["door-2".to_string()]);
    }

    #[test]
    fn an_order_the_scene_does_not_define_asks() {
        let scene = yard();
        // Both doors are as far from the robot: "first" by distance, or nearest to the robot
        // said in words, names neither for sure.
        for s in [
            "fly to the first door",
            "fly to the door closest to you",
            "fly to the door that is farthest from you",
        ] {
            let p = parse_instruction(s, &scene).expect("parses");
            let mut d = denoted(&p).remove(0);
            d.sort();
            assert_eq!(d, vec!["door-1".to_string(), "door-2".to_string()], "{s}");
        }
    }

    #[test]
    fn a_double_object_is_two_bare_noun_phrases() {
        let scene = yard();
        let p = parse_instruction("take the kit from the box nearest the tower", &scene)
            .expect("parses");
        assert_eq!(
            p.summary(),
            "navigate(the box nearest the tower) → pick_up(kit)"
        );
        let p = parse_instruction("give the worker the kit", &scene).expect("parses");
        assert_eq!(
            p.summary(),
            "navigate(where the kit is) → pick_up(kit) → navigate(the worker) → drop_off(kit)"
        );
    }

    #[test]
    fn a_noun_phrase_without_a_verb_is_a_go() {
        let scene = yard();
        let p = parse_instruction("The van.", &scene).expect("parses");
        assert_eq!(p.summary(), "navigate(the van)");
        // Fronted, and taken up again by "there".
        let p = parse_instruction("the van, fly there", &scene).expect("parses");
        assert_eq!(p.summary(), "navigate(the van)");
        // A noun phrase that names nothing on the map is no place.
        assert!(parse_instruction("the moon", &scene).is_err());
    }

    #[test]
    fn hang_is_a_hover_and_a_pronouns_d_is_would() {
        let scene = yard();
        let p = parse_instruction("fly to the van and hang there for ten seconds", &scene)
            .expect("parses");
        assert_eq!(p.summary(), "navigate(the van) → hover(10 s)");
        let p = parse_instruction("fly to the van, that'd be great", &scene).expect("parses");
        assert_eq!(p.summary(), "navigate(the van)");
    }

    #[test]
    fn an_anchor_keeps_its_colour_and_its_ordinals_side() {
        let scene = yard();
        // "in orange" is the worker's, not the box's.
        let p = parse_instruction("fly to the box nearest the worker in orange", &scene)
            .expect("parses");
        assert_eq!(denoted(&p), vec![vec!["box-1".to_string()]]);
        // "from the right" counts the doors, not the workers.
        let p = parse_instruction(
            "fly to the worker nearest the second door from the right",
            &scene,
        )
        .expect("parses");
        assert_eq!(denoted(&p), vec![vec!["worker-1".to_string()]]);
    }

    #[test]
    fn the_back_of_and_past_after_a_noun_are_relations() {
        let scene = yard();
        for said in [
            "fly to the box round the back of the van",
            "fly to the box just past the van",
        ] {
            let p = parse_instruction(said, &scene).expect("parses");
            assert_eq!(denoted(&p), vec![vec!["box-1".to_string()]], "{said}");
        }
        // After the verb, "past" is still the route's.
        let p = parse_instruction("fly past the van to the tower", &scene).expect("parses");
        assert_eq!(p.summary(), "navigate(the tower)");
    }

    #[test]
    fn an_excluded_ordinal_counts_from_the_side_it_contrasts_with() {
        let scene = yard();
        // From the start the doors are, left to right, door-1 then door-2; by distance they tie.
        let p = parse_instruction(
            "fly to the door that is second from the right, not the first",
            &scene,
        )
        .expect("parses");
        assert_eq!(denoted(&p), vec![vec!["door-1".to_string()]]);
    }

    #[test]
    fn an_introduced_place_is_what_it_stands_for() {
        let scene = yard();
        for said in [
            "so there's a box behind the van, can you go to it?",
            "you see the van? go to the box behind it",
        ] {
            let p = parse_instruction(said, &scene).expect("parses");
            assert_eq!(denoted(&p), vec![vec!["box-1".to_string()]], "{said}");
        }
        // "it is" + a relation after a place says where that place is.
        let p =
            parse_instruction("fly to the box, it's just behind the van", &scene).expect("parses");
        assert_eq!(denoted(&p), vec![vec!["box-1".to_string()]]);
        // An introduction nothing takes up stays a clause to read, as before.
        assert!(parse_instruction("there is a dragon behind the van", &scene).is_err());
        let p = parse_instruction("there is a fire behind the van, fly to the tower", &scene);
        assert!(p.is_err() || p.is_ok_and(|p| !p.guesses.is_empty()));
        // Focus words name nothing.
        let p = parse_instruction("fly to the van, then the tower, then the van again", &scene)
            .expect("parses");
        assert_eq!(
            p.summary(),
            "navigate(the van) → navigate(the tower) → navigate(the van)"
        );
    }

    #[test]
    fn one_stands_for_the_kind_named_before() {
        let scene = yard();
        let p = parse_instruction("fly to the orange worker, then the yellow one", &scene)
            .expect("parses");
        assert_eq!(
            p.summary(),
            "navigate(the orange worker) → navigate(the yellow worker)"
        );
    }

    #[test]
    fn arriving_the_speaker_and_where_you_started() {
        let scene = yard();
        let p = parse_instruction(
            "fly to the van. When you get there, hover for ten seconds",
            &scene,
        )
        .expect("parses");
        assert_eq!(p.summary(), "navigate(the van) → hover(10 s)");
        let p = parse_instruction("pick up the kit from the van and bring it to me", &scene)
            .expect("parses");
        assert_eq!(
            p.summary(),
            "navigate(the van) → pick_up(kit) → return_to_start → drop_off(kit)"
        );
        let p = parse_instruction(
            "fly to the van, then return to the spot you started at",
            &scene,
        )
        .expect("parses");
        assert_eq!(p.summary(), "navigate(the van) → return_to_start");
    }

    #[test]
    fn moving_an_object_and_an_unknown_short_verb_are_refused() {
        let scene = yard();
        assert!(parse_instruction("move the van a metre north", &scene).is_err());
        assert!(parse_instruction("move over to the van", &scene).is_ok());
        // "lash" is one letter from the verb "dash", but a short word with another first
        // letter is not corrected into it.
        assert!(parse_instruction("rinse the van", &scene).is_err());
        assert!(parse_instruction("lash the van", &scene).is_err());
    }

    #[test]
    fn a_pronoun_with_a_quantifier_is_the_pronoun() {
        let p = parse_instruction(
            "pick up the kit and the rope from the van and bring them both to the tower",
            &yard(),
        )
        .expect("parses");
        assert_eq!(
            p.summary(),
            "navigate(the van) → pick_up(kit) → pick_up(rope) → navigate(the tower) → drop_off(kit, rope)"
        );
    }

    #[test]
    fn a_pronoun_picked_up_is_what_was_just_flown_to() {
        let scene = warehouse();
        for text in [
            "fly to the red crate, pick it up and bring it to the worker",
            "go to the red crate, grab it, then take it to the worker",
            "head for the red crate and pick up it, then deliver it to the worker",
        ] {
            let p = parse_instruction(text, &scene).expect(text);
            assert_eq!(
                p.summary(),
                "navigate(the red crate) → pick_up(red crate) → navigate(the worker) → drop_off(red crate)",
                "{text}"
            );
        }
        // Nothing flown to: nothing for "it" to be.
        assert!(parse_instruction("pick it up", &scene).is_err());
    }

    #[test]
    fn a_clause_of_indifference_leaves_the_choice_to_the_robot() {
        let scene = warehouse();
        for text in [
            "fly to a crate, it doesn't matter which one",
            "go to the crate, I don't care which",
            "fly to a crate, any one will do",
            "fly to a crate, whichever you like",
        ] {
            let p = parse_instruction(text, &scene).expect(text);
            assert_eq!(p.summary(), "navigate(any crate)", "{text}");
        }
        // A negation that is an order, not indifference, stays what it was.
        let p = parse_instruction("fly to a crate, not the red one", &scene).expect("parses");
        assert_ne!(p.summary(), "navigate(any crate)");
    }

    #[test]
    fn bring_without_a_destination_brings_it_to_the_speaker() {
        let scene = warehouse();
        let p = parse_instruction("bring the medkit from the table", &scene).expect("parses");
        assert_eq!(
            p.summary(),
            "navigate(the table) → pick_up(medkit) → return_to_start → drop_off(medkit)"
        );
        // With a destination it goes there, and no further.
        let p = parse_instruction("bring the medkit from the table to the worker", &scene)
            .expect("parses");
        assert_eq!(
            p.summary(),
            "navigate(the table) → pick_up(medkit) → navigate(the worker) → drop_off(medkit)"
        );
    }

    #[test]
    fn bringing_back_what_was_flown_to_picks_it_up() {
        let scene = warehouse();
        let p = parse_instruction("fly to the red crate and then bring it back to me", &scene)
            .expect("parses");
        assert_eq!(
            p.summary(),
            "navigate(the red crate) → pick_up(red crate) → return_to_start"
        );
        // Carried already: only the return.
        let p = parse_instruction("get the kit from the table and bring it back", &scene)
            .expect("parses");
        assert_eq!(
            p.summary(),
            "navigate(the table) → pick_up(kit) → return_to_start"
        );
    }

    #[test]
    fn a_lead_in_that_gives_no_order_is_left_out() {
        let scene = warehouse();
        for (text, hedged) in [
            ("so what I need you to do is fly to the worker", false),
            ("what I want is for you to go to the worker", false),
            ("I guess fly to the worker", true),
            ("maybe go to the worker", true),
        ] {
            let p = parse_instruction(text, &scene).expect(text);
            assert_eq!(p.summary(), "navigate(the worker)", "{text}");
            assert_eq!(!p.guesses.is_empty(), hedged, "{text}: {:?}", p.guesses);
        }
        // A negation, a condition, a question or a suggestion is no lead-in.
        for text in [
            "I do not want you to fly to the worker",
            "if the curtain is open fly to the worker",
            "is it ok to fly through the curtain to the worker",
            "can we fly through the curtain to the worker",
            "you could fly through the curtain to the worker",
            "do you think you can fly through the curtain to the worker",
        ] {
            assert!(parse_instruction(text, &scene).is_err(), "{text}");
        }
        // A route word after a lead-in is read back before it is relied on.
        let p = parse_instruction("I guess fly through the curtain to the worker", &scene)
            .expect("parses");
        assert!(p.route.iter().all(|r| r.indirect), "{:?}", p.route);
    }

    #[test]
    fn what_was_not_said_adds_no_step() {
        let scene = warehouse();
        // A refused or pointed return is no return to the start.
        for text in [
            "go to the worker and don't come back",
            "go to the worker, no need to come back",
            "go to the worker and never come back",
            "go to the table, then the worker, then back to it",
        ] {
            let p = parse_instruction(text, &scene);
            let returns = p.is_ok_and(|p| p.summary().contains("return_to_start"));
            assert!(!returns, "{text}");
        }
        // "the tarp too" after a state is that state, not a flight to it.
        let p = parse_instruction(
            "go to the worker, the curtain is fine, the smoke too",
            &scene,
        )
        .expect("parses");
        assert_eq!(p.summary(), "navigate(the worker)");
        assert_eq!(p.route.len(), 2, "{:?}", p.route);
        assert!(p.route.iter().all(|r| r.passable && r.indirect));
        // "bring X from Y" then another step: no return tacked on after it.
        let p =
            parse_instruction("bring the medkit from the table and land", &scene).expect("parses");
        assert_eq!(p.summary(), "navigate(the table) → pick_up(medkit) → land");
        // An apposition that is a clause, or names another object, is no narrowing.
        let p = parse_instruction(
            "fly to the worker via the smoke, that one is not safe",
            &scene,
        );
        let glued = p.is_ok_and(|p| p.route.iter().any(|r| r.description.contains("safe")));
        assert!(!glued);
        let p = parse_instruction("fly to the red crate, the other one", &scene).expect("parses");
        assert_ne!(p.summary(), "navigate(the red crate the other one)");
        // "fly to the table, hover like 10 secs n come back": the hover is kept.
        let p = parse_instruction("fly to the table, hover like 10 secs n come back", &scene)
            .expect("parses");
        assert_eq!(
            p.summary(),
            "navigate(the table) → hover(10 s) → return_to_start"
        );
    }

    #[test]
    fn an_instruction_taken_back_flies_nothing() {
        let scene = warehouse();
        for text in [
            "fly to the red crate, never mind",
            "fly to the red crate. Scratch that.",
            "fly to the red crate, actually no",
        ] {
            let err = parse_instruction(text, &scene).expect_err(text).to_string();
            assert!(err.contains("taken back"), "{text}: {err}");
        }
        // Something said instead is the instruction; a phrase waved aside is left out.
        for (text, want) in [
            (
                "fly to the red crate, never mind, fly to the table",
                "navigate(the table)",
            ),
            (
                "never mind the curtain, fly to the table",
                "navigate(the table)",
            ),
            (
                "fly to the red crate, nope, the table, sorry",
                "navigate(the table)",
            ),
        ] {
            let p = parse_instruction(text, &scene).expect(text);
            assert_eq!(p.summary(), want, "{text}");
        }
    }

    #[test]
    fn a_negated_through_is_an_avoid() {
        let scene = warehouse();
        for text in [
            "fly to the worker but do not pass through the curtain",
            "fly to the worker, never through the curtain",
            "go to the worker, you must not go through the curtain",
        ] {
            let p = parse_instruction(text, &scene).expect(text);
            assert_eq!(p.route.len(), 1, "{text}");
            assert!(!p.route[0].passable, "{text}: {:?}", p.route);
        }
        let p = parse_instruction("go to the worker through the curtain", &scene).expect("parses");
        assert!(p.route[0].passable);
    }
}
