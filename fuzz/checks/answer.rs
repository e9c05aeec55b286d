//! The offline answer readers (`coplan_dialogue::offline`): for any text and any asked objects
//! of the paper's arena, `offline_passability` gives one reading per asked object,
//! `plain_affirmative` and `cues` answer, a read-back reply (`confirmation`) is at most one of
//! yes or no, and a choice (`offline_choice`) names one of the candidates offered, if any. The
//! input is the answer, then optionally a newline and a digit choosing the objects. Shared by
//! the `answer` fuzz target and dialogue's stable replay.

use coplan_core::Scene;
use coplan_dialogue::backend::Choice;
use coplan_dialogue::offline::{
    confirmation, cues, offline_choice, offline_passability, plain_affirmative,
};
use std::sync::OnceLock;

const SCENE: &str = include_str!("../../examples/scenes/paper-arena.json");

fn scene() -> &'static Scene {
    static S: OnceLock<Scene> = OnceLock::new();
    S.get_or_init(|| Scene::from_json(SCENE).expect("the shipped scene parses"))
}

/// Runs one input; panics only on a broken invariant.
pub fn run(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let (answer, k) = match text.rsplit_once('\n') {
        Some((a, k)) => (a, k.trim().parse::<usize>().unwrap_or(0)),
        None => (text, 0),
    };
    let s = scene();
    let n = s.objects.len();
    // Every non-empty subset of at most three objects, chosen by k.
    let asked: Vec<usize> = (0..n)
        .filter(|i| (k % ((1 << n) - 1) + 1) >> i & 1 == 1)
        .take(3)
        .collect();
    let readings = offline_passability(answer, &asked, s);
    assert_eq!(readings.len(), asked.len(), "one reading per asked object");
    let _ = plain_affirmative(answer, &asked, s);
    for i in 0..asked.len() {
        let _ = cues(answer, i, &asked, s);
    }
    let _ = confirmation(answer);
    let reading = offline_choice(answer, &asked, s, s.robot.start);
    if let Choice::Object(o) = reading.choice {
        assert!(
            asked.contains(&o),
            "a choice of {o}, not among the candidates {asked:?}"
        );
    }
}
