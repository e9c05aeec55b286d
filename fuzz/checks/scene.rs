//! The scene file (`Scene::from_json`): a parsed scene re-serialises (`to_json`) and parses
//! to the same value. Shared by the fuzz target `scene` and core's stable replay.

use coplan_core::Scene;

/// Runs one input; panics only on a broken invariant.
pub fn run(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(scene) = Scene::from_json(text) {
        let again = Scene::from_json(&scene.to_json()).expect("a parsed scene re-parses");
        assert_eq!(again, scene, "the scene changed through to_json");
    }
}
