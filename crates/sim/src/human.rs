//! Simulated humans: behaviour patterns and operator profiles.
//!
//! The paper tests "two rational and one ambiguous pattern, across two human operators". Ours:
//! - *rational-a*: the independent tasks first (nearest first), then the cooperative one;
//! - *rational-b*: the cooperative task first, then the independent ones (nearest first);
//! - *ambiguous*: heads for a decoy task for 1.5–3.5 s, hesitates (stops) for 0.5–1.5 s, then
//!   commits to a rational plan (a or b, drawn from the seed).
//!
//! An operator profile sets the agent's speed and acceleration, a reaction delay (how long the
//! human keeps going after its goal changed, e.g. because the robot finished that task) and
//! heading noise (an Ornstein–Uhlenbeck wander of the commanded heading with the given standard
//! deviation and a 1 s correlation time). A human alone at a cooperative task waits at most the
//! layout's wait timeout, then moves the task to the end of its plan and carries on.
//!
//! How much the human knows is a [`HumanModel`]: by default it learns of every completion at
//! once wherever it is ([`HumanModel::OMNISCIENT`]); with a sight radius it learns a task is
//! done only when within that distance of it (or when it did it); a human that gives way defers
//! an independent task the robot is heading for and is clearly closer to; a human that does not
//! react ([`HumanModel::UNREACTIVE`]) learns a task is done only when it stands on it.

use coplan_core::intent::{Task, TaskKind};
use coplan_core::random::SplitMix64;
use coplan_core::scene::distance as dist;
use coplan_core::scene::Point;

use crate::motion::Limits;

/// A behaviour pattern.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pattern {
    /// Independent tasks first, then the cooperative one.
    RationalA,
    /// The cooperative task first, then the independent ones.
    RationalB,
    /// A decoy, a hesitation, then a rational plan.
    Ambiguous,
}

impl Pattern {
    /// Every pattern's name, as the command line and the APIs spell it.
    pub const NAMES: &'static [&'static str] = &["rational-a", "rational-b", "ambiguous"];

    /// Every pattern, in the order of [`Pattern::NAMES`].
    pub const ALL: [Pattern; 3] = [Pattern::RationalA, Pattern::RationalB, Pattern::Ambiguous];

    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Pattern::RationalA => "rational-a",
            Pattern::RationalB => "rational-b",
            Pattern::Ambiguous => "ambiguous",
        }
    }

    /// Whether the pattern counts as rational in the intent metrics.
    pub fn is_rational(self) -> bool {
        !matches!(self, Pattern::Ambiguous)
    }
}

impl std::str::FromStr for Pattern {
    type Err = coplan_core::error::UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Pattern::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| coplan_core::error::UnknownName {
                what: "human pattern",
                given: s.to_string(),
                expected: Pattern::NAMES,
            })
    }
}

/// An operator profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Operator {
    /// The UGV's limits under this operator.
    pub limits: Limits,
    /// Seconds between a goal change and the human acting on it.
    pub reaction_delay: f64,
    /// Standard deviation of the heading wander, radians.
    pub heading_noise: f64,
}

/// The two operator profiles: 1 is quick and steady, 2 slower, later and noisier.
pub fn operator(n: u8) -> Option<Operator> {
    match n {
        1 => Some(Operator {
            limits: Limits {
                speed: 0.8,
                accel: 0.8,
            },
            reaction_delay: 0.4,
            heading_noise: 0.10,
        }),
        2 => Some(Operator {
            limits: Limits {
                speed: 0.6,
                accel: 0.6,
            },
            reaction_delay: 0.8,
            heading_noise: 0.25,
        }),
        _ => None,
    }
}

/// What the simulated human knows and how it reacts to the robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HumanModel {
    /// The human learns that a task is done only within this distance of it, metres; `None`:
    /// at once, wherever it is.
    pub sight_radius: Option<f64>,
    /// Whether the human defers an independent task when the robot heads for it and is clearly
    /// closer ([`GIVE_WAY_MARGIN`]).
    pub give_way: bool,
}

