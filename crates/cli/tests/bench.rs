//! A reduced `coplan bench` through the binary: output files parse and the numbers agree with
//! each other.

use std::process::Command;

use serde_json::Value;

use crate::common;
use common::{root, tmp};

/// The binary, run from the repository root (where the scenario and layout folders are).
fn coplan() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_coplan"));
    c.current_dir(root());
    c
}

/// The `results.json` a bench wrote into `out`.
fn results(out: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).expect("results"))
        .expect("json")
}

#[test]
fn reduced_mode1_bench_is_consistent() {
    let out = tmp("m1");
    let o = coplan()
        .args([
            "bench",
            "mode1",
            "--seeds",
            "2",
            "--only",
            "simple-colour-0",
            "--only",
            "simple-obstacle-0",
            "--only",
            "complex-1",
            "--random",
            "3",
            "--seed",
            "5",
            "--out",
        ])
        .arg(&out)
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("| simple | proposed |"), "{stdout}");
    assert!(stdout.contains("random-scene sweep"));
    assert!(stdout.contains("seeds agree"));
    let v = results(&out);
    let runs = v["mode1"]["runs"].as_array().expect("runs");
    assert_eq!(runs.len(), 3 * 4 * 2);
    // Every proposed run that asked about obstacles carries its certificate; these are exact.
    for r in runs.iter().filter(|r| r["expected_cost"].is_number()) {
        assert_eq!(r["expected_cost_lower_bound"], r["expected_cost"], "{r}");
    }
    // Each summary row's success rate is the share of successful runs it covers.
    for row in v["mode1"]["summary"].as_array().expect("summary") {
        let (m, c) = (
            row["method"].as_str().expect("m"),
            row["category"].as_str().expect("c"),
        );
        let rs: Vec<&Value> = runs
            .iter()
            .filter(|r| r["method"] == m && (c == "all" || r["category"] == c))
            .collect();
        assert_eq!(row["runs"].as_u64().expect("n") as usize, rs.len());
        let share = rs.iter().filter(|r| r["success"] == true).count() as f64 / rs.len() as f64;
        assert!((row["success_rate"].as_f64().expect("rate") - share).abs() < 1e-12);
        let q: f64 = rs
            .iter()
            .map(|r| r["queries"].as_f64().expect("q"))
            .sum::<f64>()
            / rs.len() as f64;
        assert!((row["queries"].as_f64().expect("q") - q).abs() < 1e-9);
    }
    for r in runs {
        let cost = r["interaction_cost"].as_f64().expect("cost");
        let q = r["queries"].as_f64().expect("q");
        let ver = r["objects_verified"].as_f64().expect("v");
        assert!((cost - (10.0 * q + ver)).abs() < 1e-9, "{r}");
        if r["method"] == "proposed" {
            assert_eq!(r["success"], true, "proposed must succeed: {r}");
        }
    }
    assert_eq!(
        v["mode1"]["random"]["runs"]
            .as_array()
            .expect("random")
            .len(),
        3 * 4
    );
    for f in [
        "mode1.md",
        "mode1-queries.svg",
        "mode1-path-length.svg",
        "mode1-interaction-cost.svg",
    ] {
        let text = std::fs::read_to_string(out.join(f)).expect(f);
        assert!(!text.is_empty());
        if f.ends_with(".svg") {
            assert!(text.contains("<svg"));
        }
    }
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn mode2_bench_tables_and_figure() {
    let out = tmp("m2");
    let o = coplan()
        .args(["bench", "mode2", "--jobs", "2", "--out"])
        .arg(&out)
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("24 runs per method; evidence raw"),
        "{stdout}"
    );
    for row in [
        "| Non-cooperative (baseline) | 24 |",
        "| Proposed (paper's rules) | 24 |",
        "| Look-ahead | 24 |",
        "| Hindsight ceiling (best fixed robot order) | 24 |",
        "| paper-arena |",
        "| wall |",
        "| 71.9 % |",
    ] {
        assert!(stdout.contains(row), "{row} in {stdout}");
    }
    let v = results(&out);
    let groups = v["mode2"]["groups"].as_array().expect("groups");
    assert_eq!(groups.len(), 1);
    assert_eq!(groups[0]["policies"].as_array().expect("policies").len(), 3);
    let runs = std::fs::read_to_string(out.join("mode2-runs.csv")).expect("runs csv");
    let mut lines = runs.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).expect(name);
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 72);
    for r in &rows {
        assert_eq!(r.len(), header.len());
        assert_eq!(r[col("timed_out")], "false", "{r:?}");
        assert!(r[col("time")].parse::<f64>().expect("time") > 0.0);
    }
    let ceilings = std::fs::read_to_string(out.join("mode2-ceilings.csv")).expect("ceilings");
    let rows: Vec<&str> = ceilings.lines().skip(1).collect();
    assert_eq!(rows.len(), 24);
    for r in rows {
        // The best order is an order of the layout's three tasks.
        let order = r.rsplit(',').next().expect("order");
        let mut ids: Vec<&str> = order.split(';').collect();
        ids.sort();
        ids.dedup();
        assert_eq!(ids.len(), 3, "{r}");
    }
    let svg =
        std::fs::read_to_string(out.join("mode2-progress-shipped-omniscient.svg")).expect("figure");
    assert!(svg.contains("<polyline") || svg.contains("<path"));
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn mode2_bench_runs_every_human_model_and_names_bad_choices() {
    let o = coplan()
        .args([
            "bench",
            "mode2",
            "--human-model",
            "all",
            "--no-ceiling",
            "--evidence",
            "normalised",
            "--quiet",
        ])
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    for m in ["omniscient", "sight", "give-way", "unreactive"] {
        assert!(
            stdout.contains(&format!("## Mode 2: shipped suite, {m} human")),
            "{stdout}"
        );
    }
    assert!(stdout.contains("evidence normalised"));
    assert!(!stdout.contains("Hindsight ceiling"));
    for (flag, value) in [("--suite", "everything"), ("--human-model", "psychic")] {
        let o = coplan()
            .args(["bench", "mode2", flag, value])
            .output()
            .expect("runs");
        assert_eq!(o.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&o.stderr).contains(value));
    }
}

