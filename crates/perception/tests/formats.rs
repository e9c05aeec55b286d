//! The layouts and detector formats people record in, each written by the generator and read
//! back: TUM RGB-D (depth at 5000 units per metre, timestamps, Grounded-SAM-2 JSON with RLE
//! masks), ScanNet (4 × 4 poses, intrinsic_depth.txt), float depth in `.npy`, palette label
//! images, and the pose checks (quaternion order, inverted poses, near-unit quaternions).

use std::path::{Path, PathBuf};

use coplan_core::Rect;
use coplan_perception::detections::read_detections;
use coplan_perception::eval::evaluate;
use coplan_perception::io::{write_indexed_png, write_npy_f32};
use coplan_perception::sequence::{
    flip_axes, invert, CameraAxes, LoadOptions, PoseDirection, QuaternionOrder,
};
use coplan_perception::synthetic::{
    render_frames, render_scannet, render_tum, room_objects, synthesise, truth_scene, write_gsam2,
    SynthConfig,
};
use coplan_perception::{build_map, map_to_scene, Build, Params, PerceptionError, SceneOptions};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("coplan-formats-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// The benchmark room with 8 frames instead of 16.
fn small() -> SynthConfig {
    SynthConfig {
        frames: 8,
        ..SynthConfig::room()
    }
}

fn arena() -> Rect {
    Rect {
        min: [0.0, 0.0],
        max: [12.0, 6.0],
    }
}

fn opts() -> LoadOptions {
    LoadOptions {
        arena: Some(arena()),
        ..Default::default()
    }
}

fn build(dir: &Path, o: LoadOptions) -> Result<Build, PerceptionError> {
    build_map(dir, Params::default(), &o)
}

/// Builds and evaluates against the room's true objects: (mean IoU, spurious, missed).
fn score(b: &Build) -> (f64, usize, usize) {
    let scene = map_to_scene(&b.map, &SceneOptions::default());
    let e = evaluate(&scene, &truth_scene(&room_objects()));
    (e.mean_iou, e.spurious.len(), e.missed.len())
}

/// Every object found (IoU ≥ 0.9), nothing extra.
fn assert_recovers_the_room(b: &Build) {
    let (iou, spurious, missed) = score(b);
    assert!(
        iou >= 0.9 && spurious == 0 && missed == 0,
        "{iou} {spurious} {missed}"
    );
}

#[test]
fn frames_layout_baseline_has_no_warnings() {
    let dir = tmp("frames");
    render_frames(&dir, &room_objects(), &small()).expect("render");
    let b = build(&dir, opts()).expect("build");
    assert!(b.warnings.is_empty(), "{:?}", b.warnings);
    assert_recovers_the_room(&b);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn tum_layout_with_gsam2_rle_detections() {
    let dir = tmp("tum");
    render_tum(&dir, &room_objects(), &small()).expect("render");
    assert!(dir.join("groundtruth.txt").exists() && dir.join("rgb.txt").exists());
    let b = build(&dir, opts()).expect("build");
    assert_eq!(b.layout.name(), "TUM RGB-D");
    assert_eq!(b.reports.len(), 8);
    assert!(b.warnings.is_empty(), "{:?}", b.warnings);
    assert_recovers_the_room(&b);

    // TUM depth read as millimetres is five times too far: the build says so.
    let wrong = build(
        &dir,
        LoadOptions {
            depth_scale: Some(1000.0),
            ..opts()
        },
    )
    .expect("build");
    assert!(
        wrong.warnings.iter().any(|w| w.contains("--depth-scale")),
        "{:?}",
        wrong.warnings
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn scannet_layout_with_matrix_poses() {
    let dir = tmp("scannet");
    render_scannet(&dir, &room_objects(), &small()).expect("render");
    let b = build(&dir, opts()).expect("build");
    assert_eq!(b.layout.name(), "ScanNet");
    assert!(b.warnings.is_empty(), "{:?}", b.warnings);
    assert_recovers_the_room(&b);
    // A frame whose pose is -inf (ScanNet's lost tracking) is skipped with a warning.
    std::fs::write(
        dir.join("pose").join("3.txt"),
        "-inf -inf -inf -inf\n-inf -inf -inf -inf\n-inf -inf -inf -inf\n-inf -inf -inf -inf\n",
    )
    .expect("write");
    let b = build(&dir, opts()).expect("build");
    assert_eq!(b.reports.len(), 7);
    assert!(
        b.warnings
            .iter()
            .any(|w| w.contains("not finite") && w.contains('3')),
        "{:?}",
        b.warnings
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn float_depth_in_npy_and_scaled_png_depth() {
    let cfg = small();
    let objects = room_objects();
    let dir = tmp("npy");
    render_frames(&dir, &objects, &cfg).expect("render");
    for (f, frame) in synthesise(&objects, &cfg).iter().enumerate() {
        let fdir = dir.join(format!("frame_{f:04}"));
        std::fs::remove_file(fdir.join("depth.png")).expect("remove");
        let metres: Vec<f32> = frame.depth.iter().map(|&d| d as f32).collect();
        write_npy_f32(&fdir.join("depth.npy"), cfg.width, cfg.height, &metres).expect("npy");
    }
    let b = build(&dir, opts()).expect("build");
    assert!(b.warnings.is_empty(), "{:?}", b.warnings);
    assert_recovers_the_room(&b);
    std::fs::remove_dir_all(&dir).ok();

    // 16-bit PNG depth at 5000 units per metre in the frames layout needs --depth-scale.
    let dir = tmp("scale");
    render_frames(
        &dir,
        &objects,
        &SynthConfig {
            depth_scale: 5000.0,
            ..cfg
        },
    )
    .expect("render");
    let b = build(
        &dir,
        LoadOptions {
            depth_scale: Some(5000.0),
            ..opts()
        },
    )
    .expect("build");
    assert_recovers_the_room(&b);
    let unscaled = build(&dir, opts()).expect("build");
    assert!(
        unscaled
            .warnings
            .iter()
            .any(|w| w.contains("--depth-scale")),
        "{:?}",
        unscaled.warnings
    );
    std::fs::remove_dir_all(&dir).ok();
}

fn rewrite_poses(dir: &Path, f: impl Fn(serde_json::Value) -> serde_json::Value) {
    for e in std::fs::read_dir(dir).expect("list") {
        let p = e.expect("entry").path().join("pose.json");
        if p.exists() {
            let v: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(&p).expect("read")).expect("json");
            std::fs::write(&p, f(v).to_string()).expect("write");
        }
    }
}

#[test]
fn wrong_quaternion_order_is_detected_and_the_flag_fixes_it() {
    let dir = tmp("wxyz");
    render_frames(&dir, &room_objects(), &small()).expect("render");
    rewrite_poses(&dir, |mut v| {
        let q: Vec<f64> = serde_json::from_value(v["orientation"].clone()).expect("quat");
        v["orientation"] = serde_json::json!([q[3], q[0], q[1], q[2]]);
        v
    });
    let b = build(&dir, opts()).expect("build");
    assert!(
        b.warnings
            .iter()
            .any(|w| w.contains("--quaternion-order wxyz") && w.contains("8 frame(s)")),
        "{:?}",
        b.warnings
    );
    let fixed = build(
        &dir,
        LoadOptions {
            quaternion_order: QuaternionOrder::Wxyz,
            ..opts()
        },
    )
    .expect("build");
    assert!(fixed.warnings.is_empty(), "{:?}", fixed.warnings);
    assert_recovers_the_room(&fixed);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn inverted_poses_are_detected_and_the_flag_fixes_them() {
    let dir = tmp("inverse");
    render_frames(&dir, &room_objects(), &small()).expect("render");
    rewrite_poses(&dir, |v| {
        let p: coplan_perception::geometry::Pose = serde_json::from_value(v).expect("pose");
        serde_json::to_value(invert(p)).expect("json")
    });
    let b = build(&dir, opts()).expect("build");
    assert!(
        b.warnings
            .iter()
            .any(|w| w.contains("--pose-direction camera-from-world")),
        "{:?}",
        b.warnings
    );
    let fixed = build(
        &dir,
        LoadOptions {
            pose_direction: PoseDirection::CameraFromWorld,
            ..opts()
        },
    )
    .expect("build");
    assert!(fixed.warnings.is_empty(), "{:?}", fixed.warnings);
    let (iou, _, missed) = score(&fixed);
    assert!(iou >= 0.9 && missed == 0, "{iou}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn near_unit_quaternions_are_normalised_far_ones_named() {
    let dir = tmp("norm");
    render_frames(&dir, &room_objects(), &small()).expect("render");
    // Rounded to two decimals, as a hand-written file would be (norm ≈ 0.99–1.01).
    rewrite_poses(&dir, |mut v| {
        let q: Vec<f64> = serde_json::from_value(v["orientation"].clone()).expect("quat");
        v["orientation"] = serde_json::json!(q
            .iter()
            .map(|x| (x * 100.0).round() / 100.0)
            .collect::<Vec<_>>());
        v
    });
    let b = build(&dir, opts()).expect("near-unit quaternions are accepted");
    let (iou, _, missed) = score(&b);
    assert!(iou >= 0.8 && missed == 0, "{iou}");
    rewrite_poses(&dir, |mut v| {
        v["orientation"] = serde_json::json!([0.0, 0.0, 0.0, 2.0]);
        v
    });
    let e = build(&dir, opts()).expect_err("not a unit quaternion");
    let msg = e.to_string();
    assert!(
        msg.contains("pose.json") && msg.contains("norm is 2"),
        "{msg}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn pose_txt_matrices_in_the_frames_layout() {
    let dir = tmp("posetxt");
    render_frames(&dir, &room_objects(), &small()).expect("render");
    for e in std::fs::read_dir(&dir).expect("list") {
        let d = e.expect("entry").path();
        let p = d.join("pose.json");
        if !p.exists() {
            continue;
        }
        let pose: coplan_perception::geometry::Pose =
            serde_json::from_str(&std::fs::read_to_string(&p).expect("read")).expect("pose");
        let text = coplan_perception::sequence::pose_matrix_text(&pose);
        std::fs::write(d.join("pose.txt"), text).expect("write");
        std::fs::remove_file(&p).expect("remove");
    }
    let b = build(&dir, opts()).expect("build");
    assert!(b.warnings.is_empty(), "{:?}", b.warnings);
    assert_recovers_the_room(&b);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn gsam2_results_in_a_frame_folder_match_the_mask_pngs() {
    let cfg = small();
    let objects = room_objects();
    let dir = tmp("gsam2");
    render_frames(&dir, &objects, &cfg).expect("render");
    let frames = synthesise(&objects, &cfg);
    let fdir = dir.join("frame_0002");
    let ours = read_detections(&fdir, 640, 480).expect("ours");
    write_gsam2(&fdir, &frames[2], &cfg).expect("gsam2");
    let theirs = read_detections(&fdir, 640, 480).expect("gsam2");
    assert_eq!(ours.len(), theirs.len());
    for (a, b) in ours.iter().zip(&theirs) {
        assert_eq!(a.label, b.label);
        assert_eq!(a.mask, b.mask);
        assert!((a.score - b.score).abs() < 1e-9);
    }
    // A wrong size is named with the annotation.
    let e = read_detections(&fdir, 320, 240).expect_err("size");
    assert!(e.to_string().contains("img_width"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn palette_label_images_keep_their_indices() {
    let dir = tmp("palette");
    std::fs::create_dir_all(&dir).expect("dir");
    let (w, h) = (12usize, 8usize);
    // Background 0, a box of value 1 at the left, a person of value 3 at the right.
    let idx: Vec<u8> = (0..w * h)
        .map(|k| match k % w {
            1..=3 => 1,
            8..=10 => 3,
            _ => 0,
        })
        .collect();
    write_indexed_png(&dir.join("labels.png"), w as u32, h as u32, &idx).expect("png");
    std::fs::write(
        dir.join("mask.json"),
        r#"[{"value": 0, "label": "background"},
            {"value": 1, "label": "cardboard box(0.82)", "box": [1, 0, 4, 8]},
            {"value": 3, "label": "person", "logit": 0.9, "box": [8, 0, 11, 8]}]"#,
    )
    .expect("json");
    let d = read_detections(&dir, w, h).expect("read");
    assert_eq!(d.len(), 2);
    assert_eq!(d[0].label, "cardboard box");
    assert!((d[0].score - 0.82).abs() < 1e-9);
    assert_eq!(d[0].mask.iter().filter(|&&m| m).count(), 3 * h);
    assert_eq!(d[1].mask.iter().filter(|&&m| m).count(), 3 * h);
    assert!(d[1].mask[8] && !d[1].mask[7]);
    // A value no pixel has (an RGB rendering saved instead of the indices) is an error.
    std::fs::write(
        dir.join("mask.json"),
        r#"[{"value": 0, "label": "background"}, {"value": 2, "label": "box"}]"#,
    )
    .expect("json");
    let e = read_detections(&dir, w, h).expect_err("no pixel");
    assert!(e.to_string().contains("no pixel has value 2"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn empty_labels_and_bad_scores_name_the_entry() {
    let dir = tmp("labels");
    std::fs::create_dir_all(&dir).expect("dir");
    write_indexed_png(&dir.join("m.png"), 4, 4, &[1; 16]).expect("png");
    std::fs::write(
        dir.join("detections.json"),
        r#"[{"label": "box", "score": 0.5, "mask": "m.png"}, {"label": "  ", "score": 0.5, "mask": "m.png"}]"#,
    )
    .expect("json");
    let e = read_detections(&dir, 4, 4).expect_err("empty label");
    assert!(e.to_string().contains("[1].label is empty"), "{e}");
    std::fs::write(
        dir.join("detections.json"),
        r#"[{"label": "box", "score": 1.5, "mask": "m.png"}]"#,
    )
    .expect("json");
    let e = read_detections(&dir, 4, 4).expect_err("score");
    assert!(e.to_string().contains("[0].score must be in [0, 1]"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn multi_word_labels_get_slugged_ids_and_head_noun_rules() {
    let cfg = small();
    let dir = tmp("slug");
    let mut objects = room_objects();
    objects[1].label = "Cardboard  Box".into();
    objects[2].label = "fishing net".into();
    render_frames(&dir, &objects, &cfg).expect("render");
    let b = build(&dir, opts()).expect("build");
    let scene = map_to_scene(&b.map, &SceneOptions::default());
    let ids: Vec<&str> = scene.objects.iter().map(|o| o.id.as_str()).collect();
    assert!(ids.contains(&"cardboard-box-0"), "{ids:?}");
    let net = scene
        .objects
        .iter()
        .find(|o| o.label == "fishing net")
        .expect("the net");
    assert_eq!(net.id, "fishing-net-0");
    assert!((net.passable - 0.5).abs() < 1e-9, "{}", net.passable);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_documented_example_pose_is_accepted_and_looks_at_the_arena() {
    let doc = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/perception-format.md"),
    )
    .expect("the format document");
    let line = doc
        .lines()
        .find(|l| l.starts_with("{\"position\": [13.0"))
        .expect("the example pose.json");
    #[derive(serde::Deserialize)]
    struct P {
        position: [f64; 3],
        orientation: [f64; 4],
    }
    let p: P = serde_json::from_str(line).expect("valid JSON");
    let q = coplan_perception::sequence::unit_quaternion(p.orientation, QuaternionOrder::Xyzw)
        .expect("near-unit");
    let pose = coplan_perception::geometry::Pose {
        position: p.position,
        orientation: q,
    };
    // The optical axis (camera z) points from the camera at the arena's centre.
    let r = pose.rotation();
    let axis = [r[0][2], r[1][2], r[2][2]];
    let to_centre = [
        6.0 - p.position[0],
        3.0 - p.position[1],
        0.2 - p.position[2],
    ];
    let n = (to_centre.iter().map(|v| v * v).sum::<f64>()).sqrt();
    let cos: f64 = (0..3).map(|i| axis[i] * to_centre[i] / n).sum();
    assert!(cos > 0.999, "looks {cos} away from the centre");
    // And image "down" (camera y) points down in the world.
    assert!(r[2][1] < 0.0, "the image is upside down");
}

/// Masks encoded by pycocotools 2.x itself (`mask.encode` of Fortran-ordered uint8 arrays, made
/// once with `pip install pycocotools`): every string decodes to the pixels it was made from, and
/// encoding those pixels gives the same string.
#[test]
fn pycocotools_strings_decode_and_encode_identically() {
    use coplan_perception::detections::{Rle, RleCounts};
    #[derive(serde::Deserialize)]
    struct Case {
        size: [usize; 2],
        counts: String,
        ones: Vec<usize>,
    }
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/pycocotools-rle.json"),
    )
    .expect("fixture");
    let cases: Vec<Case> = serde_json::from_str(&text).expect("json");
    assert_eq!(cases.len(), 3);
    for c in cases {
        let [h, w] = c.size;
        let rle = Rle {
            size: c.size,
            counts: RleCounts::Compressed(c.counts.clone()),
        };
        let mask = rle.decode(w, h).expect("decodes");
        let ones: Vec<usize> = (0..w * h).filter(|&k| mask[k]).collect();
        assert_eq!(ones, c.ones, "{h}×{w}");
        assert_eq!(
            Rle::encode(&mask, w, h).counts,
            RleCounts::Compressed(c.counts),
            "{h}×{w}"
        );
    }
}

#[test]
fn opengl_axes_are_named_and_the_flag_leaves_no_further_suggestion() {
    let dir = tmp("opengl");
    render_frames(&dir, &room_objects(), &small()).expect("render");
    rewrite_poses(&dir, |v| {
        let p: coplan_perception::geometry::Pose = serde_json::from_value(v).expect("pose");
        serde_json::to_value(flip_axes(p)).expect("json")
    });
    let b = build(&dir, opts()).expect("build");
    assert!(
        b.warnings
            .iter()
            .any(|w| w.contains("with --camera-axes opengl:")),
        "{:?}",
        b.warnings
    );
    let fixed = build(
        &dir,
        LoadOptions {
            camera_axes: CameraAxes::Opengl,
            ..opts()
        },
    )
    .expect("build");
    assert!(fixed.warnings.is_empty(), "{:?}", fixed.warnings);
    assert_recovers_the_room(&fixed);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn poses_bad_under_every_reading_are_an_error_not_an_empty_scene() {
    let dir = tmp("faraway");
    render_frames(&dir, &room_objects(), &small()).expect("render");
    rewrite_poses(&dir, |mut v| {
        let p: Vec<f64> = serde_json::from_value(v["position"].clone()).expect("position");
        v["position"] = serde_json::json!([p[0] + 100.0, p[1], p[2]]);
        v
    });
    let e = build(&dir, opts()).expect_err("every reading is outside the arena");
    let msg = e.to_string();
    assert!(
        msg.contains("under every reading") && msg.contains("--arena"),
        "{msg}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
