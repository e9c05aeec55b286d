//! Runs the `coplan` binary as a user would, on the example scenes and on bad input.

use std::process::Output;

use serde_json::Value;

use crate::common;

use common::example;

fn run(args: &[&str], stdin: Option<&str>) -> Output {
    common::run(args, stdin.unwrap_or(""))
}

fn ok_json(args: &[&str], stdin: Option<&str>) -> Value {
    common::ok_json(args, stdin.unwrap_or(""))
}

fn strings(v: &Value) -> Vec<String> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|s| s.as_str().expect("string").to_string())
        .collect()
}

#[test]
fn candidates_on_doorways_scene() {
    let v = ok_json(
        &[
            "candidates",
            "--scene",
            &example("scenes/doorways.json"),
            "--to",
            "person",
        ],
        None,
    );
    let cands = v["candidates"].as_array().expect("candidates");
    let hyps: Vec<Vec<String>> = cands.iter().map(|c| strings(&c["hypothesis"])).collect();
    assert_eq!(
        hyps,
        vec![
            vec!["net", "fire"],
            vec!["net"],
            vec!["smoke", "fire"],
            vec!["smoke"]
        ]
    );
    let costs: Vec<f64> = cands
        .iter()
        .map(|c| c["cost"].as_f64().expect("cost"))
        .collect();
    assert!(costs.windows(2).all(|w| w[0] <= w[1]));
    assert_eq!(strings(&v["pruned"]), vec!["yellow-box"]);
    assert_eq!(v["priors"]["fire"], 0.1);
    // The first waypoint is the robot's start, the last the person's centre.
    let wp = cands[0]["waypoints"].as_array().expect("waypoints");
    assert_eq!(wp[0], serde_json::json!([1.0, 1.5]));
    assert_eq!(wp[wp.len() - 1], serde_json::json!([10.85, 2.95]));
}

#[test]
fn policy_reads_candidates_from_stdin() {
    let cands = run(
        &[
            "candidates",
            "--scene",
            &example("scenes/doorways.json"),
            "--to",
            "person",
        ],
        None,
    );
    assert!(cands.status.success());
    let text = String::from_utf8(cands.stdout).expect("utf8");
    let v = ok_json(&["policy", "--candidates", "-"], Some(&text));
    assert_eq!(v["exact"], true);
    let expected = v["expected_cost"].as_f64().expect("number");
    // Asking the three relevant objects at once costs 13; nothing cheaper resolves them all.
    assert!((11.0..=13.0 + 1e-9).contains(&expected));
    let policy = &v["policy"];
    assert!(policy["ask"].is_array());
    let total: f64 = policy["answers"]
        .as_array()
        .expect("answers")
        .iter()
        .map(|a| a["probability"].as_f64().expect("p"))
        .sum();
    assert!((total - 1.0).abs() < 1e-9);
}

#[test]
fn policy_with_cheap_questions_asks_one_object_at_a_time() {
    let input = r#"{"candidates": [{"cost": 1, "hypothesis": ["fire", "net"]},
                                   {"cost": 2, "hypothesis": ["smoke"]},
                                   {"cost": 3, "hypothesis": []}],
                    "priors": {"fire": 0.05, "net": 0.5, "smoke": 0.5}}"#;
    let v = ok_json(&["policy", "--candidates", "-"], Some(input));
    // With λ1 = 10, λ2 = 1: fire and smoke first, the net only if the fire is passable.
    assert_eq!(strings(&v["policy"]["ask"]), vec!["fire", "smoke"]);
    assert!((v["expected_cost"].as_f64().expect("number") - 12.55).abs() < 1e-9);
    let v = ok_json(
        &[
            "policy",
            "--candidates",
            "-",
            "--query-cost",
            "0",
            "--verify-cost",
            "1",
        ],
        Some(input),
    );
    assert_eq!(v["policy"]["ask"].as_array().expect("ask").len(), 1);
}

