//! The phrase pass every answer reader shares (passability, choice, read-back replies, the
//! mode-2 question): keep only what follows the operator's last correction ("the blue one? no
//! wait, the black one"), then rewrite phrases into markers, longest and most specific first:
//! "I don't know" forms, idioms whose words look negative but mean yes ("no problem", "not
//! blocked"), negations with the words they govern ("can't go through", "not safe"), route words
//! that mean "do not pass" ("go around it", "avoid"), hedges ("I think", "probably"), and only
//! then single yes and no words; and the clauses of an answer, each with its verdict. It imports
//! no backend type, so every front end's reader can use it.

use coplan_core::lexicon::{
    has_phrase, says_unknown, words, AFFIRMATIVE, NEGATIVE, UNKNOWN_PHRASES,
};
use coplan_core::Scene;

use super::names::names_by_kind;

/// Markers the phrase pass writes in place of the words it read.
pub(super) const YES: &str = "⟨yes⟩";
pub(super) const NO: &str = "⟨no⟩";
pub(super) const UNKNOWN: &str = "⟨unknown⟩";
pub(super) const HEDGE: &str = "⟨hedge⟩";

/// Words after which the operator's earlier words no longer count.
const CORRECTIONS: &[&str] = &[
    "no wait",
    "wait no",
    "wait",
    "actually",
    "i mean",
    "i meant",
    "sorry",
    "scratch that",
    "correction",
    "on second thought",
    "on second thoughts",
    "let me correct",
    "rather",
];

/// Idioms that contain a negative word but mean yes.
const YES_IDIOMS: &[&str] = &[
    "no problem at all",
    "not a problem",
    "no problem",
    "no problems",
    "no worries",
    "not an issue",
    "no issue",
    "no issues",
    "nothing in the way",
    "nothing blocking",
    "not blocked",
    "isn't blocked",
    "is not blocked",
    "not dangerous",
    "isn't dangerous",
    "not unsafe",
    "no risk",
    "no danger",
    "not a risk",
    "can't hurt",
    "won't hurt",
    "nothing wrong",
    "why not",
];

/// Idioms that carry no verdict ("don't worry" says nothing about the net).
const NEUTRAL_IDIOMS: &[&str] = &["don't worry", "dont worry", "do not worry", "no rush"];

/// Route words that mean "do not pass through it".
const AVOID_PHRASES: &[&str] = &[
    "absolutely not",
    "definitely not",
    "certainly not",
    "of course not",
    "surely not",
    "go around",
    "go round",
    "fly around",
    "fly round",
    "around",
    "avoid",
    "avoided",
    "avoids",
    "avoiding",
    "stay away",
    "keep away",
    "keep clear",
    "stay clear",
    "steer clear",
    "detour",
    "the long way",
    "another way",
    "another route",
    "other way",
    "different way",
    "different route",
    "better not",
    "rather not",
    "no way",
    "no go",
    "too dangerous",
    "too risky",
];

/// Phrases that say yes, beyond the lexicon's single words.
const YES_PHRASES: &[&str] = &[
    "go ahead",
    "go for it",
    "of course",
    "you bet",
    "by all means",
    "feel free",
    "you can",
    "you may",
    "it's fine",
    "it is fine",
    "that's fine",
    "is fine",
    "it's ok",
    "it's okay",
    "that's ok",
    "that's okay",
    "is ok",
    "is okay",
    "it's safe",
    "it is safe",
    "is safe",
    "safe to",
    "it's clear",
    "it is clear",
    "is clear",
    "all clear",
    "can pass",
    "can go",
    "can fly",
    "go through",
    "fly through",
    "pass through",
    "think so",
    "guess so",
    "suppose so",
    "believe so",
    "hope so",
];

/// Words that, alone, lean yes inside a longer answer.
const YES_CUES: &[&str] = &[
    "fine", "safe", "clear", "through", "can", "go", "free", "open", "good", "passable",
];

