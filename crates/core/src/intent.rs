//! Mode 2: the human-intent belief and coordination-aware task selection.
//!
//! This is the paper's section "Real-time Intent-Aware Collaboration". The robot keeps a belief
//! p_t over which remaining task the human is heading for, from two geometric cues: the distance
//! d to each task and the alignment c between the human's heading and the direction to the task.
//! Evidence is p̃(i) = exp(−α·d + β·c); the belief is smoothed as
//! p_t ∝ (1 − γ)·p_{t−1} + γ·p̃_t. On it, the [`Coordinator`] applies the paper's rules: switch
//! targets only when confident and not committed, join the human on a cooperative task, and take
//! complementary work when the human heads for an independent one.
//!
//! Everything here is allocation-free per step: buffers are sized once, for the task list.
//!
//! The paper leaves γ and ε open. Our defaults, chosen for a 100 Hz update:
//! - γ = 0.02: a smoothing time constant of 1/γ = 50 steps (0.5 s), long enough to average out
//!   the step-to-step jitter of a finite-difference heading at 100 Hz, short enough to follow a
//!   human who changes their mind within a second;
//! - ε = 0.05 m/s on the finite-difference speed ‖x_t − x_{t−1}‖/Δt: a person standing still
//!   (tracking noise of a few millimetres per step) gives no heading cue, a person walking
//!   (≥ 0.3 m/s) always does. The direction to a task uses max(‖x_i − x_t‖, 1 mm) as the paper
//!   uses max(·, ε), so a human standing on a task gets a neutral cue for it.

use crate::scene::Point;
use serde::{Deserialize, Serialize};

/// Whether one agent can finish a task alone.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TaskKind {
    /// Completable by either agent alone.
    Independent,
    /// Needs both agents at the task at once.
    Cooperative,
}

/// A task: where it is and what kind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Task {
    /// Location, metres.
    pub pos: Point,
    /// Independent or cooperative.
    pub kind: TaskKind,
}

/// Parameters of the intent belief.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntentParams {
    /// α > 0: distance sensitivity (1/m), default 0.3 (the paper's value).
    pub alpha: f64,
    /// β ≥ 0: heading influence, default 1.0 (the paper's value).
    pub beta: f64,
    /// γ ∈ (0, 1]: smoothing rate per update, default 0.02 (see the module docs).
    pub gamma: f64,
    /// ε: speed below which the heading cue is neutral, m/s, default 0.05.
    pub epsilon: f64,
}

impl Default for IntentParams {
    fn default() -> Self {
        IntentParams {
            alpha: 0.3,
            beta: 1.0,
            gamma: 0.02,
            epsilon: 0.05,
        }
    }
}

impl IntentParams {
    /// Checks the domains: α > 0, β ≥ 0, 0 < γ ≤ 1, ε ≥ 0, all finite. Returns the name of the
    /// first parameter out of range.
    pub fn validate(&self) -> Result<(), &'static str> {
        let ok = |v: f64| v.is_finite();
        if !ok(self.alpha) || self.alpha <= 0.0 {
            return Err("alpha");
        }
        if !ok(self.beta) || self.beta < 0.0 {
            return Err("beta");
        }
        if !ok(self.gamma) || self.gamma <= 0.0 || self.gamma > 1.0 {
            return Err("gamma");
        }
        if !ok(self.epsilon) || self.epsilon < 0.0 {
            return Err("epsilon");
        }
        Ok(())
    }
}

/// Distance under which the direction to a task is taken as undefined (metres).
const DIR_EPS: f64 = 1e-3;

/// The belief over which remaining task the human is heading for.
#[derive(Debug, Clone)]
pub struct IntentBelief {
    params: IntentParams,
    tasks: Vec<Point>,
    p: Vec<f64>,
    evidence: Vec<f64>,
    prev: Option<Point>,
}

