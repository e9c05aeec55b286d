//! `coplan bench mode1` and `coplan bench mode2`: the paper's experiments, as tables on standard
//! output and, with `--out DIR`, `results.json`, markdown and SVG plots.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use coplan_bench::mode2::Suite;
use coplan_bench::team::TeamSuite;
use coplan_bench::{mode1, mode2, plot};
use coplan_sim::HumanModel;
use serde_json::{json, Value};

use crate::exit::BadInput;
use crate::progress::Progress;

/// `coplan bench` subcommands.
#[derive(Subcommand, Debug)]
pub enum BenchCmd {
    /// The mode-1 suite: passive, exhaustive, optimistic and proposed (λ1 = 10, λ2 = 1) on every
    /// scenario, several seeds each; optionally a random-scene sweep.
    Mode1(Mode1Args),
    /// The mode-2 suites: every layout × human behaviour × operator × human model, the
    /// baseline, the paper's rules and the look-ahead, with each configuration's hindsight
    /// ceiling (the best fixed robot task order).
    Mode2(Mode2Args),
}

/// Shared output flags.
#[derive(Args, Debug)]
pub struct OutArgs {
    /// Write results.json, the markdown tables and SVG plots into this folder.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Parallel jobs (default: the number of cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// No progress on standard error (a bar on a terminal, else a line every 5 s).
    #[arg(long)]
    quiet: bool,
}

/// `coplan bench mode1` arguments.
#[derive(Args, Debug)]
pub struct Mode1Args {
    /// Folder of scenario files.
    #[arg(long, default_value = "scenarios/mode1")]
    scenarios: PathBuf,
    /// Runs per scenario and method, with seeds 0..N (the offline backend must agree across
    /// them; disagreements are reported).
    #[arg(long, default_value_t = 5)]
    seeds: u64,
    /// Only the scenarios with these names (repeatable).
    #[arg(long)]
    only: Vec<String>,
    /// Also run N random scenes (2–8 uncertain objects, truths drawn from the priors).
    #[arg(long)]
    random: Option<usize>,
    /// Seed of the random-scene sweep.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Also sweep the price on distance: the proposed method on every scenario (seed 0) with
    /// `--distance-cost μ` for each μ given (comma-separated, e.g. 0.5,2,10,50,300) and with the
    /// paper's policy; a table of questions against path length, and `mode1-distance.svg`.
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "MU,MU,…",
        allow_negative_numbers = true
    )]
    distance_sweep: Vec<f64>,
    /// λ1, λ2, μ and the exact limit of every run (the sweep's μ replaces μ).
    #[command(flatten)]
    costs: crate::params::CostArgs,
    #[command(flatten)]
    stand_off: crate::params::StandOffArgs,
    #[command(flatten)]
    out: OutArgs,
}