/// How much closer (metres of path) the robot must be to the human's independent task for a
/// human that gives way to defer it.
pub const GIVE_WAY_MARGIN: f64 = 1.0;

/// The sight radius of [`HumanModel::SIGHT`], metres.
pub const SIGHT_RADIUS: f64 = 2.5;

impl HumanModel {
    /// Knows every completion at once; ignores the robot (the default).
    pub const OMNISCIENT: HumanModel = HumanModel {
        sight_radius: None,
        give_way: false,
    };
    /// Learns a task is done only within [`SIGHT_RADIUS`] of it.
    pub const SIGHT: HumanModel = HumanModel {
        sight_radius: Some(SIGHT_RADIUS),
        give_way: false,
    };
    /// Knows every completion; gives way to a robot clearly closer to its independent task.
    pub const GIVE_WAY: HumanModel = HumanModel {
        sight_radius: None,
        give_way: true,
    };

    /// Does not react: learns a task is done only on it (a sight radius of 0: the completion
    /// radius), ignores the robot.
    pub const UNREACTIVE: HumanModel = HumanModel {
        sight_radius: Some(0.0),
        give_way: false,
    };

    /// Every named model's name.
    pub const NAMES: &'static [&'static str] = &["omniscient", "sight", "give-way", "unreactive"];

    /// The named models, in the order of [`HumanModel::NAMES`].
    pub const ALL: [HumanModel; 4] = [
        Self::OMNISCIENT,
        Self::SIGHT,
        Self::GIVE_WAY,
        Self::UNREACTIVE,
    ];

    /// Its name, or `custom` for a combination without one.
    pub fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .position(|m| *m == self)
            .map_or("custom", |k| Self::NAMES[k])
    }
}

impl Default for HumanModel {
    fn default() -> Self {
        Self::OMNISCIENT
    }
}

impl std::str::FromStr for HumanModel {
    type Err = coplan_core::error::UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::NAMES
            .iter()
            .position(|n| *n == s)
            .map(|k| Self::ALL[k])
            .ok_or_else(|| coplan_core::error::UnknownName {
                what: "human model",
                given: s.to_string(),
                expected: Self::NAMES,
            })
    }
}

/// What the human sees of the robot at a decision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotView {
    /// The task the robot is visibly heading for, and its path distance to it, metres.
    pub target: Option<(usize, f64)>,
}

/// The human's decision state.
#[derive(Debug, Clone)]
pub struct Human {
    op: Operator,
    model: HumanModel,
    /// Completions the human knows of.
    known: Vec<bool>,
    tasks: Vec<Task>,
    /// Task order the human intends (deferred cooperative tasks move to the end).
    plan: Vec<usize>,
    decoy: Option<(usize, f64)>,
    hesitate_until: f64,
    goal: Option<usize>,
    pending: Option<(Option<usize>, f64)>,
    waited: f64,
    wander: f64,
    started: bool,
    rng: SplitMix64,
}

/// Independent tasks in greedy nearest-neighbour order from `from`.
fn nearest_order(tasks: &[Task], from: Point) -> Vec<usize> {
    let mut left: Vec<usize> = (0..tasks.len())
        .filter(|&i| tasks[i].kind == TaskKind::Independent)
        .collect();
    let mut out = Vec::new();
    let mut at = from;
    while !left.is_empty() {
        let (k, _) = left
            .iter()
            .enumerate()
            .map(|(k, &i)| (k, dist(at, tasks[i].pos)))
            .fold((0, f64::INFINITY), |b, x| if x.1 < b.1 { x } else { b });
        let i = left.remove(k);
        at = tasks[i].pos;
        out.push(i);
    }
    out
}

fn rational_plan(tasks: &[Task], start: Point, cooperative_first: bool) -> Vec<usize> {
    let coop: Vec<usize> = (0..tasks.len())
        .filter(|&i| tasks[i].kind == TaskKind::Cooperative)
        .collect();
    if cooperative_first {
        let from = coop.first().map_or(start, |&c| tasks[c].pos);
        let mut plan = coop.clone();
        plan.extend(nearest_order(tasks, from));
        plan
    } else {
        let mut plan = nearest_order(tasks, start);
        plan.extend(coop);
        plan
    }
}