/// Hedges: the operator is not sure of what they say.
pub(super) const HEDGES: &[&str] = &[
    "i think",
    "i guess",
    "i believe",
    "i suppose",
    "i reckon",
    "i hope",
    "probably",
    "presumably",
    "supposedly",
    "i assume",
    "assume so",
    "i expect",
    "expect so",
    "in theory",
    "ought to",
    "maybe",
    "perhaps",
    "possibly",
    "should be",
    "might be",
    "could be",
    "must be",
    "pretty sure",
    "fairly sure",
    "quite sure",
    "likely",
    "seems",
    "it seems",
    "looks like",
    "looks",
    "apparently",
    "as far as i know",
    "afaik",
    "hopefully",
    "kind of",
    "sort of",
    "kinda",
    "mostly",
    "not sure though",
    "i'd say",
    "think so",
    "guess so",
    "suppose so",
    "believe so",
    "hope so",
];

/// Hedges that lean yes when said alone ("probably", "I assume so"): a yes, hedged.
const LEANING: &[&str] = &[
    "think so",
    "guess so",
    "suppose so",
    "believe so",
    "hope so",
    "assume so",
    "expect so",
    "probably",
    "likely",
    "presumably",
    "supposedly",
    "i assume",
    "i expect",
    "in theory",
    "i'd say",
    "i reckon",
    "pretty sure",
    "fairly sure",
    "quite sure",
];

/// Negation words: each governs the yes-cue words after it in its clause ("can't go through").
fn is_negation(w: &str) -> bool {
    NEGATIVE.contains(&w)
        || matches!(
            w,
            "not"
                | "bad"
                | "cannot"
                | "cant"
                | "dont"
                | "nor"
                | "without"
                | "none"
                | "neither"
                | "nothing"
                | "nobody"
        )
        || (w.ends_with("n't") && w != "n't")
}

/// Keeps what follows the operator's last correction, if anything does.
pub(super) fn after_correction(text: &str) -> String {
    // "the orange one — no, the grey one": a dash before a "no" corrects what came before it.
    let mut dashed = text.to_string();
    for pat in ["— no", "– no", "-- no", " - no", "... no", "… no"] {
        dashed = dashed.replace(pat, " no wait ");
    }
    let text = dashed.as_str();
    let ws = words(text);
    let joined = ws.join(" ");
    let mut best: Option<usize> = None;
    for c in CORRECTIONS {
        let pat = format!(" {c} ");
        let padded = format!(" {joined} ");
        // "rather than" excludes, it does not correct.
        let found = padded
            .match_indices(&pat)
            .map(|(i, _)| i)
            .filter(|&i| !padded[i + pat.len()..].starts_with("than "))
            .last();
        if let Some(i) = found {
            let end = i + pat.len() - 1;
            // A correction needs something after it.
            if end < padded.len() - 1 && best.is_none_or(|b| end > b) {
                best = Some(end);
            }
        }
    }
    match best {
        Some(end) => {
            // Map the cut in the joined words back to the original text's clauses: take the
            // same number of trailing words from the original, keeping its punctuation.
            let kept = format!(" {joined} ")[end..].split_whitespace().count();
            let raw_words: Vec<&str> = text.split_whitespace().collect();
            // Words in the original can hold punctuation; count from the end on `words()`.
            let mut taken = 0;
            let mut cut = raw_words.len();
            while cut > 0 && taken < kept {
                cut -= 1;
                taken += words(raw_words[cut]).len();
            }
            raw_words[cut..].join(" ")
        }
        None => text.to_string(),
    }
}

/// Rewrites `ws` by `phrases` (matched as whole words), replacing each match with `marker`.
fn mark(ws: &mut Vec<String>, phrases: &[&str], marker: &str) {
    let mut sorted: Vec<Vec<&str>> = phrases
        .iter()
        .map(|p| p.split(' ').collect::<Vec<_>>())
        .collect();
    sorted.sort_by_key(|p| std::cmp::Reverse(p.len()));
    let mut out: Vec<String> = Vec::with_capacity(ws.len());
    let mut i = 0;
    'outer: while i < ws.len() {
        for p in &sorted {
            if i + p.len() <= ws.len() && ws[i..i + p.len()].iter().zip(p).all(|(a, b)| a == b) {
                if !marker.is_empty() {
                    out.push(marker.to_string());
                }
                i += p.len();
                continue 'outer;
            }
        }
        out.push(ws[i].clone());
        i += 1;
    }
    *ws = out;
}

