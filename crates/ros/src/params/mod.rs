//! A node's ROS parameters as ROS 2 has them: every parameter the node was started with, by
//! the names every other front end uses (`query_cost`, `tau_intent`, `frame`, …), its value
//! and type, whether it is *live* (can be set while the node runs) or read-only, and the
//! answers of the `rcl_interfaces` parameter services (`list`, `get`, `get_types`, `describe`,
//! `set`, `set_atomically`) and the `/parameter_events` messages, without DDS.
//!
//! A set is checked here for what every parameter shares (declared, not read-only, of its
//! type; an integer is taken for a double, as `ros2 param set x 5` sends one) and then handed
//! to the node's `apply`, which checks the values by the same core validation as every other
//! front end and takes them or refuses them with a reason naming the value: on a refusal the
//! node and this table keep the old values. [`live`] is the planner's set of live parameters.

pub mod live;
pub mod msg;

use std::collections::BTreeMap;

use msg::{Kind, Parameter, ParameterDescriptor, ParameterEvent, ParameterValue};

use crate::config::RosConfig;

/// A parameter's value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// No value (an optional parameter left out, such as `distance_cost`).
    NotSet,
    /// `bool`.
    Bool(bool),
    /// `int64`.
    Integer(i64),
    /// `float64`.
    Double(f64),
    /// `string`.
    String(String),
}

impl Value {
    /// Its `ParameterType`.
    pub fn kind(&self) -> u8 {
        match self {
            Value::NotSet => Kind::NOT_SET,
            Value::Bool(_) => Kind::BOOL,
            Value::Integer(_) => Kind::INTEGER,
            Value::Double(_) => Kind::DOUBLE,
            Value::String(_) => Kind::STRING,
        }
    }

    /// As a message.
    pub fn to_msg(&self) -> ParameterValue {
        let mut m = ParameterValue {
            r#type: self.kind(),
            ..ParameterValue::default()
        };
        match self {
            Value::NotSet => {}
            Value::Bool(b) => m.bool_value = *b,
            Value::Integer(i) => m.integer_value = *i,
            Value::Double(d) => m.double_value = *d,
            Value::String(s) => m.string_value = s.clone(),
        }
        m
    }

    /// From a message; arrays (none of our parameters is one) are refused with a reason.
    pub fn from_msg(m: &ParameterValue) -> Result<Value, String> {
        Ok(match m.r#type {
            Kind::NOT_SET => Value::NotSet,
            Kind::BOOL => Value::Bool(m.bool_value),
            Kind::INTEGER => Value::Integer(m.integer_value),
            Kind::DOUBLE => Value::Double(m.double_value),
            Kind::STRING => Value::String(m.string_value.clone()),
            t => {
                return Err(format!(
                    "parameter type {t} (an array): no parameter is one"
                ))
            }
        })
    }

    /// The double it holds (an integer counts), if any.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Value::Double(d) => Some(*d),
            Value::Integer(i) => Some(*i as f64),
            _ => None,
        }
    }
}

/// One declared parameter.
#[derive(Debug, Clone, PartialEq)]
struct Entry {
    value: Value,
    /// Its type: that of its value at start (`DOUBLE` for an optional double not set).
    kind: u8,
    live: bool,
    description: String,
}

/// A node's parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    /// The node's full name, for `/parameter_events`.
    node: String,
    entries: BTreeMap<String, Entry>,
}

/// A set's changes, each parameter's name and new value.
pub type Changes = [(String, Value)];

impl Params {
    /// No parameters yet, of node `node` (its full name, `/coplan/planner`).
    pub fn new(node: &str) -> Params {
        Params {
            node: node.to_string(),
            entries: BTreeMap::new(),
        }
    }

    /// Declares `name` with `value` (`kind`: its type when `value` is [`Value::NotSet`]);
    /// `live`: it can be set while the node runs.
    pub fn declare(&mut self, name: &str, value: Value, kind: u8, live: bool, description: &str) {
        let kind = match value {
            Value::NotSet => kind,
            ref v => v.kind(),
        };
        self.entries.insert(
            name.to_string(),
            Entry {
                value,
                kind,
                live,
                description: description.to_string(),
            },
        );
    }

    /// Names the node (its full name, for `/parameter_events`).
    pub fn set_node(&mut self, node: &str) {
        self.node = node.to_string();
    }

    /// Declares a read-only parameter.
    pub fn fixed(&mut self, name: &str, value: Value, description: &str) {
        self.declare(name, value, Kind::NOT_SET, false, description);
    }

