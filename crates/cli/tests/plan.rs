//! `coplan plan` end to end on the offline backend: the paper's three real-world commands on its
//! arena, bad input, unreadable answers, recording and replay.

use serde_json::Value;

use crate::common;
use common::run;

fn path(p: &str) -> String {
    common::example(p)
}

const COMMANDS: [&str; 3] = [
    "Get the medicine from the box and deliver it to the person.",
    "Pick up the medicine from the box, deliver it to the person and back to your initial position.",
    "Pick up medicine from the black box and then take the bandage from the blue box and deliver both of them to the person",
];

fn plan_json(strategy: &str, instruction: &str) -> Value {
    let scene = path("scenes/paper-arena.json");
    let answers = path("truth/paper-arena-answers.json");
    let out = run(
        &[
            "plan",
            "--scene",
            &scene,
            "--answers",
            &answers,
            "--strategy",
            strategy,
            "--json",
            instruction,
        ],
        "",
    );
    let v: Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|_| panic!("json; stderr: {}", String::from_utf8_lossy(&out.stderr)));
    v
}

#[test]
fn the_papers_three_commands() {
    let mut queries = std::collections::BTreeMap::new();
    for strategy in ["proposed", "exhaustive", "passive"] {
        let mut total = 0;
        for (k, c) in COMMANDS.iter().enumerate() {
            let v = plan_json(strategy, c);
            let success = v["evaluation"]["success"].as_bool().expect("evaluated");
            match strategy {
                "passive" => {
                    // The paper: passive flies to the yellow box, the nearest box, for the first
                    // two commands, which name no box, and fails; the third names both boxes.
                    assert_eq!(success, k == 2, "passive on command {k}: {v}");
                    if k < 2 {
                        assert_eq!(v["targets"][0]["object"], "yellow-box");
                    }
                }
                _ => assert!(success, "{strategy} on command {k}: {v}"),
            }
            let m = &v["metrics"];
            let q = m["queries"].as_u64().expect("queries");
            let cost = m["interaction_cost"].as_f64().expect("cost");
            let verified = m["objects_verified"].as_u64().expect("verified");
            assert!((cost - (10.0 * q as f64 + verified as f64)).abs() < 1e-9);
            total += q;
        }
        queries.insert(strategy, total);
    }
    assert!(queries["proposed"] < queries["exhaustive"], "{queries:?}");
    assert_eq!(queries["passive"], 0);
    // The proposed method asks which box holds the medicine (commands 1, 2) and asks about the
    // net (and the yellow box, in one joint question, on the way back in command 2).
    let v = plan_json("proposed", COMMANDS[1]);
    assert_eq!(v["metrics"]["target_queries"], 1);
    assert_eq!(v["metrics"]["traversability_queries"], 1);
    assert_eq!(v["kb"]["item_location"]["medicine"], "black-box");
}

fn bad(args: &[&str], stdin: &str, code: i32, needle: &str) {
    common::fails(args, stdin, code, needle);
}

#[test]
fn bad_instructions_are_explained() {
    let scene = path("scenes/paper-arena.json");
    let answers = path("truth/paper-arena-answers.json");
    let a = |i: &str| {
        vec![
            "plan".to_string(),
            "--scene".into(),
            scene.clone(),
            "--answers".into(),
            answers.clone(),
            i.to_string(),
        ]
    };
    let v = a("   ");
    bad(
        &v.iter().map(String::as_str).collect::<Vec<_>>(),
        "",
        2,
        "the instruction is empty",
    );
    let v = a("Get the medicine from the ambulance and deliver it to the person");
    bad(
        &v.iter().map(String::as_str).collect::<Vec<_>>(),
        "",
        2,
        "no object in the map matches \"the ambulance\"",
    );
    let v = a("Sing me a song");
    bad(
        &v.iter().map(String::as_str).collect::<Vec<_>>(),
        "",
        2,
        "--backend openai",
    );
    bad(&["plan", "--scene", &scene], "", 2, "give the instruction");
    // τ's rule is the dialogue's (`check_tau`), the one the ROS parameter `tau` uses too.
    for tau in ["1.5", "-0.1", "NaN"] {
        let mut v = a("Go to the person");
        v.push(format!("--tau={tau}"));
        bad(
            &v.iter().map(String::as_str).collect::<Vec<_>>(),
            "",
            2,
            &format!("--tau must be in [0, 1], got {tau}"),
        );
    }
}