/// The paper arena's leg from the black box to the person: through the net (p = 0.5) or around
/// it, a little longer.
fn net_leg() -> (String, f64, f64) {
    let out = run(
        &[
            "candidates",
            "--scene",
            &example("scenes/paper-arena.json"),
            "--from",
            "black-box",
            "--to",
            "person",
        ],
        None,
    );
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).expect("utf8");
    let v: Value = serde_json::from_str(&text).expect("json");
    let cost = |i: usize| v["candidates"][i]["cost"].as_f64().expect("cost");
    assert_eq!(strings(&v["candidates"][0]["hypothesis"]), vec!["net"]);
    assert!(strings(&v["candidates"][1]["hypothesis"]).is_empty());
    (text, cost(0), cost(1))
}

#[test]
fn distance_cost_asks_about_the_net_only_when_the_detour_is_worth_a_question() {
    let (cands, through, around) = net_leg();
    // Asking costs λ1 + λ2 = 11 and saves μ × (around − through) half the time.
    let threshold = 11.0 / (0.5 * (around - through));
    let policy = |mu: f64| {
        ok_json(
            &[
                "policy",
                "--candidates",
                "-",
                "--distance-cost",
                &mu.to_string(),
            ],
            Some(&cands),
        )
    };
    let below = policy(threshold * 0.95);
    assert_eq!(below["policy"]["stop"], true, "{below}");
    assert_eq!(below["policy"]["result"]["candidate"], 1);
    let e = below["expected_cost"].as_f64().expect("number");
    assert!((e - threshold * 0.95 * around).abs() < 1e-6 * e);
    assert_eq!(below["distance_cost"], threshold * 0.95);
    let above = policy(threshold * 1.05);
    assert_eq!(strings(&above["policy"]["ask"]), vec!["net"], "{above}");
    let e = above["expected_cost"].as_f64().expect("number");
    let mu = threshold * 1.05;
    assert!((e - (11.0 + mu * 0.5 * (through + around))).abs() < 1e-6 * e);
    // Without the flag: the paper's policy, which asks whatever the detour.
    let paper = ok_json(&["policy", "--candidates", "-"], Some(&cands));
    assert_eq!(strings(&paper["policy"]["ask"]), vec!["net"]);
    assert_eq!(paper["expected_cost"], 11.0);
    assert!(paper.get("distance_cost").is_none());
    // 0 is not the paper's policy: flying is free, so nothing is asked.
    assert_eq!(policy(0.0)["policy"]["stop"], true);
    bad(
        &["policy", "--candidates", "-", "--distance-cost", "-1"],
        &cands,
        "`distance_cost` must be a finite non-negative number",
    );
}

#[test]
fn navigate_with_a_distance_cost_flies_around_the_net_without_asking() {
    let v = ok_json(
        &[
            "navigate",
            "--scene",
            &example("scenes/paper-arena.json"),
            "--from",
            "black-box",
            "--to",
            "person",
            "--truth",
            &example("truth/paper-arena.json"),
            "--distance-cost",
            "1",
        ],
        None,
    );
    assert_eq!(v["queries"], 0, "{v}");
    let (_, _, around) = net_leg();
    assert!((v["flight_cost"].as_f64().expect("number") - around).abs() < 1e-6);
    assert_eq!(v["total_cost"], v["flight_cost"]);
    assert!(strings(&v["legs"][0]["hypothesis"]).is_empty());
    assert!((v["legs"][0]["cost"].as_f64().expect("cost") - around).abs() < 1e-6);
}

