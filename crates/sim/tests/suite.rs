//! The mode-2 suite: 4 layouts × 3 behaviours × 2 operators, every policy.
//!
//! Checks what holds on our own models, whatever the numbers: every episode ends; the
//! look-ahead finishes faster on average than both the non-cooperative baseline and the paper's
//! rules; the literal intent belief stays within 5 points of the paper's Table 2 (71.9 %
//! true-target probability, 84.0 % top-1) or above. (The paper's rules are *not* asserted to
//! beat the baseline: on this suite they do not; see docs/results.md.)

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
fn every_policy_finishes_the_lookahead_is_quickest_and_the_belief_reads_intent() {
    let prop = suite(Policy::Proposed);
    let base = suite(Policy::NonCooperative);
    let look = suite(Policy::Lookahead);
    assert_eq!(prop.len(), 24);
    for (name, pattern, op, r) in prop.iter().chain(&base).chain(&look) {
        assert!(!r.timed_out, "{name} {pattern:?} op{op} timed out");
        assert_eq!(r.completions.len(), 3);
    }
    let time =
        |s: &[(String, Pattern, u8, EpisodeResult)]| mean(s.iter().map(|x| x.3.completion_time));
    let (tp, tb, tl) = (time(&prop), time(&base), time(&look));
    let top1 = mean(prop.iter().map(|x| x.3.intent.top1));
    let pt = mean(prop.iter().map(|x| x.3.intent.avg_true_prob));
    println!("time lookahead {tl:.2}, proposed {tp:.2}, noncoop {tb:.2}; top-1 {top1:.3}, p(true) {pt:.3}");
    assert!(
        tl < tb && tl < tp,
        "lookahead {tl} vs noncoop {tb}, proposed {tp}"
    );
    assert!(pt >= 0.719 - 0.05, "true-target probability {pt}");
    assert!(top1 >= 0.840 - 0.05, "top-1 {top1}");
}
