//! Mode 2 for a team (issue 38, beyond the paper, whose future work it is): several humans,
//! each with its own intent belief ([`IntentBelief`]), and several robots whose targets one
//! [`TeamCoordinator`] picks.
//!
//! - [`Policy::Proposed`]: the paper's rules applied per robot, against every human whose belief
//!   is confident (ρ ≥ τ_intent): join a cooperative task a confident human heads for, else take
//!   the nearest independent task no confident human heads for, else follow; keep a target
//!   within r_commit; a wait at a cooperative task times out as in [`crate::intent`].
//! - [`Policy::NonCooperative`], the per-robot baseline: the nearest remaining task per robot,
//!   no intent model, with the same tie rule.
//! - The tie rule, for both: when more robots want a task than it takes (one; two for an
//!   `any_two` cooperative task no confident human heads for), the nearer (by path) keep it,
//!   ties to the lower index, and each other robot takes its next-best task under the same rules
//!   with that task excluded; repeated until no task is over-subscribed.
//! - [`Policy::Lookahead`]: a joint assignment of first tasks to the robots, the one whose
//!   expected makespan is least. The expectation is over the humans' likely targets (each
//!   human's top target, and its second when the belief gives it at least [`SCENARIO_MIN`]);
//!   the makespan of one assignment and one set of human targets is a greedy list schedule of
//!   every agent ([`TeamCoordinator::makespan`]): each agent, when free, takes the remaining
//!   task it finishes soonest, a cooperative task finishing when the agents it needs are both
//!   there. Each robot's candidates are its current target and its K nearest remaining tasks
//!   ([`JOINT_BUDGET`] sets K; every task when fewer); a robot within r_commit keeps its target; the
//!   current assignment is kept unless another saves the switching margin. It reuses the
//!   look-ahead's [`Distances`] and [`LookaheadParams`]; the one-robot [`crate::lookahead`]
//!   model and the knowledge posterior do not fit several agents of each kind, so the team
//!   model plans against omniscient humans.

use crate::intent::{
    CoordParams, IntentBelief, LookaheadParams, Policy, Reason, LOOKAHEAD_APPROACH,
};
use crate::lookahead::Distances;
use crate::scene::Point;
use crate::task::{Needs, Task, TaskKind};

/// Most tasks a team coordinator handles: the look-ahead's bit-set limit, declared there.
pub use crate::lookahead::MAX_TASKS;

/// Most robots, and most humans, a team coordinator handles.
pub const MAX_AGENTS: usize = 8;

/// Joint assignments the look-ahead may weigh per step: each robot considers its current
/// target and its K nearest remaining tasks, K the largest with (K + 1)^robots within this
/// budget (every task for one or two robots on up to 7 tasks; 3 for three robots).
pub const JOINT_BUDGET: usize = 64;

/// A human's second most likely target enters the look-ahead's expectation from this belief.
pub const SCENARIO_MIN: f64 = 0.15;

/// What the team coordinator sees at one step.
#[derive(Debug, Clone, Copy)]
pub struct TeamView<'a> {
    /// Every robot's position.
    pub robots: &'a [Point],
    /// Every human's position.
    pub humans: &'a [Point],
    /// Every human's intent belief (same order as `humans`).
    pub beliefs: &'a [IntentBelief],
    /// Which tasks are done.
    pub completed: &'a [bool],
    /// Seconds since the last step.
    pub dt: f64,
}

/// One robot's choice, kept across steps.
#[derive(Debug, Clone, Copy)]
struct RobotState {
    target: Option<usize>,
    /// Seconds waited at the current (cooperative) target.
    waited: f64,
    /// The cooperative task whose wait timed out, until released.
    given_up: Option<usize>,
    /// The nearest human's path distance to the waited-at task when the wait window began
    /// (the look-ahead's time-out rule).
    wait_start: f64,
}

/// Where an agent of the makespan model is.
#[derive(Debug, Clone, Copy)]
enum At {
    Point(usize),
    Task(usize),
}

/// An agent of the makespan model.
#[derive(Debug, Clone, Copy)]
struct Sched {
    at: At,
    t: f64,
    speed: f64,
    leg: f64,
    human: bool,
    first: Option<usize>,
    waiting: Option<usize>,
    idle: bool,
    /// Tasks this agent gave up waiting at (bit set).
    banned: u64,
}

