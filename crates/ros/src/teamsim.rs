//! The simulated team world node (issue 38, beyond the paper): `coplan_sim::TeamWorld` stepped
//! at 100 Hz in real time for a team layout (several humans, several robots), the robots flown
//! to the goals an outside planner publishes.
//!
//! Each agent has its own topics, named by the simulator's agent names: every human's pose on
//! `/coplan/human<k>/pose` and every robot's on `/coplan/robot<k>/pose` (QoS of `human_pose` and
//! `robot_pose`), every robot's goal read from `/coplan/robot<k>/goal` (QoS of `goal`); the task
//! status, `/coplan/tasks` and `sim_status` are shared, as on one robot. The humans follow their
//! behaviour models. Not carried over from the one-robot node: paths (`path`), `/tf`, odometry,
//! `/clock`, a pose outage and the parameter services.

use std::time::{Duration, Instant};

use coplan_core::intent::Policy;
use coplan_core::scene::{distance as dist, Point};
use coplan_sim::{Layout, Pattern, TeamEpisode, TeamWorld, DT};
use serde_json::Value;

use crate::config::{RosConfig, TopicKey};
use crate::events::{SimEvent, TaskSnapshot, TeamCompletion};
use crate::msg::{PoseStamped, Time};
use crate::planner::node::{Outlets, Wire};
use crate::transport::{Pub, Ros, Sub};
use crate::RosError;

/// The agent names of a layout: `human0`, … and `robot0`, ….
pub fn agent_names(layout: &Layout) -> (Vec<String>, Vec<String>) {
    let h = (0..layout.human_starts().len()).map(|k| format!("human{k}"));
    let r = (0..layout.robot_starts().len()).map(|k| format!("robot{k}"));
    (h.collect(), r.collect())
}

/// What the team world publishes in one step.
#[derive(Debug, Clone, PartialEq)]
pub enum TeamSimOutput {
    /// Human k's pose.
    HumanPose(usize, PoseStamped),
    /// Robot k's pose.
    RobotPose(usize, PoseStamped),
    /// The task status (`task_status`).
    TaskStatus(TaskSnapshot),
    /// An event on `sim_status`.
    Status(SimEvent),
}

/// The team world's state: the world, what was commanded, what was reported.
pub struct TeamSimCore<'e> {
    world: TeamWorld<'e>,
    ids: Vec<String>,
    frame: String,
    arena: coplan_core::scene::Rect,
    commanded: Vec<Option<Point>>,
    reported: usize,
    last_status_t: f64,
    done_reported: bool,
    epoch: String,
    seq: u64,
}

impl<'e> TeamSimCore<'e> {
    /// The world at time 0, every robot waiting for a goal.
    pub fn new(ep: &'e TeamEpisode, frame: &str) -> TeamSimCore<'e> {
        let mut world = TeamWorld::new(ep);
        world.drive_robots_externally();
        let robots = ep.layout.robot_starts().len();
        TeamSimCore {
            world,
            ids: ep.layout.tasks.iter().map(|t| t.id.clone()).collect(),
            frame: frame.to_string(),
            arena: ep.layout.arena,
            commanded: vec![None; robots],
            reported: 0,
            last_status_t: f64::NEG_INFINITY,
            done_reported: false,
            epoch: format!("team-{}", std::process::id()),
            seq: 0,
        }
    }

    /// The world (for tests).
    pub fn world(&self) -> &TeamWorld<'e> {
        &self.world
    }

    /// Robot `r`'s goal: flown to when it is in our frame, finite, in the arena and new.
    pub fn goal(&mut self, r: usize, g: &PoseStamped) -> Vec<TeamSimOutput> {
        let refuse = |message: String| vec![TeamSimOutput::Status(SimEvent::error(message, 0))];
        if g.header.frame_id != self.frame || !g.finite() {
            return refuse(format!(
                "robot{r}'s goal ignored: frame `{}` (ours `{}`) or a non-finite position",
                g.header.frame_id, self.frame
            ));
        }
        let p = g.xy();
        if self.commanded[r].is_some_and(|e| dist(e, p) < 0.01) {
            return Vec::new();
        }
        self.commanded[r] = Some(p);
        if self.arena.contains(p) && self.world.command_robot_goal(r, p) {
            return Vec::new();
        }
        vec![TeamSimOutput::Status(SimEvent::Unreachable {
            goal: p,
            message: format!("robot{r} cannot reach the goal; it stops"),
        })]
    }

