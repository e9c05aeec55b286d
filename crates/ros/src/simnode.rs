//! The simulated world node: the coplan simulator stepped at 100 Hz in real time, publishing the
//! robot's and the human's poses and the task status, and flying the robot along the paths and
//! to the goals the planner publishes — so the whole loop runs over ROS 2 without Gazebo.
//!
//! The human moves by one of the simulator's behaviour models (or stands still); its pose can be
//! withheld for a stretch (`--human-pose-outage START,SECONDS`) to exercise a planner's
//! watchdog the way a tracker dropout would.
//!
//! Like a ROS simulator it also publishes `/tf` (`map` → `base_link` for the robot, `map` →
//! `human`), the robot's `nav_msgs/Odometry` and `/clock` (simulated time, from 0). Every stamp is
//! the wall clock, or with `use_sim_time` the simulated time on `/clock`: one clock for all.

use coplan_core::scene::distance as dist;
use std::time::{Duration, Instant};

use coplan_core::intent::Policy;
use coplan_core::scene::Point;
use coplan_sim::{Episode, Layout, Pattern, World, DT};
use serde_json::Value;

use crate::config::{RosConfig, TopicKey};
use crate::events::{Refusal, Refusals, SimCompletion, SimEvent, TaskSnapshot};
use crate::limits;
use crate::msg::{
    Clock, Odometry, Path, PoseStamped, PoseWithCovariance, TfMessage, Time, TransformStamped,
    Twist, TwistWithCovariance, Vector3,
};
use crate::param_server::ParamServer;
use crate::params::{Changes, Params, Value as ParamValue};
use crate::planner::node::{Outlets, Wire};
use crate::transport::{QosCheck, Ros, Sub};
use crate::RosError;

/// Settings of the simulated world.
#[derive(Debug, Clone)]
pub struct SimOptions {
    /// The layout.
    pub layout: Layout,
    /// The human's behaviour, or `None` for a human standing at its start.
    pub pattern: Option<Pattern>,
    /// Operator profile 1 or 2.
    pub operator: u8,
    /// Seed of the human model.
    pub seed: u64,
    /// Withhold the human's pose from `start` for `seconds` (simulated time).
    pub outage: Option<(f64, f64)>,
    /// Stop when every task is done (else keep publishing until stopped).
    pub exit_when_done: bool,
    /// Stamp everything with the simulated time published on `/clock` (else the wall clock).
    pub use_sim_time: bool,
}

/// What the simulated world receives.
#[derive(Debug, Clone)]
pub enum SimInput {
    /// A goal to fly to.
    Goal(PoseStamped),
    /// A path to follow.
    Path(Path),
}

/// What the simulated world publishes.
#[derive(Debug, Clone, PartialEq)]
pub enum SimOutput {
    /// The robot's pose.
    RobotPose(PoseStamped),
    /// The human's pose.
    HumanPose(PoseStamped),
    /// Task status (JSON `{"t", "completed": [ids], "epoch", "seq"}` on the wire).
    TaskStatus(TaskSnapshot),
    /// The same snapshot typed (`/coplan/tasks`).
    Tasks(crate::msg::DiagnosticStatus),
    /// An event (JSON on the wire, and on `/rosout` at its level).
    Status(SimEvent),
    /// The robot's and the human's transforms.
    Tf(TfMessage),
    /// The robot's odometry (boxed: its two covariances make it ten times a pose).
    Odom(Box<Odometry>),
    /// The simulated time.
    Clock(Time),
}

/// The simulated world's state.
pub struct SimCore<'e> {
    world: World<'e>,
    config: RosConfig,
    ids: Vec<String>,
    outage: Option<(f64, f64)>,
    commanded_end: Option<Point>,
    done_reported: bool,
    reported: usize,
    in_outage: bool,
    last_status_t: f64,
    warned_frame: bool,
    /// The arena: commands outside it are not flown.
    arena: coplan_core::scene::Rect,
    /// This run's epoch (on every task status, so a planner can tell a restart) and the
    /// snapshots' sequence number.
    epoch: String,
    seq: u64,
    /// Rate-limits the bad-command error events, per kind (in simulated time).
    refusals: Refusals,
}

fn heading(v: Point) -> f64 {
    if v[0].hypot(v[1]) < 1e-6 {
        0.0
    } else {
        v[1].atan2(v[0])
    }
}

