//! Team episodes (issue 38, beyond the paper) through the same route as one-human episodes:
//! `POST /api/sims` on a team layout, by name or inline, streams frames whose `team` field
//! carries every human's belief and every agent's position, and `done` lists who finished each
//! task; bad team input is a 400 naming the field, and the one-human features are refused.

use std::time::{Duration, Instant};

use coplan_server::Stt;
use serde_json::{json, Value};

use crate::api::{get, next_json, post, start, ws, Socket, TOKEN};

/// A small team layout every task of which is done in a few seconds: two humans and two robots
/// at the ends of a 6 m arena, an independent task beside each end and a cooperative one in
/// the middle.
fn small_team() -> Value {
    json!({
        "name": "small-team",
        "arena": {"min": [0, 0], "max": [6, 3]},
        "tasks": [
            {"id": "west", "kind": "independent", "pos": [1.5, 0.8]},
            {"id": "east", "kind": "independent", "pos": [4.5, 2.2]},
            {"id": "middle", "kind": "cooperative", "pos": [3.0, 1.5], "needs": "human_robot"}
        ],
        "humans": [{"start": [5.5, 2.5]}, {"start": [5.5, 0.5]}],
        "robots": [{"start": [0.5, 0.5]}, {"start": [0.5, 2.5]}]
    })
}

fn started(base: &str, body: Value) -> u64 {
    let (code, r) = post(base, "/api/sims", body, Some(TOKEN));
    assert_eq!(code, 200, "{r}");
    r["id"].as_u64().expect("id")
}

fn point(v: &Value) -> [f64; 2] {
    [v[0].as_f64().expect("x"), v[1].as_f64().expect("y")]
}

/// The next `state` frame of the stream.
fn next_state(sock: &mut Socket) -> Value {
    loop {
        let ev = next_json(sock);
        assert_ne!(ev["type"], "done", "the episode ended: {ev}");
        if ev["type"] == "state" {
            return ev;
        }
    }
}

/// One frame's team part holds what it must: `humans` humans each with a belief over every
/// task summing to 1 (or all tasks done), `robots` robots, and the one-human fields equal to
/// human 0's and robot 0's.
fn check_team_frame(ev: &Value, humans: usize, robots: usize, tasks: usize) {
    let team = &ev["team"];
    let hs = team["humans"].as_array().expect("team.humans");
    let rs = team["robots"].as_array().expect("team.robots");
    assert_eq!((hs.len(), rs.len()), (humans, robots), "{team}");
    let all_done = ev["completed"].as_array().expect("completed").len() == tasks;
    for (k, h) in hs.iter().enumerate() {
        assert_eq!(h["id"], format!("human{k}"));
        let b = h["belief"].as_object().expect("belief");
        assert_eq!(b.len(), tasks, "{h}");
        let sum: f64 = b.values().map(|v| v.as_f64().expect("p")).sum();
        assert!(
            all_done || (sum - 1.0).abs() < 1e-6,
            "human{k}'s belief sums to {sum}"
        );
    }
    for (k, r) in rs.iter().enumerate() {
        assert_eq!(r["id"], format!("robot{k}"));
        assert!(r["reason"].is_string(), "{r}");
    }
    assert_eq!(ev["human"], hs[0]["pos"]);
    assert_eq!(ev["robot"], rs[0]["pos"]);
    assert_eq!(ev["belief"], hs[0]["belief"]);
    assert_eq!(ev["robot_task"], rs[0]["task"]);
}

#[test]
fn a_team_layout_streams_every_humans_belief_and_every_agents_position() {
    let base = start(Stt::Browser);
    let id = started(
        &base,
        json!({"layout": "depot-2h2r", "human": "rational-a", "policy": "proposed"}),
    );
    let mut sock = ws(&base, &format!("/api/sims/{id}/ws"));
    let snap = next_json(&mut sock);
    assert_eq!(snap["type"], "snapshot");
    let first = next_state(&mut sock);
    check_team_frame(&first, 2, 2, 5);
    let t0 = Instant::now();
    let mut last = first.clone();
    while t0.elapsed() < Duration::from_secs(3) {
        last = next_state(&mut sock);
        check_team_frame(&last, 2, 2, 5);
    }
    // Every agent moved, each on its own: the frames carry four positions, not one copied.
    for side in ["humans", "robots"] {
        for k in 0..2 {
            let (a, b) = (
                point(&first["team"][side][k]["pos"]),
                point(&last["team"][side][k]["pos"]),
            );
            assert!(
                (a[0] - b[0]).hypot(a[1] - b[1]) > 0.3,
                "{side}[{k}] did not move: {a:?} → {b:?}"
            );
        }
    }
    let h = &last["team"]["humans"];
    assert_ne!(h[0]["pos"], h[1]["pos"]);
    // The state route carries the same frame.
    let st = get(&base, &format!("/api/sims/{id}"));
    assert_eq!(st["layout"], "depot-2h2r");
    assert_eq!(
        st["state"]["team"]["robots"].as_array().map(Vec::len),
        Some(2)
    );
}

