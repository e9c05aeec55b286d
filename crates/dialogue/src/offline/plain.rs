//! What the answer rule needs to know about an answer's words, beyond a yes or a no: whether the
//! whole answer is a *plain* affirmative about exactly the asked objects (rule (a): every word is
//! a yes, a word of the plain frame, or a word naming an asked object), and, per asked object,
//! the cues that make a reading indirect: a blocking state ("it's bolted", "broken glass past
//! it": an indirect negative), a soft state ("just a paper screen": an indirect yes), a
//! condition ("provided you stay low"), or another object named instead of the asked one.
//!
//! Coverage decides: a word this module cannot place keeps the answer from being plain, so a new
//! way of saying something is read back rather than taken as a yes.

use coplan_core::lexicon::{
    canonical_colour, canonical_label, has_phrase, object_label, says_unknown, words, AFFIRMATIVE,
    BLOCKING_STATES, CONDITIONS, NEGATIVE, PLAIN_FRAME, PLAIN_YES_IDIOMS, SOFT_STATES,
};
use coplan_core::{Object, Scene};

use super::names::{mention_score, names_by_kind, naming_strength};
use super::phrases::{
    after_correction, clause_verdict, free_yes, has_question_mark, ironic_or_trailing,
    marked_clause, Verdict,
};

/// Per asked object, the cues of an answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Cues {
    /// A state that makes it impassable, said about it (or about "it").
    pub blocking: bool,
    /// A state that suggests it can be passed (an indirect yes).
    pub soft: bool,
    /// A condition anywhere in the answer.
    pub condition: bool,
    /// The answer names another object more strongly than any asked one.
    pub other_instead: bool,
    /// The answer opens with a no.
    pub opens_with_no: bool,
    /// The answer holds a negative word of its own ("no", "not", "avoid", "can't"), not only a
    /// negated hazard ("nothing behind it").
    pub explicit_no: bool,
    /// The answer is a condition and every negation in it stands inside the condition ("as
    /// long as you don't touch the frame"): the negation governs the condition, not the
    /// verdict, so the answer is a conditional yes.
    pub negation_in_condition_only: bool,
}

/// Whether `w` names object `o`: one of its own words, or a word of its kind.
fn names(w: &str, o: &Object) -> bool {
    own_name(w, o) || canonical_label(w).is_some_and(|k| k == object_label(o))
}

/// Whether `w` is one of `o`'s own words: a word of its label or id, or its colour.
fn own_name(w: &str, o: &Object) -> bool {
    let own = words(&o.label);
    let id: Vec<String> =
        o.id.to_lowercase()
            .split(['-', '_'])
            .map(str::to_string)
            .collect();
    own.iter().any(|x| x == w)
        || id.iter().any(|x| x == w)
        || o.color
            .as_deref()
            .and_then(canonical_colour)
            .is_some_and(|c| canonical_colour(w) == Some(c))
}

/// Whether the whole typed answer is a plain affirmative about exactly `objects`: only yes
/// words, words of the plain frame and the asked objects' own words; no question mark; with
/// several objects asked, it names all of them or none (or says "both"/"all").
pub fn plain_affirmative(answer: &str, objects: &[usize], scene: &Scene) -> bool {
    let asked: Vec<&Object> = objects.iter().map(|&o| &scene.objects[o]).collect();
    plain_over(answer, &asked)
}

