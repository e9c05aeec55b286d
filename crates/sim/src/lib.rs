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

mod common;
mod error;
pub mod human;
pub mod layout;
pub mod motion;
pub mod team;
pub mod trajectory;

use std::sync::Arc;

use coplan_core::escalate::{remaining, Ask, Escalation, EscalationParams, Reply, Verdict};
use coplan_core::intent::{
    CoordParams, Coordinator, IntentBelief, IntentParams, LookaheadParams, Policy, Reason, TaskKind,
};
use coplan_core::lookahead::Distances;
use coplan_core::random::SplitMix64;
use coplan_core::scene::distance as dist;
use coplan_core::scene::Point;

pub use common::{intent_metrics, IntentMetrics, DT, ROBOT_LIMITS};
pub use error::SimError;
pub use human::{operator, Human, HumanModel, Operator, Pattern, RobotView};
pub use layout::Layout;
pub use motion::{Agent, Limits, PathDistances, Planner};
pub use team::{run_team, TeamEpisode, TeamResult, TeamWorld};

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
    /// What the simulated human knows and how it reacts to the robot.
    pub human_model: HumanModel,
    /// A fixed robot task order instead of the policy (the benchmark's hindsight ceiling).
    pub robot_order: Option<Vec<usize>>,
    /// The look-ahead policy's parameters (its robot speed and dwell follow the episode's).
    pub lookahead: LookaheadParams,
    /// Beyond the paper: the robot may ask the human which task it is taking
    /// ([`coplan_core::escalate`]); `None`: it never asks (the paper).
    pub asking: Option<Asking>,
    planner: Planner,
    distances: Arc<PathDistances>,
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
        if layout.is_team() {
            let field = if layout.human_starts().len() > 1 {
                "humans"
            } else {
                "robots"
            };
            return Err(SimError::Invalid {
                field: field.into(),
                reason: "a team layout (several humans or robots) runs in the team \
                         simulator (`coplan_sim::team`), not the single-agent episode"
                    .into(),
            });
        }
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
        let positions: Vec<Point> = layout.tasks.iter().map(|t| t.pos).collect();
        let distances = Arc::new(PathDistances::new(&planner, &positions));
        Ok(Episode {
            layout: layout.clone(),
            pattern,
            operator: op,
            operator_id,
            policy,
            seed,
            intent: IntentParams::default(),
            robot: ROBOT_LIMITS,
            human_model: HumanModel::default(),
            robot_order: None,
            lookahead: LookaheadParams {
                robot_speed: ROBOT_LIMITS.speed,
                robot_accel: ROBOT_LIMITS.accel,
                dwell: layout.dwell,
                ..LookaheadParams::default()
            },
            asking: None,
            planner,
            distances,
        })
    }

    /// Lets the robot ask (validated).
    pub fn with_asking(mut self, asking: Asking) -> Result<Episode, SimError> {
        asking.rule.validate().map_err(|f| SimError::Invalid {
            field: format!("asking.{f}"),
            reason: "out of range".into(),
        })?;
        if !(0.0..=1.0).contains(&asking.wrong) {
            return Err(SimError::Invalid {
                field: "asking.wrong".into(),
                reason: format!("{} is not a probability", asking.wrong),
            });
        }
        if !(asking.slow > 0.0 && asking.slow <= 1.0) {
            return Err(SimError::Invalid {
                field: "asking.slow".into(),
                reason: format!("{} is not in (0, 1]", asking.slow),
            });
        }
        self.asking = Some(asking);
        Ok(self)
    }

    /// Replaces the human's knowledge model.
    pub fn with_human_model(mut self, model: HumanModel) -> Episode {
        self.human_model = model;
        self
    }

    /// Replaces the policy by a fixed robot task order (task indices, each at most once): the
    /// robot visits the uncompleted ones in that order and waits at a cooperative one until it
    /// is done.
    pub fn with_robot_order(mut self, order: Vec<usize>) -> Result<Episode, SimError> {
        let n = self.layout.tasks.len();
        for (k, &i) in order.iter().enumerate() {
            if i >= n || order[..k].contains(&i) {
                return Err(SimError::Invalid {
                    field: "robot order".into(),
                    reason: format!("task index {i} is out of range or repeated"),
                });
            }
        }
        self.robot_order = Some(order);
        Ok(self)
    }

    /// Path distances from anywhere to every task, around the obstacles.
    pub fn distances(&self) -> &Arc<PathDistances> {
        &self.distances
    }

    /// Replaces the intent parameters (validated).
    pub fn with_intent(mut self, intent: IntentParams) -> Result<Episode, SimError> {
        intent.validate()?;
        self.intent = intent;
        Ok(self)
    }

    /// The planner on this layout's obstacles.
    pub fn planner(&self) -> &Planner {
        &self.planner
    }
}

