//! The robot asking the simulated human (beyond the paper, `coplan_core::escalate`): the human
//! answers with the task it really does next, the answer moves the belief there, a rational
//! human on the shipped layouts is rarely asked, and an episode without asking is unchanged.

// A failed unwrap here is the test's failure report, with its location.
#![allow(clippy::unwrap_used)]

use coplan_core::escalate::{EscalationParams, Reply};
use coplan_core::intent::Policy;
use coplan_sim::{example_layouts, run_episode, Asking, Episode, Pattern};

fn cheap() -> Asking {
    Asking {
        rule: EscalationParams {
            question_cost: 0.0,
            response_delay: 0.5,
            min_dwell: 0.2,
            ..EscalationParams::default()
        },
        ..Asking::default()
    }
}

#[test]
fn the_answer_is_the_humans_real_next_task_and_the_belief_follows_it() {
    let mut asked = 0;
    for layout in example_layouts() {
        for seed in 0..5 {
            let ep = Episode::new(&layout, Pattern::Ambiguous, 1, Policy::Proposed, seed)
                .unwrap()
                .with_asking(cheap())
                .unwrap();
            let mut steps = Vec::new();
            let mut rec = |s: &coplan_sim::StepRecord| steps.push(s.clone());
            let r = run_episode(&ep, Some(&mut rec));
            for q in &r.questions {
                asked += 1;
                let Some(Reply::Taking(said)) = q.reply else {
                    panic!("{q:?}")
                };
                // The next task the human completes after the question is the one it named.
                let next = r
                    .completions
                    .iter()
                    .find(|c| c.by.human() && c.time > q.t)
                    .map(|c| c.task);
                assert_eq!(next, Some(said), "{}: seed {seed}: {q:?}", layout.name);
                // Once the answer is in, the belief's most likely task is the one named.
                let after = q.t + cheap().rule.response_delay + 0.05;
                let s = steps.iter().find(|s| s.t >= after).unwrap();
                let top = (0..s.belief.len())
                    .max_by(|&a, &b| s.belief[a].total_cmp(&s.belief[b]))
                    .unwrap();
                assert_eq!(top, said, "{}: seed {seed}: {:?}", layout.name, s.belief);
            }
            assert!(r.questions.len() <= 2, "{}", r.questions.len());
        }
    }
    assert!(asked > 0, "a free question is asked at least once");
}

#[test]
fn without_asking_or_at_a_prohibitive_price_nothing_changes() {
    for layout in example_layouts() {
        let plain = Episode::new(&layout, Pattern::Ambiguous, 2, Policy::Lookahead, 3).unwrap();
        let never = plain
            .clone()
            .with_asking(Asking {
                rule: EscalationParams {
                    question_cost: 1e6,
                    ..EscalationParams::default()
                },
                ..Asking::default()
            })
            .unwrap();
        let (a, b) = (run_episode(&plain, None), run_episode(&never, None));
        assert_eq!(a.completion_time, b.completion_time, "{}", layout.name);
        assert_eq!(a.intent, b.intent);
        assert!(b.questions.is_empty());
    }
    // Out-of-range settings are refused, naming the field.
    let l = &example_layouts()[0];
    let ep = Episode::new(l, Pattern::RationalA, 1, Policy::Proposed, 0).unwrap();
    let bad = ep.clone().with_asking(Asking {
        wrong: 1.5,
        ..Asking::default()
    });
    assert!(bad.unwrap_err().to_string().contains("asking.wrong"));
    let bad = ep.with_asking(Asking {
        rule: EscalationParams {
            tau: 0.0,
            ..EscalationParams::default()
        },
        ..Asking::default()
    });
    assert!(bad.unwrap_err().to_string().contains("asking.tau"));
}

#[test]
fn a_wrong_answer_is_followed_by_the_motion_cues_in_the_end() {
    // The human always names another task: the belief goes there, then the motion cues bring
    // it back before the human completes its real task.
    let mut checked = 0;
    for layout in example_layouts() {
        for seed in 0..5 {
            let ep = Episode::new(&layout, Pattern::Ambiguous, 1, Policy::Proposed, seed)
                .unwrap()
                .with_asking(Asking {
                    wrong: 1.0,
                    ..cheap()
                })
                .unwrap();
            let mut steps = Vec::new();
            let mut rec = |s: &coplan_sim::StepRecord| steps.push(s.clone());
            let r = run_episode(&ep, Some(&mut rec));
            for q in &r.questions {
                let Some(done) = r.completions.iter().find(|c| c.by.human() && c.time > q.t) else {
                    continue;
                };
                let Some(Reply::Taking(said)) = q.reply else {
                    continue;
                };
                if said == done.task {
                    continue;
                }
                checked += 1;
                let s = steps.iter().rev().find(|s| s.t < done.time - 0.05).unwrap();
                let top = (0..s.belief.len())
                    .max_by(|&a, &b| s.belief[a].total_cmp(&s.belief[b]))
                    .unwrap();
                assert_eq!(
                    top, done.task,
                    "{}: seed {seed}: {:?}",
                    layout.name, s.belief
                );
            }
        }
    }
    assert!(checked > 0);
}
