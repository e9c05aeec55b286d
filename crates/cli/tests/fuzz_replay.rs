//! Replays the fuzz corpora and the campaign's regression inputs of the candidate-set, truth
//! and ROS 2 parameter files through the checks the fuzz targets run (`fuzz/checks/`), on
//! stable: see docs/fuzzing.md.

// Both checks include the CLI's `json.rs` (as their fuzz targets do, one each).
#![allow(clippy::duplicate_mod)]

#[path = "../../../fuzz/replay.rs"]
mod replay;

#[path = "../../../fuzz/checks/candidates.rs"]
mod candidates;

#[path = "../../../fuzz/checks/truth.rs"]
mod truth;

#[path = "../../../fuzz/checks/params_yaml.rs"]
mod params_yaml;

#[test]
fn candidates_corpus_and_regressions() {
    replay::replay("candidates", candidates::run);
}

#[test]
fn truth_corpus_and_regressions() {
    replay::replay("truth", truth::run);
}

#[test]
fn params_yaml_corpus_and_regressions() {
    replay::replay("params_yaml", params_yaml::run);
}
