//! Team layouts and the team simulator (issue 38): `humans`/`robots` lists read and checked
//! with errors naming the field, single-agent files unchanged, and team episodes' invariants.

use coplan_sim::layout::Needs;
use coplan_sim::{Layout, SimError};

const TEAM: &str = r#"{"name": "team", "tasks": [
  {"id": "a", "kind": "independent", "pos": [2, 2]},
  {"id": "b", "kind": "independent", "pos": [10, 2]},
  {"id": "c", "kind": "cooperative", "pos": [6, 5], "needs": "any_two"},
  {"id": "d", "kind": "cooperative", "pos": [6, 1]}],
  "humans": [{"start": [11, 5]}, {"start": [1, 5]}],
  "robots": [{"start": [1, 1]}, {"start": [11, 1]}]}"#;

fn field_of(text: &str) -> String {
    match Layout::from_json(text) {
        Err(SimError::Invalid { field, .. }) => field,
        Err(SimError::Parse { path, .. }) => path,
        other => panic!("expected an error, got {other:?}"),
    }
}

#[test]
fn a_team_layout_lists_its_agents_and_what_each_task_needs() {
    let l = Layout::from_json(TEAM).expect("the team layout is valid");
    assert!(l.is_team());
    assert_eq!(l.human_starts(), vec![[11.0, 5.0], [1.0, 5.0]]);
    assert_eq!(l.robot_starts(), vec![[1.0, 1.0], [11.0, 1.0]]);
    assert_eq!((l.human_start, l.robot_start), ([11.0, 5.0], [1.0, 1.0]));
    assert_eq!(
        l.needs(),
        vec![None, None, Some(Needs::AnyTwo), Some(Needs::HumanRobot)]
    );
    // Written back out (with both the lists and the single starts), it reads back the same.
    let text = serde_json::to_string(&l).expect("serialises");
    assert_eq!(Layout::from_json(&text).expect("reads back"), l);
}

#[test]
fn every_shipped_single_agent_layout_reads_as_before() {
    for l in coplan_sim::example_layouts() {
        assert!(!l.is_team(), "{}", l.name);
        assert_eq!(l.humans, None);
        assert_eq!(l.robots, None);
        assert_eq!(l.human_starts(), vec![l.human_start]);
        assert_eq!(l.robot_starts(), vec![l.robot_start]);
        let text = serde_json::to_string(&l).expect("serialises");
        assert!(
            !text.contains("humans") && !text.contains("needs"),
            "{text}"
        );
    }
}

#[test]
fn bad_team_input_names_the_field() {
    let swap = |from: &str, to: &str| TEAM.replace(from, to);
    let cases = [
        (swap("[1, 5]", "[13, 5]"), "humans[1].start"),
        (
            swap("{\"start\": [11, 1]}", "{\"start\": [11, 1], \"speed\": 2}"),
            "robots[1]",
        ),
        (
            swap("{\"start\": [11, 1]}", "{\"at\": [11, 1]}"),
            "robots[1]",
        ),
        (
            swap(
                "\"humans\": [{\"start\": [11, 5]}, {\"start\": [1, 5]}]",
                "\"humans\": []",
            ),
            "humans",
        ),
        (
            swap(
                "\"pos\": [2, 2]}",
                "\"pos\": [2, 2], \"needs\": \"any_two\"}",
            ),
            "tasks[0].needs",
        ),
        (swap("\"any_two\"", "\"three\""), "tasks[2].needs"),
        (
            swap(
                "\"name\": \"team\",",
                "\"name\": \"team\", \"human_start\": [3, 3],",
            ),
            "human_start",
        ),
        (
            swap(
                "\"name\": \"team\",",
                "\"name\": \"team\", \"obstacles\": [{\"min\": [0.5, 4.5], \"max\": [1.5, 5.5]}],",
            ),
            "humans[1].start",
        ),
    ];
    for (text, want) in cases {
        let got = field_of(&text);
        assert!(
            got.starts_with(want),
            "wanted `{want}`, got `{got}` for {text}"
        );
    }
}

#[test]
fn a_single_agent_episode_refuses_a_team_layout() {
    let l = Layout::from_json(TEAM).expect("valid");
    let e = coplan_sim::Episode::new(
        &l,
        coplan_sim::Pattern::RationalA,
        1,
        coplan_core::intent::Policy::Proposed,
        1,
    );
    assert!(
        matches!(e, Err(SimError::Invalid { ref field, .. }) if field == "humans"),
        "{e:?}"
    );
}
