//! The coplan simulator: a robot (UAV) and a human-driven agent (UGV) sharing tasks in a 2D
//! world stepped at a fixed 100 Hz, for the paper's mode-2 experiments ("Real-time Intent-Aware
//! Collaboration" and its simulation study).
//!
//! Each step: the human model picks its goal and moves; the robot's intent belief is updated from
//! the human's position and the task status; the coordinator (the paper's proposed policy or the
//! non-cooperative baseline) picks the robot's target and the robot moves; then tasks whose
//! completion condition held long enough are finished and recorded.
//!
//! ```
//! use coplan_sim::{run_episode, Episode, Layout, Pattern};
//! use coplan_core::intent::Policy;
//!
//! let layout = Layout::from_json(r#"{"tasks": [
//!   {"id": "a", "kind": "independent", "pos": [3, 3]},
//!   {"id": "b", "kind": "independent", "pos": [9, 3]},
//!   {"id": "c", "kind": "cooperative", "pos": [6, 5]}]}"#).unwrap();
//! let ep = Episode::new(&layout, Pattern::RationalA, 1, Policy::Proposed, 7).unwrap();
//! let result = run_episode(&ep, None);
//! assert!(!result.timed_out);
//! assert_eq!(result.completions.len(), 3);
//! ```

pub mod human;
pub mod layout;
pub mod motion;

use coplan_core::intent::{
    CoordParams, Coordinator, IntentBelief, IntentParams, Policy, Reason, TaskKind,
};
use coplan_core::scene::Point;
use thiserror::Error;

pub use human::{operator, Human, Operator, Pattern};
pub use layout::Layout;
pub use motion::{Agent, Limits, Planner};

/// The fixed step, seconds (100 Hz).
pub const DT: f64 = 0.01;

/// The robot's (UAV's) default limits: 1.0 m/s, 1.0 m/s².
pub const ROBOT_LIMITS: Limits = Limits {
    speed: 1.0,
    accel: 1.0,
};

/// Errors of the simulator.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// The layout JSON is malformed or a field has the wrong type.
    #[error("{}{message}", if path.is_empty() || path == "." || path == "?" { String::new() } else { format!("at `{path}`: ") })]
    Parse {
        /// Field path.
        path: String,
        /// Parser message.
        message: String,
    },
    /// A field has a value outside its domain.
    #[error("`{field}`: {reason}")]
    Invalid {
        /// The field.
        field: String,
        /// Why.
        reason: String,
    },
    /// An operator profile that does not exist.
    #[error("operator {0} does not exist; use 1 or 2")]
    UnknownOperator(u8),
    /// A task that an agent cannot reach around the obstacles.
    #[error("task `{task}` cannot be reached from the {agent}'s start around the obstacles")]
    Unreachable {
        /// The task id.
        task: String,
        /// `robot` or `human`.
        agent: &'static str,
    },
    /// The obstacle grid could not be built.
    #[error("planning grid: {0}")]
    Grid(#[from] coplan_core::PlanError),
    /// Intent parameters out of range.
    #[error("intent parameter `{0}` is out of range")]
    Intent(&'static str),
}

/// Everything that defines one episode.
#[derive(Debug, Clone)]
pub struct Episode {
    /// The layout.
    pub layout: Layout,
    /// The human's pattern.
    pub pattern: Pattern,
    /// The operator profile.
    pub operator: Operator,
    /// The operator's number (1 or 2), for reports.
    pub operator_id: u8,
    /// The robot's policy.
    pub policy: Policy,
    /// The seed of the human model.
    pub seed: u64,
    /// Intent-belief parameters.
    pub intent: IntentParams,
    /// The robot's limits.
    pub robot: Limits,
    planner: Planner,
}

impl Episode {
    /// An episode with default intent parameters and robot limits. Checks that every task is
    /// reachable from both starts.
    pub fn new(
        layout: &Layout,
        pattern: Pattern,
        operator_id: u8,
        policy: Policy,
        seed: u64,
    ) -> Result<Episode, SimError> {
        let op = operator(operator_id).ok_or(SimError::UnknownOperator(operator_id))?;
        let planner = Planner::new(layout)?;
        for t in &layout.tasks {
            for (agent, from) in [("robot", layout.robot_start), ("human", layout.human_start)] {
                if planner.path(from, t.pos).is_none() {
                    return Err(SimError::Unreachable {
                        task: t.id.clone(),
                        agent,
                    });
                }
            }
        }
        Ok(Episode {
            layout: layout.clone(),
            pattern,
            operator: op,
            operator_id,
            policy,
            seed,
            intent: IntentParams::default(),
            robot: ROBOT_LIMITS,
            planner,
        })
    }

    /// Replaces the intent parameters (validated).
    pub fn with_intent(mut self, intent: IntentParams) -> Result<Episode, SimError> {
        intent.validate().map_err(SimError::Intent)?;
        self.intent = intent;
        Ok(self)
    }

    /// The planner on this layout's obstacles.
    pub fn planner(&self) -> &Planner {
        &self.planner
    }
}

/// Who finished a task.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Doer {
    /// The robot alone.
    Robot,
    /// The human alone.
    Human,
    /// Both (a cooperative task, or both dwelling on an independent one).
    Both,
}

