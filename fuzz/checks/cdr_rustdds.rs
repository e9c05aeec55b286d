//! The other CDR decoder of the subscribed ROS 2 messages: RustDDS's own
//! (`CDRDeserializerAdapter`, what a node's readers use on the RustDDS carrier; the `cdr_*`
//! targets cover `coplan_record::cdr`, used on the Cyclone carrier and for recordings). The first
//! byte picks the message type, the rest is a serialized payload as it arrives: the 4-byte
//! encapsulation header, then the body. A sample RustDDS decodes writes back with our encoder
//! and RustDDS reads that to the same value; and where our decoder also accepts the input, the
//! two decoders agree. Shared by the `cdr_rustdds` fuzz target and the ros crate's stable replay.

use coplan_record::cdr;
use coplan_record::msg::{Clock, Path, PoseStamped, RosType, StringMsg};
use rustdds::no_key::DeserializerAdapter;
use rustdds::{CDRDeserializerAdapter, RepresentationIdentifier};

/// The body of `payload` decoded by RustDDS, when its header names an encoding RustDDS reads.
fn rustdds_decode<M: RosType + std::fmt::Debug>(payload: &[u8]) -> Option<M> {
    if payload.len() < 4 {
        return None;
    }
    let id = RepresentationIdentifier::from_bytes(&payload[..2]).ok()?;
    if !CDRDeserializerAdapter::<M>::supported_encodings().contains(&id) {
        return None;
    }
    CDRDeserializerAdapter::<M>::from_bytes(&payload[4..], id).ok()
}

/// Runs one payload through RustDDS's decoder of `M`; panics only on a broken invariant.
pub fn run_one<M: RosType + std::fmt::Debug>(payload: &[u8]) {
    let Some(m) = rustdds_decode::<M>(payload) else {
        return;
    };
    let bytes = cdr::encode(&m).expect("a decoded sample encodes");
    let again: M = rustdds_decode(&bytes).expect("our encoding reads in RustDDS");
    // Debug, not ==: a NaN field is a value that arrived, and equal to itself here.
    assert_eq!(
        format!("{again:?}"),
        format!("{m:?}"),
        "changed through our encoder"
    );
    if let Ok(ours) = cdr::decode::<M>(payload) {
        assert_eq!(
            format!("{ours:?}"),
            format!("{m:?}"),
            "the two decoders disagree"
        );
    }
}

/// Runs one input: the first byte picks the type.
pub fn run(data: &[u8]) {
    let Some((&k, payload)) = data.split_first() else {
        return;
    };
    match k % 4 {
        0 => run_one::<PoseStamped>(payload),
        1 => run_one::<StringMsg>(payload),
        2 => run_one::<Clock>(payload),
        _ => run_one::<Path>(payload),
    }
}