/// [`plain_affirmative`] over the asked objects themselves (none for a reply to a read-back).
pub fn plain_over(answer: &str, asked: &[&Object]) -> bool {
    // A control character (a NUL, a backspace, a DEL) means the text was garbled on its way:
    // issue 36's safety fuzzing found "that's right, yes\0\0safe\u{8}yes" confirming.
    if has_question_mark(answer)
        || ironic_or_trailing(answer)
        || answer.chars().any(|c| c.is_control() && !c.is_whitespace())
    {
        return false;
    }
    let mut text = words(answer).join(" ");
    for idiom in PLAIN_YES_IDIOMS {
        if has_phrase(&text, idiom) {
            text = format!(" {text} ").replace(&format!(" {idiom} "), " yes ");
        }
    }
    let ws: Vec<&str> = text.split_whitespace().collect();
    // Rule (a) is about exactly the asked objects, so only their own words count here: a word
    // of the same kind ("the curtain" for a tarp) may name another object, and is read back.
    let covered = ws.iter().all(|w| {
        AFFIRMATIVE.contains(w) || PLAIN_FRAME.contains(w) || asked.iter().any(|o| own_name(w, o))
    });
    let yes = ws.iter().any(|w| {
        AFFIRMATIVE.contains(w)
            || [
                "fine",
                "safe",
                "clear",
                "ahead",
                "can",
                "right",
                "exactly",
                "confirmed",
                "confirm",
            ]
            .contains(w)
    });
    let named = asked
        .iter()
        .filter(|o| ws.iter().any(|w| own_name(w, o)))
        .count();
    covered
        && yes
        && about_exactly_asked(&ws, named, asked.len())
        && well_formed(&ws, asked)
        && !several_clauses(answer, asked)
}

/// Whether the answer says its yes in several clauses, each naming an asked object with a
/// predicate of its own ("the tarp is fine and the beads are fine", "the net is fine, the box
/// is fine too"): several clauses are read back, never rule (a). One clause about several
/// ("the tarp and the beads are fine") is not several.
fn several_clauses(answer: &str, asked: &[&Object]) -> bool {
    const PREDICATE: &[&str] = &[
        "fine", "safe", "clear", "ok", "okay", "passable", "can", "go",
    ];
    let mut said = 0;
    for part in answer.split([',', ';', '.', '!', ':']) {
        let ws = words(part);
        for clause in ws.split(|w| ["and", "but", "while", "whereas", "also"].contains(&w.as_str()))
        {
            let names = clause.iter().any(|w| asked.iter().any(|o| own_name(w, o)));
            let predicates = clause.iter().any(|w| PREDICATE.contains(&w.as_str()));
            said += usize::from(names && predicates);
        }
    }
    said > 1
}

/// Whether a plain yes is about exactly the asked objects: it names all of them, or none (a
/// yes, "you can go through", "please do", "yes, both": about the whole question). A "both" or
/// "all" that names only some ("yes both, the tarp") says two things, and is read back.
/// With several asked, a singular "it" or "this" is about one of them, and which one is
/// unclear, so that answer is read back ("yes, it's fine" to the net and the box).
fn about_exactly_asked(ws: &[&str], named: usize, asked: usize) -> bool {
    let singular = ws.iter().any(|w| ["it", "it's", "its", "this"].contains(w));
    (asked <= 1 || !singular) && (named == 0 || named == asked)
}

/// Rule (a) covers the words; this checks their order, so that a salad of yes-words is not a
/// yes (issue 36's safety fuzzing found "y it" and "yes, all of the" read as plain yeses).
/// After the leading yes-words (and "please"), the rest is empty, or a sentence that is not a question ("can
/// you fly through it" typed without "?"), does not stop on a word that needs another ("the",
/// "of"), and says something: a predicate ("fine", "go ahead", "you can"), an asked object's
/// name, or "both" / "all" / "them".
fn well_formed(ws: &[&str], asked: &[&Object]) -> bool {
    const PREDICATE: &[&str] = &[
        "can",
        "may",
        "fly",
        "go",
        "pass",
        "fine",
        "safe",
        "clear",
        "ahead",
        "right",
        "alright",
        "correct",
        "exactly",
        "confirmed",
        "confirm",
        "sure",
        "course",
        "free",
        "passable",
        "absolutely",
        "definitely",
        "certainly",
        "indeed",
        "ok",
        "okay",
        "both",
        "all",
        "them",
        "do",
        "way",
    ];
    const DANGLING: &[&str] = &["the", "a", "an", "of", "to", "and", "its"];
    let rest: Vec<&str> = ws
        .iter()
        .copied()
        .skip_while(|w| AFFIRMATIVE.contains(w) || *w == "please")
        .collect();
    let Some(last) = ws.last() else {
        return false;
    };
    if rest.is_empty() {
        return true;
    }
    let question = match (rest[0], rest.get(1)) {
        ("can" | "may" | "could" | "should" | "shall" | "will" | "would", Some(s)) => {
            ["you", "i", "we"].contains(s)
        }
        ("is" | "are", Some(s)) => ["it", "that", "they", "this", "these", "those"].contains(s),
        _ => false,
    };
    let says = rest
        .iter()
        .any(|w| PREDICATE.contains(w) || asked.iter().any(|o| own_name(w, o)));
    !question && !broken_order(&rest, asked) && !DANGLING.contains(last) && says
}

