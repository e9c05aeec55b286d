//! Grounded-SAM-2's COCO RLE (`coplan_perception::detections::Rle`): an RLE that decodes gives
//! a mask of exactly its declared size, and the mask encodes to an RLE that decodes to the same
//! mask. The input is the JSON of one `segmentation` object. Shared by the `rle` fuzz target and
//! perception's stable replay.

use coplan_perception::detections::Rle;

/// Runs one input; panics only on a broken invariant.
pub fn run(data: &[u8]) {
    let Ok(rle) = serde_json::from_slice::<Rle>(data) else {
        return;
    };
    let [h, w] = rle.size;
    let Ok(mask) = rle.decode(w, h) else {
        return;
    };
    assert_eq!(
        Some(mask.len()),
        w.checked_mul(h),
        "mask size differs from [h, w]"
    );
    let again = Rle::encode(&mask, w, h)
        .decode(w, h)
        .expect("an encoded mask decodes");
    assert_eq!(again, mask, "the mask changed through encode");
}
