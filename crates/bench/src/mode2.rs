//! The mode-2 benchmark: every layout × human behaviour × operator × policy, seeded, with the
//! paper's two tables and its comparison figure (task progress and expected remaining travel
//! distance over time).

use std::path::Path;

use coplan_core::intent::{Policy, TaskKind};
use coplan_sim::{run_episode, Episode, Layout, Pattern, StepRecord};
use serde::{Deserialize, Serialize};

use crate::stats::{mean, mean_se, par_map};
use crate::BenchError;

/// Seconds between samples of the time series.
pub const SAMPLE_DT: f64 = 0.5;

/// Reads every `*.json` layout in `dir`, sorted by file name.
pub fn load_layouts(dir: &Path) -> Result<Vec<Layout>, BenchError> {
    let files = crate::json_files(dir)?;
    let mut out = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f)
            .map_err(|e| BenchError::Io(format!("{}: {e}", f.display())))?;
        let mut l = Layout::from_json(&text)
            .map_err(|e| BenchError::Input(format!("{}: {e}", f.display())))?;
        if l.name.is_empty() {
            l.name = f
                .file_stem()
                .map(|s| s.to_string_lossy().to_string())
                .unwrap_or_default();
        }
        out.push(l);
    }
    if out.is_empty() {
        return Err(BenchError::Input(format!(
            "{}: no layout files",
            dir.display()
        )));
    }
    Ok(out)
}

/// One episode's results.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Run {
    /// Layout name.
    pub layout: String,
    /// Human pattern.
    pub human: String,
    /// Operator profile.
    pub operator: u8,
    /// `proposed` or `noncoop`.
    pub policy: String,
    /// Seed.
    pub seed: u64,
    /// Completion time, s.
    pub time: f64,
    /// Whether the time limit was hit.
    pub timed_out: bool,
    /// Robot + human distance, m.
    pub total_distance: f64,
    /// Human distance, m.
    pub human_distance: f64,
    /// Average belief in the true target.
    pub avg_true_prob: f64,
    /// Top-1 accuracy.
    pub top1: f64,
    /// Tasks done by the robot alone.
    pub robot_tasks: usize,
    /// Share of tasks done, every [`SAMPLE_DT`] from 0.
    pub progress: Vec<f64>,
    /// Expected remaining travel distance (shortest paths), every [`SAMPLE_DT`] from 0.
    pub remaining: Vec<f64>,
}

/// Policy name.
pub fn policy_name(p: Policy) -> &'static str {
    match p {
        Policy::Proposed => "proposed",
        Policy::NonCooperative => "noncoop",
    }
}

/// Runs one episode and samples its time series.
///
/// The expected remaining travel distance at a sample is the sum over unfinished tasks of the
/// shortest-path distance that still has to be covered for it: for an independent task the
/// nearer agent's distance, for a cooperative one the farther agent's (both must get there).
pub fn run_one(
    layout: &Layout,
    pattern: Pattern,
    op: u8,
    policy: Policy,
    seed: u64,
) -> Result<Run, BenchError> {
    let ep = Episode::new(layout, pattern, op, policy, seed)
        .map_err(|e| BenchError::Input(format!("layout {}: {e}", layout.name)))?;
    let tasks = layout.core_tasks();
    let every = (SAMPLE_DT / coplan_sim::DT).round() as usize;
    let mut progress = Vec::new();
    let mut remaining = Vec::new();
    let mut k = 0usize;
    let planner = ep.planner().clone();
    let mut sample = |s: &StepRecord| {
        if k % every == 0 {
            let done = s.completed.iter().filter(|&&c| c).count();
            progress.push(done as f64 / tasks.len() as f64);
            let mut rem = 0.0;
            for (i, t) in tasks.iter().enumerate() {
                if s.completed[i] {
                    continue;
                }
                let dr = planner.distance(s.robot, t.pos);
                let dh = planner.distance(s.human, t.pos);
                rem += match t.kind {
                    TaskKind::Independent => dr.min(dh),
                    TaskKind::Cooperative => dr.max(dh),
                };
            }
            remaining.push(rem);
        }
        k += 1;
    };
    let r = run_episode(&ep, Some(&mut sample));
    progress.push(1.0_f64.min(r.completions.len() as f64 / tasks.len() as f64));
    remaining.push(if r.timed_out {
        *remaining.last().unwrap_or(&0.0)
    } else {
        0.0
    });
    Ok(Run {
        layout: layout.name.clone(),
        human: pattern.name().into(),
        operator: op,
        policy: policy_name(policy).into(),
        seed,
        time: r.completion_time,
        timed_out: r.timed_out,
        total_distance: r.total_distance,
        human_distance: r.human_distance,
        avg_true_prob: r.intent.avg_true_prob,
        top1: r.intent.top1,
        robot_tasks: r
            .completions
            .iter()
            .filter(|c| c.by == coplan_sim::Doer::Robot)
            .count(),
        progress,
        remaining,
    })
}