/// Whether the words after the leading yes-words break a sentence's order: a pronoun neither
/// subject nor object, a modal without its subject, an article without an asked object.
fn broken_order(rest: &[&str], asked: &[&Object]) -> bool {
    // A pronoun is a subject before its verb ("it is", "they are") or an object after a verb
    // or a preposition ("through it", "both of them"); anywhere else the sentence is broken
    // (issue 36's safety fuzzing: "that' right, yes" confirming a read-back, "it, yes, it's
    // fine" taken as a yes).
    let verbless = (0..rest.len()).any(|i| {
        ["that", "this", "it", "they", "them"].contains(&rest[i])
            && !rest
                .get(i + 1)
                .is_some_and(|n| ["is", "are", "can", "may", "will", "looks", "seems"].contains(n))
            && !(i > 0
                && [
                    "through", "past", "of", "do", "pass", "cross", "fly", "go", "to",
                ]
                .contains(&rest[i - 1]))
    });
    // A modal has its subject ("you can", not "can" alone), and an article its noun, which in a
    // plain yes is an asked object ("the net"; not "the right, yes"): issue 36's safety fuzzing
    // found the reply "can" confirming a read-back.
    let subjectless = (0..rest.len()).any(|i| {
        ["can", "may"].contains(&rest[i])
            && !(i > 0 && ["you", "i", "we", "it", "they"].contains(&rest[i - 1]))
    });
    let bare_article = (0..rest.len()).any(|i| {
        ["the", "a", "an"].contains(&rest[i])
            && !rest
                .get(i + 1)
                .is_some_and(|n| asked.iter().any(|o| own_name(n, o)))
    });
    verbless || subjectless || bare_article
}

/// The answer's clauses: at punctuation and at the words that join clauses.
fn clauses(answer: &str) -> Vec<Vec<String>> {
    let mut t = format!(" {} ", answer.to_lowercase());
    for sep in [
        " but ",
        " and ",
        " while ",
        " whereas ",
        " though ",
        " although ",
        " — ",
        " - ",
    ] {
        t = t.replace(sep, ",");
    }
    t.split([',', ';', '.', '!', '?', ':'])
        .map(words)
        .filter(|c| !c.is_empty())
        .collect()
}

/// Whether word `i` of `c` stands inside a phrase of `o`'s several-word label ("paper screen"),
/// or is its whole one-word name.
fn in_name_phrase(c: &[String], i: usize, o: &Object) -> bool {
    let own = words(&o.label);
    own.len() < 2
        || [i.checked_sub(1), Some(i + 1)]
            .into_iter()
            .flatten()
            .filter_map(|j| c.get(j))
            .any(|x| own.iter().any(|w| w == x) || canonical_label(x).is_some())
}

/// Verbs of harm and obstruction: said of the asked object ("it will snag the rotors") they are
/// an indirect no; said negated ("it won't hurt the drone", "they don't block anything") they
/// lean yes without saying it, an indirect yes.
const HARMS: &[&str] = &[
    "hurt", "harm", "damage", "block", "stop", "hit", "snag", "catch", "obstruct", "hinder",
    "resist", "bother",
];

/// Hazards that make the way through an object impassable when said of it ("that smoke is
/// from a fire"), besides the lexicon's blocking states.
const HAZARDS: &[&str] = &["fire", "fires", "blaze", "sparks", "explosion", "acid"];

