//! The planner's event loop over DDS, and the endpoint table both nodes publish through.
//!
//! [`Outlets`] holds one publisher per topic key, of the type the topic table gives it
//! (`config::message_type`), and [`Outlets::send`] is the one place a node's message goes out:
//! a status event also goes to stderr and to `/rosout` at its level. The planner and the
//! simulator turn their outputs into `(topic, Wire, level)` and hand them to it. [`Wire`] is a
//! message by type; recordings write the same values.
//!
//! [`run_planner`] wakes on any subscription (so a human pose is answered with a goal at once,
//! not at the next tick) and at least every 10 ms for the watchdog and the session.

use std::time::{Duration, Instant};

use coplan_record::{RecordError, Recording};
use mio::{Events, Poll, Token};

use super::io::{status, Input, Output, PERIOD};
use super::{parameters, PlannerCore, PlannerOptions};
use crate::config::{message_type, RosConfig, TopicKey};
use crate::events::PlannerEvent;
use crate::msg::{
    Clock, DiagnosticStatus, Float64MultiArray, Odometry, Path, PoseStamped, StringMsg, TfMessage,
};
use crate::param_server::ParamServer;
use crate::params::{Changes, Params};
use crate::transport::{Pub, QosCheck, Ros, Sub};
use crate::RosError;

/// A message on its way out (or in, for a recording), by type.
#[derive(Debug, Clone, PartialEq)]
pub enum Wire {
    /// `std_msgs/String`.
    Text(StringMsg),
    /// `geometry_msgs/PoseStamped`.
    Pose(PoseStamped),
    /// `nav_msgs/Path`.
    Path(Path),
    /// `std_msgs/Float64MultiArray`.
    Floats(Float64MultiArray),
    /// `diagnostic_msgs/DiagnosticStatus`.
    Diagnostic(DiagnosticStatus),
    /// `tf2_msgs/TFMessage`.
    Tf(TfMessage),
    /// `nav_msgs/Odometry` (boxed: ten times a pose).
    Odom(Box<Odometry>),
    /// `rosgraph_msgs/Clock`.
    Clock(Clock),
}

impl Wire {
    /// A `std_msgs/String` holding `data`.
    pub fn text(data: String) -> Wire {
        Wire::Text(StringMsg { data })
    }

    /// Writes the message to `r` as sent or received on `topic` at `t_ns`.
    pub fn record(&self, r: &mut Recording, topic: &str, t_ns: u64) -> Result<(), RecordError> {
        match self {
            Wire::Text(m) => r.write(topic, t_ns, m),
            Wire::Pose(m) => r.write(topic, t_ns, m),
            Wire::Path(m) => r.write(topic, t_ns, m),
            Wire::Floats(m) => r.write(topic, t_ns, m),
            Wire::Diagnostic(m) => r.write(topic, t_ns, m),
            Wire::Tf(m) => r.write(topic, t_ns, m),
            Wire::Odom(m) => r.write(topic, t_ns, &**m),
            Wire::Clock(m) => r.write(topic, t_ns, m),
        }
    }
}

/// One publisher, of its topic's type.
enum Outlet {
    Text(Pub<StringMsg>),
    Pose(Pub<PoseStamped>),
    Path(Pub<Path>),
    Floats(Pub<Float64MultiArray>),
    Diagnostic(Pub<DiagnosticStatus>),
    Tf(Pub<TfMessage>),
    Odom(Pub<Odometry>),
    Clock(Pub<Clock>),
}

impl Outlet {
    fn check(&self) -> &dyn QosCheck {
        match self {
            Outlet::Text(p) => p,
            Outlet::Pose(p) => p,
            Outlet::Path(p) => p,
            Outlet::Floats(p) => p,
            Outlet::Diagnostic(p) => p,
            Outlet::Tf(p) => p,
            Outlet::Odom(p) => p,
            Outlet::Clock(p) => p,
        }
    }

    fn wait_for_acks(&self, timeout: Duration) -> bool {
        match self {
            Outlet::Text(p) => p.wait_for_acks(timeout),
            Outlet::Pose(p) => p.wait_for_acks(timeout),
            Outlet::Path(p) => p.wait_for_acks(timeout),
            Outlet::Floats(p) => p.wait_for_acks(timeout),
            Outlet::Diagnostic(p) => p.wait_for_acks(timeout),
            Outlet::Tf(p) => p.wait_for_acks(timeout),
            Outlet::Odom(p) => p.wait_for_acks(timeout),
            Outlet::Clock(p) => p.wait_for_acks(timeout),
        }
    }

