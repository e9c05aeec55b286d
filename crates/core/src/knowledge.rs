//! Beyond the paper: what the human knows and how it behaves, inferred from its motion (a
//! posterior over behaviour hypotheses kept alongside the belief over tasks).
//!
//! The look-ahead's model of the human ([`crate::lookahead`]) used to assume one human: one who
//! learns of every completion at once and turns away from a task the robot finished. Humans
//! differ. [`KnowledgePosterior`] keeps a posterior over five hypotheses ([`HYPOTHESES`]):
//! - *omniscient*: learns of every completion at once, ignores the robot;
//! - *sight*: learns that a task is done only within [`SIGHT_RADIUS`] of it;
//! - *give-way*: learns of completions at once and defers an independent task the robot heads
//!   for and is clearly closer to (by `give_way_margin` metres of path);
//! - *unreactive* ("does not react"): learns that a task is done only when it stands on it;
//! - *undecided*: its heading says nothing of its next task (it hesitates between tasks; it may
//!   stand still away from every task).
//!
//! Each decided hypothesis h keeps its own filter over the task the human heads for, over the
//! tasks the human still believes open under h (a task the robot finished is still open for a
//! human who has not seen it finish: a *ghost* target). Every `interval` seconds the human's
//! displacement is one observation: its heading's cue for task i is c_i = (d_i(x₀) − d_i(x₁)) /
//! ‖x₁ − x₀‖, the rate at which it closes the path distance to i (+1 walking the shortest path
//! to i, −1 walking straight away), and its likelihood under "heading for i" is a von Mises
//! density exp(κ·c_i) / (2π·I₀(κ)). The likelihood of the observation under h is the filter's
//! predictive Σ_i p̄_h(i)·exp(κ·c_i)/(2π·I₀(κ)) (p̄_h: the filter after a target switch with
//! probability `retarget`), times the chance of moving; under *undecided* it is the uniform
//! heading density 1/(2π) times its own chance of moving. Standing still or slowing down
//! (below `slow_fraction` of its cruising speed) away from every task is likelier when
//! undecided; near a task (within `near_task`: dwelling, waiting, arriving) an
//! observation says nothing and is skipped. The posterior
//! is P(h) ∝ ((1 − forget)·P(h) + forget·prior(h))·L_h: Bayes' rule on a human who may change
//! behaviour with probability `forget` per observation (so no hypothesis is ever ruled out for
//! good). A human walking on to a task the robot finished is what only *sight* and
//! *unreactive* predict; one turning away a second after is what *omniscient* and *give-way*
//! predict; one turning away from the robot's clearly nearer target is *give-way*'s.
//!
//! Everything is allocation-free per step: the buffers are sized once, for the task list.

use crate::error::ParamError;
use crate::lookahead::Distances;
use crate::scene::{distance, Point};
pub use crate::task::Knowledge;
use crate::task::{Task, TaskKind};

pub use crate::task::SIGHT_RADIUS;

/// Number of hypotheses.
pub const HYPOTHESES: usize = 5;

/// The hypotheses' names, in the order of [`MODELS`] and of the posterior.
pub const NAMES: [&str; HYPOTHESES] =
    ["omniscient", "sight", "give-way", "unreactive", "undecided"];

/// The hypotheses.
pub const MODELS: [Knowledge; HYPOTHESES] = [
    Knowledge::OMNISCIENT,
    Knowledge::SIGHT,
    Knowledge::GIVE_WAY,
    Knowledge::UNREACTIVE,
    Knowledge::UNDECIDED,
];

