//! `coplan ros …`: the ROS 2 bridge from the command line — the planner node, the simulated
//! world node, the latency probe, and the topic table.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use coplan_core::intent::Policy;
use coplan_ros::config::{parse_domain, Durability, Reliability};
use coplan_ros::latency::{probe, ProbeOptions};
use coplan_ros::planner::node::run_planner;
use coplan_ros::planner::PlannerOptions;
use coplan_ros::simnode::{run_sim, SimOptions};
use coplan_ros::{RosConfig, RosError};
use coplan_sim::Pattern;

use crate::exit::BadInput;
use crate::files::{load_scene, read_input};
use crate::plan::{model, LlmArgs, SessionArgs};

/// `coplan ros` subcommands.
#[derive(Subcommand, Debug)]
pub enum RosCmd {
    /// The planner node: mode 1 (instruction and answers in, questions and the plan per leg
    /// out) with --scene, mode 2 (human pose in, belief and goal out at the pose rate) with
    /// --layout; both at once is allowed (a mode-1 mission owns the goal while it is flown).
    Planner(Box<PlannerArgs>),
    /// The simulated world node: publishes the robot's and the human's poses and the task
    /// status at 100 Hz and flies the robot along published paths and to published goals.
    Sim(SimArgs),
    /// Time human pose → goal through a running planner (started with --layout): prints
    /// percentiles in milliseconds as JSON.
    Latency(LatencyArgs),
    /// Print the topic table (name, type, QoS) after --ros-config and --remap, as markdown.
    Topics(CommonArgs),
}

/// Options every ROS command shares.
#[derive(Args, Debug)]
pub struct CommonArgs {
    /// ROS domain id [env: ROS_DOMAIN_ID, else 0].
    #[arg(long)]
    domain: Option<String>,
    /// The configuration: a ROS 2 parameters file (`.yaml`, the `ros__parameters` layout; any
    /// parameter of the node) or, deprecated, a JSON file of topic names, QoS, frame, height and
    /// domain (see docs/ros2.md). ROS 2 arguments are taken too: `--ros-args -p name:=value -r
    /// from:=to --params-file FILE`.
    #[arg(long)]
    ros_config: Option<PathBuf>,
    /// The node's name in the ROS graph (`-r __node:=NAME`) [default: planner, sim, …].
    #[arg(long)]
    node_name: Option<String>,
    /// The node's namespace (`-r __ns:=/NS`) [default: /coplan]. Topic names are absolute.
    #[arg(long)]
    node_namespace: Option<String>,
    /// One configuration field as JSON, from a ROS parameter (internal: see `--ros-args`).
    #[arg(long, hide = true)]
    config_json: Vec<String>,
    /// Rename a topic: KEY:=/name (repeatable), e.g. --remap goal:=/uav1/goal.
    #[arg(long)]
    remap: Vec<String>,
    /// The frame of every pose and path [default: map].
    #[arg(long)]
    frame: Option<String>,
    /// Stop after this many seconds (default: run until interrupted).
    #[arg(long)]
    duration: Option<f64>,
}

impl CommonArgs {
    fn config(&self) -> Result<RosConfig> {
        let mut c = RosConfig::from_env().map_err(BadInput::wrap)?;
        if let Some(p) = &self.ros_config {
            let text = read_input(p)?;
            c.apply_file(&text, &p.display().to_string())
                .map_err(BadInput::wrap)?;
            eprintln!(
                "coplan ros: the JSON configuration file is deprecated; use a ROS 2 parameters \
                 file (--ros-config FILE.yaml or --ros-args --params-file FILE.yaml, see \
                 docs/ros2.md)"
            );
        }
        for j in &self.config_json {
            c.apply_file(j, "a ROS parameter").map_err(BadInput::wrap)?;
        }
        if let Some(n) = &self.node_name {
            c.node_name = Some(n.clone());
        }
        if let Some(n) = &self.node_namespace {
            c.node_namespace = Some(n.clone());
        }
        if let Some(d) = &self.domain {
            let d = parse_domain(d, "--domain").map_err(BadInput::wrap)?;
            c.set_domain(d).map_err(BadInput::wrap)?;
        }
        for r in &self.remap {
            c.remap(r).map_err(BadInput::wrap)?;
        }
        if let Some(f) = &self.frame {
            c.frame = f.clone();
        }
        c.validate().map_err(BadInput::wrap)?;
        if let Some(d) = self.duration {
            if !(d.is_finite() && d > 0.0) {
                return Err(BadInput::msg(format!(
                    "--duration must be a positive number of seconds, got {d}"
                )));
            }
        }
        Ok(c)
    }

