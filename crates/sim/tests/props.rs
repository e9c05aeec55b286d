//! Every episode ends: all tasks done, or the time limit reached and reported.

use coplan_core::intent::Policy;
use coplan_sim::{run_episode, Episode, Layout, Pattern};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 60, ..ProptestConfig::default() })]

    #[test]
    fn episodes_always_end(
        tasks in prop::collection::vec((0.5..11.5f64, 0.5..5.5f64), 2..5),
        coop in 0usize..5,
        pattern in 0usize..3,
        op in 1u8..=2,
        proposed in any::<bool>(),
        seed in any::<u64>(),
        limit in 5.0..60.0f64,
    ) {
        let specs: Vec<String> = tasks.iter().enumerate().map(|(i, (x, y))| {
            let kind = if i == coop % tasks.len() { "cooperative" } else { "independent" };
            format!(r#"{{"id": "t{i}", "kind": "{kind}", "pos": [{x}, {y}]}}"#)
        }).collect();
        let text = format!(r#"{{"tasks": [{}], "time_limit": {limit}}}"#, specs.join(","));
        let layout = Layout::from_json(&text).expect("valid");
        let pattern = [Pattern::RationalA, Pattern::RationalB, Pattern::Ambiguous][pattern];
        let policy = if proposed { Policy::Proposed } else { Policy::NonCooperative };
        let ep = Episode::new(&layout, pattern, op, policy, seed).expect("episode");
        let r = run_episode(&ep, None);
        if r.timed_out {
            prop_assert!(r.completions.len() < tasks.len());
            prop_assert!(r.completion_time >= limit - 0.011);
        } else {
            prop_assert_eq!(r.completions.len(), tasks.len());
            prop_assert!(r.completion_time <= limit + 0.011);
        }
        prop_assert!(r.steps as f64 * 0.01 <= limit + 0.011);
        prop_assert!((0.0..=1.0).contains(&r.intent.top1));
    }
}