/// The team's task choices: one target per robot.
pub struct TeamCoordinator {
    policy: Policy,
    params: CoordParams,
    look: LookaheadParams,
    tasks: Vec<Task>,
    needs: Vec<Needs>,
    robots: Vec<RobotState>,
    orders: Option<Vec<Vec<usize>>>,
    dist: Box<dyn Distances + Send + Sync>,
    between: Vec<f64>,
    human_speed: Vec<f64>,
    last_human: Vec<Option<Point>>,
    candidates: usize,
    out: Vec<(Option<usize>, Reason)>,
    /// Agent-to-task distances at this step (`agent * n + i`; robots first).
    a2t: Vec<f64>,
}

impl std::fmt::Debug for TeamCoordinator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TeamCoordinator")
            .field("policy", &self.policy)
            .field("robots", &self.robots)
            .field("orders", &self.orders)
            .finish_non_exhaustive()
    }
}

/// The largest K with (K + 1)^robots ≤ [`JOINT_BUDGET`] (at least 1).
fn candidates_for(robots: usize) -> usize {
    let mut k = 1;
    while (k + 2usize)
        .checked_pow(robots as u32)
        .is_some_and(|c| c <= JOINT_BUDGET)
    {
        k += 1;
    }
    k
}

fn bit(i: usize) -> u64 {
    1u64 << i
}

impl TeamCoordinator {
    /// A coordinator for `robots` robots and `humans` humans on `tasks`, `needs[i]` saying what
    /// cooperative task i needs (ignored for an independent one; missing entries: one human and
    /// one robot). Straight-line distances until [`TeamCoordinator::with_distances`].
    pub fn new(
        tasks: &[Task],
        needs: &[Needs],
        robots: usize,
        humans: usize,
        policy: Policy,
        params: CoordParams,
    ) -> Self {
        let n = tasks.len().min(MAX_TASKS);
        let look = LookaheadParams::default();
        let mut c = TeamCoordinator {
            policy,
            params,
            look,
            tasks: tasks[..n].to_vec(),
            needs: (0..n)
                .map(|i| needs.get(i).copied().unwrap_or_default())
                .collect(),
            robots: vec![
                RobotState {
                    target: None,
                    waited: 0.0,
                    given_up: None,
                    wait_start: f64::INFINITY,
                };
                robots.min(MAX_AGENTS)
            ],
            orders: None,
            dist: Box::new(crate::lookahead::Euclidean(
                tasks[..n].iter().map(|t| t.pos).collect(),
            )),
            between: Vec::new(),
            human_speed: vec![look.human_speed; humans.min(MAX_AGENTS)],
            last_human: vec![None; humans.min(MAX_AGENTS)],
            candidates: candidates_for(robots.max(1)),
            out: Vec::with_capacity(robots),
            a2t: Vec::new(),
        };
        c.fill_between();
        c
    }

    /// A coordinator whose robot k visits `orders[k]` (task indices) in order, waiting at a
    /// cooperative task until it is done, then stays (the hindsight ceiling).
    pub fn fixed(
        tasks: &[Task],
        needs: &[Needs],
        orders: Vec<Vec<usize>>,
        humans: usize,
        params: CoordParams,
    ) -> Self {
        let robots = orders.len();
        TeamCoordinator {
            orders: Some(orders),
            ..TeamCoordinator::new(tasks, needs, robots, humans, Policy::NonCooperative, params)
        }
    }

    /// Plans with these distances (path lengths around obstacles).
    pub fn with_distances(mut self, d: Box<dyn Distances + Send + Sync>) -> Self {
        self.dist = d;
        self.fill_between();
        self
    }

    /// Sets the look-ahead's parameters (speeds, dwell, switching margin).
    pub fn with_lookahead(mut self, look: LookaheadParams) -> Self {
        self.look = look;
        self.human_speed
            .iter_mut()
            .for_each(|v| *v = look.human_speed);
        self
    }

    /// Considers this many nearest tasks per robot in the joint look-ahead (default from
    /// [`JOINT_BUDGET`]; at least 1).
    pub fn with_candidates(mut self, k: usize) -> Self {
        self.candidates = k.max(1);
        self
    }

    fn fill_between(&mut self) {
        let n = self.tasks.len();
        self.between = (0..n * n)
            .map(|k| self.dist.between(k / n, k % n))
            .collect();
    }

    /// Every robot's current target.
    pub fn targets(&self) -> Vec<Option<usize>> {
        self.robots.iter().map(|r| r.target).collect()
    }

    /// The policy.
    pub fn policy(&self) -> Policy {
        self.policy
    }

