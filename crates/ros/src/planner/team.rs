//! The team planner (issue 38, beyond the paper): on a team layout, one intent belief per human
//! and the core's `TeamCoordinator` choosing every robot's task, over per-agent topics.
//!
//! Every human's pose comes in on `/coplan/human<k>/pose` and every robot's on
//! `/coplan/robot<k>/pose`; each human pose updates that human's belief, and once every agent
//! has been seen the coordinator runs and every robot's goal (its task's position, or its own
//! position when it has nothing to do) goes out on `/coplan/robot<k>/goal`, stamped with the
//! stamp of the pose it answers. The belief of every human and every robot's choice go out as
//! JSON on `intent`; completions come in on `task_status` as for one robot. Not carried over from
//! the one-robot planner: the pose watchdogs (a robot keeps its last goal when poses stop),
//! questions, the human clearance, task-status epochs and the live parameters.

use std::time::Duration;

use coplan_core::intent::{CoordParams, IntentBelief, IntentParams, Policy, Reason};
use coplan_core::scene::Point;
use coplan_core::team::{TeamCoordinator, TeamView};
use coplan_core::wire::IntentReport;
use coplan_sim::{Layout, Pattern, TeamEpisode};
use serde_json::{json, Value};

use crate::config::{RosConfig, TopicKey};
use crate::limits;
use crate::msg::{PoseStamped, StringMsg};
use crate::planner::node::{Outlets, Wire};
use crate::teamsim::agent_names;
use crate::transport::{Pub, Ros, Sub};
use crate::RosError;

/// The longest time step a belief or the coordinator is advanced by at once, seconds: a gap
/// in the poses is not taken for a long walk.
const MAX_DT: f64 = 0.1;

/// The team planner's state, without DDS.
pub struct TeamPlannerCore {
    ids: Vec<String>,
    beliefs: Vec<IntentBelief>,
    coord: TeamCoordinator,
    humans: Vec<Option<(Point, f64)>>,
    robots: Vec<Option<Point>>,
    completed: Vec<bool>,
    last_step: Option<f64>,
    task_pos: Vec<Point>,
    /// Every robot's task and why, from the coordinator's last step.
    targets: Vec<(Option<usize>, Reason)>,
}

impl TeamPlannerCore {
    /// The planner for team layout `layout` under `policy` with the intent parameters `intent`.
    pub fn new(layout: &Layout, policy: Policy, intent: IntentParams) -> Result<Self, RosError> {
        let ep = TeamEpisode::new(layout, Pattern::RationalA, 1, policy, 0)
            .and_then(|e| e.with_intent(intent))
            .map_err(|e| RosError::Layout(e.to_string()))?;
        let tasks = layout.core_tasks();
        let needs: Vec<_> = layout
            .needs()
            .iter()
            .map(|n| n.unwrap_or_default())
            .collect();
        let task_pos: Vec<Point> = tasks.iter().map(|t| t.pos).collect();
        let (h, r) = (layout.human_starts().len(), layout.robot_starts().len());
        let params = CoordParams {
            tau: intent.tau_intent,
            r_commit: layout.r_commit,
            wait_timeout: layout.wait_timeout,
            arrive_radius: layout.completion_radius,
        };
        let coord = TeamCoordinator::new(&tasks, &needs, r, h, policy, params)
            .with_distances(Box::new(ep.distances().clone()))
            .with_lookahead(ep.lookahead);
        Ok(TeamPlannerCore {
            ids: layout.tasks.iter().map(|t| t.id.clone()).collect(),
            beliefs: vec![IntentBelief::new(&task_pos, intent); h],
            coord,
            humans: vec![None; h],
            robots: vec![None; r],
            completed: vec![false; tasks.len()],
            last_step: None,
            task_pos,
            targets: vec![(None, Reason::Keep); r],
        })
    }

    /// Robot `r` is at `p`.
    pub fn robot_pose(&mut self, r: usize, p: Point) {
        self.robots[r] = Some(p);
    }

    /// The task status text (`{"completed": [ids]}`): completed tasks stay completed.
    pub fn task_status(&mut self, text: &str) -> Result<(), String> {
        if text.len() > limits::MAX_TASK_STATUS {
            return Err(format!("task status of {} bytes refused", text.len()));
        }
        let v: Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
        let done = v["completed"].as_array().ok_or("no `completed` list")?;
        for id in done.iter().filter_map(Value::as_str) {
            if let Some(i) = self.ids.iter().position(|x| x == id) {
                self.completed[i] = true;
            }
        }
        Ok(())
    }

    /// Human `k` is at `p` at time `t` (seconds of its stamps): its belief is updated, and once
    /// every agent has been seen the coordinator runs; every robot's goal.
    pub fn human_pose(&mut self, k: usize, p: Point, t: f64) -> Option<Vec<Point>> {
        let dt = self.humans[k].map_or(0.0, |(_, t0)| (t - t0).clamp(0.0, MAX_DT));
        self.humans[k] = Some((p, t));
        self.beliefs[k].update(p, dt, &self.completed);
        let humans: Option<Vec<Point>> = self.humans.iter().map(|h| h.map(|x| x.0)).collect();
        let robots: Option<Vec<Point>> = self.robots.iter().copied().collect();
        let (humans, robots) = (humans?, robots?);
        let dt = self.last_step.map_or(0.0, |t0| (t - t0).clamp(0.0, MAX_DT));
        self.last_step = Some(t);
        let view = TeamView {
            robots: &robots,
            humans: &humans,
            beliefs: &self.beliefs,
            completed: &self.completed,
            dt,
        };
        self.targets = self.coord.step(&view).to_vec();
        Some(
            self.targets
                .iter()
                .zip(&robots)
                .map(|((task, _), &here)| task.map_or(here, |i| self.task_pos[i]))
                .collect(),
        )
    }

