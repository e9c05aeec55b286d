//! `coplan candidates`, `coplan policy` and `coplan navigate`: the mode-1 planner's steps one
//! at a time (a leg's candidate paths, the query policy over a candidate set, a mission planned
//! and its policy run with answers from the terminal or a truth file), each printing JSON.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;
use coplan_core::policy::{
    DEFAULT_MAX_SEARCH_STEPS, DEFAULT_MAX_TABLE_ENTRIES, DEFAULT_MAX_TREE_NODES,
};
use coplan_core::{
    execute, plan_leg, Endpoint, Method, Mission, PlanLimits, Problem, Scene, ScriptedSource,
    Solver,
};
use serde_json::json;

use crate::exit::{plan_error, BadInput, NoSafePath};
use crate::files::{load_scene, print, read_input};
use crate::{json, params, terminal};

#[derive(Args, Debug)]
struct PlanningArgs {
    /// Largest grid allowed, in cells.
    #[arg(long, default_value_t = coplan_core::grid::DEFAULT_MAX_CELLS)]
    max_cells: u64,
    /// Largest hypothesis search allowed, in ⟨cell, hypothesis⟩ states.
    #[arg(long, default_value_t = coplan_core::search::DEFAULT_MAX_STATES)]
    max_states: u64,
    #[command(flatten)]
    stand_off: crate::params::StandOffArgs,
}

impl PlanningArgs {
    fn limits(&self) -> Result<PlanLimits> {
        self.stand_off.apply(PlanLimits {
            max_cells: self.max_cells,
            max_states: self.max_states,
            ..PlanLimits::default()
        })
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
pub(crate) struct CandidatesArgs {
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
pub(crate) struct PolicyArgs {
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
pub(crate) struct NavigateArgs {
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

fn endpoint(scene: &Scene, text: &str, flag: &str) -> Result<Endpoint> {
    Endpoint::parse(scene, text)
        .map_err(BadInput::wrap)
        .with_context(|| format!("--{flag} {text}: not an object id, `start`, or x,y"))
}

pub(crate) fn candidates(a: &CandidatesArgs) -> Result<()> {
    let scene = load_scene(&a.scene)?;
    let from = match &a.from {
        Some(f) => endpoint(&scene, f, "from")?,
        None => Endpoint::Point(scene.robot.start),
    };
    let to = endpoint(&scene, &a.to, "to")?;
    let leg = plan_leg(&scene, from, to, a.planning.limits()?).map_err(plan_error)?;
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

pub(crate) fn policy(a: &PolicyArgs) -> Result<()> {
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
    out["certificate"] = json!({"policy": policy_from, "lower_bound": bound_from,
        "gap_from": solver.gap_side()});
    report_fallback(solver.method());
    if let Some(why) = solver.method().fallback_reason() {
        out["fallback"] = json!(why);
    }
    print(&out)
}

pub(crate) fn navigate(a: &NavigateArgs) -> Result<()> {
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
    let mission = Mission::plan(&scene, &route, a.planning.limits()?).map_err(plan_error)?;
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
    crate::json::parse_truth(scene, &text)
        .map_err(|e| match e {
            crate::json::TruthError::Parse(m) => BadInput::msg(m),
            crate::json::TruthError::Unknown(e) => BadInput::wrap(e),
        })
        .with_context(|| format!("truth file {}", path.display()))
}
