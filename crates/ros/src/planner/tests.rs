//! The planner node's state machine without DDS: the watchdog, task status, refusals.

use super::*;
use coplan_dialogue::Offline;
use serde_json::Value;

fn layout() -> Layout {
    Layout::from_json(
        r#"{"tasks": [
          {"id": "a", "kind": "independent", "pos": [3, 3]},
          {"id": "b", "kind": "independent", "pos": [9, 3]},
          {"id": "c", "kind": "cooperative", "pos": [6, 5]}],
          "robot_start": [1, 1], "human_start": [11, 1]}"#,
    )
    .unwrap()
}

fn core(layout: Option<Layout>) -> PlannerCore {
    PlannerCore::new(
        RosConfig::default(),
        PlannerOptions {
            scene: None,
            layout,
            policy: Policy::Proposed,
            evidence: Default::default(),
            session: Config::default(),
            model: Box::new(Offline::new()),
            answer_timeout: 5.0,
            arrive_radius: 0.25,
        },
    )
    .unwrap()
}

fn pose(p: Point, t: f64) -> PoseStamped {
    let stamp = Time {
        sec: t.floor() as i32,
        nanosec: ((t - t.floor()) * 1e9).round() as u32,
    };
    PoseStamped::at(p, 0.0, 0.0, "map", stamp)
}

fn statuses(out: &[Output]) -> Vec<Value> {
    out.iter()
        .filter_map(|o| match o {
            Output::Status(s) => Some(serde_json::from_str(s).unwrap()),
            _ => None,
        })
        .collect()
}

fn goals(out: &[Output]) -> Vec<Point> {
    out.iter()
        .filter_map(|o| match o {
            Output::Goal(g) => Some(g.xy()),
            _ => None,
        })
        .collect()
}

#[test]
fn every_human_pose_is_answered_by_a_goal_stamped_like_it() {
    let mut c = core(Some(layout()));
    assert!(c
        .handle(Input::RobotPose(pose([1.0, 1.0], 0.0)), 0.0)
        .is_empty());
    for k in 0..100 {
        let t = k as f64 * 0.01;
        let h = pose([11.0 - 0.008 * k as f64, 1.0 + 0.02 * k as f64], 100.0 + t);
        let out = c.handle(Input::HumanPose(h.clone()), t);
        let g: Vec<&PoseStamped> = out
            .iter()
            .filter_map(|o| match o {
                Output::Goal(g) => Some(g),
                _ => None,
            })
            .collect();
        assert_eq!(g.len(), 1, "one goal per pose");
        assert_eq!(
            g[0].header.stamp, h.header.stamp,
            "the goal carries the pose's stamp"
        );
        assert!(out.iter().any(|o| matches!(o, Output::Intent(_))));
        assert!(c.tick(t).is_empty(), "no hold while poses flow");
    }
}

#[test]
fn watchdog_holds_at_the_robot_and_resumes_when_poses_return() {
    let mut c = core(Some(layout()));
    c.handle(Input::RobotPose(pose([2.0, 1.5], 0.0)), 0.0);
    for k in 0..50 {
        let t = k as f64 * 0.01;
        c.handle(Input::HumanPose(pose([10.0, 2.0], t)), t);
    }
    // Poses stop at t = 0.49; the limit is 0.5 s.
    let mut held = Vec::new();
    let mut hold_events = 0;
    for k in 50..150 {
        let t = k as f64 * 0.01;
        let out = c.tick(t);
        hold_events += statuses(&out)
            .iter()
            .filter(|e| e["event"] == "hold")
            .count();
        held.extend(goals(&out));
    }
    assert_eq!(hold_events, 1, "hold is said once");
    assert!(c.holding());
    assert!(
        held.len() >= 45,
        "the hold goal streams at the tick rate: {}",
        held.len()
    );
    assert!(
        held.iter().all(|g| *g == [2.0, 1.5]),
        "hold goal = where the robot is"
    );
    let out = c.handle(Input::HumanPose(pose([10.0, 2.0], 1.5)), 1.5);
    assert!(statuses(&out).iter().any(|e| e["event"] == "resume"));
    assert!(!c.holding());
    assert_eq!(goals(&out).len(), 1);
    assert!(
        goals(&c.tick(1.51)).is_empty(),
        "no hold goals after resuming"
    );
}

