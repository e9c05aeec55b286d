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

/// The human's decision state.
#[derive(Debug, Clone)]
pub struct Human {
    op: Operator,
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
    /// A human with `pattern` and `op`, starting at `start`, seeded.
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

    /// The operator profile.
    pub fn operator(&self) -> Operator {
        self.op
    }

    /// The goal the human is acting on.
    pub fn goal(&self) -> Option<usize> {
        self.goal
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
    /// heading noise to apply this step.
    pub fn decide(
        &mut self,
        t: f64,
        dt: f64,
        pos: Point,
        completed: &[bool],
        wait_timeout: f64,
        radius: f64,
    ) -> (Option<usize>, f64) {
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
        let (g, _) = h.decide(0.0, 0.01, [11.0, 5.0], &done, 5.0, 0.5);
        assert_eq!(g, Some(1));
        done[1] = true; // the robot finished it
        let mut t = 0.01;
        let mut switched_at = None;
        while t < 2.0 {
            let (g, _) = h.decide(t, 0.01, [10.5, 5.0], &done, 5.0, 0.5);
            if g == Some(0) {
                switched_at = Some(t);
                break;
            }
            t += 0.01;
        }
        let s = switched_at.expect("switches");
        assert!((s - 0.81).abs() < 0.02, "switched at {s}");
    }
}
