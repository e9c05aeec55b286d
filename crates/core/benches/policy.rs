//! The exact query policy on random candidate sets with n = 4…16 relevant objects
//! (`coplan_core::random::random_problem`, seeds 100–103), and on a chain of n single-object
//! routes: the branch-and-bound search (the default) at the default costs (`dp_random`) and with
//! λ1 = λ2 = 1 (`dp_random_unit`, its hard case), and the reference table DP (`dp_tables`). Every
//! figure is asserted optimal: each set's value is checked against the table DP's once, before
//! timing. Above the exact range, the bounded policy at n = 24 with its gap asserted. The
//! long-hypotheses family (`tests/common/families.rs`, seeds 300–303): exact at n = 16 with the
//! default budgets (`dp_long`, each asserted equal to an unbudgeted search's optimum, the table
//! DP needing gigabytes there; the search equals the table DP in `tests/policy_oracle.rs`), and
//! the default solver at n = 20 and 24 (`default_long`, `default_random`: exact where it says
//! so, asserted against the optimum at n = 20; otherwise the bounded policy, its bound asserted
//! below it). `examples/dpstats.rs` measures single runs, more seeds and whole processes.
#![allow(missing_docs)]

#[path = "../tests/common/families.rs"]
mod families;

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

/// The unbudgeted search's optimum (the reference where the table DP needs gigabytes).
fn search_optimum(p: &Problem, c: Costs) -> f64 {
    solve(p, c, false)
}

/// The long-hypotheses family at n = 16, exact with the default budgets, asserted optimal.
fn long_sets(c: &mut Criterion) {
    let mut g = c.benchmark_group("dp_long");
    g.sample_size(10);
    let problems: Vec<Problem> = families::LONG_SEEDS[..4]
        .iter()
        .map(|&s| families::long_hypotheses(s, 16))
        .collect();
    let want: Vec<f64> = problems
        .iter()
        .map(|p| search_optimum(p, Costs::default()))
        .collect();
    g.bench_with_input(BenchmarkId::from_parameter(16), &problems, |b, ps| {
        b.iter(|| {
            for (p, &w) in ps.iter().zip(&want) {
                let mut s = Solver::new(p, Costs::default()).expect("solver");
                let v = s.solve(p.initial_belief());
                assert!(matches!(s.method(), coplan_core::Method::Exact));
                check(v, w);
            }
        })
    });
    g.finish();
}

/// The default solver above the exact limit, as `coplan policy` runs it: exact where it says so
/// (then asserted optimal where the optimum is known), otherwise certified.
fn default_solver(c: &mut Criterion, name: &str, sets: &[(usize, Vec<Problem>, Vec<f64>)]) {
    let mut g = c.benchmark_group(name);
    g.sample_size(10);
    for (n, problems, want) in sets {
        g.bench_with_input(BenchmarkId::from_parameter(n), problems, |b, ps| {
            b.iter(|| {
                for (i, p) in ps.iter().enumerate() {
                    let mut s = Solver::new(p, Costs::default()).expect("solver");
                    let v = s.solve(p.initial_belief());
                    let lb = s.lower_bound(p.initial_belief()).expect("a bound");
                    match want.get(i) {
                        Some(&w) if matches!(s.method(), coplan_core::Method::Exact) => check(v, w),
                        Some(&w) => assert!(lb <= w + 1e-9 && w <= v + 1e-9, "{lb} {w} {v}"),
                        None => assert!(lb <= v + 1e-9, "{v} vs bound {lb}"),
                    }
                }
            })
        });
    }
    g.finish();
}

fn above_the_limit(c: &mut Criterion) {
    let four = |f: &dyn Fn(u64, usize) -> Problem, seeds: &[u64], n: usize| -> Vec<Problem> {
        seeds[..4].iter().map(|&s| f(s, n)).collect()
    };
    let random = |s, n| random_problem(s, n);
    let long = |s, n| families::long_hypotheses(s, n);
    // Optima at n = 20 where an unbudgeted search finds them in seconds (the random family; the
    // long family's take minutes a set at n = 18 already).
    let r20 = four(&random, &families::RANDOM_SEEDS, 20);
    let r20_opt = r20
        .iter()
        .map(|p| search_optimum(p, Costs::default()))
        .collect();
    let randoms = vec![
        (20, r20, r20_opt),
        (24, four(&random, &families::RANDOM_SEEDS, 24), Vec::new()),
    ];
    default_solver(c, "default_random", &randoms);
    let longs = vec![
        (20, four(&long, &families::LONG_SEEDS, 20), Vec::new()),
        (24, four(&long, &families::LONG_SEEDS, 24), Vec::new()),
    ];
    default_solver(c, "default_long", &longs);
}

criterion_group!(
    benches,
    random_sets,
    chain,
    bounded,
    long_sets,
    above_the_limit
);
criterion_main!(benches);
