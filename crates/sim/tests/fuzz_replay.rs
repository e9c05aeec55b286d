//! Replays the fuzz corpora and the campaign's regression inputs of the layout and trajectory files
//! through the checks the fuzz targets run (`fuzz/checks/`), on stable: see docs/fuzzing.md.

#[path = "../../../fuzz/replay.rs"]
mod replay;

#[path = "../../../fuzz/checks/layout.rs"]
#[allow(dead_code)]
mod layout;

#[path = "../../../fuzz/checks/trajectory.rs"]
#[allow(dead_code)]
mod trajectory;

#[test]
fn layout_corpus_and_regressions() {
    replay::replay("layout", layout::run);
}

#[test]
fn trajectory_corpus_and_regressions() {
    replay::replay("trajectory", trajectory::run);
}