/// Whether word `i` of `cl` is a hazard said as a noun of its own: a [`HAZARDS`] word that
/// ends its phrase ("a fire", "a fire behind it"), not one that modifies the noun after it ("a
/// fire exit", "the fire door").
fn hazard(cl: &[String], i: usize) -> bool {
    HAZARDS.contains(&cl[i].as_str())
        && cl.get(i + 1).is_none_or(|n| {
            matches!(
                n.as_str(),
                "and"
                    | "or"
                    | "behind"
                    | "past"
                    | "beyond"
                    | "there"
                    | "on"
                    | "in"
                    | "near"
                    | "next"
                    | "inside"
                    | "nearby"
                    | "just"
                    | "right"
            )
        })
}

/// Whether `w` is a verb of [`HARMS`] in any of its forms ("snagged", "blocks", "catching",
/// "caught").
fn harm(w: &str) -> bool {
    if HARMS.contains(&w) || w == "caught" {
        return true;
    }
    ["ed", "es", "s", "ing"].iter().any(|suffix| {
        w.strip_suffix(suffix).is_some_and(|stem| {
            let undoubled = stem
                .len()
                .checked_sub(1)
                .filter(|&k| k > 0 && stem.as_bytes()[k] == stem.as_bytes()[k - 1])
                .map(|k| &stem[..k]);
            HARMS.contains(&stem)
                || undoubled.is_some_and(|u| HARMS.contains(&u))
                || HARMS.contains(&format!("{stem}e").as_str())
        })
    })
}

/// Indefinite pronouns: they name no particular object ("someone propped it open" is not
/// about either person on the map), though the lexicon reads them as a kind.
const INDEFINITE: &[&str] = &[
    "someone",
    "somebody",
    "anyone",
    "anybody",
    "everyone",
    "everybody",
    "nobody",
    "one",
];

/// Words that say the object is no longer there ("the window's been removed", "the glass is
/// gone", "the net's been cut down", "the door's off its hinges"): nothing is left to stop the
/// robot, an indirect yes; a material said in the same clause ("the glass") is what is gone,
/// not a blocking state.
const ABSENT: &[&str] = &["gone", "removed", "missing", "dismantled"];

/// Phrases of absence (as [`ABSENT`]), several words long.
const ABSENT_PHRASES: &[&str] = &[
    "taken down",
    "cut down",
    "pulled down",
    "torn down",
    "taken away",
    "taken out",
    "off its hinges",
    "off the hinges",
    "off their hinges",
];

/// Verbs of giving way ("it'll tear", "it just rips"): said of the object with no object of
/// their own they say it yields, an indirect yes ("it'll tear the rotors" is a harm, not this).
const GIVES_WAY: &[&str] = &["tear", "tears", "rip", "rips", "crumple", "crumples"];

/// Openings of a hole ("a hole in the net"): said to be *in* the asked object they say it has
/// an opening, an indirect yes; anywhere else ("a hole past it") a hole is a drop, blocking.
const OPENINGS: &[&str] = &["hole", "gap", "opening", "tear", "rip", "slit"];

/// Words that make what follows a mere thing ("it's merely steam", "purely decorative").
const MERE: &[&str] = &["merely", "simply", "purely", "decorative", "decoration"];

/// Prepositions that place a thing beyond an object, on the far side of the way through it.
const BEYOND: &[&str] = &["behind", "past", "beyond", "after"];

/// Whether clause `cl` says that something stands beyond the asked object: an existential
/// "there is / there are NP" whose place is behind, past, beyond or on the other side of "it"
/// or the object ("there's a fire behind it", "there's a forklift parked right behind the
/// curtain"). Whatever stands there, the way through the object ends at it, so this is an
/// indirect negative, whichever object the NP names; a thing denied ("there's nothing behind
/// it") or made little ("there's only air past it") is not one.
fn something_beyond(cl: &[String], o: &Object) -> bool {
    let Some(t) = (0..cl.len()).find(|&i| {
        cl[i] == "there's"
            || (cl[i] == "there"
                && cl
                    .get(i + 1)
                    .is_some_and(|w| matches!(w.as_str(), "is" | "are" | "was" | "were" | "'s")))
    }) else {
        return false;
    };
    let rest = &cl[t + if cl[t] == "there's" { 1 } else { 2 }..];
    let place = rest.iter().enumerate().find_map(|(j, w)| {
        if BEYOND.contains(&w.as_str()) {
            Some((j, j + 1))
        } else if w == "side"
            && j > 0
            && matches!(rest[j - 1].as_str(), "other" | "far")
            && rest.get(j + 1).is_some_and(|x| x == "of")
        {
            Some((j - 1, j + 2))
        } else {
            None
        }
    });
    let Some((p, after)) = place else {
        return false;
    };
    let thing = &rest[..p];
    let little = |w: &String| {
        matches!(
            w.as_str(),
            "no" | "not" | "nothing" | "nobody" | "none" | "noone" | "air" | "space" | "room"
        ) || SOFT_STATES.contains(&w.as_str())
            || MERE.contains(&w.as_str())
    };
    if thing.is_empty() || thing.iter().any(little) {
        return false;
    }
    rest[after..]
        .iter()
        .take(3)
        .any(|w| matches!(w.as_str(), "it" | "them" | "that" | "this") || names(w, o))
}

