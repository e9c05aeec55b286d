//! `coplan map build` and `coplan map query` as a user runs them, on a synthetic sequence.

use std::path::Path;
use std::process::Output;

use coplan_perception::synthetic::{default_objects, render_frames, SynthConfig};
use serde_json::Value;

use crate::common;
use common::tmp;

fn coplan(args: &[&str]) -> Output {
    common::run(args, "")
}

fn frames(dir: &Path) {
    let cfg = SynthConfig {
        frames: 8,
        width: 240,
        height: 180,
        focal: 200.0,
        ..SynthConfig::default()
    };
    render_frames(dir, &default_objects(), &cfg).expect("render");
}

#[test]
fn build_then_plan_then_query() {
    let dir = tmp("build");
    let f = dir.join("frames");
    frames(&f);
    let scene = dir.join("scene.json");
    let o = coplan(&[
        "map",
        "build",
        "--frames",
        f.to_str().expect("utf8"),
        "--out",
        scene.to_str().expect("utf8"),
        "--passable",
        "box=0.3",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(&scene).expect("scene")).expect("json");
    let objs = v["objects"].as_array().expect("objects");
    assert_eq!(objs.len(), 4, "{v}");
    let person = objs
        .iter()
        .find(|o| o["label"] == "person")
        .expect("person");
    assert_eq!(person["passable"], 0.0);
    assert_eq!(person["color"], "orange");
    assert!(objs
        .iter()
        .filter(|o| o["label"] == "box")
        .all(|o| o["passable"] == 0.3));
    // The planner reads it.
    let o = coplan(&[
        "plan",
        "--scene",
        scene.to_str().expect("utf8"),
        "--json",
        "Fly to the person",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Retrieval by label.
    let o = coplan(&[
        "map",
        "query",
        scene.to_str().expect("utf8"),
        "the injured person",
    ]);
    assert!(o.status.success());
    let r: Value = serde_json::from_slice(&o.stdout).expect("json");
    assert_eq!(r["ranking"][0]["label"], "person");
    let o = coplan(&[
        "map",
        "query",
        scene.to_str().expect("utf8"),
        "the blue box",
    ]);
    let r: Value = serde_json::from_slice(&o.stdout).expect("json");
    let top = r["ranking"][0]["id"].as_str().expect("id");
    let blue = objs.iter().find(|o| o["id"] == top).expect("exists");
    assert_eq!(blue["color"], "blue");
    std::fs::remove_dir_all(&dir).ok();
}

/// A corruption: its name, what it does to a good frames folder, the expected message.
type Case<'a> = (&'a str, &'a dyn Fn(&Path), &'a str);

fn bad(args: &[&str], needle: &str) {
    common::fails(args, "", 2, needle);
}

#[test]
fn bad_frames_name_the_file() {
    let dir = tmp("bad");
    let out = dir.join("s.json");
    let out = out.to_str().expect("utf8");
    // Empty folder.
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).expect("mkdir");
    bad(
        &[
            "map",
            "build",
            "--frames",
            empty.to_str().expect("utf8"),
            "--out",
            out,
        ],
        "no frames: expected frame folders",
    );
    // Each corruption on a fresh copy of a good sequence.
    let cases: [Case; 4] = [
        (
            "missing-depth",
            &|f: &Path| std::fs::remove_file(f.join("frame_0002/depth.png")).expect("rm"),
            "frame_0002/depth.png: missing",
        ),
        (
            "small-depth",
            &|f: &Path| {
                coplan_perception::io::write_depth_png(
                    &f.join("frame_0001/depth.png"),
                    10,
                    10,
                    &[1000; 100],
                )
                .expect("w")
            },
            "frame_0001/depth.png: is 10×10",
        ),
        (
            "small-mask",
            &|f: &Path| {
                let dets: Value = serde_json::from_str(
                    &std::fs::read_to_string(f.join("frame_0003/detections.json")).expect("r"),
                )
                .expect("json");
                let name = dets[0]["mask"].as_str().expect("a detection");
                coplan_perception::io::write_png8(
                    &f.join("frame_0003").join(name),
                    5,
                    5,
                    1,
                    &[255; 25],
                )
                .expect("w")
            },
            ".png: mask is 5×5",
        ),
        (
            "bad-pose",
            &|f: &Path| {
                std::fs::write(
                    f.join("frame_0000/pose.json"),
                    r#"{"position": [0, 0, 3], "orientation": [0, 0, 0, 2]}"#,
                )
                .expect("w")
            },
            "frame_0000/pose.json: orientation must be a unit quaternion",
        ),
    ];
    for (name, corrupt, needle) in cases {
        let f = dir.join(name);
        frames(&f);
        corrupt(&f);
        bad(
            &[
                "map",
                "build",
                "--frames",
                f.to_str().expect("utf8"),
                "--out",
                out,
            ],
            needle,
        );
    }
    // A missing folder is an I/O failure (exit 1), not bad input.
    common::fails(
        &["map", "build", "--frames", "/nonexistent", "--out", out],
        "",
        1,
        "/nonexistent",
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn query_refuses_an_embedding_of_the_wrong_dimension_and_bad_scales_are_named() {
    let dir = tmp("query-dim");
    std::fs::create_dir_all(&dir).expect("mkdir");
    let scene = serde_json::json!({
        "arena": {"min": [0.0, 0.0], "max": [10.0, 6.0]},
        "resolution": 0.1,
        "robot": {"start": [0.5, 0.5], "radius": 0.25},
        "safety_margin": 0.1,
        "objects": [{"id": "box-0", "label": "box", "min": [2.0, 2.0], "max": [3.0, 3.0],
                     "passable": 0.0, "embedding": [0.1, 0.2, 0.3]}]
    });
    let sp = dir.join("scene.json");
    std::fs::write(&sp, scene.to_string()).expect("write");
    let ep = dir.join("prompt.json");
    std::fs::write(&ep, "[0.1, 0.2]").expect("write");
    bad(
        &[
            "map",
            "query",
            sp.to_str().expect("utf8"),
            "the box",
            "--embedding",
            ep.to_str().expect("utf8"),
        ],
        "--embedding has 2 dimensions, object box-0 has 3",
    );
    std::fs::write(&ep, "[0.1, 0.2, 0.25]").expect("write");
    let out = coplan(&[
        "map",
        "query",
        sp.to_str().expect("utf8"),
        "the box",
        "--embedding",
        ep.to_str().expect("utf8"),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let f = dir.join("frames");
    frames(&f);
    bad(
        &[
            "map",
            "build",
            "--frames",
            f.to_str().expect("utf8"),
            "--out",
            dir.join("s.json").to_str().expect("utf8"),
            "--depth-scale",
            "0",
        ],
        "--depth-scale must be a positive number",
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// `map eval` compares a built scene with the true one as `coplan_perception::eval` does: here
/// the paper arena against itself with one box moved away (missed, and spurious where it went)
/// and one box shifted by a tenth of its width (found, IoU below 1).
#[test]
#[allow(clippy::unwrap_used)]
fn eval_matches_built_objects_to_true_ones() {
    let dir = tmp("map-eval");
    let truth = common::example("scenes/paper-arena.json");
    let mut scene: Value = serde_json::from_str(&std::fs::read_to_string(&truth).unwrap()).unwrap();
    for o in scene["objects"].as_array_mut().unwrap() {
        let dx = match o["id"].as_str().unwrap() {
            "blue-box" => 5.0,
            "yellow-box" => 0.06,
            _ => 0.0,
        };
        for k in ["min", "max"] {
            o[k][0] = serde_json::json!(o[k][0].as_f64().unwrap() - dx);
        }
    }
    let built = dir.join("built.json");
    std::fs::write(&built, scene.to_string()).unwrap();
    let o = coplan(&["map", "eval", built.to_str().unwrap(), &truth]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let e: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(e["missed"], serde_json::json!(["blue-box"]), "{e:#}");
    assert_eq!(e["spurious"], serde_json::json!(["blue-box"]), "{e:#}");
    let iou = |id: &str| {
        e["matches"]
            .as_array()
            .unwrap()
            .iter()
            .find(|m| m["truth"] == id)
            .unwrap()["iou"]
            .as_f64()
            .unwrap()
    };
    assert_eq!(iou("black-box"), 1.0);
    assert!((iou("yellow-box") - 0.54 / 0.66).abs() < 1e-9, "{e:#}");
    assert_eq!(iou("blue-box"), 0.0);
    let mean = e["mean_iou"].as_f64().unwrap();
    assert!(
        (mean - (4.0 + 0.54 / 0.66 - 1.0) / 5.0).abs() < 1e-9,
        "{e:#}"
    );
}