    /// One decision for every robot; returns each robot's target and why, in robot order.
    pub fn step(&mut self, view: &TeamView) -> &[(Option<usize>, Reason)] {
        self.observe_humans(view);
        self.fill_a2t(view);
        let completed = view.completed;
        for st in self.robots.iter_mut() {
            if let Some(t) = st.target.filter(|&t| completed[t]) {
                if st.given_up.is_some_and(|g| g != t) {
                    st.given_up = None;
                }
                st.target = None;
                st.waited = 0.0;
            }
        }
        self.out.clear();
        if completed.iter().take(self.tasks.len()).all(|&c| c) {
            self.robots.iter_mut().for_each(|r| r.target = None);
            self.out.resize(self.robots.len(), (None, Reason::Done));
            return &self.out;
        }
        if self.orders.is_some() {
            self.step_orders(completed);
            return &self.out;
        }
        let goals = self.confident_goals(view);
        self.release_given_up(view, goals);
        let timed_out = self.count_waits(view, goals);
        let picks = match self.policy {
            Policy::Lookahead => self.joint(view, goals),
            _ => self.resolve(view, goals),
        };
        for (r, (pick, reason)) in picks.into_iter().enumerate() {
            let st = &mut self.robots[r];
            let reason = if pick == st.target {
                Reason::Keep
            } else if timed_out & bit(r) != 0 {
                Reason::WaitTimeout
            } else {
                reason
            };
            if pick != st.target {
                st.waited = 0.0;
            }
            st.target = pick;
            self.out.push((pick, reason));
        }
        &self.out
    }

    fn step_orders(&mut self, completed: &[bool]) {
        let orders = self.orders.as_ref().expect("called with orders");
        for (st, order) in self.robots.iter_mut().zip(orders) {
            let next = order.iter().copied().find(|&i| !completed[i]);
            let reason = if next == st.target {
                Reason::Keep
            } else {
                Reason::Order
            };
            st.target = next;
            self.out.push((next, reason));
        }
    }

    fn observe_humans(&mut self, view: &TeamView) {
        let g = self.look.speed_gamma;
        for (k, &h) in view.humans.iter().enumerate().take(self.human_speed.len()) {
            if let Some(prev) = self.last_human[k] {
                let v = crate::scene::distance(prev, h) / view.dt.max(1e-9);
                if view.dt > 0.0 && v > 0.05 && v.is_finite() {
                    self.human_speed[k] = (1.0 - g) * self.human_speed[k] + g * v;
                }
            }
            self.last_human[k] = Some(h);
        }
    }

    fn fill_a2t(&mut self, view: &TeamView) {
        let n = self.tasks.len();
        self.a2t.clear();
        for &p in view.robots.iter().chain(view.humans.iter()) {
            for i in 0..n {
                self.a2t.push(self.dist.to_task(p, i));
            }
        }
    }

    fn d_robot(&self, r: usize, i: usize) -> f64 {
        self.a2t[r * self.tasks.len() + i]
    }

    /// The tasks confident humans head for (bit set), and those two confident humans head for.
    fn confident_goals(&self, view: &TeamView) -> (u64, u64) {
        let (mut one, mut two) = (0u64, 0u64);
        if self.policy == Policy::NonCooperative {
            return (0, 0);
        }
        for b in view.beliefs {
            if let Some((g, rho)) = b.most_likely() {
                if rho >= self.params.tau && g < self.tasks.len() {
                    two |= one & bit(g);
                    one |= bit(g);
                }
            }
        }
        (one, two)
    }

    /// How many robots task `i` takes: one, or two for an `any_two` cooperative task no
    /// confident human heads for.
    fn capacity(&self, i: usize, goals: (u64, u64)) -> usize {
        let any_two = self.tasks[i].kind == TaskKind::Cooperative && self.needs[i] == Needs::AnyTwo;
        if any_two && goals.0 & bit(i) == 0 {
            2
        } else {
            1
        }
    }

    /// Whether a cooperative task a confident human heads for still needs a robot.
    fn needs_robot(&self, i: usize, goals: (u64, u64)) -> bool {
        self.tasks[i].kind == TaskKind::Cooperative
            && (self.needs[i] == Needs::HumanRobot || goals.1 & bit(i) == 0)
    }

    fn arrived(&self, r: usize, t: usize) -> bool {
        self.d_robot(r, t) <= self.params.arrive_radius
    }

