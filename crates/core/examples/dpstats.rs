//! Prints exact-DP statistics (states, table entries, time) for the random decision problems of
//! the `policy` benchmark, to size the exact limit:
//! `cargo run --release -p coplan-core --example dpstats -- 12 16`; a third number sets the exact
//! limit (default: none), e.g. `-- 24 24 14` for the bounded fallback with its lower bound;
//! `-- json N SEED` prints one set as `coplan policy` input. `COPLAN_DP_FAMILY=long` takes the
//! long-hypotheses family (`tests/common/families.rs`, seeds 300–307) instead of
//! `random_problem` (seeds 100–107).
#![allow(missing_docs)]
use coplan_core::random::random_problem;
use coplan_core::{Costs, Method, Problem, Solver};

#[path = "../tests/common/families.rs"]
mod families;

/// Whether `COPLAN_DP_FAMILY=long` asks for the long-hypotheses family.
fn long_family() -> bool {
    std::env::var("COPLAN_DP_FAMILY").is_ok_and(|f| f == "long")
}

/// The set of `n` objects for `seed` of the chosen family.
fn problem(seed: u64, n: usize) -> Problem {
    if long_family() {
        families::long_hypotheses(seed, n)
    } else {
        random_problem(seed, n)
    }
}

fn main() {
    // `dpstats json N SEED`: the random set as `coplan policy` input, to time the whole process.
    let words: Vec<String> = std::env::args().skip(1).collect();
    if let [cmd, n, seed] = words.as_slice() {
        if cmd == "json" {
            let p = problem(seed.parse().expect("seed"), n.parse().expect("n"));
            let candidates: Vec<serde_json::Value> = p.legs()[0]
                .iter()
                .enumerate()
                .map(|(i, &h)| {
                    let ids: Vec<&String> = (0..64)
                        .filter(|b| h >> b & 1 == 1)
                        .map(|b| &p.names()[b])
                        .collect();
                    serde_json::json!({"cost": i + 1, "hypothesis": ids})
                })
                .collect();
            let priors: serde_json::Map<String, serde_json::Value> = p
                .names()
                .iter()
                .zip(p.priors())
                .map(|(n, &q)| (n.clone(), serde_json::json!(q)))
                .collect();
            println!(
                "{}",
                serde_json::json!({"candidates": candidates, "priors": priors})
            );
            return;
        }
    }
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let (lo, hi, limit) = match args.as_slice() {
        [a, b] => (*a, *b, 64),
        [a, b, l, ..] => (*a, *b, *l),
        _ => (8, 14, 64),
    };
    // A fourth and fifth number set λ1 and λ2 (default 10 and 1).
    let costs = match args.as_slice() {
        [_, _, _, q, v] => Costs {
            query: *q as f64,
            verify: *v as f64,
            distance: None,
        },
        _ => Costs::default(),
    };
    for n in lo..=hi {
        let mut worst = std::time::Duration::ZERO;
        // COPLAN_DP_SEEDS=8: seeds 100–107 (the four of the benchmark and four more, fixed
        // before measuring them).
        let seeds: u64 = std::env::var("COPLAN_DP_SEEDS")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(4);
        let first = if long_family() {
            families::LONG_SEEDS[0]
        } else {
            families::RANDOM_SEEDS[0]
        };
        for seed in first..first + seeds {
            let p = problem(seed, n);
            let t = std::time::Instant::now();
            let solver = Solver::new(&p, costs).expect("the costs are valid");
            // COPLAN_DP_TABLES=1: the reference table DP instead of the search.
            let solver = if std::env::var_os("COPLAN_DP_TABLES").is_some() {
                solver.reference_tables()
            } else {
                solver
            };
            let mut s = solver
                .exact_limit(limit)
                .max_table_entries(if limit == 64 {
                    1 << 29
                } else {
                    coplan_core::policy::DEFAULT_MAX_TABLE_ENTRIES
                })
                .max_search_steps(if limit == 64 {
                    u64::MAX
                } else {
                    coplan_core::policy::DEFAULT_MAX_SEARCH_STEPS
                });
            let v = s.solve(p.initial_belief());
            let steps = s.steps();
            let lb = s.lower_bound(p.initial_belief());
            let el = t.elapsed();
            worst = worst.max(el);
            let (nodes, entries) = s.stats();
            let exact = matches!(s.method(), Method::Exact);
            let gap = lb.map_or(f64::NAN, |lb| 100.0 * (v - lb) / lb);
            println!(
                "n={n} seed={seed} V={v:.3} lower_bound={:.3} gap={gap:.1}% exact={exact} states={nodes} entries={entries} steps={} time={el:.2?}",
                lb.unwrap_or(f64::NAN),
                steps
            );
        }
        println!("n={n} worst={worst:.2?}");
    }
}
