//! The text of a ROS 2 parameter file (`--params-file`, `--ros-config FILE.yaml`) in the
//! standard `ros__parameters` layout, read into a flat list of dotted parameter names and
//! their YAML values for one node. It takes the file's text, not its path, so that the file
//! reader and the `params_yaml` fuzz target (`fuzz/checks/params_yaml.rs`, which includes this
//! file) run the same code; it needs nothing of the binary but `serde_yaml`.
//!
//! Bounds (docs/fuzzing.md): at most [`MAX_PARAMS_BYTES`] of text and [`MAX_PARAMS`]
//! parameters; nesting is bounded by the YAML parser's own recursion limit (128), and its alias
//! expansion limit stops a "billion laughs" file.

use std::fmt;

/// The largest parameter file read, in bytes: a node's parameters are a few hundred bytes.
pub const MAX_PARAMS_BYTES: usize = 1 << 20;

/// The most parameters one file may give.
pub const MAX_PARAMS: usize = 4096;

/// One parameter as given, and where it came from (for errors).
#[derive(Debug, Clone)]
pub struct Param {
    /// Dotted name (`topics.goal.name`).
    pub name: String,
    /// Its value: never a map (maps are flattened into dotted names).
    pub value: serde_yaml::Value,
    /// The file and entry it came from, or the `-p` argument.
    pub origin: String,
}

/// Why a parameter file was refused; the message names the file, and the entry or field.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParamsError(pub String);

impl fmt::Display for ParamsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ParamsError {}

/// The entry names that apply to `node` in namespace `ns`: `/**`, `**`, the node's name and
/// its full name, with and without the leading slash.
pub fn entry_names(ns: Option<&str>, node: &str) -> Vec<String> {
    let ns = ns.unwrap_or("/coplan").trim_end_matches('/');
    let full = format!("{ns}/{node}");
    vec![
        "/**".to_string(),
        "**".to_string(),
        node.to_string(),
        full.clone(),
        full.trim_start_matches('/').to_string(),
    ]
}

/// The parameters the file's `text` gives the entries named `names`, in file order. Every
/// entry must be a `{ros__parameters: map}` (even one for another node), so that a typo in
/// the layout is an error rather than silently no parameters.
pub fn parse(text: &str, origin: &str, names: &[String]) -> Result<Vec<Param>, ParamsError> {
    if text.len() > MAX_PARAMS_BYTES {
        return Err(ParamsError(format!(
            "{origin}: {} bytes, more than the {MAX_PARAMS_BYTES} a parameter file may hold",
            text.len()
        )));
    }
    let doc: serde_yaml::Value =
        serde_yaml::from_str(text).map_err(|e| ParamsError(format!("{origin}: not YAML: {e}")))?;
    let top = doc.as_mapping().ok_or_else(|| {
        ParamsError(format!(
            "{origin}: expected a map of node names to {{ros__parameters: …}}"
        ))
    })?;
    let mut out = Vec::new();
    for (k, v) in top {
        let k = k
            .as_str()
            .ok_or_else(|| ParamsError(format!("{origin}: a node name is not text ({k:?})")))?;
        let entry = v.as_mapping().and_then(|m| m.get("ros__parameters"));
        let Some(entry) = entry else {
            return Err(ParamsError(format!(
                "{origin}: entry `{k}` has no `ros__parameters` map"
            )));
        };
        if !names.iter().any(|n| n == k) {
            continue;
        }
        flatten(entry, "", &format!("{origin} ({k})"), &mut out)?;
    }
    Ok(out)
}

/// Nested maps become dotted names (`topics: {goal: {name: …}}` is `topics.goal.name`).
fn flatten(
    v: &serde_yaml::Value,
    prefix: &str,
    origin: &str,
    out: &mut Vec<Param>,
) -> Result<(), ParamsError> {
    let m = v
        .as_mapping()
        .ok_or_else(|| ParamsError(format!("{origin}: `ros__parameters` must be a map")))?;
    for (k, v) in m {
        let k = k.as_str().ok_or_else(|| {
            ParamsError(format!(
                "{origin}: a parameter name under `{prefix}` is not text ({k:?})"
            ))
        })?;
        // A dotted key is a nested name (`a.b: 1` is `a: {b: 1}`); no part may be empty.
        if k.split('.').any(str::is_empty) {
            return Err(ParamsError(format!(
                "{origin}: parameter name `{k}` under `{prefix}` has an empty part"
            )));
        }
        let name = if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}.{k}")
        };
        if v.is_mapping() {
            flatten(v, &name, origin, out)?;
        } else if out.len() == MAX_PARAMS {
            return Err(ParamsError(format!(
                "{origin}: more than {MAX_PARAMS} parameters"
            )));
        } else {
            out.push(Param {
                name,
                value: v.clone(),
                origin: origin.to_string(),
            });
        }
    }
    Ok(())
}
