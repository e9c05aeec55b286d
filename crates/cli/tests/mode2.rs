//! `coplan sim` and `coplan intent` as a user runs them.

use serde_json::Value;

use crate::common;
use common::run;

fn layout(name: &str) -> String {
    common::example(&format!("layouts/{name}.json"))
}

fn sim(layout_name: &str, human: &str, op: &str, policy: &str, extra: &[&str]) -> Value {
    let l = layout(layout_name);
    let mut args = vec![
        "sim",
        "--layout",
        &l,
        "--human",
        human,
        "--operator",
        op,
        "--policy",
        policy,
        "--seed",
        "7",
    ];
    args.extend_from_slice(extra);
    let out = run(&args, "");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("json")
}

#[test]
fn sim_runs_every_layout_to_completion() {
    for l in ["triangle", "line", "wall", "paper-arena"] {
        for policy in ["proposed", "noncoop"] {
            let v = sim(l, "ambiguous", "2", policy, &[]);
            assert_eq!(v["timed_out"], false, "{l} {policy}");
            assert_eq!(v["tasks"].as_array().expect("tasks").len(), 3);
            let total = v["total_distance"].as_f64().expect("n");
            let parts =
                v["robot_distance"].as_f64().expect("n") + v["human_distance"].as_f64().expect("n");
            assert!((total - parts).abs() < 1e-9);
            let p = v["intent"]["avg_true_prob"].as_f64().expect("n");
            assert!((0.0..=1.0).contains(&p));
            // Reported, not timed here: speed is checked by benchmarks (docs/benchmarks.md), and a
            // threshold in a test fails on a loaded machine.
            assert!(v["realtime_factor"].as_f64().expect("n") > 0.0, "{v}");
        }
    }
}

#[test]
fn sim_is_deterministic_for_a_seed() {
    let mut a = sim("triangle", "rational-b", "1", "proposed", &[]);
    let mut b = sim("triangle", "rational-b", "1", "proposed", &[]);
    a.as_object_mut().expect("obj").remove("realtime_factor");
    b.as_object_mut().expect("obj").remove("realtime_factor");
    assert_eq!(a, b);
}