    /// Whether every task is done or the time limit reached.
    pub fn finished(&self) -> bool {
        self.world.finished()
    }

    /// Advances one 10 ms step; what to publish, stamped `stamp`.
    pub fn step(&mut self, stamp: Time) -> Vec<TeamSimOutput> {
        if !self.world.finished() {
            self.world.step();
        }
        let t = self.world.time();
        let pose = |a: &coplan_sim::Agent, z: f64| {
            let heading = if a.vel[0].hypot(a.vel[1]) < 1e-6 {
                0.0
            } else {
                a.vel[1].atan2(a.vel[0])
            };
            PoseStamped::at(a.pos, z, heading, &self.frame, stamp)
        };
        let mut out: Vec<TeamSimOutput> = Vec::new();
        for (k, a) in self.world.r_agents.iter().enumerate() {
            out.push(TeamSimOutput::RobotPose(k, pose(a, 1.0)));
        }
        for (k, a) in self.world.h_agents.iter().enumerate() {
            out.push(TeamSimOutput::HumanPose(k, pose(a, 0.0)));
        }
        let completions = self.world.completions();
        let changed = completions.len() > self.reported;
        let new: Vec<TeamCompletion> = completions[self.reported..]
            .iter()
            .map(|c| self.completion(c))
            .collect();
        self.reported = completions.len();
        out.extend(
            new.into_iter()
                .map(|c| TeamSimOutput::Status(SimEvent::TeamCompleted(c))),
        );
        if changed || t - self.last_status_t >= 1.0 {
            self.last_status_t = t;
            self.seq += 1;
            out.push(TeamSimOutput::TaskStatus(TaskSnapshot {
                t,
                completed: coplan_core::wire::completed_ids(&self.ids, self.world.completed()),
                epoch: self.epoch.clone(),
                seq: self.seq,
            }));
        }
        if self.world.finished() && !self.done_reported {
            self.done_reported = true;
            out.push(TeamSimOutput::Status(self.result_event()));
        }
        out
    }

    fn completion(&self, c: &coplan_sim::team::TeamCompletion) -> TeamCompletion {
        TeamCompletion {
            task: self.ids[c.task].clone(),
            t: c.time,
            by: c.by.iter().map(|a| a.name()).collect(),
        }
    }

    /// The episode's result as the final status event.
    pub fn result_event(&self) -> SimEvent {
        let r = self.world.result();
        SimEvent::TeamFinished {
            timed_out: r.timed_out,
            completion_time: r.completion_time,
            completions: r.completions.iter().map(|c| self.completion(c)).collect(),
            robot_distances: r.robot_distances,
            human_distances: r.human_distances,
        }
    }
}

/// The team simulator's endpoints: one goal reader and one pose writer per robot, one pose
/// writer per human, the shared task status and events.
struct TeamSimEndpoints {
    ros: Ros,
    goals: Vec<Sub<PoseStamped>>,
    robot_poses: Vec<Pub<PoseStamped>>,
    human_poses: Vec<Pub<PoseStamped>>,
    outlets: Outlets,
}

/// The agent's topic of `key` (always some for the per-agent keys).
fn agent_topic(config: &RosConfig, key: TopicKey, agent: &str) -> crate::config::TopicQos {
    config
        .agent_topic(key, agent)
        .expect("poses and goals have per-agent topics")
}

impl TeamSimEndpoints {
    fn open(config: &RosConfig, layout: &Layout) -> Result<TeamSimEndpoints, RosError> {
        let (humans, robots) = agent_names(layout);
        let mut ros = Ros::new(config, "sim")?;
        let mut goals = Vec::new();
        for r in &robots {
            let t = agent_topic(config, TopicKey::Goal, r);
            goals.push(ros.subscription_on::<PoseStamped>(TopicKey::Goal, t, 1)?);
        }
        let mut robot_poses = Vec::new();
        for r in &robots {
            robot_poses.push(ros.publisher_on(&agent_topic(config, TopicKey::RobotPose, r))?);
        }
        let mut human_poses = Vec::new();
        for h in &humans {
            human_poses.push(ros.publisher_on(&agent_topic(config, TopicKey::HumanPose, h))?);
        }
        let mut outlets = Outlets::new("sim");
        for k in [TopicKey::TaskStatus, TopicKey::SimStatus] {
            outlets.add(&mut ros, k)?;
        }
        ros.join_graph()?;
        Ok(TeamSimEndpoints {
            ros,
            goals,
            robot_poses,
            human_poses,
            outlets,
        })
    }
}

