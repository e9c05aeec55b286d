//! Mode 2: the human-intent belief and coordination-aware task selection.
//!
//! This is the paper's section "Real-time Intent-Aware Collaboration". The robot keeps a belief
//! p_t over which remaining task the human is heading for, from two geometric cues: the distance
//! d to each task and the alignment c between the human's heading and the direction to the task.
//! Evidence is p̃(i) = exp(−α·d + β·c); the belief is smoothed as
//! p_t ∝ (1 − γ)·p_{t−1} + γ·p̃_t, literally (the raw score mixed, then normalised:
//! [`Evidence::Raw`], the default); [`Evidence::Normalised`] normalises p̃ over the remaining
//! tasks before mixing, our earlier reading. On the belief, the [`Coordinator`] applies the
//! paper's rules: switch targets only when confident and not committed, join the human on a
//! cooperative task, and take complementary work when the human heads for an independent one.
//! Beyond the paper, [`Policy::Lookahead`] picks the robot's task by the expected time to finish
//! everything, and [`Coordinator::fixed`] follows a given order (the hindsight ceiling of the
//! benchmark tries every one).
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

use crate::error::ParamError;
use crate::knowledge::{Knowledge, KnowledgeParams, KnowledgePosterior, HYPOTHESES, MODELS};
use crate::scene::Point;
pub use crate::task::{Task, TaskKind};
use serde::{Deserialize, Serialize};

/// How the evidence enters the belief.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Evidence {
    /// The paper's formula as written: p_t ∝ (1 − γ)·p_{t−1} + γ·exp(−αd + βc).
    #[default]
    Raw,
    /// The evidence normalised over the remaining tasks first, then mixed (our earlier
    /// reading): the evidence's weight does not depend on how far all tasks are.
    Normalised,
}

impl Evidence {
    /// Every mode's name.
    pub const NAMES: &'static [&'static str] = &["raw", "normalised"];

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Evidence::Raw => "raw",
            Evidence::Normalised => "normalised",
        }
    }
}

impl std::str::FromStr for Evidence {
    type Err = crate::error::UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "raw" => Ok(Evidence::Raw),
            "normalised" | "normalized" => Ok(Evidence::Normalised),
            _ => Err(crate::error::UnknownName {
                what: "evidence mode",
                given: s.to_string(),
                expected: Self::NAMES,
            }),
        }
    }
}

/// The mode-2 parameters a user sets, as every front end names them (`coplan sim` and
/// `coplan intent` flags, `POST /api/sims` fields, the ROS planner's parameters, `coplan bench
/// mode2`): the belief's α, β, γ, ε and evidence mode, and the coordinator's τ_intent.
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
    /// How the evidence is mixed in, default [`Evidence::Raw`] (the paper's formula).
    pub evidence: Evidence,
    /// τ_intent ∈ [0, 1]: the coordinator's confidence needed to switch targets, default 0.5
    /// (the paper's value; it becomes [`CoordParams::tau`]). The belief itself does not use it.
    pub tau_intent: f64,
}

impl IntentParams {
    /// Every parameter's name, in the order of the fields.
    pub const NAMES: [&'static str; 6] = [
        "alpha",
        "beta",
        "gamma",
        "epsilon",
        "evidence",
        "tau_intent",
    ];
}

impl Default for IntentParams {
    fn default() -> Self {
        IntentParams {
            alpha: 0.3,
            beta: 1.0,
            gamma: 0.02,
            epsilon: 0.05,
            evidence: Evidence::Raw,
            tau_intent: CoordParams::default().tau,
        }
    }
}

impl IntentParams {
    /// Checks the domains: α > 0, β ≥ 0, 0 < γ ≤ 1, ε ≥ 0, 0 ≤ τ_intent ≤ 1, all finite; the
    /// error names the first parameter out of range.
    pub fn validate(&self) -> Result<(), ParamError> {
        let fin = |v: f64| v.is_finite();
        let checks = [
            (
                "alpha",
                self.alpha,
                fin(self.alpha) && self.alpha > 0.0,
                "a finite number > 0",
            ),
            (
                "beta",
                self.beta,
                fin(self.beta) && self.beta >= 0.0,
                "a finite number ≥ 0",
            ),
            (
                "gamma",
                self.gamma,
                fin(self.gamma) && self.gamma > 0.0 && self.gamma <= 1.0,
                "a number in (0, 1]",
            ),
            (
                "epsilon",
                self.epsilon,
                fin(self.epsilon) && self.epsilon >= 0.0,
                "a finite number ≥ 0",
            ),
            (
                "tau_intent",
                self.tau_intent,
                (0.0..=1.0).contains(&self.tau_intent),
                "a number in [0, 1]",
            ),
        ];
        match checks.into_iter().find(|c| !c.2) {
            Some((name, value, _, expected)) => Err(ParamError {
                name,
                value,
                expected,
            }),
            None => Ok(()),
        }
    }
}

/// How much closer (metres of path) the human must have come to a cooperative task during a
/// wait window for the look-ahead to keep waiting there (the team coordinator's too, with the
/// nearest human).
pub const LOOKAHEAD_APPROACH: f64 = 0.5;