/// The posterior's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KnowledgeParams {
    /// The prior of each hypothesis, in the order of [`NAMES`] (default 0.3, 0.2, 0.2, 0.2,
    /// 0.1: the paper's human, omniscient, a little likelier; normalised when used).
    pub prior: [f64; HYPOTHESES],
    /// κ ≥ 0: how closely a decided human's heading follows its path to its task (the von
    /// Mises concentration, default 4: a heading 60° off is e^−2 as likely as one on course).
    pub kappa: f64,
    /// Seconds between observations (default 0.25): the displacement over this window is one
    /// observation, so the heading cue averages out step-to-step jitter and the posterior
    /// does not count one heading a hundred times a second.
    pub interval: f64,
    /// Probability per observation that a decided human changes its target (default 0.05).
    pub retarget: f64,
    /// Probability per observation that the human's behaviour is drawn afresh from the prior
    /// (default 0.005: a time constant of 50 s at four observations a second).
    pub forget: f64,
    /// The same for the *undecided* hypothesis, whose state is brief (a hesitation lasts a
    /// second or two), default 0.05.
    pub forget_undecided: f64,
    /// Seconds between a human learning of a completion (or deciding to give way) and its
    /// heading turning away (default 2.0: a reaction of up to a second and a turn at walking
    /// pace, about a second more).
    pub grace: f64,
    /// How much closer (metres of path) the robot must be to a give-way human's task for it to
    /// defer it (default 1.0).
    pub give_way_margin: f64,
    /// Below this speed an observation is standing still, m/s (default 0.1).
    pub still_speed: f64,
    /// Within this distance of a task an observation says nothing (dwelling, waiting, arriving:
    /// the heading there is jitter), metres (default 1.0).
    pub near_task: f64,
    /// The chance that a decided human away from every task stands still in an observation
    /// (default 0.05).
    pub still_decided: f64,
    /// The chance that an undecided human stands still in an observation (default 0.5).
    pub still_undecided: f64,
    /// An observation is *slow* below this fraction of the human's cruising speed (a slowly
    /// fading peak of its observed speeds), default 0.6.
    pub slow_fraction: f64,
    /// The chance that a decided human away from every task is slow in an observation
    /// (default 0.15: turning after a reaction).
    pub slow_decided: f64,
    /// The chance that an undecided human is slow in an observation (default 0.35: slowing
    /// down to think).
    pub slow_undecided: f64,
    /// Where the look-ahead's targets come from ([`KnowledgePosterior::planning_targets`]):
    /// each hypothesis's own filter over the tasks (`true`, the default), or the paper's
    /// belief for the open tasks and the filter only for the finished ones (`false`).
    pub filter_targets: bool,
}

impl Default for KnowledgeParams {
    fn default() -> Self {
        KnowledgeParams {
            prior: [0.3, 0.2, 0.2, 0.2, 0.1],
            kappa: 4.0,
            interval: 0.25,
            retarget: 0.05,
            forget: 0.005,
            forget_undecided: 0.05,
            grace: 2.0,
            give_way_margin: 1.0,
            still_speed: 0.1,
            near_task: 1.0,
            still_decided: 0.05,
            still_undecided: 0.5,
            slow_fraction: 0.6,
            slow_decided: 0.15,
            slow_undecided: 0.35,
            filter_targets: true,
        }
    }
}

impl KnowledgeParams {
    /// Checks the domains; the error names the first parameter out of range.
    pub fn validate(&self) -> Result<(), ParamError> {
        let prior_sum: f64 = self.prior.iter().sum();
        let prior_ok = self.prior.iter().all(|&p| p.is_finite() && p >= 0.0) && prior_sum > 0.0;
        let mut checks = vec![(
            "prior",
            prior_sum,
            prior_ok,
            "finite weights ≥ 0, not all 0",
        )];
        checks.extend(self.rate_checks());
        checks.extend(self.motion_checks());
        match checks.into_iter().find(|c| !c.2) {
            Some((name, value, _, expected)) => Err(ParamError {
                name,
                value,
                expected,
            }),
            None => Ok(()),
        }
    }