impl Doer {
    /// `robot`, `human` or `both`.
    pub fn name(self) -> &'static str {
        match self {
            Doer::Robot => "robot",
            Doer::Human => "human",
            Doer::Both => "both",
        }
    }

    /// Whether the human took part.
    pub fn human(self) -> bool {
        !matches!(self, Doer::Robot)
    }
}

/// A finished task.
#[derive(Debug, Clone, PartialEq)]
pub struct Completion {
    /// Task index.
    pub task: usize,
    /// Time, seconds.
    pub time: f64,
    /// Who did it.
    pub by: Doer,
}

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

/// One simulated step, as recorded in a trace.
#[derive(Debug, Clone, PartialEq)]
pub struct StepRecord {
    /// Time, seconds.
    pub t: f64,
    /// Robot position.
    pub robot: Point,
    /// Human position.
    pub human: Point,
    /// The robot's target task.
    pub robot_target: Option<usize>,
    /// Why the coordinator chose it.
    pub reason: Reason,
    /// The human's current goal.
    pub human_goal: Option<usize>,
    /// The belief over tasks.
    pub belief: Vec<f64>,
    /// Which tasks are done.
    pub completed: Vec<bool>,
}

/// The outcome of an episode.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeResult {
    /// Time of the last completion (or the time limit), seconds.
    pub completion_time: f64,
    /// Whether the time limit was reached first.
    pub timed_out: bool,
    /// Robot plus human distance, metres.
    pub total_distance: f64,
    /// Robot distance, metres.
    pub robot_distance: f64,
    /// Human distance, metres.
    pub human_distance: f64,
    /// Finished tasks in order.
    pub completions: Vec<Completion>,
    /// Intent recognition.
    pub intent: IntentMetrics,
    /// Steps simulated.
    pub steps: usize,
}