    /// Releases each robot's given-up task as the one-robot coordinator does: done, the last
    /// one left, the robot reached another task, or (the paper's rules) a confident human heads
    /// for it.
    fn release_given_up(&mut self, view: &TeamView, goals: (u64, u64)) {
        let remaining = view.completed.iter().filter(|&&c| !c).count();
        for r in 0..self.robots.len() {
            let st = self.robots[r];
            let Some(g) = st.given_up else { continue };
            let reached_other = st.target.is_some_and(|t| t != g && self.arrived(r, t));
            let belief_says = self.policy != Policy::NonCooperative && goals.0 & bit(g) != 0;
            if view.completed[g] || remaining == 1 || reached_other || belief_says {
                self.robots[r].given_up = None;
            }
        }
    }

    /// Counts the waits at cooperative targets; a wait that times out with no confident human
    /// heading there gives the task up (bit set of the robots that did). For the joint
    /// look-ahead, as for the one-robot look-ahead, a human who has come closer (by
    /// [`LOOKAHEAD_APPROACH`] of path) during the window also keeps the robot waiting: a robot
    /// that gave up on a task a human was walking to would cross the arena for nothing.
    fn count_waits(&mut self, view: &TeamView, goals: (u64, u64)) -> u64 {
        let mut timed_out = 0u64;
        for r in 0..self.robots.len() {
            let Some(t) = self.robots[r].target else {
                continue;
            };
            if self.tasks[t].kind != TaskKind::Cooperative || !self.arrived(r, t) {
                self.robots[r].waited = 0.0;
                continue;
            }
            let m = self.robots.len();
            let nearest_human = (0..view.humans.len())
                .map(|k| self.a2t[(m + k) * self.tasks.len() + t])
                .fold(f64::INFINITY, f64::min);
            let st = &mut self.robots[r];
            if st.waited == 0.0 {
                st.wait_start = nearest_human;
            }
            st.waited += view.dt;
            if st.waited < self.params.wait_timeout {
                continue;
            }
            st.waited = 0.0;
            let approached = nearest_human < st.wait_start - LOOKAHEAD_APPROACH;
            let others = view
                .completed
                .iter()
                .enumerate()
                .any(|(i, &c)| !c && i != t);
            let look = self.policy == Policy::Lookahead;
            if goals.0 & bit(t) == 0 && others && !(look && approached) {
                st.given_up = Some(t);
                st.target = None;
                timed_out |= bit(r);
            }
        }
        timed_out
    }

    /// The nearest task to robot `r` among `ok`, ties to the lower index.
    fn nearest(&self, r: usize, ok: impl Fn(usize) -> bool) -> Option<usize> {
        let mut best: Option<(usize, f64)> = None;
        for i in 0..self.tasks.len() {
            if !ok(i) {
                continue;
            }
            let d = self.d_robot(r, i);
            if best.is_none_or(|(_, b)| d < b) {
                best = Some((i, d));
            }
        }
        best.map(|(i, _)| i)
    }

    /// Robot `r`'s choice under the per-robot rules, with the tasks of `excluded` taken by
    /// nearer robots.
    fn choose(
        &self,
        r: usize,
        view: &TeamView,
        goals: (u64, u64),
        excluded: u64,
    ) -> (Option<usize>, Reason) {
        let st = self.robots[r];
        let ok = |i: usize| !view.completed[i] && excluded & bit(i) == 0;
        let fresh = |i: usize| ok(i) && st.given_up != Some(i);
        let kept = st.target.filter(|&t| ok(t));
        if self.policy == Policy::Proposed {
            if let Some(t) = kept.filter(|&t| self.d_robot(r, t) <= self.params.r_commit) {
                return (Some(t), Reason::Keep);
            }
            if goals.0 != 0 {
                let indep = |i: usize| self.tasks[i].kind == TaskKind::Independent;
                let join = self.nearest(r, |i| {
                    fresh(i) && goals.0 & bit(i) != 0 && self.needs_robot(i, goals)
                });
                if let Some(j) = join {
                    return (Some(j), Reason::JoinCooperative);
                }
                if let Some(c) = self.nearest(r, |i| fresh(i) && indep(i) && goals.0 & bit(i) == 0)
                {
                    return (Some(c), Reason::Complement);
                }
                if let Some(f) = self.nearest(r, |i| fresh(i) && indep(i)) {
                    return (Some(f), Reason::Follow);
                }
            }
        }
        if let Some(t) = kept {
            return (Some(t), Reason::Keep);
        }
        match self.nearest(r, fresh).or_else(|| self.nearest(r, ok)) {
            Some(i) => (Some(i), Reason::Nearest),
            None => (None, Reason::Keep),
        }
    }