/// Hypotheses of the behaviour posterior below this probability are left out of the
/// look-ahead's expectation (they change it by less than 1 %).
const HYPOTHESIS_MIN: f64 = 0.01;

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
    /// Log-likelihood added to each task's evidence by an answer (0 without one), fading with
    /// the time constant `hold` (see [`IntentBelief::observe`]).
    bias: Vec<f64>,
    hold: f64,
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
            bias: vec![0.0; n],
            hold: f64::INFINITY,
        }
    }

    /// An explicit observation of the human's target (the answer to a mode-2 question, beyond
    /// the paper): `log_weight` (ln of a likelihood ratio; negative for "not that one") for
    /// task `i`, applied to the belief at once and kept in the evidence exp(−αd + βc + bias)
    /// of later updates, fading with time constant `hold` seconds. It is evidence, not an
    /// override: motion that keeps pointing elsewhere wins as the weight fades.
    pub fn observe(&mut self, i: usize, log_weight: f64, hold: f64) {
        if i >= self.p.len() || !log_weight.is_finite() {
            return;
        }
        self.bias[i] += log_weight;
        self.hold = hold.max(1e-6);
        self.p[i] *= log_weight.exp();
        let z: f64 = self.p.iter().sum();
        if z > 0.0 {
            for q in self.p.iter_mut() {
                *q /= z;
            }
        }
    }

    /// The parameters.
    pub fn params(&self) -> IntentParams {
        self.params
    }

    /// Changes the parameters (checked by [`IntentParams::validate`]; a refused set leaves
    /// them as they were), keeping the belief: later updates use the new ones. For a node
    /// whose parameters are set while it runs.
    pub fn set_params(&mut self, params: IntentParams) -> Result<(), ParamError> {
        params.validate()?;
        self.params = params;
        Ok(())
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
    /// belief over the remaining ones; then with [`Evidence::Raw`] (2) mix the raw evidence
    /// exp(−αd + βc) with the previous belief and (3) normalise, the paper's formula; with
    /// [`Evidence::Normalised`] (2) normalise the evidence over the remaining tasks and (3) mix,
    /// which is again a distribution. The first update (no previous position) has a neutral
    /// heading cue.
    pub fn update(&mut self, x: Point, dt: f64, completed: &[bool]) {
        let IntentParams {
            alpha,
            beta,
            gamma,
            epsilon,
            evidence,
            tau_intent: _,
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
        // (2) Evidence per remaining task (its exponent first).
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
            let e = -alpha * d + beta * c + self.bias[i];
            self.evidence[i] = e;
            top = top.max(e);
        }
        if self.hold.is_finite() && dt > 0.0 {
            let fade = (-dt / self.hold).exp();
            for b in self.bias.iter_mut() {
                *b *= fade;
            }
        }
        match evidence {
            Evidence::Raw => {
                // p ∝ (1 − γ)·p + γ·exp(e), then normalised.
                let mut z = 0.0;
                for (q, e) in self.p.iter_mut().zip(&self.evidence) {
                    let raw = if e.is_finite() { e.exp() } else { 0.0 };
                    *q = (1.0 - gamma) * *q + gamma * raw;
                    z += *q;
                }
                if z > 0.0 {
                    for q in self.p.iter_mut() {
                        *q /= z;
                    }
                }
            }
            Evidence::Normalised => {
                // Exponents shifted by their maximum before exp() so that distant tasks never
                // underflow everything to zero.
                let mut z = 0.0;
                for e in self.evidence.iter_mut() {
                    *e = if e.is_finite() { (*e - top).exp() } else { 0.0 };
                    z += *e;
                }
                for (q, e) in self.p.iter_mut().zip(&self.evidence) {
                    *q = (1.0 - gamma) * *q + gamma * e / z;
                }
            }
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
    /// Beyond the paper: the task that minimises the expected time to finish everything, under
    /// the belief, by path distances ([`crate::lookahead`]) (`lookahead`).
    #[serde(rename = "lookahead")]
    Lookahead,
}

impl Policy {
    /// Every policy's name, as the command line and the APIs spell it.
    pub const NAMES: &'static [&'static str] = &["proposed", "noncoop", "lookahead"];

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Policy::Proposed => "proposed",
            Policy::NonCooperative => "noncoop",
            Policy::Lookahead => "lookahead",
        }
    }
}

impl std::str::FromStr for Policy {
    type Err = crate::error::UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "proposed" => Ok(Policy::Proposed),
            "noncoop" => Ok(Policy::NonCooperative),
            "lookahead" => Ok(Policy::Lookahead),
            _ => Err(crate::error::UnknownName {
                what: "policy",
                given: s.to_string(),
                expected: Self::NAMES,
            }),
        }
    }
}

