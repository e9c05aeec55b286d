//! What the bridge's topics are called, which QoS each has, which ROS domain and frame it uses:
//! defaults that match ROS 2 conventions (every publisher reliable, as REP 2003 asks, so
//! subscribers of either reliability match; transient-local for plans, questions and status;
//! our own readers of streams best-effort, so publishers of either kind match; frame `map`), overridable from a JSON file (`--ros-config`) and from
//! the command line (`--domain`, `--remap key:=/name`), in that order.
//!
//! Every topic has a fixed key (`goal`, `human_pose`, …) so a remap names what it changes and a
//! typo is an error naming the key, not a silently unused topic.

use std::collections::BTreeMap;

use ros2_client::Name;
use rustdds::{policy, Duration, QosPolicies, QosPolicyBuilder};
use serde::{Deserialize, Serialize};

use crate::RosError;

/// The highest domain id the default RTPS port mapping allows (7400 + 250·232 + 11 < 65536).
pub const MAX_DOMAIN: u16 = 232;

/// Every topic of the bridge.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum TopicKey {
    /// Instruction in words (`std_msgs/String`), operator → planner.
    Instruction,
    /// Answer in words (`std_msgs/String`), operator → planner.
    Answer,
    /// Question in words (`std_msgs/String`), planner → operator.
    Question,
    /// Semantic-map update, the scene JSON (`std_msgs/String`), map server → planner.
    Scene,
    /// The robot's pose (`geometry_msgs/PoseStamped`), robot or simulator → planner.
    RobotPose,
    /// The human's pose (`geometry_msgs/PoseStamped`), tracker or simulator → planner.
    HumanPose,
    /// Which tasks are done (JSON `std_msgs/String`), simulator or task system → planner.
    TaskStatus,
    /// Every leg of the mode-1 plan, one `nav_msgs/Path` per leg, planner → anyone.
    Plan,
    /// The leg to fly now (`nav_msgs/Path`), planner → controller.
    Path,
    /// The current goal (`geometry_msgs/PoseStamped`), planner → controller.
    Goal,
    /// Mode-2 belief and chosen task (JSON `std_msgs/String`) at 100 Hz, planner → anyone.
    Intent,
    /// Events of the planner (JSON `std_msgs/String`): plan, leg reached, hold, resume, errors.
    Status,
    /// Events of the simulated world (JSON `std_msgs/String`): completions, episode result.
    SimStatus,
    /// Transforms `map` → `base_link` (robot) and `map` → `human` (`tf2_msgs/TFMessage`), from
    /// the simulator.
    Tf,
    /// The robot's odometry (`nav_msgs/Odometry`), from the simulator.
    Odom,
    /// Simulated time (`rosgraph_msgs/Clock`), from the simulator.
    Clock,
    /// The mode-2 belief as numbers (`std_msgs/Float64MultiArray`), the typed twin of `intent`.
    Belief,
    /// The task status as key-value pairs (`diagnostic_msgs/DiagnosticStatus`), the typed twin
    /// of `task_status`, sim → anyone.
    Tasks,
}

impl TopicKey {
    /// All keys, in table order.
    pub const ALL: [TopicKey; 18] = [
        TopicKey::Instruction,
        TopicKey::Answer,
        TopicKey::Question,
        TopicKey::Scene,
        TopicKey::RobotPose,
        TopicKey::HumanPose,
        TopicKey::TaskStatus,
        TopicKey::Plan,
        TopicKey::Path,
        TopicKey::Goal,
        TopicKey::Intent,
        TopicKey::Status,
        TopicKey::SimStatus,
        TopicKey::Tf,
        TopicKey::Odom,
        TopicKey::Clock,
        TopicKey::Belief,
        TopicKey::Tasks,
    ];

