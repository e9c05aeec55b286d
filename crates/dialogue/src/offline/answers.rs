//! Answer text → a reading per asked object (passability), and the phrase pass every answer
//! reader shares (the choice among candidates is `choice`).
//!
//! Both readers first keep only what follows the operator's last correction ("the blue one? no
//! wait, the black one"), then rewrite phrases into markers, longest and most specific first:
//! "I don't know" forms, idioms whose words look negative but mean yes ("no problem", "not
//! blocked"), negations with the words they govern ("can't go through", "not safe"), route
//! words that mean "do not pass" ("go around it", "avoid"), hedges ("I think", "probably"), and
//! only then single yes and no words. A passability answer is then split into clauses and each
//! clause's verdict goes to the asked objects it names, to every asked object when it names none
//! (a pronoun, or nothing), and to nobody when it names another object of the scene. A passable
//! reading is *hedged* whenever it was not said plainly about that very object: a hedge word, a
//! trailing "?", a yes inferred by elimination ("yes, but not the smoke" about the fire), or a
//! yes together with "not sure". The session's safety rule reads a hedged passable back before
//! the robot relies on it; nothing here can make an object passable on its own.

use coplan_core::lexicon::{
    canonical_colour, canonical_label, has_phrase, object_label, says_unknown, words, AFFIRMATIVE,
    NEGATIVE, UNKNOWN_PHRASES,
};
use coplan_core::{Answer, Object, Scene};

use crate::backend::Reading;

/// Markers the phrase pass writes in place of the words it read.
const YES: &str = "⟨yes⟩";
const NO: &str = "⟨no⟩";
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
enum Verdict {
    Yes,
    No,
    Unknown,
}