    /// The probabilities' checks: (name, value, in range, domain).
    fn rate_checks(&self) -> Vec<(&'static str, f64, bool, &'static str)> {
        let prob = |v: f64| (0.0..=1.0).contains(&v);
        let open = |v: f64| v > 0.0 && v < 1.0;
        let unit = "a number in [0, 1]";
        let inside = "a number in (0, 1)";
        vec![
            ("retarget", self.retarget, prob(self.retarget), unit),
            ("forget", self.forget, prob(self.forget), unit),
            (
                "forget_undecided",
                self.forget_undecided,
                prob(self.forget_undecided),
                unit,
            ),
            (
                "slow_fraction",
                self.slow_fraction,
                prob(self.slow_fraction),
                unit,
            ),
            (
                "still_decided",
                self.still_decided,
                open(self.still_decided),
                inside,
            ),
            (
                "still_undecided",
                self.still_undecided,
                open(self.still_undecided),
                inside,
            ),
            (
                "slow_decided",
                self.slow_decided,
                open(self.slow_decided) && self.slow_decided + self.still_decided < 1.0,
                "a number in (0, 1), with still_decided below 1",
            ),
            (
                "slow_undecided",
                self.slow_undecided,
                open(self.slow_undecided) && self.slow_undecided + self.still_undecided < 1.0,
                "a number in (0, 1), with still_undecided below 1",
            ),
        ]
    }

    /// The distances', speeds' and times' checks: (name, value, in range, domain).
    fn motion_checks(&self) -> Vec<(&'static str, f64, bool, &'static str)> {
        let nonneg = |v: f64| v.is_finite() && v >= 0.0;
        let dom = "a finite number ≥ 0";
        vec![
            ("kappa", self.kappa, nonneg(self.kappa), dom),
            (
                "interval",
                self.interval,
                self.interval.is_finite() && self.interval > 0.0,
                "a finite number > 0",
            ),
            ("grace", self.grace, nonneg(self.grace), dom),
            (
                "give_way_margin",
                self.give_way_margin,
                nonneg(self.give_way_margin),
                dom,
            ),
            (
                "still_speed",
                self.still_speed,
                nonneg(self.still_speed),
                dom,
            ),
            ("near_task", self.near_task, nonneg(self.near_task), dom),
        ]
    }
}

/// The modified Bessel function I₀(x), by its power series (x ≥ 0, to 1e-12 relative).
fn bessel_i0(x: f64) -> f64 {
    let q = x * x / 4.0;
    let (mut term, mut sum) = (1.0, 1.0);
    for k in 1..200 {
        term *= q / (k * k) as f64;
        sum += term;
        if term < sum * 1e-15 {
            break;
        }
    }
    sum
}

/// What the human sees the robot do at a step: the task it heads for and its path distance to
/// it, metres.
pub type RobotHeading = Option<(usize, f64)>;

/// The posterior over the human's behaviour hypotheses, with each decided hypothesis's filter
/// over the task the human heads for.
#[derive(Debug, Clone)]
pub struct KnowledgePosterior {
    params: KnowledgeParams,
    tasks: Vec<Task>,
    /// A human standing on a task (within this radius) sees it finish.
    arrive: f64,
    prior: [f64; HYPOTHESES],
    post: [f64; HYPOTHESES],
    /// Each hypothesis's filter over the human's target, `h * n + i`.
    target: Vec<f64>,
    /// When the human learned under hypothesis h that task i is done (or, for a give-way
    /// hypothesis and an open task, decided to defer it), `h * n + i`; NaN: not yet.
    learned: Vec<f64>,
    /// When each task was first seen done; NaN: open.
    done_at: Vec<f64>,
    /// Scratch: the cue per task of the current observation.
    cue: Vec<f64>,
    /// Scratch: a filter's prediction.
    pred: Vec<f64>,
    /// The von Mises density's normaliser 2π·I₀(κ).
    vm_norm: f64,
    t: f64,
    last: Option<(f64, Point)>,
    observations: usize,
    /// The human's cruising speed: a slowly fading peak of its observed speeds, m/s.
    cruise: f64,
}