    /// Stops the node after `--duration`, or on SIGINT or SIGTERM (so a recording is finished
    /// and the node leaves cleanly on Ctrl-C or `kill`).
    fn stopper(&self) -> impl FnMut() -> bool {
        let until = self.duration;
        let start = Instant::now();
        let signalled = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
            // Without the handler the signal keeps its default action: the node just ends.
            let _ = signal_hook::flag::register(sig, std::sync::Arc::clone(&signalled));
        }
        move || {
            signalled.load(std::sync::atomic::Ordering::Relaxed)
                || until.is_some_and(|d| start.elapsed().as_secs_f64() >= d)
        }
    }
}

/// `coplan ros planner` arguments.
#[derive(Args, Debug)]
pub struct PlannerArgs {
    #[command(flatten)]
    common: CommonArgs,
    /// The scene (mode 1); it can also arrive later on the scene topic.
    #[arg(long)]
    scene: Option<PathBuf>,
    /// The task layout (mode 2), as for `coplan sim`.
    #[arg(long)]
    layout: Option<PathBuf>,
    /// Mode-2 policy: proposed (the paper's intent-aware rules), noncoop (nearest task) or
    /// lookahead (least expected time to finish everything; docs/intent.md).
    #[arg(long, default_value = "proposed", value_parser = crate::params::names::<Policy>(Policy::NAMES))]
    policy: Policy,
    /// The mode-2 belief's parameters and τ_intent.
    #[command(flatten)]
    intent: crate::params::IntentArgs,
    #[command(flatten)]
    session: SessionArgs,
    /// How long a question waits for an answer before the session gives up, seconds.
    #[arg(long, default_value_t = 300.0)]
    answer_timeout: f64,
    /// How close the robot must come to a leg's end for the next leg, metres.
    #[arg(long, default_value_t = 0.25)]
    arrive_radius: f64,
    /// Beyond the paper: in mode 2, keep every goal at least this far from the human's pose,
    /// metres (a goal nearer moves onto the circle of that radius around the human, at its
    /// point nearest the goal); must be below the layout's completion radius. 0: the paper's
    /// goal, the task's point, even with the human standing on it.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    human_clearance: f64,
    /// Stamp plans, paths and mission goals with the time on /clock (0 until it is heard), as a
    /// ROS node with use_sim_time does (pair with `coplan ros sim --use-sim-time`); mode-2 goals
    /// always carry their human pose's stamp.
    #[arg(long)]
    use_sim_time: bool,
    /// Mode 2, beyond the paper: the question goes out on the question topic and its answer
    /// comes on the answer topic.
    #[command(flatten)]
    ask: crate::mode2::AskRuleArgs,
    /// Mode-2 watchdog: hold the robot when no human pose arrived for this long, seconds
    /// [default: 0.5, or the config file's human_timeout].
    #[arg(long, allow_negative_numbers = true)]
    human_timeout: Option<f64>,
    /// Mode-2 watchdog: hold the robot (and plan no goal from its old pose) when no robot pose
    /// arrived for this long, seconds [default: 0.5, or the config file's robot_timeout].
    #[arg(long, allow_negative_numbers = true)]
    robot_timeout: Option<f64>,
    /// Record every message the planner receives and publishes, by the file's extension:
    /// `.mcap` (MCAP with ROS 2 schemas, CDR payloads; `ros2 bag` and Foxglove open it) or
    /// `.jsonl` (one JSON object a message). Finished when the node stops (--duration, Ctrl-C
    /// or SIGTERM).
    #[arg(long)]
    record: Option<PathBuf>,
    #[command(flatten)]
    llm: LlmArgs,
}