    /// The per-robot rules with the tie rule (see the module docs).
    fn resolve(&self, view: &TeamView, goals: (u64, u64)) -> Vec<(Option<usize>, Reason)> {
        let m = self.robots.len();
        let mut excluded = vec![0u64; m];
        let mut picks: Vec<(Option<usize>, Reason)> =
            (0..m).map(|r| self.choose(r, view, goals, 0)).collect();
        for _ in 0..=(m * self.tasks.len()) {
            let losers = self.over_subscribed(&picks, goals);
            if losers.is_empty() {
                break;
            }
            for (r, t) in losers {
                excluded[r] |= bit(t);
                picks[r] = self.choose(r, view, goals, excluded[r]);
            }
        }
        picks
    }

    /// The robots that lose a tie: for each task wanted by more robots than it takes, all but
    /// the nearest (ties to the lower index), with the task.
    fn over_subscribed(
        &self,
        picks: &[(Option<usize>, Reason)],
        goals: (u64, u64),
    ) -> Vec<(usize, usize)> {
        let mut losers = Vec::new();
        for t in 0..self.tasks.len() {
            let mut want: Vec<usize> = (0..picks.len())
                .filter(|&r| picks[r].0 == Some(t))
                .collect();
            let cap = self.capacity(t, goals);
            if want.len() <= cap {
                continue;
            }
            want.sort_by(|&a, &b| self.d_robot(a, t).total_cmp(&self.d_robot(b, t)));
            losers.extend(want[cap..].iter().map(|&r| (r, t)));
        }
        losers
    }

    /// Each robot's candidate first tasks for the joint look-ahead.
    fn joint_candidates(&self, view: &TeamView) -> Vec<Vec<Option<usize>>> {
        let n = self.tasks.len();
        (0..self.robots.len())
            .map(|r| {
                let st = self.robots[r];
                let ok = |i: usize| !view.completed[i] && st.given_up != Some(i);
                if let Some(t) = st.target.filter(|&t| ok(t)) {
                    if self.d_robot(r, t) <= self.params.r_commit {
                        return vec![Some(t)];
                    }
                }
                let mut open: Vec<usize> = (0..n).filter(|&i| ok(i)).collect();
                if open.is_empty() {
                    open = (0..n).filter(|&i| !view.completed[i]).collect();
                }
                open.sort_by(|&a, &b| {
                    self.d_robot(r, a)
                        .total_cmp(&self.d_robot(r, b))
                        .then(a.cmp(&b))
                });
                let mut c: Vec<Option<usize>> = Vec::new();
                if let Some(t) = st.target.filter(|t| open.contains(t)) {
                    c.push(Some(t));
                }
                for &i in open.iter().take(self.candidates) {
                    if !c.contains(&Some(i)) {
                        c.push(Some(i));
                    }
                }
                if c.is_empty() {
                    c.push(None);
                }
                c
            })
            .collect()
    }

    /// Whether an assignment respects every task's capacity.
    fn feasible(&self, assign: &[Option<usize>], goals: (u64, u64)) -> bool {
        assign.iter().enumerate().all(|(r, a)| {
            a.is_none_or(|t| {
                let same = assign[..r].iter().filter(|&&b| b == Some(t)).count();
                same < self.capacity(t, goals)
            })
        })
    }

    /// The joint look-ahead: the feasible assignment of candidates with the least expected
    /// makespan; the current one unless that saves the switching margin.
    fn joint(&self, view: &TeamView, goals: (u64, u64)) -> Vec<(Option<usize>, Reason)> {
        let cands = self.joint_candidates(view);
        let scen = self.scenarios(view);
        let m = cands.len();
        let mut idx = vec![0usize; m];
        let mut assign: Vec<Option<usize>> = cands.iter().map(|c| c[0]).collect();
        let mut best: Option<(Vec<Option<usize>>, f64)> = None;
        loop {
            for r in 0..m {
                assign[r] = cands[r][idx[r]];
            }
            if self.feasible(&assign, goals) {
                let e = self.expected_over(view, &assign, &scen);
                if best.as_ref().is_none_or(|(_, b)| e < *b) {
                    best = Some((assign.clone(), e));
                }
            }
            // Mixed-radix increment.
            let mut r = 0;
            while r < m {
                idx[r] += 1;
                if idx[r] < cands[r].len() {
                    break;
                }
                idx[r] = 0;
                r += 1;
            }
            if r == m {
                break;
            }
        }
        let current: Vec<Option<usize>> = self
            .robots
            .iter()
            .map(|s| s.target.filter(|&t| !view.completed[t]))
            .collect();
        let keep = current.iter().all(|c| c.is_some()) && self.feasible(&current, goals);
        let pick = match best {
            Some((a, e)) if keep => {
                let now = self.expected_over(view, &current, &scen);
                if e <= now - self.look.switch_margin {
                    a
                } else {
                    current
                }
            }
            Some((a, _)) => a,
            None => self.resolve(view, goals).into_iter().map(|p| p.0).collect(),
        };
        pick.into_iter().map(|p| (p, Reason::Lookahead)).collect()
    }

