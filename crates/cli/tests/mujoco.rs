//! The MuJoCo loop (issue 34): coplan's paths flown by a quadrotor with dynamics in MuJoCo.
//!
//! The physics side is the Python package `python/coplan_mujoco` (MuJoCo's official bindings);
//! these tests run it as a user would, on paths the `coplan` binary plans. They need the
//! `mujoco` Python package: `scripts/test` installs it into its virtual environment and runs
//! them with `--include-ignored`; a plain `cargo test` skips them.

use crate::common;

use std::path::Path;
use std::process::{Command, Output};

use common::{example, ok_json, root, tmp};

/// The Python with MuJoCo: `$COPLAN_PYTHON` (scripts/test's venv), else `python3`.
fn python() -> String {
    std::env::var("COPLAN_PYTHON").unwrap_or_else(|_| "python3".to_owned())
}

/// Runs `python -m <args>` with the repository's Python package on the path, offscreen GL.
fn py(args: &[&str]) -> Output {
    Command::new(python())
        .args(args)
        .env("PYTHONPATH", root().join("python"))
        .env("MUJOCO_GL", "egl")
        .current_dir(root().join("python"))
        .output()
        .expect("python starts")
}

/// Plans with `coplan navigate`, flies the result at `speed` and returns the report.
fn plan_and_fly(
    scene: &str,
    truth: &str,
    to: &[&str],
    speed: &str,
    dir: &Path,
) -> serde_json::Value {
    let mut args = vec!["navigate", "--scene", scene, "--truth", truth];
    for t in to {
        args.extend(["--to", t]);
    }
    let plan = ok_json(&args, "");
    let path = dir.join("plan.json");
    std::fs::write(&path, plan.to_string()).expect("write plan");
    let report = dir.join("report.json");
    let svg = dir.join("flight.svg");
    let out = py(&[
        "-m",
        "coplan_mujoco",
        "fly",
        "--scene",
        scene,
        "--truth",
        truth,
        "--path",
        &path.display().to_string(),
        "--speed",
        speed,
        "--report",
        &report.display().to_string(),
        "--plot",
        &svg.display().to_string(),
    ]);
    let text = std::fs::read_to_string(&report).unwrap_or_else(|_| {
        panic!(
            "no report; python said: {}",
            String::from_utf8_lossy(&out.stderr)
        )
    });
    assert!(std::fs::read_to_string(&svg).is_ok_and(|s| s.starts_with("<svg")));
    serde_json::from_str(&text).expect("report is JSON")
}

