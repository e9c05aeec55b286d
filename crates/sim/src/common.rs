//! What the one-human world (`lib`) and the team world (`team`) share: the fixed step, the
//! robot's default limits and the paper's intent-recognition metric. Its own module so that
//! neither world imports the other for them.

use crate::motion::Limits;

/// The fixed step, seconds (100 Hz).
pub const DT: f64 = 0.01;

/// The robot's (UAV's) default limits: 1.0 m/s, 1.0 m/s².
pub const ROBOT_LIMITS: Limits = Limits {
    speed: 1.0,
    accel: 1.0,
};

/// The intent-recognition metrics of the paper: over the steps that have a true target (the
/// next task the human completes), the average belief in it and how often it was the argmax.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct IntentMetrics {
    /// Average probability of the true target.
    pub avg_true_prob: f64,
    /// Share of steps whose most likely task is the true target.
    pub top1: f64,
    /// Steps counted.
    pub steps: usize,
}

/// The paper's intent metrics of one human over an episode: `argmax[k]` and
/// `beliefs[k * n..(k + 1) * n]` are the belief's most likely task and the belief after step k;
/// `human_done` the tasks the human took part in, in order of completion time. The true target
/// at a step is the next task the human completes; steps after its last one are not counted.
pub fn intent_metrics(
    argmax: &[Option<usize>],
    beliefs: &[f64],
    n: usize,
    human_done: &[(usize, f64)],
) -> IntentMetrics {
    let (mut sum_p, mut hits, mut counted) = (0.0, 0usize, 0usize);
    let mut next = 0usize;
    for (k, am) in argmax.iter().enumerate() {
        let tk = (k + 1) as f64 * DT;
        while next < human_done.len() && human_done[next].1 < tk - 1e-9 {
            next += 1;
        }
        let Some(&(truth, _)) = human_done.get(next) else {
            break;
        };
        sum_p += beliefs[k * n + truth];
        hits += usize::from(*am == Some(truth));
        counted += 1;
    }
    if counted > 0 {
        IntentMetrics {
            avg_true_prob: sum_p / counted as f64,
            top1: hits as f64 / counted as f64,
            steps: counted,
        }
    } else {
        IntentMetrics::default()
    }
}