/// The clause's verdict and whether it was hedged. A yes after "not sure" ("not sure it's
/// safe") is an unknown; a yes before it ("yes, not sure though") a hedged yes.
fn clause_verdict(ws: &[String]) -> (Option<Verdict>, bool, bool) {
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

/// How strongly the words name object `o`: its id 8, its colour 4, its kind 1 plus one per word
/// of its own label said as a phrase ("the injured person" names the object labelled "injured
/// person" more strongly than the one labelled "person"), summed.
pub(super) fn mention_score(ws: &[String], o: &Object) -> u8 {
    let (id, colour, label) = mentions(ws, o);
    let own = words(&o.label);
    let phrase = if !own.is_empty() && has_phrase(&ws.join(" "), &own.join(" ")) {
        own.len().min(3) as u8
    } else {
        0
    };
    8 * id as u8 + 4 * colour as u8 + if label { 1 + phrase } else { 0 }
}

/// Words that name object `o`: its id (with `-` as spaces), colour and label. Words that name
/// another colour than `o`'s do not name `o` ("the blue box" is not the yellow box).
pub(super) fn mentions(answer_words: &[String], o: &Object) -> (bool, bool, bool) {
    // "the tarp's fine": a possessive or a contracted "is" after a name is the name.
    let stems: Vec<String> = answer_words
        .iter()
        .map(|w| w.strip_suffix("'s").unwrap_or(w).to_string())
        .collect();
    let answer_words = stems.as_slice();
    let joined = format!(" {} ", answer_words.join(" "));
    let id = o.id.to_lowercase().replace(['-', '_'], " ");
    let id_hit = joined.contains(&format!(" {id} "))
        || joined.contains(&format!(" {} ", o.id.to_lowercase()));
    let own = o.color.as_deref().and_then(canonical_colour);
    let said: Vec<&str> = answer_words
        .iter()
        .filter_map(|w| canonical_colour(w))
        .collect();
    if !id_hit && own.is_some() && !said.is_empty() && !said.iter().any(|c| Some(*c) == own) {
        return (false, false, false);
    }
    let colour_hit = o
        .color
        .as_deref()
        .and_then(canonical_colour)
        .is_some_and(|c| answer_words.iter().any(|w| canonical_colour(w) == Some(c)));
    let label = object_label(o);
    let label_hit = answer_words
        .iter()
        .any(|w| canonical_label(w).is_some_and(|c| c == label) || *w == label);
    (id_hit, colour_hit, label_hit)
}

/// Whether the words name an object of the scene by its id or label (not by colour alone).
pub(super) fn names_by_kind(ws: &[String], o: &Object) -> bool {
    let (id, _, label) = mentions(ws, o);
    id || label
}

/// Pronouns that stand for one object: with several objects asked, a yes about "it" is an
/// inference about which one.
const SINGULAR: &[&str] = &["it", "it's", "its", "this", "that", "that's"];

/// Reads a passability answer, one reading per asked object.
pub fn offline_passability(answer: &str, objects: &[usize], scene: &Scene) -> Vec<Reading> {
    let n = objects.len();
    let text = after_correction(answer);
    if text.trim() == "?" || answer.trim() == "?" {
        return vec![Reading::clear(Answer::Unknown); n];
    }
    let all_ws = words(&text);
    if all_ws.is_empty() {
        return vec![Reading::UNREADABLE; n];
    }
    let joined = all_ws.join(" ");
    // Whole-answer forms.
    if ["neither", "none", "no to all", "none of them", "not any"]
        .iter()
        .any(|p| has_phrase(&joined, p))
        && !marked_clause(&text).iter().any(|w| w == YES)
    {
        return vec![Reading::clear(Answer::Blocked); n];
    }
    let mut st = Clauses {
        objects,
        scene,
        only: all_ws.iter().any(|w| w == "only" || w == "just"),
        question_mark: text.trim_end().ends_with('?'),
        out: vec![None; n],
        unassigned: Vec::new(),
        conflict: false,
        pending: Vec::new(),
        last: None,
    };
    let clauses = clauses_of(&text);
    for c in &clauses {
        st.read(c);
    }
    if st.conflict && clauses.len() == 1 {
        return vec![Reading::UNREADABLE; n];
    }
    let singular = SINGULAR.iter().any(|w| all_ws.iter().any(|x| x == w));
    st.finish(singular)
}

/// The answer's clauses, at punctuation and at the words that join clauses.
fn clauses_of(text: &str) -> Vec<String> {
    let mut t = text.to_lowercase();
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

/// Words that make a clause without a verdict repeat the one before ("the vines too").
const ELLIPSIS: &[&str] = &["too", "also", "either", "same", "likewise", "well", "so"];

/// The readings of a passability answer as its clauses are read, one by one.
struct Clauses<'a> {
    objects: &'a [usize],
    scene: &'a Scene,
    /// "only the net": the named ones as said, the others the opposite.
    only: bool,
    question_mark: bool,
    out: Vec<Option<Reading>>,
    /// The verdicts of the clauses that named no object.
    unassigned: Vec<(Verdict, bool)>,
    /// A clause said yes and no at once.
    conflict: bool,
    /// Objects named without a verdict, waiting for the next clause's ("the smoke and the net
    /// are fine": both fine).
    pending: Vec<usize>,
    /// The last verdict a clause gave.
    last: Option<(Verdict, bool)>,
}

impl Clauses<'_> {
    /// The asked objects a clause names: the best-matching ones (an id beats a colour, a colour
    /// a bare label), so "the grey smoke" does not also name the black smoke.
    fn named(&self, cw: &[String]) -> Vec<usize> {
        let score = |k: usize| mention_score(cw, &self.scene.objects[self.objects[k]]);
        let best = (0..self.objects.len()).map(score).max().unwrap_or(0);
        if best == 0 {
            return Vec::new();
        }
        (0..self.objects.len())
            .filter(|&k| score(k) == best)
            .collect()
    }

    fn read(&mut self, c: &str) {
        let cw = words(c);
        let (mut v, hedged, clash) = clause_verdict(&marked_clause(c));
        self.conflict |= clash;
        let mut hedged = hedged || self.question_mark;
        let named = self.named(&cw);
        if named.is_empty() {
            // About another object of the scene: it says nothing about the asked ones.
            let other = self
                .scene
                .objects
                .iter()
                .enumerate()
                .any(|(i, o)| !self.objects.contains(&i) && names_by_kind(&cw, o));
            if let (false, Some(v)) = (other, v) {
                self.unassigned.push((v, hedged));
            }
            if let Some(v) = v {
                self.last = Some((v, hedged));
            }
            return;
        }
        if v.is_none() && cw.iter().any(|w| ELLIPSIS.contains(&w.as_str())) {
            // "the curtain is ok, and the vines too": the verdict before, inferred (hedged).
            if let Some((lv, _)) = self.last {
                v = Some(lv);
                hedged = true;
            }
        }
        let named: Vec<usize> = if v.is_some() {
            let mut all = std::mem::take(&mut self.pending);
            all.extend(named);
            all.sort_unstable();
            all.dedup();
            all
        } else if !self.only {
            self.pending.extend(named);
            return;
        } else {
            named
        };
        if let Some(v) = v {
            self.last = Some((v, hedged));
        }
        for k in named {
            self.assign(k, v, hedged);
        }
    }

    /// Gives asked object `k` the clause's verdict; two clauses that disagree about one object
    /// leave it unreadable.
    fn assign(&mut self, k: usize, v: Option<Verdict>, hedged: bool) {
        let passable = Some(Reading {
            answer: Some(Answer::Passable),
            hedged,
        });
        let r = match v {
            Some(Verdict::Yes) => passable,
            Some(Verdict::No) => Some(Reading::clear(Answer::Blocked)),
            Some(Verdict::Unknown) => Some(Reading::clear(Answer::Unknown)),
            None if self.only => passable,
            None => None,
        };
        self.out[k] = match (self.out[k], r) {
            (Some(a), Some(b)) if a.answer != b.answer => Some(Reading::UNREADABLE),
            (prev, None) => prev,
            (_, r) => r,
        };
    }

    /// The readings once every clause is read: "only" makes the unnamed ones the opposite; what
    /// no clause named gets the verdict of the clauses that named nothing.
    fn finish(mut self, singular: bool) -> Vec<Reading> {
        let n = self.objects.len();
        let named_any = self.out.iter().any(|r| r.is_some());
        if self.only && named_any {
            // A passable inferred this way is hedged.
            let said: Option<Answer> = self.out.iter().flatten().find_map(|r| r.answer);
            for r in self.out.iter_mut().filter(|r| r.is_none()) {
                *r = match said {
                    Some(Answer::Passable) => Some(Reading::clear(Answer::Blocked)),
                    Some(Answer::Blocked) => Some(Reading::hedged(Answer::Passable)),
                    _ => None,
                };
            }
        }
        let combined = combine(&self.unassigned);
        for r in self.out.iter_mut().filter(|r| r.is_none()) {
            *r = match combined {
                Some((Verdict::Yes, hedged)) => Some(Reading {
                    answer: Some(Answer::Passable),
                    // A yes about nothing in particular is plain for a single object, or for
                    // all of them ("yes", "yes, both"); a yes left over for the objects other
                    // clauses did not name, or about "it" with several asked, is an inference.
                    hedged: hedged || (n > 1 && (named_any || singular)),
                }),
                Some((Verdict::No, _)) => Some(Reading::clear(Answer::Blocked)),
                Some((Verdict::Unknown, _)) => Some(Reading::clear(Answer::Unknown)),
                None => None,
            };
        }
        self.out
            .into_iter()
            .map(|r| r.unwrap_or(Reading::UNREADABLE))
            .collect()
    }
}