    /// Declares the bridge's own settings, read-only: `domain`, `frame`, `height`,
    /// `human_timeout`, `robot_timeout`. The topic table's `topics.<key>.…` (72 of them) is not
    /// served: a reply over 1024 bytes is fragmented by RustDDS, and rclpy on Fast DDS does not
    /// take a fragmented reply as the answer to its request (docs/ros2.md).
    pub fn declare_config(&mut self, c: &RosConfig) {
        self.fixed(
            "domain",
            Value::Integer(i64::from(c.domain)),
            "the ROS domain id",
        );
        self.fixed(
            "frame",
            Value::String(c.frame.clone()),
            "the frame of every pose and path",
        );
        self.fixed(
            "height",
            Value::Double(c.height),
            "flight height of goals and paths, m",
        );
        let watchdog = "mode-2 watchdog: longest gap between poses before the robot holds, s";
        self.fixed("human_timeout", Value::Double(c.human_timeout), watchdog);
        self.fixed("robot_timeout", Value::Double(c.robot_timeout), watchdog);
    }

    /// A parameter's value (`None`: not declared).
    pub fn value(&self, name: &str) -> Option<&Value> {
        self.entries.get(name).map(|e| &e.value)
    }

    /// `list_parameters`: the names under `prefixes` (all when empty) at most `depth` levels
    /// below (0: any), and the prefixes (the parts before each `.`) of those found.
    pub fn list(&self, prefixes: &[String], depth: u64) -> msg::ListParametersResult {
        let within = |name: &str| {
            let levels = |rest: &str| rest.matches('.').count() as u64 + 1;
            if prefixes.is_empty() {
                return depth == 0 || levels(name) <= depth;
            }
            prefixes.iter().any(|p| {
                let Some(rest) = name.strip_prefix(p.as_str()) else {
                    return false;
                };
                let Some(rest) = rest.strip_prefix('.') else {
                    return false;
                };
                depth == 0 || levels(rest) <= depth
            })
        };
        let names: Vec<String> = self.entries.keys().filter(|n| within(n)).cloned().collect();
        let mut found: Vec<String> = names
            .iter()
            .filter_map(|n| n.rsplit_once('.').map(|(p, _)| p.to_string()))
            .collect();
        found.sort();
        found.dedup();
        msg::ListParametersResult {
            names,
            prefixes: found,
        }
    }

    /// `get_parameters`: one value per name, `NOT_SET` for a name not declared (as rclcpp).
    pub fn get(&self, names: &[String]) -> Vec<ParameterValue> {
        names
            .iter()
            .map(|n| {
                self.value(n)
                    .map_or_else(ParameterValue::default, Value::to_msg)
            })
            .collect()
    }

    /// `get_parameter_types`: one type per name, `NOT_SET` for a name not declared.
    pub fn types(&self, names: &[String]) -> Vec<u8> {
        names
            .iter()
            .map(|n| self.entries.get(n).map_or(Kind::NOT_SET, |e| e.kind))
            .collect()
    }

    /// `describe_parameters`: one descriptor per name (a name not declared gets an empty one).
    pub fn describe(&self, names: &[String]) -> Vec<ParameterDescriptor> {
        names
            .iter()
            .map(|n| match self.entries.get(n) {
                Some(e) => ParameterDescriptor {
                    name: n.clone(),
                    r#type: e.kind,
                    description: e.description.clone(),
                    additional_constraints: match e.live {
                        true => "live: takes effect when set, checked as at start".into(),
                        false => "read-only: set at start (-p or a parameters file)".into(),
                    },
                    read_only: !e.live,
                    ..ParameterDescriptor::default()
                },
                None => ParameterDescriptor {
                    name: n.clone(),
                    ..ParameterDescriptor::default()
                },
            })
            .collect()
    }

    /// The change to `name` as it would be stored, checked for what every parameter shares:
    /// declared, live, of its type (an integer is taken for a double; an optional double may
    /// be set to `NOT_SET`).
    fn check(&self, name: &str, value: &Value) -> Result<Value, String> {
        let e = self
            .entries
            .get(name)
            .ok_or_else(|| format!("parameter `{name}` is not declared on {}", self.node))?;
        if !e.live {
            return Err(format!(
                "parameter `{name}` is read-only: it is read once, at start (give it with \
                 -p {name}:=… or in a parameters file)"
            ));
        }
        match (e.kind, value) {
            (Kind::DOUBLE, Value::Integer(i)) => Ok(Value::Double(*i as f64)),
            // Only an optional double takes it; the node's check refuses it for the others.
            (Kind::DOUBLE, Value::NotSet) => Ok(Value::NotSet),
            (k, v) if k == v.kind() => Ok(v.clone()),
            (k, v) => Err(format!(
                "parameter `{name}` is of type {}, not {}",
                kind_name(k),
                kind_name(v.kind())
            )),
        }
    }

