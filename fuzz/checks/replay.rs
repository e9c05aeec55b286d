//! The `plan --record` JSON lines that `coplan plan --replay` reads
//! (`coplan_dialogue::session::replay`): every accepted event written back as JSON reads the
//! same event; the replayed answers are, in order, the human's turns about a question after the
//! last session event; a refused text is refused naming a line, or for having no session.
//! Shared by the `replay` fuzz target and the dialogue crate's stable replay.

use coplan_dialogue::session::replay::{events, replayed, ReplayError};
use coplan_dialogue::{Event, Speaker};

/// Runs one input; panics only on a broken invariant.
pub fn run(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let all = match events(text) {
        Ok(all) => all,
        Err(ReplayError::BadLine { line, .. }) => {
            assert!(line >= 1 && line <= text.lines().count(), "line {line}");
            return;
        }
        Err(e) => panic!("events refused with {e}"),
    };
    for e in &all {
        let json = serde_json::to_string(e).expect("an event writes as JSON");
        let again: Event = serde_json::from_str(&json)
            .unwrap_or_else(|err| panic!("{json} does not read back: {err}"));
        assert_eq!(&again, e, "the event changed through JSON: {json}");
    }
    let last = all.iter().rposition(|e| matches!(e, Event::Session(_)));
    match (replayed(text), last) {
        (Ok(r), Some(i)) => {
            let Event::Session(info) = &all[i] else {
                unreachable!("rposition found a session")
            };
            assert_eq!(r.instruction, info.instruction);
            let answers: Vec<&str> = all[i..]
                .iter()
                .filter_map(|e| match e {
                    Event::Turn(t) if t.speaker == Speaker::Human && t.about.is_some() => {
                        Some(t.text.as_str())
                    }
                    _ => None,
                })
                .collect();
            assert_eq!(r.answers, answers);
        }
        (Err(ReplayError::NoSession), None) => {}
        (r, last) => panic!("replayed {r:?} with the last session at {last:?}"),
    }
}
