//! Replays the fuzz corpora and the campaign's regression inputs of the scene file through the
//! checks the fuzz targets run (`fuzz/checks/`), on stable: see docs/fuzzing.md.

#[path = "../../../fuzz/replay.rs"]
mod replay;

#[path = "../../../fuzz/checks/scene.rs"]
#[allow(dead_code)]
mod scene;

#[test]
fn scene_corpus_and_regressions() {
    replay::replay("scene", scene::run);
}