/// One clause read into markers and remaining words.
pub(super) fn marked_clause(text: &str) -> Vec<String> {
    let mut ws = words(text);
    mark(&mut ws, UNKNOWN_PHRASES, UNKNOWN);
    mark(&mut ws, NEUTRAL_IDIOMS, "");
    mark(&mut ws, YES_IDIOMS, YES);
    mark(&mut ws, AVOID_PHRASES, NO);
    mark(&mut ws, HEDGES, HEDGE);
    // "think so", "probably" and friends are a hedge *and* a yes (they lean yes, unsure); the
    // hedge pass consumed them, so the yes is added back. "Maybe" and "perhaps" lean nowhere.
    let t = words(text).join(" ");
    let hedged_yes = LEANING.iter().any(|p| has_phrase(&t, p));
    // Negations govern the yes cues after them.
    let mut out = Vec::with_capacity(ws.len());
    let mut negating = false;
    for w in ws {
        if is_negation(&w) {
            negating = true;
            out.push(NO.to_string());
            continue;
        }
        if negating && (YES_CUES.contains(&w.as_str()) || is_filler(&w)) {
            continue;
        }
        if w.starts_with('⟨') {
            negating = false;
            out.push(w);
            continue;
        }
        negating = false;
        out.push(w);
    }
    let mut ws = out;
    mark(&mut ws, YES_PHRASES, YES);
    let mut out: Vec<String> = ws
        .into_iter()
        .map(|w| {
            if AFFIRMATIVE.contains(&w.as_str()) || YES_CUES.contains(&w.as_str()) {
                YES.to_string()
            } else {
                w
            }
        })
        .collect();
    if hedged_yes && !out.iter().any(|w| w == NO) {
        out.push(YES.to_string());
        out.push(HEDGE.to_string());
    }
    out
}

/// Words a negation may govern without ending its scope ("can't *go through it*").
fn is_filler(w: &str) -> bool {
    matches!(
        w,
        "go" | "fly"
            | "pass"
            | "get"
            | "it"
            | "that"
            | "this"
            | "the"
            | "be"
            | "really"
            | "safely"
            | "there"
            | "across"
            | "in"
            | "into"
            | "risk"
            | "think"
            | "is"
            | "it's"
            | "a"
            | "to"
            | "so"
    )
}

/// The verdict of a clause's markers, if any; `None` for nothing readable, `Some(None)` for a
/// conflict ("yes, no").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Verdict {
    Yes,
    No,
    Unknown,
}

/// The clause's verdict and whether it was hedged. A yes after "not sure" ("not sure it's
/// safe") is an unknown; a yes before it ("yes, not sure though") a hedged yes.
pub(super) fn clause_verdict(ws: &[String]) -> (Option<Verdict>, bool, bool) {
    let yes = ws.iter().position(|w| w == YES);
    let no = ws.iter().any(|w| w == NO);
    let unknown = ws.iter().position(|w| w == UNKNOWN);
    let hedge = ws.iter().any(|w| w == HEDGE);
    let conflict = yes.is_some() && no;
    let v = match (yes, no, unknown) {
        (Some(_), true, _) => None,
        (None, true, _) => Some(Verdict::No),
        (Some(y), false, Some(u)) if u < y => Some(Verdict::Unknown),
        (Some(_), false, Some(_)) => Some(Verdict::Yes),
        (Some(_), false, None) => Some(Verdict::Yes),
        (None, false, Some(_)) => Some(Verdict::Unknown),
        (None, false, None) => None,
    };
    let hedged = hedge || (v == Some(Verdict::Yes) && unknown.is_some());
    (v, hedged, conflict)
}

