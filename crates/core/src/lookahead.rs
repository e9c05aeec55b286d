//! The look-ahead coordinator's model (beyond the paper): the expected time for both agents to
//! finish every remaining task if the robot heads for task `a` now.
//!
//! For each of the human's likely targets g (the belief's top three, renormalised), the model
//! schedules the rest: the robot starts with `a` and the human with `g`; then the agents pick
//! their next tasks — every order, exactly, while at most [`EXACT_REST`] tasks remain after the
//! first two, else greedily (the nearest independent task first, cooperative tasks when nothing
//! else is left). Travel is by path length ([`Distances`]), at the robot's speed and at an
//! online estimate of the human's. The expected makespan over g weighs each by its belief.
//!
//! What the model assumes about the agents:
//! - a cooperative task needs both: the first to arrive waits, the task takes the dwell time
//!   from the later arrival;
//! - the human waits alone at most the wait time-out, then does everything else before coming
//!   back (the simulator's human, and the paper's "the human moves on"); the robot's own waits
//!   end only when leaving is better (its coordinator re-evaluates at each time-out);
//! - when both head for one independent task, the first there does it and the other turns
//!   away when it learns of it: the robot at once; the human by its [`Knowledge`] (at once,
//!   within its sight radius, or on the task); a human who gives way leaves the task to a
//!   robot clearly closer to it at once;
//! - a human heading for a task already finished that it has not learned of (a *ghost*
//!   target, [`crate::knowledge`]) walks until it learns of it, then joins the rest;
//! - the rest is done as well as both agents can (the joint optimum, not the human's own plan).
//!
//! The search uses only fixed-size stack state: it allocates nothing.

use crate::scene::Point;
use crate::task::{Knowledge, Task, TaskKind};

/// Travel distances the coordinator plans with: straight lines by default, path lengths around
/// obstacles from the simulator's planner.
pub trait Distances {
    /// From a point to task `i`, metres.
    fn to_task(&self, from: Point, i: usize) -> f64;
    /// Between tasks `i` and `j`, metres.
    fn between(&self, i: usize, j: usize) -> f64;
}

impl<D: Distances + ?Sized> Distances for std::sync::Arc<D> {
    fn to_task(&self, from: Point, i: usize) -> f64 {
        (**self).to_task(from, i)
    }

    fn between(&self, i: usize, j: usize) -> f64 {
        (**self).between(i, j)
    }
}

/// Straight-line distances between task positions.
pub struct Euclidean(pub Vec<Point>);

impl Distances for Euclidean {
    fn to_task(&self, from: Point, i: usize) -> f64 {
        crate::scene::distance(from, self.0[i])
    }

    fn between(&self, i: usize, j: usize) -> f64 {
        crate::scene::distance(self.0[i], self.0[j])
    }
}

/// Remaining tasks (after the two first ones) below which every order is searched.
pub const EXACT_REST: u32 = 4;

/// Most tasks the model handles (a bit set).
pub const MAX_TASKS: usize = 64;

/// What the model knows about the agents and the tasks.
pub struct Model<'a> {
    /// The tasks.
    pub tasks: &'a [Task],
    /// Travel distances.
    pub dist: &'a dyn Distances,
    /// The robot's cruise speed, m/s.
    pub robot_speed: f64,
    /// Seconds the robot loses per leg to speeding up and slowing down (speed / acceleration
    /// for a point mass starting and stopping at rest; 0: instant).
    pub robot_leg: f64,
    /// The human's estimated speed, m/s.
    pub human_speed: f64,
    /// Time an agent (both, for a cooperative task) must stay at a task, seconds.
    pub dwell: f64,
    /// How long the human waits alone at a cooperative task before it turns to other work,
    /// seconds (the paper's 5 s); the model lets this happen once per schedule. The robot's
    /// own waits do not time out in the model: it leaves only by choice, when that is better.
    pub wait_timeout: f64,
    /// How the human learns of completions and reacts to the robot
    /// ([`Knowledge::OMNISCIENT`]: the model's original human).
    pub knowledge: Knowledge,
    /// How much closer (metres of path) the robot must be for a human who gives way to leave
    /// it the task.
    pub give_way_margin: f64,
}

/// The point a fraction `f` (clamped to [0, 1]) of the way from `p` to `q`.
fn toward(p: Point, q: Point, f: f64) -> Point {
    let f = f.clamp(0.0, 1.0);
    [p[0] + (q[0] - p[0]) * f, p[1] + (q[1] - p[1]) * f]
}

