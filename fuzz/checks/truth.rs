//! The truth file of `coplan policy --answers` and `coplan plan --answers`
//! (`parse_truth` in `crates/cli/src/json.rs`, included here as the binary has no library), on
//! the paper's arena: an accepted file names only objects of the scene, and writing it back as
//! JSON reads the same map. Shared by the `truth` fuzz target and the CLI's stable replay.

#[path = "../../crates/cli/src/json.rs"]
#[allow(dead_code)]
mod json;

use coplan_core::Scene;
use std::sync::OnceLock;

fn scene() -> &'static Scene {
    static S: OnceLock<Scene> = OnceLock::new();
    S.get_or_init(|| {
        Scene::from_json(include_str!("../../examples/scenes/paper-arena.json"))
            .expect("the shipped scene parses")
    })
}

/// Runs one input; panics only on a broken invariant.
pub fn run(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(truth) = json::parse_truth(scene(), text) else {
        return;
    };
    assert!(truth.keys().all(|id| scene().object(id).is_ok()));
    let again = json::parse_truth(
        scene(),
        &serde_json::to_string(&truth).expect("a map writes"),
    )
    .expect("a written truth reads");
    assert_eq!(again, truth);
}
