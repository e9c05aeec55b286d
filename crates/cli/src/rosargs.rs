//! ROS 2 command-line conventions for `coplan ros …`: `--ros-args` with `-p name:=value`,
//! `-r from:=to` (topics, `__ns`, `__node`) and `--params-file FILE`, and parameter files in the
//! standard `ros__parameters` YAML layout (also accepted by `--ros-config`). They are turned into
//! the command's own flags before clap reads the command line, so a parameter is exactly the
//! flag of the same name in snake_case (`distance_cost` is `--distance-cost`), checked and
//! documented once, and every error names the parameter, remap or file it came from.
//!
//! Parameters of the bridge's configuration (`domain`, `frame`, `height`, `human_timeout`,
//! `robot_timeout`, `topics.<key>.name|reliability|durability|depth`) go to the same code that
//! reads the JSON configuration file, as one-field JSON objects (`--config-json`).

use std::path::Path;

use anyhow::{Context, Result};
use serde_json::{json, Value};

use crate::exit::BadInput;
use crate::paramsfile::{self, Param};

/// Parameters that configure the bridge itself (the JSON config file's fields).
const CONFIG_PARAMS: [&str; 5] = [
    "domain",
    "frame",
    "height",
    "human_timeout",
    "robot_timeout",
];

/// Rewrites `argv` when it is a `coplan ros <node> …` command with ROS arguments or a YAML
/// parameter file; any other command line is returned as it is.
pub fn expand(argv: Vec<String>) -> Result<Vec<String>> {
    if argv.get(1).map(String::as_str) != Some("ros") {
        return Ok(argv);
    }
    let Some(node) = argv.get(2).cloned() else {
        return Ok(argv);
    };
    let cmd = crate::cli::command();
    let Some(sub) = cmd
        .find_subcommand("ros")
        .and_then(|r| r.find_subcommand(&node))
    else {
        return Ok(argv);
    };
    let known: Vec<String> = sub
        .get_arguments()
        .filter(|a| !a.is_hide_set())
        .filter_map(|a| a.get_long().map(str::to_string))
        .collect();

    let RosArgs {
        mut out,
        files,
        params,
        remaps,
    } = split_ros_args(&argv)?;
    if files.is_empty() && params.is_empty() && remaps.is_empty() {
        return Ok(out);
    }

    // Node name and namespace first: they choose which entries of a parameter file apply.
    let mut ns: Option<String> = None;
    let mut name: Option<String> = None;
    let mut topic_remaps = Vec::new();
    for (from, to) in remaps {
        match from.as_str() {
            "__ns" => ns = Some(to),
            "__node" | "__name" => name = Some(to),
            _ => topic_remaps.push((from, to)),
        }
    }
    let node_name = name.clone().unwrap_or_else(|| node.clone());
    let mut from_files = Vec::new();
    for f in &files {
        from_files.extend(params_file(Path::new(f), ns.as_deref(), &node_name)?);
    }
    // A parameter on the command line overrides the file's.
    from_files.retain(|p: &Param| !params.iter().any(|q| q.name == p.name));
    from_files.extend(params);

    if let Some(ns) = ns {
        out.extend(["--node-namespace".to_string(), ns]);
    }
    if let Some(n) = name {
        out.extend(["--node-name".to_string(), n]);
    }
    for (from, to) in topic_remaps {
        out.extend([
            "--remap".to_string(),
            format!("{}:={to}", topic_key(&from)?),
        ]);
    }
    for p in from_files {
        out.extend(param_flags(&p, &known, &node)?);
    }
    Ok(out)
}

/// A `coplan ros <node>` command line taken apart: the node's own arguments (`out`, from
/// `coplan ros <node>` on), the parameter files, the `-p` parameters and the `-r` remappings.
struct RosArgs {
    out: Vec<String>,
    files: Vec<String>,
    params: Vec<Param>,
    remaps: Vec<(String, String)>,
}

