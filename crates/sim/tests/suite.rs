//! The mode-2 suite: 4 layouts × 3 behaviours × 2 operators, both policies.
//!
//! Checks what the paper's simulation study claims, on our own models, whatever the numbers:
//! every episode ends, the proposed policy finishes faster on average than the non-cooperative
//! baseline, and top-1 intent accuracy is well above the uniform 1/3.

use coplan_core::intent::Policy;
use coplan_sim::{run_episode, Episode, EpisodeResult, Layout, Pattern};

fn layouts() -> Vec<Layout> {
    coplan_sim::example_layouts()
}

fn suite(policy: Policy) -> Vec<(String, Pattern, u8, EpisodeResult)> {
    let mut out = Vec::new();
    for layout in layouts() {
        for pattern in [Pattern::RationalA, Pattern::RationalB, Pattern::Ambiguous] {
            for op in [1u8, 2] {
                let seed = 1000 + op as u64;
                let ep = Episode::new(&layout, pattern, op, policy, seed).expect("episode");
                out.push((layout.name.clone(), pattern, op, run_episode(&ep, None)));
            }
        }
    }
    out
}

fn mean(xs: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = xs.collect();
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn proposed_beats_noncooperative_and_reads_intent() {
    let prop = suite(Policy::Proposed);
    let base = suite(Policy::NonCooperative);
    assert_eq!(prop.len(), 24);
    for (name, pattern, op, r) in prop.iter().chain(&base) {
        assert!(!r.timed_out, "{name} {pattern:?} op{op} timed out");
        assert_eq!(r.completions.len(), 3);
        println!(
            "{name:12} {:11} op{op} time {:6.2} dist {:6.2} human {:6.2} p {:.3} top1 {:.3}",
            pattern.name(),
            r.completion_time,
            r.total_distance,
            r.human_distance,
            r.intent.avg_true_prob,
            r.intent.top1
        );
    }
    let tp = mean(prop.iter().map(|x| x.3.completion_time));
    let tb = mean(base.iter().map(|x| x.3.completion_time));
    let top1 = mean(prop.iter().map(|x| x.3.intent.top1));
    let pt = mean(prop.iter().map(|x| x.3.intent.avg_true_prob));
    println!("time proposed {tp:.2} vs noncoop {tb:.2}; top-1 {top1:.3}, p(true) {pt:.3}");
    assert!(tp < tb, "proposed {tp} vs noncoop {tb}");
    assert!(top1 > 0.5, "top-1 {top1}");
}