    /// Each human's likely targets with their weights: the top one, and the second when its
    /// belief reaches [`SCENARIO_MIN`], renormalised.
    fn scenarios(&self, view: &TeamView) -> Vec<Vec<(Option<usize>, f64)>> {
        view.beliefs
            .iter()
            .map(|b| {
                let p = b.probabilities();
                let mut order: Vec<usize> = (0..p.len().min(self.tasks.len()))
                    .filter(|&i| !view.completed[i] && p[i] > 0.0)
                    .collect();
                order.sort_by(|&a, &c| p[c].total_cmp(&p[a]).then(a.cmp(&c)));
                let mut s: Vec<(Option<usize>, f64)> = Vec::new();
                for (k, &i) in order.iter().take(2).enumerate() {
                    if k == 0 || p[i] >= SCENARIO_MIN {
                        s.push((Some(i), p[i]));
                    }
                }
                let z: f64 = s.iter().map(|x| x.1).sum();
                if s.is_empty() || z <= 0.0 {
                    return vec![(None, 1.0)];
                }
                s.iter_mut().for_each(|x| x.1 /= z);
                s
            })
            .collect()
    }

    /// The expected makespan of `assign` over the humans' scenarios.
    fn expected_over(
        &self,
        view: &TeamView,
        assign: &[Option<usize>],
        scen: &[Vec<(Option<usize>, f64)>],
    ) -> f64 {
        let h = scen.len();
        let mut idx = vec![0usize; h];
        let mut targets = vec![None; h];
        let mut total = 0.0;
        loop {
            let mut w = 1.0;
            for k in 0..h {
                let (t, p) = scen[k][idx[k]];
                targets[k] = t;
                w *= p;
            }
            total += w * self.makespan(view, assign, &targets);
            let mut k = 0;
            while k < h {
                idx[k] += 1;
                if idx[k] < scen[k].len() {
                    break;
                }
                idx[k] = 0;
                k += 1;
            }
            if k == h {
                break;
            }
        }
        total
    }

    /// The expected makespan of a joint assignment (robot k first heads for `assign[k]`) over
    /// the humans' likely targets: the objective the joint look-ahead minimises.
    pub fn expected_makespan(&mut self, view: &TeamView, assign: &[Option<usize>]) -> f64 {
        self.fill_a2t(view);
        let scen = self.scenarios(view);
        self.expected_over(view, assign, &scen)
    }

    /// The makespan of a greedy list schedule in which robot k first heads for `robots[k]` and
    /// human k for `humans[k]` (see the module docs), seconds from now.
    pub fn makespan(
        &self,
        view: &TeamView,
        robots: &[Option<usize>],
        humans: &[Option<usize>],
    ) -> f64 {
        let mut ags = self.schedule_agents(view, robots, humans);
        let mut rem = 0u64;
        for (i, &c) in view.completed.iter().enumerate().take(self.tasks.len()) {
            if !c {
                rem |= bit(i);
            }
        }
        let mut waiting_at: [Option<(usize, f64)>; MAX_TASKS] = [None; MAX_TASKS];
        let mut makespan = self.first_moves(&mut ags, &mut rem);
        let guard = 4 * (self.tasks.len() + ags.len()) + 8;
        for _ in 0..guard {
            if rem == 0 {
                return makespan;
            }
            let timeout = self.params.wait_timeout;
            if let Some(a) = Self::next_human_timeout(&ags, timeout) {
                // A human waiting alone gives up first: it leaves for other work, as the
                // simulated human does, and comes back only when nothing else is left.
                let i = ags[a].waiting.expect("a waiting human");
                waiting_at[i] = None;
                ags[a].waiting = None;
                ags[a].t += timeout;
                ags[a].banned |= bit(i);
                continue;
            }
            let Some(a) = Self::next_free(&ags) else {
                if !Self::release_longest_wait(&mut ags, &mut waiting_at, self.params.wait_timeout)
                {
                    break;
                }
                continue;
            };
            match self.pick(&ags, a, rem, &waiting_at) {
                None => ags[a].idle = true,
                Some((i, arrive)) => self.apply(
                    &mut ags,
                    a,
                    i,
                    arrive,
                    &mut rem,
                    &mut waiting_at,
                    &mut makespan,
                ),
            }
        }
        // Tasks no agents can finish: a large, finite penalty keeps the comparison ordered.
        makespan + 1e3 * f64::from(rem.count_ones())
    }

