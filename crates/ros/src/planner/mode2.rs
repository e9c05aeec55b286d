//! Mode 2 of the planner node: the intent belief and the coordinator fed by every human pose
//! (the goal goes out at once, stamped with the pose it answers), the task status (full
//! snapshots with an epoch and a sequence number), the mode-2 questions (beyond the paper,
//! `--ask`) and the pose watchdog that holds the robot when a feed goes quiet.

use coplan_core::escalate::{Ask, Escalation, EscalationParams, Reply, Verdict};
use coplan_core::intent::{
    CoordParams, Coordinator, IntentBelief, IntentParams, LookaheadParams, Policy, Reason, Task,
};
use coplan_core::scene::Point;
use coplan_core::wire::{completed_ids, IntentReport};
use coplan_sim::Layout;
use serde::Deserialize;

use std::sync::Mutex;

use super::io::{status, Model, Output, PERIOD};
use crate::config::{RosConfig, TopicKey};
use crate::events::{IntentMsg, PlannerEvent, Refusal};
use crate::limits;
use crate::msg::{PoseStamped, Time};
use crate::RosError;

pub(super) struct Mode2 {
    ids: Vec<String>,
    positions: Vec<Point>,
    belief: IntentBelief,
    coord: Coordinator,
    completed: Vec<bool>,
    /// Receipt time (node seconds) and stamp of the last human pose.
    last_human: Option<(f64, Time)>,
    /// The hold point (the robot's pose when holding started) and why the robot holds.
    holding: Option<(Point, Stale)>,
    last_publish: f64,
    target: Option<usize>,
    reason: Reason,
    /// The belief's settings, to start it afresh after a restart.
    intent: IntentParams,
    /// The task status's epoch and sequence number last seen.
    epoch: Option<String>,
    seq: Option<u64>,
    /// The asking rule and its open question (beyond the paper; `None` without `--ask`).
    escalation: Option<Escalation>,
    question: Option<Ask>,
    /// Whether the wait for a first robot pose has been said.
    started_waiting: bool,
    /// The least distance of a goal from the human's pose, metres (0: none, the paper).
    human_clearance: f64,
}

/// What mode 2 reads of the rest of the node at a pose or a tick: the settings, the robot's
/// last pose and its receipt time (node seconds), and whether mode 1 flies a plan (it then owns
/// the goal).
#[derive(Clone, Copy)]
pub(super) struct Feeds<'a> {
    pub(super) config: &'a RosConfig,
    pub(super) robot: Option<Point>,
    pub(super) robot_at: Option<f64>,
    pub(super) flying: bool,
}

impl Mode2 {
    /// New belief parameters and τ_intent from the next human pose on (checked by the core;
    /// the belief and the coordinator's commitment stay).
    pub(super) fn set_intent(&mut self, intent: IntentParams) -> Result<(), String> {
        self.belief.set_params(intent).map_err(|e| e.to_string())?;
        self.coord.set_tau(intent.tau_intent);
        self.intent = intent;
        Ok(())
    }

    /// Mode 2 over `layout`'s tasks with the node's `policy`, belief settings `intent` and
    /// asking rule `ask`.
    pub(super) fn new(
        layout: &Layout,
        policy: Policy,
        intent: IntentParams,
        ask: Option<EscalationParams>,
        human_clearance: f64,
    ) -> Result<Mode2, RosError> {
        let tasks: Vec<Task> = layout.core_tasks();
        let positions: Vec<Point> = tasks.iter().map(|t| t.pos).collect();
        // The look-ahead plans with path lengths around the layout's obstacles.
        let planner = coplan_sim::Planner::new(layout).map_err(|e| RosError::Config {
            field: "layout".into(),
            reason: e.to_string(),
        })?;
        let distances = coplan_sim::PathDistances::new(&planner, &positions);
        Ok(Mode2 {
            ids: layout.tasks.iter().map(|t| t.id.clone()).collect(),
            belief: IntentBelief::new(&positions, intent),
            coord: Coordinator::new(
                &tasks,
                policy,
                CoordParams {
                    tau: intent.tau_intent,
                    r_commit: layout.r_commit,
                    wait_timeout: layout.wait_timeout,
                    arrive_radius: layout.completion_radius,
                },
            )
            .with_distances(Box::new(distances))
            .with_lookahead(LookaheadParams {
                dwell: layout.dwell,
                ..LookaheadParams::default()
            }),
            completed: vec![false; tasks.len()],
            positions,
            last_human: None,
            holding: None,
            last_publish: f64::NEG_INFINITY,
            target: None,
            reason: Reason::Keep,
            intent,
            epoch: None,
            seq: None,
            escalation: ask.map(Escalation::new),
            question: None,
            started_waiting: false,
            human_clearance,
        })
    }

