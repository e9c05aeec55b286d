//! One intent-belief update plus one task selection, with 3, 10 and 100 tasks (target: under
//! 1 µs for 10 tasks), and the same with the look-ahead policy, 3, 6 (the largest exact search) and 10 tasks (targets: under
//! 20 µs and 1 ms, inside the 10 ms of a 100 Hz step). The human walks a fixed circle; tasks sit
//! on a fixed grid; the robot is kept away from every task so the look-ahead decides each step
//! (never skipped as committed).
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

criterion_group!(benches, update_and_select, lookahead);
criterion_main!(benches);