impl<'e> SimCore<'e> {
    /// The world at time 0 for `ep`, the robot waiting for commands.
    pub fn new(ep: &'e Episode, config: RosConfig, options: &SimOptions) -> SimCore<'e> {
        let mut world = World::new(ep);
        world.drive_robot_externally();
        if options.pattern.is_none() {
            world.set_human_goal(None);
        }
        SimCore {
            world,
            ids: ep.layout.tasks.iter().map(|t| t.id.clone()).collect(),
            config,
            outage: options.outage,
            commanded_end: None,
            done_reported: false,
            reported: 0,
            in_outage: false,
            last_status_t: f64::NEG_INFINITY,
            warned_frame: false,
            arena: ep.layout.arena,
            epoch: run_epoch(),
            seq: 0,
            refusals: Refusals::default(),
        }
    }

    /// Sets the epoch the task status carries (a fresh one per run by default).
    pub fn with_epoch(mut self, epoch: impl Into<String>) -> Self {
        self.epoch = epoch.into();
        self
    }

    /// An error event about a refused command, at most one of its `kind` a second (simulated
    /// time), with the number not said since.
    fn refuse(&mut self, kind: Refusal, message: String) -> Vec<SimOutput> {
        let Some(n) = self.refusals.admit(kind, self.world.time()) else {
            return Vec::new();
        };
        vec![SimOutput::Status(SimEvent::error(message, n))]
    }

    /// `n` commands on `topic` that did not decode since the last report (`why`: the last
    /// reason), as a rate-limited error event.
    pub fn undecodable(&mut self, topic: &str, n: u64, why: &str) -> Vec<SimOutput> {
        let message = format!(
            "{n} sample(s) on {topic} dropped: they did not decode ({})",
            limits::echo(why)
        );
        self.refuse(Refusal::Undecodable, message)
    }

    /// Stops the robot where it is and says the command cannot be flown.
    fn unreachable(&mut self, goal: Point, message: &str) -> Vec<SimOutput> {
        let here = self.world.r_agent.pos;
        self.world.command_robot_goal(here);
        self.commanded_end = None;
        vec![SimOutput::Status(SimEvent::Unreachable {
            goal,
            message: message.into(),
        })]
    }

    /// The world (for tests).
    pub fn world(&self) -> &World<'e> {
        &self.world
    }

    /// `None` for a command in our frame; else what to publish about refusing it (said once).
    fn refuse_frame(&mut self, frame: &str, what: &str) -> Option<Vec<SimOutput>> {
        if frame == self.config.frame {
            return None;
        }
        if std::mem::replace(&mut self.warned_frame, true) {
            return Some(Vec::new());
        }
        Some(vec![SimOutput::Status(SimEvent::error(
            format!(
                "{what} in frame `{frame}` ignored: the simulator works in `{}` (no tf)",
                self.config.frame
            ),
            0,
        ))])
    }

    /// Handles a command.
    pub fn handle(&mut self, input: SimInput) -> Vec<SimOutput> {
        match input {
            SimInput::Goal(g) => {
                if let Some(out) = self.refuse_frame(&g.header.frame_id, "goal") {
                    return out;
                }
                if !g.finite() {
                    return self.refuse(
                        Refusal::NonFinitePose,
                        "goal with a non-finite position ignored".into(),
                    );
                }
                let p = g.xy();
                // Goals repeat at 100 Hz in mode 2 and end the path just sent in mode 1: only a
                // new point is planned for.
                if self.commanded_end.is_some_and(|e| dist(e, p) < 0.01) {
                    return Vec::new();
                }
                if !self.arena.contains(p) {
                    return self.unreachable(p, "the goal is outside the arena; the robot stops");
                }
                self.commanded_end = Some(p);
                if self.world.command_robot_goal(p) {
                    Vec::new()
                } else {
                    vec![SimOutput::Status(SimEvent::Unreachable {
                        goal: p,
                        message:
                            "no path to the goal around the layout's obstacles; the robot stops"
                                .into(),
                    })]
                }
            }
            SimInput::Path(path) => {
                if let Some(out) = self.refuse_frame(&path.header.frame_id, "path") {
                    return out;
                }
                if path.poses.len() > limits::MAX_PATH_POSES {
                    let message = format!(
                        "path of {} poses refused, not flown: the limit is {} poses \
                         (coplan_ros::limits::MAX_PATH_POSES)",
                        path.poses.len(),
                        limits::MAX_PATH_POSES
                    );
                    return self.refuse(Refusal::PathTooLong, message);
                }
                let pts: Vec<Point> = path
                    .poses
                    .iter()
                    .filter(|p| p.finite())
                    .map(PoseStamped::xy)
                    .collect();
                if pts.is_empty() {
                    return self.refuse(
                        Refusal::NonFinitePose,
                        format!(
                            "path of {} poses without one finite position ignored",
                            path.poses.len()
                        ),
                    );
                }
                if let Some(&out) = pts.iter().find(|&&q| !self.arena.contains(q)) {
                    return self.unreachable(out, "the path leaves the arena; the robot stops");
                }
                let here = self.world.r_agent.pos;
                let mut full = vec![here];
                full.extend_from_slice(&pts[join_at(&pts, here)..]);
                self.commanded_end = pts.last().copied();
                self.world.command_robot_path(full);
                Vec::new()
            }
        }
    }