    /// The key as written in configs and remaps.
    pub fn name(self) -> &'static str {
        match self {
            TopicKey::Instruction => "instruction",
            TopicKey::Answer => "answer",
            TopicKey::Question => "question",
            TopicKey::Scene => "scene",
            TopicKey::RobotPose => "robot_pose",
            TopicKey::HumanPose => "human_pose",
            TopicKey::TaskStatus => "task_status",
            TopicKey::Plan => "plan",
            TopicKey::Path => "path",
            TopicKey::Goal => "goal",
            TopicKey::Intent => "intent",
            TopicKey::Status => "status",
            TopicKey::SimStatus => "sim_status",
            TopicKey::Tf => "tf",
            TopicKey::Odom => "odom",
            TopicKey::Clock => "clock",
            TopicKey::Belief => "belief",
            TopicKey::Tasks => "tasks",
        }
    }

    /// The key named `s`.
    pub fn parse(s: &str) -> Option<TopicKey> {
        TopicKey::ALL.into_iter().find(|k| k.name() == s)
    }

    /// Whether the topic is a stream (poses, the intent and belief streams, `/clock`) whose
    /// readers are best-effort whatever its publishers are: a best-effort reader matches
    /// publishers of either reliability (a tracker's sensor-data pose publisher as well as a
    /// reliable one), and a stale sample is worth less than the next.
    pub fn is_stream(self) -> bool {
        matches!(
            self,
            TopicKey::RobotPose
                | TopicKey::HumanPose
                | TopicKey::Intent
                | TopicKey::Belief
                | TopicKey::Clock
        )
    }

    /// On a team layout (issue 38), the last name token of an agent's own topic of this kind:
    /// `pose` for [`TopicKey::HumanPose`] and [`TopicKey::RobotPose`], `goal` for
    /// [`TopicKey::Goal`]; `None` for a topic the team shares.
    pub fn agent_suffix(self) -> Option<&'static str> {
        match self {
            TopicKey::HumanPose | TopicKey::RobotPose => Some("pose"),
            TopicKey::Goal => Some("goal"),
            _ => None,
        }
    }

    /// The default settings.
    pub fn default_topic(self) -> TopicQos {
        use Durability::*;
        use Reliability::*;
        let (reliability, durability, depth) = match self {
            TopicKey::Instruction | TopicKey::Answer => (Reliable, Volatile, 10),
            TopicKey::Question
            | TopicKey::Scene
            | TopicKey::TaskStatus
            | TopicKey::Path
            | TopicKey::Tasks => (Reliable, TransientLocal, 1),
            TopicKey::Plan => (Reliable, TransientLocal, 32),
            TopicKey::Status | TopicKey::SimStatus => (Reliable, TransientLocal, 16),
            TopicKey::Goal => (Reliable, TransientLocal, 1),
            // REP 2003: sensor-like streams are published reliable, so that a default (reliable)
            // subscriber matches as well as a sensor-data (best-effort) one; our readers of them
            // are best-effort ([`TopicKey::is_stream`]).
            TopicKey::RobotPose | TopicKey::HumanPose | TopicKey::Intent | TopicKey::Belief => {
                (Reliable, Volatile, 1)
            }
            // tf2's and the ROS clock's conventions; a reliable writer also serves the
            // best-effort readers `/clock` usually has.
            TopicKey::Tf => (Reliable, Volatile, 100),
            TopicKey::Odom => (Reliable, Volatile, 10),
            TopicKey::Clock => (Reliable, Volatile, 1),
        };
        TopicQos {
            name: match self {
                TopicKey::Tf => "/tf".to_string(),
                TopicKey::Clock => "/clock".to_string(),
                _ => format!("/coplan/{}", self.name()),
            },
            reliability,
            durability,
            depth,
        }
    }
}

/// Reliability QoS.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Reliability {
    /// Retransmitted until acknowledged.
    Reliable,
    /// Sent once.
    BestEffort,
}

/// Durability QoS.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Durability {
    /// Only readers present at publication receive a sample.
    Volatile,
    /// Late-joining readers receive the last `depth` samples ("latched").
    TransientLocal,
}