    /// The agents' first moves to independent tasks: where several head for one, the first to
    /// arrive does it and the others learn of it when it is done, there (they walked for
    /// nothing); returns the latest of these completions. Cooperative first tasks are left to
    /// the schedule.
    fn first_moves(&self, ags: &mut [Sched], rem: &mut u64) -> f64 {
        let mut makespan = 0.0f64;
        for f in 0..self.tasks.len() {
            if *rem & bit(f) == 0 || self.tasks[f].kind != TaskKind::Independent {
                continue;
            }
            let mut winner: Option<(usize, f64)> = None;
            for (k, a) in ags.iter().enumerate() {
                if a.first == Some(f) {
                    let arrive = a.t + self.travel(a, f);
                    if winner.is_none_or(|(_, b)| arrive < b) {
                        winner = Some((k, arrive));
                    }
                }
            }
            let Some((_, arrive)) = winner else { continue };
            let done = arrive + self.look.dwell;
            for a in ags.iter_mut().filter(|a| a.first == Some(f)) {
                a.first = None;
                a.at = At::Task(f);
                a.t = done;
            }
            *rem &= !bit(f);
            makespan = makespan.max(done);
        }
        makespan
    }

    fn schedule_agents(
        &self,
        view: &TeamView,
        robots: &[Option<usize>],
        humans: &[Option<usize>],
    ) -> Vec<Sched> {
        let leg = if self.look.robot_accel > 0.0 && self.look.robot_accel.is_finite() {
            self.look.robot_speed / self.look.robot_accel
        } else {
            0.0
        };
        let mut ags = Vec::with_capacity(view.robots.len() + view.humans.len());
        for k in 0..view.robots.len() {
            ags.push(Sched {
                at: At::Point(k),
                t: 0.0,
                speed: self.look.robot_speed,
                leg,
                human: false,
                first: robots.get(k).copied().flatten(),
                waiting: None,
                idle: false,
                banned: 0,
            });
        }
        for k in 0..view.humans.len() {
            let speed = self
                .human_speed
                .get(k)
                .copied()
                .unwrap_or(self.look.human_speed);
            ags.push(Sched {
                at: At::Point(view.robots.len() + k),
                t: 0.0,
                speed: speed.max(self.look.min_human_speed),
                leg: 0.0,
                human: true,
                first: humans.get(k).copied().flatten(),
                waiting: None,
                idle: false,
                banned: 0,
            });
        }
        ags
    }

    /// A waiting human whose wait times out before any free agent's next move.
    fn next_human_timeout(ags: &[Sched], timeout: f64) -> Option<usize> {
        let free = ags
            .iter()
            .filter(|a| !a.idle && a.waiting.is_none())
            .map(|a| a.t)
            .fold(f64::INFINITY, f64::min);
        let mut best: Option<(usize, f64)> = None;
        for (k, a) in ags.iter().enumerate() {
            let due = a.t + timeout;
            if a.human && a.waiting.is_some() && due < free && best.is_none_or(|(_, b)| due < b) {
                best = Some((k, due));
            }
        }
        best.map(|(k, _)| k)
    }

    fn next_free(ags: &[Sched]) -> Option<usize> {
        let mut best: Option<usize> = None;
        for (k, a) in ags.iter().enumerate() {
            if a.idle || a.waiting.is_some() {
                continue;
            }
            if best.is_none_or(|b| a.t < ags[b].t) {
                best = Some(k);
            }
        }
        best
    }