impl Human {
    /// A human with `pattern` and `op`, starting at `start`, seeded, knowing every completion
    /// at once ([`HumanModel::OMNISCIENT`]; see [`Human::with_model`]).
    pub fn new(tasks: &[Task], start: Point, pattern: Pattern, op: Operator, seed: u64) -> Human {
        let mut rng = SplitMix64::new(seed ^ 0x005e_ed0f_4a11_u64);
        let (plan, decoy, hesitate_until) = match pattern {
            Pattern::RationalA => (rational_plan(tasks, start, false), None, 0.0),
            Pattern::RationalB => (rational_plan(tasks, start, true), None, 0.0),
            Pattern::Ambiguous => {
                let plan = rational_plan(tasks, start, rng.below(2) == 0);
                let others: Vec<usize> = (0..tasks.len()).filter(|&i| i != plan[0]).collect();
                let decoy = if others.is_empty() {
                    plan[0]
                } else {
                    others[rng.below(others.len())]
                };
                let until = rng.range(1.5, 3.5);
                let hesitate = until + rng.range(0.5, 1.5);
                (plan, Some((decoy, until)), hesitate)
            }
        };
        Human {
            op,
            model: HumanModel::OMNISCIENT,
            known: vec![false; tasks.len()],
            tasks: tasks.to_vec(),
            plan,
            decoy,
            hesitate_until,
            goal: None,
            pending: None,
            waited: 0.0,
            wander: 0.0,
            started: false,
            rng,
        }
    }

    /// The same human with another knowledge model.
    pub fn with_model(mut self, model: HumanModel) -> Human {
        self.model = model;
        self
    }

    /// The operator profile.
    pub fn operator(&self) -> Operator {
        self.op
    }

    /// Which completions the human knows of.
    pub fn known(&self) -> &[bool] {
        &self.known
    }

    /// The goal the human is acting on.
    pub fn goal(&self) -> Option<usize> {
        self.goal
    }

    /// The task the human will do next by its own plan, as it would answer "which one are you
    /// taking?": for the ambiguous human its real plan, not the decoy it may be walking to.
    pub fn intended_next(&self) -> Option<usize> {
        self.plan.iter().copied().find(|&i| !self.known[i])
    }

    /// Whether the human has not decided yet at `t` (the ambiguous human before it settles on
    /// its plan: walking to its decoy, then hesitating).
    pub fn undecided(&self, t: f64) -> bool {
        self.decoy.is_some() && t < self.hesitate_until
    }

    /// What the human wants now, before the reaction delay.
    fn desired(&self, t: f64, completed: &[bool]) -> Option<usize> {
        if let Some((d, until)) = self.decoy {
            if t < until && !completed[d] {
                return Some(d);
            }
        }
        if t < self.hesitate_until {
            return None;
        }
        self.plan.iter().copied().find(|&i| !completed[i])
    }

    /// One decision step: returns the goal to head for (or `None` to stand still) and the
    /// heading noise to apply this step. `completed` is the true task status; the human acts on
    /// what its [`HumanModel`] lets it know of it. `robot` is what it sees of the robot and
    /// `own_distance(i)` its own path distance to task i (for giving way).
    #[allow(clippy::too_many_arguments)] // the world's state the human reacts to
    pub fn decide(
        &mut self,
        t: f64,
        dt: f64,
        pos: Point,
        completed: &[bool],
        wait_timeout: f64,
        radius: f64,
        robot: RobotView,
        own_distance: impl Fn(usize) -> f64,
    ) -> (Option<usize>, f64) {
        // Learn of completions: at once, or within sight of the task (always for the task the
        // human is standing on: it sees it finish).
        for (i, k) in self.known.iter_mut().enumerate() {
            if completed[i] && !*k {
                let near = dist(pos, self.tasks[i].pos);
                *k = match self.model.sight_radius {
                    None => true,
                    Some(r) => near <= r.max(radius),
                };
            }
        }
        // The rest decides on what the human knows (taken out of `self` for the borrow).
        let known = std::mem::take(&mut self.known);
        let out = self.decide_known(
            t,
            dt,
            pos,
            &known,
            wait_timeout,
            radius,
            robot,
            own_distance,
        );
        self.known = known;
        out
    }