/// Runs the team world in real time until it ends (with `exit_when_done`) or `stop` returns
/// true; returns the final result.
pub fn run_team_sim(
    config: &RosConfig,
    options: &crate::simnode::SimOptions,
    mut stop: impl FnMut() -> bool,
) -> Result<Value, RosError> {
    let pattern = options.pattern.unwrap_or(Pattern::RationalA);
    let ep = TeamEpisode::new(
        &options.layout,
        pattern,
        options.operator,
        Policy::Proposed,
        options.seed,
    )
    .map_err(|e| RosError::Layout(e.to_string()))?;
    let mut core = TeamSimCore::new(&ep, &config.frame);
    let e = TeamSimEndpoints::open(config, &options.layout)?;
    let publish = |out: Vec<TeamSimOutput>| {
        for o in out {
            let r = match o {
                TeamSimOutput::HumanPose(k, p) => e.human_poses[k].publish(p),
                TeamSimOutput::RobotPose(k, p) => e.robot_poses[k].publish(p),
                TeamSimOutput::TaskStatus(s) => {
                    e.outlets
                        .send(&e.ros, TopicKey::TaskStatus, Wire::text(s.text()), None);
                    Ok(())
                }
                TeamSimOutput::Status(ev) => {
                    let level = Some(ev.level());
                    e.outlets
                        .send(&e.ros, TopicKey::SimStatus, Wire::text(ev.text()), level);
                    Ok(())
                }
            };
            if let Err(why) = r {
                eprintln!("coplan ros sim: publishing failed: {why}");
            }
        }
    };
    eprintln!(
        "coplan ros sim: team layout {}, {} humans, {} robots, {} tasks, domain {} on {}",
        options.layout.name,
        e.human_poses.len(),
        e.robot_poses.len(),
        options.layout.tasks.len(),
        config.domain,
        e.ros.carrier_name()
    );
    let started = Instant::now();
    let mut k: u64 = 0;
    loop {
        for (r, sub) in e.goals.iter().enumerate() {
            for g in sub.drain() {
                publish(core.goal(r, &g));
            }
        }
        publish(core.step(Time::now()));
        if (options.exit_when_done && core.finished()) || stop() {
            crate::simnode::wait_for_last_acks(&e.outlets);
            return Ok(serde_json::to_value(core.result_event()).expect("status events serialise"));
        }
        k += 1;
        let next = started + Duration::from_secs_f64(k as f64 * DT);
        if let Some(d) = next.checked_duration_since(Instant::now()) {
            std::thread::sleep(d);
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn layout() -> Layout {
        Layout::from_json(include_str!("../../../examples/teams/depot-2h2r.json")).unwrap()
    }

    #[test]
    fn each_robot_flies_to_its_own_goal_and_every_agent_has_a_pose() {
        let l = layout();
        let ep = TeamEpisode::new(&l, Pattern::RationalA, 1, Policy::Proposed, 0).unwrap();
        let mut core = TeamSimCore::new(&ep, "map");
        let out = core.step(Time::default());
        let poses = |o: &[TeamSimOutput]| {
            o.iter()
                .filter(|x| {
                    matches!(
                        x,
                        TeamSimOutput::HumanPose(..) | TeamSimOutput::RobotPose(..)
                    )
                })
                .count()
        };
        assert_eq!(poses(&out), 4);
        let start = core.world().r_agents[1].pos;
        let goal = PoseStamped::at([2.0, 4.5], 1.0, 0.0, "map", Time::default());
        assert!(core.goal(1, &goal).is_empty());
        for _ in 0..300 {
            core.step(Time::default());
        }
        // Robot 1 flew towards its goal; robot 0, never commanded, stayed.
        assert!(dist(core.world().r_agents[1].pos, [2.0, 4.5]) < dist(start, [2.0, 4.5]) - 1.0);
        assert!(dist(core.world().r_agents[0].pos, l.robot_starts()[0]) < 1e-9);
        let other = PoseStamped::at([2.0, 4.5], 1.0, 0.0, "odom", Time::default());
        assert!(matches!(
            &core.goal(0, &other)[..],
            [TeamSimOutput::Status(SimEvent::Error { .. })]
        ));
    }
}
