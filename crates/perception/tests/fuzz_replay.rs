//! Replays the fuzz corpora and the campaign's regression inputs of the image, detection and
//! sequence-index readers through the checks the fuzz targets run (`fuzz/checks/`), on stable:
//! see docs/fuzzing.md.

// `depth_npy`'s check includes `depth_png`'s (as their fuzz targets do).
#![allow(clippy::duplicate_mod)]

#[path = "../../../fuzz/replay.rs"]
mod replay;

#[path = "../../../fuzz/checks/rle.rs"]
#[allow(dead_code)]
mod rle;

#[path = "../../../fuzz/checks/gsam2.rs"]
#[allow(dead_code)]
mod gsam2;

#[path = "../../../fuzz/checks/depth_png.rs"]
#[allow(dead_code)]
mod depth_png;

#[path = "../../../fuzz/checks/depth_npy.rs"]
#[allow(dead_code)]
mod depth_npy;

#[path = "../../../fuzz/checks/label_image.rs"]
#[allow(dead_code)]
mod label_image;

#[path = "../../../fuzz/checks/tum.rs"]
#[allow(dead_code)]
mod tum;

#[path = "../../../fuzz/checks/scannet.rs"]
#[allow(dead_code)]
mod scannet;

#[test]
fn rle_corpus_and_regressions() {
    replay::replay("rle", rle::run);
}

#[test]
fn gsam2_corpus_and_regressions() {
    replay::replay("gsam2", gsam2::run);
}

#[test]
fn depth_png_corpus_and_regressions() {
    replay::replay("depth_png", depth_png::run);
}

#[test]
fn depth_npy_corpus_and_regressions() {
    replay::replay("depth_npy", depth_npy::run);
}

#[test]
fn label_image_corpus_and_regressions() {
    replay::replay("label_image", label_image::run);
}

#[test]
fn tum_corpus_and_regressions() {
    replay::replay("tum", tum::run);
}

#[test]
fn scannet_corpus_and_regressions() {
    replay::replay("scannet", scannet::run);
}

#[test]
fn more_detections_than_the_limit_are_refused_naming_the_count() {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../fuzz/regressions/gsam2/257-annotations.json"),
    )
    .expect("the regression file reads");
    let v: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    let path = std::path::Path::new("detections.json");
    let e = coplan_perception::detections::gsam2(path, v, 64, 48).expect_err("refused");
    assert!(e.to_string().contains("257 detections"), "{e}");
}

#[test]
fn images_beyond_the_pixel_limit_are_refused() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/regressions");
    for f in [
        "depth_npy/shape-product-overflow.npy",
        "depth_npy/beyond-pixel-limit.npy",
    ] {
        let b = std::fs::read(dir.join(f)).expect("reads");
        let e =
            coplan_perception::io::decode_depth(&b, std::path::Path::new("d.npy"), 1000.0, None)
                .expect_err("refused");
        assert!(e.to_string().contains("pixels"), "{f}: {e}");
    }
    for f in [
        "rle/size-product-overflow.json",
        "rle/ten-gigapixel-mask.json",
    ] {
        let b = std::fs::read(dir.join(f)).expect("reads");
        let r: coplan_perception::detections::Rle = serde_json::from_slice(&b).expect("JSON");
        let e = r.decode(r.size[1], r.size[0]).expect_err("refused");
        assert!(e.contains("pixels"), "{f}: {e}");
    }
}
