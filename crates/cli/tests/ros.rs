//! The ROS 2 bridge end to end: `coplan ros planner` and `coplan ros sim` as separate processes
//! talking DDS, the test itself a third participant playing the operator; a Cyclone DDS peer in
//! Python for interoperability.
//!
//! Every packet stays on this machine: each test re-runs itself inside a private network
//! namespace (`scripts/netns-run`: `unshare -n` with a veth pair whose both ends are inside), so
//! discovery multicast has nowhere to go but back to this test's own processes.

// A failed unwrap here is the test's failure report, with its location.
#![allow(clippy::unwrap_used)]

use crate::common;

use std::collections::BTreeSet;
use std::path::PathBuf;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use coplan_core::Scene;
use coplan_dialogue::{
    run_session, Config, HumanError, ImmediateHuman, KnowledgeBase, NoRecord, Offline, Question,
    ScriptedHuman, Truth,
};
use coplan_ros::msg::{Path, PoseStamped, StringMsg, TfMessage};
use coplan_ros::{Ros, RosConfig, TopicKey};
use serde_json::Value;

use common::root;

/// Inside the namespace: true (run the body). Outside: re-runs this one test inside a fresh
/// namespace, asserts it passed, and returns false.
fn in_netns(test: &str) -> bool {
    netns(test, false, None)
}

/// [`in_netns`] in a namespace that drops `percent` % of the UDP datagrams delivered in it
/// (`COPLAN_NETNS_DROP`, nftables), as a lossy radio link or a starved receiver would.
fn in_lossy_netns(test: &str, module: &str, percent: u8) -> bool {
    if std::env::var("COPLAN_NETNS").is_err() {
        require_python_module(module);
        let found = Command::new("sh")
            .args(["-c", "command -v nft"])
            .output()
            .is_ok_and(|o| o.status.success());
        assert!(
            found,
            "`nft` is not installed (scripts/test installs nftables)"
        );
    }
    netns(test, false, Some(percent))
}

/// [`in_netns`] in a namespace with nothing but `lo`, and
/// `ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST` (`scripts/netns-run --lo-only`): the nodes must
/// pick the loopback carrier (Cyclone DDS) by themselves.
/// `module`: a Python module the test also needs.
fn in_netns_lo_only(test: &str, module: Option<&str>) -> bool {
    if std::env::var("COPLAN_NETNS").is_err() {
        if let Some(m) = module {
            require_python_module(m);
        }
        require_libddsc();
    }
    netns(test, true, None)
}

/// Cyclone DDS 0.10's library, which the loopback carrier loads at run time.
fn require_libddsc() {
    if let Err(e) = coplan_ros::cyclone::available() {
        panic!("{e} (scripts/test installs it)");
    }
}

fn netns(test: &str, lo_only: bool, drop: Option<u8>) -> bool {
    if std::env::var("COPLAN_NETNS").as_deref() == Ok("1") {
        return true;
    }
    require_netns();
    let exe = std::env::current_exe().expect("test binary path");
    // This file is a module of the one test binary (`tests/it.rs`): the test's full name has
    // the module's path, less the crate's name.
    let module = module_path!().split_once("::").map_or("", |(_, m)| m);
    let full = format!("{module}::{test}");
    let test = full.as_str();
    let first = run_in_netns(exe.as_path(), test, lo_only, drop);
    let Err(text) = first else { return false };
    // COPLAN_NETNS_RERUN=0: no rerun, for measuring how often a test fails. A test on a lossy
    // link is rerun like the others: the one way it has failed in CI (stop 45) was the known
    // discovery fault below, which also strikes with no loss; a repair that fails twice in a
    // row still fails the test, and a rerun is always said (docs/ros2.md, "Known faults").
    if std::env::var("COPLAN_NETNS_RERUN").as_deref() == Ok("0") {
        panic!("{test} inside a private network namespace failed {text}");
    }
    // One rerun, said loudly: under CPU starvation RustDDS 0.11 sometimes never repairs a lost
    // discovery sample, and a whole topic stays unmatched for the run (docs/ros2.md, "Known
    // faults"). A test that fails twice fails; `scripts/test` counts the reruns.
    let said = format!(
        "coplan-netns-rerun: {test} failed once; ran it again. Its first output:\n{text}\n"
    );
    eprint!("{said}");
    // libtest drops a passing test's stderr: the rerun is written where scripts/test reads it.
    if let Some(log) = std::env::var_os("COPLAN_RERUN_LOG") {
        use std::io::Write;
        let mut f = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(log)
            .expect("the rerun log opens");
        f.write_all(said.as_bytes())
            .expect("the rerun log is written");
    }
    if let Err(again) = run_in_netns(exe.as_path(), test, lo_only, drop) {
        panic!("{test} inside a private network namespace failed twice:\n{again}");
    }
    false
}

/// Runs `exe`'s `test` inside a fresh namespace: its output when it failed or did not run.
fn run_in_netns(
    exe: &std::path::Path,
    test: &str,
    lo_only: bool,
    drop: Option<u8>,
) -> Result<(), String> {
    let mut cmd = Command::new(root().join("scripts/netns-run"));
    if lo_only {
        cmd.arg("--lo-only");
    }
    if let Some(p) = drop {
        cmd.env("COPLAN_NETNS_DROP", p.to_string());
    }
    let out = cmd
        .arg(exe)
        .args([
            test,
            "--exact",
            "--include-ignored",
            "--nocapture",
            "--test-threads=1",
        ])
        .env("COPLAN_BIN", env!("CARGO_BIN_EXE_coplan"))
        .output()
        .expect("scripts/netns-run starts");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    if !out.status.success() {
        return Err(format!("({}):\n{text}", out.status));
    }
    if !text.contains("1 passed") {
        return Err(format!("(it did not run inside the namespace):\n{text}"));
    }
    Ok(())
}

/// [`in_netns`] for a test that also needs a Python module (checked outside the namespace, so
/// a missing one fails in one line before anything starts).
fn in_netns_with(test: &str, module: &str) -> bool {
    if std::env::var("COPLAN_NETNS").is_err() {
        require_python_module(module);
    }
    in_netns(test)
}

/// The DDS tests are ignored in a plain `cargo test`: they need `ip`, `unshare` and the right
/// to make a network namespace; `scripts/test` installs the tools and runs them.
/// This fails in one line, before anything starts, when a private network namespace cannot be made.
fn require_netns() {
    for tool in ["ip", "unshare"] {
        let found = Command::new("sh")
            .args(["-c", &format!("command -v {tool}")])
            .output()
            .is_ok_and(|o| o.status.success());
        assert!(
            found,
            "`{tool}` is not installed (scripts/test installs iproute2 and util-linux)"
        );
    }
    let flag = if is_root() { "-n" } else { "-rn" };
    let ok = Command::new("unshare")
        .args([flag, "true"])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    assert!(
        ok,
        "`unshare {flag} true` fails: run as root or enable user namespaces"
    );
}

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| o.stdout.starts_with(b"0\n"))
}

/// The Python that has the cyclonedds package: `$COPLAN_PYTHON` (scripts/test points it at its
/// cached virtual environment), else `python3`.
fn python() -> String {
    std::env::var("COPLAN_PYTHON").unwrap_or_else(|_| "python3".to_owned())
}

/// Fails in one line when `python` cannot import `module`.
fn require_python_module(module: &str) {
    let py = python();
    let ok = Command::new(&py)
        .args(["-c", &format!("import {module}")])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    assert!(
        ok,
        "`{py}` cannot import {module} (scripts/test installs it into ~/.cache/coplan/venv)"
    );
}

/// A node process, killed when dropped; its standard error is shown when the test fails.
struct Node(Child, PathBuf);

impl Drop for Node {
    fn drop(&mut self) {
        if std::thread::panicking() {
            thread_dump(&mut self.0, &self.1);
        }
        let _ = self.0.kill();
        let _ = self.0.wait();
        if std::thread::panicking() {
            let log = std::fs::read_to_string(&self.1).unwrap_or_default();
            let tail: Vec<&str> = log.lines().rev().take(40).collect();
            eprintln!("--- {} (last lines) ---", self.1.display());
            for l in tail.iter().rev() {
                eprintln!("{l}");
            }
        }
    }
}

/// When a test fails with a node still running, the node's threads' top frames (gdb, where it
/// is installed and may attach), so a node whose RustDDS threads are stuck shows where: the
/// flaky mode-2 failure had a planner whose traffic was dead both ways (docs/ros2.md).
fn thread_dump(child: &mut Child, log: &std::path::Path) {
    if !matches!(child.try_wait(), Ok(None)) {
        return;
    }
    let pid = child.id().to_string();
    let out = Command::new("gdb")
        .args(["-p", &pid, "-batch", "-nx", "-ex", "thread apply all bt 12"])
        .stdin(Stdio::null())
        .output();
    let Ok(out) = out else {
        eprintln!("--- {} threads: gdb not available ---", log.display());
        return;
    };
    eprintln!(
        "--- {} threads (gdb; timer threads left out) ---",
        log.display()
    );
    let text = String::from_utf8_lossy(&out.stdout);
    for block in text.split("\nThread ").skip(1) {
        // mio's timer threads (dozens, all parked) say nothing about a stuck node.
        if block.contains("spawn_wakeup_thread") {
            continue;
        }
        let mut lines = block.lines();
        eprintln!("Thread {}", lines.next().unwrap_or(""));
        for l in lines.filter(|l| l.starts_with('#')) {
            // "#k 0x… in function (args…) at file": the function's name only.
            let f = l.split(" in ").nth(1).unwrap_or(l);
            eprintln!("  {}", f.split(" (").next().unwrap_or(f));
        }
    }
}

fn spawn(name: &'static str, args: &[&str]) -> Node {
    let log = std::env::temp_dir().join(format!("coplan-ros-test-{name}.log"));
    // RustDDS's warnings (a reader that never acknowledges, an ACKNACK for samples no longer
    // held) go to the log, whose last lines a failed test prints.
    let rust_log = std::env::var("RUST_LOG").unwrap_or_else(|_| "rustdds=warn".to_string());
    let child = Command::new(env!("CARGO_BIN_EXE_coplan"))
        .args(args)
        .env("RUST_LOG", rust_log)
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(&log).expect("log file"))
        .spawn()
        .expect("coplan starts");
    Node(child, log)
}

/// Starts `python ARGS` (the venv's, with the repository's Python package, offscreen GL) on
/// domain `d`, its output to a log as `spawn`'s.
fn spawn_python(name: &'static str, d: &str, args: &[&str]) -> Node {
    let log = std::env::temp_dir().join(format!("coplan-ros-test-{name}.log"));
    let child = Command::new(python())
        .args(args)
        .env("ROS_DOMAIN_ID", d)
        .env("PYTHONPATH", root().join("python"))
        .env("MUJOCO_GL", "egl")
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(&log).expect("log file"))
        .spawn()
        .expect("python starts");
    Node(child, log)
}

fn path(p: &str) -> String {
    root().join(p).display().to_string()
}

fn config(domain: u16) -> RosConfig {
    let mut c = RosConfig::default();
    c.set_domain(domain).expect("test domain");
    c
}

fn events(sub: &coplan_ros::transport::Sub<StringMsg>, into: &mut Vec<Value>) {
    for m in sub.drain() {
        into.push(serde_json::from_str(&m.data).expect("status is JSON"));
    }
}

/// Records the questions an offline session asks and the scripted answers, so the test can
/// answer the same questions over ROS and check the plan is the one the library makes.
struct Recording<'s> {
    inner: ScriptedHuman<'s>,
    turns: Vec<(String, String)>,
}

impl ImmediateHuman for Recording<'_> {
    fn answer(&mut self, q: &Question) -> Result<String, HumanError> {
        let a = self.inner.answer(q)?;
        self.turns.push((q.text.clone(), a.clone()));
        Ok(a)
    }
}

const INSTRUCTION: &str = "Get the medicine from the box and deliver it to the person";

/// A leg's waypoints.
type Waypoints = Vec<[f64; 2]>;

/// The oracle for the paper's first mission: the same session in process, with the scripted
/// truth. Returns the questions with their answers, in order, and each leg's waypoints.
fn first_mission_oracle() -> (Vec<(String, String)>, Vec<Waypoints>) {
    let scene_path = path("examples/scenes/paper-arena.json");
    let scene = Scene::from_json(&std::fs::read_to_string(&scene_path).unwrap()).unwrap();
    let truth: Truth = serde_json::from_str(
        &std::fs::read_to_string(path("examples/truth/paper-arena-answers.json")).unwrap(),
    )
    .unwrap();
    let mut rec = Recording {
        inner: ScriptedHuman::new(truth, &scene),
        turns: Vec::new(),
    };
    let expected = run_session(
        &scene,
        INSTRUCTION,
        &mut Offline::new(),
        &mut rec,
        &mut NoRecord,
        Config::default(),
        KnowledgeBase::default(),
    )
    .unwrap();
    assert!(expected.complete());
    assert!(
        !rec.turns.is_empty(),
        "the paper's first command asks questions"
    );
    let legs = expected
        .legs
        .iter()
        .map(|l| l.path.as_ref().unwrap().waypoints.clone())
        .collect();
    (rec.turns, legs)
}