/// One topic's name and QoS.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TopicQos {
    /// The ROS name, absolute (`/coplan/goal`); DDS sees `rt/coplan/goal`.
    pub name: String,
    /// Reliability.
    pub reliability: Reliability,
    /// Durability.
    pub durability: Durability,
    /// History depth (keep last).
    pub depth: i32,
}

impl TopicQos {
    /// The RustDDS QoS.
    pub fn qos(&self) -> QosPolicies {
        let b = QosPolicyBuilder::new().history(policy::History::KeepLast { depth: self.depth });
        let b = match self.reliability {
            Reliability::Reliable => b.reliability(policy::Reliability::Reliable {
                max_blocking_time: Duration::from_millis(100),
            }),
            Reliability::BestEffort => b.reliability(policy::Reliability::BestEffort),
        };
        let b = match self.durability {
            Durability::Volatile => b.durability(policy::Durability::Volatile),
            Durability::TransientLocal => b.durability(policy::Durability::TransientLocal),
        };
        b.build()
    }

    /// The name split into namespace and base name, for ros2-client.
    pub fn ros_name(&self) -> Result<Name, RosError> {
        let bad = |reason: &str| RosError::Config {
            field: format!("topic name `{}`", self.name),
            reason: reason.to_string(),
        };
        if !self.name.starts_with('/') {
            return Err(bad("must be absolute (start with `/`)"));
        }
        Name::parse(&self.name).map_err(|e| bad(&format!("{e:?}")))
    }
}

/// A topic override in the config file: any field left out keeps its default.
#[derive(Debug, Clone, Default, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
struct TopicOverride {
    name: Option<String>,
    reliability: Option<Reliability>,
    durability: Option<Durability>,
    depth: Option<i32>,
}

/// The config file (`--ros-config FILE`, documented in `docs/ros2.md`).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ConfigFile {
    domain: Option<u16>,
    frame: Option<String>,
    height: Option<f64>,
    human_timeout: Option<f64>,
    robot_timeout: Option<f64>,
    #[serde(default)]
    topics: BTreeMap<String, TopicOverride>,
}

/// Everything the nodes need to know about the ROS side.
#[derive(Debug, Clone, PartialEq)]
pub struct RosConfig {
    /// The ROS domain id (`ROS_DOMAIN_ID`).
    pub domain: u16,
    /// The frame of every published pose and path.
    pub frame: String,
    /// Flight height of published goals and paths, metres (the planner is planar).
    pub height: f64,
    /// Mode-2 watchdog: longest gap between human poses before the robot holds, seconds.
    pub human_timeout: f64,
    /// Mode-2 watchdog: longest gap between robot poses before the robot holds (no goal is
    /// computed from a stale robot pose), seconds.
    pub robot_timeout: f64,
    /// The node's name in the ROS graph (`__node:=`); `None`: the command's own (`planner`,
    /// `sim`).
    pub node_name: Option<String>,
    /// The node's namespace (`__ns:=`); `None`: `/coplan`. Topic names are absolute and do not
    /// move with it (remap them).
    pub node_namespace: Option<String>,
    topics: BTreeMap<TopicKey, TopicQos>,
}

impl Default for RosConfig {
    fn default() -> Self {
        RosConfig {
            domain: 0,
            frame: "map".into(),
            height: coplan_core::approach::FLIGHT_HEIGHT,
            human_timeout: 0.5,
            robot_timeout: 0.5,
            node_name: None,
            node_namespace: None,
            topics: TopicKey::ALL
                .into_iter()
                .map(|k| (k, k.default_topic()))
                .collect(),
        }
    }
}

impl RosConfig {
    /// The defaults with the domain from `ROS_DOMAIN_ID` when it is set.
    pub fn from_env() -> Result<RosConfig, RosError> {
        let mut c = RosConfig::default();
        if let Ok(v) = std::env::var("ROS_DOMAIN_ID") {
            c.domain = parse_domain(&v, "ROS_DOMAIN_ID")?;
        }
        Ok(c)
    }

