//! The exact query DP on random candidate sets with n = 4…14 relevant objects
//! (`coplan_core::random::random_problem`), and on a chain of n single-object routes. Larger n
//! (15, 16) take seconds a run and more than the default table budget; `examples/dpstats.rs`
//! measures them. Above the exact range, the bounded policy at n = 24 with its gap asserted.
#![allow(missing_docs)]

use coplan_core::random::random_problem;
use coplan_core::{Costs, Problem, Solver};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

fn solve(p: &Problem) -> f64 {
    let mut s = Solver::new(p, Costs::default())
        .expect("solver")
        .exact_limit(64);
    let v = s.solve(p.initial_belief());
    assert!(matches!(s.method(), coplan_core::Method::Exact));
    v
}

fn random_sets(c: &mut Criterion) {
    let mut g = c.benchmark_group("dp_random");
    g.sample_size(10);
    for n in [4usize, 6, 8, 10, 12, 14] {
        let problems: Vec<Problem> = (0..4).map(|s| random_problem(100 + s, n)).collect();
        g.bench_with_input(BenchmarkId::from_parameter(n), &problems, |b, ps| {
            b.iter(|| {
                for p in ps {
                    assert!(solve(p) > 0.0);
                }
            })
        });
    }
    g.finish();
}

fn chain(c: &mut Criterion) {
    let mut g = c.benchmark_group("dp_chain");
    g.sample_size(10);
    for n in [8usize, 10, 12, 14] {
        let names = (0..n).map(|i| format!("o{i}")).collect();
        let priors = (0..n).map(|i| 0.2 + 0.6 * i as f64 / n as f64).collect();
        let leg = (0..n).map(|i| vec![i]).collect();
        let p = Problem::new(names, priors, vec![leg]).expect("valid");
        g.bench_with_input(BenchmarkId::from_parameter(n), &p, |b, p| {
            b.iter(|| assert!(solve(p) > 0.0))
        });
    }
    g.finish();
}

/// Above the exact range: the bounded policy on n = 24 sets, each within 15 % of its certified
/// lower bound (the figure in docs/benchmarks.md).
fn bounded(c: &mut Criterion) {
    let mut g = c.benchmark_group("bounded_random");
    g.sample_size(10);
    let problems: Vec<Problem> = (0..4).map(|s| random_problem(100 + s, 24)).collect();
    g.bench_with_input(BenchmarkId::from_parameter(24), &problems, |b, ps| {
        b.iter(|| {
            for p in ps {
                let mut s = Solver::new(p, Costs::default()).expect("solver");
                let v = s.solve(p.initial_belief());
                assert!(matches!(s.method(), coplan_core::Method::Bounded(_)));
                let lb = s.lower_bound(p.initial_belief()).expect("a bound");
                assert!(lb <= v && v <= 1.15 * lb, "{v} vs bound {lb}");
            }
        })
    });
    g.finish();
}

criterion_group!(benches, random_sets, chain, bounded);
criterion_main!(benches);