#[test]
#[ignore = "needs ip, unshare and root or user namespaces (private network namespace): run scripts/test"]
fn mode1_mission_over_ros_matches_the_library_and_is_flown() {
    if !in_netns("mode1_mission_over_ros_matches_the_library_and_is_flown") {
        return;
    }
    let scene_path = path("examples/scenes/paper-arena.json");
    let (turns, want) = first_mission_oracle();
    let d = "21";
    let _sim = spawn(
        "sim1",
        &[
            "ros",
            "sim",
            "--layout",
            &path("examples/layouts/paper-arena.json"),
            "--human",
            "still",
            "--domain",
            d,
        ],
    );
    let _planner = spawn(
        "planner1",
        &["ros", "planner", "--scene", &scene_path, "--domain", d],
    );

    let mut ros = Ros::new(&config(21), "operator").unwrap();
    let questions = ros.subscription::<StringMsg>(TopicKey::Question).unwrap();
    let status = ros.subscription::<StringMsg>(TopicKey::Status).unwrap();
    let plan = ros.subscription::<Path>(TopicKey::Plan).unwrap();
    let robot = ros
        .subscription::<PoseStamped>(TopicKey::RobotPose)
        .unwrap();
    let instr = ros.publisher::<StringMsg>(TopicKey::Instruction).unwrap();
    let answers = ros.publisher::<StringMsg>(TopicKey::Answer).unwrap();

    let start = Instant::now();
    let mut log: Vec<Value> = Vec::new();
    // The instruction topic is volatile: repeat it until the planner says a session started.
    let mut last_sent = Instant::now() - Duration::from_secs(10);
    while !log.iter().any(|e| e["event"] == "session") {
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "planner never started a session: {log:?}"
        );
        if last_sent.elapsed() > Duration::from_millis(500) {
            instr
                .publish(StringMsg {
                    data: INSTRUCTION.into(),
                })
                .unwrap();
            last_sent = Instant::now();
        }
        std::thread::sleep(Duration::from_millis(20));
        events(&status, &mut log);
    }
    let mut asked = Vec::new();
    let mut legs: Vec<Path> = Vec::new();
    let mut last_robot = None;
    while !log.iter().any(|e| e["event"] == "mission_complete") {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "mission not complete: {log:?}"
        );
        for q in questions.drain() {
            let a = turns
                .iter()
                .find(|(t, _)| *t == q.data)
                .map(|(_, a)| a.clone())
                .unwrap_or_else(|| {
                    panic!(
                        "the planner asked a question the library did not: {}",
                        q.data
                    )
                });
            asked.push(q.data);
            answers.publish(StringMsg { data: a }).unwrap();
        }
        legs.extend(plan.drain());
        if let Some(p) = robot.drain().pop() {
            last_robot = Some(p);
        }
        events(&status, &mut log);
        assert!(
            !log.iter()
                .any(|e| e["event"] == "error" || e["event"] == "no_safe_path"),
            "{log:?}"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let expected_q: Vec<String> = turns.iter().map(|(q, _)| q.clone()).collect();
    assert_eq!(asked, expected_q, "same questions, same order");
    // The plan: one nav_msgs/Path per leg, the library's waypoints, in the map frame.
    let got: Vec<Vec<[f64; 2]>> = legs.iter().map(Path::points).collect();
    assert_eq!(got, want);
    assert!(legs
        .iter()
        .all(|l| l.header.frame_id == "map" && l.poses.iter().all(|p| p.header.frame_id == "map")));
    let reached = log.iter().filter(|e| e["event"] == "leg_reached").count();
    assert_eq!(reached, want.len(), "{log:?}");
    // The simulated robot really flew there: it ends at the last leg's end.
    let end = *want.last().unwrap().last().unwrap();
    let at = last_robot.expect("robot poses arrived").xy();
    assert!(
        ((at[0] - end[0]).powi(2) + (at[1] - end[1]).powi(2)).sqrt() < 0.3,
        "{at:?} vs {end:?}"
    );
}