/// Parameters of the look-ahead policy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LookaheadParams {
    /// The robot's cruise speed, m/s (default 1.0, the simulator's UAV).
    pub robot_speed: f64,
    /// The robot's acceleration, m/s² (default 1.0, the simulator's UAV): each leg of the
    /// look-ahead's schedule costs speed / acceleration more than at cruise speed (starting and
    /// stopping at rest); infinite: legs at cruise speed throughout (before issue 38).
    pub robot_accel: f64,
    /// The human's speed before any is observed, m/s (default 0.7).
    pub human_speed: f64,
    /// Smallest human speed the estimate may fall to, m/s (default 0.2: a human standing still
    /// is about to move, not gone).
    pub min_human_speed: f64,
    /// Smoothing rate of the human-speed estimate per update (default 0.01: about 1 s at
    /// 100 Hz).
    pub speed_gamma: f64,
    /// Time both agents stay at a task to complete it, seconds (default 1.0).
    pub dwell: f64,
    /// A better task must save at least this much expected time to switch to it, seconds
    /// (default 0.5): stability against a flickering belief.
    pub switch_margin: f64,
    /// The posterior over what the human knows and how it behaves ([`crate::knowledge`]) that
    /// the look-ahead plans against, with its parameters; `None`: the look-ahead assumes the
    /// omniscient human (before issue 38). Default: on, with the default parameters.
    pub knowledge: Option<KnowledgeParams>,
}

impl Default for LookaheadParams {
    fn default() -> Self {
        LookaheadParams {
            robot_speed: 1.0,
            robot_accel: 1.0,
            human_speed: 0.7,
            min_human_speed: 0.2,
            speed_gamma: 0.01,
            dwell: 1.0,
            switch_margin: 0.5,
            knowledge: Some(KnowledgeParams::default()),
        }
    }
}

/// The robot's task choice, kept across steps.
pub struct Coordinator {
    params: CoordParams,
    policy: Policy,
    tasks: Vec<Task>,
    target: Option<usize>,
    /// Seconds spent waiting at the current (cooperative) target.
    waited: f64,
    /// The cooperative task whose wait just timed out: not chosen again until the robot has
    /// reached another task or it is done (the baseline), or until the belief says the human
    /// heads for it (the paper's rules, which re-evaluate the belief after a time-out).
    given_up: Option<usize>,
    /// A fixed task order (the benchmark's hindsight ceiling): the first uncompleted task, with
    /// no time-out at a cooperative one.
    order: Option<Vec<usize>>,
    /// Travel distances for the look-ahead.
    dist: Box<dyn crate::lookahead::Distances + Send + Sync>,
    look: LookaheadParams,
    /// The human's estimated speed and last position, for the look-ahead.
    human_speed: f64,
    last_human: Option<Point>,
    /// The human's travel distance to the waited-at task when the current wait window began
    /// (the look-ahead's time-out rule).
    wait_start_human: f64,
    /// Scratch belief for the look-ahead (sized once).
    scratch: Vec<f64>,
    /// The posterior over the human's behaviour (`None` for a fixed order, or when the
    /// look-ahead's parameters turn it off).
    knowledge: Option<KnowledgePosterior>,
    /// Each hypothesis's planning targets (`h * n + i`) and their bit sets, refreshed before
    /// each look-ahead decision.
    hyp_targets: Vec<f64>,
    hyp_masks: [u64; HYPOTHESES],
}

impl std::fmt::Debug for Coordinator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Coordinator")
            .field("policy", &self.policy)
            .field("target", &self.target)
            .field("waited", &self.waited)
            .field("given_up", &self.given_up)
            .field("order", &self.order)
            .finish_non_exhaustive()
    }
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
    /// The look-ahead found a task that finishes everything sooner.
    Lookahead,
    /// The next task of a fixed order.
    Order,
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
            Reason::Lookahead => "lookahead",
            Reason::Order => "order",
        }
    }
}

impl Coordinator {
    /// A coordinator for `tasks` (straight-line distances for the look-ahead; see
    /// [`Coordinator::with_distances`]).
    pub fn new(tasks: &[Task], policy: Policy, params: CoordParams) -> Self {
        let look = LookaheadParams::default();
        Coordinator {
            params,
            policy,
            tasks: tasks.to_vec(),
            target: None,
            waited: 0.0,
            given_up: None,
            order: None,
            dist: Box::new(crate::lookahead::Euclidean(
                tasks.iter().map(|t| t.pos).collect(),
            )),
            human_speed: look.human_speed,
            look,
            last_human: None,
            wait_start_human: f64::INFINITY,
            scratch: vec![0.0; tasks.len()],
            knowledge: look
                .knowledge
                .map(|k| KnowledgePosterior::new(tasks, params.arrive_radius, k)),
            hyp_targets: vec![0.0; HYPOTHESES * tasks.len()],
            hyp_masks: [0; HYPOTHESES],
        }
    }

    /// A coordinator that visits `tasks` in `order` (task indices), waiting at a cooperative
    /// task until it is done.
    pub fn fixed(tasks: &[Task], order: Vec<usize>, params: CoordParams) -> Self {
        Coordinator {
            order: Some(order),
            knowledge: None,
            ..Coordinator::new(tasks, Policy::NonCooperative, params)
        }
    }

    /// Plans the look-ahead with these distances (path lengths around obstacles).
    pub fn with_distances(mut self, d: Box<dyn crate::lookahead::Distances + Send + Sync>) -> Self {
        self.dist = d;
        self
    }