    /// Whether the watchdog holds the robot.
    pub(super) fn holding(&self) -> bool {
        self.holding.is_some()
    }

    /// A hold for a quiet robot feed ends when the robot's pose is back at `now` (and the
    /// human's is fresh, within `human_timeout`).
    pub(super) fn robot_back(&mut self, now: f64, human_timeout: f64) -> Option<Output> {
        let human_fresh = self
            .last_human
            .is_some_and(|(t, _)| now - t <= human_timeout);
        if !(matches!(self.holding, Some((_, Stale::Robot))) && human_fresh) {
            return None;
        }
        self.holding = None;
        Some(status(PlannerEvent::Resume {
            message: "robot pose is back".into(),
        }))
    }

    /// The asking rule's step at a human pose (robot at `r`, human at `h`, node time `now`):
    /// the question and a status event when it asks.
    fn ask_if_it_pays(&mut self, r: Point, h: Point, now: f64) -> Option<Vec<Output>> {
        let esc = self.escalation.as_mut()?;
        let verdict = esc.step_with(now, r, h, &self.belief, &self.coord, &self.completed);
        let Verdict::Ask { ask, saving } = verdict else {
            return None;
        };
        self.question = Some(ask);
        let text = coplan_dialogue::intent_question::ask_text(ask, &self.ids);
        let tasks = ask
            .tasks()
            .into_iter()
            .flatten()
            .map(|i| self.ids[i].clone())
            .collect();
        Some(vec![
            Output::Question(text.clone()),
            status(PlannerEvent::IntentQuestion {
                question: text,
                tasks,
                saving,
            }),
        ])
    }
}

/// Which pose feed went quiet.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stale {
    Human,
    Robot,
}

/// The task status: a full snapshot of the completed tasks (a task missing from it is not
/// done, so a restart clears completions), with the publisher's epoch (a new one means it
/// restarted) and a sequence number within the epoch (older snapshots are dropped).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TaskStatusMsg {
    completed: Vec<String>,
    #[serde(default)]
    #[allow(dead_code)]
    t: Option<f64>,
    #[serde(default)]
    epoch: Option<String>,
    #[serde(default)]
    seq: Option<u64>,
}

impl Mode2 {
    /// An answer to the open mode-2 question, if there is one: read by the dialogue layer's
    /// reader (`model`'s) and entered into the belief as evidence.
    pub(super) fn answer(
        &mut self,
        text: &str,
        model: &Mutex<Option<Model>>,
    ) -> Option<Vec<Output>> {
        let m = self;
        let ask = m.question?;
        let esc = m.escalation.as_mut()?;
        let t = m.last_human.map_or(0.0, |(at, _)| at);
        if !esc.is_open(t) {
            m.question = None;
            return None;
        }
        // The planner's language backend reads it (the offline one by default); while a mode-1
        // session holds the backend, the offline reader does. A backend that fails reads as
        // "don't know": an answer is evidence, and none is used rather than a guess.
        let question = coplan_dialogue::intent_question::ask_text(ask, &m.ids);
        let mut failed = None;
        let reply = match model.lock().unwrap_or_else(|e| e.into_inner()).as_mut() {
            Some(model) => match model.interpret_intent(ask, &question, text, &m.ids) {
                Ok(r) => r,
                Err(e) => {
                    failed = Some(e.to_string());
                    Reply::DontKnow
                }
            },
            None => coplan_dialogue::intent_question::read_reply(ask, text, &m.ids),
        };
        esc.answer(reply, &mut m.belief);
        // And into the behaviour posterior the look-ahead plans against (issue 38).
        if let Some(k) = m.coord.knowledge_mut() {
            esc.answer_knowledge(reply, k);
        }
        m.question = None;
        let reading = match reply {
            Reply::Taking(i) => format!("taking {}", m.ids[i]),
            Reply::NotTaking(i) => format!("not taking {}", m.ids[i]),
            Reply::DontKnow => "not clear: nothing changes".to_string(),
        };
        let mut out = Vec::new();
        if let Some(e) = failed {
            out.push(status(PlannerEvent::error(format!(
                "the language backend could not read the answer, so it changes nothing: {e}"
            ))));
        }
        out.push(status(PlannerEvent::IntentAnswer {
            answer: limits::echo(text),
            reading,
        }));
        Some(out)
    }

