//! The WAV upload parser (`coplan_server::wav`): `parse` never reads outside the bytes, a header it
//! accepts is within the documented limits, and `Recording::decode` gives exactly the samples the
//! header's duration counts, each in [−1, 1]. Shared by the `wav` fuzz target and the server's
//! stable replay.

use coplan_server::wav::{self, Recording};

/// Runs one input; panics only on a broken invariant.
pub fn run(data: &[u8]) {
    let Ok(h) = wav::parse(data) else {
        assert!(
            Recording::decode(data).is_err(),
            "decode accepted what parse refused"
        );
        return;
    };
    assert!((wav::MIN_RATE..=wav::MAX_RATE).contains(&h.rate));
    assert!(h.seconds() <= wav::MAX_SECONDS);
    let r = Recording::decode(data).expect("a parsed header decodes");
    let frame = usize::from(h.bits / 8) * usize::from(h.channels);
    assert!(
        r.samples.len() * frame <= data.len(),
        "more samples than bytes"
    );
    assert_eq!(r.samples.len() as f64 / f64::from(h.rate), h.seconds());
    assert!(r.samples.iter().all(|s| (-1.0..=1.0).contains(s)));
}