/// How the robot asks and how the simulated human answers (beyond the paper).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Asking {
    /// When to ask.
    pub rule: EscalationParams,
    /// The probability that the human names another task than the one it will do.
    pub wrong: f64,
    /// Whether an undecided human says "I don't know yet" (else it names its plan).
    pub dont_know_while_undecided: bool,
    /// The human's speed factor while it answers (it slows down to talk), in (0, 1].
    pub slow: f64,
    /// Who answers: the simulated human, or someone outside the world (the web page's operator)
    /// through [`World::answer_question`].
    pub answers: Answers,
}

/// Who answers the robot's questions in an episode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Answers {
    /// The simulated human, after the response delay (`wrong` and `dont_know_while_undecided`
    /// shape what it says).
    #[default]
    Simulated,
    /// Whoever drives the world from outside: the question stays open until
    /// [`World::answer_question`] or the rule's answer timeout.
    Outside,
}

impl Default for Asking {
    fn default() -> Self {
        Asking {
            rule: EscalationParams::default(),
            wrong: 0.0,
            dont_know_while_undecided: false,
            slow: 0.5,
            answers: Answers::Simulated,
        }
    }
}

/// One question of an episode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Asked {
    /// When it was asked, seconds.
    pub t: f64,
    /// The question.
    pub ask: Ask,
    /// The expected seconds it saves.
    pub saving: f64,
    /// The answer: the simulated human's (given after the response delay), or the outside
    /// answer once it came; `None` while open or when it never came.
    pub reply: Option<Reply>,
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
    /// The posterior over the human's behaviour ([`coplan_core::knowledge::NAMES`]; empty when
    /// the coordinator keeps none).
    pub knowledge: Vec<f64>,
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
    /// The questions the robot asked (none unless the episode allows asking).
    pub questions: Vec<Asked>,
    /// The posterior over the human's behaviour at the end, in the order of
    /// [`coplan_core::knowledge::NAMES`] (empty when the coordinator keeps none).
    pub knowledge: Vec<f64>,
}

/// A running episode, stepped one 10 ms tick at a time (the web interface drives it at real
/// speed; [`run_episode`] drives it as fast as it can).
pub struct World<'e> {
    ep: &'e Episode,
    tasks: Vec<coplan_core::intent::Task>,
    belief: IntentBelief,
    coord: Coordinator,
    human: Human,
    /// The human-driven agent.
    pub h_agent: Agent,
    /// The robot.
    pub r_agent: Agent,
    completed: Vec<bool>,
    dwell_r: Vec<f64>,
    dwell_h: Vec<f64>,
    completions: Vec<Completion>,
    h_goal_planned: Option<Option<usize>>,
    r_goal_planned: Option<Option<usize>>,
    manual: Option<Option<usize>>,
    manual_point: Option<Point>,
    argmax: Vec<Option<usize>>,
    beliefs: Vec<f64>,
    step: usize,
    t: f64,
    target: Option<usize>,
    reason: Reason,
    external: bool,
    escalation: Option<Escalation>,
    /// An answer on its way: when it arrives, and what it says.
    pending_reply: Option<(f64, Reply)>,
    asked: Vec<Asked>,
    answer_rng: SplitMix64,
}

