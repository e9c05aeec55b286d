//! Depth images as PNG (`coplan_perception::io::decode_depth` on a `.png` name, the path
//! `read_depth` reads through): an accepted image holds exactly width × height depths, each
//! finite and non-negative, within `io::MAX_IMAGE_PIXELS`. Shared by the `depth_png` fuzz target
//! and perception's stable replay.

use coplan_perception::io::{decode_depth, MAX_IMAGE_PIXELS};
use std::path::Path;

/// Runs one input; panics only on a broken invariant.
pub fn run(data: &[u8]) {
    check(data, Path::new("depth.png"));
}

/// The invariant of a decoded depth image, for the PNG and the `.npy` targets.
pub fn check(data: &[u8], name: &Path) {
    let Ok((w, h, depth)) = decode_depth(data, name, 1000.0, None) else {
        return;
    };
    let n = u64::from(w) * u64::from(h);
    assert!(n <= MAX_IMAGE_PIXELS, "{w} × {h} is beyond the limit");
    assert_eq!(
        depth.len() as u64,
        n,
        "{w} × {h} image with {} depths",
        depth.len()
    );
    assert!(
        depth.iter().all(|d| d.is_finite() && *d >= 0.0),
        "a negative or non-finite depth"
    );
}
