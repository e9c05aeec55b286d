//! `coplan bench mode1` and `coplan bench mode2`: the paper's experiments, as tables on standard
//! output and, with `--out DIR`, `results.json`, markdown and SVG plots.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use coplan_bench::{mode1, mode2, plot};
use serde_json::{json, Value};

use crate::exit::BadInput;
use crate::progress::Progress;

/// `coplan bench` subcommands.
#[derive(Subcommand, Debug)]
pub enum BenchCmd {
    /// The mode-1 suite: passive, exhaustive, optimistic and proposed (λ1 = 10, λ2 = 1) on every
    /// scenario, several seeds each; optionally a random-scene sweep.
    Mode1(Mode1Args),
    /// The mode-2 suite: every layout × human behaviour × operator, proposed and
    /// non-cooperative.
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
    #[command(flatten)]
    out: OutArgs,
}

/// `coplan bench mode2` arguments.
#[derive(Args, Debug)]
pub struct Mode2Args {
    /// Folder of layout files.
    #[arg(long, default_value = "examples/layouts")]
    layouts: PathBuf,
    /// Seeds per configuration (1 gives the paper's 24 runs per method with 4 layouts).
    #[arg(long, default_value_t = 1)]
    repeat: usize,
    #[command(flatten)]
    out: OutArgs,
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

fn run_mode1(a: &Mode1Args) -> Result<()> {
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
    let seeds: Vec<u64> = (0..a.seeds).collect();
    let methods: Vec<String> = mode1::METHODS
        .iter()
        .map(|m| m.name().to_string())
        .collect();
    let total =
        scenarios.len() * methods.len() * seeds.len() + a.random.unwrap_or(0) * methods.len();
    let pb = Progress::new("bench mode1", "runs", total, a.out.quiet);
    let j = jobs(a.out.jobs);
    let runs = mode1::run_all(&scenarios, &mode1::METHODS, &seeds, j, || pb.inc());
    let random_runs = match a.random {
        Some(n) => {
            let rs = mode1::random_scenarios(n, a.seed);
            mode1::run_all(&rs, &mode1::METHODS, &[0], j, || pb.inc())
        }
        None => Vec::new(),
    };
    pb.finish();
    let rows = mode1::summarise(&runs, &methods);
    let disagree = mode1::disagreements(&runs);
    let errors: Vec<&mode1::Run> = runs
        .iter()
        .chain(&random_runs)
        .filter(|r| r.error.is_some())
        .collect();
    let mut md = format!(
        "## Mode 1: scenario suite\n\n{} scenarios × {} methods × {} seeds, offline backend, λ1 = 10, λ2 = 1.\n\n{}\n",
        scenarios.len(),
        methods.len(),
        seeds.len(),
        mode1::table(&rows)
    );
    md.push_str(&if disagree.is_empty() {
        format!(
            "All {} seeds agree on every scenario and method.\n",
            seeds.len()
        )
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
    for e in &errors {
        md.push_str(&format!(
            "\nError in {} ({}): {}\n",
            e.scenario,
            e.method,
            e.error.as_deref().unwrap_or("")
        ));
    }
    let mut random_summary = Value::Null;
    if !random_runs.is_empty() {
        let rrows = mode1::summarise(&random_runs, &methods);
        let evr = mode1::expected_vs_realised(&random_runs);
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
    print_out(&md)?;
    if let Some(dir) = &a.out.out {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        write_results(
            dir,
            "mode1",
            json!({"runs": runs, "summary": rows, "disagreements": disagree, "random": random_summary}),
        )?;
        write(dir, "mode1.md", &md)?;
        plot::mode1_bars(
            &dir.join("mode1-queries.svg"),
            &rows,
            "queries per run",
            |r| r.queries,
        )
        .map_err(anyhow::Error::new)?;
        plot::mode1_bars(
            &dir.join("mode1-interaction-cost.svg"),
            &rows,
            "interaction cost per run",
            |r| r.interaction_cost,
        )
        .map_err(anyhow::Error::new)?;
        plot::mode1_bars(
            &dir.join("mode1-path-length.svg"),
            &rows,
            "path length (m), scenarios all methods solved",
            |r| r.path_length,
        )
        .map_err(anyhow::Error::new)?;
    }
    Ok(())
}

fn run_mode2(a: &Mode2Args) -> Result<()> {
    let layouts = mode2::load_layouts(&a.layouts).map_err(bench_error)?;
    let total = layouts.len() * 3 * 2 * a.repeat.max(1) * 2;
    let pb = Progress::new("bench mode2", "runs", total, a.out.quiet);
    let runs = mode2::run_all(&layouts, a.repeat, jobs(a.out.jobs), || pb.inc())
        .map_err(BadInput::wrap)?;
    pb.finish();
    let per = runs.iter().filter(|r| r.policy == "proposed").count();
    let timeouts = runs.iter().filter(|r| r.timed_out).count();
    let mut md = format!(
        "## Mode 2: cooperation suite\n\n{} layouts × 3 behaviours × 2 operators × {} seed(s) = {per} runs per method.\n\n### Table 1\n\n{}\n### Table 2 (proposed runs)\n\n{}",
        layouts.len(),
        a.repeat.max(1),
        mode2::table1(&runs),
        mode2::table2(&runs)
    );
    if timeouts > 0 {
        md.push_str(&format!("\n{timeouts} episodes reached the time limit.\n"));
    }
    print_out(&md)?;
    if let Some(dir) = &a.out.out {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        write_results(dir, "mode2", json!({"runs": runs}))?;
        write(dir, "mode2.md", &md)?;
        let series = [
            ("proposed", mode2::mean_series(&runs, "proposed")),
            ("non-cooperative", mode2::mean_series(&runs, "noncoop")),
        ];
        plot::mode2_progress(&dir.join("mode2-progress.svg"), &series)
            .map_err(anyhow::Error::new)?;
    }
    Ok(())
}