    /// Applies a config file's JSON text; `origin` names it in errors.
    pub fn apply_file(&mut self, text: &str, origin: &str) -> Result<(), RosError> {
        // All or nothing: a rejected file leaves the configuration as it was.
        let mut next = self.clone();
        next.apply_file_inner(text, origin)?;
        *self = next;
        Ok(())
    }

    fn apply_file_inner(&mut self, text: &str, origin: &str) -> Result<(), RosError> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let file: ConfigFile =
            serde_path_to_error::deserialize(de).map_err(|e| RosError::Config {
                field: format!("{origin}: {}", e.path()),
                reason: e.inner().to_string(),
            })?;
        if let Some(d) = file.domain {
            self.set_domain(d)?;
        }
        if let Some(f) = file.frame {
            self.frame = f;
        }
        if let Some(h) = file.height {
            self.height = h;
        }
        if let Some(t) = file.human_timeout {
            self.human_timeout = t;
        }
        if let Some(t) = file.robot_timeout {
            self.robot_timeout = t;
        }
        for (key, o) in file.topics {
            let k = TopicKey::parse(&key).ok_or_else(|| RosError::Config {
                field: format!("{origin}: topics.{key}"),
                reason: format!("no such topic; the topics are {}", key_list()),
            })?;
            let t = self.topics.get_mut(&k).expect("every key has a topic");
            if let Some(n) = o.name {
                t.name = n;
            }
            if let Some(r) = o.reliability {
                t.reliability = r;
            }
            if let Some(d) = o.durability {
                t.durability = d;
            }
            if let Some(d) = o.depth {
                t.depth = d;
            }
        }
        self.validate()
    }

    /// Applies `key:=/name` (the ROS remapping syntax).
    pub fn remap(&mut self, arg: &str) -> Result<(), RosError> {
        let (key, name) = arg.split_once(":=").ok_or_else(|| RosError::Config {
            field: format!("--remap {arg}"),
            reason: "expected KEY:=/topic/name".into(),
        })?;
        let k = TopicKey::parse(key).ok_or_else(|| RosError::Config {
            field: format!("--remap {arg}"),
            reason: format!("no topic `{key}`; the topics are {}", key_list()),
        })?;
        let mut next = self.clone();
        next.topics.get_mut(&k).expect("every key has a topic").name = name.to_string();
        next.validate()?;
        *self = next;
        Ok(())
    }

    /// Sets the domain id, checked.
    pub fn set_domain(&mut self, d: u16) -> Result<(), RosError> {
        if d > MAX_DOMAIN {
            return Err(RosError::Config {
                field: "domain".into(),
                reason: format!("{d} is above {MAX_DOMAIN}, the largest the RTPS ports allow"),
            });
        }
        self.domain = d;
        Ok(())
    }

    /// A topic's settings.
    pub fn topic(&self, k: TopicKey) -> &TopicQos {
        &self.topics[&k]
    }

    /// A team agent's own topic (issue 38): `/coplan/<agent>/pose` for `HumanPose` and
    /// `RobotPose`, `/coplan/<agent>/goal` for `Goal` (`agent`: `human0`, `robot1`, …, the
    /// simulator's names), with that key's QoS as configured; `None` for a key the team shares.
    /// A single-agent layout uses the table's own topics, whose names do not change.
    pub fn agent_topic(&self, key: TopicKey, agent: &str) -> Option<TopicQos> {
        let suffix = key.agent_suffix()?;
        Some(TopicQos {
            name: format!("/coplan/{agent}/{suffix}"),
            ..self.topic(key).clone()
        })
    }

    /// Every topic, in table order.
    pub fn topics(&self) -> impl Iterator<Item = (TopicKey, &TopicQos)> {
        self.topics.iter().map(|(k, t)| (*k, t))
    }

    /// Checks every value.
    pub fn validate(&self) -> Result<(), RosError> {
        let bad = |field: &str, reason: String| RosError::Config {
            field: field.to_string(),
            reason,
        };
        if self.frame.trim().is_empty() {
            return Err(bad("frame", "must not be empty".into()));
        }
        // The planner decides which objects a leg flies over for the core's flight height
        // (`coplan_core::approach`): a lower flight would fly into what it thinks it clears.
        let least = coplan_core::approach::FLIGHT_HEIGHT;
        if !(self.height.is_finite() && self.height >= least) {
            return Err(bad(
                "height",
                format!(
                    "{} is not a number of at least {least} m (the flight height the planner \
                     plans over objects for)",
                    self.height
                ),
            ));
        }
        if !(self.human_timeout.is_finite() && self.human_timeout > 0.0) {
            return Err(bad(
                "human_timeout",
                format!(
                    "{} must be a positive number of seconds",
                    self.human_timeout
                ),
            ));
        }
        if !(self.robot_timeout.is_finite() && self.robot_timeout > 0.0) {
            return Err(bad(
                "robot_timeout",
                format!(
                    "{} must be a positive number of seconds",
                    self.robot_timeout
                ),
            ));
        }
        if let Some(ns) = &self.node_namespace {
            if !ns.starts_with('/') {
                return Err(bad(
                    "node namespace",
                    format!("`{ns}` must be absolute (start with `/`)"),
                ));
            }
        }
        let (ns, name) = self.node("planner");
        ros2_client::NodeName::new(&ns, &name)
            .map_err(|e| bad("node name", format!("`{ns}` `{name}`: {e:?}")))?;
        let mut seen: BTreeMap<&str, TopicKey> = BTreeMap::new();
        for (k, t) in &self.topics {
            if t.depth < 1 {
                return Err(bad(
                    &format!("topics.{}.depth", k.name()),
                    format!("{} must be at least 1", t.depth),
                ));
            }
            t.ros_name().map_err(|e| match e {
                RosError::Config { reason, .. } => {
                    bad(&format!("topics.{}.name `{}`", k.name(), t.name), reason)
                }
                other => other,
            })?;
            if let Some(prev) = seen.insert(t.name.as_str(), *k) {
                return Err(bad(
                    &format!("topics.{}.name", k.name()),
                    format!("`{}` is already the name of `{}`", t.name, prev.name()),
                ));
            }
        }
        Ok(())
    }
}

