//! `coplan`: the command-line front of the coplan planner.
//!
//! A thin layer over `coplan-core`: it reads files (or standard input for `-`), calls the core,
//! prints JSON on standard output and human messages on standard error, and maps failures to
//! exit codes (see [`exit`]).

// The doc comments on the argument types are clap's help text: `[ids]` is JSON, not a link,
// and URLs are printed as text.
#![allow(rustdoc::broken_intra_doc_links, rustdoc::bare_urls)]

mod bench;
mod exit;
mod json;
mod mode2;
mod params;
mod perception;
mod plan;
mod progress;
#[cfg(feature = "ros")]
mod ros;
#[cfg(feature = "ros")]
mod rosargs;
mod serve;
mod terminal;

use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};
use coplan_core::policy::{
    DEFAULT_MAX_SEARCH_STEPS, DEFAULT_MAX_TABLE_ENTRIES, DEFAULT_MAX_TREE_NODES,
};
use coplan_core::{
    execute, plan_leg, Endpoint, Method, Mission, PlanLimits, Problem, Scene, ScriptedSource,
    Solver,
};
use serde_json::{json, Value};

use crate::exit::{BadInput, NoSafePath};

/// Human–robot joint planning: ask only the questions whose answers change the plan.
///
/// Commands print JSON on standard output (`plan` a readable summary unless --json, `bench`
/// markdown tables, `intent` one JSON line per row, `serve` its URL on standard error, `map
/// synth` files); progress, questions, warnings and errors go to standard error. A file argument of `-` reads standard input. Exit codes: 0 success, 1 internal or I/O
/// failure (a missing file included), 2 bad input (the message names the field or value), 3 no
/// safe path exists, 4 the operator's answers could not be understood.
#[derive(Parser, Debug)]
#[command(name = "coplan", version, about, long_about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// List the candidate paths to a target with the uncertain objects each assumes passable.
    ///
    /// Prints {"candidates": [{"cost", "length", "hypothesis": [ids], "waypoints"}], "priors":
    /// {id: p}, "pruned": [ids]}. `cost` is the grid path cost in metres (what orders the
    /// candidates), `length` the length of the smoothed waypoint path. Uncertain objects that no
    /// candidate assumes are listed under "pruned": they cannot change the plan.
    Candidates(CandidatesArgs),
    /// Compute the optimal query policy for a candidate set (the output of `candidates`).
    ///
    /// Reads {"candidates": [{"cost", "hypothesis": [ids]}], "priors": {id: p}} and prints
    /// {"expected_cost", "exact", "policy"}. The policy is a tree: {"ask": [ids], "cost",
    /// "answers": [{"passable": [ids], "blocked": [ids], "probability", "then": subtree}]},
    /// ending in {"result": {"candidate": index, "cost", "hypothesis"}} or {"result": null} (no
    /// safe path). Answer patterns that lead to the same continuation are merged, so an object
    /// missing from a pattern does not matter there.
    Policy(PolicyArgs),
    /// Plan a mission and run the query policy: questions on the terminal, or answers from a
    /// truth file; prints the final paths and the interaction cost.
    ///
    /// Give `--to` once per leg: `--to black-box --to person --to start` flies start → black box
    /// → person → back to the start, solving the legs jointly (an object on two routes is asked
    /// about once). Each answer is y (passable), n (blocked) or ? (unknown: treated as blocked,
    /// never asked again).
    Navigate(NavigateArgs),
    /// Mode 1 end to end: an instruction in words → plan prototype → target grounding →
    /// clarification dialogue → waypoint plan. Questions on the terminal, or answered from a
    /// truth file (--answers), or replayed from a recording (--replay).
    Plan(Box<plan::PlanCmd>),
    /// Reproduce the paper's experiments: `bench mode1` (the scenario suite against the
    /// baselines) and `bench mode2` (the cooperation suite); markdown tables on stdout, and with
    /// --out DIR results.json, markdown and SVG plots.
    #[command(subcommand)]
    Bench(bench::BenchCmd),
    /// Perception: `map build` fuses RGB-D frames and detections into a scene file; `map query`
    /// ranks a scene's objects for a prompt.
    #[command(subcommand)]
    Map(perception::MapCmd),
    /// The web interface: map, dialogue with voice, cooperation view (see docs/api.md). Prints
    /// the URL with its access token.
    Serve(serve::ServeCmd),
    /// Replay a human trajectory through the intent belief (mode 2); one JSON line per row:
    /// {"t", "belief": {task: p}, "human_intent", "confidence"}.
    Intent(mode2::IntentCmd),
    /// Simulate one mode-2 episode at 100 Hz (robot and human sharing tasks) and print its
    /// metrics: completion time, distances, tasks with who did them, intent recognition.
    Sim(mode2::SimCmd),
    /// The ROS 2 bridge: `ros planner` and `ros sim` nodes over DDS, `ros latency`, `ros
    /// topics` (see docs/ros2.md).
    #[command(subcommand)]
    #[cfg(feature = "ros")]
    Ros(ros::RosCmd),
}

