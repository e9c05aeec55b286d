//! Hypothesis-augmented A* on the paper-sized arena (12 m × 6 m) at 0.1 m and 0.05 m with 2–10
//! uncertain objects, and A* plus the exact DP for the 0.05 m, 8-object target.
//!
//! Each scene is drawn by `coplan_core::random::random_scene` with a fixed seed; every benchmark
//! asserts its result (a non-empty candidate set, a finite expected cost) so a broken search
//! cannot look fast.
#![allow(missing_docs)]

use coplan_core::random::random_scene;
use coplan_core::{Costs, Endpoint, Mission, PlanLimits, Solver};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

/// Seeds of the scenes measured (several, so no single layout is tuned for).
const SEEDS: [u64; 4] = [1, 2, 3, 4];

fn astar(c: &mut Criterion) {
    let mut g = c.benchmark_group("astar");
    g.sample_size(20);
    for res in [0.1, 0.05] {
        for n in [2usize, 4, 6, 8, 10] {
            let scenes: Vec<_> = SEEDS.iter().map(|&s| random_scene(s, n, res)).collect();
            g.bench_with_input(
                BenchmarkId::new(format!("res{res}"), n),
                &scenes,
                |b, scenes| {
                    b.iter(|| {
                        for (scene, person) in scenes {
                            let route = [
                                Endpoint::Point(scene.robot.start),
                                Endpoint::Object(*person),
                            ];
                            let m = Mission::plan(scene, &route, PlanLimits::default())
                                .expect("plannable");
                            assert!(!m.legs[0].set.candidates.is_empty());
                        }
                    })
                },
            );
        }
    }
    g.finish();
}

fn astar_plus_dp(c: &mut Criterion) {
    let mut g = c.benchmark_group("astar_dp");
    g.sample_size(20);
    let scenes: Vec<_> = SEEDS.iter().map(|&s| random_scene(s, 8, 0.05)).collect();
    g.bench_function("res0.05/8", |b| {
        b.iter(|| {
            for (scene, person) in &scenes {
                let route = [
                    Endpoint::Point(scene.robot.start),
                    Endpoint::Object(*person),
                ];
                let m = Mission::plan(scene, &route, PlanLimits::default()).expect("plannable");
                let mut s = Solver::new(&m.problem, Costs::default()).expect("solver");
                let v = s.solve(m.problem.initial_belief());
                assert!(v.is_finite());
            }
        })
    });
    g.finish();
}

criterion_group!(benches, astar, astar_plus_dp);
criterion_main!(benches);