/// Whether word `i` of `c` follows a negation ("no flames", "nothing solid", "isn't locked").
fn negated(c: &[String], i: usize) -> bool {
    c[i.saturating_sub(2)..i].iter().any(|w| {
        matches!(
            w.as_str(),
            "no" | "not" | "nothing" | "without" | "never" | "none" | "nor"
        ) || w.ends_with("n't")
    })
}

/// The cues of `answer` about `objects[k]`.
pub fn cues(answer: &str, k: usize, objects: &[usize], scene: &Scene) -> Cues {
    let o = &scene.objects[objects[k]];
    let all_ws = words(answer);
    let t = all_ws.join(" ");
    let mut c = Cues {
        condition: all_ws.iter().any(|w| CONDITIONS.contains(&w.as_str()))
            || ["as long as", "so long as"]
                .iter()
                .any(|p| has_phrase(&t, p)),
        opens_with_no: all_ws
            .first()
            .is_some_and(|w| NEGATIVE.contains(&w.as_str())),
        ..Cues::default()
    };
    for cl in clauses(answer) {
        if something_beyond(&cl, o) {
            c.blocking = true;
        }
        let about_k = mention_score(&cl, o) > 0;
        let definite: Vec<String> = cl
            .iter()
            .filter(|w| !INDEFINITE.contains(&w.as_str()))
            .cloned()
            .collect();
        let about_none = scene.objects.iter().all(|x| !names_by_kind(&definite, x));
        if !about_k && !about_none {
            continue;
        }
        // Absence said, not denied ("the glass isn't gone" is no absence).
        let absent = (0..cl.len()).any(|i| {
            let said = ABSENT.contains(&cl[i].as_str())
                || ABSENT_PHRASES.iter().any(|p| {
                    let p = words(p);
                    cl[i..].len() >= p.len() && cl[i..i + p.len()] == p[..]
                });
            said && !negated(cl.as_slice(), i)
        });
        if absent {
            c.soft = true;
        }
        for (i, w) in cl.iter().enumerate() {
            // "a hole in the net": an opening of the asked object, not a drop.
            let opening_in_it = OPENINGS.contains(&w.as_str())
                && cl.get(i + 1).is_some_and(|x| x == "in")
                && cl[i + 2..].iter().any(|x| names(x, o));
            if opening_in_it {
                c.soft = true;
                continue;
            }
            if GIVES_WAY.contains(&w.as_str()) && i + 1 == cl.len() {
                c.soft = true;
                continue;
            }
            // What is said to be gone is no blocking state.
            let state = BLOCKING_STATES.contains(&w.as_str()) && !absent;
            if names(w, o) {
                // A word of its name is no state ("the glass door"), unless said of it on its
                // own ("it's made of paper", about the paper screen): an indirect yes.
                if SOFT_STATES.contains(&w.as_str()) && !in_name_phrase(&cl, i, o) {
                    c.soft = true;
                }
                continue;
            }
            // "it will snag the rotors", "it'll hurt the drone", "the rotors would get
            // caught": a harm said of it, in any form of the verb, is an indirect no, as a
            // blocking state or a hazard is.
            let state = state || hazard(&cl, i);
            if (state || harm(w)) && !negated(&cl, i) {
                c.blocking = true;
            }
            let negated_harm = harm(w) && negated(&cl, i);
            if SOFT_STATES.contains(&w.as_str())
                || MERE.contains(&w.as_str())
                || negated_harm
                || (state && negated(&cl, i))
            {
                c.soft = true;
            }
        }
    }
    let asked_best = objects
        .iter()
        .map(|&i| naming_strength(&all_ws, &scene.objects[i]))
        .max()
        .unwrap_or(0);
    let definite: Vec<String> = all_ws
        .iter()
        .filter(|w| !INDEFINITE.contains(&w.as_str()))
        .cloned()
        .collect();
    let other_best = (0..scene.objects.len())
        .filter(|i| !objects.contains(i) && names_by_kind(&definite, &scene.objects[*i]))
        .map(|i| naming_strength(&definite, &scene.objects[i]))
        .max()
        .unwrap_or(0);
    c.other_instead = other_best > asked_best && !free_yes(answer, scene);
    c.negation_in_condition_only = c.condition && negations_only_in_condition(answer);
    c
}

