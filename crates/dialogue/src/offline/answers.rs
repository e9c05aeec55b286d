//! Answer text → a reading per asked object (passability).
//!
//! After the shared phrase pass (`phrases`), a passability answer is split into clauses and each
//! clause's verdict goes to the asked objects it names, to every asked object when it names none
//! (a pronoun, or nothing), and to nobody when it names another object of the scene; a clause
//! with no verdict but "too" or "so" repeats the one before. A passable reading is *hedged*
//! whenever it was not said plainly about that very object: a hedge word, a trailing "?", a yes
//! inferred by elimination ("yes, but not the smoke" about the fire), or a yes together with "not
//! sure". The session's safety rule reads a hedged passable back before the robot relies on it;
//! nothing here can make an object passable on its own.

use coplan_core::lexicon::{has_phrase, words};
use coplan_core::{Answer, Scene};

use super::names::{names_by_kind, naming_strength};
use super::phrases::{
    after_correction, clause_verdict, clauses_of, has_question_mark, marked_clause, Verdict, YES,
};
use crate::backend::Reading;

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
        question_mark: has_question_mark(&text),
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
        // "the curtain's fine, the sheet isn't", about a strip curtain and a plastic sheet of one
        // kind: each clause is about the object its own word names.
        let score = |k: usize| naming_strength(cw, &self.scene.objects[self.objects[k]]);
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