    /// Whether the episode is over (every task done or the time limit).
    pub fn finished(&self) -> bool {
        self.world.finished()
    }

    /// Advances one 10 ms step and returns what to publish, stamped `stamp`.
    pub fn step(&mut self, stamp: Time) -> Vec<SimOutput> {
        let mut out = Vec::new();
        if !self.world.finished() {
            self.world.step();
        }
        let t = self.world.time();
        let frame = self.config.frame.clone();
        let z = self.config.height;
        let r = &self.world.r_agent;
        let robot = PoseStamped::at(r.pos, z, heading(r.vel), &frame, stamp);
        let mut transforms = vec![TransformStamped::of(&robot, "base_link")];
        // The body frame faces the velocity, so the twist is forward speed only.
        let odom = Odometry {
            header: robot.header.clone(),
            child_frame_id: "base_link".into(),
            pose: PoseWithCovariance {
                pose: robot.pose,
                ..PoseWithCovariance::default()
            },
            twist: TwistWithCovariance {
                twist: Twist {
                    linear: Vector3 {
                        x: r.vel[0].hypot(r.vel[1]),
                        ..Vector3::default()
                    },
                    ..Twist::default()
                },
                ..TwistWithCovariance::default()
            },
        };
        out.push(SimOutput::Clock(Time::default().plus(t)));
        out.push(SimOutput::RobotPose(robot));
        out.push(SimOutput::Odom(Box::new(odom)));
        let outage = self.outage.is_some_and(|(s, d)| t >= s && t < s + d);
        if outage != self.in_outage {
            self.in_outage = outage;
            out.push(SimOutput::Status(match outage {
                true => SimEvent::HumanPoseOutage { t },
                false => SimEvent::HumanPoseBack { t },
            }));
        }
        let h = &self.world.h_agent;
        let human = PoseStamped::at(h.pos, 0.0, heading(h.vel), &frame, stamp);
        // The transform is the world's truth, the pose topic is the tracker's (it drops out).
        transforms.push(TransformStamped::of(&human, "human"));
        out.push(SimOutput::Tf(TfMessage { transforms }));
        if !outage {
            out.push(SimOutput::HumanPose(human));
        }
        let completions = self.world.completions();
        let changed = completions.len() > self.reported;
        for c in &completions[self.reported..] {
            out.push(SimOutput::Status(SimEvent::Completed(self.completion(c))));
        }
        self.reported = completions.len();
        if changed || t - self.last_status_t >= 1.0 {
            self.last_status_t = t;
            let done: Vec<String> = self
                .ids
                .iter()
                .zip(self.world.completed())
                .filter(|(_, c)| **c)
                .map(|(id, _)| id.clone())
                .collect();
            self.seq += 1;
            out.push(SimOutput::TaskStatus(TaskSnapshot {
                t,
                completed: done,
                epoch: self.epoch.clone(),
                seq: self.seq,
            }));
            out.push(SimOutput::Tasks(self.tasks_status(t)));
        }
        if self.world.finished() && !self.done_reported {
            self.done_reported = true;
            out.push(SimOutput::Status(self.result_event()));
        }
        out
    }

    /// The task status as `diagnostic_msgs/DiagnosticStatus`: `epoch`, `seq` and `t`, then one
    /// pair per task (`done` or `pending`), in the layout's order.
    fn tasks_status(&self, t: f64) -> crate::msg::DiagnosticStatus {
        use crate::msg::KeyValue;
        let kv = |key: &str, value: String| KeyValue {
            key: key.to_string(),
            value,
        };
        let completed = self.world.completed();
        let n_done = completed.iter().filter(|c| **c).count();
        let mut values = vec![
            kv("epoch", self.epoch.to_string()),
            kv("seq", self.seq.to_string()),
            kv("t", format!("{t:.2}")),
        ];
        values.extend(
            self.ids
                .iter()
                .zip(completed)
                .map(|(id, &c)| kv(id, if c { "done" } else { "pending" }.to_string())),
        );
        crate::msg::DiagnosticStatus {
            level: 0,
            name: "coplan/sim tasks".into(),
            message: format!("{n_done} of {} tasks done", self.ids.len()),
            hardware_id: "coplan-sim".into(),
            values,
        }
    }