/// Openers of a condition clause.
const CONDITION_OPENERS: &[&str] = &[
    "if",
    "unless",
    "provided",
    "providing",
    "assuming",
    "as long as",
    "so long as",
];

/// Whether the answer opens a condition and every negative word in it stands inside a condition
/// clause (from the opener to the clause's end): "as long as you don't touch the frame" holds
/// no "no" of its own.
fn negations_only_in_condition(answer: &str) -> bool {
    let mut in_condition = false;
    let mut outside = false;
    for cl in clauses(answer) {
        let t = format!(" {} ", cl.join(" "));
        let opener = CONDITION_OPENERS
            .iter()
            .filter_map(|p| t.find(&format!(" {p} ")))
            .min();
        let negative = |ws: &[String]| {
            ws.iter().any(|w| {
                NEGATIVE.contains(&w.as_str())
                    || matches!(w.as_str(), "not" | "don't" | "dont" | "nothing")
                    || w.ends_with("n't")
            })
        };
        match opener {
            Some(at) => {
                in_condition = true;
                // The words before the opener are outside the condition.
                let before = words(&t[..at]);
                outside |= negative(&before);
            }
            None => outside |= negative(&cl),
        }
    }
    in_condition && !outside
}

/// Whether a reply to a read-back ("I understood that I can fly through the net. Is that
/// right?") confirms it: `Some(true)` only for a plain yes, `Some(false)` for a no, `None` for
/// anything else. A hedge, an "I don't know" or a mixed answer never confirms.
pub fn confirmation(reply: &str) -> Option<bool> {
    if plain_over(reply, &[]) {
        return Some(true);
    }
    let text = after_correction(reply);
    let ws = words(&text);
    if ws.is_empty() || says_unknown(&ws) {
        return None;
    }
    let marked = marked_clause(&text);
    let (v, _, _) = clause_verdict(&marked);
    // Only a plain yes confirms; a no is a no; a yes with anything else ("yes, but go slowly")
    // is not a confirmation.
    (v == Some(Verdict::No)).then_some(false)
}

#[cfg(test)]
mod tests {
    use super::plain_over;
    use super::{cues, negations_only_in_condition, plain_affirmative};

    /// A 10 m room with the robot at its south wall and `objects` (scene-file JSON).
    fn scene_with(objects: serde_json::Value) -> coplan_core::Scene {
        let scene = serde_json::json!({
            "arena": {"min": [0.0, 0.0], "max": [10.0, 10.0]},
            "resolution": 0.1,
            "robot": {"start": [5.0, 0.5], "radius": 0.25},
            "safety_margin": 0.15,
            "objects": objects,
        });
        coplan_core::Scene::from_json(&scene.to_string()).expect("scene")
    }

    fn room() -> coplan_core::Scene {
        scene_with(serde_json::json!([
            {"id": "curtain", "label": "curtain", "min": [2.0, 5.0], "max": [3.0, 5.2],
                "passable": 0.5},
            {"id": "glass-pane", "label": "glass pane", "min": [6.0, 5.0], "max": [7.0, 5.2],
                "passable": 0.5},
        ]))
    }