    /// A human pose (checked) received at `now`: the belief, and the coordinator's goal.
    pub(super) fn human_pose(&mut self, p: PoseStamped, now: f64, feeds: Feeds) -> Vec<Output> {
        let Feeds {
            config,
            robot,
            robot_at,
            flying,
        } = feeds;
        let m = self;
        let xy = p.xy();
        let stamp = p.header.stamp;
        // dt from the stamps (the sender's clock ticks evenly even when DDS delivers in bursts),
        // falling back to receipt times; clamped so one lost stretch does not look like a leap.
        let dt = match m.last_human {
            Some((t0, s0)) => {
                let ds = stamp.seconds() - s0.seconds();
                let d = if ds > 0.0 { ds } else { now - t0 };
                d.clamp(1e-4, 0.1)
            }
            None => PERIOD,
        };
        let mut out = Vec::new();
        let robot_stale = robot_at.is_some_and(|t| now - t > config.robot_timeout);
        if !robot_stale {
            if let Some((_, why)) = m.holding.take() {
                out.push(status(PlannerEvent::Resume {
                    message: match why {
                        Stale::Human => "human pose is back",
                        Stale::Robot => "robot pose is back",
                    }
                    .into(),
                }));
            }
        }
        m.last_human = Some((now, stamp));
        m.belief.update(xy, dt, &m.completed);
        // Mode 1 owns the goal while a mission is flown; the belief keeps tracking meanwhile.
        let Some(r) = robot else {
            return out;
        };
        if flying {
            return out;
        }
        if robot_stale {
            // No goal from where the robot was seconds ago: hold there (the tick streams it).
            if m.holding.is_none() {
                out.extend(start_hold(
                    m,
                    config,
                    r,
                    Stale::Robot,
                    now - robot_at.unwrap_or(now),
                ));
            }
            return out;
        }
        if let Some(ask) = m.ask_if_it_pays(r, xy, now) {
            out.extend(ask);
        }
        let (target, reason) = m.coord.step(r, xy, &m.belief, &m.completed, dt);
        m.target = target;
        m.reason = reason;
        let goal = keep_clear(
            target.map_or(r, |i| m.positions[i]),
            r,
            xy,
            m.human_clearance,
        );
        // The goal carries the stamp of the pose it answers (the ROS convention for derived
        // data), which is also how the latency probe matches goals to poses.
        out.push(Output::Goal(PoseStamped::at(
            goal,
            config.height,
            0.0,
            &config.frame,
            stamp,
        )));
        out.extend(intent_outputs(m, stamp, false));
        m.last_publish = now;
        out
    }

    /// A task status message: completions, and a fresh start on a new epoch.
    pub(super) fn task_status(&mut self, text: &str) -> Vec<Output> {
        let m = self;
        let msg: TaskStatusMsg = match serde_json::from_str(text) {
            Ok(v) => v,
            Err(e) => {
                return vec![status(PlannerEvent::refused(
                    Refusal::BadTaskStatus,
                    format!(
                        "task status rejected (expected {{\"completed\": [task ids], \"epoch\": \"…\", \"seq\": n}}): {}",
                        limits::echo(&e.to_string())
                    ),
                ))]
            }
        };
        let mut out = Vec::new();
        if let Some(epoch) = &msg.epoch {
            if let Some(previous) = m.epoch.as_ref().filter(|p| *p != epoch) {
                // The publisher restarted: nothing of the old run carries over.
                out.push(status(PlannerEvent::Restart {
                    epoch: epoch.clone(),
                    previous: previous.clone(),
                }));
                m.belief = IntentBelief::new(&m.positions, m.intent);
                m.coord.reset();
                m.holding = None;
                m.last_human = None;
                m.target = None;
                m.reason = Reason::Keep;
                m.seq = None;
            }
            m.epoch = Some(epoch.clone());
        }
        if let (Some(seq), Some(last)) = (msg.seq, m.seq) {
            if seq <= last {
                return out; // an older snapshot, delivered late
            }
        }
        if msg.seq.is_some() {
            m.seq = msg.seq;
        }
        let mut completed = vec![false; m.completed.len()];
        let mut unknown: Vec<&str> = Vec::new();
        for id in &msg.completed {
            match m.ids.iter().position(|x| x == id) {
                Some(i) => completed[i] = true,
                None => unknown.push(id),
            }
        }
        if !unknown.is_empty() {
            // One event for the snapshot, however many ids it gets wrong.
            let named: Vec<String> = unknown.iter().map(|id| format!("`{id}`")).collect();
            out.push(status(PlannerEvent::refused(
                Refusal::UnknownTask,
                format!(
                    "task status names {} id(s) that are not tasks of the layout ({}): {}",
                    unknown.len(),
                    m.ids.join(", "),
                    limits::echo(&named.join(", "))
                ),
            )));
        }
        // A snapshot: what it does not list is not done.
        m.completed = completed;
        out
    }

