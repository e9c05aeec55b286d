//! The command line's files: reading a file or standard input (`-`) as text, a scene from it,
//! and printing JSON on standard output.

use std::io::Read;
use std::path::Path;

use anyhow::{Context, Result};
use coplan_core::Scene;
use serde_json::Value;

use crate::exit::BadInput;

/// Reads a file, or standard input for `-`. A file that is missing or unreadable is an I/O
/// failure (exit 1); one that is not UTF-8 text is bad input (exit 2).
pub(crate) fn read_input(path: &Path) -> Result<String> {
    let read = if path == Path::new("-") {
        let mut s = String::new();
        std::io::stdin().read_to_string(&mut s).map(|_| s)
    } else {
        std::fs::read_to_string(path)
    };
    let what = if path == Path::new("-") {
        "standard input".to_string()
    } else {
        path.display().to_string()
    };
    match read {
        Ok(s) => Ok(s),
        Err(e) if e.kind() == std::io::ErrorKind::InvalidData => {
            Err(BadInput::msg(format!("reading {what}: not UTF-8 text")))
        }
        Err(e) => Err(anyhow::Error::new(e).context(format!("reading {what}"))),
    }
}

/// A scene file (or standard input), validated.
pub(crate) fn load_scene(path: &Path) -> Result<Scene> {
    let text = read_input(path)?;
    Scene::from_json(&text)
        .map_err(BadInput::wrap)
        .with_context(|| format!("scene {}", path.display()))
}

/// Prints `v` as pretty JSON on standard output; a closed pipe is not a failure.
pub(crate) fn print(v: &Value) -> Result<()> {
    use std::io::Write;
    let text = serde_json::to_string_pretty(v).context("encoding output")?;
    let mut out = std::io::stdout().lock();
    match writeln!(out, "{text}").and_then(|()| out.flush()) {
        // A closed pipe (`coplan … | head`) is the reader's choice, not a failure.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r.context("writing standard output"),
    }
}