/// `coplan bench mode2` arguments.
#[derive(Args, Debug)]
pub struct Mode2Args {
    /// Folder of layout files for the `shipped` suite.
    #[arg(long, default_value = "examples/layouts")]
    layouts: PathBuf,
    /// Suites to run (repeatable, or `all`): shipped (the layouts folder), random (50 random
    /// layouts, agents > 4 m apart), shared-start (50, the human 1 m from the robot); the team
    /// suites (beyond the paper; `team` for all three, not part of `all`): team-2h1r (2 humans,
    /// 1 robot), team-1h2r, team-2h2r (20 random layouts each, docs/mode2-seeds.md).
    #[arg(long, default_value = "shipped", value_parser = suite_name)]
    suite: Vec<String>,
    /// Human models to run (repeatable, or `all`): omniscient (knows every completion at once),
    /// sight (learns a task is done only within 2.5 m of it), give-way (defers an independent
    /// task the robot is clearly closer to), unreactive (learns a task is done only on it).
    #[arg(long, default_value = "omniscient", value_parser = model_name)]
    human_model: Vec<String>,
    /// The belief's parameters and τ_intent, for every episode.
    #[command(flatten)]
    intent: crate::params::IntentArgs,
    /// Seeds per configuration (1 gives the paper's 24 runs per method with 4 layouts).
    #[arg(long, default_value_t = 1)]
    repeat: usize,
    /// Seed of the random suites (the reported figures use the default; another seed gives a
    /// fresh set of layouts, e.g. to develop a policy without tuning it to the reported ones).
    #[arg(long, default_value_t = mode2::RANDOM_SEED)]
    random_seed: u64,
    /// Skip the hindsight ceiling (every fixed robot order of every configuration).
    #[arg(long)]
    no_ceiling: bool,
    /// Beyond the paper: with --ask, also run the belief-driven policies asking
    /// (`proposed+ask`, `lookahead+ask`).
    #[command(flatten)]
    ask: crate::mode2::AskRuleArgs,
    /// With --ask: also sweep the price of a question over these values (seconds,
    /// comma-separated, e.g. 0,0.5,1,2,4), each run like --question-cost; a table of
    /// questions against time saved per policy and human, and `mode2-ask-sweep-<suite>-<model>.svg`.
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "S,S,…",
        requires = "ask",
        allow_negative_numbers = true
    )]
    ask_prices: Vec<f64>,
    #[command(flatten)]
    out: OutArgs,
}

fn suite_name(s: &str) -> std::result::Result<String, String> {
    if s == "all" || s == "team" || Suite::NAMES.contains(&s) || TeamSuite::NAMES.contains(&s) {
        Ok(s.to_string())
    } else {
        Err(format!(
            "expected all, team or one of {}, {}",
            Suite::NAMES.join(", "),
            TeamSuite::NAMES.join(", ")
        ))
    }
}

/// The team suites `--suite` names (`team`: all three), in the order of [`TeamSuite::ALL`].
fn team_suites(given: &[String]) -> Vec<TeamSuite> {
    TeamSuite::ALL
        .into_iter()
        .filter(|t| given.iter().any(|g| g == "team" || g == t.name()))
        .collect()
}

fn model_name(s: &str) -> std::result::Result<String, String> {
    if s == "all" || HumanModel::NAMES.contains(&s) {
        Ok(s.to_string())
    } else {
        Err(format!(
            "expected all or one of {}",
            HumanModel::NAMES.join(", ")
        ))
    }
}

fn jobs(j: Option<usize>) -> usize {
    j.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1)
}

fn write(dir: &Path, name: &str, text: &str) -> Result<()> {
    let p = dir.join(name);
    std::fs::write(&p, text).with_context(|| format!("writing {}", p.display()))
}

/// Merges `key: value` into `dir/results.json`, keeping the other mode's results.
fn write_results(dir: &Path, key: &str, value: Value) -> Result<()> {
    let p = dir.join("results.json");
    let mut all: Value = std::fs::read_to_string(&p)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or_else(|| json!({}));
    if !all.is_object() {
        all = json!({});
    }
    all[key] = value;
    write(
        dir,
        "results.json",
        &serde_json::to_string_pretty(&all).context("encoding results")?,
    )
}

fn print_out(text: &str) -> Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r.context("writing standard output"),
    }
}

/// A missing folder or unreadable file is an I/O failure (exit 1), a malformed scenario or
/// layout bad input (exit 2).
fn bench_error(e: coplan_bench::BenchError) -> anyhow::Error {
    match e {
        e @ coplan_bench::BenchError::Io(_) => anyhow::Error::new(e),
        e => BadInput::wrap(e),
    }
}

/// Runs `coplan bench`.
pub fn bench(cmd: &BenchCmd) -> Result<()> {
    match cmd {
        BenchCmd::Mode1(a) => run_mode1(a),
        BenchCmd::Mode2(a) => run_mode2(a),
    }
}