/// `coplan ros sim` arguments.
#[derive(Args, Debug)]
pub struct SimArgs {
    #[command(flatten)]
    common: CommonArgs,
    /// The layout (tasks, starts, obstacles), as for `coplan sim`.
    #[arg(long)]
    layout: PathBuf,
    /// The human's behaviour, or `still` for a human standing at its start.
    #[arg(long, default_value = "rational-a", value_parser = ["rational-a", "rational-b", "ambiguous", "still"])]
    human: String,
    /// Operator profile (1 or 2).
    #[arg(long, default_value_t = 1)]
    operator: u8,
    /// Seed of the human model.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Withhold the human's pose from START for SECONDS of simulated time (a tracker dropout,
    /// for testing a planner's watchdog): START,SECONDS.
    #[arg(long)]
    human_pose_outage: Option<String>,
    /// Exit when every task is done (prints the episode's result as JSON).
    #[arg(long)]
    exit_when_done: bool,
    /// Stamp every message with the simulated time (the time on /clock, from 0) instead of the
    /// wall clock, as a ROS simulator does for nodes with use_sim_time.
    #[arg(long)]
    use_sim_time: bool,
}

/// `coplan ros latency` arguments.
#[derive(Args, Debug)]
pub struct LatencyArgs {
    #[command(flatten)]
    common: CommonArgs,
    /// Poses to time.
    #[arg(long, default_value_t = 2000)]
    samples: usize,
    /// Pose rate, Hz.
    #[arg(long, default_value_t = 100.0)]
    rate: f64,
    /// Longest wait for the first goal (discovery), seconds.
    #[arg(long, default_value_t = 30.0)]
    discovery_timeout: f64,
    /// The robot's position x,y.
    #[arg(long, default_value = "4.0,-2.2", allow_hyphen_values = true)]
    robot: String,
    /// The human walks back and forth between two points: x1,y1,x2,y2.
    #[arg(long, default_value = "9.0,2.2,0.5,0.5", allow_hyphen_values = true)]
    walk: String,
}

fn numbers(s: &str, n: usize, flag: &str) -> Result<Vec<f64>> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .ok()
        .filter(|v: &Vec<f64>| v.len() == n && v.iter().all(|x| x.is_finite()))
        .ok_or_else(|| {
            BadInput::msg(format!("{flag} {s}: expected {n} comma-separated numbers"))
        })?;
    Ok(v)
}

fn dds_error(e: RosError) -> anyhow::Error {
    match e {
        RosError::Config { .. } | RosError::Scene(_) | RosError::Layout(_) => BadInput::wrap(e),
        other => anyhow::Error::new(other),
    }
}

/// Runs `coplan ros …`.
pub fn run(cmd: &RosCmd) -> Result<()> {
    // RustDDS logs through `log`: RUST_LOG=rustdds=info shows discovery and matching.
    if std::env::var_os("RUST_LOG").is_some() {
        let _ = env_logger::try_init();
    }
    match cmd {
        RosCmd::Planner(a) => planner(a),
        RosCmd::Sim(a) => sim(a),
        RosCmd::Latency(a) => latency(a),
        RosCmd::Topics(a) => topics(a),
    }
}

fn planner(a: &PlannerArgs) -> Result<()> {
    let mut config = a.common.config()?;
    if let Some(t) = a.human_timeout {
        config.human_timeout = t;
        config.validate().map_err(|_| {
            BadInput::msg(format!(
                "--human-timeout must be a positive number of seconds, got {t}"
            ))
        })?;
    }
    if let Some(t) = a.robot_timeout {
        config.robot_timeout = t;
        config.validate().map_err(|_| {
            BadInput::msg(format!(
                "--robot-timeout must be a positive number of seconds, got {t}"
            ))
        })?;
    }
    let scene = a.scene.as_deref().map(load_scene).transpose()?;
    let layout = a
        .layout
        .as_deref()
        .map(crate::mode2::load_layout)
        .transpose()?;
    if let Some(l) = layout.as_ref().filter(|l| l.is_team()) {
        return team_planner(a, &config, l, scene.is_some());
    }
    if scene.is_none() && layout.is_none() {
        eprintln!(
            "coplan ros planner: no --scene or --layout: waiting for a scene on the scene topic"
        );
    }
    let options = PlannerOptions {
        scene,
        layout,
        policy: a.policy,
        intent: a.intent.params()?,
        session: a.session.config()?,
        model: model(&a.llm)?,
        answer_timeout: a.answer_timeout,
        arrive_radius: a.arrive_radius,
        human_clearance: a.human_clearance,
        ask: a.ask.params()?,
        use_sim_time: a.use_sim_time,
    };
    let record = a
        .record
        .as_deref()
        .map(coplan_record::Recording::create)
        .transpose()
        .map_err(BadInput::wrap)?;
    run_planner(&config, options, record, a.common.stopper()).map_err(dds_error)
}

