//! Replays the fuzz corpora and the campaign's regression inputs of the WAV parser and the route
//! bodies through the checks the fuzz targets run (`fuzz/checks/`), on stable: see docs/fuzzing.md.

#[path = "../../../fuzz/replay.rs"]
mod replay;

#[path = "../../../fuzz/checks/wav.rs"]
#[allow(dead_code)]
mod wav;

#[path = "../../../fuzz/checks/http.rs"]
#[allow(dead_code)]
mod http;

#[test]
fn wav_corpus_and_regressions() {
    replay::replay("wav", wav::run);
}

#[test]
fn http_corpus_and_regressions() {
    replay::replay("http", http::run);
}