/// Where an agent is: a point, or a task it has just worked on.
#[derive(Clone, Copy)]
enum At {
    Point(Point),
    Task(usize),
}

#[derive(Clone, Copy)]
struct Agent {
    at: At,
    /// When it is free.
    t: f64,
    speed: f64,
    /// Seconds lost per leg (speeding up and slowing down).
    leg: f64,
}

/// An agent waiting alone at a cooperative task.
#[derive(Clone, Copy)]
struct Wait {
    robot: bool,
    task: usize,
    since: f64,
}

/// A partial schedule.
#[derive(Clone, Copy)]
struct State {
    r: Agent,
    h: Agent,
    rem: u64,
    wait: Option<Wait>,
    /// Whether a wait has already timed out (the model allows one: it keeps the search finite).
    timed_out: bool,
    /// The cooperative task the human gave up on: it comes back to it only when everything
    /// else is done (bit set).
    deferred: u64,
    /// Tasks the robot finished in this schedule that a human who learns of completions only
    /// nearby has not learned of: it may walk to them (bit set).
    unseen: u64,
    /// Whether the human's last move was such a walk (its `t` is then no completion), and the
    /// time of its last completion before it.
    h_walked: bool,
    h_done: f64,
}

impl State {
    fn agent(&mut self, robot: bool) -> &mut Agent {
        if robot {
            &mut self.r
        } else {
            &mut self.h
        }
    }
}