impl IntentBelief {
    /// A uniform belief over `tasks` (positions).
    pub fn new(tasks: &[Point], params: IntentParams) -> Self {
        let n = tasks.len();
        IntentBelief {
            params,
            tasks: tasks.to_vec(),
            p: vec![if n == 0 { 0.0 } else { 1.0 / n as f64 }; n],
            evidence: vec![0.0; n],
            prev: None,
        }
    }

    /// The parameters.
    pub fn params(&self) -> IntentParams {
        self.params
    }

    /// The current belief, one entry per task (0 for completed tasks).
    pub fn probabilities(&self) -> &[f64] {
        &self.p
    }

    /// The most likely task and its probability, `None` when every task is done. Ties go to
    /// the lower index.
    pub fn most_likely(&self) -> Option<(usize, f64)> {
        let mut best: Option<(usize, f64)> = None;
        for (i, &q) in self.p.iter().enumerate() {
            if q > 0.0 && best.is_none_or(|(_, b)| q > b) {
                best = Some((i, q));
            }
        }
        best
    }

    /// One update from the human's position `x` after `dt` seconds, with `completed[i]` true
    /// for finished tasks. The order is: (1) mask finished tasks and renormalise the previous
    /// belief over the remaining ones, (2) normalise the evidence over the remaining tasks,
    /// (3) mix, which is again a distribution. The first update (no previous position) has a
    /// neutral heading cue.
    pub fn update(&mut self, x: Point, dt: f64, completed: &[bool]) {
        let IntentParams {
            alpha,
            beta,
            gamma,
            epsilon,
        } = self.params;
        // (1) Mask and renormalise the previous belief.
        let mut mass = 0.0;
        for (i, q) in self.p.iter_mut().enumerate() {
            if completed.get(i).copied().unwrap_or(false) {
                *q = 0.0;
            }
            mass += *q;
        }
        let remaining = (0..self.p.len())
            .filter(|&i| !completed.get(i).copied().unwrap_or(false))
            .count();
        if remaining == 0 {
            self.prev = Some(x);
            return;
        }
        if mass > 0.0 {
            for q in self.p.iter_mut() {
                *q /= mass;
            }
        } else {
            // Every remaining task had zero mass (only after an all-done state): restart uniform.
            for (i, q) in self.p.iter_mut().enumerate() {
                if !completed.get(i).copied().unwrap_or(false) {
                    *q = 1.0 / remaining as f64;
                }
            }
        }
        // Heading from the finite difference, if the human moves fast enough.
        let heading = match self.prev {
            Some(prev) if dt > 0.0 => {
                let v = [x[0] - prev[0], x[1] - prev[1]];
                let norm = (v[0] * v[0] + v[1] * v[1]).sqrt();
                (norm / dt >= epsilon && norm > 0.0).then(|| [v[0] / norm, v[1] / norm])
            }
            _ => None,
        };
        self.prev = Some(x);
        // (2) Evidence, normalised over the remaining tasks. Exponents are shifted by their
        // maximum before exp() so that distant tasks never underflow everything to zero.
        let mut top = f64::NEG_INFINITY;
        for (i, t) in self.tasks.iter().enumerate() {
            if completed.get(i).copied().unwrap_or(false) {
                self.evidence[i] = f64::NEG_INFINITY;
                continue;
            }
            let u = [t[0] - x[0], t[1] - x[1]];
            let d = (u[0] * u[0] + u[1] * u[1]).sqrt();
            let c = match heading {
                Some(h) => (h[0] * u[0] + h[1] * u[1]) / d.max(DIR_EPS),
                None => 0.0,
            };
            let e = -alpha * d + beta * c;
            self.evidence[i] = e;
            top = top.max(e);
        }
        let mut z = 0.0;
        for e in self.evidence.iter_mut() {
            *e = if e.is_finite() { (*e - top).exp() } else { 0.0 };
            z += *e;
        }
        // (3) Mix.
        for (q, e) in self.p.iter_mut().zip(&self.evidence) {
            *q = (1.0 - gamma) * *q + gamma * e / z;
        }
    }
}