#[derive(Args, Debug)]
struct PlanningArgs {
    /// Largest grid allowed, in cells.
    #[arg(long, default_value_t = coplan_core::grid::DEFAULT_MAX_CELLS)]
    max_cells: u64,
    /// Largest hypothesis search allowed, in ⟨cell, hypothesis⟩ states.
    #[arg(long, default_value_t = coplan_core::search::DEFAULT_MAX_STATES)]
    max_states: u64,
}

impl PlanningArgs {
    fn limits(&self) -> PlanLimits {
        PlanLimits {
            max_cells: self.max_cells,
            max_states: self.max_states,
        }
    }
}

/// The cost parameters and the exact solver's budgets (`policy` and `navigate`).
#[derive(Args, Debug)]
struct PolicyCostArgs {
    #[command(flatten)]
    costs: params::CostArgs,
    /// Memory budget of the exact solver, in words of 8 bytes (its memo of states and
    /// expectations); past it the bounded policy (or, if it does not fit either, the greedy
    /// one) is used and the output says so.
    #[arg(long, default_value_t = DEFAULT_MAX_TABLE_ENTRIES)]
    max_table_entries: u64,
    /// Step budget of the exact search (a step is one batch weighed or one expectation
    /// expanded, about half a microsecond); past it the bounded policy is used, as past the
    /// memory budget, and the output says so.
    #[arg(long, default_value_t = DEFAULT_MAX_SEARCH_STEPS)]
    max_search_steps: u64,
}

impl PolicyCostArgs {
    fn solver<'p>(&self, problem: &'p Problem) -> Result<Solver<'p>> {
        Ok(Solver::new(problem, self.costs.costs()?)
            .map_err(BadInput::wrap)?
            .exact_limit(self.costs.exact_limit)
            .max_table_entries(self.max_table_entries)
            .max_search_steps(self.max_search_steps))
    }
}

#[derive(Args, Debug)]
struct CandidatesArgs {
    /// The scene file (JSON, see docs/scene-format.md), or - for standard input.
    #[arg(long)]
    scene: PathBuf,
    /// The target: an object id, `start` (the robot's start), or a point `x,y` in metres.
    #[arg(long, allow_hyphen_values = true)]
    to: String,
    /// Where to start: an object id or `x,y`; defaults to the robot's start.
    #[arg(long, allow_hyphen_values = true)]
    from: Option<String>,
    #[command(flatten)]
    planning: PlanningArgs,
}

#[derive(Args, Debug)]
struct PolicyArgs {
    /// The candidate set (JSON, the output of `coplan candidates`), or - for standard input.
    #[arg(long)]
    candidates: PathBuf,
    #[command(flatten)]
    costs: PolicyCostArgs,
    /// Cap on the nodes of the printed policy tree; deeper parts print as {"truncated": true}.
    #[arg(long, default_value_t = DEFAULT_MAX_TREE_NODES)]
    max_tree_nodes: usize,
}

