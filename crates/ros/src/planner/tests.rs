//! The planner node's state machine without DDS: the watchdog, task status, refusals.

use super::*;
use crate::msg::Time;
use coplan_dialogue::Offline;
use serde_json::Value;

pub(super) fn layout() -> Layout {
    Layout::from_json(
        r#"{"tasks": [
          {"id": "a", "kind": "independent", "pos": [3, 3]},
          {"id": "b", "kind": "independent", "pos": [9, 3]},
          {"id": "c", "kind": "cooperative", "pos": [6, 5]}],
          "robot_start": [1, 1], "human_start": [11, 1]}"#,
    )
    .unwrap()
}

pub(super) fn core(layout: Option<Layout>) -> PlannerCore {
    core_with(layout, false)
}

fn core_with(layout: Option<Layout>, use_sim_time: bool) -> PlannerCore {
    PlannerCore::new(RosConfig::default(), options(layout, use_sim_time)).unwrap()
}

pub(super) fn options(layout: Option<Layout>, use_sim_time: bool) -> PlannerOptions {
    PlannerOptions {
        scene: None,
        layout,
        policy: Policy::Proposed,
        intent: Default::default(),
        session: Config::default(),
        model: Box::new(Offline::new()),
        answer_timeout: 5.0,
        arrive_radius: 0.25,
        human_clearance: 0.0,
        ask: None,
        use_sim_time,
    }
}

pub(super) fn pose(p: Point, t: f64) -> PoseStamped {
    let stamp = Time {
        sec: t.floor() as i32,
        nanosec: ((t - t.floor()) * 1e9).round() as u32,
    };
    PoseStamped::at(p, 0.0, 0.0, "map", stamp)
}