    /// Sets every change at once or none: each is checked (`Params::check`), then all are
    /// handed to `apply` (the node's own check, by the core's validation, which takes them or
    /// gives the reason it refuses them). On success the table holds the new values and the
    /// `/parameter_events` message saying so is returned.
    pub fn set(
        &mut self,
        changes: &Changes,
        apply: &mut dyn FnMut(&Changes) -> Result<(), String>,
    ) -> Result<ParameterEvent, String> {
        let checked: Vec<(String, Value)> = changes
            .iter()
            .map(|(n, v)| self.check(n, v).map(|v| (n.clone(), v)))
            .collect::<Result<_, _>>()?;
        apply(&checked)?;
        let mut event = self.event(Vec::new());
        for (n, v) in checked {
            if let Some(e) = self.entries.get_mut(&n) {
                e.value = v.clone();
            }
            event.changed_parameters.push(Parameter {
                name: n,
                value: v.to_msg(),
            });
        }
        Ok(event)
    }

    /// The `/parameter_events` message declaring every parameter (sent at start).
    pub fn declared(&self) -> ParameterEvent {
        let new = self
            .entries
            .iter()
            .map(|(n, e)| Parameter {
                name: n.clone(),
                value: e.value.to_msg(),
            })
            .collect();
        self.event(new)
    }

    fn event(&self, new_parameters: Vec<Parameter>) -> ParameterEvent {
        ParameterEvent {
            stamp: crate::msg::Time::now(),
            node: self.node.clone(),
            new_parameters,
            ..ParameterEvent::default()
        }
    }
}

/// A type's name in a reason.
fn kind_name(k: u8) -> &'static str {
    match k {
        Kind::NOT_SET => "not set",
        Kind::BOOL => "bool",
        Kind::INTEGER => "integer",
        Kind::DOUBLE => "double",
        Kind::STRING => "string",
        _ => "array",
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn table() -> Params {
        let mut p = Params::new("/coplan/planner");
        p.declare("frame", Value::String("map".into()), 0, false, "frame");
        p.declare("query_cost", Value::Double(10.0), 0, true, "λ1");
        p.declare("distance_cost", Value::NotSet, Kind::DOUBLE, true, "μ");
        p.declare("topics.goal.depth", Value::Integer(1), 0, false, "depth");
        p.declare(
            "topics.goal.name",
            Value::String("/coplan/goal".into()),
            0,
            false,
            "",
        );
        p
    }

    #[test]
    fn list_get_types_and_describe_answer_as_rclcpp_does() {
        let p = table();
        let all = p.list(&[], 0);
        assert_eq!(all.names.len(), 5);
        assert_eq!(all.prefixes, vec!["topics.goal".to_string()]);
        assert_eq!(p.list(&[], 1).names.len(), 3);
        let topics = p.list(&["topics".into()], 0);
        assert_eq!(topics.names, vec!["topics.goal.depth", "topics.goal.name"]);
        let got = p.get(&["frame".into(), "nope".into()]);
        assert_eq!(got[0].r#type, Kind::STRING);
        assert_eq!(got[0].string_value, "map");
        assert_eq!(got[1].r#type, Kind::NOT_SET);
        assert_eq!(
            p.types(&["distance_cost".into(), "topics.goal.depth".into()]),
            vec![Kind::DOUBLE, Kind::INTEGER]
        );
        let d = p.describe(&["frame".into(), "query_cost".into()]);
        assert!(d[0].read_only && !d[1].read_only);
        assert_eq!(d[1].r#type, Kind::DOUBLE);
    }

    #[test]
    fn a_set_is_checked_then_applied_all_or_nothing() {
        let mut p = table();
        let mut ok = |_: &Changes| Ok(());
        let e = p
            .set(&[("query_cost".into(), Value::Integer(3))], &mut ok)
            .unwrap();
        assert_eq!(e.changed_parameters[0].value.double_value, 3.0);
        assert_eq!(p.value("query_cost"), Some(&Value::Double(3.0)));
        let e = p
            .set(&[("frame".into(), Value::String("odom".into()))], &mut ok)
            .unwrap_err();
        assert!(e.contains("read-only") && e.contains("frame"), "{e}");
        let e = p
            .set(&[("query_cost".into(), Value::String("x".into()))], &mut ok)
            .unwrap_err();
        assert!(e.contains("double"), "{e}");
        let e = p
            .set(&[("nope".into(), Value::Bool(true))], &mut ok)
            .unwrap_err();
        assert!(e.contains("not declared"), "{e}");
        // The node's own check refuses: nothing changes, not even the first of two.
        let mut refuse = |_: &Changes| Err("query_cost must be ≥ 0, got -1".to_string());
        let two = [
            ("distance_cost".into(), Value::Double(1.0)),
            ("query_cost".into(), Value::Double(-1.0)),
        ];
        assert!(p.set(&two, &mut refuse).unwrap_err().contains("query_cost"));
        assert_eq!(p.value("query_cost"), Some(&Value::Double(3.0)));
        assert_eq!(p.value("distance_cost"), Some(&Value::NotSet));
        assert_eq!(p.declared().new_parameters.len(), 5);
    }
}