/// Runs one episode; `trace` receives every step.
pub fn run_episode(ep: &Episode, mut trace: Option<&mut dyn FnMut(&StepRecord)>) -> EpisodeResult {
    let layout = &ep.layout;
    let tasks = layout.core_tasks();
    let n = tasks.len();
    let positions: Vec<Point> = tasks.iter().map(|t| t.pos).collect();
    let mut belief = IntentBelief::new(&positions, ep.intent);
    let mut coord = Coordinator::new(
        &tasks,
        ep.policy,
        CoordParams {
            r_commit: layout.r_commit,
            wait_timeout: layout.wait_timeout,
            arrive_radius: layout.completion_radius,
            ..CoordParams::default()
        },
    );
    let mut human = Human::new(&tasks, layout.human_start, ep.pattern, ep.operator, ep.seed);
    let mut h_agent = Agent::new(layout.human_start, ep.operator.limits);
    let mut r_agent = Agent::new(layout.robot_start, ep.robot);
    let mut completed = vec![false; n];
    let mut dwell_r = vec![0.0f64; n];
    let mut dwell_h = vec![0.0f64; n];
    let mut completions = Vec::new();
    let mut h_goal_planned: Option<Option<usize>> = None;
    let mut r_goal_planned: Option<Option<usize>> = None;
    // Per step: the argmax and the belief, to score once the true targets are known.
    let max_steps = (layout.time_limit / DT).ceil() as usize;
    let mut argmax: Vec<Option<usize>> = Vec::with_capacity(max_steps.min(1 << 20));
    let mut beliefs: Vec<f64> = Vec::with_capacity((max_steps * n).min(1 << 24));
    let radius = layout.completion_radius;
    let mut step = 0usize;
    let mut t = 0.0;
    let mut timed_out = false;
    loop {
        // Human.
        let (goal, noise) =
            human.decide(t, DT, h_agent.pos, &completed, layout.wait_timeout, radius);
        if h_goal_planned != Some(goal) {
            match goal.and_then(|g| ep.planner.path(h_agent.pos, tasks[g].pos)) {
                Some(p) => h_agent.set_path(p),
                None => h_agent.clear_path(),
            }
            h_goal_planned = Some(goal);
        }
        h_agent.step(DT, noise);
        // Belief and robot.
        belief.update(h_agent.pos, DT, &completed);
        let (target, reason) = coord.step(r_agent.pos, h_agent.pos, &belief, &completed, DT);
        if r_goal_planned != Some(target) {
            match target.and_then(|g| ep.planner.path(r_agent.pos, tasks[g].pos)) {
                Some(p) => r_agent.set_path(p),
                None => r_agent.clear_path(),
            }
            r_goal_planned = Some(target);
        }
        r_agent.step(DT, 0.0);
        t = (step + 1) as f64 * DT;
        // Tasks.
        for i in 0..n {
            if completed[i] {
                continue;
            }
            let r_in = dist(r_agent.pos, tasks[i].pos) <= radius;
            let h_in = dist(h_agent.pos, tasks[i].pos) <= radius;
            dwell_r[i] = if r_in { dwell_r[i] + DT } else { 0.0 };
            dwell_h[i] = if h_in { dwell_h[i] + DT } else { 0.0 };
            let done = match tasks[i].kind {
                TaskKind::Independent => {
                    let r = dwell_r[i] >= layout.dwell;
                    let h = dwell_h[i] >= layout.dwell;
                    match (r, h) {
                        (true, true) => Some(Doer::Both),
                        (true, false) => Some(Doer::Robot),
                        (false, true) => Some(Doer::Human),
                        _ => None,
                    }
                }
                TaskKind::Cooperative => {
                    (dwell_r[i].min(dwell_h[i]) >= layout.dwell && r_in && h_in)
                        .then_some(Doer::Both)
                }
            };
            if let Some(by) = done {
                completed[i] = true;
                completions.push(Completion {
                    task: i,
                    time: t,
                    by,
                });
            }
        }
        argmax.push(belief.most_likely().map(|(i, _)| i));
        beliefs.extend_from_slice(belief.probabilities());
        if let Some(f) = trace.as_mut() {
            f(&StepRecord {
                t,
                robot: r_agent.pos,
                human: h_agent.pos,
                robot_target: target,
                reason,
                human_goal: human.goal(),
                belief: belief.probabilities().to_vec(),
                completed: completed.clone(),
            });
        }
        step += 1;
        if completed.iter().all(|&c| c) {
            break;
        }
        if step >= max_steps {
            timed_out = true;
            break;
        }
    }
    // Intent metrics: the true target at a step is the next task the human completes.
    let human_done: Vec<(usize, f64)> = completions
        .iter()
        .filter(|c| c.by.human())
        .map(|c| (c.task, c.time))
        .collect();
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
    let intent = if counted > 0 {
        IntentMetrics {
            avg_true_prob: sum_p / counted as f64,
            top1: hits as f64 / counted as f64,
            steps: counted,
        }
    } else {
        IntentMetrics::default()
    };
    EpisodeResult {
        completion_time: completions.last().map_or(t, |c| c.time).max(if timed_out {
            t
        } else {
            0.0
        }),
        timed_out,
        total_distance: r_agent.distance + h_agent.distance,
        robot_distance: r_agent.distance,
        human_distance: h_agent.distance,
        completions,
        intent,
        steps: step,
    }
}

fn dist(a: Point, b: Point) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}