    /// No agent is free: the one that has waited longest gives up after the wait time-out.
    fn release_longest_wait(
        ags: &mut [Sched],
        waiting_at: &mut [Option<(usize, f64)>; MAX_TASKS],
        timeout: f64,
    ) -> bool {
        let mut best: Option<(usize, f64)> = None;
        for (i, w) in waiting_at.iter().enumerate() {
            if let Some((_, since)) = w {
                if best.is_none_or(|(_, b)| *since < b) {
                    best = Some((i, *since));
                }
            }
        }
        let Some((i, since)) = best else {
            return false;
        };
        let (a, _) = waiting_at[i].take().expect("found above");
        ags[a].waiting = None;
        ags[a].t = since + timeout;
        ags[a].banned |= bit(i);
        true
    }

    fn travel(&self, a: &Sched, i: usize) -> f64 {
        let n = self.tasks.len();
        let d = match a.at {
            At::Point(k) => self.a2t[k * n + i],
            At::Task(j) if j == i => 0.0,
            At::Task(j) => self.between[j * n + i],
        };
        if d > 0.0 {
            d / a.speed.max(1e-6) + a.leg
        } else {
            0.0
        }
    }

    fn compatible(&self, i: usize, a: &Sched, b: &Sched) -> bool {
        self.needs[i] == Needs::AnyTwo || a.human != b.human
    }

    /// Agent `a`'s next task and its arrival time: its first task while it remains, else the
    /// remaining task it finishes soonest.
    fn pick(
        &self,
        ags: &[Sched],
        a: usize,
        rem: u64,
        waiting_at: &[Option<(usize, f64)>; MAX_TASKS],
    ) -> Option<(usize, f64)> {
        let me = &ags[a];
        if let Some(f) = me.first.filter(|&f| rem & bit(f) != 0) {
            return Some((f, me.t + self.travel(me, f)));
        }
        let mut best: Option<(usize, f64, f64)> = None;
        for (i, waiter) in waiting_at.iter().enumerate().take(self.tasks.len()) {
            if rem & bit(i) == 0 || me.banned & bit(i) != 0 {
                continue;
            }
            let arrive = me.t + self.travel(me, i);
            let finish = if self.tasks[i].kind == TaskKind::Independent {
                arrive
            } else if let Some((w, since)) = *waiter {
                if !self.compatible(i, me, &ags[w]) {
                    continue;
                }
                arrive.max(since)
            } else {
                // The soonest partner that could come: another free agent of a kind it needs.
                let partner = ags
                    .iter()
                    .enumerate()
                    .filter(|(k, b)| {
                        *k != a && !b.idle && b.waiting.is_none() && self.compatible(i, me, b)
                    })
                    .map(|(_, b)| b.t + self.travel(b, i))
                    .fold(f64::INFINITY, f64::min);
                if !partner.is_finite() {
                    continue;
                }
                arrive.max(partner)
            };
            if best.is_none_or(|(_, _, b)| finish < b) {
                best = Some((i, arrive, finish));
            }
        }
        best.map(|(i, arrive, _)| (i, arrive))
    }

    #[allow(clippy::too_many_arguments)] // the schedule's state, updated in place
    fn apply(
        &self,
        ags: &mut [Sched],
        a: usize,
        i: usize,
        arrive: f64,
        rem: &mut u64,
        waiting_at: &mut [Option<(usize, f64)>; MAX_TASKS],
        makespan: &mut f64,
    ) {
        ags[a].first = None;
        ags[a].at = At::Task(i);
        let dwell = self.look.dwell;
        if self.tasks[i].kind == TaskKind::Independent {
            ags[a].t = arrive + dwell;
            *rem &= !bit(i);
            *makespan = makespan.max(ags[a].t);
            return;
        }
        match waiting_at[i] {
            Some((w, since)) if self.compatible(i, &ags[a], &ags[w]) => {
                let done = arrive.max(since) + dwell;
                waiting_at[i] = None;
                *rem &= !bit(i);
                for k in [a, w] {
                    ags[k].t = done;
                    ags[k].waiting = None;
                    ags[k].banned = 0;
                }
                *makespan = makespan.max(done);
            }
            // Someone who cannot be its partner waits there already: a human waits too, then
            // gives up; a robot turns away at once.
            Some(_) if ags[a].human => {
                ags[a].t = arrive + self.params.wait_timeout;
                ags[a].banned |= bit(i);
            }
            Some(_) => ags[a].t = arrive,
            None => {
                waiting_at[i] = Some((a, arrive));
                ags[a].waiting = Some(i);
                ags[a].t = arrive;
            }
        }
    }
}