pub(super) fn statuses(out: &[Output]) -> Vec<Value> {
    out.iter()
        .filter_map(|o| match o {
            Output::Status(e) => Some(serde_json::to_value(e).unwrap()),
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
        c.handle(Input::RobotPose(pose([1.0, 1.0], 100.0 + t)), t);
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
    for k in 0..50 {
        let t = k as f64 * 0.01;
        c.handle(Input::RobotPose(pose([2.0, 1.5], t)), t);
        c.handle(Input::HumanPose(pose([10.0, 2.0], t)), t);
    }
    // Human poses stop at t = 0.49 (the robot's go on); the limit is 0.5 s.
    let mut held = Vec::new();
    let mut hold_events = 0;
    for k in 50..150 {
        let t = k as f64 * 0.01;
        let mut out = c.handle(Input::RobotPose(pose([2.0, 1.5], t)), t);
        out.extend(c.tick(t));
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
    let stamps = mode1_session(false);
    // The wall clock: now, give or take.
    let now = Time::now();
    for s in stamps {
        assert!(
            (f64::from(now.sec) - f64::from(s.sec)).abs() < 60.0,
            "{s:?}"
        );
    }
}

#[test]
fn with_use_sim_time_plans_and_goals_are_stamped_with_the_clock() {
    for s in mode1_session(true) {
        assert_eq!(
            s,
            Time {
                sec: 12,
                nanosec: 500_000_000
            },
            "{s:?}"
        );
    }
}

/// The paper arena's "Go to the person" flown leg by leg; the stamps of every plan leg, path
/// and goal published. With `use_sim_time`, `/clock` says 12.5 s before the instruction.
fn mode1_session(use_sim_time: bool) -> Vec<Time> {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/scenes/paper-arena.json"
    ))
    .unwrap();
    let mut c = core_with(None, use_sim_time);
    if use_sim_time {
        let t = Time {
            sec: 12,
            nanosec: 500_000_000,
        };
        assert!(c.handle(Input::Clock(t), 0.0).is_empty());
    }
    let mut stamps = Vec::new();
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
                Output::PlanLeg(p) => {
                    stamps.push(p.header.stamp);
                    legs.push(p.points());
                }
                Output::Path(p) => stamps.push(p.header.stamp),
                Output::Goal(g) => {
                    stamps.push(g.header.stamp);
                    goal = Some(g.xy());
                }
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
    assert!(stamps.len() >= 3, "{stamps:?}");
    stamps
}

fn human_and_robot(c: &mut PlannerCore, k: usize, robot: bool) -> Vec<Output> {
    let t = k as f64 * 0.01;
    let mut out = Vec::new();
    if robot {
        out.extend(c.handle(Input::RobotPose(pose([2.0, 1.5], t)), t));
    }
    out.extend(c.handle(Input::HumanPose(pose([10.0, 2.0], t)), t));
    out.extend(c.tick(t));
    out
}

#[test]
fn a_stale_robot_pose_holds_the_robot_instead_of_planning_from_it() {
    let mut c = core(Some(layout()));
    for k in 0..50 {
        let out = human_and_robot(&mut c, k, true);
        assert_eq!(goals(&out).len(), 1);
        assert_ne!(goals(&out)[0], [2.0, 1.5], "a task, not a hold");
    }
    // The robot's feed stops at t = 0.49; human poses go on for 5 s.
    let mut holds = Vec::new();
    let mut late = Vec::new();
    for k in 50..550 {
        let out = human_and_robot(&mut c, k, false);
        holds.extend(statuses(&out).into_iter().filter(|e| e["event"] == "hold"));
        if k > 100 {
            late.extend(goals(&out));
        }
    }
    assert_eq!(holds.len(), 1, "said once: {holds:?}");
    let m = holds[0]["message"].as_str().unwrap();
    assert!(
        m.contains("robot pose") && m.contains("/coplan/robot_pose"),
        "{m}"
    );
    assert!(c.holding());
    // Once the robot's pose is older than 0.5 s only the hold point, where the robot last was,
    // streams: no goal is planned from a pose seconds old.
    assert!(
        late.iter().all(|g| *g == [2.0, 1.5]),
        "goals from a stale robot pose"
    );
    assert!(late.len() >= 440, "the hold streams: {}", late.len());
    // The feed is back: the hold ends and goals answer poses again.
    let out = human_and_robot(&mut c, 550, true);
    assert!(statuses(&out)
        .iter()
        .any(|e| e["event"] == "resume" && e["message"] == "robot pose is back"));
    assert!(!c.holding());
    assert_ne!(goals(&out)[0], [2.0, 1.5]);
}

#[test]
fn a_flood_of_bad_poses_gives_one_error_a_second_with_the_count() {
    let mut c = core(Some(layout()));
    let mut bad = pose([0.0, 0.0], 0.0);
    bad.pose.position.x = f64::NAN;
    let mut errors = Vec::new();
    for k in 0..50 {
        let t = k as f64 * 0.01;
        errors.extend(statuses(&c.handle(Input::HumanPose(bad.clone()), t)));
    }
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert!(errors[0].get("suppressed").is_none());
    let out = c.handle(Input::RobotPose(bad), 1.2);
    let e = &statuses(&out)[0];
    assert_eq!(e["event"], "error");
    assert_eq!(e["suppressed"], 49, "{e}");
}

#[test]
fn poses_in_another_frame_are_refused_like_the_simulator_does() {
    let mut c = core(Some(layout()));
    c.handle(Input::RobotPose(pose([1.0, 1.0], 0.0)), 0.0);
    let mut p = pose([5.0, 5.0], 0.0);
    p.header.frame_id = "odom".into();
    let out = c.handle(Input::HumanPose(p.clone()), 0.0);
    assert!(
        goals(&out).is_empty(),
        "no goal from a pose in another frame"
    );
    let e = &statuses(&out)[0];
    assert!(e["message"].as_str().unwrap().contains("`odom`"), "{e}");
    let out = c.handle(Input::RobotPose(p), 0.1);
    assert!(out.is_empty(), "rate-limited");
}

fn intent_of(out: &[Output]) -> Value {
    out.iter()
        .find_map(|o| match o {
            Output::Intent(m) => Some(serde_json::to_value(m).unwrap()),
            _ => None,
        })
        .unwrap()
}

#[test]
fn task_status_is_a_snapshot_and_a_new_epoch_starts_afresh() {
    let mut c = core(Some(layout()));
    let status_msg = |done: &str, epoch: &str, seq: u64| {
        Input::TaskStatus(format!(
            r#"{{"completed": [{done}], "epoch": "{epoch}", "seq": {seq}}}"#
        ))
    };
    assert!(c.handle(status_msg(r#""a""#, "run1", 1), 0.0).is_empty());
    let out = human_and_robot(&mut c, 0, true);
    assert_eq!(intent_of(&out)["completed"], serde_json::json!(["a"]));
    // A snapshot without `a`: its completion is cleared.
    c.handle(status_msg("", "run1", 2), 0.01);
    let out = human_and_robot(&mut c, 1, true);
    assert_eq!(intent_of(&out)["completed"], serde_json::json!([]));
    // An older snapshot, delivered late, is dropped.
    c.handle(status_msg(r#""b""#, "run1", 1), 0.02);
    let out = human_and_robot(&mut c, 2, true);
    assert_eq!(intent_of(&out)["completed"], serde_json::json!([]));
    // Let the belief move, then hold on a quiet human feed.
    for k in 3..100 {
        human_and_robot(&mut c, k, true);
    }
    let before = intent_of(&human_and_robot(&mut c, 100, true))["belief"].clone();
    for k in 101..200 {
        let t = k as f64 * 0.01;
        c.handle(Input::RobotPose(pose([2.0, 1.5], t)), t);
        c.tick(t);
    }
    assert!(c.holding());
    // The sim restarts: a new epoch resets the belief and ends the hold.
    let out = c.handle(status_msg("", "run2", 1), 2.0);
    let e = &statuses(&out)[0];
    assert_eq!(e["event"], "restart");
    assert_eq!(e["previous"], "run1");
    assert!(!c.holding(), "the old run's hold point is forgotten");
    let after = intent_of(&human_and_robot(&mut c, 201, true));
    assert_ne!(before, after["belief"]);
    // Exactly what a planner started now would say after the same poses.
    let mut fresh = core(Some(layout()));
    let want = intent_of(&human_and_robot(&mut fresh, 201, true));
    assert_eq!(after, want);
    // Sequence numbers start again in the new epoch.
    c.handle(status_msg(r#""c""#, "run2", 2), 2.1);
    let out = human_and_robot(&mut c, 202, true);
    assert_eq!(intent_of(&out)["completed"], serde_json::json!(["c"]));
}

#[test]
fn hold_goals_run_on_the_clock_of_the_poses() {
    let mut c = core(Some(layout()));
    for k in 0..50 {
        let t = k as f64 * 0.01;
        c.handle(Input::RobotPose(pose([2.0, 1.5], 100.0 + t)), t);
        c.handle(Input::HumanPose(pose([10.0, 2.0], 100.0 + t)), t);
    }
    let mut stamps = Vec::new();
    for k in 50..120 {
        let t = k as f64 * 0.01;
        c.handle(Input::RobotPose(pose([2.0, 1.5], 100.0 + t)), t);
        for o in c.tick(t) {
            if let Output::Goal(g) = o {
                stamps.push((t, g.header.stamp.seconds()));
            }
        }
    }
    assert!(!stamps.is_empty());
    for (t, s) in stamps {
        assert!(
            (s - (100.0 + t)).abs() < 1e-6,
            "hold goal at {t} stamped {s}"
        );
    }
}

#[test]
fn mode2_asks_when_it_pays_and_the_answer_moves_the_belief() {
    // Three independent tasks around a human standing still: the belief stays a third each,
    // and the robot's best task depends on which one the human takes.
    // The same layout as the DDS test of this (crates/cli/tests/ros.rs).
    let layout = Layout::from_json(include_str!("../../tests/three-tasks.json")).unwrap();
    let ask = |cost: f64| {
        let mut c = PlannerCore::new(
            RosConfig::default(),
            PlannerOptions {
                policy: Policy::Lookahead,
                ask: Some(EscalationParams {
                    question_cost: cost,
                    response_delay: 0.0,
                    min_dwell: 0.2,
                    ..EscalationParams::default()
                }),
                ..options(Some(layout.clone()), false)
            },
        )
        .unwrap();
        let mut questions = Vec::new();
        let mut events = Vec::new();
        for k in 0..100 {
            let t = k as f64 * 0.01;
            let mut out = c.handle(Input::RobotPose(pose([5.0, 1.0], t)), t);
            out.extend(c.handle(Input::HumanPose(pose([5.0, 5.0], t)), t));
            for o in &out {
                if let Output::Question(q) = o {
                    questions.push(q.clone());
                }
            }
            events.extend(statuses(&out));
        }
        (c, questions, events)
    };
    let (mut c, questions, events) = ask(0.0);
    assert_eq!(questions.len(), 1, "one question at most: {questions:?}");
    assert!(
        questions[0].starts_with("Which one are you taking: the "),
        "{questions:?}"
    );
    let e = events
        .iter()
        .find(|e| e["event"] == "intent_question")
        .unwrap();
    assert!(e["saving"].as_f64().unwrap() > 0.0, "{e}");
    // The answer goes into the belief: the task named leads at the next pose.
    let out = c.handle(Input::Answer("the right box".into()), 1.0);
    let ev = statuses(&out);
    assert_eq!(ev[0]["event"], "intent_answer", "{ev:?}");
    assert_eq!(ev[0]["reading"], "taking right-box");
    let out = c.handle(Input::HumanPose(pose([5.0, 5.0], 1.01)), 1.01);
    let intent = intent_of(&out);
    assert_eq!(intent["human_intent"], "right-box", "{intent}");
    // A second answer has no question: it is ignored, as on mode 1.
    let out = c.handle(Input::Answer("the left box".into()), 1.02);
    assert_eq!(statuses(&out)[0]["event"], "ignored");
    // At a price above the saving, no question at all.
    let (_, questions, _) = ask(1000.0);
    assert!(questions.is_empty(), "{questions:?}");
}

/// Issue 32 (6): a task status naming a thousand ids that are not tasks gave a thousand error
/// events, flushing the latched status; now one event per snapshot, and one a second.
#[test]
fn unknown_task_ids_give_one_event_a_second_with_their_count() {
    let mut c = core(Some(layout()));
    let ids: Vec<String> = (0..1000).map(|i| format!("\"ghost-{i}\"")).collect();
    let text = format!("{{\"completed\": [{}, \"a\"]}}", ids.join(", "));
    let mut events = Vec::new();
    for k in 0..50 {
        events.extend(statuses(
            &c.handle(Input::TaskStatus(text.clone()), k as f64 * 0.01),
        ));
    }
    assert_eq!(events.len(), 1, "{} events", events.len());
    let e = &events[0];
    assert_eq!(e["kind"], "unknown_task", "{e}");
    let m = e["message"].as_str().unwrap();
    assert!(m.contains("1000 id(s)") && m.contains("`ghost-0`"), "{m}");
    assert!(e.to_string().len() < 600, "the event is cut: {e}");
    // The known id still counts.
    c.handle(Input::RobotPose(pose([1.0, 1.0], 0.0)), 0.5);
    let out = c.handle(Input::HumanPose(pose([3.0, 3.0], 0.0)), 0.5);
    assert_eq!(intent_of(&out)["completed"], serde_json::json!(["a"]));
    let out = c.handle(Input::TaskStatus(text), 1.2);
    assert_eq!(statuses(&out)[0]["suppressed"], 49, "{out:?}");
}

/// Issue 32 (6): inputs beyond their limits (`crate::limits`) are refused unread, with one
/// event a second per kind naming the limit, and an instruction's echo cut.
#[test]
fn inputs_beyond_their_limits_are_refused_with_one_event_naming_the_limit() {
    let scene = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/scenes/paper-arena.json"
    ))
    .unwrap();
    let mut c = core(Some(layout()));
    c.handle(Input::Scene(scene), 0.0);
    let big = "go ".repeat(10 * 1024 * 1024 / 3);
    let ids = vec!["\"x\""; 1_000_000].join(",");
    let cases = [
        (
            Input::Instruction(big.clone()),
            "instruction_too_long",
            "MAX_INSTRUCTION",
        ),
        (Input::Answer(big.clone()), "answer_too_long", "MAX_ANSWER"),
        (
            Input::Scene("x".repeat(limits::MAX_SCENE + 1)),
            "scene_too_large",
            "MAX_SCENE",
        ),
        (
            Input::TaskStatus(format!("{{\"completed\": [{ids}]}}")),
            "task_status_too_large",
            "MAX_TASK_STATUS",
        ),
    ];
    for (k, (input, kind, limit)) in cases.into_iter().enumerate() {
        let t = k as f64 * 2.0;
        let mut events = Vec::new();
        for j in 0..10 {
            events.extend(statuses(&c.handle(input.clone(), t + j as f64 * 0.05)));
        }
        assert_eq!(events.len(), 1, "{kind}: {events:?}");
        let e = &events[0];
        assert_eq!(e["kind"], kind, "{e}");
        assert!(e["message"].as_str().unwrap().contains(limit), "{e}");
        assert!(
            e.to_string().len() < 600,
            "{kind}: {} bytes",
            e.to_string().len()
        );
        assert!(!c.in_session(), "{kind}: nothing was read");
    }
    let e = statuses(&c.handle(Input::Instruction(big.clone()), 20.0)).remove(0);
    let echo = e["instruction"].as_str().unwrap();
    assert!(
        echo.ends_with(&format!("… [{} bytes]", big.len())),
        "{echo}"
    );
    // At the limit, an instruction is read.
    let at_limit = format!(
        "Get the medicine from the box{}",
        " ".repeat(limits::MAX_INSTRUCTION - 29)
    );
    assert_eq!(at_limit.len(), limits::MAX_INSTRUCTION);
    let out = c.handle(Input::Instruction(at_limit), 21.0);
    assert_eq!(statuses(&out)[0]["event"], "session", "{out:?}");
}

/// Issue 32 (6): `ignored` and `busy` echo their input cut to `limits::ECHO` characters with
/// its length, and a flood of them gives one event a second with the count.
#[test]
fn ignored_answers_and_busy_instructions_are_cut_and_rate_limited() {
    let mut c = core(None);
    let answer = "no ".repeat(500);
    let mut events = Vec::new();
    for k in 0..20 {
        events.extend(statuses(
            &c.handle(Input::Answer(answer.clone()), k as f64 * 0.04),
        ));
    }
    assert_eq!(events.len(), 1, "{events:?}");
    let echoed = events[0]["answer"].as_str().unwrap();
    assert!(echoed.ends_with("… [1500 bytes]"), "{echoed}");
    assert_eq!(
        echoed.chars().count(),
        limits::ECHO + "… [1500 bytes]".chars().count()
    );
    let e = statuses(&c.handle(Input::Answer(answer), 1.5)).remove(0);
    assert_eq!(
        (&e["event"], &e["suppressed"]),
        (&"ignored".into(), &19.into())
    );
    // Instructions without a scene: one refusal a second, echo cut.
    let instr = "fly ".repeat(300);
    let mut events = Vec::new();
    for k in 0..20 {
        events.extend(statuses(
            &c.handle(Input::Instruction(instr.clone()), 2.0 + k as f64 * 0.01),
        ));
    }
    assert_eq!(events.len(), 1, "{events:?}");
    assert_eq!(events[0]["kind"], "no_scene");
    assert!(events[0]["instruction"]
        .as_str()
        .unwrap()
        .ends_with("… [1200 bytes]"));
}
