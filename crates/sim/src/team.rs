//! The team simulator (issue 38, beyond the paper): several humans and several robots in one
//! 100 Hz world, from a layout with `humans: […]` and `robots: […]`.
//!
//! Each step: every human model picks its goal and moves (seeing the robot that heads for its
//! goal, or else the nearest robot, for giving way); each human's own intent belief is updated
//! from its position; the [`TeamCoordinator`] picks every robot's target (the paper's rules per
//! robot, the per-robot baseline, or the joint look-ahead; [`coplan_core::team`]) and the robots
//! move; then tasks are finished: an independent one by any agent dwelling on it, a cooperative
//! one by the agents it needs ([`Needs`]: one human and one robot, or any two) dwelling on it at
//! once. The agents, their limits, the human patterns and operators are the one-human world's
//! ([`crate::World`]); human k is seeded with `seed + 7919·k` and gets operator `operator` for
//! even k and the other one for odd k.

use std::sync::Arc;

use coplan_core::intent::{CoordParams, IntentBelief, IntentParams, LookaheadParams, Policy};
use coplan_core::intent::{Reason, Task, TaskKind};
use coplan_core::lookahead::Distances;
use coplan_core::scene::distance as dist;
use coplan_core::scene::Point;
use coplan_core::task::Needs;
use coplan_core::team::{TeamCoordinator, TeamView};

use crate::common::{intent_metrics, IntentMetrics, DT, ROBOT_LIMITS};
use crate::human::{operator, Human, HumanModel, Operator, Pattern, RobotView};
use crate::layout::Layout;
use crate::motion::{Agent, Limits, PathDistances, Planner};
use crate::SimError;

/// One agent of a team.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum AgentId {
    /// Robot k (from 0, in the layout's order).
    Robot(usize),
    /// Human k (from 0).
    Human(usize),
}

impl AgentId {
    /// `robot0`, `human1`, ….
    pub fn name(self) -> String {
        match self {
            AgentId::Robot(k) => format!("robot{k}"),
            AgentId::Human(k) => format!("human{k}"),
        }
    }
}

/// A task finished in a team episode.
#[derive(Debug, Clone, PartialEq)]
pub struct TeamCompletion {
    /// Task index.
    pub task: usize,
    /// Time, seconds.
    pub time: f64,
    /// Who did it, robots first, each in index order.
    pub by: Vec<AgentId>,
}

/// Everything that defines one team episode.
#[derive(Debug, Clone)]
pub struct TeamEpisode {
    /// The layout.
    pub layout: Layout,
    /// Every human's pattern.
    pub patterns: Vec<Pattern>,
    /// Every human's operator number (1 or 2).
    pub operator_ids: Vec<u8>,
    /// The robots' policy.
    pub policy: Policy,
    /// The seed of the human models.
    pub seed: u64,
    /// Intent-belief parameters (every human's belief).
    pub intent: IntentParams,
    /// Every robot's limits.
    pub robot: Limits,
    /// What every simulated human knows and how it reacts to the robots.
    pub human_model: HumanModel,
    /// Fixed task orders per robot instead of the policy (the hindsight ceiling).
    pub robot_orders: Option<Vec<Vec<usize>>>,
    /// The look-ahead's parameters (robot speed and dwell follow the episode's).
    pub lookahead: LookaheadParams,
    operators: Vec<Operator>,
    planner: Planner,
    distances: Arc<PathDistances>,
}