/// `bench mode1`'s arguments checked and its scenarios loaded (those `--only` names).
fn mode1_scenarios(a: &Mode1Args) -> Result<Vec<mode1::Scenario>> {
    if a.seeds == 0 {
        return Err(BadInput::msg("--seeds must be at least 1".into()));
    }
    let mut scenarios = mode1::load_scenarios(&a.scenarios).map_err(bench_error)?;
    if !a.only.is_empty() {
        for n in &a.only {
            if !scenarios.iter().any(|s| &s.name == n) {
                return Err(BadInput::msg(format!(
                    "--only {n}: no such scenario in {}",
                    a.scenarios.display()
                )));
            }
        }
        scenarios.retain(|s| a.only.contains(&s.name));
    }
    if let Some(mu) = a
        .distance_sweep
        .iter()
        .find(|m| !m.is_finite() || **m < 0.0)
    {
        return Err(BadInput::msg(format!(
            "--distance-sweep: each μ must be a finite non-negative number, got {mu}"
        )));
    }
    Ok(scenarios)
}

fn run_mode1(a: &Mode1Args) -> Result<()> {
    let scenarios = mode1_scenarios(a)?;
    let seeds: Vec<u64> = (0..a.seeds).collect();
    let methods: Vec<String> = mode1::METHODS
        .iter()
        .map(|m| m.name().to_string())
        .collect();
    let sweep_points = if a.distance_sweep.is_empty() {
        0
    } else {
        a.distance_sweep.len() + 1
    };
    let total = scenarios.len() * methods.len() * seeds.len()
        + a.random.unwrap_or(0) * methods.len()
        + sweep_points * scenarios.len();
    let pb = Progress::new("bench mode1", "runs", total, a.out.quiet);
    let j = jobs(a.out.jobs);
    let base = coplan_dialogue::Config {
        costs: a.costs.costs()?,
        exact_limit: a.costs.exact_limit,
        limits: a.stand_off.apply(coplan_core::PlanLimits::default())?,
        ..coplan_dialogue::Config::default()
    };
    let runs = mode1::run_all(&scenarios, &mode1::METHODS, &seeds, &base, j, || pb.inc());
    let random_runs = match a.random {
        Some(n) => {
            let rs = mode1::random_scenarios(n, a.seed);
            mode1::run_all(&rs, &mode1::METHODS, &[0], &base, j, || pb.inc())
        }
        None => Vec::new(),
    };
    let sweep = if a.distance_sweep.is_empty() {
        Vec::new()
    } else {
        mode1::distance_sweep(&scenarios, &a.distance_sweep, &base, j, || pb.inc())
    };
    pb.finish();
    let rows = mode1::summarise(&runs, &methods);
    let disagree = mode1::disagreements(&runs);
    let errors: Vec<&mode1::Run> = runs
        .iter()
        .chain(&random_runs)
        .filter(|r| r.error.is_some())
        .collect();
    let mut md = suite_markdown(
        scenarios.len(),
        &methods,
        seeds.len(),
        &rows,
        &disagree,
        &runs,
        &errors,
    );
    let random_summary = random_section(a, &random_runs, &methods, &mut md);
    if !sweep.is_empty() {
        md.push_str(&format!(
            "\n## Mode 1: price on distance\n\nThe proposed method on the {} scenarios (seed 0) with `--distance-cost μ` (questions + μ × path, stop asking once a question is not worth it) and with the paper's policy.\n\n{}",
            scenarios.len(),
            mode1::sweep_table(&sweep)
        ));
    }
    print_out(&md)?;
    if let Some(dir) = &a.out.out {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        write_results(
            dir,
            "mode1",
            json!({"runs": runs, "summary": rows, "disagreements": disagree, "random": random_summary, "distance_sweep": sweep}),
        )?;
        if !sweep.is_empty() {
            plot::distance_sweep(&dir.join("mode1-distance.svg"), &sweep)
                .map_err(anyhow::Error::new)?;
        }
        write(dir, "mode1.md", &md)?;
        mode1_plots(dir, &rows)?;
    }
    Ok(())
}