#[test]
fn task_status_marks_tasks_and_names_unknown_ids() {
    let mut c = core(Some(layout()));
    let out = c.handle(Input::TaskStatus(r#"{"completed": ["a"]}"#.into()), 0.0);
    assert!(out.is_empty());
    let out = c.handle(Input::TaskStatus(r#"{"completed": ["zz"]}"#.into()), 0.0);
    let e = &statuses(&out)[0];
    assert_eq!(e["event"], "error");
    let m = e["message"].as_str().unwrap();
    assert!(m.contains("zz") && m.contains("a, b, c"), "{m}");
    let out = c.handle(Input::TaskStatus("not json".into()), 0.0);
    assert!(statuses(&out)[0]["message"]
        .as_str()
        .unwrap()
        .contains("completed"));
    // With every task done the coordinator has nothing left: the goal is the robot itself.
    c.handle(
        Input::TaskStatus(r#"{"completed": ["a", "b", "c"]}"#.into()),
        0.0,
    );
    c.handle(Input::RobotPose(pose([1.0, 1.0], 0.0)), 0.0);
    let out = c.handle(Input::HumanPose(pose([5.0, 5.0], 0.0)), 0.0);
    assert_eq!(goals(&out), vec![[1.0, 1.0]]);
}

#[test]
fn refusals_say_why() {
    let mut c = core(None);
    let out = c.handle(Input::Instruction("go to the person".into()), 0.0);
    let e = &statuses(&out)[0];
    assert_eq!(e["event"], "error");
    assert!(
        e["message"].as_str().unwrap().contains("/coplan/scene"),
        "{e}"
    );
    let out = c.handle(Input::Answer("yes".into()), 0.0);
    assert_eq!(statuses(&out)[0]["event"], "ignored");
    let out = c.handle(Input::Scene("{\"arena\": 3}".into()), 0.0);
    let e = &statuses(&out)[0];
    assert!(
        e["message"]
            .as_str()
            .unwrap()
            .contains("previous map stays"),
        "{e}"
    );
    // Non-finite poses are dropped, not planned from.
    let mut bad = pose([0.0, 0.0], 0.0);
    bad.pose.position.x = f64::NAN;
    let out = c.handle(Input::RobotPose(bad), 0.0);
    assert_eq!(statuses(&out)[0]["event"], "error");
    // Mode 2 is off without a layout: human poses produce nothing.
    assert!(c
        .handle(Input::HumanPose(pose([1.0, 1.0], 0.0)), 0.0)
        .is_empty());
}

#[test]
fn a_mode1_session_asks_over_the_channel_and_flies_leg_by_leg() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/scenes/paper-arena.json"
    ))
    .unwrap();
    let mut c = core(None);
    c.handle(Input::Scene(text), 0.0);
    c.handle(Input::RobotPose(pose([4.0, -2.2], 0.0)), 0.0);
    let out = c.handle(Input::Instruction("Go to the person".into()), 0.0);
    assert_eq!(statuses(&out)[0]["event"], "session");
    let busy = c.handle(Input::Instruction("Go to the net".into()), 0.0);
    assert_eq!(statuses(&busy)[0]["event"], "busy");
    let mut legs = Vec::new();
    let mut goal = None;
    while c.in_session() {
        for o in c.wait_session(Duration::from_secs(10)) {
            match o {
                Output::Question(_) => {
                    c.handle(Input::Answer("No.".into()), 0.0);
                }
                Output::PlanLeg(p) => legs.push(p.points()),
                Output::Goal(g) => goal = Some(g.xy()),
                _ => {}
            }
        }
    }
    assert_eq!(legs.len(), 1);
    assert_eq!(legs[0][0], [4.0, -2.2], "planned from the robot's pose");
    let end = *legs[0].last().unwrap();
    assert_eq!(goal, Some(end), "the goal is the leg's end");
    assert!(c.flying_mission());
    let out = c.handle(Input::RobotPose(pose(end, 1.0)), 1.0);
    let ev: Vec<Value> = statuses(&out);
    assert_eq!(ev[0]["event"], "leg_reached");
    assert_eq!(ev[1]["event"], "mission_complete");
    assert!(!c.flying_mission());
}