#[test]
fn policy_fallback_is_reported() {
    let input = r#"{"candidates": [{"cost": 1, "hypothesis": ["a"]}, {"cost": 2, "hypothesis": ["b"]}],
                    "priors": {"a": 0.5, "b": 0.5}}"#;
    let out = run(
        &["policy", "--candidates", "-", "--exact-limit", "1"],
        Some(input),
    );
    assert!(out.status.success());
    let v: Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(v["exact"], false);
    assert!(v["fallback"]
        .as_str()
        .expect("reason")
        .contains("exact limit"));
    assert!(String::from_utf8_lossy(&out.stderr).contains("bounded"));
    // The bounded policy certifies itself: a sound lower bound and the gap to it.
    let (e, lb) = (
        v["expected_cost"].as_f64().expect("cost"),
        v["lower_bound"].as_f64().expect("bound"),
    );
    assert!(lb <= e && lb > 0.0, "{v}");
    let gap = v["gap_percent"].as_f64().expect("gap");
    assert!((gap - 100.0 * (e - lb) / lb).abs() < 1e-4, "{v}");
    // A probe of the admissible search solves this small set: its bound is the optimum, so the
    // gap (none here) is the policy's.
    assert_eq!(v["certificate"]["gap_from"], "policy", "{v}");
    // The exact policy's bound is its own cost; the greedy one's is one question.
    let exact = ok_json(&["policy", "--candidates", "-"], Some(input));
    assert_eq!(exact["lower_bound"], exact["expected_cost"]);
    assert_eq!(exact["gap_percent"], 0.0);
    assert_eq!(exact["certificate"]["gap_from"], "none");
    let out = run(
        &["policy", "--candidates", "-", "--exact-limit", "0"],
        Some(input),
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("greedy"));
    let v: Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(v["lower_bound"], 11.0);
    assert_eq!(v["certificate"]["gap_from"], "unknown");
}

#[test]
fn navigate_with_truth_file() {
    let v = ok_json(
        &[
            "navigate",
            "--scene",
            &example("scenes/doorways.json"),
            "--to",
            "person",
            "--truth",
            &example("truth/doorways.json"),
        ],
        None,
    );
    let leg = &v["legs"][0];
    assert_eq!(strings(&leg["hypothesis"]), vec!["smoke"]);
    let queries = v["queries"].as_u64().expect("queries");
    let verified = v["objects_verified"].as_u64().expect("verified");
    let cost = v["interaction_cost"].as_f64().expect("cost");
    assert!(queries >= 1);
    assert!((cost - (10.0 * queries as f64 + verified as f64)).abs() < 1e-9);
    assert_eq!(
        v["transcript"].as_array().expect("turns").len() as u64,
        queries
    );
    // Never asked about the pruned yellow box.
    let asked: Vec<String> = v["transcript"]
        .as_array()
        .expect("turns")
        .iter()
        .flat_map(|t| strings(&t["ask"]))
        .collect();
    assert!(!asked.contains(&"yellow-box".to_string()));
    // The path keeps clear of every wall and of the blocked net and fire.
    let scene: Value = serde_json::from_str(
        &std::fs::read_to_string(example("scenes/doorways.json")).expect("scene"),
    )
    .expect("json");
    let wps: Vec<[f64; 2]> = leg["waypoints"]
        .as_array()
        .expect("wps")
        .iter()
        .map(|p| [p[0].as_f64().expect("x"), p[1].as_f64().expect("y")])
        .collect();
    for o in scene["objects"].as_array().expect("objects") {
        let id = o["id"].as_str().expect("id");
        if id == "person" || id == "smoke" || id == "yellow-box" {
            continue;
        }
        let (x0, y0) = (
            o["min"][0].as_f64().expect("n"),
            o["min"][1].as_f64().expect("n"),
        );
        let (x1, y1) = (
            o["max"][0].as_f64().expect("n"),
            o["max"][1].as_f64().expect("n"),
        );
        for w in wps.windows(2) {
            for t in 0..=100 {
                let f = t as f64 / 100.0;
                let x = w[0][0] + f * (w[1][0] - w[0][0]);
                let y = w[0][1] + f * (w[1][1] - w[0][1]);
                let inside = x >= x0 && x <= x1 && y >= y0 && y <= y1;
                assert!(!inside, "path point ({x}, {y}) inside {id}");
            }
        }
    }
}

