//! Times the exact query policy on planned scenes rather than on random candidate sets: for
//! `coplan_core::random::random_scene` layouts (seeds 1–8, 0.1 m grid) with 8, 12, 16, 20 and
//! 24 uncertain objects, the hypothesis-augmented A* plans the mission from the start to the person
//! and the solver (default limits and budgets) solves it, at the default costs and with
//! λ1 = λ2 = 1. Prints, per scene, the candidates, the relevant objects, the expected cost,
//! whether it is exact (else the certified lower bound and the gap), and the solve time:
//! `cargo run --release -p coplan-core --example scenepolicy`.
#![allow(missing_docs)]
use coplan_core::random::random_scene;
use coplan_core::{Costs, Endpoint, Method, Mission, PlanLimits, Solver};

fn main() {
    for n in [8usize, 12, 16, 20, 24] {
        for query in [10.0, 1.0] {
            let costs = Costs {
                query,
                verify: 1.0,
                distance: None,
            };
            let mut worst = std::time::Duration::ZERO;
            println!("n={n} λ1={query} λ2=1");
            for seed in 1..=8u64 {
                let (scene, person) = random_scene(seed, n, 0.1);
                let route = [Endpoint::Point(scene.robot.start), Endpoint::Object(person)];
                // With 20 or more uncertain objects the A* may exceed its own budget: the scene is
                // then reported and skipped (the solver never sees it).
                let m = match Mission::plan(&scene, &route, PlanLimits::default()) {
                    Ok(m) => m,
                    Err(e) => {
                        println!("  seed={seed} not planned: {e}");
                        continue;
                    }
                };
                let t = std::time::Instant::now();
                let mut s = Solver::new(&m.problem, costs).expect("valid costs");
                let v = s.solve(m.problem.initial_belief());
                let lb = s.lower_bound(m.problem.initial_belief());
                let el = t.elapsed();
                worst = worst.max(el);
                let relevant = m
                    .problem
                    .legs()
                    .iter()
                    .flatten()
                    .fold(0u64, |a, &h| a | h)
                    .count_ones();
                let gap = lb.map_or(f64::NAN, |lb| 100.0 * (v - lb) / lb);
                println!(
                    "  seed={seed} candidates={} objects={relevant} V={v:.3} exact={} lower_bound={:.3} gap={gap:.1}% time={el:.2?}",
                    m.legs[0].set.candidates.len(),
                    matches!(s.method(), Method::Exact),
                    lb.unwrap_or(f64::NAN),
                );
            }
            println!("  worst={worst:.2?}");
        }
    }
}