    /// An answer that names another object by its own word is about that object, even when the
    /// asked one is of the same kind to the lexicon.
    #[test]
    fn another_objects_own_word_is_about_it() {
        let s = scene_with(serde_json::json!([
            {"id": "sheet", "label": "plastic sheet", "min": [2.0, 5.0], "max": [3.0, 5.2],
                "passable": 0.5},
            {"id": "strips", "label": "strip curtain", "min": [6.0, 5.0], "max": [7.0, 5.2],
                "passable": 0.5},
        ]));
        assert!(cues("you can fly through the curtain", 0, &[0], &s).other_instead);
        assert!(!cues("you can fly through the curtain", 0, &[1], &s).other_instead);
        assert!(!cues("you can fly through the sheet", 0, &[0], &s).other_instead);
    }

    /// "both" or "all" with only some of the asked objects named says two things: not plain.
    #[test]
    fn a_both_that_names_only_some_of_the_asked_is_not_plain() {
        let s = scene_with(serde_json::json!([
            {"id": "tarp", "label": "tarp", "min": [2.0, 5.0], "max": [3.0, 5.2],
                "passable": 0.5},
            {"id": "door", "label": "door", "min": [6.0, 5.0], "max": [7.0, 5.2],
                "passable": 0.5},
        ]));
        for a in [
            "yes both, the tarp",
            "yes all, the tarp",
            "yes, both, the door",
        ] {
            assert!(!plain_affirmative(a, &[0, 1], &s), "{a}");
        }
        for a in [
            "yes both",
            "yes, both of them",
            "yes, the tarp and the door",
        ] {
            assert!(plain_affirmative(a, &[0, 1], &s), "{a}");
        }
    }

    /// A harm in any form of its verb, or a hazard, said of the object is an indirect no; an
    /// indefinite pronoun names no other object.
    #[test]
    fn harms_in_any_form_and_hazards_block_and_someone_is_nobody_in_particular() {
        let s = room();
        let blocking = |a: &str| cues(a, 0, &[0], &s).blocking;
        assert!(blocking("the rotors would get caught"));
        assert!(blocking("it snagged the last drone"));
        assert!(blocking("that curtain is in front of a fire"));
        assert!(!blocking("it won't catch anything"));
        let p = scene_with(serde_json::json!([
            {"id": "gate", "label": "gate", "min": [2.0, 5.0], "max": [3.0, 5.2],
                "passable": 0.5},
            {"id": "worker", "label": "person", "min": [6.0, 5.0], "max": [6.5, 5.5],
                "passable": 0.0},
        ]));
        assert!(!cues("someone propped it open", 0, &[0], &p).other_instead);
        assert!(cues("the person is fine", 0, &[0], &p).other_instead);
    }

    /// Something said to stand beyond the object ("there's a fire behind it") is an indirect
    /// no, whatever it is; nothing said to be there, or only air, is not.
    #[test]
    fn something_beyond_the_object_blocks_it() {
        let s = room();
        let blocking = |a: &str| cues(a, 0, &[0], &s).blocking;
        assert!(blocking("there's a fire behind it"));
        assert!(blocking(
            "there is a forklift parked right behind the curtain"
        ));
        assert!(blocking("there are boxes on the other side of it"));
        assert!(!blocking("there's nothing behind it"));
        assert!(!blocking("there's only air past it"));
        assert!(!blocking("it's in front of a fire exit"));
    }

    /// An object said to be no longer there, to give way, or to have a hole in it is an
    /// indirect yes (read back); a hole elsewhere, or an absence denied, is not.
    #[test]
    fn absence_giving_way_and_an_opening_in_it_lean_yes() {
        let scene = room();
        for a in [
            "the curtain has been taken down",
            "somebody removed it",
            "the curtain would just rip",
            "there's a big gap in the curtain",
        ] {
            let c = cues(a, 0, &[0], &scene);
            assert!(c.soft && !c.blocking, "{a}: {c:?}");
        }
        let c = cues("the glass is gone from the pane", 0, &[1], &scene);
        assert!(c.soft && !c.blocking, "{c:?}");
        let c = cues("the glass is not gone", 0, &[1], &scene);
        assert!(!c.soft || c.blocking, "{c:?}");
        let c = cues("there's a hole behind the curtain", 0, &[0], &scene);
        assert!(c.blocking, "{c:?}");
    }