#[test]
#[ignore = "needs ip, unshare and root or user namespaces (private network namespace): run scripts/test"]
fn mode2_episode_over_ros_completes_with_watchdog_hold_and_resume() {
    if !in_netns("mode2_episode_over_ros_completes_with_watchdog_hold_and_resume") {
        return;
    }
    let layout = path("examples/layouts/paper-arena.json");
    let d = "22";
    // The observer keeps a deep history so it counts every goal and belief message even when
    // the test thread is descheduled for a few periods (the nodes keep their own QoS).
    let mut observer = config(22);
    observer
        .apply_file(
            r#"{"topics": {"goal": {"depth": 1000}, "intent": {"depth": 1000}, "robot_pose": {"depth": 1000}}}"#,
            "observer",
        )
        .unwrap();
    let mut ros = Ros::new(&observer, "observer").unwrap();
    let goals = ros.subscription::<PoseStamped>(TopicKey::Goal).unwrap();
    let robot = ros
        .subscription::<PoseStamped>(TopicKey::RobotPose)
        .unwrap();
    let status = ros.subscription::<StringMsg>(TopicKey::Status).unwrap();
    let sim_status = ros.subscription::<StringMsg>(TopicKey::SimStatus).unwrap();
    let intent = ros.subscription::<StringMsg>(TopicKey::Intent).unwrap();
    let record = std::env::temp_dir().join("coplan-ros-test-planner2.mcap");
    let mut planner = spawn(
        "planner2",
        &[
            "ros",
            "planner",
            "--layout",
            &layout,
            "--domain",
            d,
            "--record",
            record.to_str().unwrap(),
        ],
    );
    // Let the planner's endpoints be discovered before the episode clock starts.
    std::thread::sleep(Duration::from_secs(3));
    // The tracker drops out for 1.5 s from t = 4 s of the episode.
    let _sim = spawn(
        "sim2",
        &[
            "ros",
            "sim",
            "--layout",
            &layout,
            "--human",
            "rational-a",
            "--seed",
            "3",
            "--exit-when-done",
            "--human-pose-outage",
            "4,1.5",
            "--domain",
            d,
        ],
    );
    let start = Instant::now();
    let (mut log, mut sim_log) = (Vec::new(), Vec::new());
    let mut goal_times: Vec<(Instant, PoseStamped)> = Vec::new();
    let mut robot_track: Vec<(Instant, [f64; 2])> = Vec::new();
    let mut intents = 0usize;
    while !sim_log.iter().any(|e: &Value| e["event"] == "finished") {
        assert!(
            start.elapsed() < Duration::from_secs(90),
            "episode did not finish: {sim_log:?} {log:?}"
        );
        let now = Instant::now();
        goal_times.extend(goals.drain().into_iter().map(|g| (now, g)));
        robot_track.extend(robot.drain().into_iter().map(|p| (now, p.xy())));
        intents += intent.drain().len();
        events(&status, &mut log);
        events(&sim_status, &mut sim_log);
        std::thread::sleep(Duration::from_millis(5));
    }
    let fin = sim_log.iter().find(|e| e["event"] == "finished").unwrap();
    assert_eq!(fin["timed_out"], false, "{fin}");
    assert_eq!(fin["completions"].as_array().unwrap().len(), 3, "{fin}");
    assert!(
        fin["robot_distance"].as_f64().unwrap() > 1.0,
        "the robot took part: {fin}"
    );
    // Goals at the pose rate: over the episode, ≥ 80 Hz on average (100 Hz nominal).
    let span = goal_times.last().unwrap().0 - goal_times.first().unwrap().0;
    let rate = goal_times.len() as f64 / span.as_secs_f64();
    eprintln!(
        "goal rate {rate:.1} Hz over {:.1} s, {intents} intent messages",
        span.as_secs_f64()
    );
    assert!(rate > 80.0, "goal rate {rate:.1} Hz");
    assert!(
        intents as f64 > 0.8 * goal_times.len() as f64 - 200.0,
        "intent messages: {intents}"
    );

    // Watchdog: it held during the outage and resumed after it.
    let hold = log
        .iter()
        .find(|e| e["event"] == "hold")
        .unwrap_or_else(|| panic!("no hold: {log:?}"));
    let at = hold["at"].as_array().unwrap();
    let hold_at = [at[0].as_f64().unwrap(), at[1].as_f64().unwrap()];
    let resumed = log.iter().position(|e| e["event"] == "resume");
    assert!(resumed.is_some(), "no resume: {log:?}");
    assert!(log.iter().position(|e| e["event"] == "hold") < resumed);
    // While holding, every goal is the hold point.
    let held: Vec<&PoseStamped> = goal_times
        .iter()
        .map(|(_, g)| g)
        .filter(|g| g.xy() == hold_at)
        .collect();
    assert!(
        held.len() > 50,
        "the hold goal streamed at 100 Hz: {}",
        held.len()
    );
    // The robot stays near the hold point while held: no more than its braking distance away
    // (1 m/s, 1 m/s²: 0.5 m).
    let first_hold = goal_times
        .iter()
        .position(|(_, g)| g.xy() == hold_at)
        .unwrap();
    let last_hold = goal_times
        .iter()
        .rposition(|(_, g)| g.xy() == hold_at)
        .unwrap();
    let (t0, t1) = (goal_times[first_hold].0, goal_times[last_hold].0);
    let during: Vec<[f64; 2]> = robot_track
        .iter()
        .filter(|(t, _)| *t >= t0 && *t <= t1)
        .map(|(_, p)| *p)
        .collect();
    assert!(!during.is_empty());
    for p in &during {
        let d = ((p[0] - hold_at[0]).powi(2) + (p[1] - hold_at[1]).powi(2)).sqrt();
        assert!(
            d < 0.6,
            "robot {p:?} strayed {d:.2} m from the hold point {hold_at:?}"
        );
    }
    // And goals other than the hold point come after it: the robot resumed.
    assert!(goal_times[last_hold + 1..]
        .iter()
        .any(|(_, g)| g.xy() != hold_at));

    // The planner's recording, finished on SIGTERM: what it received and published, as MCAP.
    let pid = planner.0.id().to_string();
    assert!(Command::new("kill")
        .args(["-TERM", &pid])
        .status()
        .unwrap()
        .success());
    let deadline = Instant::now() + Duration::from_secs(10);
    while planner.0.try_wait().unwrap().is_none() {
        assert!(
            Instant::now() < deadline,
            "the planner did not stop on SIGTERM"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let bytes = std::fs::read(&record).unwrap();
    let mut counts: std::collections::BTreeMap<String, (String, usize)> = Default::default();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().unwrap().name.clone();
        counts
            .entry(m.channel.topic.clone())
            .or_insert((schema, 0))
            .1 += 1;
    }
    for (topic, schema) in [
        ("/coplan/goal", "geometry_msgs/msg/PoseStamped"),
        ("/coplan/human_pose", "geometry_msgs/msg/PoseStamped"),
        ("/coplan/robot_pose", "geometry_msgs/msg/PoseStamped"),
        ("/coplan/intent", "std_msgs/msg/String"),
        ("/coplan/status", "std_msgs/msg/String"),
        ("/coplan/task_status", "std_msgs/msg/String"),
    ] {
        let (s, n) = counts
            .get(topic)
            .unwrap_or_else(|| panic!("no {topic} in the recording: {counts:?}"));
        assert_eq!(s, schema);
        assert!(*n > 0);
    }
    // It published at least every goal the observer saw.
    assert!(
        counts["/coplan/goal"].1 >= goal_times.len(),
        "{} recorded goals, {} seen",
        counts["/coplan/goal"].1,
        goal_times.len()
    );
    std::fs::remove_file(&record).ok();
}

/// Reads a recording with the official Python readers, linearly (a killed recorder's file has
/// no summary or footer), decoding every payload with `mcap_ros2`: per topic the sequence
/// numbers read, the newest log time, and the error that ended the read, if any.
const READ_KILLED_MCAP: &str = r#"
import json, sys
from mcap.reader import NonSeekingReader
from mcap_ros2.decoder import DecoderFactory
seqs, last, err = {}, 0, None
with open(sys.argv[1], "rb") as f:
    try:
        reader = NonSeekingReader(f, decoder_factories=[DecoderFactory()])
        for _, channel, message, decoded in reader.iter_decoded_messages(log_time_order=False):
            seqs.setdefault(channel.topic, []).append(message.sequence)
            last = max(last, message.log_time)
    except Exception as e:
        err = type(e).__name__
print(json.dumps({"seqs": seqs, "last": last, "error": err}))
"#;

/// Issue 32 (5): a planner SIGKILLed while it records leaves an MCAP file whose messages, all
/// but those of its last second (`coplan_record::FLUSH_INTERVAL`), the official reader decodes.
#[test]
#[ignore = "needs ip, unshare, root or user namespaces and the mcap + mcap-ros2-support Python packages: run scripts/test"]
fn a_killed_planners_recording_decodes_but_for_its_last_second() {
    if !in_netns_with(
        "a_killed_planners_recording_decodes_but_for_its_last_second",
        "mcap_ros2.decoder",
    ) {
        return;
    }
    let layout = path("examples/layouts/paper-arena.json");
    let d = "23";
    let record = std::env::temp_dir().join("coplan-ros-test-killed.mcap");
    let args = [
        "ros", "planner", "--layout", &layout, "--domain", d, "--record",
    ];
    let mut planner = spawn(
        "planner-killed",
        &[&args[..], &[record.to_str().unwrap()]].concat(),
    );
    std::thread::sleep(Duration::from_secs(3));
    let sim_args = [
        "ros",
        "sim",
        "--layout",
        &layout,
        "--human",
        "rational-a",
        "--domain",
        d,
    ];
    let _sim = spawn("sim-killed", &sim_args);
    std::thread::sleep(Duration::from_secs(6));
    let killed_ns = coplan_record::now_ns();
    planner.0.kill().unwrap();
    planner.0.wait().unwrap();
    let out = Command::new(python())
        .args(["-c", READ_KILLED_MCAP, record.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let read: Value = serde_json::from_slice(&out.stdout).unwrap();
    eprintln!(
        "killed recording: error {}, last {}",
        read["error"], read["last"]
    );
    for topic in ["/coplan/human_pose", "/coplan/goal"] {
        let seqs: Vec<u64> = read["seqs"][topic]
            .as_array()
            .unwrap_or_else(|| panic!("no {topic} decoded: {read}"))
            .iter()
            .map(|v| v.as_u64().unwrap())
            .collect();
        // Every message from the first on, none missing, at the pose rate (100 Hz) for seconds.
        assert_eq!(seqs, (0..seqs.len() as u64).collect::<Vec<_>>(), "{topic}");
        assert!(seqs.len() > 200, "{topic}: {} decoded", seqs.len());
    }
    // Lost: at most the last interval (1 s), with half a second for the node's last cycle.
    let last = read["last"].as_u64().unwrap();
    assert!(
        last + 1_500_000_000 >= killed_ns,
        "the newest decoded message is {:.2} s before the kill",
        (killed_ns - last) as f64 * 1e-9
    );
    std::fs::remove_file(&record).ok();
}

#[test]
#[ignore = "needs ip, unshare and root or user namespaces (private network namespace): run scripts/test"]
fn floods_of_poses_and_of_bad_poses_keep_the_planner_bounded() {
    if !in_netns("floods_of_poses_and_of_bad_poses_keep_the_planner_bounded") {
        return;
    }
    let layout = path("examples/layouts/paper-arena.json");
    let mut observer = config(25);
    observer
        .apply_file(
            // The flood's poses best-effort, as a tracker's sensor-data publisher would send
            // them: the planner's reader takes either kind.
            r#"{"topics": {"goal": {"depth": 10000}, "status": {"depth": 100},
                "human_pose": {"reliability": "best-effort"}, "robot_pose": {"reliability": "best-effort"}}}"#,
            "observer",
        )
        .unwrap();
    let mut ros = Ros::new(&observer, "flooder").unwrap();
    let goals = ros.subscription::<PoseStamped>(TopicKey::Goal).unwrap();
    let status = ros.subscription::<StringMsg>(TopicKey::Status).unwrap();
    let human = ros.publisher::<PoseStamped>(TopicKey::HumanPose).unwrap();
    let robot = ros.publisher::<PoseStamped>(TopicKey::RobotPose).unwrap();
    let _planner = spawn(
        "planner-flood",
        &["ros", "planner", "--layout", &layout, "--domain", "25"],
    );
    let stamp = |k: u64| coplan_ros::msg::Time {
        sec: (k / 10_000) as i32,
        nanosec: ((k % 10_000) * 100_000) as u32,
    };
    let pose = |xy: [f64; 2], k: u64| PoseStamped::at(xy, 0.0, 0.0, "map", stamp(k));
    // Until the planner answers: the robot and the human at 100 Hz.
    let start = Instant::now();
    let mut k = 0u64;
    while goals.drain().is_empty() {
        assert!(start.elapsed() < Duration::from_secs(30), "no goal at all");
        robot.publish(pose([1.0, 1.0], k)).unwrap();
        human.publish(pose([10.0, 2.0], k)).unwrap();
        k += 100;
        std::thread::sleep(Duration::from_millis(10));
    }
    // The flood: 10 000 human poses at about 10 kHz (the robot's at 100 Hz go on).
    let mut received: Vec<PoseStamped> = Vec::new();
    let flood_start = Instant::now();
    let mut last_sent = k;
    for i in 0..10_000u64 {
        if i % 100 == 0 {
            let _ = robot.publish(pose([1.0, 1.0], k));
            received.extend(goals.drain());
        }
        // On a loaded host RustDDS's event loop may fall behind a 10 kHz writer, whose write
        // then times out: the flood goes on, and the last pose sent is the one to answer.
        if human
            .publish(pose([10.0, 2.0 + 1e-5 * i as f64], k))
            .is_ok()
        {
            last_sent = k;
        }
        k += 1;
        std::thread::sleep(Duration::from_micros(100));
    }
    let flood = flood_start.elapsed().as_secs_f64();
    let last_stamp = stamp(last_sent);
    std::thread::sleep(Duration::from_millis(300));
    received.extend(goals.drain());
    // At most twice the control rate, however fast poses come (plus slack for the edges).
    let bound = 200.0 * (flood + 0.3) + 20.0;
    assert!(
        (received.len() as f64) < bound,
        "{} goals in {flood:.2} s (bound {bound:.0})",
        received.len()
    );
    assert!(
        received.len() as f64 > 50.0 * flood,
        "goals went on during the flood: {} in {flood:.2} s",
        received.len()
    );
    // The newest pose is the one answered: the last goal carries the last pose's stamp.
    assert_eq!(received.last().unwrap().header.stamp, last_stamp);

    // 50 non-finite poses: one error event (rate-limited), not 50.
    let mut bad = pose([0.0, 0.0], k);
    bad.pose.position.x = f64::NAN;
    for _ in 0..50 {
        human.publish(bad.clone()).unwrap();
        std::thread::sleep(Duration::from_millis(2));
    }
    std::thread::sleep(Duration::from_millis(500));
    let mut log = Vec::new();
    events(&status, &mut log);
    let errors = log.iter().filter(|e| e["event"] == "error").count();
    assert!((1..=2).contains(&errors), "{errors} error events: {log:?}");
}

#[test]
#[ignore = "needs ip, unshare and root or user namespaces (private network namespace): run scripts/test"]
fn cyclone_dds_peer_in_python_receives_our_path_and_we_receive_its_pose() {
    if !in_netns_with(
        "cyclone_dds_peer_in_python_receives_our_path_and_we_receive_its_pose",
        "cyclonedds",
    ) {
        return;
    }
    cyclone_peer(
        "23",
        "<General><Interfaces><NetworkInterface name=\"coplan0\"/></Interfaces></General>",
    );
}

/// The same with only `lo`: the planner on its loopback carrier, the Python peer configured the
/// way rmw_cyclonedds configures LOCALHOST.
#[test]
#[ignore = "needs ip, unshare, root or user namespaces, the cyclonedds Python package and Cyclone DDS 0.10 (libddsc0debian): run scripts/test"]
fn on_loopback_only_the_cyclone_peer_receives_our_path_and_we_receive_its_pose() {
    if !in_netns_lo_only(
        "on_loopback_only_the_cyclone_peer_receives_our_path_and_we_receive_its_pose",
        Some("cyclonedds"),
    ) {
        return;
    }
    cyclone_peer("29", &coplan_ros::cyclone::localhost_config(true));
}

/// Issue 32 (1): Cyclone DDS drops a sample whose serialized data does not fill whole 4-byte
/// words when another submessage follows it in the datagram (RTPS requires the padding; Fast
/// DDS accepts it without). Our node on the Cyclone carrier sends bursts of strings of every
/// length mod 4 to a Cyclone receiver (Cyclone's Python binding, configured as rmw_cyclonedds
/// does LOCALHOST): every sample arrives.
#[test]
#[ignore = "needs ip, unshare, root or user namespaces, the cyclonedds Python package and Cyclone DDS 0.10 (libddsc0debian): run scripts/test"]
fn on_loopback_only_a_cyclone_receiver_gets_samples_of_every_length_in_bursts() {
    if !in_netns_lo_only(
        "on_loopback_only_a_cyclone_receiver_gets_samples_of_every_length_in_bursts",
        Some("cyclonedds"),
    ) {
        return;
    }
    use std::io::BufRead;
    const BURSTS: usize = 10;
    const PER_BURST: usize = 12;
    let n = BURSTS * PER_BURST;
    let script = root().join("crates/ros/tests/cyclone_burst.py");
    let mut rx = Command::new(python())
        .arg(&script)
        .args([
            "--domain",
            "37",
            "--expect",
            &n.to_string(),
            "--timeout",
            "40",
        ])
        .env(
            "CYCLONEDDS_URI",
            coplan_ros::cyclone::localhost_config(true),
        )
        .stdout(Stdio::piped())
        .spawn()
        .expect("python3 runs");
    let mut ros = Ros::new(&config(37), "burst").unwrap();
    let status = ros.publisher::<StringMsg>(TopicKey::Status).unwrap();
    ros.join_graph().unwrap();
    let mut lines = std::io::BufReader::new(rx.stdout.take().unwrap()).lines();
    assert_eq!(lines.next().unwrap().unwrap(), "matched");
    // Past the receiver's discovery of our writer's reliability state.
    std::thread::sleep(Duration::from_millis(500));
    for b in 0..BURSTS {
        for k in 0..PER_BURST {
            let i = b * PER_BURST + k;
            // "0007:" then 0..=11 fillers: payloads of every length mod 4, back to back.
            let data = format!("{i:04}:{}", "x".repeat(k));
            status.publish(StringMsg { data }).unwrap();
        }
        std::thread::sleep(Duration::from_millis(300));
    }
    let report: Value = serde_json::from_str(&lines.next().unwrap().unwrap()).unwrap();
    let _ = rx.wait();
    assert_eq!(report["missing"], serde_json::json!([]), "{report}");
    assert_eq!(report["received"].as_u64(), Some(n as u64));
}

/// `crates/ros/tests/cyclone_peer.py` against a planner on domain `d`, the peer configured
/// by `cyclone_uri`.
fn cyclone_peer(d: &str, cyclone_uri: &str) {
    let script = root().join("crates/ros/tests/cyclone_peer.py");
    let _planner = spawn(
        "planner3",
        &[
            "ros",
            "planner",
            "--scene",
            &path("examples/scenes/paper-arena.json"),
            "--domain",
            d,
        ],
    );
    let out = Command::new(python())
        .arg(&script)
        .args(["--domain", d, "--timeout", "60"])
        .env("CYCLONEDDS_URI", cyclone_uri)
        .output()
        .expect("python3 runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "the Cyclone DDS peer failed :\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_str(stdout.lines().last().unwrap()).unwrap();
    // The path starts where the Python peer said the robot is: our node decoded its
    // PoseStamped, and the Python peer decoded our nav_msgs/Path.
    let first = v["first_pose"].as_array().unwrap();
    let sent = v["sent_pose"].as_array().unwrap();
    for k in 0..2 {
        assert!(
            (first[k].as_f64().unwrap() - sent[k].as_f64().unwrap()).abs() < 1e-9,
            "{v}"
        );
    }
    assert!(v["poses"].as_u64().unwrap() >= 2, "{v}");
    assert_eq!(v["frame_id"], "map");
    assert_eq!(v["type_ok"], true);
}

#[test]
#[ignore = "needs ip, unshare and root or user namespaces (private network namespace): run scripts/test"]
fn mode2_question_over_ros_is_answered_and_moves_the_belief() {
    if !in_netns("mode2_question_over_ros_is_answered_and_moves_the_belief") {
        return;
    }
    // Three tasks around a human standing still: ambiguous, and the robot's best task depends
    // on the human's, so a free question pays.
    let layout = root().join("crates/ros/tests/three-tasks.json");
    let d = "27";
    let _planner = spawn(
        "planner7",
        &[
            "ros",
            "planner",
            "--layout",
            layout.to_str().unwrap(),
            "--policy",
            "lookahead",
            "--domain",
            d,
            "--ros-args",
            "-p",
            "ask:=true",
            "-p",
            "question_cost:=0",
            "-p",
            "response_delay:=0",
            "-p",
            "ask_min_dwell:=0.2",
        ],
    );
    let mut ros = Ros::new(&config(27), "operator").unwrap();
    let questions = ros.subscription::<StringMsg>(TopicKey::Question).unwrap();
    let status = ros.subscription::<StringMsg>(TopicKey::Status).unwrap();
    let intent = ros.subscription::<StringMsg>(TopicKey::Intent).unwrap();
    let robot = ros.publisher::<PoseStamped>(TopicKey::RobotPose).unwrap();
    let human = ros.publisher::<PoseStamped>(TopicKey::HumanPose).unwrap();
    let answer = ros.publisher::<StringMsg>(TopicKey::Answer).unwrap();
    let start = Instant::now();
    let mut log: Vec<Value> = Vec::new();
    let mut asked: Vec<String> = Vec::new();
    let mut answered_at: Option<Instant> = None;
    let mut last_intent: Option<Value> = None;
    loop {
        assert!(
            start.elapsed() < Duration::from_secs(40),
            "no answered question: asked {asked:?}, events {log:?}"
        );
        let stamp = coplan_ros::msg::Time::now();
        robot
            .publish(PoseStamped::at([5.0, 1.0], 1.0, 0.0, "map", stamp))
            .unwrap();
        human
            .publish(PoseStamped::at([5.0, 5.0], 0.0, 0.0, "map", stamp))
            .unwrap();
        asked.extend(questions.drain().into_iter().map(|q| q.data));
        events(&status, &mut log);
        if let Some(m) = intent.drain().pop() {
            last_intent = Some(serde_json::from_str(&m.data).unwrap());
        }
        let read = log.iter().find(|e| e["event"] == "intent_answer");
        if let Some(r) = read {
            assert_eq!(r["reading"], "taking right-box", "{log:?}");
            // The belief follows the answer: its most likely task is the one named.
            if last_intent
                .as_ref()
                .is_some_and(|i| i["human_intent"] == "right-box")
            {
                break;
            }
        } else if !asked.is_empty()
            && answered_at.is_none_or(|t| t.elapsed() > Duration::from_secs(3))
        {
            // Volatile: an answer sent before the planner matched this writer is lost (and
            // then nothing was read, so sending it again cannot count twice).
            answer
                .publish(StringMsg {
                    data: "the right box".into(),
                })
                .unwrap();
            answered_at = Some(Instant::now());
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    assert_eq!(asked.len(), 1, "{asked:?}");
    assert!(
        asked[0].starts_with("Which one are you taking"),
        "{asked:?}"
    );
    let q = log
        .iter()
        .find(|e| e["event"] == "intent_question")
        .unwrap();
    assert!(q["saving"].as_f64().unwrap() > 0.0, "{q}");
}

/// Runs `crates/ros/tests/rclpy_peer.py MODE`; once it says `ready`, starts `then` (the nodes
/// that must discover it late); returns its JSON report.
/// The nodes are returned alive with the report, so that a failed assertion on it prints their
/// logs' last lines (as [`Node`]'s drop does while panicking).
fn rclpy_peer(
    mode: &str,
    extra: &[&str],
    domain: &str,
    then: impl FnOnce() -> Vec<Node>,
) -> (Value, Vec<Node>) {
    use std::io::{BufRead, BufReader};
    let script = root().join("crates/ros/tests/rclpy_peer.py");
    let mut child = Command::new(python())
        .arg(&script)
        .arg(mode)
        .args(extra)
        .env("ROS_DOMAIN_ID", domain)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("python3 runs");
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let first = lines.next().and_then(Result::ok).unwrap_or_default();
    assert_eq!(first, "ready", "the rclpy peer did not start");
    let nodes = then();
    let report = lines.map_while(Result::ok).last().unwrap_or_default();
    let status = child.wait().unwrap();
    let mut err = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
    let v: Value = serde_json::from_str(&report)
        .unwrap_or_else(|e| panic!("no report from the rclpy peer ({e}): {report}\n{err}"));
    assert!(status.success(), "the rclpy peer failed: {v}\n{err}");
    (v, nodes)
}

#[test]
#[ignore = "needs ip, unshare, root or user namespaces and the Jazzy rclpy wheels: run scripts/test"]
fn rclpy_operator_with_default_qos_flies_the_first_mission_and_sees_our_nodes() {
    if !in_netns_with(
        "rclpy_operator_with_default_qos_flies_the_first_mission_and_sees_our_nodes",
        "rclpy",
    ) {
        return;
    }
    rclpy_first_mission("25");
}

/// Issue 34: the MuJoCo world (`python -m coplan_mujoco rosnode`, rclpy on Fast DDS) in place
/// of `coplan ros sim`, the planner on RustDDS, the rclpy operator of the paper's first
/// mission: the quadrotor flies the legs the planner publishes, with its dynamics, until the
/// planner says the mission is complete; the world's report counts every contact.
#[test]
#[ignore = "needs ip, unshare, root or user namespaces, the Jazzy rclpy wheels and mujoco: run scripts/test"]
fn rclpy_operator_flies_the_first_mission_in_the_mujoco_world_node() {
    if !in_netns_with(
        "rclpy_operator_flies_the_first_mission_in_the_mujoco_world_node",
        "mujoco",
    ) {
        return;
    }
    let d = "52";
    let (turns, _) = first_mission_oracle();
    let dir = std::env::temp_dir().join("coplan-ros-mujoco");
    std::fs::create_dir_all(&dir).unwrap();
    let answers = dir.join("answers.json");
    write_answer_table(&turns, &answers);
    let report = dir.join("report.json");
    let _ = std::fs::remove_file(&report);
    let scene = path("examples/scenes/paper-arena.json");
    let truth = path("examples/truth/paper-arena.json");
    let answers = answers.display().to_string();
    let report_arg = report.display().to_string();
    let (v, mut nodes) = rclpy_peer(
        "mission",
        &["--answers", &answers, "--instruction", INSTRUCTION],
        d,
        || {
            vec![
                spawn_python(
                    "mujoco-world",
                    d,
                    &[
                        "-m",
                        "coplan_mujoco",
                        "rosnode",
                        "--scene",
                        &scene,
                        "--truth",
                        &truth,
                        "--exit-when-done",
                        "--duration",
                        "120",
                        "--report",
                        &report_arg,
                    ],
                ),
                spawn(
                    "planner-mujoco",
                    &["ros", "planner", "--scene", &scene, "--domain", d],
                ),
            ]
        },
    );
    let events = v["events"].as_array().unwrap();
    assert!(events.iter().any(|e| e == "mission_complete"), "{v}");
    let expected_q: Vec<Value> = turns.iter().map(|(q, _)| Value::from(q.clone())).collect();
    assert_eq!(v["questions"].as_array().unwrap(), &expected_q, "{v}");
    // The world exits on its own once the drone has settled after mission_complete.
    let (status, r) = world_report(&mut nodes[0], &report, 30);
    assert_eq!(r["contacts"]["count"], 0, "{:#}", r["contacts"]);
    assert_eq!(r["goals_inside_objects"], 0, "{:#}", r["legs"]);
    assert_eq!(r["all_reached"], true, "{:#}", r["legs"]);
    assert_eq!(
        crate::mujoco::leg_targets(&r),
        ["black-box", "person"],
        "{:#}",
        r["legs"]
    );
    assert_eq!(status.code(), Some(0));
}

/// Writes the rclpy operator's answer table, question → answer, as JSON.
fn write_answer_table(turns: &[(String, String)], to: &std::path::Path) {
    let table: serde_json::Map<String, Value> = turns
        .iter()
        .map(|(q, a)| (q.clone(), Value::String(a.clone())))
        .collect();
    std::fs::write(to, Value::Object(table).to_string()).unwrap();
}

/// Waits up to `secs` for the MuJoCo world node to exit on its own, then reads its report.
fn world_report(world: &mut Node, report: &std::path::Path, secs: u64) -> (ExitStatus, Value) {
    let t0 = Instant::now();
    while world.0.try_wait().unwrap().is_none() && t0.elapsed() < Duration::from_secs(secs) {
        std::thread::sleep(Duration::from_millis(100));
    }
    let status = world.0.try_wait().unwrap();
    let log = std::fs::read_to_string(&world.1).unwrap_or_default();
    let status = status.unwrap_or_else(|| panic!("the MuJoCo world did not exit:\n{log}"));
    let text = std::fs::read_to_string(report).unwrap_or_else(|_| panic!("no report:\n{log}"));
    (status, serde_json::from_str(&text).unwrap())
}

/// Issue 34's whole loop over ROS 2 (`python -m coplan_mujoco mission --ros`): the survey and
/// the map as in `mujoco::paper_arena_surveyed_mapped_planned_and_flown_with_ideal_sensors`,
/// then the MuJoCo world as `/coplan/sim`, `coplan ros planner` on the built map and the
/// scripted rclpy operator: the planner asks the operator over ROS, the mission completes, and
/// the world's report has both targets reached without a contact.
#[test]
#[ignore = "needs ip, unshare, root or user namespaces, the Jazzy rclpy wheels and mujoco: run scripts/test"]
fn the_surveyed_paper_arena_mission_flown_over_ros_in_the_mujoco_world() {
    if !in_netns_with(
        "the_surveyed_paper_arena_mission_flown_over_ros_in_the_mujoco_world",
        "mujoco",
    ) {
        return;
    }
    let dir = std::env::temp_dir().join("coplan-ros-mujoco-mission");
    let _ = std::fs::remove_dir_all(&dir);
    let out = dir.display().to_string();
    let (scene, answers) = (
        path("examples/scenes/paper-arena.json"),
        path("examples/truth/paper-arena-answers.json"),
    );
    let run = Command::new(python())
        .args(["-m", "coplan_mujoco", "mission", "--ros", "--coplan"])
        .arg(env!("CARGO_BIN_EXE_coplan"))
        .args(["--scene", &scene, "--answers", &answers, "--out", &out])
        .args(["--width", "320", "--height-px", "240", "--frame-dt", "2"])
        .arg(INSTRUCTION)
        .env("ROS_DOMAIN_ID", "54")
        .env("PYTHONPATH", root().join("python"))
        .env("MUJOCO_GL", "egl")
        .output()
        .unwrap();
    let text = std::fs::read_to_string(dir.join("report.json"))
        .unwrap_or_else(|_| panic!("no report: {}", String::from_utf8_lossy(&run.stderr)));
    let r: Value = serde_json::from_str(&text).unwrap();
    let logs: String = ["world.log", "planner.log"]
        .iter()
        .map(|l| std::fs::read_to_string(dir.join(l)).unwrap_or_default())
        .collect();
    assert!(
        run.status.success(),
        "{}\n{logs}",
        String::from_utf8_lossy(&run.stdout)
    );
    // Asked over ROS exactly as in the scripted dialogue, and flown as test (a) requires.
    assert_eq!(r["ros"]["questions"], r["questions"], "{r:#}");
    crate::mujoco::assert_mission_flown(&r, 0.75);
}

/// Issue 34's test (d): a mode-2 episode in the MuJoCo world node. The human walks the
/// trajectory coplan's own simulator gives its rational-a model on the layout (a mocap capsule
/// that collides), the planner on RustDDS coordinates from the human's poses with a clearance
/// from the human (beyond the paper, `--human-clearance`), and the quadrotor flies its goals.
/// Every task is completed and the drone never touches the human. The layout is the paper
/// arena's with a 0.8 m completion radius: at 0.5 m a 0.24 m drone beside a person standing on
/// a cooperative task's point cannot keep clear of them (docs/mujoco.md).
#[test]
#[ignore = "needs ip, unshare, root or user namespaces, the Jazzy rclpy wheels and mujoco: run scripts/test"]
fn a_mode2_episode_in_the_mujoco_world_node_completes_without_touching_the_human() {
    if !in_netns_with(
        "a_mode2_episode_in_the_mujoco_world_node_completes_without_touching_the_human",
        "mujoco",
    ) {
        return;
    }
    let d = "53";
    let layout = path("examples/mujoco/paper-arena-drone.json");
    let dir = std::env::temp_dir().join("coplan-ros-mujoco-mode2");
    std::fs::create_dir_all(&dir).unwrap();
    let trace = dir.join("trace.csv").display().to_string();
    let report = dir.join("report.json");
    let _ = std::fs::remove_file(&report);
    let out = Command::new(env!("CARGO_BIN_EXE_coplan"))
        .args([
            "sim",
            "--layout",
            &layout,
            "--human",
            "rational-a",
            "--operator",
            "1",
        ])
        .args(["--policy", "proposed", "--trace", &trace])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report_arg = report.display().to_string();
    // The world's /tf, written through Cyclone DDS's binding, read by RustDDS.
    let mut ros = Ros::new(&config(53), "tf_check").unwrap();
    let tf = ros.subscription::<TfMessage>(TopicKey::Tf).unwrap();
    let mut nodes = [
        spawn_python(
            "mujoco-world-mode2",
            d,
            &[
                "-m",
                "coplan_mujoco",
                "rosnode",
                "--layout",
                &layout,
                "--human-trajectory",
                &trace,
                "--accel",
                "2",
                "--exit-when-done",
                "--duration",
                "60",
                "--report",
                &report_arg,
            ],
        ),
        spawn(
            "planner-mujoco-mode2",
            &[
                "ros",
                "planner",
                "--layout",
                &layout,
                "--human-clearance",
                "0.7",
                "--domain",
                d,
            ],
        ),
    ];
    let (t0, mut frames, mut n_tf) = (Instant::now(), BTreeSet::new(), 0);
    while nodes[0].0.try_wait().unwrap().is_none() && t0.elapsed() < Duration::from_secs(90) {
        for m in tf.drain() {
            n_tf += 1;
            for t in &m.transforms {
                frames.insert((t.header.frame_id.clone(), t.child_frame_id.clone()));
            }
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let (_, r) = world_report(&mut nodes[0], &report, 5);
    assert!(n_tf > 100, "{n_tf} /tf messages");
    let want: BTreeSet<(String, String)> = [("map", "base_link"), ("map", "human")]
        .iter()
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .collect();
    assert_eq!(frames, want);
    let h = &r["human"];
    assert_eq!(h["all_done"], true, "{h:#}");
    assert_eq!(h["contacts"], 0, "{h:#}");
    assert_eq!(r["contacts"]["count"], 0, "{:#}", r["contacts"]);
    let done: Vec<&str> = h["completions"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|c| c["task"].as_str())
        .collect();
    assert_eq!(done.len(), 3, "{h:#}");
    assert!(h["min_planar_clearance"].as_f64().unwrap() > 0.25, "{h:#}");
}

/// The first mission over a link that loses one UDP datagram in ten, both ways: RTPS's
/// reliability must repair discovery and every latched and reliable sample. (RustDDS 0.15.1
/// failed this 4 times in 8; 0.11.8 0 in 8: docs/ros2.md.)
#[test]
#[ignore = "needs ip, unshare, nftables, root or user namespaces and the Jazzy rclpy wheels: run scripts/test"]
fn with_a_tenth_of_the_datagrams_lost_an_rclpy_operator_flies_the_first_mission() {
    if !in_lossy_netns(
        "with_a_tenth_of_the_datagrams_lost_an_rclpy_operator_flies_the_first_mission",
        "rclpy",
        10,
    ) {
        return;
    }
    rclpy_first_mission("33");
}

/// The issue's "done means": on a host with only `lo` and
/// `ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`, an rclpy node completes the paper's first
/// mission, sees our nodes by name, and its default-QoS publishers are matched (the nodes
/// choose the Cyclone DDS carrier themselves).
#[test]
#[ignore = "needs ip, unshare, root or user namespaces, the Jazzy rclpy wheels and Cyclone DDS 0.10 (libddsc0debian): run scripts/test"]
fn on_loopback_only_an_rclpy_operator_flies_the_first_mission_and_sees_our_nodes() {
    if !in_netns_lo_only(
        "on_loopback_only_an_rclpy_operator_flies_the_first_mission_and_sees_our_nodes",
        Some("rclpy"),
    ) {
        return;
    }
    assert_eq!(
        std::env::var("ROS_AUTOMATIC_DISCOVERY_RANGE").as_deref(),
        Ok("LOCALHOST")
    );
    rclpy_first_mission("28");
}

/// The paper's first mission from `rclpy_peer.py mission` on domain `d`, checked against the
/// library's session.
fn rclpy_first_mission(d: &str) {
    let (turns, want) = first_mission_oracle();
    let answers = std::env::temp_dir().join("coplan-rclpy-answers.json");
    write_answer_table(&turns, &answers);
    let scene = path("examples/scenes/paper-arena.json");
    let layout = path("examples/layouts/paper-arena.json");
    let answers = answers.display().to_string();
    // The planner starts only after the peer latched its instruction: it must still get it.
    let (v, _nodes) = rclpy_peer(
        "mission",
        &["--answers", &answers, "--instruction", INSTRUCTION],
        d,
        || {
            vec![
                spawn(
                    "sim5",
                    &[
                        "ros", "sim", "--layout", &layout, "--human", "still", "--domain", d,
                    ],
                ),
                spawn(
                    "planner5",
                    &["ros", "planner", "--scene", &scene, "--domain", d],
                ),
            ]
        },
    );
    let expected_q: Vec<Value> = turns.iter().map(|(q, _)| Value::from(q.clone())).collect();
    assert_eq!(v["questions"].as_array().unwrap(), &expected_q, "{v}");
    assert_eq!(v["unexpected"], serde_json::json!([]), "{v}");
    let legs: Vec<Vec<[f64; 2]>> = serde_json::from_value(v["legs"].clone()).unwrap();
    assert_eq!(legs, want, "{v}");
    let events = v["events"].as_array().unwrap();
    assert!(events.iter().any(|e| e == "mission_complete"), "{v}");
    assert!(
        !events
            .iter()
            .any(|e| e == "qos_incompatible" || e == "error"),
        "{v}"
    );
    // Our processes are ROS nodes in the graph, by name.
    let nodes = v["nodes"].as_array().unwrap();
    for n in ["/coplan/planner", "/coplan/sim"] {
        assert!(nodes.iter().any(|x| x == n), "{n} not in the graph: {v}");
    }
    // rclpy's default (volatile) publishers are matched by the planner's inputs.
    for k in ["instruction", "answer", "task_status"] {
        assert!(
            v["matched"][k].as_u64().unwrap() >= 1,
            "{k} not matched: {v}"
        );
    }
    let rosout = v["rosout"].as_array().unwrap();
    assert!(rosout.iter().any(|x| x == "coplan.planner"), "{v}");
    // Every sample carried a real source timestamp.
    let stamps = v["stamps"].as_u64().unwrap();
    assert!(stamps > 0, "{v}");
    assert_eq!(v["stamps_zero"], 0, "{v}");
    assert_eq!(v["stamps_recent"].as_u64().unwrap(), stamps, "{v}");
}

#[test]
#[ignore = "needs ip, unshare, root or user namespaces and the Jazzy rclpy wheels: run scripts/test"]
fn rclpy_node_with_default_qos_watches_a_mode2_episode() {
    if !in_netns_with(
        "rclpy_node_with_default_qos_watches_a_mode2_episode",
        "rclpy",
    ) {
        return;
    }
    rclpy_mode2_episode("26");
}

/// The same with only `lo` and `ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`.
#[test]
#[ignore = "needs ip, unshare, root or user namespaces, the Jazzy rclpy wheels and Cyclone DDS 0.10 (libddsc0debian): run scripts/test"]
fn on_loopback_only_an_rclpy_node_watches_a_mode2_episode() {
    if !in_netns_lo_only(
        "on_loopback_only_an_rclpy_node_watches_a_mode2_episode",
        Some("rclpy"),
    ) {
        return;
    }
    rclpy_mode2_episode("30");
}

/// A mode-2 episode watched by `rclpy_peer.py episode` on domain `d`.
fn rclpy_mode2_episode(d: &str) {
    let layout = path("examples/layouts/paper-arena.json");
    let (v, _nodes) = rclpy_peer("episode", &[], d, || {
        vec![
            spawn(
                "sim6",
                &[
                    "ros",
                    "sim",
                    "--layout",
                    &layout,
                    "--human",
                    "rational-a",
                    "--domain",
                    d,
                    "--exit-when-done",
                    "--use-sim-time",
                ],
            ),
            spawn(
                "planner6",
                &["ros", "planner", "--layout", &layout, "--domain", d],
            ),
        ]
    });
    assert!(
        v["sim_events"]
            .as_array()
            .unwrap()
            .iter()
            .any(|e| e == "completed"),
        "{v}"
    );
    assert!(v["goals"].as_u64().unwrap() > 10, "{v}");
    let nodes = v["nodes"].as_array().unwrap();
    for n in ["/coplan/planner", "/coplan/sim"] {
        assert!(nodes.iter().any(|x| x == n), "{n} not in the graph: {v}");
    }
    assert_eq!(v["stamps_zero"], 0, "{v}");
    // The simulator's odometry and clock, in simulated time (from 0, not the wall clock).
    assert!(v["odom"].as_u64().unwrap() > 100, "{v}");
    assert_eq!(v["odom_frames"], serde_json::json!(["base_link"]), "{v}");
    assert!(v["odom_max_speed"].as_f64().unwrap() > 0.1, "{v}");
    assert!(v["clock"].as_u64().unwrap() > 100, "{v}");
    let (odom_t, clock_t) = (
        v["odom_last_stamp"].as_f64().unwrap(),
        v["clock_last"].as_f64().unwrap(),
    );
    assert!(clock_t > 1.0 && clock_t < 1000.0, "{v}");
    assert!((odom_t - clock_t).abs() < 1.0, "{v}");
    // The typed belief: one value per task of the layout, in id order, each a probability.
    assert!(v["belief"].as_u64().unwrap() > 100, "{v}");
    let layout: coplan_sim::Layout =
        serde_json::from_str(&std::fs::read_to_string(&layout).unwrap()).unwrap();
    let mut ids: Vec<String> = layout.tasks.iter().map(|t| t.id.clone()).collect();
    ids.sort();
    assert_eq!(
        v["belief_labels"],
        serde_json::json!([format!("tasks:{}", ids.join(","))]),
        "{v}"
    );
    assert_eq!(v["belief_sums_ok"], true, "{v}");
    // The typed task status: key-value pairs, the last one with every task done.
    assert!(v["tasks"].as_u64().unwrap() >= 1, "{v}");
    let last = &v["tasks_last"];
    assert!(last["epoch"].is_string() && last["seq"].is_string(), "{v}");
    for id in &ids {
        assert_eq!(last[id.as_str()], "done", "{v}");
    }
}

#[test]
fn ros_commands_reject_bad_input_naming_the_value() {
    let cases: [(&[&str], &str); 6] = [
        (&["ros", "planner", "--domain", "999"], "999"),
        (&["ros", "planner", "--remap", "gaol:=/x"], "gaol"),
        (&["ros", "planner", "--remap", "goal:=x"], "absolute"),
        (
            &["ros", "sim", "--layout", "-", "--human-pose-outage", "x"],
            "--human-pose-outage",
        ),
        (
            &["ros", "planner", "--human-timeout", "0"],
            "--human-timeout",
        ),
        (
            &["ros", "planner", "--robot-timeout", "-1"],
            "--robot-timeout",
        ),
    ];
    for (args, needle) in cases {
        let stdin = if args.contains(&"-") {
            std::fs::read_to_string(root().join("examples/layouts/paper-arena.json")).unwrap()
        } else {
            String::new()
        };
        let out = common::run(args, &stdin);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    // A missing file is an I/O failure: exit 1, naming the file.
    common::fails(
        &["ros", "sim", "--layout", "/nonexistent.json"],
        "",
        1,
        "nonexistent",
    );
    let bad = std::env::temp_dir().join("coplan-bad-ros.json");
    std::fs::write(&bad, r#"{"topics": {"goal": {"depth": 0}}}"#).unwrap();
    let out = common::run(
        &["ros", "topics", "--ros-config", bad.to_str().unwrap()],
        "",
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("topics.goal.depth"), "{err}");
}

#[test]
fn ros_parameters_files_and_ros_args_configure_the_nodes() {
    let topics = |args: &[&str]| {
        let mut a = vec!["ros", "topics"];
        a.extend_from_slice(args);
        let out = common::run(&a, "");
        let err = String::from_utf8_lossy(&out.stderr).to_string();
        assert!(out.status.success(), "{a:?}: {err}");
        (String::from_utf8_lossy(&out.stdout).to_string(), err)
    };
    let row = |table: &str, key: &str| {
        table
            .lines()
            .find(|l| l.starts_with(&format!("| `{key}`")))
            .unwrap_or_default()
            .to_string()
    };
    // The shipped parameters file, in the ros__parameters layout: no deprecation warning.
    let (t, err) = topics(&["--ros-config", &path("examples/ros/params.yaml")]);
    assert!(row(&t, "goal").contains("`/coplan/goal`"), "{t}");
    assert!(!err.contains("deprecated"), "{err}");
    // ROS 2 arguments: remaps by topic name or key, nested parameters, a file overridden by -p.
    let file = std::env::temp_dir().join("coplan-params-test.yaml");
    std::fs::write(
        &file,
        "/**:\n  ros__parameters:\n    topics:\n      path:\n        depth: 7\n        durability: volatile\n",
    )
    .unwrap();
    let (t, _) = topics(&[
        "--ros-args",
        "-r",
        "/coplan/goal:=/uav1/goal",
        "-r",
        "intent:=/uav1/intent",
        "--params-file",
        file.to_str().unwrap(),
        "-p",
        "topics.path.depth:=3",
    ]);
    assert!(
        row(&t, "goal").contains("`/uav1/goal` (`rt/uav1/goal`)"),
        "{t}"
    );
    assert!(row(&t, "intent").contains("`/uav1/intent`"), "{t}");
    assert!(row(&t, "path").contains("volatile, depth 3"), "{t}");
    // The JSON file still works, with a warning.
    let json = std::env::temp_dir().join("coplan-params-test.json");
    std::fs::write(&json, r#"{"topics": {"goal": {"name": "/g"}}}"#).unwrap();
    let (t, err) = topics(&["--ros-config", json.to_str().unwrap()]);
    assert!(row(&t, "goal").contains("`/g`"), "{t}");
    assert!(err.contains("deprecated"), "{err}");
    // Bad parameters: exit 2, naming the parameter (and what it should be).
    let cases: [(&[&str], &str); 5] = [
        (
            &["ros", "planner", "--ros-args", "-p", "distnce_cost:=1"],
            "distance_cost",
        ),
        (
            &["ros", "topics", "--ros-args", "-p", "topics.goal.depth:=0"],
            "topics.goal.depth",
        ),
        (
            &["ros", "planner", "--ros-args", "-r", "/nope:=/x"],
            "/nope",
        ),
        (
            &["ros", "planner", "--ros-args", "-p", "policy:=nope"],
            "nope",
        ),
        (
            &["ros", "topics", "--ros-args", "-r", "__ns:=relative"],
            "absolute",
        ),
    ];
    for (args, needle) in cases {
        let out = common::run(args, "");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

/// On a host whose only interface is `lo`, with no ROS discovery variable set, the nodes pick
/// the loopback carrier by themselves and fly a mode-2 episode together (the simulator's human
/// cannot finish the cooperative task without the robot the planner sends).
#[test]
#[ignore = "needs ip, unshare, root or user namespaces and Cyclone DDS 0.10 (libddsc0debian): run scripts/test"]
fn on_a_host_with_only_lo_the_nodes_choose_cyclone_by_themselves() {
    if !in_netns_lo_only(
        "on_a_host_with_only_lo_the_nodes_choose_cyclone_by_themselves",
        None,
    ) {
        return;
    }
    // netns-run --lo-only sets LOCALHOST; this test is about the default.
    std::env::remove_var("ROS_AUTOMATIC_DISCOVERY_RANGE");
    let layout = path("examples/layouts/paper-arena.json");
    let d = "31";
    let _planner = spawn(
        "planner7",
        &["ros", "planner", "--layout", &layout, "--domain", d],
    );
    let sim = Command::new(env!("CARGO_BIN_EXE_coplan"))
        .args([
            "ros",
            "sim",
            "--layout",
            &layout,
            "--human",
            "rational-a",
            "--domain",
            d,
            "--exit-when-done",
        ])
        .output()
        .expect("coplan runs");
    let err = String::from_utf8_lossy(&sim.stderr);
    assert!(sim.status.success(), "{err}");
    assert!(err.contains("on cyclone"), "{err}");
    let v: Value = serde_json::from_slice(&sim.stdout).expect("the episode's result");
    assert_eq!(v["timed_out"], false, "{v}");
    let planner_log =
        std::fs::read_to_string(std::env::temp_dir().join("coplan-ros-test-planner7.log"))
            .unwrap_or_default();
    assert!(planner_log.contains("on cyclone"), "{planner_log}");
}

/// The ROS 2 launch file (`ros/coplan/launch/coplan.launch.py`), through a stand-in for ros2
/// launch's API (`crates/ros/tests/launch_harness.py`; `ros2 launch` is not on PyPI): the
/// commands it builds name both nodes with the package's parameters file, pass the launch
/// arguments on, and run — both nodes start on the domain and fly a mode-2 episode.
#[test]
#[ignore = "needs ip, unshare, root or user namespaces and python3: run scripts/test"]
fn the_launch_file_starts_both_nodes_with_the_packages_parameters() {
    if !in_netns("the_launch_file_starts_both_nodes_with_the_packages_parameters") {
        return;
    }
    let layout = path("examples/layouts/paper-arena.json");
    let scene = path("examples/scenes/paper-arena.json");
    let out = Command::new(python())
        .arg(root().join("crates/ros/tests/launch_harness.py"))
        .arg(root().join("ros/coplan/launch/coplan.launch.py"))
        .arg(format!("coplan:={}", env!("CARGO_BIN_EXE_coplan")))
        .arg(format!("scene:={scene}"))
        .arg(format!("layout:={layout}"))
        .args(["domain:=35", "use_sim_time:=true", "policy:=lookahead"])
        .output()
        .expect("python runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let procs: Vec<Value> = serde_json::from_slice(&out.stdout).expect("the commands");
    assert_eq!(procs.len(), 2, "{procs:?}");
    let cmd = |i: usize| -> Vec<String> {
        serde_json::from_value(procs[i]["cmd"].clone()).expect("a command")
    };
    let (planner, sim) = (cmd(0), cmd(1));
    let params = std::fs::canonicalize(root().join("ros/coplan/config/params.yaml")).unwrap();
    for c in [&planner, &sim] {
        let has = |a: &str| c.iter().any(|x| x == a);
        let file = c.iter().skip_while(|x| *x != "--params-file").nth(1);
        assert_eq!(
            file.and_then(|f| std::fs::canonicalize(f).ok()).as_ref(),
            Some(&params),
            "{c:?}"
        );
        assert!(has("use_sim_time:=true") && has("35"), "{c:?}");
    }
    assert!(
        planner.iter().any(|x| x == "policy:=lookahead"),
        "{planner:?}"
    );
    assert_eq!(&planner[1..3], ["ros", "planner"]);
    assert_eq!(&sim[1..3], ["ros", "sim"]);
    // Run them as launch would: both must start (they refuse arguments they do not take) and
    // the episode runs to completions. The program is the binary passed as `coplan:=`.
    let args = |c: &[String]| -> Vec<String> {
        assert_eq!(c[0], env!("CARGO_BIN_EXE_coplan"));
        c[1..].to_vec()
    };
    let (pa, sa) = (args(&planner), args(&sim));
    let _p = spawn(
        "launch-planner",
        &pa.iter().map(String::as_str).collect::<Vec<_>>(),
    );
    let _s = spawn(
        "launch-sim",
        &sa.iter().map(String::as_str).collect::<Vec<_>>(),
    );
    let log = |n: &str| std::env::temp_dir().join(format!("coplan-ros-test-launch-{n}.log"));
    let t0 = std::time::Instant::now();
    let mut sim_log = String::new();
    while t0.elapsed() < Duration::from_secs(40) {
        sim_log = std::fs::read_to_string(log("sim")).unwrap_or_default();
        if sim_log.contains("\"event\":\"completed\"") {
            break;
        }
        std::thread::sleep(Duration::from_millis(200));
    }
    let planner_log = std::fs::read_to_string(log("planner")).unwrap_or_default();
    assert!(planner_log.contains("domain 35"), "{planner_log}");
    assert!(sim_log.contains("domain 35"), "{sim_log}");
    assert!(
        sim_log.contains("\"event\":\"completed\""),
        "no task completed: {sim_log}\n{planner_log}"
    );
}

/// The floods of issue 32 (6), each sent at a planner while the simulator's poses come at
/// 100 Hz: a task status naming 1000 unknown ids, 100 times a second; a task status of 10⁶ ids
/// (11 MB), an instruction of 10 MB and an answer of 10 MB, four times a second.
#[derive(Debug, Clone, Copy)]
enum Flood {
    UnknownIds,
    HugeTaskStatus,
    HugeInstruction,
    HugeAnswer,
}

impl Flood {
    /// The names of the planner's and the simulator's logs.
    fn logs(self) -> (&'static str, &'static str) {
        match self {
            Flood::UnknownIds => ("planner-flood-ids", "sim-flood-ids"),
            Flood::HugeTaskStatus => ("planner-flood-tasks", "sim-flood-tasks"),
            Flood::HugeInstruction => ("planner-flood-instr", "sim-flood-instr"),
            Flood::HugeAnswer => ("planner-flood-answer", "sim-flood-answer"),
        }
    }

    /// The topic, the message, the pause between two, and the refusal kinds it may raise.
    fn message(self) -> (TopicKey, String, Duration, &'static [&'static str]) {
        let ids = |n: usize, w: usize| -> String {
            let v: Vec<String> = (0..n).map(|i| format!("\"t-{i:0w$}\"")).collect();
            format!("{{\"completed\": [{}]}}", v.join(","))
        };
        let huge = "go ".repeat(10 * 1024 * 1024 / 3);
        let quarter = Duration::from_millis(250);
        match self {
            Flood::UnknownIds => (
                TopicKey::TaskStatus,
                ids(1000, 4),
                Duration::from_millis(10),
                &["unknown_task"],
            ),
            Flood::HugeTaskStatus => (
                TopicKey::TaskStatus,
                ids(1_000_000, 6),
                quarter,
                &["task_status_too_large", "undecodable"],
            ),
            Flood::HugeInstruction => (
                TopicKey::Instruction,
                huge,
                quarter,
                &["instruction_too_long", "undecodable"],
            ),
            Flood::HugeAnswer => (
                TopicKey::Answer,
                huge,
                quarter,
                &["answer_too_long", "undecodable"],
            ),
        }
    }
}

/// Goals and the poses they answer.
type Watched = (Vec<(u64, u64)>, Vec<u64>);

/// A goal subscriber on its own participant and thread (so the flooder's long writes do not
/// delay it): (receipt, stamp) of every goal, in wall-clock nanoseconds, and the stamps of the
/// human poses it heard, until `stop`; `count` counts the goals as they come.
fn watch_goals(
    domain: u16,
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
    count: std::sync::Arc<std::sync::atomic::AtomicUsize>,
) -> std::thread::JoinHandle<Watched> {
    use std::sync::atomic::Ordering;
    let ns = |s: coplan_ros::msg::Time| s.sec as u64 * 1_000_000_000 + u64::from(s.nanosec);
    std::thread::spawn(move || {
        let mut c = config(domain);
        c.apply_file(
            r#"{"topics": {"goal": {"depth": 10000}, "human_pose": {"depth": 10000}}}"#,
            "watcher",
        )
        .unwrap();
        let mut ros = Ros::new(&c, "goal_watcher").unwrap();
        let goals = ros.subscription::<PoseStamped>(TopicKey::Goal).unwrap();
        let poses = ros
            .subscription::<PoseStamped>(TopicKey::HumanPose)
            .unwrap();
        let (mut seen, mut heard) = (Vec::new(), Vec::new());
        while !stop.load(Ordering::Relaxed) {
            let now = coplan_record::now_ns();
            for g in goals.drain() {
                seen.push((now, ns(g.header.stamp)));
            }
            heard.extend(poses.drain().into_iter().map(|p| ns(p.header.stamp)));
            count.store(seen.len(), Ordering::Relaxed);
            std::thread::sleep(Duration::from_millis(2));
        }
        (seen, heard)
    })
}

/// Issue 32 (6), Done means: during `flood`, sent by an rclpy node (Fast DDS) on a host with
/// only `lo` (the nodes on Cyclone DDS, as the issue found it), the planner keeps publishing
/// goals at ≥ 95 Hz (the goals answering the simulator's poses of 3 s, received within 0.2 s of
/// their pose by a subscriber of their own), says so in at most one event of the flood's kind a
/// second, each short, still takes a valid scene, and stops within 1 s of a SIGTERM sent while
/// the flood goes on.
fn flood_the_planner(flood: Flood, domain: u16) {
    use std::io::BufRead;
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    use std::sync::Arc;
    let (d, layout, scene) = (
        domain.to_string(),
        path("examples/layouts/paper-arena.json"),
        path("examples/scenes/paper-arena.json"),
    );
    let stop = Arc::new(AtomicBool::new(false));
    let count = Arc::new(AtomicUsize::new(0));
    let watcher = watch_goals(domain, Arc::clone(&stop), Arc::clone(&count));
    let mut observer = config(domain);
    observer
        .apply_file(r#"{"topics": {"status": {"depth": 1000}}}"#, "observer")
        .unwrap();
    let mut ros = Ros::new(&observer, "observer").unwrap();
    let status = ros.subscription::<StringMsg>(TopicKey::Status).unwrap();
    let scenes = ros.publisher::<StringMsg>(TopicKey::Scene).unwrap();
    ros.join_graph().unwrap();
    let (key, text, pause, kinds) = flood.message();
    let (planner_log, sim_log) = flood.logs();
    let message = std::env::temp_dir().join(format!("coplan-{planner_log}.txt"));
    std::fs::write(&message, &text).unwrap();
    let args = [
        "ros", "planner", "--layout", &layout, "--scene", &scene, "--domain", &d,
    ];
    let mut planner = spawn(planner_log, &args);
    let sim_args = [
        "ros",
        "sim",
        "--layout",
        &layout,
        "--human",
        "rational-a",
        "--domain",
        &d,
    ];
    let _sim = spawn(sim_log, &sim_args);
    let start = Instant::now();
    while count.load(Ordering::Relaxed) < 200 {
        assert!(start.elapsed() < Duration::from_secs(40), "no goals");
        std::thread::sleep(Duration::from_millis(20));
    }
    let mut flooder = Command::new(python())
        .arg(root().join("crates/ros/tests/rclpy_flood.py"))
        .args(["--topic", &config(domain).topic(key).name])
        .arg("--message-file")
        .arg(&message)
        .args(["--period", &pause.as_secs_f64().to_string()])
        .env("ROS_DOMAIN_ID", &d)
        .stdout(Stdio::piped())
        .spawn()
        .expect("python runs");
    let mut said = std::io::BufReader::new(flooder.stdout.take().unwrap()).lines();
    assert_eq!(
        said.next().unwrap().unwrap(),
        "flooding",
        "the flooder did not match"
    );
    let t0 = coplan_record::now_ns();
    let flood_start = Instant::now();
    let mut log: Vec<Value> = Vec::new();
    let mut texts: Vec<usize> = Vec::new();
    let mut read = |log: &mut Vec<Value>| {
        for m in status.drain() {
            texts.push(m.data.len());
            log.push(serde_json::from_str(&m.data).expect("status is JSON"));
        }
    };
    while flood_start.elapsed() < Duration::from_secs(4) {
        read(&mut log);
        std::thread::sleep(Duration::from_millis(20));
    }
    // A valid scene in the flood is still read.
    let scene_text = std::fs::read_to_string(&scene).unwrap();
    scenes.publish(StringMsg { data: scene_text }).unwrap();
    while !log.iter().any(|e| e["event"] == "scene") {
        assert!(
            flood_start.elapsed() < Duration::from_secs(12),
            "no scene event during the flood: {log:?}"
        );
        read(&mut log);
        std::thread::sleep(Duration::from_millis(20));
    }
    // SIGTERM while the flood goes on.
    let pid = planner.0.id().to_string();
    assert!(Command::new("kill")
        .args(["-TERM", &pid])
        .status()
        .unwrap()
        .success());
    let term = Instant::now();
    let exited = loop {
        if let Some(s) = planner.0.try_wait().unwrap() {
            break s;
        }
        assert!(
            term.elapsed() < Duration::from_secs(5),
            "the planner ignored SIGTERM under the flood for 5 s"
        );
        std::thread::sleep(Duration::from_millis(5));
    };
    let stopped = term.elapsed().as_secs_f64();
    let _ = flooder.kill();
    let _ = flooder.wait();
    stop.store(true, Ordering::Relaxed);
    let (seen, heard) = watcher.join().unwrap();
    read(&mut log);
    // Goals answering the poses of 3 s of the flood, each received within 0.2 s.
    let (from, to) = (t0 + 500_000_000, t0 + 3_500_000_000);
    let on_time = seen
        .iter()
        .filter(|(r, s)| (from..to).contains(s) && *r < s + 200_000_000)
        .count();
    let rate = on_time as f64 / 3.0;
    // For the record: the rate before the flood, in the flood however late, and the poses.
    let before = seen
        .iter()
        .filter(|(_, s)| (t0 - 1_000_000_000..t0).contains(s))
        .count();
    let late = seen.iter().filter(|(_, s)| (from..to).contains(s)).count();
    let poses = heard.iter().filter(|s| (from..to).contains(*s)).count();
    let ours: Vec<&Value> = log
        .iter()
        .filter(|e| e["event"] == "error" && kinds.contains(&e["kind"].as_str().unwrap_or("")))
        .collect();
    let log_bytes = std::fs::metadata(&planner.1).map_or(0, |m| m.len());
    let longest = texts.iter().max().copied().unwrap_or(0);
    let span = flood_start.elapsed().as_secs_f64();
    eprintln!(
        "{flood:?}: goals {rate:.1} Hz over 3 s ({:.1} Hz however late, {before} Hz before; the \
         simulator's poses {:.1} Hz); {} refusal events in {span:.1} s of {} status events \
         (longest {longest} bytes); stopped {stopped:.3} s after SIGTERM ({exited}); stderr \
         {log_bytes} bytes",
        late as f64 / 3.0,
        poses as f64 / 3.0,
        ours.len(),
        log.len()
    );
    assert!(
        rate >= 95.0,
        "{flood:?}: goals at {rate:.1} Hz during the flood"
    );
    assert!(
        stopped <= 1.0,
        "{flood:?}: stopped {stopped:.2} s after SIGTERM"
    );
    assert!(
        !ours.is_empty(),
        "{flood:?}: the flood was not reported: {log:?}"
    );
    assert!(
        ours.len() as f64 <= span + 1.0,
        "{flood:?}: {} refusal events in {span:.1} s",
        ours.len()
    );
    assert!(
        longest < 1000,
        "{flood:?}: a status event of {longest} bytes"
    );
    assert!(
        log_bytes < 256 * 1024,
        "{flood:?}: stderr grew to {log_bytes} bytes"
    );
    std::fs::remove_file(&message).ok();
}

#[test]
#[ignore = "needs ip, unshare, root or user namespaces, the Jazzy rclpy wheels and Cyclone DDS 0.10 (libddsc0debian): run scripts/test"]
fn on_loopback_only_a_flood_of_unknown_task_ids_keeps_goals_flowing_and_stops_on_sigterm() {
    if in_netns_lo_only(
        "on_loopback_only_a_flood_of_unknown_task_ids_keeps_goals_flowing_and_stops_on_sigterm",
        Some("rclpy"),
    ) {
        flood_the_planner(Flood::UnknownIds, 40);
    }
}

#[test]
#[ignore = "needs ip, unshare, root or user namespaces, the Jazzy rclpy wheels and Cyclone DDS 0.10 (libddsc0debian): run scripts/test"]
fn on_loopback_only_a_flood_of_huge_task_statuses_keeps_goals_flowing_and_stops_on_sigterm() {
    if in_netns_lo_only(
        "on_loopback_only_a_flood_of_huge_task_statuses_keeps_goals_flowing_and_stops_on_sigterm",
        Some("rclpy"),
    ) {
        flood_the_planner(Flood::HugeTaskStatus, 41);
    }
}

#[test]
#[ignore = "needs ip, unshare, root or user namespaces, the Jazzy rclpy wheels and Cyclone DDS 0.10 (libddsc0debian): run scripts/test"]
fn on_loopback_only_a_flood_of_huge_instructions_keeps_goals_flowing_and_stops_on_sigterm() {
    if in_netns_lo_only(
        "on_loopback_only_a_flood_of_huge_instructions_keeps_goals_flowing_and_stops_on_sigterm",
        Some("rclpy"),
    ) {
        flood_the_planner(Flood::HugeInstruction, 42);
    }
}

#[test]
#[ignore = "needs ip, unshare, root or user namespaces, the Jazzy rclpy wheels and Cyclone DDS 0.10 (libddsc0debian): run scripts/test"]
fn on_loopback_only_a_flood_of_huge_answers_keeps_goals_flowing_and_stops_on_sigterm() {
    if in_netns_lo_only(
        "on_loopback_only_a_flood_of_huge_answers_keeps_goals_flowing_and_stops_on_sigterm",
        Some("rclpy"),
    ) {
        flood_the_planner(Flood::HugeAnswer, 43);
    }
}

/// Runs `crates/ros/tests/rclpy_qos.py ARGS` on `domain`; once it says `ready`, starts `then`;
/// returns its JSON report.
fn rclpy_qos(args: &[String], domain: &str, then: impl FnOnce() -> Vec<Node>) -> Value {
    use std::io::BufRead;
    let mut child = Command::new(python())
        .arg(root().join("crates/ros/tests/rclpy_qos.py"))
        .args(args)
        .env("ROS_DOMAIN_ID", domain)
        .stdout(Stdio::piped())
        .spawn()
        .expect("python runs");
    let mut lines = std::io::BufReader::new(child.stdout.take().unwrap()).lines();
    assert_eq!(
        lines.next().unwrap().unwrap(),
        "ready",
        "the rclpy probe did not start"
    );
    let _nodes = then();
    let report = lines.map_while(Result::ok).last().unwrap_or_default();
    assert!(child.wait().unwrap().success(), "the rclpy probe failed");
    serde_json::from_str(&report).unwrap_or_else(|e| panic!("no report ({e}): {report}"))
}

/// Issue 32 (3): every output of both nodes, subscribed from rclpy with its default QoS, the
/// sensor-data profile and a latched (transient-local) profile, matches or not as the topic
/// table says: every publisher is reliable (REP 2003), so the first two always match, and the
/// latched one matches the transient-local topics only.
fn outputs_match_rclpy_as_the_table_says(domain: &str, wait: f64) {
    let table = RosConfig::default();
    let outputs = [
        TopicKey::Question,
        TopicKey::Plan,
        TopicKey::Path,
        TopicKey::Goal,
        TopicKey::Intent,
        TopicKey::Status,
        TopicKey::Belief,
        TopicKey::RobotPose,
        TopicKey::HumanPose,
        TopicKey::TaskStatus,
        TopicKey::Tasks,
        TopicKey::SimStatus,
        TopicKey::Odom,
        TopicKey::Clock,
    ];
    let mut args = vec!["match".to_string(), "--duration".into(), wait.to_string()];
    for k in outputs {
        let t = table.topic(k);
        args.push(format!(
            "{}={}",
            t.name,
            coplan_ros::config::message_type(k)
        ));
    }
    let (layout, scene) = (
        path("examples/layouts/paper-arena.json"),
        path("examples/scenes/paper-arena.json"),
    );
    let v = rclpy_qos(&args, domain, || {
        vec![
            spawn(
                "planner-qos",
                &[
                    "ros", "planner", "--layout", &layout, "--scene", &scene, "--domain", domain,
                ],
            ),
            spawn(
                "sim-qos",
                &[
                    "ros", "sim", "--layout", &layout, "--human", "still", "--domain", domain,
                ],
            ),
        ]
    });
    let mut wrong = Vec::new();
    for k in outputs {
        let t = table.topic(k);
        let reliable = t.reliability == coplan_ros::config::Reliability::Reliable;
        let latched = t.durability == coplan_ros::config::Durability::TransientLocal;
        for (profile, expect) in [
            ("default", reliable),
            ("sensor_data", true),
            ("transient_local", reliable && latched),
        ] {
            let got = v[&t.name][profile]["matched"].as_u64().unwrap_or(0) >= 1;
            if got != expect {
                wrong.push(format!(
                    "{} {profile}: matched {got}, the table says {expect}",
                    t.name
                ));
            }
        }
    }
    eprintln!("rclpy QoS probe: {v}");
    assert!(wrong.is_empty(), "{wrong:#?}\n{v}");
}

#[test]
#[ignore = "needs ip, unshare, root or user namespaces and the Jazzy rclpy wheels: run scripts/test"]
fn every_output_matches_rclpy_subscribers_as_the_qos_table_says() {
    if in_netns_with(
        "every_output_matches_rclpy_subscribers_as_the_qos_table_says",
        "rclpy",
    ) {
        // RustDDS announces endpoints to a peer about one a second.
        outputs_match_rclpy_as_the_table_says("44", 25.0);
    }
}

#[test]
#[ignore = "needs ip, unshare, root or user namespaces, the Jazzy rclpy wheels and Cyclone DDS 0.10 (libddsc0debian): run scripts/test"]
fn on_loopback_only_every_output_matches_rclpy_subscribers_as_the_qos_table_says() {
    if in_netns_lo_only(
        "on_loopback_only_every_output_matches_rclpy_subscribers_as_the_qos_table_says",
        Some("rclpy"),
    ) {
        outputs_match_rclpy_as_the_table_says("45", 8.0);
    }
}

/// Issue 32 (3, failure 4): a transient-local subscriber that joins late gets the documented
/// history of `status` (16 events), on either carrier (Cyclone gave 1: its durability service
/// kept one sample unless told). On Cyclone exactly the depth (`exact`); RustDDS sends all its
/// writer still holds, at least the depth.
fn a_late_subscriber_gets_the_latched_status_history(domain: u16, wait: f64, exact: bool) {
    let d = domain.to_string();
    let scene = path("examples/scenes/paper-arena.json");
    let mut observer = config(domain);
    observer
        .apply_file(r#"{"topics": {"status": {"depth": 100}}}"#, "observer")
        .unwrap();
    let mut ros = Ros::new(&observer, "observer").unwrap();
    let status = ros.subscription::<StringMsg>(TopicKey::Status).unwrap();
    let scenes = ros.publisher::<StringMsg>(TopicKey::Scene).unwrap();
    ros.join_graph().unwrap();
    let _planner = spawn(
        "planner-late",
        &["ros", "planner", "--scene", &scene, "--domain", &d],
    );
    let text = std::fs::read_to_string(&scene).unwrap();
    let depth = RosConfig::default().topic(TopicKey::Status).depth as usize;
    let (mut log, start) = (Vec::new(), Instant::now());
    // Scenes until the planner has said more events than the history holds.
    while log
        .iter()
        .filter(|e: &&Value| e["event"] == "scene")
        .count()
        < depth + 4
    {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "scene events: {log:?}"
        );
        scenes.publish(StringMsg { data: text.clone() }).unwrap();
        std::thread::sleep(Duration::from_millis(150));
        events(&status, &mut log);
    }
    let args: Vec<String> = [
        "late",
        &format!(
            "{}=std_msgs/msg/String",
            observer.topic(TopicKey::Status).name
        ),
        "--depth",
        &depth.to_string(),
        "--duration",
        &wait.to_string(),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let v = rclpy_qos(&args, &d, Vec::new);
    eprintln!("late joiner: {v}, {} events said", log.len());
    let got = v["received"].as_u64().unwrap_or(0) as usize;
    if exact {
        assert_eq!(got, depth, "{v}");
    } else {
        // RustDDS sends a late joiner every sample its writer still holds, more than `depth`.
        assert!(got >= depth, "{v}");
    }
}

#[test]
#[ignore = "needs ip, unshare, root or user namespaces and the Jazzy rclpy wheels: run scripts/test"]
fn a_late_rclpy_subscriber_gets_the_latched_status_history() {
    if in_netns_with(
        "a_late_rclpy_subscriber_gets_the_latched_status_history",
        "rclpy",
    ) {
        a_late_subscriber_gets_the_latched_status_history(46, 20.0, false);
    }
}

#[test]
#[ignore = "needs ip, unshare, root or user namespaces, the Jazzy rclpy wheels and Cyclone DDS 0.10 (libddsc0debian): run scripts/test"]
fn on_loopback_only_a_late_rclpy_subscriber_gets_the_latched_status_history() {
    if in_netns_lo_only(
        "on_loopback_only_a_late_rclpy_subscriber_gets_the_latched_status_history",
        Some("rclpy"),
    ) {
        a_late_subscriber_gets_the_latched_status_history(47, 5.0, true);
    }
}

/// Issue 32 (6, failure 8): after a clean stop (SIGTERM, and SIGINT), both nodes leave rclpy's
/// node list within 2 s (before: 10 s on Cyclone, 50 s on RustDDS, the participants' lease).
fn stopped_nodes_leave_rclpys_node_list(domain: &str) {
    use std::io::BufRead;
    let layout = path("examples/layouts/paper-arena.json");
    let mut watcher = Command::new(python())
        .arg(root().join("crates/ros/tests/rclpy_graph.py"))
        .args(["/coplan/planner", "/coplan/sim", "--timeout", "60"])
        .env("ROS_DOMAIN_ID", domain)
        .stdout(Stdio::piped())
        .spawn()
        .expect("python runs");
    let mut said = std::io::BufReader::new(watcher.stdout.take().unwrap()).lines();
    assert_eq!(said.next().unwrap().unwrap(), "ready");
    let mut planner = spawn(
        "planner-leave",
        &["ros", "planner", "--layout", &layout, "--domain", domain],
    );
    let mut sim = spawn(
        "sim-leave",
        &[
            "ros", "sim", "--layout", &layout, "--human", "still", "--domain", domain,
        ],
    );
    assert_eq!(
        said.next().unwrap().unwrap(),
        "seen",
        "the nodes never appeared"
    );
    let stop = Instant::now();
    for (node, sig) in [(&planner, "-TERM"), (&sim, "-INT")] {
        let pid = node.0.id().to_string();
        assert!(Command::new("kill")
            .args([sig, &pid])
            .status()
            .unwrap()
            .success());
    }
    let gone = said.next().unwrap().unwrap();
    let took = stop.elapsed().as_secs_f64();
    for node in [&mut planner, &mut sim] {
        let status = node.0.wait().unwrap();
        assert!(status.success(), "a node did not stop cleanly: {status}");
    }
    let _ = watcher.wait();
    eprintln!("departure: {gone} {took:.3} s after the signals");
    assert_eq!(gone, "gone");
    assert!(
        took <= 2.0,
        "the nodes left rclpy's node list {took:.2} s after stopping"
    );
}

#[test]
#[ignore = "needs ip, unshare, root or user namespaces and the Jazzy rclpy wheels: run scripts/test"]
fn stopped_nodes_leave_rclpys_node_list_within_2_s() {
    if in_netns_with("stopped_nodes_leave_rclpys_node_list_within_2_s", "rclpy") {
        stopped_nodes_leave_rclpys_node_list("48");
    }
}

#[test]
#[ignore = "needs ip, unshare, root or user namespaces, the Jazzy rclpy wheels and Cyclone DDS 0.10 (libddsc0debian): run scripts/test"]
fn on_loopback_only_stopped_nodes_leave_rclpys_node_list_within_2_s() {
    if in_netns_lo_only(
        "on_loopback_only_stopped_nodes_leave_rclpys_node_list_within_2_s",
        Some("rclpy"),
    ) {
        stopped_nodes_leave_rclpys_node_list("49");
    }
}

/// Issue 32 (1): a planner restarted while the simulator is done (on a host with only `lo`, the
/// nodes on Cyclone, where unpadded samples were dropped) learns every completed task from the
/// latched task status: its intent lists them all.
#[test]
#[ignore = "needs ip, unshare, root or user namespaces and Cyclone DDS 0.10 (libddsc0debian): run scripts/test"]
fn on_loopback_only_a_restarted_planner_knows_every_task_the_finished_sim_completed() {
    if !in_netns_lo_only(
        "on_loopback_only_a_restarted_planner_knows_every_task_the_finished_sim_completed",
        None,
    ) {
        return;
    }
    let layout = path("examples/layouts/paper-arena.json");
    let d = "51";
    let mut ros = Ros::new(&config(51), "observer").unwrap();
    let sim_status = ros.subscription::<StringMsg>(TopicKey::SimStatus).unwrap();
    let intent = ros.subscription::<StringMsg>(TopicKey::Intent).unwrap();
    let planner_args = ["ros", "planner", "--layout", &layout, "--domain", d];
    let first = spawn("planner-restart1", &planner_args);
    let _sim = spawn(
        "sim-restart",
        &[
            "ros",
            "sim",
            "--layout",
            &layout,
            "--human",
            "rational-a",
            "--domain",
            d,
        ],
    );
    let (mut log, start) = (Vec::new(), Instant::now());
    while !log.iter().any(|e: &Value| e["event"] == "finished") {
        assert!(
            start.elapsed() < Duration::from_secs(90),
            "no finish: {log:?}"
        );
        events(&sim_status, &mut log);
        std::thread::sleep(Duration::from_millis(50));
    }
    let fin = log.iter().find(|e| e["event"] == "finished").unwrap();
    let mut done: Vec<String> = fin["completions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["task"].as_str().unwrap().to_string())
        .collect();
    done.sort();
    assert_eq!(done.len(), 3, "{fin}");
    drop(first);
    let _second = spawn("planner-restart2", &planner_args);
    let restarted = Instant::now();
    let mut last: Option<Value> = None;
    while restarted.elapsed() < Duration::from_secs(20) {
        if let Some(m) = intent.drain().pop() {
            let v: Value = serde_json::from_str(&m.data).unwrap();
            if restarted.elapsed() > Duration::from_secs(6) {
                last = Some(v);
                break;
            }
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let last = last.expect("no intent from the restarted planner");
    let mut known: Vec<String> = serde_json::from_value(last["completed"].clone()).unwrap();
    known.sort();
    eprintln!("restarted planner knows {known:?} of {done:?}");
    assert_eq!(known, done, "{last}");
}

/// Issue 32 (failure 7): scenes from rclpy of every size up to `limits::MAX_SCENE` reach the
/// planner (250 kB and 500 kB were lost without a word), sizes around those of the report and
/// of every residue mod 4; one byte beyond the limit is refused with an event naming it.
fn scenes_of_every_size_up_to_the_limit_arrive(domain: u16) {
    use coplan_ros::limits::MAX_SCENE;
    use std::io::BufRead;
    let d = domain.to_string();
    let scene = path("examples/scenes/paper-arena.json");
    let mut observer = config(domain);
    observer
        .apply_file(r#"{"topics": {"status": {"depth": 100}}}"#, "observer")
        .unwrap();
    let mut ros = Ros::new(&observer, "observer").unwrap();
    let status = ros.subscription::<StringMsg>(TopicKey::Status).unwrap();
    let _planner = spawn(
        "planner-scenes",
        &["ros", "planner", "--scene", &scene, "--domain", &d],
    );
    let sizes = [
        100_000,
        250_000,
        250_001,
        250_002,
        250_003,
        400_000,
        500_000,
        500_001,
        500_002,
        500_003,
        1_000_000,
        MAX_SCENE,
        MAX_SCENE + 1,
    ];
    let list: Vec<String> = sizes.iter().map(usize::to_string).collect();
    let mut child = Command::new(python())
        .arg(root().join("crates/ros/tests/rclpy_scenes.py"))
        .arg(&scene)
        .arg(list.join(","))
        .env("ROS_DOMAIN_ID", &d)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("python runs");
    let mut next = child.stdin.take().unwrap();
    let lines = std::io::BufReader::new(child.stdout.take().unwrap()).lines();
    let mut got: Vec<(usize, String)> = Vec::new();
    for (line, &size) in lines.map_while(Result::ok).zip(&sizes) {
        assert_eq!(line, format!("sent {size}"));
        let (mut log, t) = (Vec::new(), Instant::now());
        // Every size is answered (a scene, or the refusal of one over the limit); the wait ends
        // with the answer, so its bound only matters on a loaded host, where a 4 MB sample's
        // reassembly and parse took over 2.4 s.
        while log.is_empty() && t.elapsed() < Duration::from_secs(8) {
            events(&status, &mut log);
            std::thread::sleep(Duration::from_millis(20));
        }
        // The planner's answer to this size is in (or 8 s went by): the peer sends the next.
        std::io::Write::write_all(&mut next, b"next\n").expect("the scene peer reads");
        let what = log
            .iter()
            .map(|e| {
                format!(
                    "{}{}",
                    e["event"],
                    e["kind"]
                        .as_str()
                        .map(|k| format!(" {k}"))
                        .unwrap_or_default()
                )
            })
            .collect::<Vec<_>>()
            .join(", ");
        got.push((size, what));
    }
    let _ = child.wait();
    eprintln!("scenes: {got:?}");
    assert_eq!(got.len(), sizes.len(), "{got:?}");
    for (size, what) in &got {
        let want = if *size <= MAX_SCENE {
            "\"scene\""
        } else {
            "\"error\" scene_too_large"
        };
        assert_eq!(what, want, "a scene of {size} bytes: {got:?}");
    }
}

#[test]
#[ignore = "needs ip, unshare, root or user namespaces and the Jazzy rclpy wheels: run scripts/test"]
fn scenes_of_every_size_up_to_the_limit_arrive_from_rclpy() {
    if in_netns_with(
        "scenes_of_every_size_up_to_the_limit_arrive_from_rclpy",
        "rclpy",
    ) {
        scenes_of_every_size_up_to_the_limit_arrive(53);
    }
}

#[test]
#[ignore = "needs ip, unshare, root or user namespaces, the Jazzy rclpy wheels and Cyclone DDS 0.10 (libddsc0debian): run scripts/test"]
fn on_loopback_only_scenes_of_every_size_up_to_the_limit_arrive_from_rclpy() {
    if in_netns_lo_only(
        "on_loopback_only_scenes_of_every_size_up_to_the_limit_arrive_from_rclpy",
        Some("rclpy"),
    ) {
        scenes_of_every_size_up_to_the_limit_arrive(54);
    }
}

/// Issue 32 (2): `ros2 param` against both nodes, from rclpy's `AsyncParameterClient` (what
/// `ros2 param` uses) on Fast DDS: the node lists its parameters by its flags' names, `get
/// frame` answers a string, `describe` marks `frame` read-only and the live one not, a `set`
/// of a live parameter takes effect (read back, and on the planner said on `/coplan/status`),
/// a `set` of `frame` or of a live parameter out of its domain fails with a reason naming it
/// and leaves the value, and `/parameter_events` carries the change.
fn rclpy_sets_parameters(domain: &str, ready_timeout: f64) {
    use std::io::BufRead;
    let layout = path("examples/layouts/paper-arena.json");
    let mut child = Command::new(python())
        .arg(root().join("crates/ros/tests/rclpy_params.py"))
        .arg(ready_timeout.to_string())
        .args(["/coplan/planner=query_cost=2.5", "/coplan/sim=seed=3"])
        .env("ROS_DOMAIN_ID", domain)
        .stdout(Stdio::piped())
        .spawn()
        .expect("python runs");
    let mut lines = std::io::BufReader::new(child.stdout.take().unwrap()).lines();
    assert_eq!(
        lines.next().unwrap().unwrap(),
        "ready",
        "the rclpy probe did not start"
    );
    let _nodes = [
        spawn(
            "params-planner",
            &["ros", "planner", "--layout", &layout, "--domain", domain],
        ),
        spawn(
            "params-sim",
            &[
                "ros", "sim", "--layout", &layout, "--human", "still", "--domain", domain,
            ],
        ),
    ];
    let report = lines.map_while(Result::ok).last().unwrap_or_default();
    assert!(child.wait().unwrap().success(), "the rclpy probe failed");
    let r: Value = serde_json::from_str(&report).unwrap_or_else(|e| panic!("{e}: {report}"));
    eprintln!("{r}");
    let planner = &r["/coplan/planner"];
    let list: Vec<&str> = planner["list"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    for name in [
        "frame",
        "query_cost",
        "verify_cost",
        "distance_cost",
        "tau",
        "alpha",
        "tau_intent",
        "policy",
        "use_sim_time",
    ] {
        assert!(list.contains(&name), "{name} not listed: {list:?}");
    }
    // `ros2 param dump` (every value in one reply, 1128 bytes) and a describe of all of them
    // are over the 1024 bytes RustDDS 0.11.8 sends unfragmented, and its fragments of a reply
    // cannot be read as one: the node does not send them, and says so (docs/ros2.md).
    eprintln!(
        "dump: {}, describe of all {} parameters: {}",
        planner["dump"],
        list.len(),
        planner["describe_all"]
    );
    let planner_log =
        std::fs::read_to_string(std::env::temp_dir().join("coplan-ros-test-params-planner.log"))
            .unwrap_or_default();
    if planner["dump"] != list.len() {
        assert!(
            planner_log.contains("reply(ies) not sent"),
            "a dump went unanswered and the planner did not say why: {planner_log}"
        );
    }
    // get: [type, value] — string 4, double 3, not set 0.
    assert_eq!(
        planner["get"],
        serde_json::json!([[4, "map"], [3, 10.0], [0, null]])
    );
    assert_eq!(planner["types"], serde_json::json!([4, 3]));
    assert_eq!(planner["describe"][0]["read_only"], true);
    assert_eq!(planner["describe"][1]["read_only"], false);
    let set = planner["set"].as_array().unwrap();
    assert_eq!(set[0]["successful"], true, "{set:?}");
    assert_eq!(set[1]["successful"], false);
    assert!(
        set[1]["reason"].as_str().unwrap().contains("read-only"),
        "{set:?}"
    );
    assert_eq!(set[2]["successful"], false);
    assert!(
        set[2]["reason"].as_str().unwrap().contains("query_cost"),
        "{set:?}"
    );
    // The good set held, the refused ones changed nothing.
    assert_eq!(planner["after"], serde_json::json!([[3, 2.5], [4, "map"]]));
    assert_eq!(
        planner["atomic"]["successful"], false,
        "atomic: all or none"
    );
    // The planner says so on its status topic.
    let said = r["status"].as_array().unwrap();
    assert!(
        said.iter().any(|e| e["changed"]["query_cost"] == 2.5),
        "no parameters event: {said:?}"
    );
    // The simulator's are all read-only.
    let sim = &r["/coplan/sim"];
    assert_eq!(sim["get"][0], serde_json::json!([4, "map"]));
    assert_eq!(sim["describe"][1]["read_only"], true);
    assert!(sim["set"]
        .as_array()
        .unwrap()
        .iter()
        .all(|s| s["successful"] == false));
    // /parameter_events: the planner's one change (the declarations at start went out before
    // this probe had discovered the nodes: the topic is volatile, as rcl's).
    let events = r["events"].as_array().unwrap();
    let changes: Vec<&Value> = events
        .iter()
        .filter(|e| e["node"] == "/coplan/planner")
        .map(|e| &e["changed"])
        .filter(|c| c.as_object().is_some_and(|o| !o.is_empty()))
        .collect();
    assert_eq!(changes, vec![&serde_json::json!({"query_cost": [3, 2.5]})]);
}

#[test]
#[ignore = "needs ip, unshare, root or user namespaces and the Jazzy rclpy wheels: run scripts/test"]
fn rclpy_lists_gets_and_sets_our_nodes_parameters() {
    if !in_netns_with("rclpy_lists_gets_and_sets_our_nodes_parameters", "rclpy") {
        return;
    }
    rclpy_sets_parameters("61", 60.0);
}

/// Issue 32 (2) on the Cyclone carrier: a parameter client laid out as rmw_cyclonedds_cpp's
/// (the request header of client id and sequence number in front of the payload; Cyclone's
/// Python binding, `crates/ros/tests/cyclone_params.py`) gets `frame`, sets the live
/// `query_cost` and the read-only `frame`, and reads them back: each reply carries its
/// request's header back. (rclpy on Fast DDS cannot call a Cyclone node's service: see
/// docs/ros2.md.)
#[test]
#[ignore = "needs ip, unshare, root or user namespaces, the cyclonedds Python package and Cyclone DDS 0.10 (libddsc0debian): run scripts/test"]
fn on_loopback_only_an_rmw_cyclonedds_client_gets_and_sets_our_parameters() {
    if !in_netns_lo_only(
        "on_loopback_only_an_rmw_cyclonedds_client_gets_and_sets_our_parameters",
        Some("cyclonedds"),
    ) {
        return;
    }
    let d = "63";
    let layout = path("examples/layouts/paper-arena.json");
    let _planner = spawn(
        "params-cyclone-planner",
        &["ros", "planner", "--layout", &layout, "--domain", d],
    );
    let out = Command::new(python())
        .arg(root().join("crates/ros/tests/cyclone_params.py"))
        .args([d, "/coplan/planner", "30"])
        .env(
            "CYCLONEDDS_URI",
            coplan_ros::cyclone::localhost_config(true),
        )
        .output()
        .expect("python runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "the Cyclone parameter client failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r: Value = serde_json::from_str(stdout.lines().last().unwrap()).unwrap();
    eprintln!("{r}");
    assert_eq!(r["get"], serde_json::json!([[4, "map"], [3, 10.0]]));
    assert_eq!(r["set"][0]["successful"], true, "{r}");
    assert_eq!(r["set"][1]["successful"], false, "{r}");
    assert!(r["set"][1]["reason"]
        .as_str()
        .unwrap()
        .contains("read-only"));
    assert_eq!(r["after"], serde_json::json!([[4, "map"], [3, 2.5]]));
}

/// Issue 38 (beyond the paper): a 2-human + 2-robot team layout over ROS. The simulator
/// publishes every agent's pose on its own topic and flies each robot to the goals on its own
/// goal topic; the planner runs the team coordinator; every task completes, and each robot's
/// goal topic carried goals.
#[test]
#[ignore = "needs ip, unshare and root or user namespaces (private network namespace): run scripts/test"]
fn a_team_episode_over_ros_completes_with_a_goal_topic_per_robot() {
    if !in_netns("a_team_episode_over_ros_completes_with_a_goal_topic_per_robot") {
        return;
    }
    let layout = path("examples/teams/depot-2h2r.json");
    let d = "71";
    let mut observer = config(71);
    observer
        .apply_file(r#"{"topics": {"goal": {"depth": 1000}}}"#, "observer")
        .unwrap();
    let mut ros = Ros::new(&observer, "observer").unwrap();
    let goal_topics: Vec<_> = ["robot0", "robot1"]
        .iter()
        .map(|r| {
            let t = observer.agent_topic(TopicKey::Goal, r).unwrap();
            assert_eq!(t.name, format!("/coplan/{r}/goal"));
            ros.subscription_on::<PoseStamped>(TopicKey::Goal, t, 1000)
                .unwrap()
        })
        .collect();
    let sim_status = ros.subscription::<StringMsg>(TopicKey::SimStatus).unwrap();
    let intent = ros.subscription::<StringMsg>(TopicKey::Intent).unwrap();
    let _planner = spawn(
        "planner-team",
        &["ros", "planner", "--layout", &layout, "--domain", d],
    );
    std::thread::sleep(Duration::from_secs(3));
    let _sim = spawn(
        "sim-team",
        &[
            "ros",
            "sim",
            "--layout",
            &layout,
            "--human",
            "rational-a",
            "--exit-when-done",
            "--domain",
            d,
        ],
    );
    let start = Instant::now();
    let mut sim_log = Vec::new();
    let mut goals: Vec<Vec<PoseStamped>> = vec![Vec::new(), Vec::new()];
    let mut last_intent = Value::Null;
    while !sim_log
        .iter()
        .any(|e: &Value| e["event"] == "team_finished")
    {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the team episode did not finish: {sim_log:?}, goals {} and {}",
            goals[0].len(),
            goals[1].len()
        );
        for (r, sub) in goal_topics.iter().enumerate() {
            goals[r].extend(sub.drain());
        }
        if let Some(m) = intent.drain().pop() {
            last_intent = serde_json::from_str(&m.data).unwrap();
        }
        events(&sim_status, &mut sim_log);
        std::thread::sleep(Duration::from_millis(5));
    }
    let fin = sim_log
        .iter()
        .find(|e| e["event"] == "team_finished")
        .unwrap();
    assert_eq!(fin["timed_out"], false, "{fin}");
    let done: Vec<&str> = fin["completions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["task"].as_str().unwrap())
        .collect();
    assert_eq!(done.len(), 5, "{fin}");
    for r in 0..2 {
        assert!(goals[r].len() > 100, "robot{r}: {} goals", goals[r].len());
        let distance = fin["robot_distances"][r].as_f64().unwrap();
        assert!(distance > 1.0, "robot{r} flew {distance} m: {fin}");
        // Its goals were task positions, not all one point.
        let first = goals[r][0].xy();
        assert!(
            goals[r]
                .iter()
                .any(|g| (g.xy()[0] - first[0]).hypot(g.xy()[1] - first[1]) > 0.5),
            "robot{r}'s goals never changed"
        );
    }
    // Some robot flew a task the planner chose for it: a completion credited to a robot.
    assert!(
        fin["completions"]
            .as_array()
            .unwrap()
            .iter()
            .any(|c| c["by"]
                .as_array()
                .unwrap()
                .iter()
                .any(|a| a.as_str().unwrap().starts_with("robot"))),
        "{fin}"
    );
    assert_eq!(
        last_intent["humans"].as_array().map(Vec::len),
        Some(2),
        "{last_intent}"
    );
    assert_eq!(
        last_intent["robots"].as_array().map(Vec::len),
        Some(2),
        "{last_intent}"
    );
}
