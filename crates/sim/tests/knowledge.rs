//! The posterior over the human's behaviour (`coplan_core::knowledge`) in the simulated world:
//! it is reported every step and at the end, and it tells a human who walks on to tasks the
//! robot finished from one who learns of every completion at once. Layouts from a seed that is
//! neither the development nor the reporting set of docs/mode2-seeds.md.

// A failed unwrap here is the test's failure report, with its location.
#![allow(clippy::unwrap_used)]

use coplan_core::intent::Policy;
use coplan_core::knowledge::{HYPOTHESES, NAMES};
use coplan_sim::layout::{random_suite, Starts};
use coplan_sim::{run_episode, Episode, HumanModel, Pattern};

/// The robot starts next to the human's first task (`near`; the human's plan: the nearest
/// independent task first) and finishes it while the human is 4 m away; the human's next task
/// (`far`) lies off to the side.
const RACE: &str = r#"{
  "name": "race",
  "arena": {"min": [0, 0], "max": [12, 10]},
  "tasks": [
    {"id": "near", "kind": "independent", "pos": [6.0, 3.0]},
    {"id": "far", "kind": "independent", "pos": [11.0, 9.0]},
    {"id": "meet", "kind": "cooperative", "pos": [1.0, 8.0]}
  ],
  "robot_start": [6.5, 3.5],
  "human_start": [11.5, 3.0]
}"#;

/// The posterior mass on the hypotheses that do not learn of a completion at once (sight,
/// unreactive), 2 s after the robot finished the human's first task, for a simulated `model`
/// (the baseline robot: the nearest task), averaged over seeds and both operators.
fn unaware_mass(model: HumanModel) -> f64 {
    let sight = NAMES.iter().position(|n| *n == "sight").unwrap();
    let unreactive = NAMES.iter().position(|n| *n == "unreactive").unwrap();
    let layout = coplan_sim::Layout::from_json(RACE).unwrap();
    let (mut sum, mut n) = (0.0, 0);
    for op in [1, 2] {
        for seed in 0..4 {
            let ep = Episode::new(
                &layout,
                Pattern::RationalA,
                op,
                Policy::NonCooperative,
                seed,
            )
            .unwrap()
            .with_human_model(model);
            let mut trace = Vec::new();
            let mut rec = |s: &coplan_sim::StepRecord| trace.push(s.clone());
            let r = run_episode(&ep, Some(&mut rec));
            let first = r.completions.first().unwrap();
            assert_eq!((first.task, first.by), (0, coplan_sim::Doer::Robot));
            let s = trace.iter().find(|s| s.t >= first.time + 2.0).unwrap();
            assert_eq!(s.knowledge.len(), HYPOTHESES);
            assert!((s.knowledge.iter().sum::<f64>() - 1.0).abs() < 1e-9);
            sum += s.knowledge[sight] + s.knowledge[unreactive];
            n += 1;
        }
    }
    sum / n as f64
}

#[test]
fn a_human_who_walks_on_to_finished_tasks_is_told_from_one_who_knows() {
    // The omniscient human turns to its next task; the one who does not react walks on.
    let knows = unaware_mass(HumanModel::OMNISCIENT);
    let walks_on = unaware_mass(HumanModel::UNREACTIVE);
    assert!(knows < 0.3, "omniscient: {knows}");
    assert!(walks_on > 0.7, "unreactive: {walks_on}");
}

#[test]
fn every_step_records_the_posterior_and_a_fixed_order_keeps_none() {
    let layout = random_suite(11, 1, Starts::Apart).remove(0);
    let ep = Episode::new(&layout, Pattern::RationalA, 1, Policy::Lookahead, 1).unwrap();
    let mut lens = Vec::new();
    let mut rec = |s: &coplan_sim::StepRecord| lens.push(s.knowledge.len());
    run_episode(&ep, Some(&mut rec));
    assert!(lens.iter().all(|&l| l == HYPOTHESES));
    let fixed = ep.with_robot_order(vec![0, 1, 2]).unwrap();
    assert!(run_episode(&fixed, None).knowledge.is_empty());
}