    fn publish(&self, wire: Wire) -> Result<(), String> {
        match (self, wire) {
            (Outlet::Text(p), Wire::Text(m)) => p.publish(m),
            (Outlet::Pose(p), Wire::Pose(m)) => p.publish(m),
            (Outlet::Path(p), Wire::Path(m)) => p.publish(m),
            (Outlet::Floats(p), Wire::Floats(m)) => p.publish(m),
            (Outlet::Diagnostic(p), Wire::Diagnostic(m)) => p.publish(m),
            (Outlet::Tf(p), Wire::Tf(m)) => p.publish(m),
            (Outlet::Odom(p), Wire::Odom(m)) => p.publish(*m),
            (Outlet::Clock(p), Wire::Clock(m)) => p.publish(m),
            (_, w) => Err(format!("a message of the wrong type for this topic: {w:?}")),
        }
    }
}

/// A node's publishers, one per topic key (the endpoint table).
pub struct Outlets {
    by_topic: Vec<(TopicKey, Outlet)>,
    /// The node, for stderr (`planner`, `sim`).
    who: &'static str,
}

impl Outlets {
    /// No publishers yet, for the node `who`.
    pub fn new(who: &'static str) -> Outlets {
        Outlets {
            by_topic: Vec::new(),
            who,
        }
    }

    /// Creates the publisher of `key`, of its topic's type (creation order is discovery order:
    /// see `transport`).
    pub fn add(&mut self, ros: &mut Ros, key: TopicKey) -> Result<(), RosError> {
        let outlet = match message_type(key) {
            "geometry_msgs/msg/PoseStamped" => Outlet::Pose(ros.publisher(key)?),
            "nav_msgs/msg/Path" => Outlet::Path(ros.publisher(key)?),
            "std_msgs/msg/Float64MultiArray" => Outlet::Floats(ros.publisher(key)?),
            "diagnostic_msgs/msg/DiagnosticStatus" => Outlet::Diagnostic(ros.publisher(key)?),
            "tf2_msgs/msg/TFMessage" => Outlet::Tf(ros.publisher(key)?),
            "nav_msgs/msg/Odometry" => Outlet::Odom(ros.publisher(key)?),
            "rosgraph_msgs/msg/Clock" => Outlet::Clock(ros.publisher(key)?),
            _ => Outlet::Text(ros.publisher(key)?),
        };
        self.by_topic.push((key, outlet));
        Ok(())
    }

    /// Publishes `wire` on `key`. A status event (`level` given) also goes to stderr and to
    /// `/rosout` at that level. A failure is said on stderr; the node goes on.
    pub fn send(&self, ros: &Ros, key: TopicKey, wire: Wire, level: Option<u8>) {
        if let (Some(level), Wire::Text(m)) = (level, &wire) {
            eprintln!("coplan ros {}: {}", self.who, m.data);
            ros.log(level, &m.data);
        }
        let r = match self.by_topic.iter().find(|(k, _)| *k == key) {
            Some((_, o)) => o.publish(wire),
            None => Err(format!("no publisher on {}", key.name())),
        };
        if let Err(e) = r {
            eprintln!("coplan ros {}: publishing failed: {e}", self.who);
        }
    }

    /// Waits until every matched reliable subscriber of every publisher has acknowledged what
    /// was published, or `timeout` (for them all) has passed: whether they all did. A node
    /// about to exit calls this, so a sample lost on the wire is still repaired before the
    /// writer goes.
    pub fn wait_for_acks(&self, timeout: Duration) -> bool {
        let deadline = Instant::now() + timeout;
        let mut all = true;
        for (_, o) in &self.by_topic {
            all &= o.wait_for_acks(deadline.saturating_duration_since(Instant::now()));
        }
        all
    }

    /// Every publisher, for the QoS checks.
    pub fn checks(&self) -> impl Iterator<Item = &dyn QosCheck> {
        self.by_topic.iter().map(|(_, o)| o.check())
    }
}

