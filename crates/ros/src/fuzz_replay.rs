//! The `cdr_rustdds` fuzz target's corpus and regressions replayed on stable (docs/fuzzing.md):
//! RustDDS's own CDR decoder, which a node's readers use on the RustDDS carrier, through the
//! check the target runs (`fuzz/checks/cdr_rustdds.rs`). A unit-test module, so that the crate
//! gets no test binary of its own for it.

#[path = "../../../fuzz/replay.rs"]
mod replay;

#[path = "../../../fuzz/checks/cdr_rustdds.rs"]
mod check;

#[test]
fn cdr_rustdds_corpus_and_regressions() {
    replay::replay("cdr_rustdds", check::run);
}

/// A length field of 2³² − 1 fails at the end of the buffer, without allocating it.
#[test]
fn rustdds_refuses_a_length_of_two_to_the_32() {
    use coplan_record::msg::{Path, StringMsg};
    let s = [0, 1, 0, 0, 0xff, 0xff, 0xff, 0xff, b'h', b'i', 0, 0];
    check::run(&[1].iter().chain(&s).copied().collect::<Vec<u8>>());
    let mut p = vec![0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 4, 0, 0, 0];
    p.extend([b'm', b'a', b'p', 0, 0xff, 0xff, 0xff, 0xff]);
    check::run(&[3].iter().chain(&p).copied().collect::<Vec<u8>>());
    use rustdds::no_key::DeserializerAdapter;
    use rustdds::{CDRDeserializerAdapter, RepresentationIdentifier};
    let le = RepresentationIdentifier::CDR_LE;
    assert!(CDRDeserializerAdapter::<StringMsg>::from_bytes(&s[4..], le).is_err());
    assert!(CDRDeserializerAdapter::<Path>::from_bytes(&p[4..], le).is_err());
}
