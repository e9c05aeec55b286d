//! Round trips of the dialogue's files: the answers (truth) file, the knowledge base, and the
//! recording (`--record`: one event per line) of real sessions.

use coplan_core::Scene;
use coplan_dialogue::{
    run_session, Config, DialogueError, Event, KnowledgeBase, Offline, Recorder, ScriptedHuman,
    Strategy, Truth,
};
use proptest::prelude::*;

fn arena() -> Scene {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/scenes/paper-arena.json"
    ))
    .expect("example scene");
    Scene::from_json(&text).expect("valid")
}

/// Keeps every event as the line `--record` would write.
struct Lines(Vec<(Event, String)>);

impl Recorder for Lines {
    fn record(&mut self, event: &Event) -> Result<(), DialogueError> {
        let line = serde_json::to_string(event).expect("events serialise");
        self.0.push((event.clone(), line));
        Ok(())
    }
}

const INSTRUCTIONS: [&str; 3] = [
    "Get the medicine from the box and deliver it to the person",
    "Pick up the medicine from the box, deliver it to the person and back to your initial position.",
    "Fly to the blue box and land",
];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn recordings_round_trip(
        k in 0usize..3,
        s in 0usize..4,
        net in any::<Option<bool>>(),
        yellow in any::<Option<bool>>(),
        seed in 0u64..100,
    ) {
        let scene = arena();
        let mut truth = Truth::default();
        truth.items.insert("medicine".into(), "black-box".into());
        if let Some(p) = net {
            truth.passable.insert("net".into(), p);
        }
        if let Some(p) = yellow {
            truth.passable.insert("yellow-box".into(), p);
        }
        let text = serde_json::to_string(&truth).expect("truth serialises");
        let back: Truth = serde_json::from_str(&text).expect("truth reads back");
        prop_assert_eq!(&back, &truth);

        let mut human = ScriptedHuman::new(truth, &scene);
        let mut rec = Lines(Vec::new());
        let config = Config { strategy: Strategy::ALL[s], seed, ..Config::default() };
        let out = run_session(&scene, INSTRUCTIONS[k], &mut Offline::new(), &mut human,
            &mut rec, config, KnowledgeBase::default()).expect("the session runs");
        for (event, line) in &rec.0 {
            let back: Event = serde_json::from_str(line).expect("a recorded line reads back");
            prop_assert_eq!(&back, event);
        }
        let kb_text = serde_json::to_string(&out.kb).expect("kb serialises");
        let kb: KnowledgeBase = serde_json::from_str(&kb_text).expect("kb reads back");
        prop_assert_eq!(kb, out.kb);
    }
}
