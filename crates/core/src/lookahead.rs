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
//!   away from where it has got to by then (a human who sees the robot finish);
//! - the rest is done as well as both agents can (the joint optimum, not the human's own plan).
//!
//! The search uses only fixed-size stack state: it allocates nothing.

use crate::scene::Point;
use crate::task::{Task, TaskKind};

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
    /// The human's estimated speed, m/s.
    pub human_speed: f64,
    /// Time an agent (both, for a cooperative task) must stay at a task, seconds.
    pub dwell: f64,
    /// How long the human waits alone at a cooperative task before it turns to other work,
    /// seconds (the paper's 5 s); the model lets this happen once per schedule. The robot's
    /// own waits do not time out in the model: it leaves only by choice, when that is better.
    pub wait_timeout: f64,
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
        d / a.speed.max(1e-6)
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
        // The human's likely targets: the top three of the belief.
        let mut top = [(usize::MAX, 0.0f64); 3];
        for i in 0..self.n() {
            if remaining & (1 << i) == 0 {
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

    /// The makespan when the robot starts with `a` and the human with `g`.
    pub fn makespan(&self, robot: Point, human: Point, remaining: u64, a: usize, g: usize) -> f64 {
        let r = Agent {
            at: At::Point(robot),
            t: 0.0,
            speed: self.robot_speed,
        };
        let h = Agent {
            at: At::Point(human),
            t: 0.0,
            speed: self.human_speed,
        };
        let mut s = State {
            r,
            h,
            rem: remaining,
            wait: None,
            timed_out: false,
            deferred: 0,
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
        let turned = if done >= t_second {
            Agent {
                at: At::Task(a),
                t: done,
                ..second
            }
        } else {
            let At::Point(p) = second.at else {
                unreachable!("both start at points")
            };
            let q = self.tasks[a].pos;
            let f = done / t_second.max(1e-9);
            Agent {
                at: At::Point([p[0] + (q[0] - p[0]) * f, p[1] + (q[1] - p[1]) * f]),
                t: done,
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
            return s.r.t.max(s.h.t);
        }
        // The agent who moves next: the one not waiting, else the one free first.
        let robot = match s.wait {
            Some(w) => !w.robot,
            None => s.r.t <= s.h.t,
        };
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
            human_speed: 1.0,
            dwell: 1.0,
            wait_timeout: 5.0,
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
            },
            h: Agent {
                at: At::Point([10.0, 6.0]),
                t: 0.0,
                speed: 1.0,
            },
            rem: 0b111_1111,
            wait: None,
            timed_out: false,
            deferred: 0,
        };
        let exact = m.rest(s, true);
        let greedy = m.rest(s, false);
        assert!(exact <= greedy + 1e-9, "exact {exact}, greedy {greedy}");
        assert!(exact.is_finite());
    }
}
