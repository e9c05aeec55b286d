//! One intent-belief update plus one task selection, with 3, 10 and 100 tasks (target: under
//! 1 µs for 10 tasks), and the same with the look-ahead policy, 3, 6 (the largest exact search) and 10 tasks (targets: under
//! 20 µs and 1 ms, inside the 10 ms of a 100 Hz step). The human walks a fixed circle; tasks sit
//! on a fixed grid; the robot is kept away from every task so the look-ahead decides each step
//! (never skipped as committed). The team's joint look-ahead (`team_lookahead_step`) at 3 robots,
//! 3 humans and 10 tasks (target: under 1 ms).
#![allow(missing_docs)]

use coplan_core::intent::{
    CoordParams, Coordinator, IntentBelief, IntentParams, Policy, Task, TaskKind,
};
use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};

fn tasks(n: usize) -> Vec<Task> {
    (0..n)
        .map(|i| Task {
            pos: [(i % 10) as f64 * 1.2, (i / 10) as f64 * 0.6],
            kind: if i % 3 == 2 {
                TaskKind::Cooperative
            } else {
                TaskKind::Independent
            },
        })
        .collect()
}

fn lookahead(c: &mut Criterion) {
    let mut g = c.benchmark_group("lookahead_step");
    for n in [3usize, 6, 10] {
        let tasks = tasks(n);
        let pos: Vec<_> = tasks.iter().map(|t| t.pos).collect();
        let completed = vec![false; n];
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            let mut belief = IntentBelief::new(&pos, IntentParams::default());
            let mut coord = Coordinator::new(&tasks, Policy::Lookahead, CoordParams::default());
            let mut k = 0u64;
            b.iter(|| {
                k += 1;
                let a = k as f64 * 0.01;
                let human = [6.0 + 3.0 * a.cos(), 3.0 + 2.0 * a.sin()];
                belief.update(human, 0.01, &completed);
                let out = coord.step([5.0, -4.0], human, &belief, &completed, 0.01);
                black_box(out)
            })
        });
    }
    g.finish();
}

fn update_and_select(c: &mut Criterion) {
    let mut g = c.benchmark_group("intent_step");
    for n in [3usize, 10, 100] {
        let tasks: Vec<Task> = (0..n)
            .map(|i| Task {
                pos: [(i % 10) as f64 * 1.2, (i / 10) as f64 * 0.6],
                kind: if i % 3 == 2 {
                    TaskKind::Cooperative
                } else {
                    TaskKind::Independent
                },
            })
            .collect();
        let pos: Vec<_> = tasks.iter().map(|t| t.pos).collect();
        let completed = vec![false; n];
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            let mut belief = IntentBelief::new(&pos, IntentParams::default());
            let mut coord = Coordinator::new(&tasks, Policy::Proposed, CoordParams::default());
            let mut k = 0u64;
            b.iter(|| {
                k += 1;
                let a = k as f64 * 0.01;
                let human = [6.0 + 3.0 * a.cos(), 3.0 + 2.0 * a.sin()];
                belief.update(human, 0.01, &completed);
                let out = coord.step([1.0, 1.0], human, &belief, &completed, 0.01);
                black_box(out)
            })
        });
    }
    g.finish();
}

/// The team's joint look-ahead (issue 38): every human's belief updated and one joint decision
/// for every robot, at (robots, humans, tasks) = (2, 2, 5) and (3, 3, 10) (target: under 1 ms).
/// The humans walk fixed circles, the robots stay away from every task (never committed), so
/// every step searches the joint assignment; the beliefs stay spread over several tasks.
fn team_lookahead(c: &mut Criterion) {
    use coplan_core::task::Needs;
    use coplan_core::team::{TeamCoordinator, TeamView};
    let mut g = c.benchmark_group("team_lookahead_step");
    for (m, h, n) in [(2usize, 2usize, 5usize), (3, 3, 10)] {
        let tasks = tasks(n);
        let needs: Vec<Needs> = (0..n)
            .map(|i| {
                if i % 2 == 0 {
                    Needs::HumanRobot
                } else {
                    Needs::AnyTwo
                }
            })
            .collect();
        let pos: Vec<_> = tasks.iter().map(|t| t.pos).collect();
        let completed = vec![false; n];
        let robots: Vec<[f64; 2]> = (0..m).map(|r| [2.0 + 4.0 * r as f64, -4.0]).collect();
        let id = format!("{m}r{h}h{n}t");
        g.bench_function(BenchmarkId::from_parameter(id), |b| {
            let mut beliefs = vec![IntentBelief::new(&pos, IntentParams::default()); h];
            let mut coord = TeamCoordinator::new(
                &tasks,
                &needs,
                m,
                h,
                Policy::Lookahead,
                CoordParams::default(),
            );
            let mut humans = vec![[0.0, 0.0]; h];
            let mut k = 0u64;
            b.iter(|| {
                k += 1;
                for (j, (x, belief)) in humans.iter_mut().zip(beliefs.iter_mut()).enumerate() {
                    let a = k as f64 * 0.01 + j as f64 * 2.0;
                    *x = [6.0 + 3.0 * a.cos(), 3.0 + 2.0 * a.sin()];
                    belief.update(*x, 0.01, &completed);
                }
                let view = TeamView {
                    robots: &robots,
                    humans: &humans,
                    beliefs: &beliefs,
                    completed: &completed,
                    dt: 0.01,
                };
                black_box(coord.step(&view).len())
            })
        });
    }
    g.finish();
}

criterion_group!(benches, update_and_select, lookahead, team_lookahead);
criterion_main!(benches);
