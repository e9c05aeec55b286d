//! Prints DP statistics for random problems (development aid).
#![allow(missing_docs)]
use coplan_core::random::random_problem;
use coplan_core::{Costs, Solver};
fn main() {
    for n in [8usize, 10, 12, 14] {
        for seed in 100..104 {
            let p = random_problem(seed, n);
            let t = std::time::Instant::now();
            let mut s = Solver::new(&p, Costs::default()).unwrap().exact_limit(64);
            let v = s.solve(p.initial_belief());
            let (nodes, entries) = s.stats();
            println!(
                "n={n} seed={seed} legs={} V={v:.3} nodes={nodes} entries={entries} t={:?}",
                p.legs()[0].len(),
                t.elapsed()
            );
        }
    }
}