/// Where a planner output goes, as what, and a status event's level.
fn wire(o: Output) -> (TopicKey, Wire, Option<u8>) {
    match o {
        Output::Question(q) => (TopicKey::Question, Wire::text(q), None),
        Output::PlanLeg(p) => (TopicKey::Plan, Wire::Path(p), None),
        Output::Path(p) => (TopicKey::Path, Wire::Path(p), None),
        Output::Goal(g) => (TopicKey::Goal, Wire::Pose(g), None),
        Output::Intent(m) => (TopicKey::Intent, Wire::text(m.text()), None),
        Output::Belief(a) => (TopicKey::Belief, Wire::Floats(a), None),
        Output::Status(e) => (TopicKey::Status, Wire::text(e.text()), Some(e.level())),
    }
}

/// An input as received, for the recording.
fn received(input: &Input) -> Wire {
    match input {
        Input::Instruction(x) | Input::Answer(x) | Input::Scene(x) | Input::TaskStatus(x) => {
            Wire::text(x.clone())
        }
        Input::RobotPose(p) | Input::HumanPose(p) => Wire::Pose(p.clone()),
        Input::Clock(c) => Wire::Clock(Clock { clock: *c }),
    }
}

/// The planner's subscriptions.
struct Inlets {
    human: Sub<PoseStamped>,
    robot: Sub<PoseStamped>,
    instruction: Sub<StringMsg>,
    answer: Sub<StringMsg>,
    tasks: Sub<StringMsg>,
    scene: Sub<StringMsg>,
    clock: Option<Sub<Clock>>,
}

impl Inlets {
    /// A poller woken by every subscription.
    fn register(&self) -> Result<Poll, RosError> {
        let poll = Poll::new().map_err(|e| RosError::dds("creating the poller", e))?;
        let text = [&self.instruction, &self.answer, &self.scene, &self.tasks];
        for (t, sub) in text.into_iter().enumerate() {
            sub.register(&poll, Token(t))?;
        }
        self.robot.register(&poll, Token(4))?;
        self.human.register(&poll, Token(5))?;
        if let Some(c) = &self.clock {
            c.register(&poll, Token(6))?;
        }
        Ok(poll)
    }

    /// The samples each subscription dropped undecoded since the last call: topic, count, the
    /// last reason.
    fn dropped(&self) -> Vec<(String, u64, String)> {
        let text = [&self.instruction, &self.answer, &self.scene, &self.tasks];
        let mut out: Vec<(String, u64, String)> = Vec::new();
        let mut note = |topic: &str, d: Option<(u64, String)>| {
            if let Some((n, why)) = d {
                out.push((topic.to_string(), n, why));
            }
        };
        for sub in text {
            note(sub.topic(), sub.take_dropped());
        }
        for sub in [&self.robot, &self.human] {
            note(sub.topic(), sub.take_dropped());
        }
        if let Some(c) = &self.clock {
            note(c.topic(), c.take_dropped());
        }
        out
    }

    fn checks(&self) -> Vec<&dyn QosCheck> {
        let mut v: Vec<&dyn QosCheck> = vec![
            &self.instruction,
            &self.answer,
            &self.scene,
            &self.tasks,
            &self.robot,
            &self.human,
        ];
        if let Some(c) = &self.clock {
            v.push(c);
        }
        v
    }
}

/// The most human poses answered at once, and kept waiting for the budget.
const BURST: usize = 10;

/// A token bucket: answers at up to twice the control rate on average, [`BURST`] at once.
#[derive(Debug, Clone, Copy)]
struct Budget {
    tokens: f64,
    at: f64,
}

impl Default for Budget {
    fn default() -> Budget {
        Budget {
            tokens: BURST as f64,
            at: 0.0,
        }
    }
}

impl Budget {
    /// Answers per second.
    const RATE: f64 = 2.0 / PERIOD;

    /// Whether one answer may go out at `now` (then it is spent).
    fn take(&mut self, now: f64) -> bool {
        self.tokens = (self.tokens + (now - self.at).max(0.0) * Self::RATE).min(BURST as f64);
        self.at = now;
        if self.tokens >= 1.0 {
            self.tokens -= 1.0;
            return true;
        }
        false
    }