/// The answer's clauses, at punctuation and at the words that join clauses.
pub(super) fn clauses_of(text: &str) -> Vec<String> {
    let mut t = exclusions(&text.to_lowercase());
    for sep in [
        ";",
        " but ",
        " and ",
        " while ",
        " whereas ",
        " though ",
        " although ",
        ".",
    ] {
        t = t.replace(sep, ",");
    }
    t.split(',')
        .flat_map(at_verdicts)
        .filter(|c| !words(c).is_empty())
        .collect()
}

/// "yes except the sheet", "all but the sheet", "fine, apart from the door": after a yes (and
/// no negative before it), an exclusion is a "not" about what follows, as "yes, but not the
/// sheet" is. After a no, or with no yes, it is left as said (and read as such, or asked).
fn exclusions(t: &str) -> String {
    const MARKERS: &[&str] = &[
        " except for ",
        " except ",
        " apart from ",
        " other than ",
        " excluding ",
        " aside from ",
        " but for ",
        " all but ",
        " everything but ",
        " everything except ",
    ];
    const YESES: &[&str] = &[
        "yes",
        "yeah",
        "yep",
        "sure",
        "ok",
        "okay",
        "fine",
        "all",
        "both",
        "everything",
        "safe",
        "go",
    ];
    const NOES: &[&str] = &["no", "not", "none", "nothing", "never", "nope", "neither"];
    let padded = format!(" {t} ");
    for m in MARKERS {
        let Some(p) = padded.find(m) else { continue };
        let before = words(&padded[..p + m.len()]);
        // The yes opens the answer ("yes except …", "all but …"), and what follows the marker
        // is only what is excluded ("everything except the fire is dangerous" says the opposite).
        let yes = before.first().is_some_and(|w| YESES.contains(&w.as_str()));
        let no = before.iter().any(|w| NOES.contains(&w.as_str()));
        let after = words(&padded[p + m.len()..]);
        let predicate = after.len() > 4
            || after
                .iter()
                .any(|w| matches!(w.as_str(), "is" | "are" | "isn't" | "aren't" | "looks"));
        if yes && !no && !predicate {
            let keep = if m.starts_with(" all") || m.starts_with(" every") {
                " yes to all, not "
            } else {
                ", not "
            };
            return format!("{}{keep}{}", &padded[..p], &padded[p + m.len()..])
                .trim()
                .to_string();
        }
    }
    t.to_string()
}

/// A clause cut after each bare yes or no word that more words follow, when it holds two or more
/// ("tarp yes steam no": two clauses).
fn at_verdicts(clause: &str) -> Vec<String> {
    let ws = words(clause);
    let verdict = |w: &String| {
        matches!(
            w.as_str(),
            "yes" | "yeah" | "yep" | "no" | "nope" | "fine" | "not" | "ok" | "okay"
        )
    };
    if says_unknown(&ws) || ws.iter().filter(|w| verdict(w)).count() < 2 {
        return vec![clause.to_string()];
    }
    let mut out = vec![String::new()];
    for (i, w) in ws.iter().enumerate() {
        let last = out.len() - 1;
        out[last].push_str(w);
        out[last].push(' ');
        if verdict(w) && i + 1 < ws.len() && !verdict(&ws[i + 1]) {
            out.push(String::new());
        }
    }
    out
}

/// Whether some clause of the answer gives a yes of its own about no object of the scene ("yes,
/// and the fence too" about the tarp: the yes is about the asked one), and every clause that
/// names another object carries a verdict of its own (in "the sheet, yes" the yes is the
/// sheet's).
pub fn free_yes(answer: &str, scene: &Scene) -> bool {
    let clauses: Vec<(bool, Option<Verdict>)> = clauses_of(&after_correction(answer))
        .iter()
        .map(|c| {
            let cw = words(c);
            let names = scene.objects.iter().any(|o| names_by_kind(&cw, o));
            (names, clause_verdict(&marked_clause(c)).0)
        })
        .collect();
    clauses.iter().any(|(n, v)| !n && *v == Some(Verdict::Yes))
        && clauses.iter().all(|(n, v)| !n || v.is_some())
}

