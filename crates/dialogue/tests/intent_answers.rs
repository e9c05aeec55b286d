//! The mode-2 answer reader as a property (beyond the paper: "which task are you taking?"):
//! whatever the operator says, the robot goes by a task only when the answer names it, or is a
//! plain yes to the task a confirmation names; "not taking" only about the task a confirmation
//! names; and any "don't know" changes nothing. A plain yes is mode 1's (`offline::confirmation`). Every front end (web, ROS, simulator) reads
//! answers with this reader, so the property holds for all of them.

use coplan_core::escalate::{Ask, Reply};
use coplan_core::lexicon::{has_phrase, says_unknown, words};
use coplan_dialogue::intent_question::read_reply;
use coplan_dialogue::offline::confirmation;
use proptest::prelude::*;

const IDS: [&str; 4] = ["black-box", "blue-box", "person", "net"];

/// Words an answer is made of: the tasks' words, yes/no words, negations, hedges and fillers.
const VOCABULARY: [&str; 24] = [
    "the", "black", "blue", "box", "person", "net", "yes", "no", "not", "nope", "maybe", "i",
    "think", "taking", "i'm", "don't", "know", "sure", "yeah", "that", "one", "or", "and", "red",
];

fn ids() -> Vec<String> {
    IDS.map(String::from).to_vec()
}

fn spoken(id: &str) -> String {
    words(&id.replace('-', " ")).join(" ")
}

fn ask() -> impl Strategy<Value = Ask> {
    prop_oneof![
        (0..IDS.len()).prop_map(Ask::Confirm),
        (0..IDS.len(), 0..IDS.len())
            .prop_filter("two tasks", |(a, b)| a != b)
            .prop_map(|(a, b)| Ask::Choose(a, b)),
    ]
}

fn answer() -> impl Strategy<Value = String> {
    prop::collection::vec(prop::sample::select(VOCABULARY.to_vec()), 1..8)
        .prop_map(|ws| ws.join(" "))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn a_task_counts_only_when_the_answer_says_it(ask in ask(), text in answer()) {
        let ids = ids();
        let ws = words(&text);
        let said = ws.join(" ");
        let reply = read_reply(ask, &text, &ids);
        match reply {
            Reply::Taking(i) => {
                let named = has_phrase(&said, &spoken(&ids[i]));
                // A plain yes by mode 1's read-back rule, the one rule every reader shares.
                let confirmed = ask == Ask::Confirm(i) && confirmation(&text) == Some(true);
                prop_assert!(named || confirmed, "{ask:?} {text:?} read as {reply:?}");
            }
            Reply::NotTaking(i) => {
                prop_assert_eq!(ask, Ask::Confirm(i), "{:?} read as {:?}", text, reply);
            }
            Reply::DontKnow => {}
        }
        if says_unknown(&ws) {
            prop_assert_eq!(reply, Reply::DontKnow, "{:?}", text);
        }
    }

    /// Two tasks named (neither inside the other's name) is no answer.
    #[test]
    fn two_tasks_named_is_no_answer(ask in ask(), a in 0..IDS.len(), b in 0..IDS.len()) {
        prop_assume!(a != b);
        let (sa, sb) = (spoken(IDS[a]), spoken(IDS[b]));
        prop_assume!(!has_phrase(&sa, &sb) && !has_phrase(&sb, &sa));
        let text = format!("the {sa} or the {sb}");
        prop_assert_eq!(read_reply(ask, &text, &ids()), Reply::DontKnow, "{}", text);
    }
}