#[test]
fn sim_trace_has_one_row_per_step_and_belief_is_a_distribution() {
    let dir = std::env::temp_dir().join(format!("coplan-trace-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp");
    let trace = dir.join("trace.csv");
    let v = sim(
        "wall",
        "rational-a",
        "1",
        "proposed",
        &["--trace", trace.to_str().expect("utf8")],
    );
    let text = std::fs::read_to_string(&trace).expect("trace written");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    assert_eq!(header[0], "t");
    assert!(header.contains(&"p_casualty"));
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len() as u64, v["steps"].as_u64().expect("steps"));
    let first_p = header
        .iter()
        .position(|h| h.starts_with("p_"))
        .expect("p cols");
    for r in rows.iter().step_by(97) {
        let f: Vec<&str> = r.split(',').collect();
        let done = f[f.len() - 1];
        let mut sum = 0.0;
        for (k, h) in header.iter().enumerate().skip(first_p).take(3) {
            let p: f64 = f[k].parse().expect("p");
            if done.split(';').any(|d| format!("p_{d}") == *h) {
                assert_eq!(p, 0.0, "finished tasks have no mass");
            }
            sum += p;
        }
        if done.split(';').filter(|s| !s.is_empty()).count() < 3 {
            assert!((sum - 1.0).abs() < 1e-3, "row {r}");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn intent_replays_a_trajectory() {
    let mut csv = String::from("t,x,y,completed\n");
    // Walk from (11, 1) straight to box-east (9.5, 4.5), which is then finished.
    for k in 0..=200 {
        let f = k as f64 / 200.0;
        let (x, y) = (11.0 - 1.5 * f, 1.0 + 3.5 * f);
        let done = if k > 190 { "box-east" } else { "" };
        csv.push_str(&format!("{:.2},{x:.4},{y:.4},{done}\n", k as f64 * 0.02));
    }
    let l = layout("triangle");
    let out = run(&["intent", "--layout", &l, "--trajectory", "-"], &csv);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lines: Vec<Value> = String::from_utf8(out.stdout)
        .expect("utf8")
        .lines()
        .map(|l| serde_json::from_str(l).expect("json line"))
        .collect();
    assert_eq!(lines.len(), 201);
    assert!(lines[0]["belief"]["box-east"].as_f64().expect("p") < 0.5);
    assert_eq!(lines[150]["human_intent"], "box-east");
    assert_eq!(lines[200]["belief"]["box-east"], 0.0);
    for v in &lines {
        let s: f64 = v["belief"]
            .as_object()
            .expect("map")
            .values()
            .map(|p| p.as_f64().expect("p"))
            .sum();
        assert!((s - 1.0).abs() < 1e-9);
    }
}

fn bad(args: &[&str], stdin: &str, needle: &str) {
    common::fails(args, stdin, 2, needle);
}

#[test]
fn bad_mode2_input_is_named() {
    let l = layout("triangle");
    let intent = ["intent", "--layout", l.as_str(), "--trajectory", "-"];
    bad(&intent, "", "the trajectory is empty");
    bad(&intent, "a,b,c\n", "the header must be `t,x,y,completed`");
    bad(
        &intent,
        "t,x,y,completed\n0,1,1,\n0,1,1,\n",
        "line 3: time 0 does not increase",
    );
    bad(
        &intent,
        "t,x,y,completed\n0,1,one,\n",
        "line 2: `y` is not a number",
    );
    bad(
        &intent,
        "t,x,y,completed\n0,1,1,ghost\n",
        "unknown task id `ghost`",
    );
    bad(
        &[
            "intent",
            "--layout",
            l.as_str(),
            "--trajectory",
            "-",
            "--gamma",
            "0",
        ],
        "t,x,y\n0,1,1\n",
        "--gamma",
    );
    let sim = |stdin: &str, needle: &str| {
        bad(
            &[
                "sim",
                "--layout",
                "-",
                "--human",
                "ambiguous",
                "--operator",
                "1",
                "--policy",
                "proposed",
            ],
            stdin,
            needle,
        )
    };
    sim(r#"{"tasks": []}"#, "`tasks`: at least one task");
    sim(
        r#"{"tasks": [{"id": "a", "kind": "independent", "pos": [1, 1]}, {"id": "a", "kind": "cooperative", "pos": [2, 2]}]}"#,
        "duplicate task id `a`",
    );
    sim(
        r#"{"tasks": [{"id": "a", "kind": "helpful", "pos": [1, 1]}]}"#,
        "tasks[0].kind",
    );
    sim(
        r#"{"tasks": [{"id": "a", "kind": "independent", "pos": [20, 1]}]}"#,
        "tasks[0].pos",
    );
    sim(
        r#"{"tasks": [{"id": "a", "kind": "independent", "pos": [3, 3]}],
            "obstacles": [{"min": [2, 0], "max": [2.2, 6]}]}"#,
        "cannot be reached",
    );
    let out = run(
        &[
            "sim",
            "--layout",
            &l,
            "--human",
            "ambiguous",
            "--operator",
            "3",
            "--policy",
            "proposed",
        ],
        "",
    );
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn intent_follows_the_papers_formula_by_default_and_the_old_reading_on_request() {
    // Two tasks 1 m and 3 m from the human's start; γ = 0.5. The expected beliefs were
    // computed by hand from p_t ∝ (1 − γ)·p_{t−1} + γ·exp(−0.3·d + c) (see the unit test
    // `the_literal_formula_matches_a_hand_computed_trace` for the arithmetic).
    let layout = r#"{"tasks": [
        {"id": "near", "kind": "independent", "pos": [6, 1]},
        {"id": "far", "kind": "independent", "pos": [2, 1]}]}"#;
    let dir = common::tmp("intent-literal");
    let lp = dir.join("layout.json");
    std::fs::write(&lp, layout).expect("layout");
    let csv = "t,x,y,completed\n0.00,5,1,\n0.01,5.01,1,\n0.02,5.0101,1,\n";
    let beliefs = |extra: &[&str]| -> Vec<f64> {
        let mut args = vec![
            "intent",
            "--layout",
            lp.to_str().expect("utf8"),
            "--trajectory",
            "-",
            "--gamma",
            "0.5",
        ];
        args.extend_from_slice(extra);
        let out = run(&args, csv);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout)
            .expect("utf8")
            .lines()
            .map(|l| {
                let v: Value = serde_json::from_str(l).expect("json");
                v["belief"]["near"].as_f64().expect("p")
            })
            .collect()
    };
    let raw = beliefs(&[]);
    let want = [0.577_826_778_289, 0.819_719_918_952, 0.727_416_642_666];
    for (got, want) in raw.iter().zip(want) {
        assert!((got - want).abs() < 1e-9, "{raw:?}");
    }
    assert_eq!(raw, beliefs(&["--evidence", "raw"]));
    // The normalised reading: the first step is 0.25 + 0.5·e^−0.3/(e^−0.3 + e^−0.9).
    let norm = beliefs(&["--evidence", "normalised"]);
    let (e1, e2) = ((-0.3f64).exp(), (-0.9f64).exp());
    assert!(
        (norm[0] - (0.25 + 0.5 * e1 / (e1 + e2))).abs() < 1e-12,
        "{norm:?}"
    );
    assert_ne!(norm, raw);
    let out = run(
        &[
            "intent",
            "--layout",
            lp.to_str().expect("utf8"),
            "--trajectory",
            "-",
            "--evidence",
            "mixed",
        ],
        csv,
    );
    assert_eq!(out.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn sim_takes_every_policy_and_human_model() {
    for policy in ["proposed", "noncoop", "lookahead"] {
        for model in ["omniscient", "sight", "give-way", "unreactive"] {
            let v = sim("wall", "rational-b", "1", policy, &["--human-model", model]);
            assert_eq!(v["timed_out"], false, "{policy} {model}");
            assert_eq!(v["human_model"], model);
            assert_eq!(v["policy"], policy);
            assert_eq!(v["evidence"], "raw");
            // The posterior over the human's behaviour, by hypothesis (issue 38).
            let k = v["knowledge"].as_object().expect("a knowledge object");
            let names: Vec<&str> = k.keys().map(String::as_str).collect();
            for n in ["omniscient", "sight", "give-way", "unreactive", "undecided"] {
                assert!(names.contains(&n), "{names:?}");
            }
            let sum: f64 = k.values().filter_map(serde_json::Value::as_f64).sum();
            assert!((sum - 1.0).abs() < 1e-9, "{k:?}");
        }
    }
}