    /// Sets the look-ahead's parameters.
    pub fn with_lookahead(mut self, look: LookaheadParams) -> Self {
        self.human_speed = look.human_speed;
        self.look = look;
        if self.order.is_none() {
            self.knowledge = look
                .knowledge
                .map(|k| KnowledgePosterior::new(&self.tasks, self.params.arrive_radius, k));
        }
        self
    }

    /// The posterior over the human's behaviour, when kept.
    pub fn knowledge(&self) -> Option<&KnowledgePosterior> {
        self.knowledge.as_ref()
    }

    /// The posterior, to enter an answer into it.
    pub fn knowledge_mut(&mut self) -> Option<&mut KnowledgePosterior> {
        self.knowledge.as_mut()
    }

    /// The current target.
    pub fn target(&self) -> Option<usize> {
        self.target
    }

    /// Forgets the episode so far (target, wait, time-outs, the human's speed estimate), as
    /// when a new episode starts with the same tasks and settings.
    pub fn reset(&mut self) {
        self.target = None;
        self.waited = 0.0;
        self.given_up = None;
        self.human_speed = self.look.human_speed;
        self.last_human = None;
        self.wait_start_human = f64::INFINITY;
        if let Some(k) = self.knowledge.as_mut() {
            k.reset();
        }
    }

    /// The parameters.
    pub fn params(&self) -> CoordParams {
        self.params
    }