    /// When the next answer may go out, from `now`.
    fn next(&self, now: f64) -> f64 {
        let tokens = self.tokens + (now - self.at).max(0.0) * Self::RATE;
        now + ((1.0 - tokens) / Self::RATE).max(0.0)
    }
}

/// The planner on DDS: its participant, endpoints and recording.
struct Node<'c> {
    config: &'c RosConfig,
    ros: Ros,
    inlets: Inlets,
    outlets: Outlets,
    rec: Option<Recording>,
    /// The newest human poses not answered yet (at most [`BURST`], oldest first), and the
    /// budget they are answered from (the flood rule).
    pending_human: std::collections::VecDeque<PoseStamped>,
    answers: Budget,
    /// The parameter services.
    params: ParamServer,
}

impl<'c> Node<'c> {
    /// Joins the domain with the planner's endpoints, in the order the control loop needs them
    /// (poses and goal before the dialogue's topics: creation order is discovery order).
    fn open(
        config: &'c RosConfig,
        use_sim_time: bool,
        rec: Option<Recording>,
        params: Params,
    ) -> Result<Node<'c>, RosError> {
        let mut ros = Ros::new(config, "planner")?;
        let mut outlets = Outlets::new("planner");
        let human = ros.subscription_keeping(TopicKey::HumanPose, BURST as i32)?;
        let robot = ros.subscription(TopicKey::RobotPose)?;
        outlets.add(&mut ros, TopicKey::Goal)?;
        outlets.add(&mut ros, TopicKey::Path)?;
        let instruction = ros.subscription(TopicKey::Instruction)?;
        let answer = ros.subscription(TopicKey::Answer)?;
        outlets.add(&mut ros, TopicKey::Question)?;
        let tasks = ros.subscription(TopicKey::TaskStatus)?;
        for k in [
            TopicKey::Status,
            TopicKey::Plan,
            TopicKey::Intent,
            TopicKey::Belief,
        ] {
            outlets.add(&mut ros, k)?;
        }
        let scene = ros.subscription(TopicKey::Scene)?;
        let clock = match use_sim_time {
            true => Some(ros.subscription(TopicKey::Clock)?),
            false => None,
        };
        ros.join_graph_unannounced()?;
        let params = ParamServer::open(&mut ros, params)?;
        let inlets = Inlets {
            human,
            robot,
            instruction,
            answer,
            tasks,
            scene,
            clock,
        };
        Ok(Node {
            config,
            ros,
            inlets,
            outlets,
            rec,
            pending_human: std::collections::VecDeque::new(),
            answers: Budget::default(),
            params,
        })
    }

    /// Records `wire` on `key`; a failing write stops the recording and says so, not the node.
    fn note(&mut self, key: TopicKey, wire: &Wire) {
        let Some(r) = self.rec.as_mut() else {
            return;
        };
        let topic = &self.config.topic(key).name;
        if let Err(e) = wire.record(r, topic, coplan_record::now_ns()) {
            eprintln!("coplan ros planner: {e}; recording stopped (on {topic})");
            self.rec = None;
        }
    }

    fn publish(&mut self, out: Vec<Output>) {
        for o in out {
            let (key, wire, level) = wire(o);
            // Recordings keep the JSON intent; its typed twin adds nothing to replay.
            if key != TopicKey::Belief {
                self.note(key, &wire);
            }
            self.outlets.send(&self.ros, key, wire, level);
        }
    }

    fn feed(&mut self, core: &mut PlannerCore, key: TopicKey, input: Input, now: f64) {
        self.note(key, &received(&input));
        let out = core.handle(input, now);
        self.publish(out);
    }

    /// Drains every subscription (edge-triggered, so all of them, cheaply). Bounded work under
    /// floods: of the robot poses that arrived since the last wake only the newest counts; the
    /// human poses are answered in order, each with its goal, from a budget of twice the control
    /// rate with bursts of [`BURST`] (of a longer burst only the newest [`BURST`] count, the
    /// rest waiting for the budget): goals go out at most at twice the control rate however fast
    /// poses come, and one per pose at the simulator's 100 Hz even when a busy host delivers
    /// them to us in bursts.
    fn drain(&mut self, core: &mut PlannerCore, now: f64) {
        if let Some(m) = self.inlets.clock.as_ref().and_then(|c| c.drain().pop()) {
            self.feed(core, TopicKey::Clock, Input::Clock(m.clock), now);
        }
        if let Some(m) = self.inlets.robot.drain().pop() {
            self.feed(core, TopicKey::RobotPose, Input::RobotPose(m), now);
        }
        let tasks = self.inlets.tasks.drain();
        for m in tasks {
            self.feed(core, TopicKey::TaskStatus, Input::TaskStatus(m.data), now);
        }
        self.pending_human.extend(self.inlets.human.drain());
        while self.pending_human.len() > BURST {
            self.pending_human.pop_front();
        }
        while !self.pending_human.is_empty() && self.answers.take(now) {
            if let Some(m) = self.pending_human.pop_front() {
                self.feed(core, TopicKey::HumanPose, Input::HumanPose(m), now);
            }
        }
        let scenes = self.inlets.scene.drain();
        for m in scenes {
            self.feed(core, TopicKey::Scene, Input::Scene(m.data), now);
        }
        let instructions = self.inlets.instruction.drain();
        for m in instructions {
            self.feed(core, TopicKey::Instruction, Input::Instruction(m.data), now);
        }
        let answers = self.inlets.answer.drain();
        for m in answers {
            self.feed(core, TopicKey::Answer, Input::Answer(m.data), now);
        }
    }

    /// QoS mismatches found on any endpoint since the last call, as status events.
    fn mismatches(&self) -> Vec<Output> {
        let mut checks = self.inlets.checks();
        checks.extend(self.outlets.checks());
        checks
            .iter()
            .flat_map(|e| e.mismatches())
            .map(|m| status(PlannerEvent::QosIncompatible(m)))
            .collect()
    }

    /// How long to wait for the next wake, from `now`, with the next tick at `next_tick`.
    fn wait(&self, now: f64, next_tick: f64) -> Duration {
        let mut due = next_tick;
        if !self.pending_human.is_empty() {
            due = due.min(self.answers.next(now));
        }
        Duration::from_secs_f64((due - now).max(0.0))
    }
}