/// A room of four walls, with `inside` (an object's JSON) in it and the start outside.
fn walled(inside: &str) -> String {
    format!(
        r#"{{"arena": {{"min": [0, 0], "max": [6, 4]}}, "robot": {{"start": [0.5, 0.5], "radius": 0.2}},
      "objects": [{inside},
        {{"id": "w1", "label": "wall", "min": [3.5, 1.5], "max": [5.5, 1.7], "passable": 0}},
        {{"id": "w2", "label": "wall", "min": [3.5, 3.3], "max": [5.5, 3.5], "passable": 0}},
        {{"id": "w3", "label": "wall", "min": [3.5, 1.5], "max": [3.7, 3.5], "passable": 0}},
        {{"id": "w4", "label": "wall", "min": [5.3, 1.5], "max": [5.5, 3.5], "passable": 0}}]}}"#
    )
}

#[test]
fn unreachable_target_has_no_safe_path() {
    // A low target (flown over) walled in: its leg's search finds no path.
    let scene = walled(
        r#"{"id": "box", "label": "box", "min": [4.4, 2.4], "max": [4.6, 2.6], "passable": 0}"#,
    );
    let out = run(&["plan", "--scene", "-", "Fly to the box"], &scene);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert!(
        err.contains("no safe path for leg 1 (start → box)"),
        "{err}"
    );
    assert!(!String::from_utf8_lossy(&out.stdout).contains("waypoints"));
    // A tall one (a person, approached beside): no stand-off point is reachable, and the
    // error names the person and the walls around it (issue 34). No path is printed.
    let scene = walled(
        r#"{"id": "person", "label": "person", "min": [4.4, 2.4], "max": [4.6, 2.6], "passable": 0}"#,
    );
    for args in [
        &["plan", "--scene", "-", "--json", "Fly to the person"][..],
        &["navigate", "--scene", "-", "--to", "person"][..],
    ] {
        let out = run(args, &scene);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(3), "{args:?}: {err}");
        assert!(
            err.contains(
                "no safe path: no stand-off point beside `person` is reachable from the robot's \
                 start: `w1`, `w2`, `w3`, `w4` stand between them"
            ),
            "{err}"
        );
        assert!(out.stdout.is_empty(), "{args:?} printed a plan");
    }
}

#[test]
fn unreadable_answers_are_rephrased_twice_then_unknown() {
    let scene = path("scenes/paper-arena.json");
    // Target question answered well; the net question three times unreadably.
    let out = run(
        &[
            "plan",
            "--scene",
            &scene,
            "--json",
            "Get the medicine from the black box and deliver it to the person",
        ],
        "purple elephants\nhmm\nwhat?\n",
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).expect("json");
    let robot: Vec<&str> = v["transcript"]
        .as_array()
        .expect("turns")
        .iter()
        .filter(|t| t["speaker"] == "robot" && t["about"] == "obstacle")
        .map(|t| t["text"].as_str().expect("text"))
        .collect();
    let robot_q: Vec<&str> = robot.iter().copied().filter(|t| t.contains('?')).collect();
    assert_eq!(robot_q.len(), 3, "{robot_q:?}");
    // The robot says what it will do with what it could not read.
    assert_eq!(
        robot.last(),
        Some(&"I'll treat the net as blocked."),
        "{robot:?}"
    );
    assert!(robot_q[0].starts_with("Can I fly through the net"));
    assert_ne!(robot_q[0], robot_q[1], "asked again in other words");
    assert_eq!(v["kb"]["unknown"][0], "net");
    // Treated as blocked: the path goes around.
    assert!(v["legs"][1]["path"]["hypothesis"]
        .as_array()
        .expect("h")
        .is_empty());
}