    /// Changes τ_intent, the confidence needed to switch targets (a node's parameter set while
    /// it runs); the commitment and everything else stay. `tau` must be in [0, 1]: checked by
    /// [`IntentParams::validate`] before it comes here.
    pub fn set_tau(&mut self, tau: f64) {
        self.params.tau = tau;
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

    fn arrived(&self, robot: Point, t: usize) -> bool {
        crate::scene::distance(robot, self.tasks[t].pos) <= self.params.arrive_radius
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
        self.observe_human(human, dt);
        self.observe_knowledge(robot, human, completed, dt);
        if let Some(t) = self.target {
            if completed[t] {
                // The other task it turned to is done (by either agent): the task given up on
                // may be chosen again.
                if self.given_up.is_some_and(|g| g != t) {
                    self.given_up = None;
                }
                self.target = None;
                self.waited = 0.0;
            }
        }
        if completed.iter().all(|&c| c) {
            self.target = None;
            return (None, Reason::Done);
        }
        if let Some(order) = &self.order {
            let next = order.iter().copied().find(|&i| !completed[i]);
            let reason = if next == self.target {
                Reason::Keep
            } else {
                Reason::Order
            };
            self.target = next;
            return (self.target, reason);
        }
        self.release_given_up(robot, belief, completed);
        // Waiting at a cooperative target: count, and re-evaluate after the timeout.
        let mut timed_out = false;
        if let Some(t) = self.target {
            if self.tasks[t].kind == TaskKind::Cooperative && self.arrived(robot, t) {
                if self.waited == 0.0 {
                    self.wait_start_human = self.dist.to_task(human, t);
                }
                self.waited += dt;
                if self.waited >= self.params.wait_timeout {
                    timed_out = true;
                }
            } else {
                self.waited = 0.0;
            }
        }
        if timed_out && self.policy == Policy::Lookahead {
            let current = self.target.expect("timed out on a target");
            self.waited = 0.0;
            return self.lookahead_timeout(robot, human, belief, completed, current);
        }
        if timed_out {
            let current = self.target.expect("timed out on a target");
            self.waited = 0.0;
            // The paper's rules re-evaluate the belief: a human still heading here is waited
            // for; otherwise, and always for the baseline, the robot turns to other work.
            let human_coming = self.policy != Policy::NonCooperative
                && belief
                    .most_likely()
                    .is_some_and(|(g, rho)| g == current && rho >= self.params.tau);
            if human_coming {
                return (self.target, Reason::Keep);
            }
            self.given_up = Some(current);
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
            Policy::Lookahead => self.step_lookahead(robot, human, belief, completed),
        }
    }

    /// When the task given up after a time-out may be chosen again. Only what the paper's
    /// robot knows is used: for the baseline and the look-ahead, its own progress (it reached
    /// another task, or that task is done) and the task status; for the paper's rules, also the
    /// belief ("re-evaluate the belief").
    fn release_given_up(&mut self, robot: Point, belief: &IntentBelief, completed: &[bool]) {
        let Some(g) = self.given_up else {
            return;
        };
        let remaining = completed.iter().filter(|&&c| !c).count();
        let reached_other = self
            .target
            .is_some_and(|t| t != g && self.arrived(robot, t));
        // The look-ahead's time-out rule already weighed the belief: only its own progress
        // releases the task.
        let belief_says = self.policy == Policy::Proposed
            && belief
                .most_likely()
                .is_some_and(|(i, rho)| i == g && rho >= self.params.tau);
        if completed[g] || remaining == 1 || reached_other || belief_says {
            self.given_up = None;
        }
    }

    /// Updates the posterior over the human's behaviour: the human at `human`, seeing the robot
    /// at `robot` head for its current (open) target.
    fn observe_knowledge(&mut self, robot: Point, human: Point, completed: &[bool], dt: f64) {
        let seen = self
            .target
            .filter(|&t| !completed.get(t).copied().unwrap_or(true))
            .map(|t| (t, self.dist.to_task(robot, t)));
        if let Some(k) = self.knowledge.as_mut() {
            k.update(human, dt, completed, seen, self.dist.as_ref());
        }
    }

    /// Updates the human-speed estimate from the human's displacement.
    fn observe_human(&mut self, human: Point, dt: f64) {
        if let Some(prev) = self.last_human {
            if dt > 0.0 {
                let v = crate::scene::distance(prev, human) / dt;
                // Only moving steps count: a human standing still is about to move.
                if v > 0.05 && v.is_finite() {
                    let g = self.look.speed_gamma;
                    self.human_speed = (1.0 - g) * self.human_speed + g * v;
                }
            }
        }
        self.last_human = Some(human);
    }

    /// The look-ahead: the task whose expected completion time of everything is least; the
    /// current target is kept unless another saves at least the switching margin, or while the
    /// robot is committed to it (within r_commit), as in the paper's rules.
    fn step_lookahead(
        &mut self,
        robot: Point,
        human: Point,
        belief: &IntentBelief,
        completed: &[bool],
    ) -> (Option<usize>, Reason) {
        let committed = self.target.is_some_and(|t| {
            !completed[t]
                && crate::scene::distance(robot, self.tasks[t].pos) <= self.params.r_commit
        });
        if committed {
            return (self.target, Reason::Keep);
        }
        self.scratch.copy_from_slice(belief.probabilities());
        self.prepare_targets(completed);
        let Some((pick, e)) = self.lookahead_best(robot, human, completed, self.given_up) else {
            return (self.target, Reason::Keep);
        };
        if Some(pick) == self.target {
            return (self.target, Reason::Keep);
        }
        // The current target's value, for the switching margin.
        if let Some(t) = self
            .target
            .filter(|&t| !completed[t] && self.given_up != Some(t))
        {
            let current = self.expected_for(robot, human, completed, t);
            if e > current - self.look.switch_margin {
                return (self.target, Reason::Keep);
            }
        }
        self.target = Some(pick);
        (self.target, Reason::Lookahead)
    }

    /// The model's expected completion time if the robot heads for `t` (belief in scratch).
    fn expected_for(&self, robot: Point, human: Point, completed: &[bool], t: usize) -> f64 {
        let mut remaining = 0u64;
        for (i, &c) in completed
            .iter()
            .enumerate()
            .take(crate::lookahead::MAX_TASKS)
        {
            if !c {
                remaining |= 1 << i;
            }
        }
        self.expected(robot, human, remaining, t)
    }

    /// Each hypothesis's planning targets from the belief in `self.scratch`.
    fn prepare_targets(&mut self, completed: &[bool]) {
        let n = self.tasks.len();
        let Some(k) = self.knowledge.as_ref() else {
            return;
        };
        for h in 0..HYPOTHESES {
            let out = &mut self.hyp_targets[h * n..(h + 1) * n];
            self.hyp_masks[h] = k.planning_targets(h, &self.scratch, completed, out);
        }
    }

    /// The expected completion time if the robot heads for `a`: under the posterior over the
    /// human's behaviour when kept (each hypothesis's model on its own targets, weighed by its
    /// probability; hypotheses below [`HYPOTHESIS_MIN`] skipped), else under the belief in
    /// `self.scratch` for the omniscient human.
    fn expected(&self, robot: Point, human: Point, remaining: u64, a: usize) -> f64 {
        let Some(k) = self.knowledge.as_ref() else {
            return self
                .model()
                .expected_time(robot, human, remaining, &self.scratch, a);
        };
        let n = self.tasks.len();
        let (mut total, mut z) = (0.0, 0.0);
        for (h, &p) in k.probabilities().iter().enumerate() {
            if p < HYPOTHESIS_MIN || self.hyp_masks[h] == 0 {
                continue;
            }
            let q = &self.hyp_targets[h * n..(h + 1) * n];
            let e = self.model_for(MODELS[h]).expected_time_over(
                robot,
                human,
                remaining,
                self.hyp_masks[h],
                q,
                a,
            );
            total += p * e;
            z += p;
        }
        if z > 0.0 {
            total / z
        } else {
            self.model()
                .expected_time(robot, human, remaining, &self.scratch, a)
        }
    }

    /// The look-ahead's completion-time model as the coordinator sees the episode now: its
    /// tasks, distances, speeds (the human's as estimated from the poses), dwell and wait
    /// time-out.
    pub fn model(&self) -> crate::lookahead::Model<'_> {
        self.model_for(Knowledge::OMNISCIENT)
    }