    /// The watchdog at `now`: holds when a pose feed goes quiet, and the hold goal stream.
    pub(super) fn watchdog(&mut self, now: f64, feeds: Feeds) -> Vec<Output> {
        let Feeds {
            config,
            robot,
            robot_at,
            flying,
        } = feeds;
        let m = self;
        let mut out = Vec::new();
        if flying {
            return out;
        }
        let Some(r) = robot else {
            if !m.started_waiting {
                m.started_waiting = true;
                out.push(status(PlannerEvent::Waiting {
                    message: format!(
                        "no robot pose yet on {}",
                        config.topic(TopicKey::RobotPose).name
                    ),
                }));
            }
            return out;
        };
        let Some((last, last_stamp)) = m.last_human else {
            return out;
        };
        let age = now - last;
        let robot_age = now - robot_at.unwrap_or(now);
        if m.holding.is_none() {
            if robot_age > config.robot_timeout {
                out.extend(start_hold(m, config, r, Stale::Robot, robot_age));
            } else if age > config.human_timeout {
                out.extend(start_hold(m, config, r, Stale::Human, age));
            }
        }
        if let Some((h, _)) = m.holding {
            if now - m.last_publish >= PERIOD - 1e-9 {
                // One clock per topic: the hold goal runs on the clock of the human poses the
                // other goals copy, advanced by the time since the last of them.
                let stamp = last_stamp.plus(age);
                out.push(Output::Goal(PoseStamped::at(
                    h,
                    config.height,
                    0.0,
                    &config.frame,
                    stamp,
                )));
                out.extend(intent_outputs(m, stamp, true));
                m.last_publish = now;
            }
        }
        out
    }
}

/// A goal kept at least `clearance` from the human at `h`, and reachable from the robot at `r`
/// in a straight line that keeps that clearance too. A goal nearer than that moves onto the
/// circle of that radius around the human, at its point nearest the goal among those the
/// robot can fly to straight without entering the circle (the arc facing the robot, up to the
/// tangents from it); a robot already inside the circle is sent straight out, away from the
/// human. With the paper's point goals (clearance 0) the robot flies to a cooperative task's
/// point while the human stands on it, and a goal beside a moving human can flip to its far
/// side, across it; a vehicle there touches the human (docs/mujoco.md). With a clearance below
/// the completion radius a cooperative task with the human on its point is still done.
pub(super) fn keep_clear(goal: Point, r: Point, h: Point, clearance: f64) -> Point {
    let d = (goal[0] - h[0]).hypot(goal[1] - h[1]);
    if clearance <= 0.0 || d >= clearance {
        return goal;
    }
    let (rx, ry) = (r[0] - h[0], r[1] - h[1]);
    let rn = rx.hypot(ry);
    // The robot's bearing from the human (any, if it is on the human).
    let toward = if rn > 1e-9 { ry.atan2(rx) } else { 0.0 };
    if rn <= clearance {
        return [
            h[0] + clearance * toward.cos(),
            h[1] + clearance * toward.sin(),
        ];
    }
    // Points of the circle within this angle of the robot's bearing are seen from the robot
    // without crossing the circle; the goal's own bearing is clamped into that arc.
    let arc = (clearance / rn).acos();
    let want = if d > 1e-9 {
        (goal[1] - h[1]).atan2(goal[0] - h[0])
    } else {
        toward
    };
    let off = (want - toward + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
        - std::f64::consts::PI;
    let bearing = toward + off.clamp(-arc, arc);
    [
        h[0] + clearance * bearing.cos(),
        h[1] + clearance * bearing.sin(),
    ]
}

/// Starts holding the robot at `r` (its pose now) because the `why` feed is `age` seconds old.
fn start_hold(m: &mut Mode2, config: &RosConfig, r: Point, why: Stale, age: f64) -> Vec<Output> {
    m.holding = Some((r, why));
    let (key, limit, which) = match why {
        Stale::Human => (TopicKey::HumanPose, config.human_timeout, "human"),
        Stale::Robot => (TopicKey::RobotPose, config.robot_timeout, "robot"),
    };
    vec![status(PlannerEvent::Hold {
        message: format!(
            "no {which} pose on {} for {age:.2} s (limit {limit} s): holding the robot where it is",
            config.topic(key).name
        ),
        at: r,
    })]
}

/// The intent message (JSON) and its typed twin, the belief as numbers.
fn intent_outputs(m: &Mode2, stamp: Time, holding: bool) -> [Output; 2] {
    [
        Output::Intent(intent_msg(m, stamp, holding)),
        Output::Belief(crate::events::belief_array(
            &m.ids,
            m.belief.probabilities(),
        )),
    ]
}

fn intent_msg(m: &Mode2, stamp: Time, holding: bool) -> IntentMsg {
    IntentMsg {
        stamp: stamp.seconds(),
        intent: IntentReport::new(&m.ids, m.belief.probabilities())
            .with_robot(&m.ids, m.target, m.reason),
        holding,
        completed: completed_ids(&m.ids, &m.completed),
    }
}