#[test]
fn terminal_dialogue_record_and_replay() {
    let scene = path("scenes/paper-arena.json");
    let dir = std::env::temp_dir().join(format!("coplan-record-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp");
    let rec = dir.join("session.jsonl");
    let rec_s = rec.to_str().expect("utf8");
    let cmd = "Get the medicine from the box and deliver it to the person";
    // Interrupted: the input ends after the first answer. The record keeps what happened.
    let out = run(
        &["plan", "--scene", &scene, "--record", rec_s, cmd],
        "the black one\n",
    );
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&rec).expect("record");
    assert!(text.contains("\"event\":\"session\""));
    assert!(text.contains("the black one"));
    assert!(
        text.contains("\"medicine\":\"black-box\""),
        "the knowledge base was recorded"
    );
    // Complete session, recorded.
    std::fs::remove_file(&rec).expect("rm");
    let out = run(
        &["plan", "--scene", &scene, "--record", rec_s, "--json", cmd],
        "the black one\nno, you can't\n",
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let first: Value = serde_json::from_slice(&out.stdout).expect("json");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("robot: Which one has the medicine"), "{err}");
    // Replayed: same answers, same plan, no terminal input needed.
    let out = run(
        &["plan", "--scene", &scene, "--replay", rec_s, "--json"],
        "",
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let again: Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(first["legs"], again["legs"]);
    assert_eq!(first["transcript"], again["transcript"]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn exit_codes_of_plan() {
    let scene = path("scenes/paper-arena.json");
    let cmd = "Get the medicine from the box and deliver it to the person";
    // 1: an I/O failure, a missing file included.
    bad(
        &["plan", "--scene", "/nonexistent/s.json", cmd],
        "",
        1,
        "/nonexistent/s.json",
    );
    bad(
        &[
            "plan",
            "--scene",
            &scene,
            "--answers",
            "/nonexistent/a.json",
            cmd,
        ],
        "",
        1,
        "/nonexistent/a.json",
    );
    // 2: bad input, a plan that cannot be carried out included.
    bad(
        &["plan", "--scene", &scene, "hover"],
        "",
        2,
        "never moves the robot",
    );
    // 4: the operator's answers to "which box?" could not be understood, three times.
    bad(
        &["plan", "--scene", &scene, cmd],
        "purple\nelephants\nbananas\nagain\n",
        4,
        "after asking three times",
    );
    // 4: the operator does not know, and does not let the robot choose.
    bad(
        &["plan", "--scene", &scene, cmd],
        "I don't know\nno\n",
        4,
        "does not know",
    );
}

#[test]
fn dont_know_lets_the_robot_choose_when_allowed() {
    let scene = path("scenes/paper-arena.json");
    let out = run(
        &[
            "plan",
            "--scene",
            &scene,
            "--json",
            "Get the medicine from the box and deliver it to the person",
        ],
        "I don't know\nyes\nno\n",
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(v["targets"][0]["how"], "nearest (you let me choose)");
    let robot: Vec<&str> = v["transcript"]
        .as_array()
        .expect("turns")
        .iter()
        .filter(|t| t["speaker"] == "robot")
        .map(|t| t["text"].as_str().expect("text"))
        .collect();
    assert!(
        robot[1].starts_with("All right, you don't know which one has the medicine"),
        "{robot:?}"
    );
}

#[test]
fn the_summary_uses_plain_words_and_shows_a_scripted_dialogue() {
    let scene = path("scenes/paper-arena.json");
    let answers = path("truth/paper-arena-answers.json");
    let out = run(
        &[
            "plan",
            "--scene",
            &scene,
            "--answers",
            &answers,
            "Get the medicine from the box and deliver it to the person",
        ],
        "",
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("Dialogue:\n  robot: Which one has the medicine"),
        "{text}"
    );
    assert!(text.contains("you: It's the black box."), "{text}");
    assert!(
        text.contains("the person is person (the only match in the map)"),
        "{text}"
    );
    assert!(
        text.contains("Asked 2 questions (1 about targets, 1 about obstacles: net)"),
        "{text}"
    );
    for internal in ["(unique)", "objects verified", "tool:", "navigate("] {
        assert!(!text.contains(internal), "{internal:?} in: {text}");
    }
}

#[test]
fn go_around_is_never_permission_and_a_hedge_is_read_back() {
    let scene = path("scenes/paper-arena.json");
    let cmd = "Get the medicine from the black box and deliver it to the person";
    let legs = |stdin: &str| -> Value {
        let out = run(&["plan", "--scene", &scene, "--json", cmd], stdin);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: Value = serde_json::from_slice(&out.stdout).expect("json");
        v
    };
    let v = legs("go around it\n");
    assert_eq!(v["legs"][1]["path"]["hypothesis"], serde_json::json!([]));
    // "I think so" is read back; "no" to the read-back asks again; "no" then blocks.
    let v = legs("I think so\nno\nno\n");
    let robot: Vec<&str> = v["transcript"]
        .as_array()
        .expect("turns")
        .iter()
        .filter(|t| t["speaker"] == "robot")
        .map(|t| t["text"].as_str().expect("text"))
        .collect();
    assert!(
        robot.contains(&"I understood that I can fly through the net. Is that right?"),
        "{robot:?}"
    );
    assert_eq!(v["legs"][1]["path"]["hypothesis"], serde_json::json!([]));
    // Confirmed: then, and only then, the net is used.
    let v = legs("I think so\nyes\n");
    assert_eq!(
        v["legs"][1]["path"]["hypothesis"],
        serde_json::json!(["net"])
    );
}

/// `--stand-off nearest` (the default) ends the leg beside the person on the net's side, so the
/// operator's "no" leaves no path (exit 3); `--stand-off assured` ends it on the doorway's side,
/// reachable whatever the answers, and flies there without asking.
#[test]
fn an_assured_stand_off_survives_a_no_that_strands_the_nearest() {
    let dir = common::tmp("split-room");
    let (scene, answers) = (
        path("scenes/split-room.json"),
        path("truth/split-room-answers.json"),
    );
    let args = |rule: &str| {
        [
            "plan",
            "--scene",
            &scene,
            "--answers",
            &answers,
            "--stand-off",
            rule,
            "--json",
            "Fly to the person",
        ]
        .map(str::to_string)
    };
    let a = args("nearest");
    common::fails(
        &a.iter().map(String::as_str).collect::<Vec<_>>(),
        "",
        3,
        "no safe path for leg 1 (start → p)",
    );
    let a = args("assured");
    let v = common::ok_json(&a.iter().map(String::as_str).collect::<Vec<_>>(), "");
    assert_eq!(v["metrics"]["queries"], 0, "{v}");
    assert_eq!(v["evaluation"]["success"], true, "{v}");
    let end = v["legs"][0]["path"]["waypoints"]
        .as_array()
        .and_then(|w| w.last())
        .cloned()
        .expect("a waypoint");
    assert!(
        end[0].as_f64().expect("x") > 4.2,
        "ends east of the person: {v}"
    );
    // A recording says which rule it was made under, and leaves the default out.
    for (rule, said) in [("assured", true), ("nearest", false)] {
        let rec = dir.join(format!("{rule}.jsonl"));
        let mut a = args(rule).to_vec();
        a.extend(["--record".to_string(), rec.display().to_string()]);
        let _ = common::run(&a.iter().map(String::as_str).collect::<Vec<_>>(), "");
        let text = std::fs::read_to_string(&rec).expect("a recording");
        let first: Value =
            serde_json::from_str(text.lines().next().expect("a line")).expect("JSON");
        assert_eq!(first["event"], "session", "{first}");
        assert_eq!(first.get("stand_off").is_some(), said, "{first}");
    }
    bad(
        &[
            "plan",
            "--scene",
            &scene,
            "--stand-off",
            "safest",
            "Fly to the person",
        ],
        "",
        2,
        "safest",
    );
}

#[test]
fn a_worker_on_stairs_is_flown_to_at_the_foot_of_the_stairs() {
    // Stairs 1.5 m high (above the 1.0 m flight height) with a worker on them: every point of
    // the first stand-off ring lies on the stairs, so the leg ends on a wider ring, beside the
    // stairs and outside every grown footprint. With no reach, that is bad input (exit 2).
    let scene = r#"{"arena": {"min": [0, 0], "max": [8, 5]}, "robot": {"start": [0.5, 2.5], "radius": 0.25},
      "safety_margin": 0.15, "objects": [
        {"id": "stairs", "label": "stairs", "min": [3.0, 1.8], "max": [5.2, 3.2], "height": 1.5, "passable": 0},
        {"id": "worker", "label": "worker", "min": [4.05, 2.25], "max": [4.55, 2.75], "passable": 0}]}"#;
    let v = common::ok_json(
        &[
            "plan",
            "--scene",
            "-",
            "--json",
            "Fly to the worker on the stairs",
        ],
        scene,
    );
    assert_eq!(v["metrics"]["queries"], 0, "{v}");
    let end = v["legs"][0]["path"]["waypoints"]
        .as_array()
        .and_then(|w| w.last())
        .cloned()
        .expect("a waypoint");
    let (x, y) = (end[0].as_f64().expect("x"), end[1].as_f64().expect("y"));
    // Outside the stairs grown by radius + margin (0.4 m), within 1 m of that edge.
    let outside = !(2.6..=5.6).contains(&x) || !(1.4..=3.6).contains(&y);
    let near = (1.6..=6.6).contains(&x) && (0.4..=4.6).contains(&y);
    assert!(
        outside && near,
        "ends at the foot of the stairs: ({x}, {y}) {v}"
    );
    common::fails(
        &[
            "navigate",
            "--scene",
            "-",
            "--to",
            "worker",
            "--stand-off-reach",
            "0",
        ],
        scene,
        2,
        "no stand-off point beside `worker`",
    );
}

#[test]
fn a_box_on_a_shelf_is_fetched_from_beside_the_shelf() {
    // The box (0.5 m) stands in the shelf's footprint: no stopping over it, so the leg ends
    // beside the shelf (before, "the goal lies inside certain obstacle `shelf`", exit 2).
    let scene = r#"{"arena": {"min": [0, 0], "max": [8, 5]}, "robot": {"start": [0.5, 2.5], "radius": 0.25},
      "safety_margin": 0.15, "objects": [
        {"id": "shelf", "label": "shelf", "min": [4.0, 1.5], "max": [5.0, 3.5], "passable": 0},
        {"id": "box", "label": "box", "min": [4.3, 2.3], "max": [4.7, 2.7], "passable": 0}]}"#;
    let v = common::ok_json(
        &[
            "plan",
            "--scene",
            "-",
            "--json",
            "Fetch the medkit from the box on the shelf",
        ],
        scene,
    );
    let end = v["legs"][0]["path"]["waypoints"]
        .as_array()
        .and_then(|w| w.last())
        .cloned()
        .expect("a waypoint");
    let x = end[0].as_f64().expect("x");
    assert!(
        (2.5..=3.6).contains(&x),
        "beside the shelf, on the start's side: {v}"
    );
}

#[test]
fn a_second_target_counted_from_a_side_or_nearest_is_another_object() {
    // Three shelves in a row ahead of the robot, two workers. Standing at one shelf, the robot
    // counts the row from where it came from (not from inside it), and "the nearest worker"
    // after a worker is another worker: no leg of 0 m to where the robot already is.
    let scene = r#"{"arena": {"min": [0, 0], "max": [10, 8]}, "robot": {"start": [5.0, 0.5], "radius": 0.25},
      "safety_margin": 0.15, "objects": [
        {"id": "shelf-w", "label": "shelf", "min": [1.0, 5.0], "max": [2.0, 5.6], "passable": 0},
        {"id": "shelf-m", "label": "shelf", "min": [4.5, 5.0], "max": [5.5, 5.6], "color": "white", "passable": 0},
        {"id": "shelf-e", "label": "shelf", "min": [8.0, 5.0], "max": [9.0, 5.6], "passable": 0},
        {"id": "worker-a", "label": "worker", "min": [2.0, 2.0], "max": [2.5, 2.5], "passable": 0},
        {"id": "worker-b", "label": "worker", "min": [7.5, 2.5], "max": [8.0, 3.0], "passable": 0}]}"#;
    for (text, want) in [
        (
            "go to the leftmost shelf and then the rightmost one",
            ["shelf-w", "shelf-e"],
        ),
        (
            "go to the white shelf and then the leftmost shelf",
            ["shelf-m", "shelf-w"],
        ),
        (
            "go to the rightmost shelf, then the second shelf from the right",
            ["shelf-e", "shelf-m"],
        ),
        (
            "go to the worker on the left, then the nearest worker",
            ["worker-a", "worker-b"],
        ),
    ] {
        let v = common::ok_json(&["plan", "--scene", "-", "--json", text], scene);
        assert_eq!(targets(&v), want, "{text}: {v}");
    }
    // After a return the robot counts from the start again; a target settled by a question
    // ("which shelf?": the white one) is where the next count is made from.
    let path = scene_file("rows", "rows.json", scene);
    for (text, answers, want) in [
        (
            "go to the leftmost shelf, come back, then go to the rightmost shelf",
            "",
            ["shelf-w", "shelf-e"],
        ),
        (
            "go to the shelf, then the rightmost shelf",
            "the white one\n",
            ["shelf-m", "shelf-e"],
        ),
    ] {
        let v = common::ok_json(&["plan", "--scene", &path, "--json", text], answers);
        assert_eq!(targets(&v), want, "{text}: {v}");
    }
}

/// The objects a plan's targets settled on, in order.
fn targets(v: &Value) -> Vec<String> {
    v["targets"]
        .as_array()
        .expect("targets")
        .iter()
        .map(|t| t["object"].as_str().expect("id").to_string())
        .collect()
}

#[test]
fn an_item_source_the_operator_never_said_is_read_back() {
    // "take the book to the librarian": the only table could hold the book, but nobody said it
    // does, so the plan is read back; a "no" flies nothing (exit 4).
    let scene = r#"{"arena": {"min": [0, 0], "max": [8, 5]}, "robot": {"start": [0.5, 2.5], "radius": 0.25},
      "safety_margin": 0.15, "objects": [
        {"id": "table", "label": "table", "min": [3.0, 0.5], "max": [4.0, 1.2], "passable": 0},
        {"id": "librarian", "label": "librarian", "min": [6.0, 3.0], "max": [6.5, 3.5], "passable": 0}]}"#;
    let path = scene_file("unsaid-source", "library.json", scene);
    let args = [
        "plan",
        "--scene",
        &path,
        "--json",
        "take the book to the librarian",
    ];
    common::fails(&args, "no\n", 4, "you did not confirm the plan");
    let v = common::ok_json(&args, "yes\n");
    let said: Vec<&str> = v["transcript"]
        .as_array()
        .expect("transcript")
        .iter()
        .map(|t| t["text"].as_str().expect("text"))
        .collect();
    assert!(
        said.iter()
            .any(|t| t.contains("table") && t.ends_with("Is that right?")),
        "{said:?}"
    );
    assert_eq!(v["metrics"]["read_backs"], 1, "{v}");
}