impl RosConfig {
    /// The node's namespace and name in the ROS graph, `default` being the command's name.
    pub fn node(&self, default: &str) -> (String, String) {
        (
            self.node_namespace
                .clone()
                .unwrap_or_else(|| "/coplan".to_string()),
            self.node_name
                .clone()
                .unwrap_or_else(|| default.to_string()),
        )
    }
}

/// Parses a domain id from text.
pub fn parse_domain(s: &str, field: &str) -> Result<u16, RosError> {
    let d: u16 = s.trim().parse().map_err(|_| RosError::Config {
        field: field.to_string(),
        reason: format!("`{s}` is not a domain id (0..={MAX_DOMAIN})"),
    })?;
    if d > MAX_DOMAIN {
        return Err(RosError::Config {
            field: field.to_string(),
            reason: format!("{d} is above {MAX_DOMAIN}, the largest the RTPS ports allow"),
        });
    }
    Ok(d)
}

/// The ROS 2 message type on topic `k`.
pub fn message_type(k: TopicKey) -> &'static str {
    match k {
        TopicKey::RobotPose | TopicKey::HumanPose | TopicKey::Goal => {
            "geometry_msgs/msg/PoseStamped"
        }
        TopicKey::Plan | TopicKey::Path => "nav_msgs/msg/Path",
        TopicKey::Tf => "tf2_msgs/msg/TFMessage",
        TopicKey::Odom => "nav_msgs/msg/Odometry",
        TopicKey::Clock => "rosgraph_msgs/msg/Clock",
        TopicKey::Belief => "std_msgs/msg/Float64MultiArray",
        TopicKey::Tasks => "diagnostic_msgs/msg/DiagnosticStatus",
        _ => "std_msgs/msg/String",
    }
}