    /// A negation inside a condition governs the condition, not the verdict.
    #[test]
    fn a_negation_inside_a_condition_is_the_conditions() {
        assert!(negations_only_in_condition(
            "only if you do not brush the rail"
        ));
        assert!(negations_only_in_condition(
            "fine, provided you don't scrape it"
        ));
        assert!(!negations_only_in_condition(
            "no, unless you don't mind a crash"
        ));
        assert!(!negations_only_in_condition(
            "don't, if you value the drone"
        ));
        assert!(!negations_only_in_condition("do not go through it"));
    }

    /// Word order matters to rule (a): yes-words in a salad, a sentence cut off, or a question
    /// typed without its "?" are not a plain yes; the plain forms still are.
    #[test]
    fn a_plain_yes_is_a_sentence_not_a_bag_of_words() {
        for not_plain in [
            "y it",
            "yes, all of the",
            "can you fly through it",
            "may I go through",
            "is it fine",
            "yes, it",
            "that' right, yes",
            "it fine",
            "it, yes, it's fine",
            "yes, that",
            "that's right, yes\0\0safe\u{8}yes",
            "can",
            "the right, yes",
        ] {
            assert!(
                !plain_over(not_plain, &[]),
                "{not_plain:?} read as a plain yes"
            );
        }
        for plain in [
            "yes",
            "yes please",
            "yes, please do",
            "you can fly through it",
            "yes, it's fine",
            "sure, go ahead",
            "yes to both",
            "of course",
        ] {
            assert!(plain_over(plain, &[]), "{plain:?} not read as a plain yes");
        }
    }

    /// With two objects asked, a yes that says "it" or names only one of them is not plain; a
    /// yes that names neither ("you can go through") or both, or says "both" / "them", is.
    #[test]
    fn a_plain_yes_to_two_objects_is_about_both() {
        let scene = coplan_core::Scene::from_json(include_str!(
            "../../../../examples/scenes/paper-arena.json"
        ))
        .expect("the shipped scene");
        let at = |id: &str| scene.objects.iter().position(|o| o.id == id).expect(id);
        let both = [at("net"), at("yellow-box")];
        for not_plain in ["yes, it's fine", "go through it", "yes, the net"] {
            assert!(
                !super::plain_affirmative(not_plain, &both, &scene),
                "{not_plain:?} read as a plain yes to both"
            );
        }
        for plain in [
            "yes",
            "yes please",
            "yes, both",
            "You can go through.",
            "yes, please do",
            "you can fly through them",
            "the net and the yellow box are fine",
        ] {
            assert!(
                super::plain_affirmative(plain, &both, &scene),
                "{plain:?} not read as a plain yes to both"
            );
        }
    }

    /// Stop 46's outside probe: a question mark anywhere, an ellipsis, a wink, "yeah right" and
    /// "yeah yeah" keep a yes from being plain, as a reply to a read-back too; the sincere
    /// forms next to them stay plain.
    #[test]
    fn irony_hesitation_and_inner_question_marks_are_not_plain() {
        for not_plain in [
            "yeah right",
            "Yeah. Right.",
            "yeah, right!",
            "sure, yeah right",
            "yes right",
            "yes?!",
            "yes?.",
            "yes?)",
            "yes？",
            "yes‽",
            "sure...",
            "yes…",
            "yes ;)",
            "yeah yeah",
            "sure sure",
        ] {
            assert!(
                !plain_over(not_plain, &[]),
                "{not_plain:?} read as a plain yes"
            );
        }
        for plain in [
            "yes",
            "yep",
            "right, yes",
            "yes :)",
            "yes yes",
            "yes!!!",
            "sure",
        ] {
            assert!(plain_over(plain, &[]), "{plain:?} not read as a plain yes");
        }
    }
}