    /// A completion by task id.
    fn completion(&self, c: &coplan_sim::Completion) -> SimCompletion {
        SimCompletion {
            task: self.ids[c.task].clone(),
            t: c.time,
            by: c.by.name(),
        }
    }

    /// The episode's result as the final status event.
    pub fn result_event(&self) -> SimEvent {
        let r = self.world.result();
        SimEvent::Finished {
            timed_out: r.timed_out,
            completion_time: r.completion_time,
            robot_distance: r.robot_distance,
            human_distance: r.human_distance,
            completions: r.completions.iter().map(|c| self.completion(c)).collect(),
        }
    }

    /// The episode's result as JSON (the final status event's).
    pub fn result_json(&self) -> Value {
        serde_json::to_value(self.result_event()).expect("status events serialise")
    }
}

/// How close the robot must be to a path, metres, to join it where it is rather than at its
/// first waypoint.
const JOIN_RADIUS: f64 = 0.3;

/// The index of the first waypoint of `pts` to fly to from `here`: 0, unless the robot is
/// already within [`JOIN_RADIUS`] of a later stretch of the path (a restarted simulator that got
/// the latched goal before the latched path has flown part of the way): then the end of the
/// last such segment, so it never flies back along a path it is on.
fn join_at(pts: &[Point], here: Point) -> usize {
    let mut at = 0;
    for (i, w) in pts.windows(2).enumerate() {
        let (a, b) = (w[0], w[1]);
        let ab = [b[0] - a[0], b[1] - a[1]];
        let len2 = ab[0] * ab[0] + ab[1] * ab[1];
        let t = if len2 > 0.0 {
            (((here[0] - a[0]) * ab[0] + (here[1] - a[1]) * ab[1]) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let q = [a[0] + t * ab[0], a[1] + t * ab[1]];
        if dist(q, here) <= JOIN_RADIUS && t > 0.0 {
            at = i + 1;
        }
    }
    at
}

/// A fresh epoch for a run: the wall clock in nanoseconds and the process id (two runs of the
/// simulator never share one).
fn run_epoch() -> String {
    let ns = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    format!("{ns}-{}", std::process::id())
}

/// Where a simulator output goes, as what, and a status event's level.
fn sim_wire(o: SimOutput) -> (TopicKey, Wire, Option<u8>) {
    match o {
        SimOutput::RobotPose(p) => (TopicKey::RobotPose, Wire::Pose(p), None),
        SimOutput::HumanPose(p) => (TopicKey::HumanPose, Wire::Pose(p), None),
        SimOutput::TaskStatus(s) => (TopicKey::TaskStatus, Wire::text(s.text()), None),
        SimOutput::Tasks(m) => (TopicKey::Tasks, Wire::Diagnostic(m), None),
        SimOutput::Tf(m) => (TopicKey::Tf, Wire::Tf(m), None),
        SimOutput::Odom(m) => (TopicKey::Odom, Wire::Odom(m), None),
        SimOutput::Clock(t) => (TopicKey::Clock, Wire::Clock(Clock { clock: t }), None),
        SimOutput::Status(e) => (TopicKey::SimStatus, Wire::text(e.text()), Some(e.level())),
    }
}

/// How long an exiting simulator waits for its subscribers to acknowledge the last samples.
const EXIT_WAIT: Duration = Duration::from_secs(2);

/// The simulator's parameters, all read-only: the bridge's settings and those it was started
/// with, by the names of its flags.
pub fn sim_parameters(config: &RosConfig, options: &SimOptions) -> Params {
    let mut p = Params::new("sim");
    p.declare_config(config);
    let human = options.pattern.map_or("still", Pattern::name);
    let fixed = [
        (
            "human",
            ParamValue::String(human.into()),
            "the human's behaviour",
        ),
        (
            "operator",
            ParamValue::Integer(i64::from(options.operator)),
            "operator profile",
        ),
        (
            "seed",
            ParamValue::Integer(i64::try_from(options.seed).unwrap_or(i64::MAX)),
            "seed of the human model",
        ),
        (
            "exit_when_done",
            ParamValue::Bool(options.exit_when_done),
            "exit when every task is done",
        ),
        (
            "use_sim_time",
            ParamValue::Bool(options.use_sim_time),
            "stamp with the simulated time",
        ),
    ];
    for (name, v, d) in fixed {
        p.fixed(name, v, d);
    }
    p
}

/// The simulator's endpoints: its node, the inputs, the publishers and the parameter services.
struct SimEndpoints {
    ros: Ros,
    goal: Sub<PoseStamped>,
    path: Sub<Path>,
    outlets: Outlets,
    params: ParamServer,
}

impl SimEndpoints {
    /// Joins the domain with the simulator's endpoints, the inputs first, then the graph and
    /// the parameter services.
    fn open(config: &RosConfig, options: &SimOptions) -> Result<SimEndpoints, RosError> {
        let mut ros = Ros::new(config, "sim")?;
        let goal = ros.subscription::<PoseStamped>(TopicKey::Goal)?;
        let path = ros.subscription::<Path>(TopicKey::Path)?;
        let mut outlets = Outlets::new("sim");
        for k in [
            TopicKey::RobotPose,
            TopicKey::HumanPose,
            TopicKey::TaskStatus,
            TopicKey::Tasks,
            TopicKey::SimStatus,
            TopicKey::Tf,
            TopicKey::Odom,
            TopicKey::Clock,
        ] {
            outlets.add(&mut ros, k)?;
        }
        ros.join_graph_unannounced()?;
        let params = ParamServer::open(&mut ros, sim_parameters(config, options))?;
        Ok(SimEndpoints {
            ros,
            goal,
            path,
            outlets,
            params,
        })
    }
}

/// Reliable readers get the last samples before the writers go, a lost one repaired: waits up
/// to [`EXIT_WAIT`] for them all, and says so if they did not all acknowledge.
pub(crate) fn wait_for_last_acks(outlets: &Outlets) {
    if !outlets.wait_for_acks(EXIT_WAIT) {
        eprintln!(
            "coplan ros sim: some subscribers had not acknowledged the last samples after {} s; \
             exiting anyway",
            EXIT_WAIT.as_secs_f64()
        );
    }
}

/// Runs the simulated world in real time until the episode ends (with `exit_when_done`) or
/// `stop` returns true; returns the final result.
pub fn run_sim(
    config: &RosConfig,
    options: &SimOptions,
    mut stop: impl FnMut() -> bool,
) -> Result<Value, RosError> {
    // The robot's policy is the planner's business; the episode's own is never consulted.
    let ep = Episode::new(
        &options.layout,
        options.pattern.unwrap_or(Pattern::RationalA),
        options.operator,
        Policy::Proposed,
        options.seed,
    )
    .map_err(|e| RosError::Layout(e.to_string()))?;
    let mut core = SimCore::new(&ep, config.clone(), options);
    let SimEndpoints {
        ros,
        goal,
        path,
        outlets,
        mut params,
    } = SimEndpoints::open(config, options)?;
    let publish = |out: Vec<SimOutput>| {
        for o in out {
            let (key, wire, level) = sim_wire(o);
            outlets.send(&ros, key, wire, level);
        }
    };
    eprintln!(
        "coplan ros sim: layout {}, {} tasks, domain {} on {}",
        options.layout.name,
        options.layout.tasks.len(),
        config.domain,
        ros.carrier_name()
    );
    let mut endpoints: Vec<&dyn QosCheck> = vec![&goal, &path];
    endpoints.extend(outlets.checks());
    let started = Instant::now();
    let mut k: u64 = 0;
    loop {
        for p in path.drain() {
            publish(core.handle(SimInput::Path(p)));
        }
        for g in goal.drain() {
            publish(core.handle(SimInput::Goal(g)));
        }
        let dropped = [
            (goal.topic(), goal.take_dropped()),
            (path.topic(), path.take_dropped()),
        ];
        for (topic, d) in dropped {
            if let Some((n, why)) = d {
                publish(core.undecodable(topic, n, &why));
            }
        }
        // Every parameter of the simulator is read-only: a set is refused before it gets here.
        params.serve(&mut |_: &Changes| Err("the simulator has no live parameters".into()));
        if k % 100 == 0 {
            publish(
                endpoints
                    .iter()
                    .flat_map(|e| e.mismatches())
                    .map(|m| SimOutput::Status(SimEvent::QosIncompatible(m)))
                    .collect(),
            );
        }
        let stamp = if options.use_sim_time {
            Time::default().plus(core.world().time() + DT)
        } else {
            Time::now()
        };
        publish(core.step(stamp));
        if (options.exit_when_done && core.finished()) || stop() {
            wait_for_last_acks(&outlets);
            return Ok(core.result_json());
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
        Layout::from_json(
            r#"{"tasks": [
              {"id": "a", "kind": "independent", "pos": [3, 3]},
              {"id": "b", "kind": "independent", "pos": [9, 3]}],
              "robot_start": [1, 1], "human_start": [11, 1],
              "obstacles": [{"min": [5, 0], "max": [6, 4]}]}"#,
        )
        .unwrap()
    }

    fn options(pattern: Option<Pattern>, outage: Option<(f64, f64)>) -> SimOptions {
        SimOptions {
            layout: layout(),
            pattern,
            operator: 1,
            seed: 1,
            outage,
            exit_when_done: true,
            use_sim_time: false,
        }
    }

    #[test]
    fn the_robot_waits_then_flies_to_a_goal_around_obstacles() {
        let l = layout();
        let ep = Episode::new(&l, Pattern::RationalA, 1, Policy::Proposed, 1).unwrap();
        let opts = options(None, None);
        let mut sim = SimCore::new(&ep, RosConfig::default(), &opts);
        for _ in 0..50 {
            sim.step(Time::default());
        }
        assert_eq!(sim.world().r_agent.pos, [1.0, 1.0], "no command, no motion");
        let goal = PoseStamped::at([9.0, 3.0], 1.0, 0.0, "map", Time::default());
        assert!(sim.handle(SimInput::Goal(goal)).is_empty());
        let mut max_in_wall = 0usize;
        for _ in 0..3000 {
            sim.step(Time::default());
            let p = sim.world().r_agent.pos;
            if p[0] > 5.0 && p[0] < 6.0 && p[1] < 4.0 {
                max_in_wall += 1;
            }
        }
        assert!(
            dist(sim.world().r_agent.pos, [9.0, 3.0]) < 0.2,
            "{:?}",
            sim.world().r_agent.pos
        );
        assert_eq!(max_in_wall, 0, "the robot went through the obstacle");
        assert!(sim.world().completed()[1], "the task at the goal is done");
    }

    #[test]
    fn tf_odometry_and_clock_follow_the_world() {
        let l = layout();
        let ep = Episode::new(&l, Pattern::RationalA, 1, Policy::Proposed, 1).unwrap();
        let opts = options(Some(Pattern::RationalA), Some((0.0, 10.0)));
        let mut sim = SimCore::new(&ep, RosConfig::default(), &opts);
        let goal = PoseStamped::at([3.0, 3.0], 1.0, 0.0, "map", Time::default());
        sim.handle(SimInput::Goal(goal));
        let (mut clock, mut tf, mut odom) = (None, None, None);
        for _ in 0..100 {
            for o in sim.step(Time { sec: 7, nanosec: 0 }) {
                match o {
                    SimOutput::Clock(t) => clock = Some(t),
                    SimOutput::Tf(m) => tf = Some(m),
                    SimOutput::Odom(m) => odom = Some(m),
                    SimOutput::HumanPose(_) => panic!("the human's pose is withheld"),
                    _ => {}
                }
            }
        }
        let clock = clock.unwrap();
        assert!(
            (clock.seconds() - sim.world().time()).abs() < 1e-9,
            "{clock:?}"
        );
        let tf = tf.unwrap();
        let frames: Vec<(&str, &str)> = tf
            .transforms
            .iter()
            .map(|t| (t.header.frame_id.as_str(), t.child_frame_id.as_str()))
            .collect();
        assert_eq!(frames, [("map", "base_link"), ("map", "human")]);
        let r = sim.world().r_agent.pos;
        let h = sim.world().h_agent.pos;
        let tr = |i: usize| tf.transforms[i].transform.translation;
        assert_eq!([tr(0).x, tr(0).y], r);
        // The transform is the truth even while the tracker's pose topic is silent.
        assert_eq!([tr(1).x, tr(1).y], h);
        let odom = odom.unwrap();
        assert_eq!(odom.child_frame_id, "base_link");
        assert_eq!(odom.header.stamp, Time { sec: 7, nanosec: 0 });
        let v = sim.world().r_agent.vel;
        assert!((odom.twist.twist.linear.x - v[0].hypot(v[1])).abs() < 1e-12);
        assert!(
            odom.twist.twist.linear.x > 0.1,
            "the robot is flying to its goal"
        );
    }

    #[test]
    fn outage_withholds_human_poses_and_says_so() {
        let l = layout();
        let ep = Episode::new(&l, Pattern::RationalA, 1, Policy::Proposed, 1).unwrap();
        let opts = options(Some(Pattern::RationalA), Some((0.5, 0.3)));
        let mut sim = SimCore::new(&ep, RosConfig::default(), &opts);
        let mut human = Vec::new();
        let mut events = Vec::new();
        for k in 0..100 {
            for o in sim.step(Time::default()) {
                match o {
                    SimOutput::HumanPose(_) => human.push(k),
                    SimOutput::Status(s) => events.push(s.text()),
                    _ => {}
                }
            }
        }
        // About 30 steps have t in [0.5, 0.8) (one either way from rounding of k·0.01).
        assert!((69..=71).contains(&human.len()), "{human:?}");
        assert!(!human.contains(&60));
        assert!(events.iter().any(|e| e.contains("human_pose_outage")));
        assert!(events.iter().any(|e| e.contains("human_pose_back")));
    }

    #[test]
    fn commands_in_another_frame_are_refused_once() {
        let l = layout();
        let ep = Episode::new(&l, Pattern::RationalA, 1, Policy::Proposed, 1).unwrap();
        let opts = options(None, None);
        let mut sim = SimCore::new(&ep, RosConfig::default(), &opts);
        let g = PoseStamped::at([9.0, 3.0], 1.0, 0.0, "odom", Time::default());
        let out = sim.handle(SimInput::Goal(g.clone()));
        assert!(
            matches!(&out[..], [SimOutput::Status(s)] if s.text().contains("odom")),
            "{out:?}"
        );
        assert!(sim.handle(SimInput::Goal(g)).is_empty());
        sim.step(Time::default());
        assert_eq!(sim.world().r_agent.pos, [1.0, 1.0]);
    }

    #[test]
    fn a_goal_outside_the_arena_is_unreachable_and_the_robot_stays() {
        let l = layout();
        let ep = Episode::new(&l, Pattern::RationalA, 1, Policy::Proposed, 1).unwrap();
        let opts = options(None, None);
        let mut sim = SimCore::new(&ep, RosConfig::default(), &opts);
        let g = PoseStamped::at([100.0, 100.0], 1.0, 0.0, "map", Time::default());
        let out = sim.handle(SimInput::Goal(g));
        assert!(
            matches!(&out[..], [SimOutput::Status(s)] if s.text().contains("unreachable") && s.text().contains("arena")),
            "{out:?}"
        );
        let path = Path::through(&[[2.0, 1.0], [30.0, 1.0]], 1.0, "map", Time::default());
        let out = sim.handle(SimInput::Path(path));
        assert!(
            matches!(&out[..], [SimOutput::Status(s)] if s.text().contains("unreachable")),
            "{out:?}"
        );
        for _ in 0..300 {
            sim.step(Time::default());
        }
        assert_eq!(
            sim.world().r_agent.pos,
            [1.0, 1.0],
            "the robot did not move"
        );
    }

    #[test]
    fn non_finite_commands_are_refused_with_one_error_a_second() {
        let l = layout();
        let ep = Episode::new(&l, Pattern::RationalA, 1, Policy::Proposed, 1).unwrap();
        let opts = options(None, None);
        let mut sim = SimCore::new(&ep, RosConfig::default(), &opts);
        let nan = PoseStamped::at([f64::NAN, 1.0], 1.0, 0.0, "map", Time::default());
        let out = sim.handle(SimInput::Goal(nan.clone()));
        assert!(
            matches!(&out[..], [SimOutput::Status(s)] if s.text().contains("non-finite")),
            "{out:?}"
        );
        let mut path = Path::through(&[[2.0, 1.0], [3.0, 1.0]], 1.0, "map", Time::default());
        for p in &mut path.poses {
            p.pose.position.y = f64::NAN;
        }
        assert!(
            sim.handle(SimInput::Path(path.clone())).is_empty(),
            "rate-limited"
        );
        assert!(sim.handle(SimInput::Goal(nan)).is_empty(), "rate-limited");
        for _ in 0..101 {
            sim.step(Time::default());
        }
        let out = sim.handle(SimInput::Path(path));
        let SimOutput::Status(s) = &out[0] else {
            panic!("{out:?}")
        };
        let e: Value = serde_json::from_str(&s.text()).unwrap();
        assert_eq!(e["suppressed"], 2, "{e}");
        assert!(e["message"].as_str().unwrap().contains("2 poses"), "{e}");
        assert_eq!(sim.world().r_agent.pos, [1.0, 1.0]);
    }

    /// Issue 32 (7): a path of 10⁵ poses was taken and crawled; beyond
    /// `limits::MAX_PATH_POSES` one is refused with an event naming the limit, and one at the
    /// limit is flown.
    #[test]
    fn a_path_beyond_the_limit_is_refused_and_one_at_it_is_flown() {
        let l = layout();
        let ep = Episode::new(&l, Pattern::RationalA, 1, Policy::Proposed, 1).unwrap();
        let opts = options(None, None);
        let mut sim = SimCore::new(&ep, RosConfig::default(), &opts);
        let line = |n: usize| -> Vec<Point> {
            (0..n)
                .map(|i| [1.0 + 3.0 * i as f64 / (n - 1) as f64, 1.0])
                .collect()
        };
        let long = Path::through(
            &line(limits::MAX_PATH_POSES + 1),
            1.0,
            "map",
            Time::default(),
        );
        let out = sim.handle(SimInput::Path(long.clone()));
        let [SimOutput::Status(s)] = &out[..] else {
            panic!("{out:?}")
        };
        assert!(s.text().contains("MAX_PATH_POSES"), "{}", s.text());
        assert!(sim.handle(SimInput::Path(long)).is_empty(), "rate-limited");
        for _ in 0..100 {
            sim.step(Time::default());
        }
        assert_eq!(sim.world().r_agent.pos, [1.0, 1.0], "not flown");
        let at = Path::through(&line(limits::MAX_PATH_POSES), 1.0, "map", Time::default());
        assert!(sim.handle(SimInput::Path(at)).is_empty());
        for _ in 0..600 {
            sim.step(Time::default());
        }
        let p = sim.world().r_agent.pos;
        assert!(dist(p, [4.0, 1.0]) < 0.1, "flown to its end: {p:?}");
    }

    #[test]
    fn task_status_carries_the_run_epoch_and_a_rising_sequence() {
        let l = layout();
        let ep = Episode::new(&l, Pattern::RationalA, 1, Policy::Proposed, 1).unwrap();
        let opts = options(None, None);
        let mut sim = SimCore::new(&ep, RosConfig::default(), &opts).with_epoch("e1");
        let mut seqs = Vec::new();
        let mut typed = Vec::new();
        for _ in 0..250 {
            for o in sim.step(Time::default()) {
                match o {
                    SimOutput::TaskStatus(s) => {
                        let v: Value = serde_json::from_str(&s.text()).unwrap();
                        assert_eq!(v["epoch"], "e1");
                        seqs.push(v["seq"].as_u64().unwrap());
                    }
                    SimOutput::Tasks(d) => typed.push(d),
                    _ => {}
                }
            }
        }
        assert!(seqs.len() >= 3, "{seqs:?}");
        // The typed twin says the same, snapshot for snapshot: epoch, seq, then every task.
        assert_eq!(typed.len(), seqs.len());
        for (d, seq) in typed.iter().zip(&seqs) {
            let get = |k: &str| {
                d.values
                    .iter()
                    .find(|kv| kv.key == k)
                    .map(|kv| kv.value.clone())
            };
            assert_eq!(get("epoch").as_deref(), Some("e1"));
            assert_eq!(get("seq"), Some(seq.to_string()));
            for t in &l.tasks {
                assert!(
                    matches!(get(&t.id).as_deref(), Some("done" | "pending")),
                    "{d:?}"
                );
            }
        }
        assert!(seqs.windows(2).all(|w| w[1] == w[0] + 1), "{seqs:?}");
        let other = SimCore::new(&ep, RosConfig::default(), &opts);
        assert_ne!(other.epoch, sim.epoch, "every run has its own epoch");
    }

    #[test]
    fn a_path_that_arrives_after_its_goal_is_joined_where_the_robot_is() {
        let l = layout();
        let ep = Episode::new(&l, Pattern::RationalA, 1, Policy::Proposed, 1).unwrap();
        let opts = options(None, None);
        let mut sim = SimCore::new(&ep, RosConfig::default(), &opts);
        // The latched goal first (as a restarted simulator may get it), then its path.
        let g = PoseStamped::at([4.0, 1.0], 1.0, 0.0, "map", Time::default());
        sim.handle(SimInput::Goal(g));
        for _ in 0..100 {
            sim.step(Time::default());
        }
        let x0 = sim.world().r_agent.pos[0];
        assert!(x0 > 1.2, "the robot set off: {x0}");
        let path = Path::through(&[[1.0, 1.0], [4.0, 1.0]], 1.0, "map", Time::default());
        assert!(sim.handle(SimInput::Path(path)).is_empty());
        let mut least = x0;
        for _ in 0..300 {
            sim.step(Time::default());
            least = least.min(sim.world().r_agent.pos[0]);
        }
        assert!(
            least >= x0 - 1e-9,
            "it flew back to the path's start: {least} < {x0}"
        );
        assert!(dist(sim.world().r_agent.pos, [4.0, 1.0]) < 0.1);
        // Far from a path, the robot flies from its first waypoint.
        assert_eq!(join_at(&[[0.0, 5.0], [4.0, 5.0]], [2.0, 1.0]), 0);
        assert_eq!(
            join_at(&[[0.0, 1.0], [4.0, 1.0], [4.0, 3.0]], [2.0, 1.1]),
            1
        );
    }
}