/// Runs the planner node until `stop` returns true (checked every period), recording every
/// message it receives and publishes to `record` when given (`--record`; the file is finished
/// when the node stops; a failing write stops the recording and says so, not the node).
pub fn run_planner(
    config: &RosConfig,
    options: PlannerOptions,
    record: Option<Recording>,
    mut stop: impl FnMut() -> bool,
) -> Result<(), RosError> {
    let (use_sim_time, has_scene, has_layout) = (
        options.use_sim_time,
        options.scene.is_some(),
        options.layout.is_some(),
    );
    let params = parameters(config, &options);
    let mut core = PlannerCore::new(config.clone(), options)?;
    let mut node = Node::open(config, use_sim_time, record, params)?;
    let poll = node.inlets.register()?;
    eprintln!(
        "coplan ros planner: domain {} on {}, mode 1 {}, mode 2 {}",
        config.domain,
        node.ros.carrier_name(),
        match has_scene {
            true => "ready",
            false => "waiting for a scene",
        },
        match has_layout {
            true => "on",
            false => "off (no --layout)",
        }
    );
    let started = Instant::now();
    let mut events = Events::with_capacity(16);
    let mut next_tick: f64 = 0.0;
    loop {
        let wait = node.wait(started.elapsed().as_secs_f64(), next_tick);
        poll.poll(&mut events, Some(wait))
            .map_err(|e| RosError::dds("polling", e))?;
        let now = started.elapsed().as_secs_f64();
        node.drain(&mut core, now);
        if now >= next_tick {
            let mismatches = node.mismatches();
            node.publish(mismatches);
            for (topic, n, why) in node.inlets.dropped() {
                node.publish(core.undecodable(&topic, n, &why, now));
            }
            let mut set = Vec::new();
            node.params.serve(&mut |c: &Changes| {
                set.extend(core.set_live(c)?);
                Ok(())
            });
            node.publish(set);
            node.publish(core.poll_session());
            node.publish(core.tick(now));
            next_tick = now + PERIOD;
            if stop() {
                if let Some(r) = node.rec.take() {
                    r.finish()?;
                }
                return Ok(());
            }
        }
    }
}