#[derive(Args, Debug)]
struct NavigateArgs {
    /// The scene file (JSON), or - for standard input.
    #[arg(long)]
    scene: PathBuf,
    /// A target per leg: an object id, `start`, or `x,y`. Repeat for a multi-leg mission.
    #[arg(long, required = true, allow_hyphen_values = true)]
    to: Vec<String>,
    /// Where the first leg starts: an object id or `x,y`; defaults to the robot's start.
    #[arg(long, allow_hyphen_values = true)]
    from: Option<String>,
    /// Answer from a truth file {"object id": true|false} instead of asking on the terminal.
    /// Objects it does not mention are answered "unknown".
    #[arg(long)]
    truth: Option<PathBuf>,
    #[command(flatten)]
    costs: PolicyCostArgs,
    #[command(flatten)]
    planning: PlanningArgs,
}

/// The whole command-line interface, for introspection (the ROS parameter names).
#[cfg(feature = "ros")]
pub(crate) fn command() -> clap::Command {
    <Cli as clap::CommandFactory>::command()
}

fn main() -> ExitCode {
    // `coplan ros …` also takes ROS 2's own arguments (--ros-args, parameter files).
    #[cfg(feature = "ros")]
    let argv = match rosargs::expand(std::env::args().collect()) {
        Ok(a) => a,
        Err(e) => return exit::report(&e),
    };
    #[cfg(not(feature = "ros"))]
    let argv: Vec<String> = std::env::args().collect();
    let cli = Cli::parse_from(argv);
    let result = match &cli.command {
        Command::Candidates(a) => candidates(a),
        Command::Policy(a) => policy(a),
        Command::Navigate(a) => navigate(a),
        Command::Plan(a) => plan::plan(a),
        Command::Bench(a) => bench::bench(a),
        Command::Map(a) => perception::map(a),
        Command::Serve(a) => serve::serve(a),
        Command::Intent(a) => mode2::intent(a),
        Command::Sim(a) => mode2::sim(a),
        #[cfg(feature = "ros")]
        Command::Ros(c) => ros::run(c),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => exit::report(&e),
    }
}

/// Reads a file, or standard input for `-`. A file that is missing or unreadable is an I/O
/// failure (exit 1); one that is not UTF-8 text is bad input (exit 2).
fn read_input(path: &Path) -> Result<String> {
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

fn load_scene(path: &Path) -> Result<Scene> {
    let text = read_input(path)?;
    Scene::from_json(&text)
        .map_err(BadInput::wrap)
        .with_context(|| format!("scene {}", path.display()))
}

/// A clap value parser for a list of names, each read by the type's `FromStr` (so the library
/// owns the names and `--help` lists them).
pub(crate) fn names<T>(
    names: &'static [&'static str],
) -> impl clap::builder::TypedValueParser<Value = T>
where
    T: std::str::FromStr + Clone + Send + Sync + 'static,
    T::Err: std::fmt::Debug,
{
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(names)
        .map(|s| s.parse::<T>().expect("every listed name parses"))
}

fn endpoint(scene: &Scene, text: &str, flag: &str) -> Result<Endpoint> {
    Endpoint::parse(scene, text)
        .map_err(BadInput::wrap)
        .with_context(|| format!("--{flag} {text}: not an object id, `start`, or x,y"))
}

fn print(v: &Value) -> Result<()> {
    use std::io::Write;
    let text = serde_json::to_string_pretty(v).context("encoding output")?;
    let mut out = std::io::stdout().lock();
    match writeln!(out, "{text}").and_then(|()| out.flush()) {
        // A closed pipe (`coplan … | head`) is the reader's choice, not a failure.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r.context("writing standard output"),
    }
}

fn candidates(a: &CandidatesArgs) -> Result<()> {
    let scene = load_scene(&a.scene)?;
    let from = match &a.from {
        Some(f) => endpoint(&scene, f, "from")?,
        None => Endpoint::Point(scene.robot.start),
    };
    let to = endpoint(&scene, &a.to, "to")?;
    let leg = plan_leg(&scene, from, to, a.planning.limits()).map_err(BadInput::wrap)?;
    print(&serde_json::to_value(
        coplan_core::wire::LegCandidates::new(&scene, &leg),
    )?)
}