#[test]
fn an_inline_team_layout_finishes_every_task_and_says_who_did_each() {
    let base = start(Stt::Browser);
    let id = started(
        &base,
        json!({"layout": small_team(), "human": "rational-a", "policy": "proposed"}),
    );
    let mut sock = ws(&base, &format!("/api/sims/{id}/ws"));
    let t0 = Instant::now();
    let mut last_state = Value::Null;
    let done = loop {
        let ev = next_json(&mut sock);
        if ev["type"] == "state" {
            check_team_frame(&ev, 2, 2, 3);
            last_state = ev;
        } else if ev["type"] == "done" {
            break ev;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "no end: {last_state}"
        );
    };
    assert_eq!(done["timed_out"], false, "{done}");
    assert_eq!(done["robot_distances"].as_array().map(Vec::len), Some(2));
    assert_eq!(done["human_distances"].as_array().map(Vec::len), Some(2));
    let by = last_state["team"]["done_by"].as_array().expect("done_by");
    let mut tasks: Vec<&str> = by
        .iter()
        .map(|d| d["task"].as_str().expect("task"))
        .collect();
    tasks.sort_unstable();
    assert_eq!(tasks, ["east", "middle", "west"], "{by:?}");
    let agents = ["robot0", "robot1", "human0", "human1"];
    for d in by {
        let who: Vec<&str> = d["by"]
            .as_array()
            .expect("by")
            .iter()
            .map(|a| a.as_str().expect("id"))
            .collect();
        assert!(
            !who.is_empty() && who.iter().all(|a| agents.contains(a)),
            "{d}"
        );
        if d["task"] == "middle" {
            // A human_robot task: one of each.
            assert!(who.iter().any(|a| a.starts_with("robot")), "{d}");
            assert!(who.iter().any(|a| a.starts_with("human")), "{d}");
        }
    }
}

/// A refused request's status and message.
fn refused(base: &str, body: Value) -> (u16, String) {
    let (code, r) = post(base, "/api/sims", body, Some(TOKEN));
    (code, r["error"].as_str().unwrap_or_default().to_string())
}

#[test]
fn bad_team_input_is_refused_naming_the_field() {
    let base = start(Stt::Browser);
    let with = |edit: &dyn Fn(&mut Value)| {
        let mut l = small_team();
        edit(&mut l);
        json!({"layout": l, "human": "rational-a", "policy": "proposed"})
    };
    let cases: Vec<(Value, &str)> = vec![
        (with(&|l| l["humans"] = json!([])), "`layout.humans`"),
        (
            with(&|l| l["robots"] = json!([{"begin": [1, 1]}])),
            "`layout.robots[0]",
        ),
        (
            with(&|l| l["robots"][1]["start"] = json!([9, 1])),
            "`layout.robots[1].start`",
        ),
        (
            with(&|l| l["tasks"][2]["needs"] = json!("any_three")),
            "`layout.tasks[2].needs`",
        ),
        (
            with(&|l| l["tasks"][0]["needs"] = json!("any_two")),
            "`layout.tasks[0].needs`",
        ),
        (
            json!({"layout": "depot-2h2r", "human": "manual", "policy": "proposed"}),
            "`human`",
        ),
        (
            json!({"layout": "depot-2h2r", "human": "rational-a", "policy": "proposed", "ask": {}}),
            "`ask`",
        ),
        (
            json!({"layout": "depot-9h", "human": "rational-a", "policy": "proposed"}),
            "`layout` \"depot-9h\"",
        ),
    ];
    for (body, field) in cases {
        let (code, msg) = refused(&base, body.clone());
        assert_eq!(code, 400, "{body}: {msg}");
        assert!(
            msg.starts_with(field),
            "{body}: {msg:?} should name {field}"
        );
    }
    // A running team episode's humans cannot be driven, and it asks no questions.
    let id = started(
        &base,
        json!({"layout": small_team(), "human": "rational-b", "policy": "lookahead"}),
    );
    let (code, r) = post(
        &base,
        &format!("/api/sims/{id}/human"),
        json!({"target": "west"}),
        Some(TOKEN),
    );
    assert_eq!(code, 409, "{r}");
    assert!(
        r["error"].as_str().unwrap_or_default().contains("team"),
        "{r}"
    );
    let (code, r) = post(
        &base,
        &format!("/api/sims/{id}/answer"),
        json!({"question_id": 1, "text": "yes"}),
        Some(TOKEN),
    );
    assert_eq!(code, 409, "{r}");
}

#[test]
fn a_single_agent_layout_sends_no_team_field() {
    let base = start(Stt::Browser);
    let id = started(
        &base,
        json!({"layout": "line", "human": "rational-a", "policy": "proposed"}),
    );
    let mut sock = ws(&base, &format!("/api/sims/{id}/ws"));
    let ev = next_state(&mut sock);
    assert!(ev.get("team").is_none(), "{ev}");
    assert!(ev["belief"].is_object() && ev["robot"].is_array(), "{ev}");
}
