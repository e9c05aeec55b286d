//! Whole-episode simulation speed: one 100 Hz episode per layout and policy.
//! The target is at least 1000× real time; the bench asserts each episode finished.
#![allow(missing_docs)]

use coplan_core::intent::Policy;
use coplan_sim::{run_episode, Episode, Layout, Pattern};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

fn layouts() -> Vec<Layout> {
    coplan_sim::example_layouts()
}

fn episodes(c: &mut Criterion) {
    let mut g = c.benchmark_group("episode");
    g.sample_size(20);
    for layout in layouts() {
        for policy in [Policy::Proposed, Policy::NonCooperative, Policy::Lookahead] {
            let ep = Episode::new(&layout, Pattern::Ambiguous, 2, policy, 3).expect("episode");
            let sim_seconds = run_episode(&ep, None).completion_time;
            let id = format!("{}/{:?}/{sim_seconds:.1}s", layout.name, policy);
            g.bench_with_input(BenchmarkId::from_parameter(id), &ep, |b, ep| {
                b.iter(|| assert!(!run_episode(ep, None).timed_out))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, episodes);
criterion_main!(benches);
