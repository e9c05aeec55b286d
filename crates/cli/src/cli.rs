//! The command line's shape: the `coplan` command and its subcommands (clap), whose doc
//! comments are the help text. Each subcommand's arguments live with the module that runs it.

use clap::{Parser, Subcommand};

use crate::navigate::{CandidatesArgs, NavigateArgs, PolicyArgs};
#[cfg(feature = "ros")]
use crate::ros;
use crate::{bench, mode2, perception, plan, serve};

/// Human–robot joint planning: ask only the questions whose answers change the plan.
///
/// Commands print JSON on standard output (`plan` a readable summary unless --json, `bench`
/// markdown tables, `intent` one JSON line per row, `serve` its URL on standard error, `map
/// synth` files); progress, questions, warnings and errors go to standard error. A file argument of `-` reads standard input. Exit codes: 0 success, 1 internal or I/O
/// failure (a missing file included), 2 bad input (the message names the field or value), 3 no
/// safe path exists, 4 the operator's answers could not be understood.
#[derive(Parser, Debug)]
#[command(name = "coplan", version, about, long_about)]
pub(crate) struct Cli {
    #[command(subcommand)]
    pub(crate) command: Command,
}

#[derive(Subcommand, Debug)]
pub(crate) enum Command {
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

/// The whole command-line interface, for introspection (the ROS parameter names).
#[cfg(feature = "ros")]
pub(crate) fn command() -> clap::Command {
    <Cli as clap::CommandFactory>::command()
}
