//! `coplan sim` and `coplan bench mode2` on team layouts (issue 38) as a user runs them: the
//! shipped team example with every policy, bad team input named by field, the team suites.

use crate::common;
use common::{fails, ok_json};

fn team_layout() -> String {
    common::example("teams/depot-2h2r.json")
}

#[test]
fn sim_runs_a_team_layout_with_every_policy() {
    let l = team_layout();
    for policy in ["proposed", "noncoop", "lookahead"] {
        let v = ok_json(
            &[
                "sim",
                "--layout",
                &l,
                "--human",
                "rational-a",
                "--operator",
                "1",
                "--policy",
                policy,
                "--seed",
                "3",
            ],
            "",
        );
        assert_eq!(v["timed_out"], false, "{policy}: {v}");
        assert_eq!(
            (v["humans"].as_u64(), v["robots"].as_u64()),
            (Some(2), Some(2))
        );
        let tasks = v["tasks"].as_array().expect("tasks");
        assert_eq!(tasks.len(), 5, "{v}");
        let mut ids: Vec<&str> = tasks
            .iter()
            .map(|t| t["id"].as_str().expect("id"))
            .collect();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), 5, "every task once: {v}");
        for t in tasks {
            let by = t["by"].as_array().expect("by");
            assert!(!by.is_empty(), "{t}");
            if t["id"] == "casualty" {
                let names: Vec<&str> = by.iter().map(|b| b.as_str().expect("name")).collect();
                assert!(names.iter().any(|n| n.starts_with("robot")), "{t}");
                assert!(names.iter().any(|n| n.starts_with("human")), "{t}");
            }
        }
        assert_eq!(v["robot_distances"].as_array().expect("per robot").len(), 2);
        assert_eq!(v["intent"].as_array().expect("per human").len(), 2);
    }
}

#[test]
fn bad_team_input_is_refused_naming_the_field() {
    let text = std::fs::read_to_string(team_layout()).expect("the example");
    let bad = text.replace("[8.0, 3.0]", "[8.0, 9.0]");
    let args = [
        "sim",
        "--layout",
        "-",
        "--human",
        "rational-a",
        "--operator",
        "1",
        "--policy",
        "lookahead",
    ];
    fails(&args, &bad, 2, "humans[1].start");
    let bad = text.replace("\"any_two\"", "\"all_three\"");
    fails(&args, &bad, 2, "tasks[4].needs");
    let trace = common::tmp("team-trace.csv");
    let trace = trace.to_string_lossy();
    let mut with_trace = args.to_vec();
    with_trace.extend(["--trace", &trace]);
    fails(&with_trace, &text, 2, "--trace");
}

#[test]
fn bench_mode2_runs_a_team_suite() {
    let out = common::run(
        &[
            "bench",
            "mode2",
            "--suite",
            "team-1h2r",
            "--human-model",
            "omniscient",
            "--no-ceiling",
            "--quiet",
        ],
        "",
    );
    let md = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        md.contains("## Mode 2: team-1h2r suite, omniscient humans"),
        "{md}"
    );
    assert!(md.contains("Losses against the per-robot baseline"), "{md}");
    assert!(md.contains("| Look-ahead | 120 |"), "{md}");
    fails(
        &["bench", "mode2", "--suite", "team-9h9r"],
        "",
        2,
        "team-2h1r",
    );
}