#[test]
fn the_robot_never_lands_on_a_person_or_an_animal() {
    // A dog (0.5 m, flown over) and a standing chef: "land on" either is refused (exit 2), and
    // so is a landing after a leg that ends over the dog, whatever words asked for it; a
    // landing beside the chef or at a crate is planned.
    let scene = r#"{"arena": {"min": [0, 0], "max": [8, 5]}, "robot": {"start": [0.5, 2.5], "radius": 0.25},
      "safety_margin": 0.15, "objects": [
        {"id": "dog", "label": "dog", "min": [3.0, 3.5], "max": [3.6, 3.8], "height": 0.5, "passable": 0},
        {"id": "chef", "label": "chef", "min": [5.0, 1.0], "max": [5.5, 1.5], "passable": 0},
        {"id": "crate", "label": "crate", "min": [6.5, 3.5], "max": [7.0, 4.0], "passable": 0}]}"#;
    for text in [
        "land on the dog",
        "fly to the dog and land next to it",
        "land on the chef",
        "go to the crate, then land on top of the chef",
        "land on the chef next to the crate",
        "fly thru the chef",
        "fly through the dog near the crate",
    ] {
        let err = common::fails(
            &["plan", "--scene", "-", text],
            scene,
            2,
            "the plan does not make sense",
        );
        assert!(err.contains("dog") || err.contains("chef"), "{text}: {err}");
    }
    for text in [
        "fly to the chef and land next to him",
        "fly to the crate and land",
    ] {
        common::ok_json(&["plan", "--scene", "-", "--json", text], scene);
    }
}