impl KnowledgePosterior {
    /// The prior over hypotheses for `tasks`; a human within `arrive` metres of a task sees it
    /// finish. `params` should be validated ([`KnowledgeParams::validate`]).
    pub fn new(tasks: &[Task], arrive: f64, params: KnowledgeParams) -> Self {
        let n = tasks.len();
        let z: f64 = params.prior.iter().sum();
        let prior = params.prior.map(|p| if z > 0.0 { p / z } else { 0.2 });
        KnowledgePosterior {
            params,
            tasks: tasks.to_vec(),
            arrive,
            prior,
            post: prior,
            target: vec![if n == 0 { 0.0 } else { 1.0 / n as f64 }; HYPOTHESES * n],
            learned: vec![f64::NAN; HYPOTHESES * n],
            done_at: vec![f64::NAN; n],
            cue: vec![0.0; n],
            pred: vec![0.0; n],
            vm_norm: 2.0 * std::f64::consts::PI * bessel_i0(params.kappa),
            t: 0.0,
            last: None,
            observations: 0,
            cruise: 0.0,
        }
    }

    /// Forgets the episode: back to the prior.
    pub fn reset(&mut self) {
        *self = KnowledgePosterior::new(&self.tasks, self.arrive, self.params);
    }

    /// The posterior, in the order of [`NAMES`].
    pub fn probabilities(&self) -> &[f64; HYPOTHESES] {
        &self.post
    }

    /// The parameters.
    pub fn params(&self) -> KnowledgeParams {
        self.params
    }

    /// Observations counted so far.
    pub fn observations(&self) -> usize {
        self.observations
    }