/// Parameters of the coordinator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoordParams {
    /// τ_intent: confidence needed to switch targets, default 0.5.
    pub tau: f64,
    /// r_commit: within this distance of its (uncompleted) target the robot does not switch,
    /// metres; the paper uses 1.5 m, and 1.0 m in its denser real-world layout.
    pub r_commit: f64,
    /// How long the robot waits at a cooperative task for the human before re-evaluating,
    /// seconds, default 5.
    pub wait_timeout: f64,
    /// Distance at which the robot counts as arrived at a task (it starts its wait), metres.
    pub arrive_radius: f64,
}

impl Default for CoordParams {
    fn default() -> Self {
        CoordParams {
            tau: 0.5,
            r_commit: 1.5,
            wait_timeout: 5.0,
            arrive_radius: 0.5,
        }
    }
}

/// Which task-selection policy the robot runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Policy {
    /// The paper's coordination-aware selection on the intent belief (`proposed`).
    #[serde(rename = "proposed")]
    Proposed,
    /// The baseline: the nearest uncompleted task, no intent model (`noncoop`).
    #[serde(rename = "noncoop")]
    NonCooperative,
}

impl Policy {
    /// Every policy's name, as the command line and the APIs spell it.
    pub const NAMES: &'static [&'static str] = &["proposed", "noncoop"];

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Policy::Proposed => "proposed",
            Policy::NonCooperative => "noncoop",
        }
    }
}

impl std::str::FromStr for Policy {
    type Err = crate::error::UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "proposed" => Ok(Policy::Proposed),
            "noncoop" => Ok(Policy::NonCooperative),
            _ => Err(crate::error::UnknownName {
                what: "policy",
                given: s.to_string(),
                expected: Self::NAMES,
            }),
        }
    }
}

/// The robot's task choice, kept across steps.
#[derive(Debug, Clone)]
pub struct Coordinator {
    params: CoordParams,
    policy: Policy,
    tasks: Vec<Task>,
    target: Option<usize>,
    /// Seconds spent waiting at the current (cooperative) target.
    waited: f64,
    /// A cooperative task whose wait timed out: not chosen again while other tasks remain,
    /// until the human is committed to it (within r_commit). Without this rule the robot
    /// oscillates: the timeout sends it away, and a belief still near τ from the distance cue
    /// alone calls it straight back to wait again.
    given_up: Option<usize>,
}

/// Why the coordinator chose what it chose (for traces, the APIs and tests).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reason {
    /// Every task is done.
    Done,
    /// Kept the current target (confidence below τ, or committed, or waiting).
    Keep,
    /// No target yet and no confident intent: the nearest remaining task.
    Nearest,
    /// Joined the human on a cooperative task.
    JoinCooperative,
    /// Took complementary independent work.
    Complement,
    /// The human's most likely task was independent and no other independent task remained.
    Follow,
    /// The wait at a cooperative task timed out.
    WaitTimeout,
}

impl Reason {
    /// Its name (as serialised).
    pub fn name(self) -> &'static str {
        match self {
            Reason::Done => "done",
            Reason::Keep => "keep",
            Reason::Nearest => "nearest",
            Reason::JoinCooperative => "join_cooperative",
            Reason::Complement => "complement",
            Reason::Follow => "follow",
            Reason::WaitTimeout => "wait_timeout",
        }
    }
}

impl Coordinator {
    /// A coordinator for `tasks`.
    pub fn new(tasks: &[Task], policy: Policy, params: CoordParams) -> Self {
        Coordinator {
            params,
            policy,
            tasks: tasks.to_vec(),
            target: None,
            waited: 0.0,
            given_up: None,
        }
    }

    /// The current target.
    pub fn target(&self) -> Option<usize> {
        self.target
    }

    /// The parameters.
    pub fn params(&self) -> CoordParams {
        self.params
    }

    /// The nearest remaining task to `from` satisfying `keep`, ties to the lower index.
    fn nearest(
        &self,
        from: Point,
        completed: &[bool],
        keep: impl Fn(usize, &Task) -> bool,
    ) -> Option<usize> {
        let mut best: Option<(usize, f64)> = None;
        for (i, t) in self.tasks.iter().enumerate() {
            if completed[i] || !keep(i, t) {
                continue;
            }
            let d = crate::scene::distance(from, t.pos);
            if best.is_none_or(|(_, b)| d < b) {
                best = Some((i, d));
            }
        }
        best.map(|(i, _)| i)
    }