/// The suite's table in markdown, with whether the seeds agree, where the proposed method
/// failed, and the runs that ended in an error.
fn suite_markdown(
    n_scenarios: usize,
    methods: &[String],
    n_seeds: usize,
    rows: &[mode1::Row],
    disagree: &[(String, String)],
    runs: &[mode1::Run],
    errors: &[&mode1::Run],
) -> String {
    let mut md = format!(
        "## Mode 1: scenario suite\n\n{} scenarios × {} methods × {} seeds, offline backend, λ1 = 10, λ2 = 1.\n\n{}\n",
        n_scenarios,
        methods.len(),
        n_seeds,
        mode1::table(rows)
    );
    md.push_str(&if disagree.is_empty() {
        format!("All {n_seeds} seeds agree on every scenario and method.\n")
    } else {
        format!(
            "**Seeds disagree** on: {}\n",
            disagree
                .iter()
                .map(|(s, m)| format!("{s} ({m})"))
                .collect::<Vec<_>>()
                .join(", ")
        )
    });
    let failed: Vec<String> = runs
        .iter()
        .filter(|r| r.method == "proposed" && !r.success && r.seed == 0)
        .map(|r| r.scenario.clone())
        .collect();
    if !failed.is_empty() {
        md.push_str(&format!("\nProposed failed on: {}\n", failed.join(", ")));
    }
    for e in errors {
        md.push_str(&format!(
            "\nError in {} ({}): {}\n",
            e.scenario,
            e.method,
            e.error.as_deref().unwrap_or("")
        ));
    }
    md
}

/// The random-scene sweep's section of the markdown (appended to `md`) and its results JSON
/// (`null` without `--random`).
fn random_section(
    a: &Mode1Args,
    random_runs: &[mode1::Run],
    methods: &[String],
    md: &mut String,
) -> Value {
    let mut random_summary = Value::Null;
    if !random_runs.is_empty() {
        let rrows = mode1::summarise(random_runs, methods);
        let evr = mode1::expected_vs_realised(random_runs);
        md.push_str(&format!(
            "\n## Mode 1: random-scene sweep\n\n{} random scenes (seed {}), one run per method.\n\n{}\n",
            a.random.unwrap_or(0),
            a.seed,
            mode1::table(&rrows)
        ));
        md.push_str("| proposed | runs | expected obstacle-query cost V(s₀) | realised |\n| --- | --- | --- | --- |\n");
        for (c, n, e, o) in &evr {
            md.push_str(&format!("| {c} | {n} | {e:.2} | {o:.2} |\n"));
        }
        random_summary = json!({"runs": random_runs, "summary": rrows,
            "expected_vs_realised": evr.iter().map(|(c, n, e, o)| json!({"category": c, "runs": n, "expected": e, "realised": o})).collect::<Vec<_>>()});
    }
    random_summary
}

/// The suite's bar plots: queries, interaction cost and path length per method.
fn mode1_plots(dir: &Path, rows: &[mode1::Row]) -> Result<()> {
    plot::mode1_bars(
        &dir.join("mode1-queries.svg"),
        rows,
        "queries per run",
        |r| r.queries,
    )
    .map_err(anyhow::Error::new)?;
    plot::mode1_bars(
        &dir.join("mode1-interaction-cost.svg"),
        rows,
        "interaction cost per run",
        |r| r.interaction_cost,
    )
    .map_err(anyhow::Error::new)?;
    plot::mode1_bars(
        &dir.join("mode1-path-length.svg"),
        rows,
        "path length (m), scenarios all methods solved",
        |r| r.path_length,
    )
    .map_err(anyhow::Error::new)?;
    Ok(())
}