#[test]
#[ignore = "needs mujoco (scripts/test installs it)"]
fn python_package_tests() {
    let out = py(&["-m", "unittest", "discover", "-s", "tests", "-t", "."]);
    assert!(
        out.status.success(),
        "python/tests failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
#[ignore = "needs mujoco (scripts/test installs it)"]
fn paper_arena_mission_flown_at_one_metre_a_second_without_contact() {
    let dir = tmp("mujoco-paper");
    let r = plan_and_fly(
        &example("scenes/paper-arena.json"),
        &example("truth/paper-arena.json"),
        &["black-box", "person", "start"],
        "1.0",
        &dir,
    );
    assert_eq!(r["contacts"]["count"], 0, "{:#}", r["contacts"]);
    assert_eq!(r["goals_inside_objects"], 0, "{:#}", r["legs"]);
    let legs = r["legs"].as_array().expect("legs");
    assert_eq!(legs.len(), 3);
    assert!(legs.iter().all(|l| l["reached"] == true), "{legs:?}");
    assert!(r["tracking_error"]["max"].as_f64().expect("max") < 0.3);
}

#[test]
#[ignore = "needs mujoco (scripts/test installs it)"]
fn doorways_mission_flown_at_one_metre_a_second_without_contact() {
    let dir = tmp("mujoco-doorways");
    let r = plan_and_fly(
        &example("scenes/doorways.json"),
        &example("truth/doorways.json"),
        &["person", "start"],
        "1.0",
        &dir,
    );
    assert_eq!(r["contacts"]["count"], 0, "{:#}", r["contacts"]);
    assert_eq!(r["all_reached"], true);
    assert_eq!(r["goals_inside_objects"], 0, "{:#}", r["legs"]);
}

/// At 2.0 m/s a follower holding its cruise speed through the doorways' corners touches
/// `wall-1c` (docs/mujoco.md); obeying the path's speed limits it keeps clear. The person here
/// stands (1.75 m): its legs end at a stand-off point beside it, which no geom contains.
#[test]
#[ignore = "needs mujoco (scripts/test installs it)"]
fn doorways_at_two_metres_a_second_obeying_speed_limits_with_a_standing_person() {
    let dir = tmp("mujoco-doorways-fast");
    let mut scene: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(example("scenes/doorways.json")).expect("scene"),
    )
    .expect("json");
    for o in scene["objects"].as_array_mut().expect("objects") {
        if o["id"] == "person" {
            o["height"] = serde_json::json!(1.75);
        }
    }
    let standing = dir.join("doorways-standing.json");
    std::fs::write(&standing, scene.to_string()).expect("write scene");
    let r = plan_and_fly(
        &standing.display().to_string(),
        &example("truth/doorways.json"),
        &["person", "start"],
        "2.0",
        &dir,
    );
    assert_eq!(r["contacts"]["count"], 0, "{:#}", r["contacts"]);
    assert_eq!(r["all_reached"], true, "{:#}", r["legs"]);
    assert_eq!(r["goals_inside_objects"], 0, "{:#}", r["legs"]);
    let person = r["clearance"]
        .as_array()
        .expect("clearance")
        .iter()
        .find(|c| c["object"] == "person")
        .expect("the person");
    assert!(
        person["surface"].as_f64().expect("surface") > 0.3,
        "{person}"
    );
}

/// The study over generated sites on their true maps (`python -m coplan_mujoco.study`,
/// docs/mujoco.md), one seed at 1.0 m/s: it exits 0 only when every leg is reached, with no
/// contact and no goal inside an object.
#[test]
#[ignore = "needs mujoco (scripts/test installs it)"]
fn a_generated_site_flown_on_its_true_map() {
    let dir = tmp("mujoco-study");
    let out = py(&[
        "-m",
        "coplan_mujoco.study",
        "--coplan",
        env!("CARGO_BIN_EXE_coplan"),
        "--seeds",
        "0",
        "--speeds",
        "1.0",
        "--out",
        &dir.display().to_string(),
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.contains("| 0 | (0.5, 0.5) | yes | 1.0 m/s | 3 / 3 | 0 | 0 |"),
        "{text}"
    );
}

/// Runs `python -m coplan_mujoco mission` on the paper arena with the paper's first command
/// (survey, map build, plan with the scripted operator, flight) and returns its report. The
/// survey renders 320 × 240 every 2 s of flight to keep the test short; the command's defaults
/// are 640 × 480 every 1 s.
fn mission(name: &str, errors: bool) -> serde_json::Value {
    let dir = tmp(name);
    let mut args = vec![
        "-m",
        "coplan_mujoco",
        "mission",
        "--coplan",
        env!("CARGO_BIN_EXE_coplan"),
        "--scene",
    ];
    let (scene, answers) = (
        example("scenes/paper-arena.json"),
        example("truth/paper-arena-answers.json"),
    );
    let out = dir.display().to_string();
    args.extend([scene.as_str(), "--answers", answers.as_str(), "--out", &out]);
    args.extend(["--width", "320", "--height-px", "240", "--frame-dt", "2"]);
    if errors {
        args.push("--errors");
    }
    args.push("Get the medicine from the box and deliver it to the person");
    let run = py(&args);
    let text = std::fs::read_to_string(dir.join("report.json")).unwrap_or_else(|_| {
        panic!(
            "no report; python said: {}",
            String::from_utf8_lossy(&run.stderr)
        )
    });
    let r: serde_json::Value = serde_json::from_str(&text).expect("report is JSON");
    assert!(
        run.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&run.stdout),
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(std::fs::read_to_string(dir.join("flight.svg")).is_ok_and(|s| s.starts_with("<svg")));
    r
}

/// What tests (a) and (b) both require: the survey touched nothing, every true object is on
/// the built map, the operator was asked which box and about the net, and the flight reached
/// both targets (the true black box and person) without a contact or a goal inside an object.
pub(crate) fn assert_mission_flown(r: &serde_json::Value, min_iou: f64) {
    assert_eq!(r["survey"]["contacts"], 0, "{:#}", r["survey"]);
    assert_eq!(r["map"]["missing"], serde_json::json!([]), "{:#}", r["map"]);
    assert!(
        r["map"]["mean_iou"].as_f64().expect("iou") >= min_iou,
        "{:#}",
        r["map"]
    );
    let questions = r["questions"].as_array().expect("questions");
    assert!(
        questions
            .iter()
            .any(|q| q.as_str().is_some_and(|q| q.contains("net"))),
        "{questions:?}"
    );
    let f = &r["flight"];
    assert_eq!(f["contacts"]["count"], 0, "{:#}", f["contacts"]);
    assert_eq!(f["goals_inside_objects"], 0, "{:#}", f["legs"]);
    assert_eq!(f["all_reached"], true, "{:#}", f["legs"]);
    assert_eq!(leg_targets(f), ["black-box", "person"], "{:#}", f["legs"]);
}

/// The objects a flight report's legs went to, in order.
pub(crate) fn leg_targets(report: &serde_json::Value) -> Vec<&str> {
    report["legs"]
        .as_array()
        .expect("legs")
        .iter()
        .filter_map(|l| l["to"].as_str())
        .collect()
}

/// Issue 34's test (a): the paper's first command on the paper arena, the map built from the
/// survey's frames with ideal sensors (poses trusted).
#[test]
#[ignore = "needs mujoco (scripts/test installs it)"]
fn paper_arena_surveyed_mapped_planned_and_flown_with_ideal_sensors() {
    let r = mission("mujoco-mission-ideal", false);
    assert_mission_flown(&r, 0.75);
}

/// Issue 34's test (b): the same with the sensor errors on (masks ±3 px, dropped and false
/// detections, depth noise and holes, pose noise; poses estimated).
#[test]
#[ignore = "needs mujoco (scripts/test installs it)"]
fn paper_arena_surveyed_mapped_planned_and_flown_with_sensor_errors() {
    let r = mission("mujoco-mission-errors", true);
    assert_eq!(r["errors"], true);
    assert_mission_flown(&r, 0.5);
}

/// Renders site `seed` of `python -m coplan_mujoco.sites` (ideal or realistic), builds it with
/// `coplan map build` (`poses`) and evaluates the map against the site's true scene as
/// `coplan_perception::eval` does (footprint IoU, found, spurious).
fn rendered_site(seed: u32, realistic: bool, poses: &str) -> coplan_perception::eval::Evaluation {
    let dir = tmp(&format!("mujoco-site-{seed}-{realistic}"));
    let frames = dir.join("frames").display().to_string();
    let seed_arg = seed.to_string();
    let mut args = vec![
        "-m",
        "coplan_mujoco.sites",
        "--seed",
        &seed_arg,
        "--out",
        &frames,
    ];
    if realistic {
        args.push("--realistic");
    }
    let out = py(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let built = dir.join("map.json").display().to_string();
    let out = common::run(
        &[
            "map", "build", "--frames", &frames, "--out", &built, "--poses", poses,
        ],
        "",
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let read = |p: &str| {
        coplan_core::Scene::from_json(&std::fs::read_to_string(p).expect("scene")).expect("scene")
    };
    let truth = read(&format!("{frames}/truth-scene.json"));
    coplan_perception::eval::evaluate(&read(&built), &truth)
}

/// Issue 33's two rendered sites in `scripts/test`'s full run (development seeds 1 and 2 of
/// `scripts/site-study`; the 8 + 4-site study stays that script's). These are today's levels,
/// kept from regressing, not the targets (ideal ≥ 0.90 mean IoU, realistic ≥ 0.80:
/// docs/perception-format.md says where the study stands): ideal data, poses trusted, every
/// object found, none spurious, mean IoU at least 0.80, the net or curtain at least 0.75;
/// realistic data, default mode, every object found, at most one spurious, mean IoU at least 0.5.
#[test]
#[ignore = "needs mujoco (scripts/test installs it)"]
fn two_rendered_sites_are_mapped_with_every_object_found() {
    for seed in [1, 2] {
        let e = rendered_site(seed, false, "trusted");
        assert!(
            e.missed.is_empty() && e.spurious.is_empty(),
            "ideal {seed}: {e:?}"
        );
        assert!(e.mean_iou >= 0.80, "ideal {seed}: {e:?}");
        for m in e
            .matches
            .iter()
            .filter(|m| m.truth.starts_with("net") || m.truth.starts_with("curtain"))
        {
            assert!(m.iou >= 0.75, "ideal {seed}: {m:?}");
        }
        let e = rendered_site(seed, true, "estimated");
        assert!(
            e.missed.is_empty() && e.spurious.len() <= 1,
            "realistic {seed}: {e:?}"
        );
        assert!(e.mean_iou >= 0.5, "realistic {seed}: {e:?}");
    }
}
