//! Round trips of the mode-2 files: a layout written as JSON reads back unchanged, and a
//! trajectory written by `trajectory::to_csv` parses back to the same samples.

use coplan_core::random::SplitMix64;
use coplan_sim::trajectory::{self, Sample};
use coplan_sim::Layout;
use proptest::prelude::*;

fn layouts() -> Vec<Layout> {
    coplan_sim::example_layouts()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn layout_json_round_trips(k in 0usize..4, seed in 0u64..u64::MAX) {
        let mut rng = SplitMix64::new(seed);
        let all = layouts();
        let mut layout = all[k % all.len()].clone();
        // Move the tasks and starts around inside the arena (away from its walls).
        let (lo, hi) = (layout.arena.min, layout.arena.max);
        for t in layout.tasks.iter_mut() {
            t.pos = [rng.range(lo[0] + 0.5, hi[0] - 0.5), rng.range(lo[1] + 0.5, hi[1] - 0.5)];
        }
        layout.obstacles.clear();
        layout.r_commit = rng.range(0.5, 2.0);
        let text = serde_json::to_string(&layout).expect("a layout serialises");
        let back = Layout::from_json(&text).expect("a written layout reads back");
        prop_assert_eq!(back, layout);
    }

    #[test]
    fn trajectory_csv_round_trips(k in 0usize..4, n in 0usize..40, seed in 0u64..u64::MAX) {
        let mut rng = SplitMix64::new(seed);
        let all = layouts();
        let layout = &all[k % all.len()];
        let mut t = rng.range(-5.0, 5.0);
        let samples: Vec<Sample> = (0..n)
            .map(|_| {
                t += rng.range(1e-3, 0.5);
                Sample {
                    t,
                    pos: [rng.range(-1.0, 13.0), rng.range(-1.0, 7.0)],
                    completed: layout.tasks.iter().map(|_| rng.unit() < 0.3).collect(),
                }
            })
            .collect();
        let text = trajectory::to_csv(&samples, layout);
        let back = trajectory::parse(&text, layout).expect("a written trajectory parses");
        prop_assert_eq!(back, samples);
    }
}