/// `bench mode2`'s suites, human models and options, from its arguments.
fn mode2_options(a: &Mode2Args) -> Result<(Vec<Suite>, Vec<HumanModel>, mode2::Options)> {
    let pick = |given: &[String], names: &[&'static str]| -> Vec<&'static str> {
        if given.iter().any(|g| g == "all") {
            return names.to_vec();
        }
        names
            .iter()
            .copied()
            .filter(|n| given.iter().any(|g| g == n))
            .collect()
    };
    let suites: Vec<Suite> = pick(&a.suite, Suite::NAMES)
        .iter()
        .map(|n| n.parse().expect("a listed suite"))
        .collect();
    let models: Vec<HumanModel> = pick(&a.human_model, HumanModel::NAMES)
        .iter()
        .map(|n| n.parse().expect("a listed model"))
        .collect();
    let opts = mode2::Options {
        repeat: a.repeat.max(1),
        intent: a.intent.params()?,
        human_models: models.clone(),
        ceiling: !a.no_ceiling,
        asking: a.ask.params()?.map(|rule| coplan_sim::Asking {
            rule,
            ..Default::default()
        }),
        ..mode2::Options::default()
    };
    if let Some(bad) = a.ask_prices.iter().find(|p| !(p.is_finite() && **p >= 0.0)) {
        return Err(BadInput::msg(format!(
            "--ask-prices: {bad} is not a price (seconds, 0 or more)"
        )));
    }
    Ok((suites, models, opts))
}

/// The options of one point of the question-price sweep: `opts` asking at `price`, no ceiling.
fn sweep_options(opts: &mode2::Options, price: f64) -> mode2::Options {
    mode2::Options {
        ceiling: false,
        asking: opts.asking.map(|k| coplan_sim::Asking {
            rule: coplan_core::escalate::EscalationParams {
                question_cost: price,
                ..k.rule
            },
            ..k
        }),
        ..opts.clone()
    }
}

/// What `bench mode2` prints and writes, gathered suite by suite and human model by model.
#[derive(Default)]
struct Mode2Report {
    md: String,
    runs: Vec<mode2::Run>,
    ceilings: Vec<mode2::Ceiling>,
    /// Per group: the progress figure's file name and each policy's mean series.
    figures: Vec<(String, Vec<(String, mode2::Series)>)>,
    summaries: Vec<mode2::GroupSummary>,
    /// Per group with `--ask-prices`: the figure's file name, its title and its points.
    sweeps: Vec<(String, String, Vec<mode2::SweepPoint>)>,
}

/// One `bench mode2` run: its arguments, options, method names and progress bar.
struct Mode2Bench<'a> {
    a: &'a Mode2Args,
    opts: &'a mode2::Options,
    policies: &'a [&'a str],
    pb: &'a Progress,
}