    /// [`Coordinator::model`] for a human with `knowledge`.
    pub fn model_for(&self, knowledge: Knowledge) -> crate::lookahead::Model<'_> {
        crate::lookahead::Model {
            tasks: &self.tasks,
            dist: self.dist.as_ref(),
            robot_speed: self.look.robot_speed,
            robot_leg: if self.look.robot_accel > 0.0 && self.look.robot_accel.is_finite() {
                self.look.robot_speed / self.look.robot_accel
            } else {
                0.0
            },
            human_speed: self.human_speed.max(self.look.min_human_speed),
            dwell: self.look.dwell,
            wait_timeout: self.params.wait_timeout,
            knowledge,
            give_way_margin: self.look.knowledge.map_or(1.0, |k| k.give_way_margin),
        }
    }

    /// Each hypothesis's weight and planning targets for the escalation rule: `joint(h, g)` =
    /// P(h) · q_h(g) over the belief `belief`, into `out` (`h * n + g`); returns whether the
    /// posterior is kept (else `out` is untouched).
    pub fn joint_targets(&self, belief: &[f64], completed: &[bool], out: &mut [f64]) -> bool {
        let n = self.tasks.len();
        let Some(k) = self.knowledge.as_ref() else {
            return false;
        };
        for (h, &p) in k.probabilities().iter().enumerate() {
            let Some(slot) = out.get_mut(h * n..(h + 1) * n) else {
                return false;
            };
            k.planning_targets(h, belief, completed, slot);
            slot.iter_mut().for_each(|q| *q *= p);
        }
        true
    }

    /// The look-ahead at the end of a wait window: keep waiting while the belief says the human
    /// is coming and the human has actually got closer during the window (a human passing by
    /// looks like one coming); otherwise the belief in this task is set aside (the human did not
    /// come) and the model picks among every remaining task, staying included.
    fn lookahead_timeout(
        &mut self,
        robot: Point,
        human: Point,
        belief: &IntentBelief,
        completed: &[bool],
        current: usize,
    ) -> (Option<usize>, Reason) {
        let now = self.dist.to_task(human, current);
        let approached = now < self.wait_start_human - LOOKAHEAD_APPROACH;
        let coming = belief
            .most_likely()
            .is_some_and(|(g, rho)| g == current && rho >= self.params.tau);
        if coming && approached {
            return (self.target, Reason::Keep);
        }
        let mut z = 0.0;
        for (i, q) in self.scratch.iter_mut().enumerate() {
            *q = if i == current || completed[i] {
                0.0
            } else {
                belief.probabilities()[i]
            };
            z += *q;
        }
        if z > 0.0 {
            for q in self.scratch.iter_mut() {
                *q /= z;
            }
        }
        self.prepare_targets(completed);
        let pick = self.lookahead_best(robot, human, completed, None);
        match pick {
            Some((p, _)) if p != current => {
                self.given_up = Some(current);
                self.target = Some(p);
                (self.target, Reason::WaitTimeout)
            }
            _ => (self.target, Reason::Keep),
        }
    }

    /// The task with the least expected completion time of everything under the belief in
    /// `self.scratch`, skipping `skip`.
    fn lookahead_best(
        &self,
        robot: Point,
        human: Point,
        completed: &[bool],
        skip: Option<usize>,
    ) -> Option<(usize, f64)> {
        let mut remaining = 0u64;
        for (i, &c) in completed
            .iter()
            .enumerate()
            .take(crate::lookahead::MAX_TASKS)
        {
            if !c {
                remaining |= 1 << i;
            }
        }
        let mut best: Option<(usize, f64)> = None;
        let n = self.tasks.len().min(crate::lookahead::MAX_TASKS);
        for (i, &done) in completed.iter().enumerate().take(n) {
            if done || skip == Some(i) {
                continue;
            }
            let e = self.expected(robot, human, remaining, i);
            if best.is_none_or(|(_, b)| e < b) {
                best = Some((i, e));
            }
        }
        best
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
    fn the_literal_formula_matches_a_hand_computed_trace() {
        // p_t ∝ (1 − γ)·p_{t−1} + γ·exp(−α·d + β·c), γ = 0.5, α = 0.3, β = 1. Tasks at x = 1 and
        // x = −3. The values below were computed by hand (a calculator), step by step.
        let mut b = IntentBelief::new(&[[1.0, 0.0], [-3.0, 0.0]], params(0.5));
        // Step 1 at the origin, no heading yet: raw scores e^−0.3 = 0.740818, e^−0.9 =
        // 0.406570; mixed 0.25 + 0.370409 = 0.620409 and 0.25 + 0.203285 = 0.453285; their
        // sum 1.073694; normalised 0.577827 / 0.422173.
        b.update([0.0, 0.0], 0.01, &[false, false]);
        assert!((b.probabilities()[0] - 0.577_826_778_289).abs() < 1e-9);
        assert!((b.probabilities()[1] - 0.422_173_221_711).abs() < 1e-9);
        // Step 2: 1 cm towards task 0 in 10 ms (1 m/s ≥ ε): c = +1 and −1, d = 0.99 and 3.01;
        // raw e^0.703 = 2.019811, e^−1.903 = 0.149124.
        b.update([0.01, 0.0], 0.01, &[false, false]);
        assert!((b.probabilities()[0] - 0.819_719_918_952).abs() < 1e-9);
        assert!((b.probabilities()[1] - 0.180_280_081_048).abs() < 1e-9);
        // Step 3: 0.1 mm in 10 ms (0.01 m/s < ε): no heading cue, d = 0.9899 and 3.0101.
        b.update([0.0101, 0.0], 0.01, &[false, false]);
        assert!((b.probabilities()[0] - 0.727_416_642_666).abs() < 1e-9);
        assert!((b.probabilities()[1] - 0.272_583_357_334).abs() < 1e-9);
    }

    #[test]
    fn an_answer_is_strong_evidence_that_motion_can_still_overturn() {
        // Two tasks 8 m apart; the human stands between them, then walks steadily to task 1.
        let tasks = [[0.0, 0.0], [8.0, 0.0]];
        let mut b = IntentBelief::new(&tasks, IntentParams::default());
        for _ in 0..100 {
            b.update([4.0, 0.0], 0.01, &[false, false]);
        }
        assert!((b.probabilities()[0] - 0.5).abs() < 1e-9);
        // "I am taking task 0": at once the belief is the likelihood ratio 20 : 1.
        b.observe(0, 20f64.ln(), 10.0);
        assert!((b.probabilities()[0] - 20.0 / 21.0).abs() < 1e-9);
        // Standing still, the answer holds: a second later task 0 still leads clearly.
        for _ in 0..100 {
            b.update([4.0, 0.0], 0.01, &[false, false]);
        }
        assert!(b.probabilities()[0] > 0.8, "{:?}", b.probabilities());
        // Walking to task 1 at 1 m/s: the motion cues take over before the human gets there.
        let mut x = 4.0;
        let mut overturned_at = None;
        for k in 0..380 {
            x += 0.01;
            b.update([x, 0.0], 0.01, &[false, false]);
            if overturned_at.is_none() && b.most_likely().map(|m| m.0) == Some(1) {
                overturned_at = Some(k);
            }
        }
        let k = overturned_at.expect("the motion cues win");
        assert!(k > 20, "the answer is not overturned at once ({k} steps)");
        // A "no" lowers the task named by the same ratio.
        let mut b = IntentBelief::new(&tasks, IntentParams::default());
        b.observe(1, -(20f64.ln()), 10.0);
        assert!((b.probabilities()[0] - 20.0 / 21.0).abs() < 1e-9);
    }

    #[test]
    fn normalised_evidence_mixes_a_distribution() {
        // Our earlier reading: the evidence normalised over the remaining tasks, then mixed.
        let mut b = IntentBelief::new(
            &[[1.0, 0.0], [-3.0, 0.0]],
            IntentParams {
                evidence: Evidence::Normalised,
                ..params(0.5)
            },
        );
        b.update([0.0, 0.0], 0.01, &[false, false]);
        let e1 = (-0.3f64).exp();
        let e2 = (-0.9f64).exp();
        let want = 0.5 * 0.5 + 0.5 * e1 / (e1 + e2);
        assert!((b.probabilities()[0] - want).abs() < 1e-12);
        assert!((b.probabilities()[1] - (1.0 - want)).abs() < 1e-12);
    }

    #[test]
    fn far_tasks_move_the_literal_belief_slowly() {
        // With the raw score, evidence from tasks 10 m away (e^−3 ≈ 0.05) weighs little
        // against the previous belief; normalised, it always weighs γ.
        let tasks = [[10.0, 0.0], [-10.0, 1.0]];
        let mut raw = IntentBelief::new(&tasks, params(0.1));
        let mut norm = IntentBelief::new(
            &tasks,
            IntentParams {
                evidence: Evidence::Normalised,
                ..params(0.1)
            },
        );
        let mut x = 0.0;
        for _ in 0..20 {
            x += 0.01;
            raw.update([x, 0.0], 0.01, &[false, false]);
            norm.update([x, 0.0], 0.01, &[false, false]);
        }
        assert!(raw.probabilities()[0] > 0.5 && norm.probabilities()[0] > raw.probabilities()[0]);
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
    fn baseline_skips_only_the_task_it_timed_out_on_until_it_reaches_another() {
        let none = [false; 3];
        let mut c = Coordinator::new(&tasks(), Policy::NonCooperative, CoordParams::default());
        // Start next to the cooperative task: the nearest, so the baseline goes there.
        let at_coop = [0.0, 3.9];
        let (t, _) = c.step(at_coop, [20.0, 20.0], &belief_on(2, 0.9), &none, 0.01);
        assert_eq!(t, Some(2));
        let mut reason = Reason::Keep;
        for _ in 0..600 {
            let (t, r) = c.step(at_coop, [20.0, 20.0], &belief_on(2, 0.9), &none, 0.01);
            if r == Reason::WaitTimeout {
                assert_ne!(t, Some(2), "the baseline ignores the belief");
                reason = r;
                break;
            }
        }
        assert_eq!(reason, Reason::WaitTimeout);
        let other = c.target().expect("another task");
        // On the way (still nearest to the cooperative task) it does not turn back...
        let (t, _) = c.step([0.0, 3.5], [0.0, 3.6], &belief_on(2, 0.9), &none, 0.01);
        assert_eq!(t, Some(other));
        // ...and once that task is done it may pick the cooperative task again.
        let mut done = none;
        done[other] = true;
        let (t, r) = c.step([0.0, 3.5], [0.0, 3.6], &belief_on(2, 0.9), &done, 0.01);
        assert_eq!((t, r), (Some(2), Reason::Nearest));
    }

    #[test]
    fn the_baseline_never_reads_the_human_or_the_belief() {
        let none = [false; 3];
        let mut a = Coordinator::new(&tasks(), Policy::NonCooperative, CoordParams::default());
        let mut b = Coordinator::new(&tasks(), Policy::NonCooperative, CoordParams::default());
        for k in 0..2000 {
            let robot = [-1.0 + 0.001 * k as f64, 3.0 - 0.002 * k as f64];
            let ra = a.step(robot, [20.0, 20.0], &belief_on(0, 0.9), &none, 0.01);
            let rb = b.step(
                robot,
                [k as f64 * 0.01, 1.0],
                &belief_on(2, 0.6),
                &none,
                0.01,
            );
            assert_eq!(ra, rb, "step {k}");
        }
    }

    #[test]
    fn the_papers_rules_keep_waiting_while_the_belief_says_the_human_comes() {
        let none = [false; 3];
        let mut c = Coordinator::new(&tasks(), Policy::Proposed, CoordParams::default());
        for _ in 0..1200 {
            let (t, r) = c.step([0.0, 4.0], [20.0, 20.0], &belief_on(2, 0.9), &none, 0.01);
            assert_eq!(t, Some(2));
            assert_ne!(r, Reason::WaitTimeout);
        }
    }

    fn spread() -> Vec<Task> {
        vec![
            Task {
                pos: [2.0, 0.0],
                kind: TaskKind::Independent,
            },
            Task {
                pos: [10.0, 0.0],
                kind: TaskKind::Independent,
            },
            Task {
                pos: [6.0, 5.0],
                kind: TaskKind::Cooperative,
            },
        ]
    }

    fn belief_over(t: &[Task], task: usize, p: f64) -> IntentBelief {
        let pos: Vec<Point> = t.iter().map(|t| t.pos).collect();
        let mut b = IntentBelief::new(&pos, params(1.0));
        let n = t.len() as f64;
        for (i, q) in b.p.iter_mut().enumerate() {
            *q = if i == task { p } else { (1.0 - p) / (n - 1.0) };
        }
        b
    }

    #[test]
    fn the_lookahead_takes_complementary_work_and_joins_when_that_is_quicker() {
        // On the given belief (no posterior: its filters would need the human's motion).
        let t = spread();
        let none = [false; 3];
        // The human near task 1 and heading there: the robot takes task 0.
        let mut c = Coordinator::new(&t, Policy::Lookahead, CoordParams::default())
            .with_lookahead(on_the_belief());
        let (g, r) = c.step(
            [3.0, 1.0],
            [9.0, 0.5],
            &belief_over(&t, 1, 0.9),
            &none,
            0.01,
        );
        assert_eq!((g, r), (Some(0), Reason::Lookahead));
        // Only the cooperative task and task 1 are left, the human heads for the cooperative
        // one and the robot is next to it: join.
        let mut c = Coordinator::new(&t, Policy::Lookahead, CoordParams::default())
            .with_lookahead(on_the_belief());
        let (g, _) = c.step(
            [6.0, 3.0],
            [8.0, 4.0],
            &belief_over(&t, 2, 0.9),
            &[true, false, false],
            0.01,
        );
        assert_eq!(g, Some(2));
    }

    /// The look-ahead on the paper's belief alone (no behaviour posterior).
    fn on_the_belief() -> LookaheadParams {
        LookaheadParams {
            knowledge: None,
            ..LookaheadParams::default()
        }
    }

    #[test]
    fn the_lookahead_keeps_waiting_for_an_approaching_human_and_leaves_one_who_passes_by() {
        // On the given belief (no posterior: its filters would need the human's motion).
        let t = spread();
        let none = [false; 3];
        let params = CoordParams::default();
        // Approaching: the human walks straight at the cooperative task during the wait.
        let mut c = Coordinator::new(&t, Policy::Lookahead, params).with_lookahead(on_the_belief());
        c.target = Some(2);
        let mut h = [6.0, -3.0];
        for _ in 0..700 {
            h[1] += 0.005;
            let (g, r) = c.step([6.0, 5.0], h, &belief_over(&t, 2, 0.9), &none, 0.01);
            assert_eq!(g, Some(2));
            assert_ne!(r, Reason::WaitTimeout);
        }
        // Standing 4 m away, the belief still on the task: after the window the robot turns to
        // other work.
        let mut c = Coordinator::new(&t, Policy::Lookahead, params).with_lookahead(on_the_belief());
        c.target = Some(2);
        let mut left = None;
        for k in 0..700 {
            let (g, r) = c.step(
                [6.0, 5.0],
                [10.0, 1.0],
                &belief_over(&t, 2, 0.9),
                &none,
                0.01,
            );
            if r == Reason::WaitTimeout {
                left = Some((k, g));
                break;
            }
        }
        let (k, g) = left.expect("the robot stops waiting");
        assert!((495..=505).contains(&k), "after one window: {k}");
        assert_ne!(g, Some(2));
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