/// The verdict of the clauses that named no object: a yes with a no is a conflict; a yes with an
/// unknown a hedged yes; a no with an unknown a no.
fn combine(vs: &[(Verdict, bool)]) -> Option<(Verdict, bool)> {
    let yes = vs.iter().any(|v| v.0 == Verdict::Yes);
    let no = vs.iter().any(|v| v.0 == Verdict::No);
    let unknown = vs.iter().any(|v| v.0 == Verdict::Unknown);
    let hedged = vs.iter().any(|v| v.1);
    match (yes, no, unknown) {
        (true, true, _) => None,
        (true, false, u) => Some((Verdict::Yes, hedged || u)),
        (false, true, _) => Some((Verdict::No, false)),
        (false, false, true) => Some((Verdict::Unknown, false)),
        (false, false, false) => None,
    }
}

/// Whether a reply to a read-back ("I understood that I can fly through the net. Is that
/// right?") confirms it: `Some(true)` only for a plain yes, `Some(false)` for a no, `None` for
/// anything else. A hedge, an "I don't know" or a mixed answer never confirms.
pub fn confirmation(reply: &str) -> Option<bool> {
    if super::plain::plain_over(reply, &[]) {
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

/// Whether the answer hedges ("I think", "probably", "maybe", a trailing "?"), by the same phrase
/// pass the passability and choice readers use.
pub fn hedged(answer: &str) -> bool {
    answer.trim_end().ends_with('?') || marked_clause(answer).iter().any(|w| w == HEDGE)
}