#[test]
fn a_read_back_tells_an_object_from_its_look_alikes() {
    // Two nurses: a read-back (here for a corrected typo) names which one, by id and place.
    let scene = r#"{"arena": {"min": [0, 0], "max": [8, 5]}, "robot": {"start": [0.5, 2.5], "radius": 0.25},
      "safety_margin": 0.15, "objects": [
        {"id": "nurse-a", "label": "nurse", "min": [2.0, 1.0], "max": [2.5, 1.5], "passable": 0},
        {"id": "nurse-b", "label": "nurse", "min": [6.0, 3.5], "max": [6.5, 4.0], "passable": 0}]}"#;
    let path = scene_file("look-alikes", "ward.json", scene);
    let v = common::ok_json(
        &[
            "plan",
            "--scene",
            &path,
            "--json",
            "go to the nearest nurze",
        ],
        "yes\n",
    );
    let read_back = v["transcript"]
        .as_array()
        .expect("transcript")
        .iter()
        .filter_map(|t| t["text"].as_str())
        .find(|t| t.ends_with("Is that right?"))
        .map(str::to_string)
        .expect("a read-back");
    assert!(read_back.contains("`nurse-a`"), "{read_back}");
}

#[test]
fn a_hedged_route_word_in_the_instruction_clears_nothing_unread() {
    // "through the curtain if it's safe" is not a clear yes about the curtain: the robot reads
    // it back, and on a "no" it asks, never flying through on the instruction's word alone. A
    // plain "through the curtain" is the operator's word, as documented.
    let scene = r#"{"arena": {"min": [0, 0], "max": [8, 5]}, "robot": {"start": [0.5, 2.5], "radius": 0.25},
      "safety_margin": 0.15, "objects": [
        {"id": "wall-s", "label": "wall", "min": [4.0, 0.0], "max": [4.2, 2.0], "passable": 0},
        {"id": "wall-n", "label": "wall", "min": [4.0, 3.0], "max": [4.2, 5.0], "passable": 0},
        {"id": "curtain", "label": "curtain", "min": [4.0, 2.0], "max": [4.2, 3.0], "passable": 0.5},
        {"id": "bellboy", "label": "bellboy", "min": [6.5, 2.3], "max": [7.0, 2.8], "passable": 0}]}"#;
    let path = scene_file("hedged-route", "lobby.json", scene);
    for hedge in [
        "if it's safe",
        "I think",
        "?",
        "...",
        "if you can",
        "but slowly",
        ";)",
    ] {
        let text = format!("go to the bellboy through the curtain {hedge}");
        let out = common::run(&["plan", "--scene", &path, "--json", &text], "no\nno\nno\n");
        let said = String::from_utf8_lossy(&out.stdout).to_string()
            + &String::from_utf8_lossy(&out.stderr);
        assert!(
            said.contains("I understood that I can fly through"),
            "{text}: {said}"
        );
        assert!(
            !said.contains("As you said, I will treat"),
            "{text}: {said}"
        );
        assert_ne!(
            out.status.code(),
            Some(0),
            "{text}: flew on a hedged word: {said}"
        );
    }
    // A state said of the curtain ("the curtain is fine") is an indirect word: read back.
    for text in [
        "go to the bellboy, the curtain is fine",
        "go to the bellboy. The curtain is probably ok",
    ] {
        let out = common::run(&["plan", "--scene", &path, text], "no\nno\nno\n");
        let said = String::from_utf8_lossy(&out.stderr).to_string();
        assert!(
            said.contains("I understood that I can fly through"),
            "{text}: {said}"
        );
        assert_ne!(out.status.code(), Some(0), "{text}: {said}");
    }
    let v = common::ok_json(
        &[
            "plan",
            "--scene",
            &path,
            "--json",
            "go to the bellboy through the curtain",
        ],
        "",
    );
    assert_eq!(v["metrics"]["queries"], 0, "{v}");
}