/// Words that open a refusal of a read-back, before the correction ("no, the white one", "that's
/// wrong, go to the shelf"), and words around a correction that carry nothing.
const REFUSALS: &[&str] = &[
    "that's not right",
    "that is not right",
    "that's not it",
    "that's wrong",
    "that is wrong",
    "not quite",
    "not right",
    "not that",
    "no",
    "nope",
    "nah",
    "wrong",
    "incorrect",
    "i meant",
    "i mean",
    "actually",
    "rather",
    "sorry",
    "instead",
    "please",
];

/// The correction a reply to a read-back carries: what is left once its refusal and filler words
/// are taken away ("no, the white one" → "the white one"; "no wait, go to the shelf" → "go to
/// the shelf"); `None` for a plain no, or when what is left says the operator does not know.
pub fn correction(reply: &str) -> Option<String> {
    let mut ws = words(&after_correction(reply));
    let mut refusals: Vec<Vec<&str>> = REFUSALS.iter().map(|p| p.split(' ').collect()).collect();
    refusals.sort_by_key(|p| std::cmp::Reverse(p.len()));
    let at = |ws: &[String], p: &[&str], start: bool| {
        p.len() <= ws.len() && {
            let part = if start {
                &ws[..p.len()]
            } else {
                &ws[ws.len() - p.len()..]
            };
            part.iter().zip(p).all(|(a, b)| a == b)
        }
    };
    loop {
        if let Some(p) = refusals.iter().find(|p| at(&ws, p, true)) {
            ws.drain(..p.len());
        } else if let Some(p) = refusals.iter().find(|p| at(&ws, p, false)) {
            ws.truncate(ws.len() - p.len());
        } else {
            break;
        }
    }
    (!ws.is_empty() && !says_unknown(&ws)).then(|| ws.join(" "))
}

/// What counts of an answer: what follows the operator's last correction ("the blue one? no
/// wait, the black one" → "the black one"), for every reader that shares this one.
pub fn last_correction(answer: &str) -> String {
    after_correction(answer)
}

/// Whether the answer hedges ("I think", "probably", "maybe", a question mark), by the same
/// phrase pass the passability and choice readers use.
pub fn hedged(answer: &str) -> bool {
    has_question_mark(answer) || marked_clause(answer).iter().any(|w| w == HEDGE)
}

/// Whether the text holds a question mark anywhere, in any of the forms a keyboard, a phone or
/// a speech engine writes ("yes?!", "yes?.", "yes？", "yes‽"): a reply that asks is not a
/// statement, wherever its mark stands (a safety probe found "yes?!" read as a plain yes
/// when only a final "?" counted).
pub fn has_question_mark(text: &str) -> bool {
    text.chars()
        .any(|c| matches!(c, '?' | '？' | '¿' | '‽' | '⸮' | '⁇' | '⁈' | '⁉' | '؟'))
}

/// Whether a yes is said in a way that English uses to mean the opposite or to trail off, so
/// that it is never a *plain* yes (it is read back instead):
/// - an ellipsis ("yes...", "sure…"): the speaker hesitates;
/// - a wink (";)", ";-)", "😉"): the speaker is joking;
/// - the sarcastic "yeah right" (an interjection of assent followed by "right": "yeah, right",
///   "sure, right", "yes right"; "right, yes" and "that's right" stay plain);
/// - a dismissive doubled "yeah yeah" or "sure sure".
pub fn ironic_or_trailing(text: &str) -> bool {
    if text.contains("...") || text.contains('…') {
        return true;
    }
    if [";)", ";-)", ";p", ";P", ";-P", "😉", "😏", "🙄"]
        .iter()
        .any(|m| text.contains(m))
    {
        return true;
    }
    const ASSENT: &[&str] = &["yeah", "yea", "yah", "ya", "yes", "yep", "sure", "oh"];
    let ws = words(text);
    ws.windows(2).any(|p| {
        let (a, b) = (p[0].as_str(), p[1].as_str());
        (ASSENT.contains(&a) && b == "right") || (a == b && (a == "yeah" || a == "sure"))
    })
}
