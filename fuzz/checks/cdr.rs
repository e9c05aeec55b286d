//! The CDR decoder of the subscribed ROS 2 messages (`coplan_record::cdr::decode`): a decoded
//! sample encodes, the encoding decodes and encodes to the same bytes, and when the input was
//! little-endian and as long as the encoding, the two differ only where the encoding has a zero
//! (alignment or trailing padding, or the option bytes that count it): a canonical input comes
//! back byte for byte. Shared by the `cdr_*` fuzz targets and record's stable replay.

use coplan_record::cdr;
use coplan_record::msg::{Clock, Path, PoseStamped, RosType, StringMsg};

/// Runs one input through the decoder of `M`; panics only on a broken invariant.
pub fn run<M: RosType>(data: &[u8]) {
    let Ok(m) = cdr::decode::<M>(data) else {
        return;
    };
    let bytes = cdr::encode(&m).expect("a decoded sample encodes");
    let again: M = cdr::decode(&bytes).expect("an encoded sample decodes");
    let twice = cdr::encode(&again).expect("a decoded sample encodes");
    assert_eq!(
        twice, bytes,
        "decode → encode → decode → encode changed the bytes"
    );
    if data.len() == bytes.len() && data[..2] == [0, 1] {
        for (i, (&d, &c)) in data.iter().zip(&bytes).enumerate() {
            assert!(
                d == c || c == 0 || i == 3,
                "byte {i}: input {d:#04x}, canonical {c:#04x} (a value byte was not kept)"
            );
        }
    }
}

/// The message type a `cdr_*` target name decodes, for the replay of their corpora.
pub fn run_named(target: &str, data: &[u8]) {
    match target {
        "cdr_pose_stamped" => run::<PoseStamped>(data),
        "cdr_string" => run::<StringMsg>(data),
        "cdr_clock" => run::<Clock>(data),
        "cdr_path" => run::<Path>(data),
        other => panic!("no CDR target named {other}"),
    }
}

/// The `cdr_*` targets: every message type a coplan node subscribes to.
pub const TARGETS: [&str; 4] = ["cdr_pose_stamped", "cdr_string", "cdr_clock", "cdr_path"];
