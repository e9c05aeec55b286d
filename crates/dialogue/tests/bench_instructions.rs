//! The `coplan bench mode1` scenarios' instructions read as they did before the compositional
//! reader (issue 30): the reader resolves none of their targets itself, so each strategy
//! settles them with its own tools and questions and the bench tables stay the same
//! (docs/dialogue.md, "The compositional reader"). Its only guesses are close calls of a
//! superlative the tools settle ("the nearest box" 0.993 as far as the second, in
//! `simple-distance-0`): the plan is read back, a question of its own kind that the paper's
//! metrics (queries, objects verified, interaction cost) do not count.

use coplan_core::Scene;
use coplan_dialogue::offline::parse_instruction;
use coplan_dialogue::Step;

#[test]
fn bench_instructions_are_left_to_the_strategies() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/mode1");
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .expect("scenario dir")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    entries.sort();
    assert!(entries.len() >= 20, "the scenario suite is there");
    for path in entries {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&path).expect("read")).expect("json");
        let scene = Scene::from_json(&v["scene"].to_string()).expect("scene");
        let instruction = v["instruction"].as_str().expect("instruction");
        let p = parse_instruction(instruction, &scene).expect("parses");
        assert!(
            p.guesses.iter().all(|g| g.ends_with("(a close call)")),
            "{path:?}: {:?}",
            p.guesses
        );
        for s in &p.steps {
            if let Step::Navigate { target } = s {
                assert!(target.denotes.is_empty(), "{path:?}: {:?}", target);
            }
        }
    }
}