    /// Every human's belief and every robot's choice, as the `intent` topic's JSON.
    pub fn intent(&self) -> Value {
        let humans: Vec<Value> = self
            .beliefs
            .iter()
            .enumerate()
            .map(|(k, b)| {
                let r = IntentReport::new(&self.ids, b.probabilities());
                json!({"id": format!("human{k}"), "belief": r.belief,
                       "human_intent": r.human_intent, "confidence": r.confidence})
            })
            .collect();
        let robots: Vec<Value> = self
            .targets
            .iter()
            .enumerate()
            .map(|(k, &(task, reason))| {
                json!({"id": format!("robot{k}"), "task": task.map(|i| self.ids[i].clone()),
                       "reason": reason})
            })
            .collect();
        let completed = coplan_core::wire::completed_ids(&self.ids, &self.completed);
        json!({"humans": humans, "robots": robots, "completed": completed})
    }
}

/// The team planner's endpoints.
struct TeamPlannerEndpoints {
    ros: Ros,
    human_poses: Vec<Sub<PoseStamped>>,
    robot_poses: Vec<Sub<PoseStamped>>,
    task_status: Sub<StringMsg>,
    goals: Vec<Pub<PoseStamped>>,
    outlets: Outlets,
}

fn topic(config: &RosConfig, key: TopicKey, agent: &str) -> crate::config::TopicQos {
    config
        .agent_topic(key, agent)
        .expect("poses and goals have per-agent topics")
}

impl TeamPlannerEndpoints {
    fn open(config: &RosConfig, layout: &Layout) -> Result<Self, RosError> {
        let (humans, robots) = agent_names(layout);
        let mut ros = Ros::new(config, "planner")?;
        let mut human_poses = Vec::new();
        for h in &humans {
            let t = topic(config, TopicKey::HumanPose, h);
            human_poses.push(ros.subscription_on(TopicKey::HumanPose, t, 10)?);
        }
        let mut robot_poses = Vec::new();
        for r in &robots {
            let t = topic(config, TopicKey::RobotPose, r);
            robot_poses.push(ros.subscription_on(TopicKey::RobotPose, t, 1)?);
        }
        let task_status = ros.subscription(TopicKey::TaskStatus)?;
        let mut goals = Vec::new();
        for r in &robots {
            goals.push(ros.publisher_on(&topic(config, TopicKey::Goal, r))?);
        }
        let mut outlets = Outlets::new("planner");
        for k in [TopicKey::Intent, TopicKey::Status] {
            outlets.add(&mut ros, k)?;
        }
        ros.join_graph()?;
        Ok(TeamPlannerEndpoints {
            ros,
            human_poses,
            robot_poses,
            task_status,
            goals,
            outlets,
        })
    }
}

/// Runs the team planner until `stop` returns true.
pub fn run_team_planner(
    config: &RosConfig,
    layout: &Layout,
    policy: Policy,
    intent: IntentParams,
    mut stop: impl FnMut() -> bool,
) -> Result<(), RosError> {
    let mut core = TeamPlannerCore::new(layout, policy, intent)?;
    let e = TeamPlannerEndpoints::open(config, layout)?;
    eprintln!(
        "coplan ros planner: team layout {}, {} humans, {} robots, policy {}, domain {} on {}",
        layout.name,
        e.human_poses.len(),
        e.goals.len(),
        policy.name(),
        config.domain,
        e.ros.carrier_name()
    );
    let frame = config.frame.clone();
    while !stop() {
        for m in e.task_status.drain() {
            if let Err(why) = core.task_status(&m.data) {
                let ev = json!({"event": "error", "message": format!("task status ignored: {}", limits::echo(&why))});
                e.outlets.send(
                    &e.ros,
                    TopicKey::Status,
                    Wire::text(ev.to_string()),
                    Some(crate::msg::Log::ERROR),
                );
            }
        }
        for (r, sub) in e.robot_poses.iter().enumerate() {
            if let Some(p) = sub
                .drain()
                .into_iter()
                .rfind(|p| p.finite() && p.header.frame_id == frame)
            {
                core.robot_pose(r, p.xy());
            }
        }
        for (k, sub) in e.human_poses.iter().enumerate() {
            for p in sub.drain() {
                if !p.finite() || p.header.frame_id != frame {
                    continue;
                }
                let stamp = p.header.stamp;
                let Some(goals) = core.human_pose(k, p.xy(), stamp.seconds()) else {
                    continue;
                };
                for (pub_, g) in e.goals.iter().zip(goals) {
                    if let Err(why) =
                        pub_.publish(PoseStamped::at(g, config.height, 0.0, &frame, stamp))
                    {
                        eprintln!("coplan ros planner: publishing a goal failed: {why}");
                    }
                }
                e.outlets.send(
                    &e.ros,
                    TopicKey::Intent,
                    Wire::text(core.intent().to_string()),
                    None,
                );
            }
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    Ok(())
}
