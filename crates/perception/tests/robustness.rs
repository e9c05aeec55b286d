//! `map build` under the errors real recordings have, on the benchmark room sequence (640 × 480,
//! fx = fy = 525, 16 poses on a loop 2 m up, six boxes from 0.1 m to 1.6 m across): footprint
//! IoU, spurious and missed objects per condition, against the generator's true objects.

use coplan_perception::eval::{evaluate, Evaluation};
use coplan_perception::synthetic::{render_frames, room_objects, truth_scene, SynthConfig};
use coplan_perception::{build_map, map_to_scene, Build, Params, SceneOptions};

fn run(name: &str, cfg: SynthConfig) -> (Evaluation, Build) {
    let dir = std::env::temp_dir().join(format!("coplan-robust-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let objects = room_objects();
    render_frames(&dir, &objects, &cfg).expect("render");
    let built = build_map(&dir, Params::default(), &Default::default()).expect("build");
    let scene = map_to_scene(&built.map, &SceneOptions::default());
    std::fs::remove_dir_all(&dir).ok();
    let e = evaluate(&scene, &truth_scene(&objects));
    eprintln!(
        "{name}: IoU {:.3}, spurious {:?}, missed {:?}",
        e.mean_iou, e.spurious, e.missed
    );
    (e, built)
}

fn room() -> SynthConfig {
    SynthConfig::room()
}

#[test]
fn clean_sequence_is_tight_with_nothing_extra() {
    let (e, _) = run("clean", room());
    assert!(e.mean_iou >= 0.95, "IoU {}", e.mean_iou);
    assert!(e.spurious.is_empty() && e.missed.is_empty(), "{e:?}");
    for m in &e.matches {
        assert!(m.label_ok, "{m:?}");
    }
}

#[test]
fn depth_noise_of_3_cm() {
    let (e, _) = run(
        "noise",
        SynthConfig {
            depth_noise: 0.03,
            ..room()
        },
    );
    assert!(e.mean_iou >= 0.85, "IoU {}", e.mean_iou);
    assert!(e.spurious.len() <= 1 && e.missed.is_empty(), "{e:?}");
}

#[test]
fn pose_error_of_1_degree_and_2_cm() {
    let (e, _) = run(
        "pose",
        SynthConfig {
            pose_error: Some((1.0, 0.02)),
            ..room()
        },
    );
    assert!(e.mean_iou >= 0.80, "IoU {}", e.mean_iou);
    assert!(e.spurious.len() <= 1 && e.missed.is_empty(), "{e:?}");
}

#[test]
fn a_one_frame_false_detection_leaves_no_object() {
    let (e, _) = run(
        "false",
        SynthConfig {
            false_detection: Some((5, "person".into())),
            ..room()
        },
    );
    assert!(e.spurious.is_empty() && e.missed.is_empty(), "{e:?}");
    assert!(e.mean_iou >= 0.95, "IoU {}", e.mean_iou);
}

#[test]
fn a_phantom_seen_twice_is_removed_by_the_frames_that_see_its_place_empty() {
    let (e, built) = run(
        "phantom",
        SynthConfig {
            persistent_false: Some((5, 2, "poster".into())),
            ..room()
        },
    );
    assert!(e.spurious.is_empty() && e.missed.is_empty(), "{e:?}");
    // The phantom was detected twice (so it was confirmed for a while) and then lost its
    // existence to frames that saw the wall there and detected nothing.
    let p = &built.map.params;
    let phantom = built
        .map
        .objects
        .iter()
        .find(|o| o.label() == "poster")
        .expect("the phantom became a map object");
    assert!(phantom.observations >= 2, "{phantom:?}");
    assert!(phantom.misses >= 1, "no negative evidence: {phantom:?}");
    assert!(!phantom.confirmed(p), "{phantom:?}");
}

#[test]
fn box_and_crate_across_frames_are_one_object() {
    let (e, _) = run(
        "relabel",
        SynthConfig {
            relabel: Some((1, "crate".into())),
            ..room()
        },
    );
    assert!(e.spurious.is_empty() && e.missed.is_empty(), "{e:?}");
    assert!(e.mean_iou >= 0.95, "IoU {}", e.mean_iou);
}

#[test]
fn a_fifth_of_depth_missing() {
    let (e, _) = run(
        "missing",
        SynthConfig {
            missing_depth: 0.2,
            ..room()
        },
    );
    assert!(e.mean_iou >= 0.93, "IoU {}", e.mean_iou);
    assert!(e.spurious.is_empty() && e.missed.is_empty(), "{e:?}");
}

#[test]
fn dilated_masks_do_not_grow_footprints() {
    // A dilated mask spills onto the floor and the wall behind: the depth gates keep them out.
    let (e, _) = run(
        "dilated",
        SynthConfig {
            mask_morph: 3,
            ..room()
        },
    );
    assert!(e.mean_iou >= 0.93, "IoU {}", e.mean_iou);
    assert!(e.spurious.is_empty() && e.missed.is_empty(), "{e:?}");
}

#[test]
fn eroded_masks_shrink_footprints_but_add_nothing() {
    // Erosion removes real surface the map cannot recover: 2 px still finds every object; at
    // 3 px the 0.1 m box (about 10 px across from 5 m) has too few pixels left and is missed.
    let (e, _) = run(
        "eroded2",
        SynthConfig {
            mask_morph: -2,
            ..room()
        },
    );
    assert!(e.mean_iou >= 0.75, "IoU {}", e.mean_iou);
    assert!(e.spurious.is_empty() && e.missed.is_empty(), "{e:?}");
    let (e, _) = run(
        "eroded3",
        SynthConfig {
            mask_morph: -3,
            ..room()
        },
    );
    assert!(e.spurious.is_empty(), "{e:?}");
    assert!(e.missed.len() <= 1, "{e:?}");
}

#[test]
fn every_error_together() {
    let (e, _) = run(
        "all",
        SynthConfig {
            depth_noise: 0.03,
            pose_error: Some((1.0, 0.02)),
            false_detection: Some((5, "person".into())),
            relabel: Some((1, "crate".into())),
            ..room()
        },
    );
    assert!(e.mean_iou >= 0.70, "IoU {}", e.mean_iou);
    assert!(e.missed.is_empty() && e.spurious.len() <= 1, "{e:?}");
}