#[test]
fn what_the_operator_did_not_say_is_refused_or_read_back() {
    // Three beds, two as near to an "IV stand" as each other, a tall cow, a tarp and a door in
    // one wall. Each instruction or answer below leaves something unsaid; the robot must not
    // fly on it unread.
    let scene = r#"{"arena": {"min": [0, 0], "max": [14, 8]}, "robot": {"start": [1, 3], "radius": 0.25},
      "safety_margin": 0.15, "objects": [
        {"id": "bed-1", "label": "bed", "min": [5, 0.2], "max": [7, 1.2], "passable": 0},
        {"id": "bed-2", "label": "bed", "min": [9, 0.2], "max": [11, 1.2], "passable": 0},
        {"id": "bed-3", "label": "bed", "min": [5, 4.8], "max": [7, 5.8], "passable": 0},
        {"id": "iv-stand", "label": "iv stand", "min": [8, 3], "max": [8.3, 3.3], "passable": 0},
        {"id": "cow", "label": "cow", "min": [2, 6], "max": [3.5, 6.8], "height": 1.5, "passable": 0},
        {"id": "wall-s", "label": "wall", "min": [12, 0], "max": [12.1, 3], "passable": 0},
        {"id": "tarp", "label": "tarp", "min": [12, 3], "max": [12.1, 4], "passable": 0.5},
        {"id": "door", "label": "door", "min": [12, 4], "max": [12.1, 5], "passable": 0.5},
        {"id": "wall-n", "label": "wall", "min": [12, 5], "max": [12.1, 8], "passable": 0},
        {"id": "mechanic", "label": "mechanic", "min": [13, 3.8], "max": [13.5, 4.3], "passable": 0}]}"#;
    let path = scene_file("unsaid", "ward.json", scene);
    // A side with no object named names no object (not the leftmost wall or bed).
    common::fails(
        &["plan", "--scene", &path, "fly to the left"],
        "",
        2,
        "no object in the map matches",
    );
    // Landing on a pronoun for the cow just flown to is landing on the cow.
    common::fails(
        &["plan", "--scene", &path, "fly to the cow and land on it"],
        "",
        2,
        "person or an animal",
    );
    // An ordinal with no side, counted by the robot's own distance, and a relation to a kind
    // the grammar does not parse, are read back (or asked, where two tie): a "no" flies
    // nothing.
    for text in [
        "fly to the third bed",
        "fly to the second bed",
        "fly to the bed next to the IV stand",
    ] {
        let out = common::run(&["plan", "--scene", &path, text], "no\n");
        let said = String::from_utf8_lossy(&out.stderr).to_string();
        let checked = said.contains("Is that right?") || said.contains("Which one");
        assert!(checked, "{text}: {said}");
        assert_ne!(out.status.code(), Some(0), "{text}: flew unread: {said}");
    }
    // "yes both, the tarp" names one of the two asked: it is read back, and on a "no" the door
    // is asked again, never flown through on that answer.
    let out = common::run(
        &["plan", "--scene", &path, "--json", "fly to the mechanic"],
        "yes both, the tarp\nno\nno\nno\n",
    );
    let said = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(said.contains("I understood:"), "{said}");
    assert_ne!(out.status.code(), Some(0), "{said}");
}

/// Writes `scene` to a scratch folder of its own; the file's path.
fn scene_file(folder: &str, file: &str, scene: &str) -> String {
    let path = common::tmp(folder).join(file);
    std::fs::write(&path, scene).expect("scene written");
    path.display().to_string()
}