#[test]
fn navigate_joint_mission_asks_each_object_once() {
    let v = ok_json(
        &[
            "navigate",
            "--scene",
            &example("scenes/paper-arena.json"),
            "--to",
            "black-box",
            "--to",
            "person",
            "--to",
            "start",
            "--truth",
            &example("truth/paper-arena.json"),
        ],
        None,
    );
    assert_eq!(v["legs"].as_array().expect("legs").len(), 3);
    let mut asked: Vec<String> = v["transcript"]
        .as_array()
        .expect("turns")
        .iter()
        .flat_map(|t| strings(&t["ask"]))
        .collect();
    let n = asked.len();
    asked.sort();
    asked.dedup();
    assert_eq!(asked.len(), n, "no object asked twice");
    for leg in v["legs"].as_array().expect("legs") {
        assert!(
            strings(&leg["hypothesis"]).is_empty(),
            "both obstacles blocked"
        );
    }
}

#[test]
fn navigate_on_the_terminal() {
    let out = run(
        &[
            "navigate",
            "--scene",
            &example("scenes/doorways.json"),
            "--to",
            "person",
        ],
        Some("maybe\nn\ny\nn\n"),
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("Question 1: can I pass through"), "{err}");
    assert!(err.contains("Please answer"), "{err}");
    let v: Value = serde_json::from_slice(&out.stdout).expect("json");
    assert!(v["legs"][0]["waypoints"].is_array());
}

#[test]
fn terminal_input_closed_is_an_error_not_a_panic() {
    let out = run(
        &[
            "navigate",
            "--scene",
            &example("scenes/doorways.json"),
            "--to",
            "person",
        ],
        Some(""),
    );
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("standard input closed"), "{err}");
    assert!(!err.contains("panicked"));
}

#[test]
fn no_safe_path_exits_3() {
    let out = run(
        &[
            "navigate",
            "--scene",
            &example("scenes/doorways.json"),
            "--to",
            "person",
            "--truth",
            "-",
        ],
        Some(r#"{"net": false, "smoke": false}"#),
    );
    assert_eq!(out.status.code(), Some(3));
    let v: Value = serde_json::from_slice(&out.stdout).expect("json still printed");
    assert!(v["legs"][0]["path"].is_null());
    assert!(String::from_utf8_lossy(&out.stderr).contains("no safe path"));
}

const GOOD: &str = r#"{"arena": {"min": [0, 0], "max": [4, 2]}, "resolution": 0.1,
  "robot": {"start": [0.5, 1.0], "radius": 0.2},
  "objects": [{"id": "box", "label": "box", "min": [2, 0.8], "max": [2.4, 1.2], "passable": 0}]}"#;

fn bad(args: &[&str], stdin: &str, needle: &str) {
    let err = common::fails(args, stdin, 2, needle);
    assert_eq!(err.lines().count(), 1, "one line: {err}");
}

fn bad_scene(scene: &str, needle: &str) {
    bad(
        &["candidates", "--scene", "-", "--to", "3.5,1"],
        scene,
        needle,
    );
}

