//! Replays the fuzz corpora and the campaign's regression inputs of the CDR decoder of every
//! subscribed message type through the check the `cdr_*` fuzz targets run
//! (`fuzz/checks/cdr.rs`), on stable: see docs/fuzzing.md.

#[path = "../../../fuzz/replay.rs"]
mod replay;

#[path = "../../../fuzz/checks/cdr.rs"]
mod cdr;

#[test]
fn cdr_corpora_and_regressions() {
    for t in cdr::TARGETS {
        replay::replay(t, |d| cdr::run_named(t, d));
    }
}

#[test]
fn a_length_field_of_two_to_the_32_fails_without_allocating_it() {
    use coplan_record::msg::{Path, StringMsg};
    // A std_msgs/String claiming 2^32 - 1 bytes, and a nav_msgs/Path claiming 2^32 - 1 poses.
    let s = [0, 1, 0, 0, 0xff, 0xff, 0xff, 0xff, b'h', b'i', 0, 0];
    assert!(coplan_record::cdr::decode::<StringMsg>(&s).is_err());
    let mut p = vec![
        0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 4, 0, 0, 0, b'm', b'a', b'p', 0,
    ];
    p.extend([0xff, 0xff, 0xff, 0xff]);
    assert!(coplan_record::cdr::decode::<Path>(&p).is_err());
}

#[test]
fn a_sample_beyond_the_limit_is_refused_before_decoding() {
    let mut s = vec![0, 1, 0, 0];
    s.extend(((coplan_record::cdr::MAX_SAMPLE - 3) as u32).to_le_bytes());
    s.resize(coplan_record::cdr::MAX_SAMPLE + 1, b'x');
    let e = coplan_record::cdr::decode::<coplan_record::msg::StringMsg>(&s).expect_err("refused");
    assert!(e.to_string().contains("more than"), "{e}");
}
