//! `--record FILE.mcap` and `.jsonl` on `coplan sim` and `coplan plan`, read back as a user's
//! tools would: the `mcap` crate for channels, schemas and message counts, CDR for a payload.
#![allow(clippy::unwrap_used)]

use std::collections::BTreeMap;

use serde_json::Value;

use crate::common;
use common::{example, run};

/// Per topic: (schema name, schema encoding, message encoding, messages).
type Channels = BTreeMap<String, (String, String, String, Vec<Vec<u8>>)>;

fn read_mcap(path: &std::path::Path) -> Channels {
    let bytes = std::fs::read(path).expect("the recording exists");
    let mut out = Channels::new();
    for m in mcap::MessageStream::new(&bytes).expect("an MCAP file") {
        let m = m.expect("a readable message");
        let s = m.channel.schema.as_ref().expect("a schema");
        let e = out.entry(m.channel.topic.clone()).or_insert_with(|| {
            (
                s.name.clone(),
                s.encoding.clone(),
                m.channel.message_encoding.clone(),
                Vec::new(),
            )
        });
        e.3.push(m.data.to_vec());
    }
    // A finished file: its summary counts the same messages.
    let summary = mcap::Summary::read(&bytes)
        .expect("summary")
        .expect("a summary");
    let total: usize = out.values().map(|c| c.3.len()).sum();
    assert_eq!(summary.stats.expect("stats").message_count as usize, total);
    out
}

fn tmp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("coplan-record-{}-{name}", std::process::id()))
}

/// `coplan sim` on `layout` with the rational-a human, operator 1 and the paper's policy, then
/// `extra`.
fn sim_args<'a>(layout: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "sim",
        "--layout",
        layout,
        "--human",
        "rational-a",
        "--operator",
        "1",
        "--policy",
        "proposed",
    ];
    args.extend_from_slice(extra);
    args
}

#[test]
fn sim_records_the_episode_as_ros_2_messages() {
    let layout = example("layouts/paper-arena.json");
    let sim = |extra: &[&str]| run(&sim_args(&layout, extra), "");
    let (mcap_path, trace) = (tmp("sim.mcap"), tmp("sim.csv"));
    let out = sim(&[
        "--record",
        mcap_path.to_str().unwrap(),
        "--trace",
        trace.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let steps = std::fs::read_to_string(&trace).unwrap().lines().count() - 1;
    let ch = read_mcap(&mcap_path);
    assert_eq!(
        ch.keys().collect::<Vec<_>>(),
        [
            "/coplan/human_pose",
            "/coplan/intent",
            "/coplan/robot_pose",
            "/coplan/task_status"
        ]
    );
    for (topic, schema) in [
        ("/coplan/robot_pose", "geometry_msgs/msg/PoseStamped"),
        ("/coplan/human_pose", "geometry_msgs/msg/PoseStamped"),
        ("/coplan/intent", "std_msgs/msg/String"),
    ] {
        let (name, enc, menc, msgs) = &ch[topic];
        assert_eq!(
            (name.as_str(), enc.as_str(), menc.as_str()),
            (schema, "ros2msg", "cdr")
        );
        assert_eq!(msgs.len(), steps, "{topic}: one message a step");
    }
    // Four snapshots of the task status: none done, then each of the three completions.
    assert_eq!(ch["/coplan/task_status"].3.len(), 4);
    // A CDR payload: encapsulation header, then std_msgs/String (u32 length with the NUL).
    let last = ch["/coplan/intent"].3.last().unwrap();
    assert_eq!(&last[..4], &[0, 1, 0, 0]);
    let n = u32::from_le_bytes(last[4..8].try_into().unwrap()) as usize;
    let text = std::str::from_utf8(&last[8..8 + n - 1]).unwrap();
    let v: Value = serde_json::from_str(text).unwrap();
    assert_eq!(v["completed"].as_array().unwrap().len(), 3, "{v}");
    // The same episode as JSON lines.
    let jsonl = tmp("sim.jsonl");
    let out = sim(&["--record", jsonl.to_str().unwrap()]);
    assert!(out.status.success());
    let lines = std::fs::read_to_string(&jsonl).unwrap();
    let total: usize = ch.values().map(|c| c.3.len()).sum();
    assert_eq!(lines.lines().count(), total);
    // An unknown extension is refused, naming it.
    common::fails(
        &sim_args(&layout, &["--record", "/tmp/x.bag"]),
        "",
        2,
        ".bag",
    );
    for p in [mcap_path, trace, jsonl] {
        std::fs::remove_file(p).ok();
    }
}

#[test]
fn plan_records_the_dialogue_as_ros_2_messages() {
    let scene = example("scenes/paper-arena.json");
    let answers = example("truth/paper-arena-answers.json");
    let instruction = "Get the medicine from the box and deliver it to the person";
    let (mcap_path, lines_path) = (tmp("plan.mcap"), tmp("plan.jsonl"));
    for p in [&mcap_path, &lines_path] {
        std::fs::remove_file(p).ok();
        let out = run(
            &[
                "plan",
                "--scene",
                &scene,
                "--answers",
                &answers,
                "--record",
                p.to_str().unwrap(),
                instruction,
            ],
            "",
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let events: Vec<Value> = std::fs::read_to_string(&lines_path)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let ch = read_mcap(&mcap_path);
    // Every event on the status topic, as the JSON lines hold them.
    let status = &ch["/coplan/status"];
    assert_eq!(status.0, "std_msgs/msg/String");
    assert_eq!(status.3.len(), events.len());
    let turns = |who: &str| {
        events
            .iter()
            .filter(|e| e["event"] == "turn" && e["speaker"] == who)
            .count()
    };
    assert!(turns("robot") > 0, "the paper's mission asks");
    assert_eq!(ch["/coplan/question"].3.len(), turns("robot"));
    assert_eq!(ch["/coplan/answer"].3.len(), turns("human"));
    let plan = events.iter().find(|e| e["event"] == "plan").unwrap();
    let legs = plan["legs"].as_array().unwrap().len();
    let (name, _, _, paths) = &ch["/coplan/plan"];
    assert_eq!(name, "nav_msgs/msg/Path");
    assert_eq!(paths.len(), legs);
    for p in [mcap_path, lines_path] {
        std::fs::remove_file(p).ok();
    }
}
