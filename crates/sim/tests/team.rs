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

mod episodes {
    use coplan_core::intent::Policy;
    use coplan_sim::layout::random_team_suite;
    use coplan_sim::team::AgentId;
    use coplan_sim::{run_team, HumanModel, Layout, Pattern, TeamEpisode};
    use proptest::prelude::*;

    fn suite() -> Vec<Layout> {
        let mut all = random_team_suite(11, 4, 2, 1);
        all.extend(random_team_suite(12, 4, 1, 2));
        all.extend(random_team_suite(13, 4, 2, 2));
        all
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

        /// Every task is finished exactly once, by agents that can finish it, at most once per
        /// agent at a time (an agent is in one place: no two completions credit one agent at
        /// one instant on tasks farther apart than twice the completion radius), in time
        /// order; the same seed gives the same episode.
        #[test]
        fn team_episodes_finish_every_task_once(
            k in 0usize..12, pattern in 0usize..3, op in 1u8..3, seed in 0u64..1000,
            policy in 0usize..3, model in 0usize..4,
        ) {
            let layouts = suite();
            let layout = &layouts[k];
            let policy = [Policy::Proposed, Policy::NonCooperative, Policy::Lookahead][policy];
            let ep = TeamEpisode::new(layout, Pattern::ALL[pattern], op, policy, seed)
                .expect("a random team layout is valid")
                .with_human_model(HumanModel::ALL[model]);
            let r = run_team(&ep, None);
            prop_assert_eq!(&r, &run_team(&ep, None));
            let n = layout.tasks.len();
            let mut seen = vec![0usize; n];
            for c in &r.completions {
                seen[c.task] += 1;
                prop_assert!(!c.by.is_empty());
            }
            prop_assert!(seen.iter().all(|&s| s <= 1), "{:?}", seen);
            prop_assert!(r.completions.windows(2).all(|w| w[0].time <= w[1].time));
            if !r.timed_out {
                prop_assert!(seen.iter().all(|&s| s == 1));
            }
            let needs = layout.needs();
            for c in &r.completions {
                let robots = c.by.iter().filter(|a| matches!(a, AgentId::Robot(_))).count();
                match needs[c.task] {
                    None => {}
                    Some(coplan_sim::layout::Needs::HumanRobot) => {
                        prop_assert!(robots >= 1 && c.by.len() > robots, "{:?}", c)
                    }
                    Some(coplan_sim::layout::Needs::AnyTwo) => prop_assert!(c.by.len() >= 2),
                }
            }
            for (a, b) in r.completions.iter().zip(r.completions.iter().skip(1)) {
                if a.time == b.time {
                    let far = coplan_core::scene::distance(layout.tasks[a.task].pos, layout.tasks[b.task].pos)
                        > 2.0 * layout.completion_radius;
                    prop_assert!(!far || a.by.iter().all(|x| !b.by.contains(x)));
                }
            }
        }
    }

    #[test]
    fn every_team_policy_finishes_the_random_team_layouts() {
        for layout in suite() {
            for policy in [Policy::Proposed, Policy::NonCooperative, Policy::Lookahead] {
                let ep =
                    TeamEpisode::new(&layout, Pattern::RationalA, 1, policy, 3).expect("valid");
                let r = run_team(&ep, None);
                assert!(!r.timed_out, "{} {policy:?} timed out", layout.name);
            }
        }
    }

    #[test]
    fn fixed_orders_are_checked_and_followed() {
        let layout = &random_team_suite(12, 1, 1, 2)[0];
        let ep = TeamEpisode::new(layout, Pattern::RationalA, 1, Policy::NonCooperative, 1)
            .expect("valid");
        assert!(ep.clone().with_robot_orders(vec![vec![0, 1]]).is_err());
        assert!(ep
            .clone()
            .with_robot_orders(vec![vec![0, 1], vec![1]])
            .is_err());
        let fixed = ep
            .with_robot_orders(vec![vec![0, 1, 2], vec![3, 4]])
            .expect("a partition");
        let r = run_team(&fixed, None);
        assert!(!r.timed_out);
    }
}

#[test]
fn a_team_layout_with_more_tasks_than_the_coordinator_handles_is_refused() {
    let many: Vec<String> = (0..=coplan_core::team::MAX_TASKS)
        .map(|i| {
            format!(
                "{{\"id\": \"t{i}\", \"kind\": \"independent\", \"pos\": [{}, {}]}}",
                1 + i % 10,
                1 + i / 10
            )
        })
        .collect();
    let text = format!(
        r#"{{"name": "many", "arena": {{"min": [0, 0], "max": [12, 10]}}, "tasks": [{}],
          "humans": [{{"start": [11, 9]}}], "robots": [{{"start": [0.5, 0.5]}}]}}"#,
        many.join(", ")
    );
    assert_eq!(field_of(&text), "tasks");
}
