//! Grounded-SAM-2 results files (`detections.json` with `annotations`:
//! `coplan_perception::detections::gsam2`), at the size they declare (`img_width` × `img_height`,
//! each at most 256 here, else 64 × 48): every detection has a mask of exactly that many pixels, a
//! score in [0, 1] and a non-empty label. Shared by the `gsam2` fuzz target and perception's stable
//! replay.

use coplan_perception::detections::gsam2;
use std::path::Path;

/// Runs one input; panics only on a broken invariant.
pub fn run(data: &[u8]) {
    let Ok(value) = serde_json::from_slice::<serde_json::Value>(data) else {
        return;
    };
    let dim = |k: &str, d: usize| {
        value
            .get(k)
            .and_then(|v| v.as_u64())
            .map_or(d, |v| v.min(256) as usize)
    };
    let (w, h) = (dim("img_width", 64), dim("img_height", 48));
    let Ok(dets) = gsam2(Path::new("detections.json"), value, w, h) else {
        return;
    };
    for d in dets {
        assert_eq!(d.mask.len(), w * h, "a mask of the wrong size");
        assert!((0.0..=1.0).contains(&d.score));
        assert!(!d.label.trim().is_empty());
    }
}
