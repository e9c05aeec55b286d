//! Label images (`labels.png` beside Grounded-SAM's `mask.json`, and the per-detection mask
//! PNGs: `coplan_perception::detections::label_image_from_bytes`): an image the size it must be
//! gives one value per pixel; any other size is refused. The expected size is the image's own
//! when it decodes, so the size check and the value extraction both run. Shared by the
//! `label_image` fuzz target and perception's stable replay.

use coplan_perception::detections::label_image_from_bytes;
use coplan_perception::io::decode_png;
use std::path::Path;

/// Runs one input; panics only on a broken invariant.
pub fn run(data: &[u8]) {
    let name = Path::new("labels.png");
    let Ok(im) = decode_png(data, name) else {
        assert!(label_image_from_bytes(data, name, 1, 1).is_err());
        return;
    };
    let (w, h) = (im.width as usize, im.height as usize);
    assert_eq!(
        im.data.len(),
        w * h * im.channels,
        "samples for {w} × {h} × {}",
        im.channels
    );
    let labels = label_image_from_bytes(data, name, w, h).expect("its own size is accepted");
    assert_eq!(labels.len(), w * h);
    assert!(
        label_image_from_bytes(data, name, w + 1, h).is_err(),
        "a wrong size is accepted"
    );
}