fn key_list() -> String {
    TopicKey::ALL.map(TopicKey::name).join(", ")
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_follow_the_conventions() {
        let c = RosConfig::default();
        c.validate().unwrap();
        assert_eq!(c.topic(TopicKey::Goal).name, "/coplan/goal");
        // REP 2003: every publisher reliable.
        for (k, t) in c.topics() {
            assert_eq!(t.reliability, Reliability::Reliable, "{}", k.name());
        }
        assert!(TopicKey::HumanPose.is_stream() && !TopicKey::Goal.is_stream());
        assert_eq!(
            c.topic(TopicKey::Plan).durability,
            Durability::TransientLocal
        );
        assert_eq!(
            c.topic(TopicKey::Question).reliability,
            Reliability::Reliable
        );
        assert_eq!(c.frame, "map");
    }

    #[test]
    fn remaps_and_files_override_and_name_what_is_wrong() {
        let mut c = RosConfig::default();
        c.remap("goal:=/uav1/goal").unwrap();
        assert_eq!(c.topic(TopicKey::Goal).name, "/uav1/goal");
        let e = c.remap("gaol:=/x").unwrap_err().to_string();
        assert!(e.contains("gaol") && e.contains("goal"), "{e}");
        let e = c.remap("goal=/x").unwrap_err().to_string();
        assert!(e.contains("KEY:="), "{e}");
        let e = c.remap("goal:=relative").unwrap_err().to_string();
        assert!(e.contains("absolute"), "{e}");
        let e = c.remap("path:=/uav1/goal").unwrap_err().to_string();
        assert!(e.contains("already"), "{e}");
        assert_eq!(
            c.topic(TopicKey::Path).name,
            "/coplan/path",
            "a rejected remap changes nothing"
        );

        let mut c = RosConfig::default();
        c.apply_file(
            r#"{"domain": 42, "frame": "world", "topics": {"human_pose": {"reliability": "reliable", "depth": 5}}}"#,
            "ros.json",
        )
        .unwrap();
        assert_eq!(c.domain, 42);
        assert_eq!(c.frame, "world");
        let t = c.topic(TopicKey::HumanPose);
        assert_eq!(
            (t.reliability, t.depth, t.name.as_str()),
            (Reliability::Reliable, 5, "/coplan/human_pose")
        );

        let e = c
            .apply_file(r#"{"topics": {"goal": {"depth": "x"}}}"#, "ros.json")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("ros.json") && e.contains("topics.goal.depth"),
            "{e}"
        );
        let e = c
            .apply_file(r#"{"topics": {"nope": {}}}"#, "ros.json")
            .unwrap_err()
            .to_string();
        assert!(e.contains("topics.nope"), "{e}");
        let e = c
            .apply_file(r#"{"domain": 300}"#, "ros.json")
            .unwrap_err()
            .to_string();
        assert!(e.contains("domain") && e.contains("300"), "{e}");
        let e = c
            .apply_file(r#"{"human_timeout": 0}"#, "ros.json")
            .unwrap_err()
            .to_string();
        assert!(e.contains("human_timeout"), "{e}");
        let e = c
            .apply_file(r#"{"robot_timeout": -2}"#, "ros.json")
            .unwrap_err()
            .to_string();
        assert!(e.contains("robot_timeout"), "{e}");
        c.apply_file(r#"{"robot_timeout": 2}"#, "ros.json").unwrap();
        assert_eq!(c.robot_timeout, 2.0);
        assert!(parse_domain("abc", "--domain")
            .unwrap_err()
            .to_string()
            .contains("--domain"));
    }
}