    #[allow(clippy::too_many_arguments)]
    fn decide_known(
        &mut self,
        t: f64,
        dt: f64,
        pos: Point,
        completed: &[bool],
        wait_timeout: f64,
        radius: f64,
        robot: RobotView,
        own_distance: impl Fn(usize) -> f64,
    ) -> (Option<usize>, f64) {
        // Giving way: the robot heads for the human's independent task and is clearly closer.
        if self.model.give_way {
            if let (Some(g), Some((rt, rd))) = (self.goal, robot.target) {
                let others = self.plan.iter().any(|&i| i != g && !completed[i]);
                if rt == g
                    && self.tasks[g].kind == TaskKind::Independent
                    && !completed[g]
                    && others
                    && rd + GIVE_WAY_MARGIN < own_distance(g)
                {
                    self.plan.retain(|&i| i != g);
                    self.plan.push(g);
                    if let Some((d, _)) = self.decoy {
                        if d == g {
                            self.decoy = None;
                        }
                    }
                }
            }
        }
        // Waiting alone at a cooperative task: give up after the timeout.
        if let Some(g) = self.goal {
            let at = dist(pos, self.tasks[g].pos) <= radius;
            if self.tasks[g].kind == TaskKind::Cooperative && at && !completed[g] {
                self.waited += dt;
                let others = self.plan.iter().any(|&i| i != g && !completed[i]);
                if self.waited >= wait_timeout && others {
                    self.plan.retain(|&i| i != g);
                    self.plan.push(g);
                    self.waited = 0.0;
                }
            } else {
                self.waited = 0.0;
            }
        }
        let want = self.desired(t, completed);
        if !self.started {
            // The first goal needs no reaction: the human starts with a plan.
            self.started = true;
            self.goal = want;
        } else if want != self.goal {
            match self.pending {
                Some((p, _)) if p == want => {}
                _ => self.pending = Some((want, t + self.op.reaction_delay)),
            }
        } else {
            self.pending = None;
        }
        if let Some((p, at)) = self.pending {
            if t >= at {
                self.goal = p;
                self.pending = None;
            }
        }
        // Ornstein–Uhlenbeck heading wander, correlation time 1 s.
        let tau = 1.0;
        self.wander += -self.wander * dt / tau
            + self.op.heading_noise * (2.0 * dt / tau).sqrt() * self.rng.gaussian();
        (self.goal, self.wander)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tasks() -> Vec<Task> {
        vec![
            Task {
                pos: [2.0, 5.0],
                kind: TaskKind::Independent,
            },
            Task {
                pos: [10.0, 5.0],
                kind: TaskKind::Independent,
            },
            Task {
                pos: [6.0, 1.0],
                kind: TaskKind::Cooperative,
            },
        ]
    }

    #[test]
    fn rational_plans() {
        let t = tasks();
        assert_eq!(rational_plan(&t, [11.0, 5.0], false), vec![1, 0, 2]);
        assert_eq!(rational_plan(&t, [11.0, 5.0], true), vec![2, 0, 1]);
    }

    #[test]
    fn reaction_delay_postpones_a_goal_change() {
        let op = operator(2).expect("profile 2");
        let mut h = Human::new(&tasks(), [11.0, 5.0], Pattern::RationalA, op, 1);
        let mut done = [false; 3];
        let none = RobotView { target: None };
        let (g, _) = h.decide(0.0, 0.01, [11.0, 5.0], &done, 5.0, 0.5, none, |_| 0.0);
        assert_eq!(g, Some(1));
        done[1] = true; // the robot finished it
        let mut t = 0.01;
        let mut switched_at = None;
        while t < 2.0 {
            let (g, _) = h.decide(t, 0.01, [10.5, 5.0], &done, 5.0, 0.5, none, |_| 0.0);
            if g == Some(0) {
                switched_at = Some(t);
                break;
            }
            t += 0.01;
        }
        let s = switched_at.expect("switches");
        assert!((s - 0.81).abs() < 0.02, "switched at {s}");
    }

    fn run_until_switch(
        h: &mut Human,
        done: &[bool],
        pos: Point,
        robot: RobotView,
        own: impl Fn(usize) -> f64 + Copy,
        from: Option<usize>,
    ) -> Option<(f64, Option<usize>)> {
        let mut t = 0.01;
        while t < 3.0 {
            let (g, _) = h.decide(t, 0.01, pos, done, 5.0, 0.5, robot, own);
            if g != from {
                return Some((t, g));
            }
            t += 0.01;
        }
        None
    }

    #[test]
    fn a_sighted_human_learns_of_a_completion_only_near_the_task() {
        let op = operator(1).expect("profile 1");
        let none = RobotView { target: None };
        // Rational-a from (11, 5): task 1 at (10, 5) first.
        let mut omni = Human::new(&tasks(), [11.0, 5.0], Pattern::RationalA, op, 1);
        let mut sight = Human::new(&tasks(), [11.0, 5.0], Pattern::RationalA, op, 1)
            .with_model(HumanModel::SIGHT);
        let start = [false; 3];
        for h in [&mut omni, &mut sight] {
            let (g, _) = h.decide(0.0, 0.01, [14.0, 5.0], &start, 5.0, 0.5, none, |_| 0.0);
            assert_eq!(g, Some(1));
        }
        // The robot finishes task 1 while the human is 4 m from it.
        let done = [false, true, false];
        let far = [14.0, 5.0];
        let switched = run_until_switch(&mut omni, &done, far, none, |_| 0.0, Some(1));
        assert!(matches!(switched, Some((_, Some(0)))), "{switched:?}");
        assert_eq!(
            run_until_switch(&mut sight, &done, far, none, |_| 0.0, Some(1)),
            None
        );
        assert!(!sight.known()[1]);
        // Within 2.5 m it sees it and moves on.
        let near = [12.0, 5.0];
        let switched = run_until_switch(&mut sight, &done, near, none, |_| 0.0, Some(1));
        assert!(matches!(switched, Some((_, Some(0)))), "{switched:?}");
        assert!(sight.known()[1]);
    }

    #[test]
    fn a_human_who_gives_way_defers_a_task_the_robot_is_clearly_closer_to() {
        let op = operator(1).expect("profile 1");
        let start = [false; 3];
        let own = |i: usize| if i == 1 { 5.0 } else { 9.0 };
        let none = RobotView { target: None };
        for (model, robot_dist, gives_way) in [
            (HumanModel::GIVE_WAY, 1.0, true),
            // Not clearly closer (less than the margin): keeps its task.
            (HumanModel::GIVE_WAY, 4.5, false),
            // The default human never gives way.
            (HumanModel::OMNISCIENT, 1.0, false),
        ] {
            let mut h =
                Human::new(&tasks(), [11.0, 5.0], Pattern::RationalA, op, 1).with_model(model);
            let (g, _) = h.decide(0.0, 0.01, [11.0, 5.0], &start, 5.0, 0.5, none, own);
            assert_eq!(g, Some(1));
            let robot = RobotView {
                target: Some((1, robot_dist)),
            };
            let switched = run_until_switch(&mut h, &start, [11.0, 5.0], robot, own, Some(1));
            assert_eq!(switched.is_some(), gives_way, "{model:?} at {robot_dist} m");
            if let Some((t, g)) = switched {
                assert_eq!(g, Some(0));
                assert!((t - 0.4).abs() < 0.03, "after the reaction delay: {t}");
            }
        }
    }
}
