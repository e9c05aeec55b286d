//! Prints exact-DP statistics (states, table entries, time) for the random decision problems of
//! the `policy` benchmark, to size the exact limit:
//! `cargo run --release -p coplan-core --example dpstats -- 12 16`.
#![allow(missing_docs)]
use coplan_core::random::random_problem;
use coplan_core::{Costs, Method, Solver};

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let (lo, hi) = match args.as_slice() {
        [a, b] => (*a, *b),
        _ => (8, 14),
    };
    for n in lo..=hi {
        let mut worst = std::time::Duration::ZERO;
        for seed in 100..104 {
            let p = random_problem(seed, n);
            let t = std::time::Instant::now();
            let mut s = Solver::new(&p, Costs::default())
                .expect("default costs are valid")
                .exact_limit(64)
                .max_table_entries(1 << 29);
            let v = s.solve(p.initial_belief());
            let el = t.elapsed();
            worst = worst.max(el);
            let (nodes, entries) = s.stats();
            let exact = matches!(s.method(), Method::Exact);
            println!(
                "n={n} seed={seed} V={v:.3} exact={exact} states={nodes} entries={entries} time={el:.2?}"
            );
        }
        println!("n={n} worst={worst:.2?}");
    }
}