impl Model<'_> {
    fn travel(&self, a: &Agent, to: usize) -> f64 {
        let d = match a.at {
            At::Point(p) => self.dist.to_task(p, to),
            At::Task(i) if i == to => 0.0,
            At::Task(i) => self.dist.between(i, to),
        };
        if d > 0.0 {
            d / a.speed.max(1e-6) + a.leg
        } else {
            0.0
        }
    }

    fn cooperative(&self, i: usize) -> bool {
        self.tasks[i].kind == TaskKind::Cooperative
    }

    fn n(&self) -> usize {
        self.tasks.len().min(MAX_TASKS)
    }

    /// The expected makespan if the robot heads for `a`, over the human's likely targets.
    /// `remaining` has bit i set for each uncompleted task; `belief[i]` is the belief in task i.
    pub fn expected_time(
        &self,
        robot: Point,
        human: Point,
        remaining: u64,
        belief: &[f64],
        a: usize,
    ) -> f64 {
        self.expected_time_over(robot, human, remaining, remaining, belief, a)
    }

    /// [`Model::expected_time`] with the human's possible targets `targets` (bit set): the
    /// uncompleted tasks and any finished one the human has not learned of (a ghost target).
    pub fn expected_time_over(
        &self,
        robot: Point,
        human: Point,
        remaining: u64,
        targets: u64,
        belief: &[f64],
        a: usize,
    ) -> f64 {
        // The human's likely targets: the top three of the belief.
        let mut top = [(usize::MAX, 0.0f64); 3];
        for i in 0..self.n() {
            if targets & (1 << i) == 0 {
                continue;
            }
            let p = belief.get(i).copied().unwrap_or(0.0);
            if p > top[2].1 {
                top[2] = (i, p);
                top.sort_by(|x, y| y.1.total_cmp(&x.1));
            }
        }
        let z: f64 = top.iter().filter(|t| t.0 != usize::MAX).map(|t| t.1).sum();
        if z <= 0.0 {
            // No belief: the human heads for the nearest task.
            let g = (0..self.n())
                .filter(|&i| remaining & (1 << i) != 0)
                .min_by(|&x, &y| {
                    self.dist
                        .to_task(human, x)
                        .total_cmp(&self.dist.to_task(human, y))
                })
                .unwrap_or(a);
            return self.makespan(robot, human, remaining, a, g);
        }
        top.iter()
            .filter(|t| t.0 != usize::MAX && t.1 > 0.0)
            .map(|&(g, p)| p / z * self.makespan(robot, human, remaining, a, g))
            .sum()
    }

    /// The makespan when the robot starts with `a` and the human with `g` (a finished task
    /// `g`: a ghost target, walked to until the human learns of it).
    pub fn makespan(&self, robot: Point, human: Point, remaining: u64, a: usize, g: usize) -> f64 {
        if remaining & (1 << g) == 0 && g < self.n() {
            return self.makespan_ghost(robot, human, remaining, a, g);
        }
        let r = Agent {
            at: At::Point(robot),
            t: 0.0,
            speed: self.robot_speed,
            leg: self.robot_leg,
        };
        let h = Agent {
            at: At::Point(human),
            t: 0.0,
            speed: self.human_speed,
            leg: 0.0,
        };
        let mut s = State {
            r,
            h,
            rem: remaining,
            wait: None,
            timed_out: false,
            deferred: 0,
            unseen: 0,
            h_walked: false,
            h_done: 0.0,
        };
        let (ra, ha) = (self.travel(&r, a), self.travel(&h, g));
        if a == g && self.cooperative(a) {
            // Both head for the cooperative task: done when the later one is there (the robot
            // does not time out while the belief says the human is coming).
            let done = ra.max(ha) + self.dwell;
            s.r = Agent {
                at: At::Task(a),
                t: done,
                ..r
            };
            s.h = Agent {
                at: At::Task(a),
                t: done,
                ..h
            };
            s.rem &= !(1 << a);
        } else if a == g && self.gives_way(robot, human, a) {
            // The human leaves the task to the robot at once and turns to other work.
            s = self.go(s, true, a);
        } else if a == g {
            (s.r, s.h) = self.race(r, h, ra, ha, a);
            s.rem &= !(1 << a);
        } else if self.cooperative(a) && self.cooperative(g) {
            // The agents wait at two cooperative tasks: the robot gives up on its own after the
            // time-out and joins the human, who may have left by then.
            s.r = Agent {
                at: At::Task(a),
                t: ra + self.wait_timeout,
                ..r
            };
            s.h = Agent {
                at: At::Task(g),
                t: ha,
                ..h
            };
            s.wait = Some(Wait {
                robot: false,
                task: g,
                since: ha,
            });
            s = self.go(s, true, g);
        } else if self.cooperative(g) {
            // The human waits at g; the robot works on a meanwhile.
            s = self.go(s, false, g);
            s = self.go(s, true, a);
        } else {
            s = self.go(s, true, a);
            // The robot may wait at a for the human, or leave after the time-out.
            if self.robot_may_leave(&s, g) {
                let stay = self.go(s, false, g);
                let leave = self.leave(stay);
                let exact = stay.rem.count_ones() <= EXACT_REST;
                return self.rest(stay, exact).min(self.rest(leave, exact));
            }
            s = self.go(s, false, g);
        }
        let exact = s.rem.count_ones() <= EXACT_REST;
        self.rest(s, exact)
    }

    /// Both head for one independent task `a`, the robot `r` there after `ra` seconds and the
    /// human `h` after `ha`: the first there does it; the other learns it is done when it is,
    /// and turns away from where it has got to by then. Returns the robot and the human after.
    fn race(&self, r: Agent, h: Agent, ra: f64, ha: f64, a: usize) -> (Agent, Agent) {
        let (first, second, t_first, t_second) = if ra <= ha {
            (r, h, ra, ha)
        } else {
            (h, r, ha, ra)
        };
        let done = t_first + self.dwell;
        // The robot learns at once; the human when within its sight radius of the task.
        let learns = if ra <= ha {
            (t_second - self.knowledge.learns_within() / h.speed.max(1e-6)).max(done)
        } else {
            done
        };
        let turned = if learns >= t_second {
            Agent {
                at: At::Task(a),
                t: learns,
                ..second
            }
        } else {
            let At::Point(p) = second.at else {
                unreachable!("both start at points")
            };
            Agent {
                at: At::Point(toward(p, self.tasks[a].pos, learns / t_second.max(1e-9))),
                t: learns,
                ..second
            }
        };
        let first = Agent {
            at: At::Task(a),
            t: done,
            ..first
        };
        if ra <= ha {
            (first, turned)
        } else {
            (turned, first)
        }
    }

    /// Whether the human learns of completions only nearby (so it follows its own plan over
    /// what it believes open rather than the joint optimum).
    fn unaware(&self) -> bool {
        self.knowledge.learns_within().is_finite()
    }

    /// The next move of a human who learns of completions only nearby: its own greedy choice
    /// (the nearest independent task it believes open, finished ones it has not seen included;
    /// a cooperative one to join the robot or when nothing else is left), not the joint
    /// optimum. Walking to a finished task takes it to within its sight radius, then on.
    /// `None` when it has no such move (the joint search decides).
    fn rest_unaware_human(&self, s: State, exact: bool) -> Option<f64> {
        let me = s.h;
        let only_coop = (0..self.n())
            .filter(|&j| s.rem & (1 << j) != 0)
            .all(|j| self.cooperative(j));
        let mut pick: Option<(usize, f64)> = None;
        for i in 0..self.n() {
            let ghost = s.unseen & (1 << i) != 0 && s.rem & (1 << i) == 0;
            if s.rem & (1 << i) == 0 && !ghost {
                continue;
            }
            let joining = s.wait.is_some_and(|w| w.task == i);
            let coop = self.cooperative(i) && !ghost;
            if coop && !joining && (s.wait.is_some() || !only_coop) {
                continue;
            }
            if !ghost && s.deferred & (1 << i) != 0 && s.rem & !(1 << i) != 0 {
                continue;
            }
            let d = self.travel(&me, i);
            if pick.is_none_or(|(_, b)| d < b) {
                pick = Some((i, d));
            }
        }
        let (i, d) = pick?;
        if s.rem & (1 << i) == 0 {
            let mut next = s;
            next.unseen &= !(1 << i);
            if !next.h_walked {
                next.h_done = s.h.t;
                next.h_walked = true;
            }
            let r = self.knowledge.learns_within() / me.speed.max(1e-6);
            next.h = Agent {
                at: At::Task(i),
                t: me.t + (d - r).max(0.0),
                ..me
            };
            return Some(self.rest(next, exact));
        }
        let next = self.go(s, false, i);
        let mut v = self.rest(next, exact);
        if self.robot_may_leave(&s, i) {
            v = v.min(self.rest(self.leave(next), exact));
        }
        Some(v)
    }

    /// Whether a human who gives way leaves independent task `a` to the robot: the robot,
    /// heading for it, is clearly closer.
    fn gives_way(&self, robot: Point, human: Point, a: usize) -> bool {
        self.knowledge.give_way
            && !self.cooperative(a)
            && self.dist.to_task(robot, a) + self.give_way_margin < self.dist.to_task(human, a)
    }

    /// The robot heads for `a`; the human walks towards finished task `g` until it learns it
    /// is done (within its sight radius), then joins the rest from there.
    fn makespan_ghost(
        &self,
        robot: Point,
        human: Point,
        remaining: u64,
        a: usize,
        g: usize,
    ) -> f64 {
        let d = self.dist.to_task(human, g);
        let r = self.knowledge.learns_within();
        let walk = if r.is_finite() { (d - r).max(0.0) } else { 0.0 };
        let speed = self.human_speed.max(1e-6);
        let h = Agent {
            at: At::Point(toward(human, self.tasks[g].pos, walk / d.max(1e-9))),
            t: walk / speed,
            speed,
            leg: 0.0,
        };
        let r = Agent {
            at: At::Point(robot),
            t: 0.0,
            speed: self.robot_speed,
            leg: self.robot_leg,
        };
        let s = State {
            r,
            h,
            rem: remaining,
            wait: None,
            timed_out: false,
            deferred: 0,
            unseen: 0,
            h_walked: true,
            h_done: 0.0,
        };
        let s = self.go(s, true, a);
        let exact = s.rem.count_ones() <= EXACT_REST;
        self.rest(s, exact)
    }

    /// Whether the human's doing independent task `i` next outlasts the robot's wait (so the
    /// robot may leave after its time-out instead).
    fn robot_may_leave(&self, s: &State, i: usize) -> bool {
        match s.wait {
            Some(w) if w.robot && !self.cooperative(i) => {
                let done = s.h.t + self.travel(&s.h, i) + self.dwell;
                done > w.since + self.wait_timeout
            }
            _ => false,
        }
    }

    /// The waiting robot leaves at its time-out (after [`Model::robot_may_leave`]).
    fn leave(&self, mut s: State) -> State {
        if let Some(w) = s.wait.filter(|w| w.robot) {
            s.r = Agent {
                at: At::Task(w.task),
                t: w.since + self.wait_timeout,
                ..s.r
            };
            s.wait = None;
        }
        s
    }

    /// The agent (`robot` or the human) goes to task `i` from where it is.
    fn go(&self, mut s: State, robot: bool, i: usize) -> State {
        if !robot {
            s.h_walked = false;
        }
        let me = *s.agent(robot);
        let arrive = me.t + self.travel(&me, i);
        match s.wait {
            Some(w) if w.task == i && w.robot != robot => {
                if !w.robot && !s.timed_out && arrive > w.since + self.wait_timeout {
                    // Too late: the human has left; now the robot waits.
                    *s.agent(w.robot) = Agent {
                        at: At::Task(i),
                        t: w.since + self.wait_timeout,
                        ..*s.agent(w.robot)
                    };
                    *s.agent(robot) = Agent {
                        at: At::Task(i),
                        t: arrive,
                        ..me
                    };
                    s.wait = Some(Wait {
                        robot,
                        task: i,
                        since: arrive,
                    });
                    s.timed_out = true;
                    s.deferred |= 1 << i;
                } else {
                    let done = arrive.max(w.since) + self.dwell;
                    s.r = Agent {
                        at: At::Task(i),
                        t: done,
                        ..s.r
                    };
                    s.h = Agent {
                        at: At::Task(i),
                        t: done,
                        ..s.h
                    };
                    s.wait = None;
                    s.rem &= !(1 << i);
                }
            }
            _ if self.cooperative(i) => {
                *s.agent(robot) = Agent {
                    at: At::Task(i),
                    t: arrive,
                    ..me
                };
                s.wait = Some(Wait {
                    robot,
                    task: i,
                    since: arrive,
                });
            }
            _ => {
                let done = arrive + self.dwell;
                *s.agent(robot) = Agent {
                    at: At::Task(i),
                    t: done,
                    ..me
                };
                s.rem &= !(1 << i);
                if robot && self.unaware() {
                    s.unseen |= 1 << i;
                }
                if let Some(w) = s.wait {
                    if !w.robot && !s.timed_out && done > w.since + self.wait_timeout {
                        // The human gave up waiting meanwhile and is free again.
                        let t = w.since + self.wait_timeout;
                        *s.agent(w.robot) = Agent {
                            at: At::Task(w.task),
                            t,
                            ..*s.agent(w.robot)
                        };
                        s.wait = None;
                        s.timed_out = true;
                        s.deferred |= 1 << w.task;
                    }
                }
            }
        }
        s
    }

    /// The best (exact) or a greedy completion of the schedule.
    fn rest(&self, s: State, exact: bool) -> f64 {
        if s.rem == 0 {
            return s.r.t.max(if s.h_walked { s.h_done } else { s.h.t });
        }
        // The agent who moves next: the one not waiting, else the one free first.
        let robot = match s.wait {
            Some(w) => !w.robot,
            None => s.r.t <= s.h.t,
        };
        if !robot && self.unaware() {
            if let Some(v) = self.rest_unaware_human(s, exact) {
                return v;
            }
        }
        let me = if robot { s.r } else { s.h };
        let only_coop = (0..self.n())
            .filter(|&j| s.rem & (1 << j) != 0)
            .all(|j| self.cooperative(j));
        let mut best = f64::INFINITY;
        let mut greedy: Option<(usize, f64)> = None;
        for i in 0..self.n() {
            if s.rem & (1 << i) == 0 {
                continue;
            }
            let coop = self.cooperative(i);
            let joining = s.wait.is_some_and(|w| w.task == i);
            // While the partner waits at a cooperative task, another cooperative one is no
            // option (both would wait).
            if coop && s.wait.is_some() && !joining {
                continue;
            }
            // The human comes back to a task it gave up on only when nothing else is left.
            if !robot && s.deferred & (1 << i) != 0 && s.rem & !(1 << i) != 0 {
                continue;
            }
            if exact {
                let next = self.go(s, robot, i);
                best = best.min(self.rest(next, true));
                if !robot && self.robot_may_leave(&s, i) {
                    best = best.min(self.rest(self.leave(next), true));
                }
                continue;
            }
            // Greedy: the nearest independent task; a cooperative one only to join the
            // partner, or when nothing else is left.
            if coop && !joining && !only_coop {
                continue;
            }
            let d = self.travel(&me, i);
            if greedy.is_none_or(|(_, b)| d < b) {
                greedy = Some((i, d));
            }
        }
        if let Some((i, _)) = greedy {
            // Greedy: the robot leaves at its time-out when the human is busy elsewhere.
            let next = self.go(s, robot, i);
            let next = if !robot && self.robot_may_leave(&s, i) {
                self.leave(next)
            } else {
                next
            };
            return self.rest(next, false);
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tasks() -> Vec<Task> {
        vec![
            Task {
                pos: [0.0, 0.0],
                kind: TaskKind::Independent,
            },
            Task {
                pos: [10.0, 0.0],
                kind: TaskKind::Independent,
            },
            Task {
                pos: [5.0, 5.0],
                kind: TaskKind::Cooperative,
            },
        ]
    }

    fn model<'a>(t: &'a [Task], d: &'a Euclidean) -> Model<'a> {
        Model {
            tasks: t,
            dist: d,
            robot_speed: 1.0,
            robot_leg: 0.0,
            human_speed: 1.0,
            dwell: 1.0,
            wait_timeout: 5.0,
            knowledge: Knowledge::OMNISCIENT,
            give_way_margin: 1.0,
        }
    }

    #[test]
    fn complementary_work_beats_following_the_human() {
        let t = tasks();
        let d = Euclidean(t.iter().map(|x| x.pos).collect());
        let m = model(&t, &d);
        // Robot near task 0, human near task 1, both heading to their own first: then the
        // cooperative task together.
        let own = m.makespan([1.0, 0.0], [9.0, 0.0], 0b111, 0, 1);
        let follow = m.makespan([1.0, 0.0], [9.0, 0.0], 0b111, 1, 1);
        assert!(own < follow, "own {own}, follow {follow}");
        // By hand: robot 1 m + 1 s dwell, then √50 ≈ 7.07 m to the cooperative task; human the
        // same: both arrive at 9.07 s, done at 10.07 s.
        assert!((own - (2.0 + 50f64.sqrt() + 1.0)).abs() < 1e-9, "{own}");
    }

    #[test]
    fn a_cooperative_task_waits_for_the_later_agent() {
        let t = tasks();
        let d = Euclidean(t.iter().map(|x| x.pos).collect());
        let m = model(&t, &d);
        // Only the cooperative task is left; the robot is 1 m away, the human 4 m.
        let v = m.makespan([5.0, 4.0], [5.0, 1.0], 0b100, 2, 2);
        assert!((v - 5.0).abs() < 1e-9, "{v}");
        // The expectation over a certain belief is that makespan.
        let e = m.expected_time([5.0, 4.0], [5.0, 1.0], 0b100, &[0.0, 0.0, 1.0], 2);
        assert!((e - 5.0).abs() < 1e-9, "{e}");
    }

    fn line(ps: &[(Point, TaskKind)]) -> Vec<Task> {
        ps.iter().map(|&(pos, kind)| Task { pos, kind }).collect()
    }

    #[test]
    fn the_human_turns_away_when_the_robot_finishes_its_task_first() {
        use TaskKind::Independent as I;
        let t = line(&[([0.0, 0.0], I), ([3.0, 0.0], I), ([-2.0, 3.0], I)]);
        let d = Euclidean(t.iter().map(|x| x.pos).collect());
        let m = model(&t, &d);
        // Both head for task 0: the robot (1 m away) does it by 2 s; the human (4 m away) is
        // half-way, at (−2, 0), and goes on to task 2 (3 m: done at 6 s) while the robot does
        // task 1 (3 m: done at 6 s). Had the human walked on to task 0 first it would be 8.6 s.
        let v = m.makespan([1.0, 0.0], [-4.0, 0.0], 0b111, 0, 0);
        assert!((v - 6.0).abs() < 1e-9, "{v}");
    }

    #[test]
    fn a_human_left_waiting_gives_up_and_does_other_work_first() {
        use TaskKind::{Cooperative as C, Independent as I};
        let t = line(&[([0.0, 0.0], I), ([10.0, 0.0], C), ([10.0, 5.0], I)]);
        let d = Euclidean(t.iter().map(|x| x.pos).collect());
        let m = model(&t, &d);
        // The human reaches the cooperative task at 1 s; the robot does task 0 (done at 2 s)
        // and cannot be there before 12 s, so the human gives up at 6 s, does task 2 (done at
        // 12 s) and comes back (17 s) to the robot waiting there: done at 18 s.
        let v = m.makespan([0.0, 1.0], [10.0, 1.0], 0b111, 0, 1);
        assert!((v - 18.0).abs() < 1e-9, "{v}");
    }

    #[test]
    fn the_human_turns_away_as_its_knowledge_lets_it() {
        use TaskKind::Independent as I;
        let t = line(&[([0.0, 0.0], I), ([3.0, 0.0], I), ([-2.0, 3.0], I)]);
        let d = Euclidean(t.iter().map(|x| x.pos).collect());
        let omni = model(&t, &d);
        // The race of the test above: the robot does task 0 by 2 s, the omniscient human turns
        // at (−2, 0): 6 s.
        let v = omni.makespan([1.0, 0.0], [-4.0, 0.0], 0b111, 0, 0);
        assert!((v - 6.0).abs() < 1e-9, "{v}");
        // A human who does not react walks on to task 0 (there at 4 s); the best is then the
        // robot to task 2 (√13 m: done at 6.6 s), the human to task 1 (3 m: done at 8 s).
        let unreactive = Model {
            knowledge: Knowledge::UNREACTIVE,
            ..model(&t, &d)
        };
        let v = unreactive.makespan([1.0, 0.0], [-4.0, 0.0], 0b111, 0, 0);
        assert!((v - 8.0).abs() < 1e-9, "{v}");
        // A human with a 1 m sight learns of it 1 m from the task (3 s), at (−1, 0): task 2
        // is √10 m away, the robot does task 1 (done at 6 s).
        let sight = Model {
            knowledge: Knowledge {
                sight_radius: Some(1.0),
                ..Knowledge::SIGHT
            },
            ..model(&t, &d)
        };
        let v = sight.makespan([1.0, 0.0], [-4.0, 0.0], 0b111, 0, 0);
        assert!((v - (3.0 + 10f64.sqrt() + 1.0)).abs() < 1e-9, "{v}");
        // A human who gives way leaves task 0 to the robot (1 m against 4 m) at once: it does
        // task 2 from (−4, 0) (√13 m), the robot tasks 0 and 1 (6 s).
        let give_way = Model {
            knowledge: Knowledge::GIVE_WAY,
            ..model(&t, &d)
        };
        let v = give_way.makespan([1.0, 0.0], [-4.0, 0.0], 0b111, 0, 0);
        assert!((v - 6.0).abs() < 1e-9, "{v}");
    }

    #[test]
    fn a_ghost_target_costs_the_walk_until_the_human_learns_of_it() {
        use TaskKind::Independent as I;
        let t = line(&[([0.0, 0.0], I), ([3.0, 0.0], I), ([-4.0, 6.0], I)]);
        let d = Euclidean(t.iter().map(|x| x.pos).collect());
        // Task 0 is done; the human at (−4, 0) heads for it anyway; the robot at (3, 1) does
        // task 1 (1 m: done at 2 s) and then task 2 if that is best.
        let unreactive = Model {
            knowledge: Knowledge::UNREACTIVE,
            ..model(&t, &d)
        };
        let v = unreactive.makespan([3.0, 1.0], [-4.0, 0.0], 0b110, 1, 0);
        // The human reaches task 0 at 4 s; the robot, free first (at 2 s), takes task 2 from
        // task 1 (√85 ≈ 9.2 m).
        let robot_way = 2.0 + 85f64.sqrt() + 1.0;
        assert!((v - robot_way).abs() < 1e-9, "{v}");
        // An omniscient human (it learns at once) starts for task 2 from where it is.
        let omni = model(&t, &d);
        let v0 = omni.makespan([3.0, 1.0], [-4.0, 0.0], 0b110, 1, 0);
        assert!((v0 - 7.0).abs() < 1e-9, "{v0}");
    }

    #[test]
    fn the_exact_search_is_no_worse_than_greedy() {
        let t: Vec<Task> = (0..7)
            .map(|k| Task {
                pos: [(k * 37 % 11) as f64, (k * 53 % 7) as f64],
                kind: if k == 3 {
                    TaskKind::Cooperative
                } else {
                    TaskKind::Independent
                },
            })
            .collect();
        let d = Euclidean(t.iter().map(|x| x.pos).collect());
        let m = model(&t, &d);
        let s = State {
            r: Agent {
                at: At::Point([0.0, 0.0]),
                t: 0.0,
                speed: 1.0,
                leg: 0.0,
            },
            h: Agent {
                at: At::Point([10.0, 6.0]),
                t: 0.0,
                speed: 1.0,
                leg: 0.0,
            },
            rem: 0b111_1111,
            wait: None,
            timed_out: false,
            deferred: 0,
            unseen: 0,
            h_walked: false,
            h_done: 0.0,
        };
        let exact = m.rest(s, true);
        let greedy = m.rest(s, false);
        assert!(exact <= greedy + 1e-9, "exact {exact}, greedy {greedy}");
        assert!(exact.is_finite());
    }
}