/// Splits `argv` (`coplan ros <node> …`) into the node's arguments and the ROS ones (after
/// `--ros-args`, until `--`; and `--ros-config` with a YAML file).
fn split_ros_args(argv: &[String]) -> Result<RosArgs> {
    let mut out: Vec<String> = argv[..3].to_vec();
    let mut files: Vec<String> = Vec::new();
    let mut params: Vec<Param> = Vec::new();
    let mut remaps: Vec<(String, String)> = Vec::new();
    let mut i = 3;
    let mut in_ros = false;
    while i < argv.len() {
        let a = argv[i].as_str();
        let next = |i: usize| -> Result<String> {
            argv.get(i + 1)
                .cloned()
                .ok_or_else(|| BadInput::msg(format!("{a} needs a value (e.g. {a} name:=value)")))
        };
        if a == "--ros-args" {
            in_ros = true;
        } else if in_ros && a == "--" {
            in_ros = false;
        } else if in_ros {
            match a {
                "-p" | "--param" => {
                    let v = next(i)?;
                    let (name, value) = split_assign(&v, a)?;
                    let value = serde_yaml::from_str(value).map_err(|e| {
                        BadInput::msg(format!("{a} {v}: the value is not YAML: {e}"))
                    })?;
                    params.push(Param {
                        name: name.to_string(),
                        value,
                        origin: format!("{a} {v}"),
                    });
                    i += 1;
                }
                "-r" | "--remap" => {
                    let v = next(i)?;
                    let (from, to) = split_assign(&v, a)?;
                    remaps.push((from.to_string(), to.to_string()));
                    i += 1;
                }
                "--params-file" => {
                    files.push(next(i)?);
                    i += 1;
                }
                "--log-level" => {
                    // Accepted for compatibility with launch files; our nodes log every event.
                    next(i)?;
                    i += 1;
                }
                other => {
                    return Err(BadInput::msg(format!(
                        "--ros-args: `{other}` is not supported (supported: -p/--param \
                         name:=value, -r/--remap from:=to, --params-file FILE, --log-level LEVEL)"
                    )))
                }
            }
        } else if a == "--ros-config" && argv.get(i + 1).is_some_and(|f| is_yaml(f)) {
            files.push(next(i)?);
            i += 1;
        } else if let Some(f) = a.strip_prefix("--ros-config=").filter(|f| is_yaml(f)) {
            files.push(f.to_string());
        } else {
            out.push(argv[i].clone());
        }
        i += 1;
    }
    Ok(RosArgs {
        out,
        files,
        params,
        remaps,
    })
}

fn is_yaml(f: &str) -> bool {
    let f = f.to_ascii_lowercase();
    f.ends_with(".yaml") || f.ends_with(".yml")
}

fn split_assign<'a>(v: &'a str, flag: &str) -> Result<(&'a str, &'a str)> {
    v.split_once(":=")
        .filter(|(n, _)| !n.is_empty())
        .ok_or_else(|| BadInput::msg(format!("{flag} {v}: expected name:=value")))
}

/// The topic key a remap's `from` names: a key (`goal`) or a default topic name
/// (`/coplan/goal`).
fn topic_key(from: &str) -> Result<String> {
    use coplan_ros::TopicKey;
    let key = TopicKey::parse(from).or_else(|| {
        TopicKey::ALL
            .into_iter()
            .find(|k| k.default_topic().name == from)
    });
    key.map(|k| k.name().to_string()).ok_or_else(|| {
        BadInput::msg(format!(
            "--remap {from}:=…: `{from}` is not one of our topics (a key such as `goal`, or a \
             name such as `/coplan/goal`; `coplan ros topics` lists them)"
        ))
    })
}

/// The parameters a YAML file gives this node (`paramsfile::parse`, on the file's text).
fn params_file(path: &Path, ns: Option<&str>, node: &str) -> Result<Vec<Param>> {
    let text = crate::files::read_input(path)?;
    let names = paramsfile::entry_names(ns, node);
    paramsfile::parse(&text, &path.display().to_string(), &names)
        .map_err(|e| BadInput::msg(e.to_string()))
}

