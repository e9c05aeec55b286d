//! The offline instruction reader (`coplan_dialogue::offline::parse_instruction`) on the
//! paper's arena and the warehouse: any text gives a prototype or a typed error, never a panic,
//! and the same text reads the same way twice (no hidden state, no hash order). Shared by the
//! `instruction` fuzz target and dialogue's stable replay.

use coplan_core::Scene;
use coplan_dialogue::offline::parse_instruction;
use std::sync::OnceLock;

fn scenes() -> &'static [Scene; 2] {
    static S: OnceLock<[Scene; 2]> = OnceLock::new();
    S.get_or_init(|| {
        [
            include_str!("../../examples/scenes/paper-arena.json"),
            include_str!("../../examples/scenes/warehouse.json"),
        ]
        .map(|t| Scene::from_json(t).expect("the shipped scenes parse"))
    })
}

/// Runs one input; panics only on a broken invariant.
pub fn run(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for scene in scenes() {
        let a = format!("{:?}", parse_instruction(text, scene));
        let b = format!("{:?}", parse_instruction(text, scene));
        assert_eq!(a, b, "{text:?} read two ways");
    }
}