#[test]
fn distance_sweep_trades_questions_for_path_length() {
    let out = tmp("m1-distance");
    let o = coplan()
        .args([
            "bench",
            "mode1",
            "--seeds",
            "1",
            "--distance-sweep",
            "0,5,1000",
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("price on distance"));
    let v = results(&out);
    let rows = v["mode1"]["distance_sweep"].as_array().expect("sweep");
    assert_eq!(rows.len(), 4);
    assert!(rows[0]["mu"].is_null(), "the paper's policy first");
    let q = |i: usize| rows[i]["traversability_queries"].as_f64().expect("q");
    let len = |i: usize| rows[i]["path_length"].as_f64().expect("len");
    // Free flight asks least and flies furthest; a dear one asks like the paper's policy.
    assert!(q(1) <= q(2) && q(2) <= q(3), "{rows:?}");
    assert!(
        len(1) >= len(2) - 1e-9 && len(2) >= len(3) - 1e-9,
        "{rows:?}"
    );
    assert!(
        q(1) < q(0),
        "somewhere a known-safe detour beats a question: {rows:?}"
    );
    for r in rows {
        assert_eq!(
            r["success_rate"], 1.0,
            "a price on distance is never unsafe: {r}"
        );
    }
    let svg = std::fs::read_to_string(out.join("mode1-distance.svg")).expect("plot");
    assert!(svg.contains("<svg") && svg.contains("μ = 5"));
    let o = coplan()
        .args(["bench", "mode1", "--distance-sweep", "1,-2"])
        .output()
        .expect("runs");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--distance-sweep"));
}

#[test]
fn bad_bench_input_is_named() {
    let o = coplan()
        .args(["bench", "mode1", "--only", "no-such-scenario"])
        .output()
        .expect("runs");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no-such-scenario"));
    let o = Command::new(env!("CARGO_BIN_EXE_coplan"))
        .args(["bench", "mode2", "--layouts", "/nonexistent"])
        .output()
        .expect("runs");
    // A missing folder is an I/O failure.
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent"));
}

#[test]
fn ask_price_sweep_tables_plots_and_prices_out_questions() {
    let out = tmp("m2-ask-sweep");
    let o = coplan()
        .args([
            "bench",
            "mode2",
            "--no-ceiling",
            "--ask",
            "--ask-min-dwell",
            "0.3",
            "--response-delay",
            "0",
            "--ask-prices",
            "0,1000",
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("Price of a question"));
    let v = results(&out);
    let points = v["mode2"]["ask_sweep"][0]["points"]
        .as_array()
        .expect("points");
    // Two asking policies × three humans × two prices.
    assert_eq!(points.len(), 12, "{points:?}");
    let at = |price: f64| -> Vec<&Value> {
        points
            .iter()
            .filter(|p| p["price"].as_f64() == Some(price))
            .collect()
    };
    // Free questions are asked somewhere; at a prohibitive price none is, and nothing changes.
    assert!(
        at(0.0)
            .iter()
            .any(|p| p["questions"].as_f64().expect("q") > 0.0),
        "{points:?}"
    );
    for p in at(1000.0) {
        assert_eq!(p["questions"], 0.0, "{p}");
        assert!(p["saved"].as_f64().expect("saved").abs() < 1e-9, "{p}");
        assert_eq!(p["top1"], p["top1_base"], "{p}");
    }
    let svg =
        std::fs::read_to_string(out.join("mode2-ask-sweep-shipped-omniscient.svg")).expect("plot");
    assert!(svg.contains("<svg") && svg.contains("questions per episode"));
    let o = coplan()
        .args(["bench", "mode2", "--ask", "--ask-prices", "1,-2"])
        .output()
        .expect("runs");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--ask-prices"));
    let o = coplan()
        .args(["bench", "mode2", "--ask-prices", "1"])
        .output()
        .expect("runs");
    assert_eq!(o.status.code(), Some(2), "--ask-prices needs --ask");
}
