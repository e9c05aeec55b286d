//! The team coordinator (`coplan_core::team`) against oracles: the joint look-ahead's
//! assignment against brute-force enumeration of every assignment on small cases, the greedy
//! schedule against hand-computed makespans, and the tie rule's invariants (symmetric under a
//! renumbering of the robots, no task over-subscribed, the nearer robot keeps a contested task).

use coplan_core::intent::{CoordParams, IntentBelief, IntentParams, LookaheadParams, Policy};
use coplan_core::task::{Needs, Task, TaskKind};
use coplan_core::team::{TeamCoordinator, TeamView};
use proptest::prelude::*;

fn task(x: f64, y: f64, coop: bool) -> Task {
    Task {
        pos: [x, y],
        kind: if coop {
            TaskKind::Cooperative
        } else {
            TaskKind::Independent
        },
    }
}

fn beliefs(tasks: &[Task], humans: &[[f64; 2]], completed: &[bool]) -> Vec<IntentBelief> {
    let pos: Vec<[f64; 2]> = tasks.iter().map(|t| t.pos).collect();
    humans
        .iter()
        .map(|&h| {
            let mut b = IntentBelief::new(&pos, IntentParams::default());
            b.update(h, 0.01, completed);
            b
        })
        .collect()
}

/// Instant robots, no switching margin: the objective is plain.
fn look() -> LookaheadParams {
    LookaheadParams {
        robot_accel: f64::INFINITY,
        switch_margin: 0.0,
        ..LookaheadParams::default()
    }
}

#[test]
fn one_robot_one_independent_task_takes_travel_plus_dwell() {
    let tasks = [task(4.0, 0.0, false)];
    let c = TeamCoordinator::new(&tasks, &[], 1, 0, Policy::Lookahead, CoordParams::default())
        .with_lookahead(look());
    let completed = [false];
    let view = TeamView {
        robots: &[[0.0, 0.0]],
        humans: &[],
        beliefs: &[],
        completed: &completed,
        dt: 0.01,
    };
    let mut c = c;
    let e = c.expected_makespan(&view, &[Some(0)]);
    assert!((e - (4.0 + 1.0)).abs() < 1e-9, "{e}");
}

#[test]
fn a_cooperative_task_finishes_a_dwell_after_the_later_arrival() {
    // Robot 2 m away at 1 m/s, human 3 m away at 0.7 m/s (its prior speed): 3/0.7 + 1.
    let tasks = [task(2.0, 0.0, true)];
    let mut c = TeamCoordinator::new(
        &tasks,
        &[Needs::HumanRobot],
        1,
        1,
        Policy::Lookahead,
        CoordParams::default(),
    )
    .with_lookahead(look());
    let completed = [false];
    let humans = [[5.0, 0.0]];
    let b = beliefs(&tasks, &humans, &completed);
    let view = TeamView {
        robots: &[[0.0, 0.0]],
        humans: &humans,
        beliefs: &b,
        completed: &completed,
        dt: 0.01,
    };
    let e = c.expected_makespan(&view, &[Some(0)]);
    assert!((e - (3.0 / 0.7 + 1.0)).abs() < 1e-9, "{e}");
}

#[test]
fn two_humans_finish_an_any_two_task_without_a_robot() {
    let tasks = [task(2.0, 0.0, true)];
    let completed = [false];
    let humans = [[0.0, 0.0], [4.0, 0.0]];
    let b = beliefs(&tasks, &humans, &completed);
    let view = TeamView {
        robots: &[],
        humans: &humans,
        beliefs: &b,
        completed: &completed,
        dt: 0.01,
    };
    for (needs, finishes) in [(Needs::AnyTwo, true), (Needs::HumanRobot, false)] {
        let mut c = TeamCoordinator::new(
            &tasks,
            &[needs],
            0,
            2,
            Policy::Lookahead,
            CoordParams::default(),
        )
        .with_lookahead(look());
        let e = c.expected_makespan(&view, &[]);
        assert_eq!(e < 100.0, finishes, "{needs:?}: {e}");
    }
}

fn arb_case() -> impl Strategy<Value = (Vec<Task>, Vec<[f64; 2]>, Vec<[f64; 2]>)> {
    (
        prop::collection::vec((0.5..11.5f64, 0.5..5.5f64, any::<bool>()), 2..6),
        prop::collection::vec((0.5..11.5f64, 0.5..5.5f64), 1..3),
        prop::collection::vec((0.5..11.5f64, 0.5..5.5f64), 0..3),
    )
        .prop_map(|(t, r, h)| {
            (
                t.into_iter().map(|(x, y, c)| task(x, y, c)).collect(),
                r.into_iter().map(|(x, y)| [x, y]).collect(),
                h.into_iter().map(|(x, y)| [x, y]).collect(),
            )
        })
}