/// `coplan ros planner --layout` on a team layout (issue 38): the team planner over per-agent
/// topics; the one-robot planner's features it lacks are refused naming their flags.
fn team_planner(
    a: &PlannerArgs,
    config: &coplan_ros::RosConfig,
    layout: &coplan_sim::Layout,
    scene: bool,
) -> Result<()> {
    let unsupported = [
        ("--scene", scene),
        ("--ask", a.ask.params()?.is_some()),
        ("--human-clearance", a.human_clearance > 0.0),
        ("--record", a.record.is_some()),
    ];
    if let Some((flag, _)) = unsupported.iter().find(|(_, on)| *on) {
        return Err(BadInput::msg(format!(
            "{flag}: not available with a team layout (several humans or robots) yet"
        )));
    }
    coplan_ros::planner::team::run_team_planner(
        config,
        layout,
        a.policy,
        a.intent.params()?,
        a.common.stopper(),
    )
    .map_err(dds_error)
}

fn sim(a: &SimArgs) -> Result<()> {
    let config = a.common.config()?;
    let layout = crate::mode2::load_layout(&a.layout)?;
    if coplan_sim::operator(a.operator).is_none() {
        return Err(BadInput::msg(format!(
            "--operator {}: the operators are 1 and 2",
            a.operator
        )));
    }
    let outage = match &a.human_pose_outage {
        Some(s) => {
            let v = numbers(s, 2, "--human-pose-outage")?;
            if v[0] < 0.0 || v[1] <= 0.0 {
                return Err(BadInput::msg(format!(
                    "--human-pose-outage {s}: START must be ≥ 0 and SECONDS > 0"
                )));
            }
            Some((v[0], v[1]))
        }
        None => None,
    };
    let options = SimOptions {
        layout,
        // `still` is the one name that is not a behaviour pattern: no pattern, no motion.
        pattern: match a.human.as_str() {
            "still" => None,
            name => Some(name.parse::<Pattern>().map_err(BadInput::wrap)?),
        },
        operator: a.operator,
        seed: a.seed,
        outage,
        exit_when_done: a.exit_when_done,
        use_sim_time: a.use_sim_time,
    };
    let result = if options.layout.is_team() {
        if options.outage.is_some() {
            return Err(BadInput::msg(
                "--human-pose-outage: not available with a team layout (several humans or robots) yet"
                    .into(),
            ));
        }
        coplan_ros::teamsim::run_team_sim(&config, &options, a.common.stopper())
    } else {
        run_sim(&config, &options, a.common.stopper())
    }
    .map_err(dds_error)?;
    crate::files::print(&result)
}

fn latency(a: &LatencyArgs) -> Result<()> {
    let config = a.common.config()?;
    let r = numbers(&a.robot, 2, "--robot")?;
    let w = numbers(&a.walk, 4, "--walk")?;
    if a.samples == 0 {
        return Err(BadInput::msg("--samples must be at least 1".into()));
    }
    if !(a.rate.is_finite() && a.rate > 0.0 && a.rate <= 10_000.0) {
        return Err(BadInput::msg(format!(
            "--rate must be in (0, 10000] Hz, got {}",
            a.rate
        )));
    }
    let report = probe(
        &config,
        &ProbeOptions {
            samples: a.samples,
            rate_hz: a.rate,
            discovery_timeout: a.discovery_timeout,
            robot: [r[0], r[1]],
            walk: ([w[0], w[1]], [w[2], w[3]]),
        },
    )
    .map_err(dds_error)?;
    crate::files::print(&serde_json::to_value(&report).context("encoding the report")?)
}

fn topics(a: &CommonArgs) -> Result<()> {
    let c = a.config()?;
    let mut out = String::from("| key | topic (DDS name) | type | QoS |\n|---|---|---|---|\n");
    for (k, t) in c.topics() {
        let ty = coplan_ros::config::message_type(k);
        let qos = format!(
            "{}, {}, depth {}",
            match t.reliability {
                Reliability::Reliable => "reliable",
                Reliability::BestEffort => "best-effort",
            },
            match t.durability {
                Durability::Volatile => "volatile",
                Durability::TransientLocal => "transient-local",
            },
            t.depth
        );
        out.push_str(&format!(
            "| `{}` | `{}` (`rt{}`) | `{}` | {} |\n",
            k.name(),
            t.name,
            t.name,
            ty,
            qos
        ));
    }
    print!("{out}");
    Ok(())
}