/// Says on standard error which policy stands in for the exact one, and why.
fn report_fallback(method: &Method) {
    match method {
        Method::Exact => {}
        Method::Bounded(why) => eprintln!(
            "coplan: using the bounded policy (with a certified lower bound on the optimum): {why}"
        ),
        Method::Greedy(why) => eprintln!("coplan: using the greedy policy: {why}"),
    }
}

fn policy(a: &PolicyArgs) -> Result<()> {
    let text = read_input(&a.candidates)?;
    let input = json::CandidateInput::parse(&text)
        .map_err(BadInput::wrap_anyhow)
        .with_context(|| format!("candidates {}", a.candidates.display()))?;
    let (problem, order) = input.problem().map_err(BadInput::wrap)?;
    let mut solver = a.costs.solver(&problem)?;
    let belief = problem.initial_belief();
    let expected = solver.solve(belief);
    let lower_bound = solver.lower_bound(belief);
    let tree = solver.tree(belief, a.max_tree_nodes);
    let mut out = json!({
        "expected_cost": expected,
        "exact": matches!(solver.method(), Method::Exact),
        "policy": json::policy_tree(&problem, &tree, &|_, c| input.result(order[c])),
    });
    if let Some(mu) = solver.costs().distance {
        out["distance_cost"] = json!(mu);
    }
    json::add_bound(&mut out, expected, lower_bound);
    let (policy_from, bound_from) = solver.certificate_sources();
    out["certificate"] = json!({"policy": policy_from, "lower_bound": bound_from});
    report_fallback(solver.method());
    if let Some(why) = solver.method().fallback_reason() {
        out["fallback"] = json!(why);
    }
    print(&out)
}

fn navigate(a: &NavigateArgs) -> Result<()> {
    let scene = load_scene(&a.scene)?;
    let mut route = vec![match &a.from {
        Some(f) => endpoint(&scene, f, "from")?,
        None => Endpoint::Point(scene.robot.start),
    }];
    for t in &a.to {
        route.push(endpoint(&scene, t, "to")?);
    }
    let truth = match &a.truth {
        Some(p) => Some(load_truth(&scene, p)?),
        None => None,
    };
    let mission = Mission::plan(&scene, &route, a.planning.limits()).map_err(BadInput::wrap)?;
    for (i, leg) in mission.legs.iter().enumerate() {
        if leg.set.candidates.is_empty() {
            return Err(NoSafePath(format!(
                "leg {} ({} → {}) has no path even if every uncertain object were passable",
                i + 1,
                leg.from.label(&scene),
                leg.to.label(&scene)
            ))
            .into());
        }
    }
    let mut solver = a.costs.solver(&mission.problem)?;
    let expected = solver.solve(mission.problem.initial_belief());
    let lower_bound = solver.lower_bound(mission.problem.initial_belief());
    report_fallback(solver.method());
    let run = match truth {
        Some(t) => {
            execute(&mut solver, &mut ScriptedSource::new(t)).map_err(|e| anyhow::anyhow!("{e}"))?
        }
        None => execute(&mut solver, &mut terminal::TerminalSource::new(&scene))
            .context("running the query policy")?,
    };
    let out = json::navigation(
        &scene,
        &mission,
        &run,
        expected,
        lower_bound,
        solver.method(),
        solver.costs().distance,
    );
    print(&out)?;
    let failed: Vec<String> = run
        .outcomes
        .iter()
        .enumerate()
        .filter(|(_, o)| o.is_none())
        .map(|(i, _)| {
            let leg = &mission.legs[i];
            format!(
                "leg {} ({} → {})",
                i + 1,
                leg.from.label(&scene),
                leg.to.label(&scene)
            )
        })
        .collect();
    if !failed.is_empty() {
        return Err(NoSafePath(format!(
            "no safe path under the answers given for {}",
            failed.join(", ")
        ))
        .into());
    }
    Ok(())
}

fn load_truth(scene: &Scene, path: &Path) -> Result<BTreeMap<String, bool>> {
    let text = read_input(path)?;
    json::parse_truth(scene, &text)
        .map_err(|e| match e {
            json::TruthError::Parse(m) => BadInput::msg(m),
            json::TruthError::Unknown(e) => BadInput::wrap(e),
        })
        .with_context(|| format!("truth file {}", path.display()))
}
