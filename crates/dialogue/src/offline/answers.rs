//! Answer text → a choice among candidates, or a passability reading per asked object.

use coplan_core::lexicon::{
    canonical_label, object_label, says_unknown, words, AFFIRMATIVE, ANY_PHRASES, NEGATIVE,
    NO_CUES, ORDINALS, YES_CUES,
};
use coplan_core::{Answer, Object, Scene};

use super::normalise_colour;
use crate::backend::Choice;

/// Words that name object `o`: its id (with `-` as spaces), colour and label.
fn mentions(answer_words: &[String], o: &Object) -> (bool, bool, bool) {
    let joined = format!(" {} ", answer_words.join(" "));
    let id = o.id.to_lowercase().replace(['-', '_'], " ");
    let id_hit = joined.contains(&format!(" {id} "))
        || joined.contains(&format!(" {} ", o.id.to_lowercase()));
    let colour_hit = o.color.as_ref().is_some_and(|c| {
        answer_words
            .iter()
            .any(|w| normalise_colour(w) == normalise_colour(c))
    });
    let label = object_label(o);
    let label_hit = answer_words
        .iter()
        .any(|w| canonical_label(w).is_some_and(|c| c == label) || *w == label);
    (id_hit, colour_hit, label_hit)
}

fn is_unknown(ws: &[String]) -> bool {
    says_unknown(ws)
}

/// Reads a "which one" answer.
pub fn offline_choice(answer: &str, candidates: &[usize], scene: &Scene) -> Choice {
    let ws = words(answer);
    if answer.trim() == "?" || is_unknown(&ws) {
        return Choice::Unknown;
    }
    let t = format!(" {} ", ws.join(" "));
    if ANY_PHRASES.iter().any(|p| t.contains(&format!(" {p} "))) {
        return Choice::Any;
    }
    for &(w, k) in ORDINALS {
        if ws.iter().any(|x| x == w) && k < candidates.len() {
            return Choice::Object(candidates[k]);
        }
    }
    if ws.iter().any(|x| x == "last") {
        if let Some(&c) = candidates.last() {
            return Choice::Object(c);
        }
    }
    // Score candidates: id 4, colour 2, label 1; a "not" right before a mention excludes it.
    let mut scores: Vec<(usize, i32)> = candidates
        .iter()
        .map(|&c| {
            let (id, colour, label) = mentions(&ws, &scene.objects[c]);
            (c, 4 * id as i32 + 2 * colour as i32 + label as i32)
        })
        .collect();
    if t.contains(" not ") {
        // "not the yellow one, the black one": drop what follows "not" up to the next comma.
        let neg: Vec<String> = answer
            .to_lowercase()
            .split(',')
            .filter(|c| c.contains("not "))
            .flat_map(words)
            .collect();
        for (c, s) in scores.iter_mut() {
            let (id, colour, _) = mentions(&neg, &scene.objects[*c]);
            if id || colour {
                *s = -1;
            }
        }
    }
    let best = scores.iter().map(|s| s.1).max().unwrap_or(0);
    let winners: Vec<usize> = scores.iter().filter(|s| s.1 == best).map(|s| s.0).collect();
    if best > 0 && winners.len() == 1 {
        Choice::Object(winners[0])
    } else {
        Choice::Unreadable
    }
}

fn is_yes(w: &str) -> bool {
    AFFIRMATIVE.contains(&w) || YES_CUES.contains(&w)
}

fn is_no(w: &str) -> bool {
    NEGATIVE.contains(&w) || NO_CUES.contains(&w)
}

fn polarity(ws: &[String]) -> Option<bool> {
    if is_unknown(ws) {
        return None;
    }
    let neg = ws.iter().any(|w| is_no(w));
    let pos = ws.iter().any(|w| is_yes(w));
    if neg {
        Some(false)
    } else if pos {
        Some(true)
    } else {
        None
    }
}

/// Reads a passability answer, per asked object.
pub fn offline_passability(answer: &str, objects: &[usize], scene: &Scene) -> Vec<Option<Answer>> {
    let all_ws = words(answer);
    let mut out: Vec<Option<Answer>> = vec![None; objects.len()];
    if answer.trim() == "?" {
        return vec![Some(Answer::Unknown); objects.len()];
    }
    let t = format!(" {} ", all_ws.join(" "));
    // Whole-answer forms.
    if t.contains(" neither ") || t.contains(" none ") || t.contains(" no to all ") {
        return vec![Some(Answer::Blocked); objects.len()];
    }
    let everything = [
        " both ",
        " all of them ",
        " all ",
        " each of them ",
        " everything ",
    ]
    .iter()
    .any(|p| t.contains(p));
    if everything && polarity(&all_ws) == Some(true) && !t.contains(" only ") {
        return vec![Some(Answer::Passable); objects.len()];
    }
    // Per-clause reading: "the net yes, but not the smoke", "only the net".
    let mut text = answer.to_lowercase();
    for sep in [";", " but ", " and ", " while ", " whereas "] {
        text = text.replace(sep, ",");
    }
    let clauses: Vec<Vec<String>> = text
        .split(',')
        .map(words)
        .filter(|w| !w.is_empty())
        .collect();
    let mut unassigned_polarity: Option<Option<bool>> = None;
    for ws in &clauses {
        // The objects this clause names: the best-matching ones (an id beats a colour, a colour
        // beats a bare label), so "the grey smoke" does not also name the black smoke.
        let score = |o: usize| {
            let (id, colour, label) = mentions(ws, &scene.objects[o]);
            4 * id as u8 + 2 * colour as u8 + label as u8
        };
        let best = objects.iter().map(|&o| score(o)).max().unwrap_or(0);
        let named: Vec<usize> = if best == 0 {
            Vec::new()
        } else {
            (0..objects.len())
                .filter(|&k| score(objects[k]) == best)
                .collect()
        };
        let only = ws.iter().any(|w| w == "only");
        let pol = polarity(ws).or(only.then_some(true));
        let unknown = is_unknown(ws);
        if named.is_empty() {
            unassigned_polarity = Some(if unknown { None } else { pol });
            continue;
        }
        for k in named {
            out[k] = if unknown {
                Some(Answer::Unknown)
            } else {
                pol.map(|p| if p { Answer::Passable } else { Answer::Blocked })
            };
        }
    }
    if t.contains(" only ") {
        // "only the net": the named ones as said, the rest the opposite.
        let said: Vec<bool> = out
            .iter()
            .filter_map(|a| a.map(|a| a == Answer::Passable))
            .collect();
        if let Some(&p) = said.first() {
            for a in out.iter_mut() {
                if a.is_none() {
                    *a = Some(if p { Answer::Blocked } else { Answer::Passable });
                }
            }
        }
    }
    // A bare "yes" / "no" with nothing named applies to every object still open.
    if let Some(p) = unassigned_polarity {
        let any_named = out.iter().any(|a| a.is_some());
        if !any_named || clauses.len() > 1 {
            for a in out.iter_mut() {
                if a.is_none() {
                    *a = match p {
                        Some(true) => Some(Answer::Passable),
                        Some(false) => Some(Answer::Blocked),
                        None if is_unknown(&all_ws) => Some(Answer::Unknown),
                        None => None,
                    };
                }
            }
        }
    }
    out
}