/// Every assignment of a task (or none) to each robot, no task twice.
fn all_assignments(n: usize, m: usize) -> Vec<Vec<Option<usize>>> {
    let mut out: Vec<Vec<Option<usize>>> = vec![Vec::new()];
    for _ in 0..m {
        let mut next = Vec::new();
        for a in &out {
            for i in 0..n {
                if !a.contains(&Some(i)) {
                    let mut b = a.clone();
                    b.push(Some(i));
                    next.push(b);
                }
            }
        }
        out = next;
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// With every task a candidate, the joint look-ahead's first decision is the argmin of its
    /// objective over every assignment (no task twice: no `any_two` task here).
    #[test]
    fn joint_assignment_is_the_brute_force_optimum((tasks, robots, humans) in arb_case()) {
        prop_assume!(robots.len() <= tasks.len());
        let n = tasks.len();
        let needs = vec![Needs::HumanRobot; n];
        let completed = vec![false; n];
        let b = beliefs(&tasks, &humans, &completed);
        let view = TeamView { robots: &robots, humans: &humans, beliefs: &b, completed: &completed, dt: 0.01 };
        // Far from every task: no robot is committed.
        let params = CoordParams { r_commit: 0.0, ..CoordParams::default() };
        let make = || TeamCoordinator::new(&tasks, &needs, robots.len(), humans.len(), Policy::Lookahead, params)
            .with_lookahead(look())
            .with_candidates(n);
        let mut c = make();
        let picked: Vec<Option<usize>> = c.step(&view).iter().map(|p| p.0).collect();
        let mut oracle = make();
        let got = oracle.expected_makespan(&view, &picked);
        let best = all_assignments(n, robots.len())
            .iter()
            .map(|a| oracle.expected_makespan(&view, a))
            .fold(f64::INFINITY, f64::min);
        prop_assert!((got - best).abs() < 1e-9, "picked {:?}: {} vs brute force {}", picked, got, best);
        let mut seen = Vec::new();
        for p in picked.iter().flatten() {
            prop_assert!(!seen.contains(p), "task {} twice in {:?}", p, picked);
            seen.push(*p);
        }
    }

    /// Renumbering the robots renumbers their targets (the tie rule depends on distances, not
    /// on indices, when no two distances tie), and no task gets more robots than it takes.
    #[test]
    fn tie_rule_is_symmetric_and_never_over_subscribes(
        (tasks, robots, humans) in arb_case(),
        proposed in any::<bool>(),
    ) {
        let n = tasks.len();
        let needs = vec![Needs::HumanRobot; n];
        let completed = vec![false; n];
        let b = beliefs(&tasks, &humans, &completed);
        let policy = if proposed { Policy::Proposed } else { Policy::NonCooperative };
        let run = |rs: &[[f64; 2]]| {
            let view = TeamView { robots: rs, humans: &humans, beliefs: &b, completed: &completed, dt: 0.01 };
            let mut c = TeamCoordinator::new(&tasks, &needs, rs.len(), humans.len(), policy, CoordParams::default());
            c.step(&view).iter().map(|p| p.0).collect::<Vec<_>>()
        };
        let forward = run(&robots);
        let reversed: Vec<[f64; 2]> = robots.iter().rev().copied().collect();
        let mut back = run(&reversed);
        back.reverse();
        prop_assert_eq!(&forward, &back);
        for t in 0..n {
            prop_assert!(forward.iter().filter(|&&p| p == Some(t)).count() <= 1);
        }
        if robots.len() <= n {
            prop_assert!(forward.iter().all(|p| p.is_some()), "{:?}", forward);
        }
    }
}

#[test]
fn the_nearer_robot_keeps_a_contested_task_and_the_other_takes_its_next_best() {
    // Both robots are nearest task 0; robot 1 is nearer to it, so robot 0 takes task 1.
    let tasks = [
        task(5.0, 3.0, false),
        task(1.0, 5.0, false),
        task(11.0, 1.0, false),
    ];
    let completed = [false; 3];
    let robots = [[3.0, 3.0], [6.0, 3.0]];
    let view = TeamView {
        robots: &robots,
        humans: &[],
        beliefs: &[],
        completed: &completed,
        dt: 0.01,
    };
    let mut c = TeamCoordinator::new(
        &tasks,
        &[],
        2,
        0,
        Policy::NonCooperative,
        CoordParams::default(),
    );
    let picks: Vec<Option<usize>> = c.step(&view).iter().map(|p| p.0).collect();
    assert_eq!(picks, vec![Some(1), Some(0)]);
}

#[test]
fn two_robots_may_share_an_any_two_task_no_human_heads_for() {
    let tasks = [task(5.0, 3.0, true), task(11.0, 5.0, false)];
    let completed = [false; 2];
    let robots = [[4.0, 3.0], [6.0, 3.0]];
    let view = TeamView {
        robots: &robots,
        humans: &[],
        beliefs: &[],
        completed: &completed,
        dt: 0.01,
    };
    for (needs, want) in [
        (Needs::AnyTwo, vec![Some(0), Some(0)]),
        (Needs::HumanRobot, vec![Some(0), Some(1)]),
    ] {
        let mut c = TeamCoordinator::new(
            &tasks,
            &[needs, Needs::HumanRobot],
            2,
            0,
            Policy::NonCooperative,
            CoordParams::default(),
        );
        let picks: Vec<Option<usize>> = c.step(&view).iter().map(|p| p.0).collect();
        assert_eq!(picks, want, "{needs:?}");
    }
}