/// The flags one parameter stands for.
fn param_flags(p: &Param, known: &[String], node: &str) -> Result<Vec<String>> {
    let scalar = |v: &serde_yaml::Value| -> Result<String> {
        match v {
            serde_yaml::Value::String(s) => Ok(s.clone()),
            serde_yaml::Value::Number(n) => Ok(n.to_string()),
            serde_yaml::Value::Bool(b) => Ok(b.to_string()),
            _ => Err(BadInput::msg(format!(
                "{}: parameter `{}` must be a single value, not {v:?}",
                p.origin, p.name
            ))),
        }
    };
    let value_json = |v: &serde_yaml::Value| -> Result<Value> {
        serde_json::to_value(v).with_context(|| format!("{}: parameter `{}`", p.origin, p.name))
    };
    if CONFIG_PARAMS.contains(&p.name.as_str()) || p.name.starts_with("topics.") {
        let mut obj = value_json(&p.value)?;
        for part in p.name.split('.').rev() {
            obj = json!({ part: obj });
        }
        return Ok(vec!["--config-json".to_string(), obj.to_string()]);
    }
    let flag = p.name.replace('_', "-");
    if !known.contains(&flag) {
        let mut names: Vec<String> = Vec::new();
        for n in known
            .iter()
            .map(|k| k.replace('-', "_"))
            .filter(|k| !["ros_config", "remap", "help"].contains(&k.as_str()))
            .chain(CONFIG_PARAMS.iter().map(|s| s.to_string()))
        {
            if !names.contains(&n) {
                names.push(n);
            }
        }
        names.push("topics.<key>.name|reliability|durability|depth".into());
        return Err(BadInput::msg(format!(
            "{}: `{}` is not a parameter of `coplan ros {node}` (its parameters: {})",
            p.origin,
            p.name,
            names.join(", ")
        )));
    }
    match &p.value {
        serde_yaml::Value::Bool(true) => Ok(vec![format!("--{flag}")]),
        serde_yaml::Value::Bool(false) => Ok(Vec::new()),
        v => Ok(vec![format!("--{flag}"), scalar(v)?]),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn argv(s: &str) -> Vec<String> {
        s.split_whitespace().map(str::to_string).collect()
    }

    #[test]
    fn ros_args_become_the_nodes_own_flags() {
        let got = expand(argv(
            "coplan ros planner --scene s.json --ros-args -p distance_cost:=2.5 -p policy:=lookahead \
             -r __ns:=/uav1 -r __node:=coplan -r /coplan/goal:=/uav1/goal -r path:=/p -p frame:=odom \
             -p topics.goal.depth:=5 --",
        ))
        .unwrap();
        let want = argv(
            "coplan ros planner --scene s.json --node-namespace /uav1 --node-name coplan \
             --remap goal:=/uav1/goal --remap path:=/p --distance-cost 2.5 --policy lookahead",
        );
        assert_eq!(&got[..want.len()], &want[..]);
        assert_eq!(
            &got[want.len()..],
            &[
                "--config-json".to_string(),
                r#"{"frame":"odom"}"#.to_string(),
                "--config-json".to_string(),
                r#"{"topics":{"goal":{"depth":5}}}"#.to_string()
            ]
        );
    }

    #[test]
    fn other_commands_and_plain_ones_are_untouched() {
        let a = argv("coplan plan --scene s.json -p x:=1");
        assert_eq!(expand(a.clone()).unwrap(), a);
        let a = argv("coplan ros planner --scene s.json");
        assert_eq!(expand(a.clone()).unwrap(), a);
    }

    #[test]
    fn errors_name_the_parameter_or_remap() {
        let e = |s: &str| format!("{:#}", expand(argv(s)).unwrap_err());
        let m = e("coplan ros planner --ros-args -p distnce_cost:=1");
        assert!(
            m.contains("distnce_cost") && m.contains("distance_cost"),
            "{m}"
        );
        let m = e("coplan ros sim --ros-args -p policy:=x");
        assert!(
            m.contains("`policy` is not a parameter of `coplan ros sim`"),
            "{m}"
        );
        assert!(e("coplan ros planner --ros-args -r /nope:=/x").contains("/nope"));
        assert!(e("coplan ros planner --ros-args -p oops").contains("name:=value"));
        assert!(e("coplan ros planner --ros-args --enclave x").contains("--enclave"));
        assert!(e("coplan ros planner --ros-args -p evidence:=[1,2]").contains("single value"));
    }

    #[test]
    fn booleans_are_flags() {
        let got = expand(argv(
            "coplan ros sim --layout l.json --ros-args -p exit_when_done:=true",
        ))
        .unwrap();
        assert!(got.ends_with(&["--exit-when-done".to_string()]));
        let got = expand(argv(
            "coplan ros sim --layout l.json --ros-args -p exit_when_done:=false",
        ))
        .unwrap();
        assert!(!got.iter().any(|a| a == "--exit-when-done"));
    }
}
