//! The exact query policy on random candidate sets with n = 4…16 relevant objects
//! (`coplan_core::random::random_problem`, seeds 100–103), and on a chain of n single-object
//! routes: the branch-and-bound search (the default) at the default costs (`dp_random`) and with
//! λ1 = λ2 = 1 (`dp_random_unit`, its hard case), and the reference table DP (`dp_tables`). Every
//! figure is asserted optimal: each set's value is checked against the table DP's once, before
//! timing. Above the exact range, the bounded policy at n = 24 with its gap asserted.
//! `examples/dpstats.rs` measures single runs, more seeds and whole processes.
#![allow(missing_docs)]

use coplan_core::random::random_problem;
use coplan_core::{Costs, Problem, Solver};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

const UNIT: Costs = Costs {
    query: 1.0,
    verify: 1.0,
    distance: None,
};

fn solver(p: &Problem, c: Costs, tables: bool) -> Solver<'_> {
    let s = Solver::new(p, c)
        .expect("solver")
        .exact_limit(64)
        .max_table_entries(1 << 29)
        .max_search_steps(u64::MAX);
    if tables {
        s.reference_tables()
    } else {
        s
    }
}

fn solve(p: &Problem, c: Costs, tables: bool) -> f64 {
    let mut s = solver(p, c, tables);
    let v = s.solve(p.initial_belief());
    assert!(matches!(s.method(), coplan_core::Method::Exact));
    v
}

/// Each problem's optimum from the reference table DP, to assert every timed solve against.
fn optima(ps: &[Problem], c: Costs) -> Vec<f64> {
    ps.iter().map(|p| solve(p, c, true)).collect()
}

fn check(v: f64, want: f64) {
    assert!(
        (v - want).abs() <= 1e-9 * (1.0 + want),
        "{v} vs optimum {want}"
    );
}

fn group(c: &mut Criterion, name: &str, costs: Costs, tables: bool, sizes: &[usize]) {
    let mut g = c.benchmark_group(name);
    g.sample_size(10);
    for &n in sizes {
        let problems: Vec<Problem> = (0..4).map(|s| random_problem(100 + s, n)).collect();
        let want = optima(&problems, costs);
        g.bench_with_input(BenchmarkId::from_parameter(n), &problems, |b, ps| {
            b.iter(|| {
                for (p, &w) in ps.iter().zip(&want) {
                    check(solve(p, costs, tables), w);
                }
            })
        });
    }
    g.finish();
}

fn random_sets(c: &mut Criterion) {
    group(
        c,
        "dp_random",
        Costs::default(),
        false,
        &[4, 6, 8, 10, 12, 14, 16],
    );
    group(c, "dp_random_unit", UNIT, false, &[4, 6, 8, 10, 12, 14]);
    group(
        c,
        "dp_tables",
        Costs::default(),
        true,
        &[4, 6, 8, 10, 12, 14],
    );
}

fn chain(c: &mut Criterion) {
    let mut g = c.benchmark_group("dp_chain");
    g.sample_size(10);
    for n in [8usize, 10, 12, 14] {
        let names = (0..n).map(|i| format!("o{i}")).collect();
        let priors = (0..n).map(|i| 0.2 + 0.6 * i as f64 / n as f64).collect();
        let leg = (0..n).map(|i| vec![i]).collect();
        let p = Problem::new(names, priors, vec![leg]).expect("valid");
        let want = solve(&p, Costs::default(), true);
        g.bench_with_input(BenchmarkId::from_parameter(n), &p, |b, p| {
            b.iter(|| check(solve(p, Costs::default(), false), want))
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
