//! Replays the fuzz corpora and the campaign's regression inputs of the instruction and answer
//! readers, and the answer rule through the checks the fuzz targets run (`fuzz/checks/`), on
//! stable: see docs/fuzzing.md.

#[path = "../../../fuzz/replay.rs"]
mod replay;

#[path = "../../../fuzz/checks/instruction.rs"]
#[allow(dead_code)]
mod instruction;

#[path = "../../../fuzz/checks/answer.rs"]
#[allow(dead_code)]
mod answer;

#[path = "../../../fuzz/checks/replay.rs"]
mod recording;

#[path = "../../../fuzz/checks/safety.rs"]
#[allow(dead_code)]
mod safety;

#[test]
fn instruction_corpus_and_regressions() {
    replay::replay("instruction", instruction::run);
}

#[test]
fn answer_corpus_and_regressions() {
    replay::replay("answer", answer::run);
}

#[test]
fn safety_corpus_and_regressions() {
    replay::replay("safety", safety::run);
    // The share docs/fuzzing.md reports (`--nocapture` shows it).
    let (n, open) = safety::counts();
    eprintln!("safety: {n} inputs, {open} not refused outright");
}

#[test]
fn replay_corpus_and_regressions() {
    replay::replay("replay", recording::run);
}