impl Mode2Bench<'_> {
    /// One suite for one human model `m`: its tables (and the price sweep) into `out`.
    fn group(
        &self,
        suite: Suite,
        layouts: &[coplan_sim::Layout],
        runs: &[mode2::Run],
        ceilings: &[mode2::Ceiling],
        m: &str,
        out: &mut Mode2Report,
    ) -> Result<()> {
        let (opts, policies) = (self.opts, self.policies);
        let rs: Vec<mode2::Run> = runs
            .iter()
            .filter(|r| r.human_model == m)
            .cloned()
            .collect();
        let cs: Vec<mode2::Ceiling> = ceilings
            .iter()
            .filter(|c| c.human_model == m)
            .cloned()
            .collect();
        let per = rs.iter().filter(|r| r.policy == policies[0]).count();
        let rows = mode2::per_layout(&rs, &cs, policies);
        // Long per-layout tables fold away (GitHub renders <details>).
        let rows = if layouts.len() > 8 {
            format!(
                "<details><summary>{} layouts</summary>\n\n{rows}\n</details>\n",
                layouts.len()
            )
        } else {
            rows
        };
        out.md.push_str(&format!(
            "## Mode 2: {} suite, {m} human\n\n{} layouts × 3 behaviours × 2 operators × {} seed(s) = {per} runs per method; evidence {}.\n\n### Table 1\n\n{}\n### Per layout (mean time over its configurations)\n\n{rows}\n### Table 2 (proposed runs)\n\n{}\n",
            suite.name(),
            layouts.len(),
            opts.repeat,
            opts.intent.evidence.name(),
            mode2::table1(&rs, &cs, policies),
            mode2::table2(&rs, "proposed")
        ));
        if opts.asking.is_some() {
            out.md.push_str(&format!(
                "### Asking (beyond the paper; question price {} s, response delay {} s)\n\n{}\n",
                opts.asking.map_or(0.0, |k| k.rule.question_cost),
                opts.asking.map_or(0.0, |k| k.rule.response_delay),
                mode2::asking_table(&rs, policies)
            ));
        }
        if !self.a.ask_prices.is_empty() {
            let points = self.price_sweep(suite, layouts, m)?;
            out.md.push_str(&format!(
                "### Price of a question (beyond the paper; response delay {} s, min dwell {} s)\n\n{}\n",
                opts.asking.map_or(0.0, |k| k.rule.response_delay),
                opts.asking.map_or(0.0, |k| k.rule.min_dwell),
                mode2::sweep_table(&points)
            ));
            out.sweeps.push((
                format!("mode2-ask-sweep-{}-{m}.svg", suite.name()),
                format!("price of a question: {} suite, {m} human", suite.name()),
                points,
            ));
        }
        out.summaries
            .push(mode2::summary(suite.name(), m, &rs, &cs, policies));
        out.figures.push((
            format!("mode2-progress-{}-{m}.svg", suite.name()),
            policies
                .iter()
                .map(|p| (p.to_string(), mode2::mean_series(&rs, p)))
                .collect::<Vec<_>>(),
        ));
        Ok(())
    }

    /// The suite run again at every `--ask-prices` price: the sweep's points for model `m`.
    fn price_sweep(
        &self,
        suite: Suite,
        layouts: &[coplan_sim::Layout],
        m: &str,
    ) -> Result<Vec<mode2::SweepPoint>> {
        let mut points = Vec::new();
        for &price in &self.a.ask_prices {
            let (runs, _) = mode2::run_suite(
                suite.name(),
                layouts,
                &sweep_options(self.opts, price),
                jobs(self.a.out.jobs),
                || self.pb.inc(),
            )
            .map_err(BadInput::wrap)?;
            let rs: Vec<mode2::Run> = runs.into_iter().filter(|r| r.human_model == m).collect();
            points.extend(mode2::sweep_points(price, &rs, self.policies));
        }
        Ok(points)
    }
}

/// One team suite for one human model `m`: its tables into `out`.
fn team_group(
    suite: &str,
    layouts: &[coplan_sim::Layout],
    runs: &[mode2::Run],
    ceilings: &[mode2::Ceiling],
    m: &str,
    policies: &[&str],
    out: &mut Mode2Report,
) {
    // The team suites run the policies without asking.
    let policies: Vec<&str> = policies
        .iter()
        .copied()
        .filter(|p| !p.ends_with("+ask"))
        .collect();
    let rs: Vec<mode2::Run> = runs
        .iter()
        .filter(|r| r.human_model == m)
        .cloned()
        .collect();
    let cs: Vec<mode2::Ceiling> = ceilings
        .iter()
        .filter(|c| c.human_model == m)
        .cloned()
        .collect();
    let per = rs.iter().filter(|r| r.policy == policies[0]).count();
    let rows = mode2::per_layout(&rs, &cs, &policies);
    out.md.push_str(&format!(
        "## Mode 2: {suite} suite, {m} humans\n\n{} layouts × 3 behaviours × 2 operators = {per} runs per method; the baseline is the per-robot non-cooperative policy; the ceiling is the best fixed assignment and order of the tasks to the robots ({} of {} configurations).\n\n### Table 1\n\n{}\n### Losses against the per-robot baseline, per configuration\n\n{}\n### Per layout (mean time over its configurations)\n\n<details><summary>{} layouts</summary>\n\n{rows}\n</details>\n\n",
        layouts.len(),
        cs.iter().filter(|c| c.time.is_some()).count(),
        cs.len(),
        mode2::table1(&rs, &cs, &policies),
        coplan_bench::team::losses(&rs, &policies),
        layouts.len(),
    ));
    out.summaries
        .push(mode2::summary(suite, m, &rs, &cs, &policies));
}