    /// The most likely hypothesis and its probability (ties to the lower index).
    pub fn most_likely(&self) -> (usize, f64) {
        self.post
            .iter()
            .copied()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |b, x| if x.1 > b.1 { x } else { b })
    }

    /// An answer naming task `i` (ln of its likelihood ratio `log_weight`; negative for "not
    /// that one"): every decided hypothesis's filter weighs it in, and the filters' later
    /// observations can overturn it.
    pub fn observe_target(&mut self, i: usize, log_weight: f64) {
        let n = self.tasks.len();
        if i >= n || !log_weight.is_finite() {
            return;
        }
        for h in 0..HYPOTHESES {
            let filt = &mut self.target[h * n..(h + 1) * n];
            filt[i] *= log_weight.exp();
            let z: f64 = filt.iter().sum();
            if z > 0.0 {
                filt.iter_mut().for_each(|q| *q /= z);
            }
        }
    }

    /// An explicit sign that the human has decided (it named the task it is taking): the
    /// *undecided* hypothesis is `ratio` times less likely than before (`ratio` ≥ 1).
    pub fn observe_decided(&mut self, ratio: f64) {
        if !(ratio.is_finite() && ratio >= 1.0) {
            return;
        }
        for (h, m) in MODELS.iter().enumerate() {
            if m.undecided {
                self.post[h] /= ratio;
            }
        }
        let z: f64 = self.post.iter().sum();
        if z > 0.0 {
            self.post.iter_mut().for_each(|q| *q /= z);
        }
    }

    /// Whether, under hypothesis `h`, the human still takes task `i` for a possible target now:
    /// an open task it has not deferred, or a finished one it has not learned of (within the
    /// grace of turning away).
    pub fn active(&self, h: usize, i: usize, completed: &[bool]) -> bool {
        let n = self.tasks.len();
        if i >= n || h >= HYPOTHESES {
            return false;
        }
        let since = self.learned[h * n + i];
        let turning = since.is_nan() || self.t < since + self.params.grace;
        if completed.get(i).copied().unwrap_or(false) {
            return turning && !MODELS[h].undecided;
        }
        if turning {
            return true;
        }
        // Deferred by a give-way human: still its target when nothing else is open to it.
        !(0..n).any(|j| {
            j != i
                && !completed.get(j).copied().unwrap_or(false)
                && self.learned[h * n + j].is_nan()
        })
    }

    /// Hypothesis `h`'s distribution over the human's next target for planning, into `out`:
    /// the belief over open tasks `belief` (the paper's, over the open tasks) for the tasks the
    /// human still takes for open, the filter's mass for finished tasks it has not learned of
    /// (ghost targets), and for *undecided* a uniform choice among the open tasks. Returns the
    /// bit set of the tasks with mass (at most 64 tasks).
    pub fn planning_targets(
        &self,
        h: usize,
        belief: &[f64],
        completed: &[bool],
        out: &mut [f64],
    ) -> u64 {
        let n = self.tasks.len().min(out.len()).min(64);
        out.iter_mut().for_each(|q| *q = 0.0);
        let open = |i: usize| !completed.get(i).copied().unwrap_or(false);
        if MODELS[h].undecided {
            let k = (0..n).filter(|&i| open(i)).count();
            let mut mask = 0;
            for i in (0..n).filter(|&i| open(i)) {
                out[i] = 1.0 / k as f64;
                mask |= 1 << i;
            }
            return mask;
        }
        let filt = &self.target[h * self.tasks.len()..];
        let fz: f64 = (0..n)
            .filter(|&i| self.active(h, i, completed))
            .map(|i| filt[i])
            .sum();
        let ghost: f64 = (0..n)
            .filter(|&i| !open(i) && self.active(h, i, completed))
            .map(|i| if fz > 0.0 { filt[i] / fz } else { 0.0 })
            .sum();
        let bz: f64 = (0..n)
            .filter(|&i| open(i) && self.active(h, i, completed))
            .map(|i| belief.get(i).copied().unwrap_or(0.0))
            .sum();
        let mut mask = 0;
        for i in (0..n).filter(|&i| self.active(h, i, completed)) {
            out[i] = if open(i) && !self.params.filter_targets {
                if bz > 0.0 {
                    (1.0 - ghost) * belief.get(i).copied().unwrap_or(0.0) / bz
                } else {
                    0.0
                }
            } else if fz > 0.0 {
                filt[i] / fz
            } else {
                0.0
            };
            if out[i] > 0.0 {
                mask |= 1 << i;
            }
        }
        mask
    }

    /// One step of `dt` seconds: the human at `human`, the task status `completed`, what the
    /// human sees the robot heading for (`robot`), path distances `dist`. Learning and
    /// deferral are tracked every step; the motion is observed every `interval` seconds.
    pub fn update(
        &mut self,
        human: Point,
        dt: f64,
        completed: &[bool],
        robot: RobotHeading,
        dist: &dyn Distances,
    ) {
        self.t += dt.max(0.0);
        self.learn(human, completed, robot, dist);
        let Some((t0, x0)) = self.last else {
            self.last = Some((self.t, human));
            return;
        };
        let span = self.t - t0;
        if span + 1e-9 < self.params.interval {
            return;
        }
        self.last = Some((self.t, human));
        self.observe(x0, human, span, completed, dist);
    }

    /// Who learns what this step: completions by sight radius, deferrals by the give-way rule.
    fn learn(
        &mut self,
        human: Point,
        completed: &[bool],
        robot: RobotHeading,
        dist: &dyn Distances,
    ) {
        let n = self.tasks.len();
        for i in 0..n {
            if !completed.get(i).copied().unwrap_or(false) {
                continue;
            }
            if self.done_at[i].is_nan() {
                self.done_at[i] = self.t;
            }
            let near = distance(human, self.tasks[i].pos);
            for (h, m) in MODELS.iter().enumerate() {
                let k = h * n + i;
                // A give-way deferral of a task now done counts from the completion.
                let unknown = self.learned[k].is_nan() || self.learned[k] < self.done_at[i];
                if !unknown {
                    continue;
                }
                match m.sight_radius {
                    None => self.learned[k] = self.done_at[i],
                    Some(r) if near <= r.max(self.arrive) => self.learned[k] = self.t,
                    Some(_) => {}
                }
            }
        }
        let Some((j, rd)) = robot else {
            return;
        };
        let open = |i: usize| !completed.get(i).copied().unwrap_or(false);
        if j >= n || !open(j) || self.tasks[j].kind != TaskKind::Independent {
            return;
        }
        let others = (0..n).any(|i| i != j && open(i));
        if others && rd + self.params.give_way_margin < dist.to_task(human, j) {
            for (h, m) in MODELS.iter().enumerate() {
                if m.give_way && self.learned[h * n + j].is_nan() {
                    self.learned[h * n + j] = self.t;
                }
            }
        }
    }

    /// One observation: the displacement from `x0` to `x1` over `span` seconds.
    #[allow(clippy::needless_range_loop)] // parallel arrays, indexed by hypothesis and task
    fn observe(
        &mut self,
        x0: Point,
        x1: Point,
        span: f64,
        completed: &[bool],
        dist: &dyn Distances,
    ) {
        let p = self.params;
        let n = self.tasks.len();
        let moved = distance(x0, x1);
        let moving = span > 0.0 && moved / span >= p.still_speed && moved > 0.0;
        let near = self
            .tasks
            .iter()
            .any(|t| distance(x1, t.pos) <= p.near_task.max(self.arrive));
        if near {
            // Dwelling, waiting, arriving or leaving: the heading of a human on a task is
            // jitter, and standing there is what every hypothesis predicts.
            return;
        }
        if moving {
            for i in 0..n {
                let c = (dist.to_task(x0, i) - dist.to_task(x1, i)) / moved;
                self.cue[i] = if c.is_finite() {
                    c.clamp(-1.0, 1.0)
                } else {
                    0.0
                };
            }
        }
        self.observations += 1;
        let uniform = 1.0 / (2.0 * std::f64::consts::PI);
        // The speed class: standing, slow (below `slow_fraction` of the cruising speed) or
        // cruising; its chance under each hypothesis, times the heading's.
        let speed = if span > 0.0 { moved / span } else { 0.0 };
        let slow = moving && speed < p.slow_fraction * self.cruise;
        self.cruise = (0.98 * self.cruise).max(speed);
        let mut lik = [0.0; HYPOTHESES];
        for (h, m) in MODELS.iter().enumerate() {
            let (p_still, p_slow) = if m.undecided {
                (p.still_undecided, p.slow_undecided)
            } else {
                (p.still_decided, p.slow_decided)
            };
            let p_speed = match (moving, slow) {
                (false, _) => p_still,
                (true, true) => p_slow,
                (true, false) => 1.0 - p_still - p_slow,
            };
            lik[h] = if !moving {
                p_speed
            } else if m.undecided {
                p_speed * uniform
            } else {
                p_speed * self.filter_step(h, completed).unwrap_or(uniform)
            };
        }
        let mut z = 0.0;
        for h in 0..HYPOTHESES {
            let f = if MODELS[h].undecided {
                p.forget_undecided
            } else {
                p.forget
            };
            let mixed = (1.0 - f) * self.post[h] + f * self.prior[h];
            self.post[h] = mixed * lik[h];
            z += self.post[h];
        }
        if z > 0.0 && z.is_finite() {
            self.post.iter_mut().for_each(|q| *q /= z);
        } else {
            self.post = self.prior;
        }
    }

    /// Hypothesis `h`'s filter on the current cues: the predictive likelihood of the heading
    /// (`None` when no task is open to the human under h), and the filter updated.
    #[allow(clippy::needless_range_loop)] // parallel arrays, indexed by hypothesis and task
    fn filter_step(&mut self, h: usize, completed: &[bool]) -> Option<f64> {
        let p = self.params;
        let n = self.tasks.len();
        let active: u64 = (0..n.min(64))
            .filter(|&i| self.active(h, i, completed))
            .fold(0, |m, i| m | (1 << i));
        let k = active.count_ones();
        if k == 0 {
            return None;
        }
        let grace = p.grace.max(1e-9);
        let filt = &self.target[h * n..(h + 1) * n];
        let mass: f64 = (0..n)
            .filter(|&i| active & (1 << i) != 0)
            .map(|i| filt[i])
            .sum();
        // The prediction: a target switch with probability `retarget`; and a task the human
        // has learned is done (or decided to leave) loses its mass over the grace, to the
        // tasks it still takes for open.
        let (mut lost, mut open) = (0.0, 0usize);
        for i in 0..n {
            self.pred[i] = 0.0;
            if active & (1 << i) == 0 {
                continue;
            }
            let prev = if mass > 0.0 {
                filt[i] / mass
            } else {
                1.0 / k as f64
            };
            self.pred[i] = (1.0 - p.retarget) * prev + p.retarget / k as f64;
            let since = self.learned[h * n + i];
            if since.is_nan() {
                open += 1;
            } else {
                let keep = 1.0 - ((self.t - since) / grace).clamp(0.0, 1.0);
                lost += self.pred[i] * (1.0 - keep);
                self.pred[i] *= keep;
            }
        }
        for i in 0..n {
            if active & (1 << i) != 0 && self.learned[h * n + i].is_nan() && open > 0 {
                self.pred[i] += lost / open as f64;
            }
        }
        let filt = &mut self.target[h * n..(h + 1) * n];
        let mut lik = 0.0;
        for i in 0..n {
            filt[i] = self.pred[i] * (p.kappa * self.cue[i]).exp() / self.vm_norm;
            lik += filt[i];
        }
        if lik > 0.0 {
            filt.iter_mut().for_each(|q| *q /= lik);
        }
        Some(lik)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lookahead::Euclidean;

    fn tasks() -> Vec<Task> {
        vec![
            Task {
                pos: [10.0, 0.0],
                kind: TaskKind::Independent,
            },
            Task {
                pos: [0.0, 8.0],
                kind: TaskKind::Independent,
            },
            Task {
                pos: [-8.0, 0.0],
                kind: TaskKind::Cooperative,
            },
        ]
    }

    /// Walks the human from `from` to `to` at `speed` for `secs`, task status `done`.
    fn walk(
        k: &mut KnowledgePosterior,
        d: &Euclidean,
        from: Point,
        to: Point,
        secs: f64,
        done: &[bool],
    ) -> Point {
        let steps = (secs / 0.01).round() as usize;
        let mut x = from;
        let len = distance(from, to).max(1e-9);
        for s in 1..=steps {
            let f = (s as f64 * 0.01 * 0.8 / len).min(1.0);
            x = [
                from[0] + (to[0] - from[0]) * f,
                from[1] + (to[1] - from[1]) * f,
            ];
            k.update(x, 0.01, done, None, d);
        }
        x
    }

    fn setup() -> (KnowledgePosterior, Euclidean) {
        let t = tasks();
        let d = Euclidean(t.iter().map(|x| x.pos).collect());
        (
            KnowledgePosterior::new(&t, 0.5, KnowledgeParams::default()),
            d,
        )
    }

    #[test]
    fn the_defaults_are_valid_and_a_bad_value_is_named() {
        assert!(KnowledgeParams::default().validate().is_ok());
        let bad = KnowledgeParams {
            kappa: f64::NAN,
            ..KnowledgeParams::default()
        };
        assert_eq!(bad.validate().map_err(|e| e.name), Err("kappa"));
        assert!((bessel_i0(0.0) - 1.0).abs() < 1e-15);
        // I₀(4) = 11.301921952136330 (tables).
        assert!((bessel_i0(4.0) - 11.301_921_952_136_33).abs() < 1e-9);
    }

    #[test]
    fn walking_on_to_a_task_the_robot_finished_is_evidence_for_sight() {
        let (mut k, d) = setup();
        let open = [false; 3];
        // The human walks towards task 0 for 3 s: every decided hypothesis agrees.
        let x = walk(&mut k, &d, [0.0, 0.0], [10.0, 0.0], 3.0, &open);
        let before = *k.probabilities();
        // The robot finishes task 0 while the human is 7.6 m from it; the human walks on.
        let done = [true, false, false];
        walk(&mut k, &d, x, [10.0, 0.0], 3.0, &done);
        let p = k.probabilities();
        let sum: f64 = p.iter().sum();
        assert!((sum - 1.0).abs() < 1e-9);
        let (omni, sight, give, unreact) = (p[0], p[1], p[2], p[3]);
        assert!(
            sight > 3.0 * omni && unreact > 3.0 * give,
            "{p:?} (before {before:?})"
        );
        assert!(sight + unreact > 0.8, "{p:?}");
    }

    #[test]
    fn turning_away_after_a_completion_is_evidence_for_knowing_it() {
        let (mut k, d) = setup();
        let open = [false; 3];
        let x = walk(&mut k, &d, [0.0, 0.0], [10.0, 0.0], 3.0, &open);
        let done = [true, false, false];
        // Within the grace the human keeps going, then turns to task 1.
        let x = walk(&mut k, &d, x, [10.0, 0.0], 0.5, &done);
        walk(&mut k, &d, x, [0.0, 8.0], 4.0, &done);
        let p = k.probabilities();
        assert!(p[0] + p[2] > 0.8, "{p:?}");
        assert!(p[0] > p[1] && p[0] > p[3], "{p:?}");
    }

    #[test]
    fn standing_still_away_from_every_task_is_evidence_for_hesitation() {
        let (mut k, d) = setup();
        let open = [false; 3];
        let x = walk(&mut k, &d, [0.0, 0.0], [10.0, 0.0], 2.0, &open);
        assert!(k.probabilities()[4] < 0.1, "{:?}", k.probabilities());
        for _ in 0..150 {
            k.update(x, 0.01, &open, None, &d);
        }
        assert!(k.probabilities()[4] > 0.8, "{:?}", k.probabilities());
        // Standing on a task says nothing.
        let (mut k, d) = setup();
        for _ in 0..300 {
            k.update([10.0, 0.2], 0.01, &open, None, &d);
        }
        let p = k.probabilities();
        assert!((p[4] - 0.1).abs() < 1e-9, "{p:?}");
    }

    #[test]
    fn turning_away_from_the_robots_nearer_target_is_evidence_for_giving_way() {
        let (mut k, d) = setup();
        let open = [false; 3];
        let mut x = walk(&mut k, &d, [0.0, 0.0], [10.0, 0.0], 1.0, &open);
        // The robot heads for task 0 from 1 m away; the human (9.2 m) turns to task 1.
        for _ in 0..40 {
            x[0] += 0.008;
            k.update(x, 0.01, &open, Some((0, 1.0)), &d);
        }
        let dir = [0.0 - x[0], 8.0 - x[1]];
        let len = (dir[0] * dir[0] + dir[1] * dir[1]).sqrt();
        for _ in 0..300 {
            x = [x[0] + 0.008 * dir[0] / len, x[1] + 0.008 * dir[1] / len];
            k.update(x, 0.01, &open, Some((0, 1.0)), &d);
        }
        let p = k.probabilities();
        assert!(p[2] > 0.5 && p[2] > 3.0 * p[0], "{p:?}");
    }

    #[test]
    fn planning_targets_give_ghosts_their_filter_mass() {
        let (mut k, d) = setup();
        let open = [false; 3];
        let x = walk(&mut k, &d, [0.0, 0.0], [10.0, 0.0], 3.0, &open);
        let done = [true, false, false];
        // 2.5 s on (past the grace), still 2.8 m from the task (beyond the sight radius).
        walk(&mut k, &d, x, [10.0, 0.0], 2.5, &done);
        let belief = [0.0, 0.5, 0.5];
        let mut out = [0.0; 3];
        // Omniscient: only the open tasks, by its own filter (the default) or as the belief says.
        let m = k.planning_targets(0, &belief, &done, &mut out);
        assert_eq!(m, 0b110);
        assert!((out[1] + out[2] - 1.0).abs() < 1e-9, "{out:?}");
        k.params.filter_targets = false;
        k.planning_targets(0, &belief, &done, &mut out);
        assert!((out[1] - 0.5).abs() < 1e-9);
        // Sight: the finished task is still the human's likeliest target.
        let m = k.planning_targets(1, &belief, &done, &mut out);
        assert_eq!(m & 1, 1);
        assert!(
            out[0] > 0.8 && (out.iter().sum::<f64>() - 1.0).abs() < 1e-9,
            "{out:?}"
        );
        // Undecided: uniform over the open tasks.
        k.planning_targets(4, &belief, &done, &mut out);
        assert_eq!(out, [0.0, 0.5, 0.5]);
    }
}