impl TeamEpisode {
    /// A team episode: every human with `pattern`, operators alternating from `operator_id`.
    /// Checks that every task is reachable from every start.
    pub fn new(
        layout: &Layout,
        pattern: Pattern,
        operator_id: u8,
        policy: Policy,
        seed: u64,
    ) -> Result<TeamEpisode, SimError> {
        let humans = layout.human_starts().len();
        operator(operator_id).ok_or(SimError::UnknownOperator(operator_id))?;
        let operator_ids: Vec<u8> = (0..humans)
            .map(|k| {
                if k % 2 == 0 {
                    operator_id
                } else {
                    3 - operator_id
                }
            })
            .collect();
        let operators = operator_ids
            .iter()
            .map(|&o| operator(o).ok_or(SimError::UnknownOperator(o)))
            .collect::<Result<Vec<_>, _>>()?;
        let planner = Planner::new(layout)?;
        let starts = [
            ("robot", layout.robot_starts()),
            ("human", layout.human_starts()),
        ];
        for t in &layout.tasks {
            for (agent, from) in &starts {
                if from.iter().any(|&p| planner.path(p, t.pos).is_none()) {
                    return Err(SimError::Unreachable {
                        task: t.id.clone(),
                        agent,
                    });
                }
            }
        }
        let positions: Vec<Point> = layout.tasks.iter().map(|t| t.pos).collect();
        let distances = Arc::new(PathDistances::new(&planner, &positions));
        Ok(TeamEpisode {
            layout: layout.clone(),
            patterns: vec![pattern; humans],
            operator_ids,
            policy,
            seed,
            intent: IntentParams::default(),
            robot: ROBOT_LIMITS,
            human_model: HumanModel::default(),
            robot_orders: None,
            lookahead: LookaheadParams {
                robot_speed: ROBOT_LIMITS.speed,
                robot_accel: ROBOT_LIMITS.accel,
                dwell: layout.dwell,
                ..LookaheadParams::default()
            },
            operators,
            planner,
            distances,
        })
    }

    /// Replaces every human's knowledge model.
    pub fn with_human_model(mut self, model: HumanModel) -> TeamEpisode {
        self.human_model = model;
        self
    }

    /// Replaces the intent parameters (validated).
    pub fn with_intent(mut self, intent: IntentParams) -> Result<TeamEpisode, SimError> {
        intent.validate()?;
        self.intent = intent;
        Ok(self)
    }

    /// Replaces the policy by fixed task orders, one per robot (task indices, each at most
    /// once over all robots).
    pub fn with_robot_orders(mut self, orders: Vec<Vec<usize>>) -> Result<TeamEpisode, SimError> {
        let n = self.layout.tasks.len();
        let robots = self.layout.robot_starts().len();
        let bad = |reason: String| SimError::Invalid {
            field: "robot orders".into(),
            reason,
        };
        if orders.len() != robots {
            return Err(bad(format!("{} orders for {robots} robots", orders.len())));
        }
        let mut seen = vec![false; n];
        for &i in orders.iter().flatten() {
            if i >= n || seen[i] {
                return Err(bad(format!("task index {i} is out of range or repeated")));
            }
            seen[i] = true;
        }
        self.robot_orders = Some(orders);
        Ok(self)
    }

    /// Path distances from anywhere to every task.
    pub fn distances(&self) -> &Arc<PathDistances> {
        &self.distances
    }
}

/// The outcome of a team episode.
#[derive(Debug, Clone, PartialEq)]
pub struct TeamResult {
    /// Time of the last completion (or the time limit), seconds.
    pub completion_time: f64,
    /// Whether the time limit was reached first.
    pub timed_out: bool,
    /// Every agent's distance, metres.
    pub total_distance: f64,
    /// Each robot's distance, metres.
    pub robot_distances: Vec<f64>,
    /// Each human's distance, metres.
    pub human_distances: Vec<f64>,
    /// Finished tasks in order.
    pub completions: Vec<TeamCompletion>,
    /// Each human's intent metrics (its own belief against the tasks it took part in).
    pub intent: Vec<IntentMetrics>,
    /// Steps simulated.
    pub steps: usize,
}

impl TeamResult {
    /// The intent metrics averaged over the humans (each human's steps weigh alike).
    pub fn mean_intent(&self) -> IntentMetrics {
        let k = self.intent.len().max(1) as f64;
        IntentMetrics {
            avg_true_prob: self.intent.iter().map(|m| m.avg_true_prob).sum::<f64>() / k,
            top1: self.intent.iter().map(|m| m.top1).sum::<f64>() / k,
            steps: self.intent.iter().map(|m| m.steps).sum(),
        }
    }
}