    /// One decision: the robot at `robot`, the human at `human`, the belief `belief` (the
    /// baseline ignores both), tasks done in `completed`, `dt` seconds since the last call.
    /// Returns the target and why.
    pub fn step(
        &mut self,
        robot: Point,
        human: Point,
        belief: &IntentBelief,
        completed: &[bool],
        dt: f64,
    ) -> (Option<usize>, Reason) {
        if let Some(t) = self.target {
            if completed[t] {
                self.target = None;
                self.waited = 0.0;
            }
        }
        if let Some(g) = self.given_up {
            let remaining = completed.iter().filter(|&&c| !c).count();
            let human_there =
                crate::scene::distance(human, self.tasks[g].pos) <= self.params.r_commit;
            if completed[g] || remaining == 1 || human_there {
                self.given_up = None;
            }
        }
        if completed.iter().all(|&c| c) {
            self.target = None;
            return (None, Reason::Done);
        }
        // Waiting at a cooperative target: count, and re-evaluate after the timeout.
        let mut timed_out = false;
        if let Some(t) = self.target {
            let arrived =
                crate::scene::distance(robot, self.tasks[t].pos) <= self.params.arrive_radius;
            if self.tasks[t].kind == TaskKind::Cooperative && arrived {
                self.waited += dt;
                if self.waited >= self.params.wait_timeout {
                    timed_out = true;
                }
            } else {
                self.waited = 0.0;
            }
        }
        if timed_out {
            let current = self.target.expect("timed out on a target");
            self.given_up = Some(current);
            self.waited = 0.0;
            let other = self.nearest(robot, completed, |i, _| i != current);
            return match other {
                Some(o) => {
                    self.target = Some(o);
                    (self.target, Reason::WaitTimeout)
                }
                // Only the cooperative task is left: keep waiting for the human.
                None => (self.target, Reason::Keep),
            };
        }
        match self.policy {
            Policy::NonCooperative => {
                if self.target.is_none() {
                    let given_up = self.given_up;
                    let pick = self
                        .nearest(robot, completed, |i, _| Some(i) != given_up)
                        .or_else(|| self.nearest(robot, completed, |_, _| true));
                    self.target = pick;
                    return (self.target, Reason::Nearest);
                }
                (self.target, Reason::Keep)
            }
            Policy::Proposed => self.step_proposed(robot, belief, completed),
        }
    }