impl<'e> World<'e> {
    /// The world at time 0.
    pub fn new(ep: &'e Episode) -> World<'e> {
        let layout = &ep.layout;
        let tasks = layout.core_tasks();
        let n = tasks.len();
        let positions: Vec<Point> = tasks.iter().map(|t| t.pos).collect();
        let max_steps = (layout.time_limit / DT).ceil() as usize;
        let params = CoordParams {
            tau: ep.intent.tau_intent,
            r_commit: layout.r_commit,
            wait_timeout: layout.wait_timeout,
            arrive_radius: layout.completion_radius,
        };
        let coord = match &ep.robot_order {
            Some(order) => Coordinator::fixed(&tasks, order.clone(), params),
            None => Coordinator::new(&tasks, ep.policy, params)
                .with_distances(Box::new(ep.distances.clone()))
                .with_lookahead(LookaheadParams {
                    robot_speed: ep.robot.speed,
                    robot_accel: ep.robot.accel,
                    ..ep.lookahead
                }),
        };
        World {
            ep,
            belief: IntentBelief::new(&positions, ep.intent),
            coord,
            human: Human::new(&tasks, layout.human_start, ep.pattern, ep.operator, ep.seed)
                .with_model(ep.human_model),
            h_agent: Agent::new(layout.human_start, ep.operator.limits),
            r_agent: Agent::new(layout.robot_start, ep.robot),
            completed: vec![false; n],
            dwell_r: vec![0.0; n],
            dwell_h: vec![0.0; n],
            completions: Vec::new(),
            h_goal_planned: None,
            r_goal_planned: None,
            manual: None,
            manual_point: None,
            argmax: Vec::with_capacity(max_steps.min(1 << 20)),
            beliefs: Vec::with_capacity((max_steps * n).min(1 << 24)),
            step: 0,
            t: 0.0,
            target: None,
            reason: Reason::Keep,
            external: false,
            escalation: ep.asking.map(|a| Escalation::new(a.rule)),
            pending_reply: None,
            asked: Vec::new(),
            answer_rng: SplitMix64::new(ep.seed ^ 0x0a5c_ed00_u64),
            tasks,
        }
    }

    /// The escalation rule's step (beyond the paper): delivers an answer that is due, or asks
    /// when the rule says it pays, and has the simulated human answer after the response delay
    /// (slowing down meanwhile).
    fn escalate(&mut self) {
        let (Some(asking), Some(mut esc)) = (self.ep.asking, self.escalation.take()) else {
            return;
        };
        if let Some((at, reply)) = self.pending_reply {
            if self.t >= at {
                esc.answer(reply, &mut self.belief);
                if let Some(k) = self.coord.knowledge_mut() {
                    esc.answer_knowledge(reply, k);
                }
                self.pending_reply = None;
                self.h_agent.limits.speed = self.ep.operator.limits.speed;
            }
        } else {
            let verdict = esc.step_with(
                self.t,
                self.r_agent.pos,
                self.h_agent.pos,
                &self.belief,
                &self.coord,
                &self.completed,
            );
            if let Verdict::Ask { ask, saving } = verdict {
                let reply = match asking.answers {
                    Answers::Simulated => Some(self.simulated_reply(asking)),
                    Answers::Outside => None,
                };
                self.asked.push(Asked {
                    t: self.t,
                    ask,
                    saving,
                    reply,
                });
                if let Some(reply) = reply {
                    self.pending_reply = Some((self.t + asking.rule.response_delay, reply));
                    self.h_agent.limits.speed = self.ep.operator.limits.speed * asking.slow;
                }
            }
        }
        self.escalation = Some(esc);
    }

    /// The question waiting for an outside answer, numbered from 1 in the order asked: asked,
    /// not yet answered and not timed out. Always `None` unless the episode's answers come from
    /// outside ([`Answers::Outside`]).
    pub fn open_question(&self) -> Option<(usize, Asked)> {
        let esc = self.escalation.as_ref()?;
        let last = self.asked.last()?;
        (self.ep.asking?.answers == Answers::Outside && last.reply.is_none() && esc.is_open(self.t))
            .then_some((self.asked.len(), *last))
    }

    /// The outside answer to question `number` (as [`World::open_question`] numbers it): enters
    /// it into the belief as the rule's strong observation. An answer to a question that is not
    /// the open one (answered already, timed out, or never asked) is refused, so it can never be
    /// taken for another question.
    pub fn answer_question(&mut self, number: usize, reply: Reply) -> Result<(), SimError> {
        match self.open_question() {
            Some((open, _)) if open == number => {}
            Some((open, _)) => {
                return Err(SimError::Invalid {
                    field: "question".into(),
                    reason: format!("question {number} is not open (question {open} is)"),
                })
            }
            None => {
                return Err(SimError::Invalid {
                    field: "question".into(),
                    reason: format!("question {number} is not open (no question is)"),
                })
            }
        }
        let n = self.tasks.len();
        if let Reply::Taking(i) | Reply::NotTaking(i) = reply {
            if i >= n {
                return Err(SimError::Invalid {
                    field: "answer".into(),
                    reason: format!("task {i} does not exist ({n} tasks)"),
                });
            }
        }
        if let Some(esc) = self.escalation.as_mut() {
            esc.answer(reply, &mut self.belief);
            if let Some(k) = self.coord.knowledge_mut() {
                esc.answer_knowledge(reply, k);
            }
        }
        if let Some(q) = self.asked.last_mut() {
            q.reply = Some(reply);
        }
        Ok(())
    }

    /// What the simulated human says: the task its behaviour model does next (the real plan,
    /// not a decoy), another remaining task with probability `wrong`, or "I don't know yet"
    /// while undecided when so configured.
    fn simulated_reply(&mut self, asking: Asking) -> Reply {
        let remaining = remaining(&self.completed);
        if asking.dont_know_while_undecided && self.human.undecided(self.t) {
            return Reply::DontKnow;
        }
        let Some(truth) = self.human.intended_next() else {
            return Reply::DontKnow;
        };
        if asking.wrong > 0.0 && self.answer_rng.unit() < asking.wrong {
            let others: Vec<usize> = (0..self.tasks.len().min(64))
                .filter(|&i| i != truth && remaining & (1 << i) != 0)
                .collect();
            if !others.is_empty() {
                return Reply::Taking(others[self.answer_rng.below(others.len())]);
            }
        }
        Reply::Taking(truth)
    }

    /// Hands the robot to an outside planner (the ROS bridge): from now on the built-in
    /// coordinator no longer picks its target; it stands still until
    /// [`World::command_robot_path`] or [`World::command_robot_goal`] moves it.
    pub fn drive_robot_externally(&mut self) {
        self.external = true;
        self.r_agent.clear_path();
        self.target = None;
    }

    /// An outside planner's path for the robot: followed as given (its first point is normally
    /// where the robot is). Only after [`World::drive_robot_externally`].
    pub fn command_robot_path(&mut self, path: Vec<Point>) {
        if self.external {
            self.r_agent.set_path(path);
        }
    }

    /// An outside planner's goal point: the robot flies there around the layout's obstacles.
    /// Returns `false` (and stops the robot) when no path reaches it. Only after
    /// [`World::drive_robot_externally`].
    pub fn command_robot_goal(&mut self, goal: Point) -> bool {
        if !self.external {
            return false;
        }
        match self.ep.planner.path(self.r_agent.pos, goal) {
            Some(p) => {
                self.r_agent.set_path(p);
                true
            }
            None => {
                self.r_agent.clear_path();
                false
            }
        }
    }

    /// Takes the human over: from now on it heads for `goal` (or stands still for `None`),
    /// ignoring its behaviour model.
    pub fn set_human_goal(&mut self, goal: Option<usize>) {
        self.manual = Some(goal);
        self.manual_point = None;
    }

    /// Takes the human over and steers it to a point (arrow-key driving): it heads there and
    /// stops; tasks it reaches on the way count as usual.
    pub fn set_human_point(&mut self, p: Point) {
        self.manual = Some(None);
        self.manual_point = Some(p);
        match self.ep.planner.path(self.h_agent.pos, p) {
            Some(path) => self.h_agent.set_path(path),
            None => self.h_agent.clear_path(),
        }
        self.h_goal_planned = Some(None);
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

    /// The belief over tasks.
    pub fn belief(&self) -> &[f64] {
        self.belief.probabilities()
    }

    /// The robot's current target and why.
    pub fn robot_target(&self) -> (Option<usize>, Reason) {
        (self.target, self.reason)
    }

    /// The human's current goal.
    pub fn human_goal(&self) -> Option<usize> {
        match self.manual {
            Some(g) => g,
            None => self.human.goal(),
        }
    }

    /// The posterior over the human's behaviour, in the order of
    /// [`coplan_core::knowledge::NAMES`] (empty when the coordinator keeps none: a fixed order).
    pub fn knowledge(&self) -> &[f64] {
        self.coord
            .knowledge()
            .map_or(&[], |k| k.probabilities().as_slice())
    }

    /// The questions asked so far, in order (empty unless the episode asks).
    pub fn questions(&self) -> &[Asked] {
        &self.asked
    }

    /// Finished tasks so far.
    pub fn completions(&self) -> &[Completion] {
        &self.completions
    }

    /// Advances one tick.
    pub fn step(&mut self) {
        let ep = self.ep;
        let layout = &ep.layout;
        let radius = layout.completion_radius;
        let (goal, noise) = match self.manual {
            Some(g) => (g, 0.0),
            None => {
                let d = ep.distances.as_ref();
                let (r, h) = (self.r_agent.pos, self.h_agent.pos);
                let robot = RobotView {
                    target: self.target.map(|t| (t, d.to_task(r, t))),
                };
                self.human.decide(
                    self.t,
                    DT,
                    h,
                    &self.completed,
                    layout.wait_timeout,
                    radius,
                    robot,
                    |i| d.to_task(h, i),
                )
            }
        };
        if self.h_goal_planned != Some(goal) && self.manual_point.is_none() {
            match goal.and_then(|g| ep.planner.path(self.h_agent.pos, self.tasks[g].pos)) {
                Some(p) => self.h_agent.set_path(p),
                None => self.h_agent.clear_path(),
            }
            self.h_goal_planned = Some(goal);
        }
        self.h_agent.step(DT, noise);
        self.belief.update(self.h_agent.pos, DT, &self.completed);
        if !self.external {
            self.escalate();
        }
        if !self.external {
            let (target, reason) = self.coord.step(
                self.r_agent.pos,
                self.h_agent.pos,
                &self.belief,
                &self.completed,
                DT,
            );
            self.target = target;
            self.reason = reason;
        }
        let target = self.target;
        if !self.external && self.r_goal_planned != Some(target) {
            match target.and_then(|g| ep.planner.path(self.r_agent.pos, self.tasks[g].pos)) {
                Some(p) => self.r_agent.set_path(p),
                None => self.r_agent.clear_path(),
            }
            self.r_goal_planned = Some(target);
        }
        self.r_agent.step(DT, 0.0);
        self.t = (self.step + 1) as f64 * DT;
        for i in 0..self.tasks.len() {
            if self.completed[i] {
                continue;
            }
            let r_in = dist(self.r_agent.pos, self.tasks[i].pos) <= radius;
            let h_in = dist(self.h_agent.pos, self.tasks[i].pos) <= radius;
            self.dwell_r[i] = if r_in { self.dwell_r[i] + DT } else { 0.0 };
            self.dwell_h[i] = if h_in { self.dwell_h[i] + DT } else { 0.0 };
            let done = match self.tasks[i].kind {
                TaskKind::Independent => {
                    match (
                        self.dwell_r[i] >= layout.dwell,
                        self.dwell_h[i] >= layout.dwell,
                    ) {
                        (true, true) => Some(Doer::Both),
                        (true, false) => Some(Doer::Robot),
                        (false, true) => Some(Doer::Human),
                        _ => None,
                    }
                }
                TaskKind::Cooperative => {
                    (self.dwell_r[i].min(self.dwell_h[i]) >= layout.dwell && r_in && h_in)
                        .then_some(Doer::Both)
                }
            };
            if let Some(by) = done {
                self.completed[i] = true;
                self.completions.push(Completion {
                    task: i,
                    time: self.t,
                    by,
                });
            }
        }
        self.argmax.push(self.belief.most_likely().map(|(i, _)| i));
        self.beliefs.extend_from_slice(self.belief.probabilities());
        self.step += 1;
    }

    /// The step just taken, as a trace record.
    pub fn record(&self) -> StepRecord {
        StepRecord {
            t: self.t,
            robot: self.r_agent.pos,
            human: self.h_agent.pos,
            robot_target: self.target,
            reason: self.reason,
            human_goal: self.human_goal(),
            belief: self.belief.probabilities().to_vec(),
            completed: self.completed.clone(),
            knowledge: self.knowledge().to_vec(),
        }
    }

    /// The episode's metrics so far (final once [`World::finished`]).
    pub fn result(&self) -> EpisodeResult {
        let n = self.tasks.len();
        let timed_out = !self.completed.iter().all(|&c| c);
        // Intent metrics: the true target at a step is the next task the human completes.
        let human_done: Vec<(usize, f64)> = self
            .completions
            .iter()
            .filter(|c| c.by.human())
            .map(|c| (c.task, c.time))
            .collect();
        let intent = intent_metrics(&self.argmax, &self.beliefs, n, &human_done);
        EpisodeResult {
            completion_time: if timed_out {
                self.t
            } else {
                self.completions.last().map_or(self.t, |c| c.time)
            },
            timed_out,
            total_distance: self.r_agent.distance + self.h_agent.distance,
            robot_distance: self.r_agent.distance,
            human_distance: self.h_agent.distance,
            completions: self.completions.clone(),
            intent,
            steps: self.step,
            questions: self.asked.clone(),
            knowledge: self.knowledge().to_vec(),
        }
    }
}

/// Runs one episode to its end; `trace` receives every step.
pub fn run_episode(ep: &Episode, mut trace: Option<&mut dyn FnMut(&StepRecord)>) -> EpisodeResult {
    let mut w = World::new(ep);
    loop {
        w.step();
        if let Some(f) = trace.as_mut() {
            f(&w.record());
        }
        if w.finished() {
            break;
        }
    }
    w.result()
}

/// The four layouts of `examples/layouts/` (three synthetic, the paper's arena), compiled in.
pub fn example_layouts() -> Vec<Layout> {
    [
        include_str!("../../../examples/layouts/triangle.json"),
        include_str!("../../../examples/layouts/line.json"),
        include_str!("../../../examples/layouts/wall.json"),
        include_str!("../../../examples/layouts/paper-arena.json"),
    ]
    .iter()
    .map(|t| Layout::from_json(t).expect("the shipped layouts are valid"))
    .collect()
}
