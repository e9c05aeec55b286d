//! The README tells the truth: every `coplan` command in its code blocks runs as written (with
//! the built binary, in a scratch folder that sees the repository's `examples/` and
//! `scenarios/`), every subcommand `coplan --help` lists is in its command table, and the exit
//! codes it documents are the ones the commands return.

use crate::common;

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::root;

/// Every command of the README's code blocks: `cargo run --release -p coplan-cli -- ARGS` or
/// `coplan ARGS` lines (backslash continuations joined); `cargo test` and the set-up script are
/// not commands of the binary.
fn readme_commands() -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(root().join("README.md")).expect("README");
    let mut out = Vec::new();
    let mut in_block = false;
    let mut pending = String::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            in_block = !in_block;
            continue;
        }
        if !in_block {
            continue;
        }
        let l = line.trim();
        if let Some(cont) = l.strip_suffix('\\') {
            pending.push_str(cont);
            pending.push(' ');
            continue;
        }
        pending.push_str(l);
        let full = std::mem::take(&mut pending);
        let args = full
            .strip_prefix("cargo run --release -p coplan-cli -- ")
            .or_else(|| full.strip_prefix("coplan "));
        if let Some(args) = args {
            out.push(shell_words(args));
        }
    }
    out
}

/// Splits like a shell: spaces separate, double quotes group.
fn shell_words(s: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut any = false;
    for c in s.chars() {
        match c {
            '"' => {
                quoted = !quoted;
                any = true;
            }
            ' ' if !quoted => {
                if any || !cur.is_empty() {
                    out.push(std::mem::take(&mut cur));
                }
                any = false;
            }
            _ => cur.push(c),
        }
    }
    if any || !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// A scratch folder in which `examples/` and `scenarios/` are the repository's.
fn workdir(name: &str) -> std::path::PathBuf {
    let d = common::tmp(name);
    for name in ["examples", "scenarios"] {
        std::os::unix::fs::symlink(root().join(name), d.join(name)).expect("symlink");
    }
    d
}

fn run_with_limit(
    args: &[String],
    dir: &Path,
    stdin: &str,
    limit: Duration,
) -> (Option<i32>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_coplan"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("coplan starts");
    {
        use std::io::Write;
        let mut i = child.stdin.take().expect("stdin");
        let _ = i.write_all(stdin.as_bytes());
    }
    let t0 = Instant::now();
    loop {
        if let Ok(Some(s)) = child.try_wait() {
            let mut err = String::new();
            let _ =
                std::io::Read::read_to_string(&mut child.stderr.take().expect("stderr"), &mut err);
            return (s.code(), err);
        }
        if t0.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            return (None, format!("still running after {limit:?}"));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// A long-running command (the web server): started, checked ready by the line it prints, and
/// stopped.
fn start_and_stop(args: &[String], dir: &Path, ready: &str) -> Result<(), String> {
    let mut args = args.to_vec();
    // The README's port may be taken on this machine: any free loopback port.
    if !args.iter().any(|a| a == "--addr") {
        args.extend(["--addr".to_string(), "127.0.0.1:0".to_string()]);
    }
    let mut child = Command::new(env!("CARGO_BIN_EXE_coplan"))
        .args(&args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| e.to_string())?;
    let err = child.stderr.take().expect("stderr");
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(err).lines().map_while(Result::ok) {
            let _ = tx.send(line);
        }
    });
    let r = loop {
        match rx.recv_timeout(Duration::from_secs(20)) {
            Ok(l) if l.contains(ready) => break Ok(()),
            Ok(_) => continue,
            Err(_) => break Err(format!("no {ready:?} line within 20 s")),
        }
    };
    let _ = child.kill();
    let _ = child.wait();
    r
}

#[test]
fn every_readme_command_runs_as_written() {
    let commands = readme_commands();
    assert!(commands.len() >= 6, "the README's commands: {commands:?}");
    let dir = workdir("readme-commands");
    let mut failures = Vec::new();
    for args in &commands {
        let shown = args.join(" ");
        match args[0].as_str() {
            "serve" => {
                if let Err(e) = start_and_stop(args, &dir, "serving http://") {
                    failures.push(format!("{shown}: {e}"));
                }
                continue;
            }
            "ros" => {
                // DDS must stay on this machine: the ROS tests run the nodes in a private
                // network namespace (crates/cli/tests/ros.rs).
                continue;
            }
            _ => {}
        }
        // An interactive dialogue is fed by its scripted variant, as the README says.
        let mut args = args.clone();
        if args[0] == "plan" && !args.iter().any(|a| a == "--answers") {
            args.extend([
                "--answers".into(),
                "examples/truth/paper-arena-answers.json".into(),
            ]);
        }
        let (code, err) = run_with_limit(&args, &dir, "", Duration::from_secs(120));
        if code != Some(0) {
            failures.push(format!("{shown}: exit {code:?}: {err}"));
        }
    }
    assert!(
        failures.is_empty(),
        "README commands that fail:\n{}",
        failures.join("\n")
    );
}

#[test]
fn every_subcommand_is_in_the_readme_table() {
    let out = Command::new(env!("CARGO_BIN_EXE_coplan"))
        .arg("--help")
        .output()
        .expect("help");
    let help = String::from_utf8_lossy(&out.stdout);
    let subcommands: Vec<&str> = help
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .collect();
    assert!(subcommands.len() >= 10, "{help}");
    let readme = std::fs::read_to_string(root().join("README.md")).expect("README");
    let table: Vec<&str> = readme
        .lines()
        .filter(|l| l.starts_with("| `coplan "))
        .collect();
    for c in &subcommands {
        assert!(
            table
                .iter()
                .any(|l| l.contains(&format!("`coplan {c} "))
                    || l.contains(&format!("/ `coplan {c} "))),
            "`coplan {c}` is not in the README's command table"
        );
    }
    // And the other way round: the table shows no command the binary lacks.
    for l in &table {
        let name = l
            .trim_start_matches("| `coplan ")
            .split_whitespace()
            .next()
            .unwrap_or("");
        assert!(
            subcommands.contains(&name),
            "the README's table shows `coplan {name}`"
        );
    }
}

/// The exit-code table of the README, run: each documented failure of each kind of command.
#[test]
fn documented_exit_codes() {
    let scene = common::example("scenes/paper-arena.json");
    let layout = common::example("layouts/triangle.json");
    let cases: Vec<(Vec<&str>, &str, i32, &str)> = vec![
        // 1: I/O, a missing file or folder included.
        (
            vec![
                "candidates",
                "--scene",
                "/nonexistent.json",
                "--to",
                "person",
            ],
            "",
            1,
            "/nonexistent.json",
        ),
        (
            vec!["plan", "--scene", "/nonexistent.json", "fly to the person"],
            "",
            1,
            "/nonexistent.json",
        ),
        (
            vec![
                "sim",
                "--layout",
                "/nonexistent.json",
                "--human",
                "ambiguous",
                "--operator",
                "1",
                "--policy",
                "proposed",
            ],
            "",
            1,
            "/nonexistent.json",
        ),
        (
            vec![
                "intent",
                "--layout",
                &layout,
                "--trajectory",
                "/nonexistent.csv",
            ],
            "",
            1,
            "/nonexistent.csv",
        ),
        (
            vec![
                "map",
                "build",
                "--frames",
                "/nonexistent",
                "--out",
                "/tmp/coplan-x.json",
            ],
            "",
            1,
            "/nonexistent",
        ),
        (
            vec!["map", "query", "/nonexistent.json", "the box"],
            "",
            1,
            "/nonexistent.json",
        ),
        (
            vec!["bench", "mode2", "--layouts", "/nonexistent"],
            "",
            1,
            "/nonexistent",
        ),
        // 2: bad input, naming the field or value.
        (
            vec!["candidates", "--scene", "-", "--to", "person"],
            r#"{"arena": {"min": [0, 0], "max": [NaN, 6]}}"#,
            2,
            "JSON has no NaN",
        ),
        (
            vec!["candidates", "--scene", &scene, "--to", "ghost"],
            "",
            2,
            "ghost",
        ),
        (
            vec!["plan", "--scene", &scene, "hover"],
            "",
            2,
            "never moves",
        ),
        (
            vec![
                "sim",
                "--layout",
                "-",
                "--human",
                "ambiguous",
                "--operator",
                "1",
                "--policy",
                "proposed",
            ],
            r#"{"tasks": []}"#,
            2,
            "tasks",
        ),
        (
            vec![
                "map",
                "synth",
                "--out",
                "/tmp/coplan-synth-x",
                "--frames",
                "0",
            ],
            "",
            2,
            "--frames",
        ),
        // 4: the operator could not be understood.
        (
            vec![
                "plan",
                "--scene",
                &scene,
                "Get the medicine from the box and deliver it to the person",
            ],
            "bananas\nbananas\nbananas\nbananas\n",
            4,
            "three times",
        ),
    ];
    for (args, stdin, code, needle) in cases {
        common::fails(&args, stdin, code, needle);
    }
    // 3: no safe path (a person walled in).
    let walled = r#"{"arena": {"min": [0, 0], "max": [6, 4]}, "robot": {"start": [0.5, 0.5], "radius": 0.2},
      "objects": [{"id": "person", "label": "person", "min": [4.4, 2.4], "max": [4.6, 2.6], "passable": 0},
        {"id": "w1", "label": "wall", "min": [3.5, 1.5], "max": [5.5, 1.7], "passable": 0},
        {"id": "w2", "label": "wall", "min": [3.5, 3.3], "max": [5.5, 3.5], "passable": 0},
        {"id": "w3", "label": "wall", "min": [3.5, 1.5], "max": [3.7, 3.5], "passable": 0},
        {"id": "w4", "label": "wall", "min": [5.3, 1.5], "max": [5.5, 3.5], "passable": 0}]}"#;
    // A tall target's leg ends beside it (docs/scene-format.md): none of its stand-off points
    // is reachable, and the message names the person and the walls.
    let enclosed = "beside `person` is reachable from the robot's start: `w1`, `w2`, `w3`, `w4` stand between them";
    common::fails(
        &["navigate", "--scene", "-", "--to", "person"],
        walled,
        3,
        enclosed,
    );
    common::fails(
        &["plan", "--scene", "-", "Fly to the person"],
        walled,
        3,
        "no safe path",
    );
    // A low one is flown over: its search finds no path.
    let walled_box = walled.replace(
        r#""id": "person", "label": "person""#,
        r#""id": "box", "label": "box""#,
    );
    common::fails(
        &["navigate", "--scene", "-", "--to", "box"],
        &walled_box,
        3,
        "no path",
    );
    // 2: every stand-off point beside the person lies inside the walls around it (a ring is
    // never widened past a wall); both are named.
    let crated = r#"{"arena": {"min": [0, 0], "max": [6, 4]}, "robot": {"start": [0.5, 2.0], "radius": 0.25},
      "safety_margin": 0.15, "objects": [
        {"id": "person", "label": "person", "min": [3, 1.8], "max": [3.4, 2.2], "passable": 0},
        {"id": "crate", "label": "wall", "min": [2.5, 1.3], "max": [3.9, 2.7], "height": 3, "passable": 0}]}"#;
    common::fails(
        &["navigate", "--scene", "-", "--to", "person"],
        crated,
        2,
        "no stand-off point beside `person`: every point at robot radius + safety margin from it lies inside `crate`",
    );
    // 2: a reach that is not a length is named.
    common::fails(
        &[
            "navigate",
            "--scene",
            "-",
            "--to",
            "person",
            "--stand-off-reach",
            "-1",
        ],
        crated,
        2,
        "`stand_off_reach` must be a number of metres from 0 to 5, got -1",
    );
}

#[test]
fn long_commands_report_progress_without_a_terminal() {
    let dir = workdir("readme-progress");
    let out = Command::new(env!("CARGO_BIN_EXE_coplan"))
        .args(["bench", "mode2", "--repeat", "1"])
        .current_dir(&dir)
        .output()
        .expect("bench");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("coplan bench mode2:") && err.contains("episodes in"),
        "{err}"
    );
    let quiet = Command::new(env!("CARGO_BIN_EXE_coplan"))
        .args(["bench", "mode2", "--repeat", "1", "--quiet"])
        .current_dir(&dir)
        .output()
        .expect("bench");
    assert!(
        !String::from_utf8_lossy(&quiet.stderr).contains("episodes"),
        "--quiet"
    );
}
