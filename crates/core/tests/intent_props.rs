//! Invariants of the intent belief and the coordinator under random trajectories.

use coplan_core::intent::{
    CoordParams, Coordinator, IntentBelief, IntentParams, Policy, Task, TaskKind,
};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn belief_is_a_distribution_over_remaining_tasks(
        tasks in prop::collection::vec((0.0..12.0f64, 0.0..6.0f64, any::<bool>()), 1..8),
        walk in prop::collection::vec((-0.05..0.05f64, -0.05..0.05f64, 0usize..10), 1..300),
        gamma in 0.001..1.0f64,
    ) {
        let pos: Vec<[f64; 2]> = tasks.iter().map(|t| [t.0, t.1]).collect();
        let kinds: Vec<Task> = tasks.iter().map(|t| Task {
            pos: [t.0, t.1],
            kind: if t.2 { TaskKind::Cooperative } else { TaskKind::Independent },
        }).collect();
        let params = IntentParams { gamma, ..IntentParams::default() };
        let mut b = IntentBelief::new(&pos, params);
        let mut c = Coordinator::new(&kinds, Policy::Proposed, CoordParams::default());
        let mut completed = vec![false; pos.len()];
        let mut x = [6.0, 3.0];
        for (dx, dy, k) in walk {
            x = [x[0] + dx, x[1] + dy];
            if k < pos.len() && k % 3 == 0 {
                completed[k] = true; // tasks finish along the way
            }
            b.update(x, 0.01, &completed);
            let p = b.probabilities();
            let remaining = completed.iter().filter(|&&d| !d).count();
            for (i, &q) in p.iter().enumerate() {
                prop_assert!(q >= 0.0 && q.is_finite());
                if completed[i] { prop_assert_eq!(q, 0.0); }
            }
            let s: f64 = p.iter().sum();
            if remaining > 0 {
                prop_assert!((s - 1.0).abs() < 1e-9, "sum {}", s);
            } else {
                prop_assert_eq!(s, 0.0);
            }
            let (target, _) = c.step([1.0, 1.0], x, &b, &completed, 0.01);
            match target {
                Some(t) => prop_assert!(!completed[t], "never targets a finished task"),
                None => prop_assert_eq!(remaining, 0),
            }
        }
    }
}