    fn step_proposed(
        &mut self,
        robot: Point,
        belief: &IntentBelief,
        completed: &[bool],
    ) -> (Option<usize>, Reason) {
        let committed = self.target.is_some_and(|t| {
            !completed[t]
                && crate::scene::distance(robot, self.tasks[t].pos) <= self.params.r_commit
        });
        let likely = belief.most_likely();
        if let Some((g, rho)) = likely {
            if rho >= self.params.tau && !committed && self.given_up != Some(g) {
                if self.tasks[g].kind == TaskKind::Cooperative {
                    let reason = if self.target == Some(g) {
                        Reason::Keep
                    } else {
                        Reason::JoinCooperative
                    };
                    self.target = Some(g);
                    return (self.target, reason);
                }
                let given_up = self.given_up;
                let other = self.nearest(robot, completed, |i, t| {
                    i != g && t.kind == TaskKind::Independent && Some(i) != given_up
                });
                let (pick, reason) = match other {
                    Some(o) => (o, Reason::Complement),
                    None => (g, Reason::Follow),
                };
                let reason = if self.target == Some(pick) {
                    Reason::Keep
                } else {
                    reason
                };
                self.target = Some(pick);
                return (self.target, reason);
            }
        }
        if self.target.is_none() {
            let given_up = self.given_up;
            self.target = self
                .nearest(robot, completed, |i, _| Some(i) != given_up)
                .or_else(|| self.nearest(robot, completed, |_, _| true));
            return (self.target, Reason::Nearest);
        }
        (self.target, Reason::Keep)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(gamma: f64) -> IntentParams {
        IntentParams {
            gamma,
            ..IntentParams::default()
        }
    }

    #[test]
    fn first_update_matches_hand_computation() {
        // Tasks at distance 1 and 3 from the human; first step: neutral heading.
        let mut b = IntentBelief::new(&[[1.0, 0.0], [-3.0, 0.0]], params(0.5));
        b.update([0.0, 0.0], 0.01, &[false, false]);
        let e1 = (-0.3f64).exp();
        let e2 = (-0.9f64).exp();
        let want = 0.5 * 0.5 + 0.5 * e1 / (e1 + e2);
        assert!((b.probabilities()[0] - want).abs() < 1e-12);
        assert!((b.probabilities()[1] - (1.0 - want)).abs() < 1e-12);
    }

    #[test]
    fn heading_cue_counts_when_moving() {
        let mut b = IntentBelief::new(&[[1.0, 0.0], [-1.0, 0.0]], params(1.0));
        b.update([0.0, 0.0], 0.01, &[false, false]);
        assert!(
            (b.probabilities()[0] - 0.5).abs() < 1e-12,
            "symmetric, no heading"
        );
        // Moves 1 cm towards task 0 in 0.01 s (1 m/s).
        b.update([0.01, 0.0], 0.01, &[false, false]);
        let d0: f64 = 0.99;
        let d1: f64 = 1.01;
        let e0 = (-0.3 * d0 + 1.0).exp();
        let e1 = (-0.3 * d1 - 1.0).exp();
        assert!((b.probabilities()[0] - e0 / (e0 + e1)).abs() < 1e-12);
    }

    #[test]
    fn heading_cue_off_below_epsilon() {
        let mut b = IntentBelief::new(&[[1.0, 0.0], [-1.0, 0.0]], params(1.0));
        b.update([0.0, 0.0], 0.01, &[false, false]);
        // 0.1 mm in 0.01 s = 0.01 m/s < ε = 0.05 m/s: neutral.
        b.update([0.0001, 0.0], 0.01, &[false, false]);
        let e0 = (-0.3f64 * 0.9999).exp();
        let e1 = (-0.3f64 * 1.0001).exp();
        assert!((b.probabilities()[0] - e0 / (e0 + e1)).abs() < 1e-12);
    }

    #[test]
    fn completed_tasks_are_masked_and_the_rest_renormalised() {
        let mut b = IntentBelief::new(&[[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]], params(0.1));
        b.update([0.0, 0.0], 0.01, &[false, false, false]);
        let before = b.probabilities().to_vec();
        b.update([0.0, 0.0], 0.01, &[false, true, false]);
        let p = b.probabilities();
        assert_eq!(p[1], 0.0);
        assert!((p[0] + p[2] - 1.0).abs() < 1e-12);
        // Symmetric evidence: the masked previous belief (renormalised) mixes with 1/2 each.
        let prev0 = before[0] / (before[0] + before[2]);
        assert!((p[0] - (0.9 * prev0 + 0.1 * 0.5)).abs() < 1e-12);
    }

    fn tasks() -> Vec<Task> {
        vec![
            Task {
                pos: [2.0, 0.0],
                kind: TaskKind::Independent,
            },
            Task {
                pos: [-2.0, 0.0],
                kind: TaskKind::Independent,
            },
            Task {
                pos: [0.0, 4.0],
                kind: TaskKind::Cooperative,
            },
        ]
    }

    fn belief_on(task: usize, p: f64) -> IntentBelief {
        let t = tasks();
        let pos: Vec<Point> = t.iter().map(|t| t.pos).collect();
        let mut b = IntentBelief::new(&pos, params(1.0));
        // Force a belief by hand for the gating tests.
        for (i, q) in b.p.iter_mut().enumerate() {
            *q = if i == task { p } else { (1.0 - p) / 2.0 };
        }
        b
    }

    #[test]
    fn no_switch_below_tau() {
        let mut c = Coordinator::new(&tasks(), Policy::Proposed, CoordParams::default());
        let none = [false; 3];
        let (t, r) = c.step([0.5, 0.0], [20.0, 20.0], &belief_on(2, 0.4), &none, 0.01);
        assert_eq!((t, r), (Some(0), Reason::Nearest));
        let (t, r) = c.step([0.5, 0.0], [20.0, 20.0], &belief_on(2, 0.45), &none, 0.01);
        assert_eq!((t, r), (Some(0), Reason::Keep));
    }

    #[test]
    fn joins_cooperative_and_complements_independent() {
        let none = [false; 3];
        let mut c = Coordinator::new(&tasks(), Policy::Proposed, CoordParams::default());
        let (t, r) = c.step([0.0, -3.0], [20.0, 20.0], &belief_on(2, 0.8), &none, 0.01);
        assert_eq!((t, r), (Some(2), Reason::JoinCooperative));
        let mut c = Coordinator::new(&tasks(), Policy::Proposed, CoordParams::default());
        let (t, r) = c.step([0.0, -3.0], [20.0, 20.0], &belief_on(0, 0.8), &none, 0.01);
        assert_eq!((t, r), (Some(1), Reason::Complement));
        // Only one independent task left and the human heads for it: follow.
        let mut c = Coordinator::new(&tasks(), Policy::Proposed, CoordParams::default());
        let (t, r) = c.step(
            [0.0, -3.0],
            [20.0, 20.0],
            &belief_on(0, 0.8),
            &[false, true, false],
            0.01,
        );
        assert_eq!((t, r), (Some(0), Reason::Follow));
    }

    #[test]
    fn no_switch_while_committed() {
        let none = [false; 3];
        let mut c = Coordinator::new(&tasks(), Policy::Proposed, CoordParams::default());
        c.step([1.0, 0.0], [20.0, 20.0], &belief_on(0, 0.3), &none, 0.01);
        assert_eq!(c.target(), Some(0));
        // 1 m from task 0 (< r_commit): a confident cooperative intent does not pull it away.
        let (t, r) = c.step([1.0, 0.0], [20.0, 20.0], &belief_on(2, 0.9), &none, 0.01);
        assert_eq!((t, r), (Some(0), Reason::Keep));
        // Far away (> r_commit) it does.
        let (t, _) = c.step([1.0, 3.0], [20.0, 20.0], &belief_on(2, 0.9), &none, 0.01);
        assert_eq!(t, Some(2));
    }

    #[test]
    fn wait_times_out_at_a_cooperative_task() {
        let none = [false; 3];
        let mut c = Coordinator::new(&tasks(), Policy::Proposed, CoordParams::default());
        c.step([0.0, 4.0], [20.0, 20.0], &belief_on(2, 0.9), &none, 0.01);
        assert_eq!(c.target(), Some(2));
        let mut steps = 0;
        loop {
            let (t, r) = c.step([0.0, 4.0], [20.0, 20.0], &belief_on(2, 0.3), &none, 0.01);
            steps += 1;
            if r == Reason::WaitTimeout {
                assert_ne!(t, Some(2));
                break;
            }
            assert!(steps < 1000, "the wait must end");
        }
        // 5 s at 100 Hz.
        assert!((499..=501).contains(&steps), "{steps}");
    }

    #[test]
    fn baseline_takes_the_nearest_task() {
        let none = [false; 3];
        let mut c = Coordinator::new(&tasks(), Policy::NonCooperative, CoordParams::default());
        let (t, _) = c.step([-1.5, 0.5], [20.0, 20.0], &belief_on(0, 0.9), &none, 0.01);
        assert_eq!(t, Some(1));
        let (t, _) = c.step(
            [-1.5, 0.5],
            [20.0, 20.0],
            &belief_on(0, 0.9),
            &[false, true, false],
            0.01,
        );
        assert_eq!(t, Some(0));
    }
}
