//! The words of a mode-2 question (beyond the paper, `coplan_core::escalate`): "Are you taking
//! the blue box?" or "Which one are you taking: the blue box or the black box?", and the reading
//! of the answer, on the one lexicon every front end shares (its yes, no and "don't know" words).
//!
//! The reading goes through mode 1's answer reader (`crate::offline`): only what follows the
//! operator's last correction counts, a hedge is found by the same phrase pass, and a yes or no
//! to a confirmation is the same strict reading as a reply to a read-back (`confirmation`: only a
//! plain yes is a yes). An answer counts only when it clearly names one task (or, to a
//! confirmation, is a plain yes or no); anything else — two tasks, a hedge, a task that is not
//! one of ours — is "don't know", which changes nothing. The answer is evidence for the belief,
//! never an order, so an unclear one is simply not used.

use coplan_core::escalate::{Ask, Reply};
use coplan_core::lexicon::{has_phrase, says_unknown, words};

use crate::offline::phrases::{hedged, last_correction};
use crate::offline::plain::confirmation;

/// How a task is said: its id with `-` and `_` as spaces, after "the" (`blue-box` → "the blue
/// box").
pub fn task_phrase(id: &str) -> String {
    let name = id.replace(['-', '_'], " ");
    if name.starts_with("the ") {
        name
    } else {
        format!("the {name}")
    }
}

/// The question in words, tasks named by `ids`.
pub fn ask_text(ask: Ask, ids: &[String]) -> String {
    let name = |i: usize| {
        ids.get(i)
            .map_or_else(|| format!("task {i}"), |s| task_phrase(s))
    };
    match ask {
        Ask::Confirm(a) => format!("Are you taking {}?", name(a)),
        Ask::Choose(a, b) => format!("Which one are you taking: {} or {}?", name(a), name(b)),
    }
}

/// The read-back of an answer as it was understood, to say and show before it counts: the
/// operator hears what the robot will go by ("Understood: you are taking the blue box."), and
/// that an unclear answer changes nothing.
pub fn read_back(reply: Reply, ids: &[String]) -> String {
    let name = |i: usize| {
        ids.get(i)
            .map_or_else(|| format!("task {i}"), |s| task_phrase(s))
    };
    match reply {
        Reply::Taking(i) => format!("Understood: you are taking {}.", name(i)),
        Reply::NotTaking(i) => format!("Understood: you are not taking {}.", name(i)),
        Reply::DontKnow => "Not clear, so nothing changes: I will go by how you move.".into(),
    }
}

/// Reads the answer to `ask` about tasks named by `ids`.
pub fn read_reply(ask: Ask, text: &str, ids: &[String]) -> Reply {
    let text = last_correction(text);
    let text = text.as_str();
    let ws = words(&text.to_lowercase());
    if ws.is_empty() || says_unknown(&ws) || hedged(text) {
        return Reply::DontKnow;
    }
    let said = ws.join(" ");
    let spoken = |id: &str| words(&id.replace(['-', '_'], " ").to_lowercase()).join(" ");
    // Tasks named in full (every word of the id, in order).
    let named: Vec<usize> = (0..ids.len())
        .filter(|&i| {
            let name = spoken(&ids[i]);
            !name.is_empty() && has_phrase(&said, &name)
        })
        .collect();
    // A name inside a longer one that is also said ("box" in "blue box") is not a second task.
    let named: Vec<usize> = named
        .iter()
        .copied()
        .filter(|&i| {
            !named.iter().any(|&j| {
                j != i
                    && spoken(&ids[j]) != spoken(&ids[i])
                    && has_phrase(&spoken(&ids[j]), &spoken(&ids[i]))
            })
        })
        .collect();
    let negated = ws
        .iter()
        .any(|w| ["no", "not", "nope"].contains(&w.as_str()));
    match (named.as_slice(), ask) {
        // "No" (or "not the blue box") about the task the confirmation names.
        ([i], Ask::Confirm(a)) if *i == a && negated => Reply::NotTaking(a),
        // "Not the black box" says what the human is not doing, not what it is doing.
        ([i], _) if negated && not_before(&ws, &spoken(&ids[*i])) => Reply::DontKnow,
        // "The black box", or "no, the black box" to a confirmation about another task.
        ([i], _) => Reply::Taking(*i),
        ([], Ask::Confirm(a)) => match confirmation(text) {
            Some(true) => Reply::Taking(a),
            Some(false) => Reply::NotTaking(a),
            None => Reply::DontKnow,
        },
        _ => Reply::DontKnow,
    }
}

/// Whether "not" comes right before the name ("not black box", "not the black box").
fn not_before(ws: &[String], name: &str) -> bool {
    let said = ws.join(" ");
    has_phrase(&said, &format!("not {name}")) || has_phrase(&said, &format!("not the {name}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ids() -> Vec<String> {
        ["black-box", "blue-box", "person"]
            .map(String::from)
            .to_vec()
    }

    #[test]
    fn questions_name_the_tasks() {
        assert_eq!(
            ask_text(Ask::Confirm(1), &ids()),
            "Are you taking the blue box?"
        );
        assert_eq!(
            ask_text(Ask::Choose(1, 0), &ids()),
            "Which one are you taking: the blue box or the black box?"
        );
    }

    #[test]
    fn the_read_back_says_what_counts() {
        assert_eq!(
            read_back(Reply::Taking(1), &ids()),
            "Understood: you are taking the blue box."
        );
        assert_eq!(
            read_back(Reply::NotTaking(0), &ids()),
            "Understood: you are not taking the black box."
        );
        assert!(read_back(Reply::DontKnow, &ids()).contains("nothing changes"));
    }

    #[test]
    fn only_a_clear_answer_counts() {
        let r = |ask, t: &str| read_reply(ask, t, &ids());
        let choose = Ask::Choose(1, 0);
        let confirm = Ask::Confirm(1);
        assert_eq!(r(choose, "the black box"), Reply::Taking(0));
        assert_eq!(r(choose, "Blue box."), Reply::Taking(1));
        assert_eq!(r(choose, "I'm going to the person"), Reply::Taking(2));
        assert_eq!(r(confirm, "yes"), Reply::Taking(1));
        assert_eq!(r(confirm, "no"), Reply::NotTaking(1));
        assert_eq!(r(confirm, "no, not the blue box"), Reply::NotTaking(1));
        assert_eq!(r(confirm, "no, the black box"), Reply::Taking(0));
        // Unclear: nothing is used.
        assert_eq!(r(choose, "the blue box or the black box"), Reply::DontKnow);
        assert_eq!(r(choose, "I don't know yet"), Reply::DontKnow);
        assert_eq!(r(choose, "yes"), Reply::DontKnow);
        assert_eq!(r(choose, "the red box"), Reply::DontKnow);
        assert_eq!(r(choose, "not the black box"), Reply::DontKnow);
        assert_eq!(r(confirm, "maybe"), Reply::DontKnow);
        assert_eq!(r(choose, ""), Reply::DontKnow);
    }
}