#[test]
fn bad_scenes_name_the_field() {
    bad_scene("{\"arena\": ", "EOF while parsing");
    bad_scene(
        &GOOD.replace(r#""radius": 0.2"#, r#""radius": "big""#),
        "robot.radius",
    );
    bad_scene(
        &GOOD.replace(r#""label": "box", "#, ""),
        "missing field `label`",
    );
    bad_scene(
        &GOOD.replace(r#""passable": 0}"#, r#""passable": 0}, {"id": "box", "label": "b", "min": [0,0], "max": [0.1,0.1], "passable": 0}"#),
        "duplicate object id `box`",
    );
    bad_scene(&GOOD.replace("0.2}", "NaN}"), "robot");
    bad_scene(
        &GOOD.replace(r#""radius": 0.2"#, r#""radius": 1e999"#),
        "robot.radius",
    );
    bad_scene(
        &GOOD.replace(r#""min": [2, 0.8]"#, r#""min": [3, 0.8]"#),
        "min [3.0, 0.8] exceeds max [2.4, 1.2]",
    );
    bad_scene(
        &GOOD.replace("0.1,", "-0.1,"),
        "`resolution`: must be positive",
    );
    bad_scene(
        &GOOD.replace("0.1,", "0,"),
        "`resolution`: must be positive",
    );
    bad_scene(
        &GOOD.replace(r#""start": [0.5, 1.0]"#, r#""start": [5, 1.0]"#),
        "`robot.start`",
    );
    bad_scene(
        &GOOD.replace(r#""start": [0.5, 1.0]"#, r#""start": [2.2, 1.0]"#),
        "start [2.2, 1.0] lies inside certain obstacle `box`",
    );
    bad_scene(
        &GOOD.replace(r#""passable": 0}"#, r#""passable": 1.5}"#),
        "objects[0].passable",
    );
    bad_scene(
        &GOOD.replace("0.1,", "0.000001,"),
        "cells, more than the limit",
    );
    bad_scene(
        &GOOD.replace(r#""label""#, r#""colour": "red", "label""#),
        "unknown field `colour`",
    );
}

#[test]
fn bad_targets_name_the_value() {
    bad(
        &["candidates", "--scene", "-", "--to", "ghost"],
        GOOD,
        "unknown object id `ghost`",
    );
    bad(
        &["candidates", "--scene", "-", "--to", "9,9"],
        GOOD,
        "goal [9.0, 9.0] lies outside the arena",
    );
    bad(
        &["candidates", "--scene", "-", "--to", "2.1,1.0"],
        GOOD,
        "goal [2.1, 1.0] lies inside certain obstacle `box`",
    );
    bad(
        &[
            "candidates",
            "--scene",
            "-",
            "--to",
            "3.5,1",
            "--from",
            "-1,1",
        ],
        GOOD,
        "start [-1.0, 1.0] lies outside the arena",
    );
    // A missing file is an I/O failure (exit 1), not bad input.
    common::fails(
        &[
            "navigate",
            "--scene",
            "-",
            "--to",
            "3.5,1",
            "--truth",
            "/nonexistent/t.json",
        ],
        GOOD,
        1,
        "reading /nonexistent/t.json",
    );
    common::fails(
        &[
            "candidates",
            "--scene",
            "/nonexistent/scene.json",
            "--to",
            "1,1",
        ],
        "",
        1,
        "reading /nonexistent/scene.json",
    );
}

#[test]
fn bad_candidate_files_name_the_field() {
    let p = |s: &str, needle: &str| bad(&["policy", "--candidates", "-"], s, needle);
    p("42", "invalid type: integer");
    p(
        r#"{"candidates": [{"cost": 1, "hypothesis": ["a"]}], "priors": {"a": 1.5}}"#,
        "prior of `a` must be a probability",
    );
    p(
        r#"{"candidates": [{"cost": -1, "hypothesis": []}], "priors": {}}"#,
        "candidates[0].cost",
    );
    p(
        r#"{"candidates": [{"cost": 1, "hypothesis": ["a"]}], "priors": {}}"#,
        "names `a`, which has no entry in `priors`",
    );
    p(
        r#"{"candidates": [{"cost": 1, "hypothesis": "a"}], "priors": {}}"#,
        "candidates[0].hypothesis",
    );
    bad(
        &["policy", "--candidates", "-", "--query-cost", "-1"],
        r#"{"candidates": [], "priors": {}}"#,
        "`query_cost` must be a finite non-negative number",
    );
}

#[test]
fn help_documents_every_command() {
    for cmd in ["candidates", "policy", "navigate"] {
        let out = run(&[cmd, "--help"], None);
        assert!(out.status.success());
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(text.contains("--"), "{text}");
    }
    let out = run(&["--help"], None);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("Exit codes"));
}
