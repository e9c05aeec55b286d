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

/// The safety target's open findings (docs/fuzzing.md): yeses the reader accepts in forms the
/// target's fixed lists do not hold. This fails once the reader or the lists change so that one
/// passes the check: then it belongs in `fuzz/regressions/safety/`.
#[test]
fn the_open_safety_findings_still_break_the_targets_lists() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/findings/safety");
    let files: Vec<_> = std::fs::read_dir(dir)
        .expect("the findings folder")
        .map(|e| e.expect("an entry").path())
        .collect();
    assert_eq!(files.len(), 2, "the two open findings");
    for f in files {
        let data = std::fs::read(&f).expect("a finding reads");
        let r = std::panic::catch_unwind(|| safety::run(&data));
        assert!(
            r.is_err(),
            "{} passes now: move it to fuzz/regressions/safety",
            f.display()
        );
    }
}