/// The suite: layouts × 3 patterns × 2 operators × both policies × `repeat` seeds.
pub fn run_all(
    layouts: &[Layout],
    repeat: usize,
    jobs: usize,
    tick: impl Fn() + Sync,
) -> Result<Vec<Run>, BenchError> {
    let mut work = Vec::new();
    for (li, _) in layouts.iter().enumerate() {
        for pattern in [Pattern::RationalA, Pattern::RationalB, Pattern::Ambiguous] {
            for op in [1u8, 2] {
                for r in 0..repeat.max(1) {
                    for policy in [Policy::Proposed, Policy::NonCooperative] {
                        // The same seed for both policies: the same human.
                        work.push((li, pattern, op, policy, 1000 + op as u64 + 100 * r as u64));
                    }
                }
            }
        }
    }
    par_map(
        &work,
        jobs,
        |&(li, p, op, pol, seed)| run_one(&layouts[li], p, op, pol, seed),
        tick,
    )
    .into_iter()
    .collect()
}

fn pm(xs: &[f64], scale: f64, unit: &str) -> String {
    let (m, se) = mean_se(xs);
    format!("{:.2}{unit} ± {:.2}{unit}", m * scale, se * scale)
}

/// Table 1: time and distances per policy, with the relative change of proposed.
pub fn table1(runs: &[Run]) -> String {
    let col = |p: &str, f: fn(&Run) -> f64| -> Vec<f64> {
        runs.iter().filter(|r| r.policy == p).map(f).collect()
    };
    let mut s = String::from(
        "| method | runs | time (s) | total distance (m) | human distance (m) |\n| --- | --- | --- | --- | --- |\n",
    );
    for (p, name) in [("proposed", "Proposed"), ("noncoop", "Non-cooperative")] {
        s.push_str(&format!(
            "| {name} | {} | {} | {} | {} |\n",
            col(p, |r| r.time).len(),
            pm(&col(p, |r| r.time), 1.0, ""),
            pm(&col(p, |r| r.total_distance), 1.0, ""),
            pm(&col(p, |r| r.human_distance), 1.0, "")
        ));
    }
    let change = |f: fn(&Run) -> f64| {
        let a = mean(&col("proposed", f));
        let b = mean(&col("noncoop", f));
        format!("{:+.1} %", 100.0 * (a - b) / b)
    };
    s.push_str(&format!(
        "| change (proposed vs non-cooperative) | | {} | {} | {} |\n",
        change(|r| r.time),
        change(|r| r.total_distance),
        change(|r| r.human_distance)
    ));
    s
}

/// Table 2: intent recognition of the proposed runs, rational / ambiguous / overall.
pub fn table2(runs: &[Run]) -> String {
    let sel = |f: &dyn Fn(&Run) -> bool, g: fn(&Run) -> f64| -> Vec<f64> {
        runs.iter()
            .filter(|r| r.policy == "proposed" && f(r))
            .map(g)
            .collect()
    };
    let rational = |r: &Run| r.human != "ambiguous";
    let ambiguous = |r: &Run| r.human == "ambiguous";
    let all = |_: &Run| true;
    let mut s =
        String::from("| metric | rational | ambiguous | overall |\n| --- | --- | --- | --- |\n");
    for (name, g) in [
        (
            "average true-target probability",
            (|r: &Run| r.avg_true_prob) as fn(&Run) -> f64,
        ),
        ("top-1 accuracy", |r: &Run| r.top1),
    ] {
        s.push_str(&format!(
            "| {name} | {} | {} | {} |\n",
            pm(&sel(&rational, g), 100.0, " %"),
            pm(&sel(&ambiguous, g), 100.0, " %"),
            pm(&sel(&all, g), 100.0, " %")
        ));
    }
    s
}

/// Mean time series: sample times, task progress, expected remaining distance.
pub type Series = (Vec<f64>, Vec<f64>, Vec<f64>);

/// The mean time series of a policy.
pub fn mean_series(runs: &[Run], policy: &str) -> Series {
    let rs: Vec<&Run> = runs.iter().filter(|r| r.policy == policy).collect();
    let len = rs.iter().map(|r| r.progress.len()).max().unwrap_or(0);
    let at = |v: &Vec<f64>, i: usize| *v.get(i).or(v.last()).unwrap_or(&0.0);
    let t: Vec<f64> = (0..len).map(|i| i as f64 * SAMPLE_DT).collect();
    let p: Vec<f64> = (0..len)
        .map(|i| mean(&rs.iter().map(|r| at(&r.progress, i)).collect::<Vec<_>>()))
        .collect();
    let d: Vec<f64> = (0..len)
        .map(|i| mean(&rs.iter().map(|r| at(&r.remaining, i)).collect::<Vec<_>>()))
        .collect();
    (t, p, d)
}