/// A running team episode, stepped one 10 ms tick at a time.
pub struct TeamWorld<'e> {
    ep: &'e TeamEpisode,
    tasks: Vec<Task>,
    needs: Vec<Needs>,
    humans: Vec<Human>,
    /// The human-driven agents.
    pub h_agents: Vec<Agent>,
    /// The robots.
    pub r_agents: Vec<Agent>,
    beliefs: Vec<IntentBelief>,
    coord: TeamCoordinator,
    completed: Vec<bool>,
    /// Seconds each agent has dwelt on each task (`agent * n + i`, robots first).
    dwell: Vec<f64>,
    completions: Vec<TeamCompletion>,
    h_planned: Vec<Option<Option<usize>>>,
    r_planned: Vec<Option<Option<usize>>>,
    targets: Vec<(Option<usize>, Reason)>,
    /// Per human, the most likely task after each step, and the beliefs (`step * n + i`).
    argmax: Vec<Vec<Option<usize>>>,
    history: Vec<Vec<f64>>,
    step: usize,
    t: f64,
    /// The robots are driven from outside (a ROS planner's goals), not by the coordinator.
    external: bool,
}

impl<'e> TeamWorld<'e> {
    /// The world at time 0.
    pub fn new(ep: &'e TeamEpisode) -> TeamWorld<'e> {
        let layout = &ep.layout;
        let tasks = layout.core_tasks();
        let needs: Vec<Needs> = layout
            .needs()
            .iter()
            .map(|x| x.unwrap_or_default())
            .collect();
        let positions: Vec<Point> = tasks.iter().map(|t| t.pos).collect();
        let (hs, rs) = (layout.human_starts(), layout.robot_starts());
        let params = CoordParams {
            tau: ep.intent.tau_intent,
            r_commit: layout.r_commit,
            wait_timeout: layout.wait_timeout,
            arrive_radius: layout.completion_radius,
        };
        let coord = match &ep.robot_orders {
            Some(o) => TeamCoordinator::fixed(&tasks, &needs, o.clone(), hs.len(), params),
            None => TeamCoordinator::new(&tasks, &needs, rs.len(), hs.len(), ep.policy, params)
                .with_distances(Box::new(ep.distances.clone()))
                .with_lookahead(LookaheadParams {
                    robot_speed: ep.robot.speed,
                    robot_accel: ep.robot.accel,
                    ..ep.lookahead
                }),
        };
        let humans = hs
            .iter()
            .enumerate()
            .map(|(k, &s)| {
                let seed = ep.seed.wrapping_add(7919 * k as u64);
                Human::new(&tasks, s, ep.patterns[k], ep.operators[k], seed)
                    .with_model(ep.human_model)
            })
            .collect();
        let n = tasks.len();
        TeamWorld {
            ep,
            needs,
            humans,
            h_agents: (0..hs.len())
                .map(|k| Agent::new(hs[k], ep.operators[k].limits))
                .collect(),
            r_agents: rs.iter().map(|&s| Agent::new(s, ep.robot)).collect(),
            beliefs: vec![IntentBelief::new(&positions, ep.intent); hs.len()],
            coord,
            completed: vec![false; n],
            dwell: vec![0.0; (hs.len() + rs.len()) * n],
            completions: Vec::new(),
            h_planned: vec![None; hs.len()],
            r_planned: vec![None; rs.len()],
            targets: vec![(None, Reason::Keep); rs.len()],
            argmax: vec![Vec::new(); hs.len()],
            history: vec![Vec::new(); hs.len()],
            step: 0,
            t: 0.0,
            external: false,
            tasks,
        }
    }

    /// Hands every robot to an outside planner (the ROS team planner): the coordinator is no
    /// longer consulted, each robot stands still until [`TeamWorld::command_robot_goal`].
    pub fn drive_robots_externally(&mut self) {
        self.external = true;
        for (r, a) in self.r_agents.iter_mut().enumerate() {
            a.clear_path();
            self.targets[r] = (None, Reason::Keep);
        }
    }

    /// An outside planner's goal for robot `r`: it flies there around the layout's obstacles.
    /// Returns `false` (and stops the robot) when no path reaches it, or when `r` is not a
    /// robot of the layout or the robots are not driven externally.
    pub fn command_robot_goal(&mut self, r: usize, goal: Point) -> bool {
        if !self.external || r >= self.r_agents.len() {
            return false;
        }
        match self.ep.planner.path(self.r_agents[r].pos, goal) {
            Some(p) => {
                self.r_agents[r].set_path(p);
                true
            }
            None => {
                self.r_agents[r].clear_path();
                false
            }
        }
    }

    /// Simulated time, seconds.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Whether every task is done or the time limit is reached.
    pub fn finished(&self) -> bool {
        self.completed.iter().all(|&c| c)
            || self.step >= (self.ep.layout.time_limit / DT).ceil() as usize
    }

    /// Which tasks are done.
    pub fn completed(&self) -> &[bool] {
        &self.completed
    }

    /// Every robot's target and why.
    pub fn robot_targets(&self) -> &[(Option<usize>, Reason)] {
        &self.targets
    }

    /// Every human's current goal.
    pub fn human_goals(&self) -> Vec<Option<usize>> {
        self.humans.iter().map(|h| h.goal()).collect()
    }

    /// Human k's belief over tasks.
    pub fn belief(&self, k: usize) -> &[f64] {
        self.beliefs[k].probabilities()
    }

    /// Finished tasks so far.
    pub fn completions(&self) -> &[TeamCompletion] {
        &self.completions
    }

    /// What human k sees of the robots: the robot heading for its goal (the nearest such), or
    /// else the nearest robot, with its target.
    fn robot_view(&self, k: usize) -> RobotView {
        let d = self.ep.distances.as_ref();
        let goal = self.humans[k].goal();
        let h = self.h_agents[k].pos;
        let by = |r: &usize| match self.targets[*r].0 {
            Some(t) if Some(t) == goal => (0, d.to_task(self.r_agents[*r].pos, t)),
            _ => (1, dist(self.r_agents[*r].pos, h)),
        };
        let pick = (0..self.r_agents.len()).min_by(|a, b| {
            let (x, y) = (by(a), by(b));
            x.0.cmp(&y.0).then(x.1.total_cmp(&y.1))
        });
        RobotView {
            target: pick.and_then(|r| {
                self.targets[r]
                    .0
                    .map(|t| (t, d.to_task(self.r_agents[r].pos, t)))
            }),
        }
    }

    fn step_humans(&mut self) {
        let ep = self.ep;
        let layout = &ep.layout;
        for k in 0..self.humans.len() {
            let robot = self.robot_view(k);
            let d = ep.distances.as_ref();
            let h = self.h_agents[k].pos;
            let (goal, noise) = self.humans[k].decide(
                self.t,
                DT,
                h,
                &self.completed,
                layout.wait_timeout,
                layout.completion_radius,
                robot,
                |i| d.to_task(h, i),
            );
            if self.h_planned[k] != Some(goal) {
                match goal.and_then(|g| ep.planner.path(h, self.tasks[g].pos)) {
                    Some(p) => self.h_agents[k].set_path(p),
                    None => self.h_agents[k].clear_path(),
                }
                self.h_planned[k] = Some(goal);
            }
            self.h_agents[k].step(DT, noise);
            self.beliefs[k].update(self.h_agents[k].pos, DT, &self.completed);
        }
    }

    fn step_robots(&mut self) {
        if self.external {
            for a in &mut self.r_agents {
                a.step(DT, 0.0);
            }
            return;
        }
        let ep = self.ep;
        let robots: Vec<Point> = self.r_agents.iter().map(|a| a.pos).collect();
        let humans: Vec<Point> = self.h_agents.iter().map(|a| a.pos).collect();
        let view = TeamView {
            robots: &robots,
            humans: &humans,
            beliefs: &self.beliefs,
            completed: &self.completed,
            dt: DT,
        };
        self.targets.clear();
        self.targets.extend_from_slice(self.coord.step(&view));
        for (r, &(target, _)) in self.targets.iter().enumerate() {
            if self.r_planned[r] != Some(target) {
                let from = self.r_agents[r].pos;
                match target.and_then(|g| ep.planner.path(from, self.tasks[g].pos)) {
                    Some(p) => self.r_agents[r].set_path(p),
                    None => self.r_agents[r].clear_path(),
                }
                self.r_planned[r] = Some(target);
            }
            self.r_agents[r].step(DT, 0.0);
        }
    }

    /// The agents dwelling long enough on task i, robots first; whether they finish it.
    fn finishers(&self, i: usize) -> Option<Vec<AgentId>> {
        let n = self.tasks.len();
        let m = self.r_agents.len();
        let enough = self.ep.layout.dwell;
        let doers: Vec<AgentId> = (0..m + self.h_agents.len())
            .filter(|&a| self.dwell[a * n + i] >= enough && self.dwell[a * n + i] > 0.0)
            .map(|a| {
                if a < m {
                    AgentId::Robot(a)
                } else {
                    AgentId::Human(a - m)
                }
            })
            .collect();
        let robots = doers
            .iter()
            .filter(|a| matches!(a, AgentId::Robot(_)))
            .count();
        let done = match (self.tasks[i].kind, self.needs[i]) {
            (TaskKind::Independent, _) => !doers.is_empty(),
            (TaskKind::Cooperative, Needs::HumanRobot) => robots >= 1 && doers.len() > robots,
            (TaskKind::Cooperative, Needs::AnyTwo) => doers.len() >= 2,
        };
        done.then_some(doers)
    }

    fn finish_tasks(&mut self) {
        let n = self.tasks.len();
        let radius = self.ep.layout.completion_radius;
        for i in 0..n {
            if self.completed[i] {
                continue;
            }
            let pos = self.tasks[i].pos;
            let agents = self.r_agents.iter().chain(self.h_agents.iter());
            for (a, ag) in agents.enumerate() {
                let d = &mut self.dwell[a * n + i];
                *d = if dist(ag.pos, pos) <= radius {
                    *d + DT
                } else {
                    0.0
                };
            }
            if let Some(by) = self.finishers(i) {
                self.completed[i] = true;
                self.completions.push(TeamCompletion {
                    task: i,
                    time: self.t,
                    by,
                });
            }
        }
    }

    /// Advances one tick.
    pub fn step(&mut self) {
        self.step_humans();
        self.step_robots();
        self.t = (self.step + 1) as f64 * DT;
        self.finish_tasks();
        for (k, b) in self.beliefs.iter().enumerate() {
            self.argmax[k].push(b.most_likely().map(|(i, _)| i));
            self.history[k].extend_from_slice(b.probabilities());
        }
        self.step += 1;
    }

    /// The episode's metrics so far (final once [`TeamWorld::finished`]).
    pub fn result(&self) -> TeamResult {
        let n = self.tasks.len();
        let timed_out = !self.completed.iter().all(|&c| c);
        let intent = (0..self.humans.len())
            .map(|k| {
                let done: Vec<(usize, f64)> = self
                    .completions
                    .iter()
                    .filter(|c| c.by.contains(&AgentId::Human(k)))
                    .map(|c| (c.task, c.time))
                    .collect();
                intent_metrics(&self.argmax[k], &self.history[k], n, &done)
            })
            .collect();
        let robot_distances: Vec<f64> = self.r_agents.iter().map(|a| a.distance).collect();
        let human_distances: Vec<f64> = self.h_agents.iter().map(|a| a.distance).collect();
        TeamResult {
            completion_time: if timed_out {
                self.t
            } else {
                self.completions.last().map_or(self.t, |c| c.time)
            },
            timed_out,
            total_distance: robot_distances.iter().sum::<f64>()
                + human_distances.iter().sum::<f64>(),
            robot_distances,
            human_distances,
            completions: self.completions.clone(),
            intent,
            steps: self.step,
        }
    }
}

/// Runs one team episode to its end; `trace` sees the world after every step.
pub fn run_team(ep: &TeamEpisode, mut trace: Option<&mut dyn FnMut(&TeamWorld)>) -> TeamResult {
    let mut w = TeamWorld::new(ep);
    loop {
        w.step();
        if let Some(f) = trace.as_mut() {
            f(&w);
        }
        if w.finished() {
            break;
        }
    }
    w.result()
}