/// `bench mode2 --out DIR`: the runs and ceilings as CSV, results.json, the markdown and the
/// figures.
fn write_mode2(dir: &Path, opts: &mode2::Options, r: &Mode2Report) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    // Every episode goes to CSV (thousands of rows); results.json keeps the summaries.
    write(dir, "mode2-runs.csv", &mode2::runs_csv(&r.runs))?;
    write(dir, "mode2-ceilings.csv", &mode2::ceilings_csv(&r.ceilings))?;
    write_results(
        dir,
        "mode2",
        json!({
            "evidence": opts.intent.evidence.name(),
            "groups": r.summaries,
            "runs": "mode2-runs.csv",
            "ceilings": "mode2-ceilings.csv",
            "ask_sweep": r.sweeps.iter().map(|(_, title, points)| json!({"figure": title, "points": points})).collect::<Vec<_>>(),
        }),
    )?;
    write(dir, "mode2.md", &r.md)?;
    for (name, series) in &r.figures {
        let series: Vec<(&str, mode2::Series)> = series
            .iter()
            .map(|(p, s)| (p.as_str(), s.clone()))
            .collect();
        plot::mode2_progress(&dir.join(name), &series).map_err(anyhow::Error::new)?;
    }
    for (name, title, points) in &r.sweeps {
        plot::ask_sweep(&dir.join(name), title, points).map_err(anyhow::Error::new)?;
    }
    Ok(())
}

fn run_mode2(a: &Mode2Args) -> Result<()> {
    let (suites, models, opts) = mode2_options(a)?;
    let mut loaded = Vec::new();
    for &suite in &suites {
        loaded.push((
            suite,
            mode2::suite_layouts(suite, &a.layouts, a.random_seed).map_err(bench_error)?,
        ));
    }
    let per_price: usize = loaded
        .iter()
        .map(|(_, l)| mode2::episodes(l, &sweep_options(&opts, 0.0)))
        .sum();
    let teams: Vec<(TeamSuite, Vec<coplan_sim::Layout>)> = team_suites(&a.suite)
        .into_iter()
        .map(|t| (t, t.layouts(a.random_seed)))
        .collect();
    let total: usize = loaded
        .iter()
        .map(|(_, l)| mode2::episodes(l, &opts))
        .sum::<usize>()
        + per_price * a.ask_prices.len()
        + teams
            .iter()
            .map(|(_, l)| coplan_bench::team::episodes(l, &opts))
            .sum::<usize>();
    let pb = Progress::new("bench mode2", "episodes", total, a.out.quiet);
    let names = opts.method_names();
    let policies: Vec<&str> = names.iter().map(String::as_str).collect();
    let bench = Mode2Bench {
        a,
        opts: &opts,
        policies: &policies,
        pb: &pb,
    };
    let mut report = Mode2Report::default();
    for (suite, layouts) in &loaded {
        let (runs, ceilings) =
            mode2::run_suite(suite.name(), layouts, &opts, jobs(a.out.jobs), || pb.inc())
                .map_err(BadInput::wrap)?;
        for model in &models {
            bench.group(*suite, layouts, &runs, &ceilings, model.name(), &mut report)?;
        }
        report.runs.extend(runs);
        report.ceilings.extend(ceilings);
    }
    for (suite, layouts) in &teams {
        let (runs, ceilings) = coplan_bench::team::run_team_suite(
            suite.name(),
            layouts,
            &opts,
            jobs(a.out.jobs),
            || pb.inc(),
        )
        .map_err(BadInput::wrap)?;
        for model in &models {
            team_group(
                suite.name(),
                layouts,
                &runs,
                &ceilings,
                model.name(),
                &policies,
                &mut report,
            );
        }
        report.runs.extend(runs);
        report.ceilings.extend(ceilings);
    }
    pb.finish();
    print_out(&report.md)?;
    if let Some(dir) = &a.out.out {
        write_mode2(dir, &opts, &report)?;
    }
    Ok(())
}
