//! The planner's live parameters without DDS: a set changes the next dialogue, a refused one
//! changes nothing.

use super::tests::{core, pose, statuses};
use super::*;

/// "Go to the person" on the paper arena from the robot's pose, every question answered "No.":
/// the questions asked.
fn questions_asked(c: &mut PlannerCore) -> usize {
    c.handle(Input::Instruction("Go to the person".into()), 0.0);
    let mut asked = 0;
    while c.in_session() {
        for o in c.wait_session(Duration::from_secs(10)) {
            if let Output::Question(_) = o {
                asked += 1;
                c.handle(Input::Answer("No.".into()), 0.0);
            }
        }
    }
    asked
}

#[test]
fn a_live_cost_set_changes_the_next_dialogue_and_a_refused_one_changes_nothing() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/scenes/paper-arena.json"
    ))
    .unwrap();
    let mut c = core(None);
    c.handle(Input::Scene(text), 0.0);
    c.handle(Input::RobotPose(pose([4.0, -2.2], 0.0)), 0.0);
    let before = questions_asked(&mut c);
    assert!(before > 0, "the paper's policy asks on this scene");
    // Flying free (μ = 0) and questions dear: the robot flies a known-safe candidate unasked.
    let set = [
        (
            "distance_cost".to_string(),
            crate::params::Value::Double(0.0),
        ),
        (
            "query_cost".to_string(),
            crate::params::Value::Double(1000.0),
        ),
    ];
    let out = c.set_live(&set).unwrap();
    assert_eq!(statuses(&out)[0]["event"], "parameters");
    assert_eq!(statuses(&out)[0]["changed"]["query_cost"], 1000.0);
    assert_eq!(questions_asked(&mut c), 0, "before: {before}");
    // Refused by the core's validation, naming the value; nothing changes.
    let bad = [
        ("query_cost".to_string(), crate::params::Value::Double(5.0)),
        ("tau_intent".to_string(), crate::params::Value::Double(2.0)),
    ];
    let e = c.set_live(&bad).unwrap_err();
    assert!(e.contains("tau_intent") && e.contains('2'), "{e}");
    assert_eq!(c.live.costs.query, 1000.0);
    assert_eq!(c.live.intent.tau_intent, IntentParams::default().tau_intent);
    let ok = [("tau_intent".to_string(), crate::params::Value::Double(0.9))];
    c.set_live(&ok).unwrap();
    assert_eq!(c.live.intent.tau_intent, 0.9);
}

/// On RustDDS a reply is sent only up to [`crate::service::RUSTDDS_MAX_REPLY`] bytes. Every one
/// of the planner's values (all optional ones set) fits alone, and so does a get of the dozen
/// a user names by hand; `ros2 param dump`, every value in one reply, does not (docs/ros2.md).
#[test]
fn each_planner_value_fits_one_rustdds_reply() {
    let mut options = PlannerOptions {
        scene: None,
        layout: None,
        policy: Policy::Proposed,
        intent: Default::default(),
        session: Config::default(),
        model: Box::new(coplan_dialogue::Offline::new()),
        answer_timeout: 5.0,
        arrive_radius: 0.25,
        human_clearance: 0.0,
        ask: None,
        use_sim_time: false,
    };
    options.session.costs.distance = Some(1.0);
    let p = parameters(&RosConfig::default(), &options);
    let names = p.list(&[], 0).names;
    assert!(names.len() >= 20, "{names:?}");
    let size = |names: &[String]| {
        let reply = crate::params::msg::GetResponse {
            values: p.get(names),
        };
        coplan_record::cdr::encode(&reply).unwrap().len()
    };
    for n in &names {
        let one = size(std::slice::from_ref(n));
        assert!(one <= crate::service::RUSTDDS_MAX_REPLY, "{n}: {one} bytes");
    }
    let dozen = size(&names[..12]);
    assert!(dozen <= crate::service::RUSTDDS_MAX_REPLY, "{dozen} bytes");
    eprintln!(
        "{} values: {} bytes in one reply, of {}",
        names.len(),
        size(&names),
        crate::service::RUSTDDS_MAX_REPLY
    );
}
