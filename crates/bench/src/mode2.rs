//! The mode-2 benchmark: suites of layouts × human behaviour × operator × policy, seeded, with
//! the hindsight ceiling of each configuration, the paper's two tables, per-layout rows, and its
//! comparison figure (task progress and expected remaining travel distance over time).
//!
//! A *configuration* is a layout, a behaviour pattern, an operator, a seed and a human model.
//! Every policy runs on it with the same seed (the same human). Its *hindsight ceiling* is the
//! best completion time over every fixed robot task order (the robot visits its tasks in that
//! order and waits at a cooperative one until it is done), each simulated against the same human
//! model and seed, so a human that reacts to the robot reacts in each simulation. The *room* a
//! configuration leaves is the baseline's time minus the ceiling; a policy's *share* of it is
//! how much of that it recovers (the ratio of the summed savings over the summed room, so
//! configurations without room weigh nothing). An adaptive policy can beat a fixed order, so a
//! share above 100 % is possible.
//!
//! The suites are fixed before any result is seen: the shipped layouts, and two random suites
//! of [`RANDOM_COUNT`] layouts from [`RANDOM_SEED`] ([`coplan_sim::layout::random_layout`]).

use std::path::Path;

use coplan_core::intent::{IntentParams, Policy, TaskKind};
use coplan_sim::layout::{random_suite, Starts};
use coplan_sim::{run_episode, Episode, HumanModel, Layout, Pattern, StepRecord};
use serde::{Deserialize, Serialize};

use crate::stats::{mean, mean_se, par_map};
use crate::BenchError;

/// Seconds between samples of the time series.
pub const SAMPLE_DT: f64 = 0.5;

/// Seed of the random suites.
pub const RANDOM_SEED: u64 = 2026;

/// Layouts per random suite.
pub const RANDOM_COUNT: usize = 50;

/// Most tasks for which the ceiling enumerates every order (6! = 720 simulations).
pub const CEILING_MAX_TASKS: usize = 6;

/// A suite of layouts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Suite {
    /// The layouts of a folder (`examples/layouts/` by default).
    #[serde(rename = "shipped")]
    Shipped,
    /// [`RANDOM_COUNT`] random layouts, agents starting more than 4 m apart.
    #[serde(rename = "random")]
    Random,
    /// [`RANDOM_COUNT`] random layouts, the human starting 1 m from the robot.
    #[serde(rename = "shared-start")]
    SharedStart,
}

impl Suite {
    /// Every suite's name.
    pub const NAMES: &'static [&'static str] = &["shipped", "random", "shared-start"];

    /// Every suite, in the order of [`Suite::NAMES`].
    pub const ALL: [Suite; 3] = [Suite::Shipped, Suite::Random, Suite::SharedStart];

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Suite::Shipped => "shipped",
            Suite::Random => "random",
            Suite::SharedStart => "shared-start",
        }
    }
}

impl std::str::FromStr for Suite {
    type Err = coplan_core::error::UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Suite::ALL
            .into_iter()
            .find(|x| x.name() == s)
            .ok_or_else(|| coplan_core::error::UnknownName {
                what: "suite",
                given: s.to_string(),
                expected: Suite::NAMES,
            })
    }
}

/// The layouts of a suite; `shipped` is the folder of the shipped suite, `seed` that of the
/// random ones ([`RANDOM_SEED`] for the reported figures).
pub fn suite_layouts(suite: Suite, shipped: &Path, seed: u64) -> Result<Vec<Layout>, BenchError> {
    Ok(match suite {
        Suite::Shipped => load_layouts(shipped)?,
        Suite::Random => random_suite(seed, RANDOM_COUNT, Starts::Apart),
        Suite::SharedStart => random_suite(seed, RANDOM_COUNT, Starts::Shared),
    })
}

/// Reads every `*.json` layout in `dir`, sorted by file name.
pub fn load_layouts(dir: &Path) -> Result<Vec<Layout>, BenchError> {
    let files = crate::json_files(dir)?;
    let mut out = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f)
            .map_err(|e| BenchError::Io(format!("{}: {e}", f.display())))?;
        let mut l = Layout::from_json(&text)
            .map_err(|e| BenchError::Input(format!("{}: {e}", f.display())))?;
        if l.name.is_empty() {
            l.name = f
                .file_stem()
                .map(|s| s.to_string_lossy().to_string())
                .unwrap_or_default();
        }
        out.push(l);
    }
    if out.is_empty() {
        return Err(BenchError::Input(format!(
            "{}: no layout files",
            dir.display()
        )));
    }
    Ok(out)
}

/// What to run on a suite.
#[derive(Debug, Clone)]
pub struct Options {
    /// Seeds per configuration.
    pub repeat: usize,
    /// The belief's parameters and τ_intent.
    pub intent: IntentParams,
    /// The human models, each a separate group of configurations.
    pub human_models: Vec<HumanModel>,
    /// The policies, the baseline first (shares are relative to it).
    pub policies: Vec<Policy>,
    /// Whether to compute the hindsight ceiling.
    pub ceiling: bool,
    /// Beyond the paper: also run every belief-driven policy with asking (`<policy>+ask`).
    pub asking: Option<coplan_sim::Asking>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            repeat: 1,
            intent: IntentParams::default(),
            human_models: vec![HumanModel::OMNISCIENT],
            policies: vec![Policy::NonCooperative, Policy::Proposed, Policy::Lookahead],
            ceiling: true,
            asking: None,
        }
    }
}

impl Options {
    /// The policies that also run with asking: every one but the baseline, which ignores the
    /// belief (a question could not change what it does).
    pub fn asking_policies(&self) -> Vec<Policy> {
        if self.asking.is_none() {
            return Vec::new();
        }
        self.policies
            .iter()
            .copied()
            .filter(|&p| p != Policy::NonCooperative)
            .collect()
    }

    /// Every method's name as the runs carry it: the policies, then the asking variants.
    pub fn method_names(&self) -> Vec<String> {
        self.policies
            .iter()
            .map(|p| p.name().to_string())
            .chain(self.asking_policies().iter().map(|p| ask_name(*p)))
            .collect()
    }
}

/// The name of a policy's asking variant, e.g. `proposed+ask`.
pub fn ask_name(p: Policy) -> String {
    format!("{}+ask", p.name())
}

/// One episode's results.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Run {
    /// Suite name.
    pub suite: String,
    /// Human model name.
    pub human_model: String,
    /// Layout name.
    pub layout: String,
    /// Human pattern.
    pub human: String,
    /// Operator profile.
    pub operator: u8,
    /// `noncoop`, `proposed` or `lookahead`.
    pub policy: String,
    /// Seed.
    pub seed: u64,
    /// Completion time, s.
    pub time: f64,
    /// Whether the time limit was hit.
    pub timed_out: bool,
    /// Robot + human distance, m.
    pub total_distance: f64,
    /// Human distance, m.
    pub human_distance: f64,
    /// Average belief in the true target.
    pub avg_true_prob: f64,
    /// Top-1 accuracy.
    pub top1: f64,
    /// Tasks done by the robot alone.
    pub robot_tasks: usize,
    /// Share of tasks done, every [`SAMPLE_DT`] from 0.
    pub progress: Vec<f64>,
    /// Expected remaining travel distance (shortest paths), every [`SAMPLE_DT`] from 0.
    pub remaining: Vec<f64>,
    /// Questions the robot asked (only with asking).
    #[serde(default)]
    pub questions: usize,
}

/// The hindsight ceiling of one configuration.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Ceiling {
    /// Suite name.
    pub suite: String,
    /// Human model name.
    pub human_model: String,
    /// Layout name.
    pub layout: String,
    /// Human pattern.
    pub human: String,
    /// Operator profile.
    pub operator: u8,
    /// Seed.
    pub seed: u64,
    /// The best completion time over every fixed robot order, s (`None` when the layout has
    /// more than [`CEILING_MAX_TASKS`] tasks or every order timed out).
    pub time: Option<f64>,
    /// The best order (task ids).
    pub order: Vec<String>,
}

/// Policy name.
pub fn policy_name(p: Policy) -> &'static str {
    p.name()
}

/// One configuration.
#[derive(Debug, Clone, Copy)]
struct Config {
    layout: usize,
    pattern: Pattern,
    op: u8,
    seed: u64,
    model: HumanModel,
}

fn episode(
    layout: &Layout,
    c: &Config,
    policy: Policy,
    intent: IntentParams,
    asking: Option<coplan_sim::Asking>,
) -> Result<Episode, BenchError> {
    let bad = |e: coplan_sim::SimError| BenchError::Input(format!("layout {}: {e}", layout.name));
    let ep = Episode::new(layout, c.pattern, c.op, policy, c.seed).map_err(bad)?;
    let ep = ep
        .with_intent(intent)
        .map_err(bad)?
        .with_human_model(c.model);
    match asking {
        Some(a) => ep.with_asking(a).map_err(bad),
        None => Ok(ep),
    }
}

/// Runs one episode and samples its time series.
///
/// The expected remaining travel distance at a sample is the sum over unfinished tasks of the
/// shortest-path distance that still has to be covered for it: for an independent task the
/// nearer agent's distance, for a cooperative one the farther agent's (both must get there).
pub fn run_one(
    layout: &Layout,
    pattern: Pattern,
    op: u8,
    policy: Policy,
    seed: u64,
) -> Result<Run, BenchError> {
    let c = Config {
        layout: 0,
        pattern,
        op,
        seed,
        model: HumanModel::OMNISCIENT,
    };
    run_config("", layout, &c, policy, IntentParams::default(), None)
}

fn run_config(
    suite: &str,
    layout: &Layout,
    c: &Config,
    policy: Policy,
    intent: IntentParams,
    asking: Option<coplan_sim::Asking>,
) -> Result<Run, BenchError> {
    let ep = episode(layout, c, policy, intent, asking)?;
    let tasks = layout.core_tasks();
    let every = (SAMPLE_DT / coplan_sim::DT).round() as usize;
    let mut progress = Vec::new();
    let mut remaining = Vec::new();
    let mut k = 0usize;
    let planner = ep.planner().clone();
    let mut sample = |s: &StepRecord| {
        if k % every == 0 {
            let done = s.completed.iter().filter(|&&c| c).count();
            progress.push(done as f64 / tasks.len() as f64);
            let mut rem = 0.0;
            for (i, t) in tasks.iter().enumerate() {
                if s.completed[i] {
                    continue;
                }
                let dr = planner.distance(s.robot, t.pos);
                let dh = planner.distance(s.human, t.pos);
                rem += match t.kind {
                    TaskKind::Independent => dr.min(dh),
                    TaskKind::Cooperative => dr.max(dh),
                };
            }
            remaining.push(rem);
        }
        k += 1;
    };
    let r = run_episode(&ep, Some(&mut sample));
    progress.push(1.0_f64.min(r.completions.len() as f64 / tasks.len() as f64));
    remaining.push(if r.timed_out {
        *remaining.last().unwrap_or(&0.0)
    } else {
        0.0
    });
    Ok(Run {
        suite: suite.into(),
        human_model: c.model.name().into(),
        layout: layout.name.clone(),
        human: c.pattern.name().into(),
        operator: c.op,
        policy: if asking.is_some() {
            ask_name(policy)
        } else {
            policy_name(policy).into()
        },
        seed: c.seed,
        time: r.completion_time,
        timed_out: r.timed_out,
        total_distance: r.total_distance,
        human_distance: r.human_distance,
        avg_true_prob: r.intent.avg_true_prob,
        top1: r.intent.top1,
        robot_tasks: r
            .completions
            .iter()
            .filter(|c| c.by == coplan_sim::Doer::Robot)
            .count(),
        progress,
        remaining,
        questions: r.questions.len(),
    })
}

/// Every order of `0..n`, lexicographic.
pub fn permutations(n: usize) -> Vec<Vec<usize>> {
    fn go(rest: &mut Vec<usize>, cur: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
        if rest.is_empty() {
            out.push(cur.clone());
            return;
        }
        for k in 0..rest.len() {
            let x = rest.remove(k);
            cur.push(x);
            go(rest, cur, out);
            cur.pop();
            rest.insert(k, x);
        }
    }
    let mut out = Vec::new();
    go(&mut (0..n).collect(), &mut Vec::new(), &mut out);
    out
}

/// The time of one fixed robot order (`None` when it timed out).
fn run_order(
    layout: &Layout,
    c: &Config,
    order: &[usize],
    intent: IntentParams,
) -> Result<Option<f64>, BenchError> {
    let ep = episode(layout, c, Policy::NonCooperative, intent, None)?
        .with_robot_order(order.to_vec())
        .map_err(|e| BenchError::Input(format!("layout {}: {e}", layout.name)))?;
    let r = run_episode(&ep, None);
    Ok((!r.timed_out).then_some(r.completion_time))
}

enum Job {
    Policy(Policy),
    Asking(Policy),
    Order(usize),
}

enum Out {
    Run(Box<Run>),
    Order(Option<f64>),
}

/// Episodes a suite of `layouts` needs under `opts` (for progress bars).
pub fn episodes(layouts: &[Layout], opts: &Options) -> usize {
    let per: usize = layouts
        .iter()
        .map(|l| {
            let orders = if opts.ceiling && l.tasks.len() <= CEILING_MAX_TASKS {
                (1..=l.tasks.len()).product::<usize>()
            } else {
                0
            };
            opts.policies.len() + opts.asking_policies().len() + orders
        })
        .sum();
    per * 3 * 2 * opts.repeat.max(1) * opts.human_models.len()
}

/// Runs a suite: every layout × 3 patterns × 2 operators × `repeat` seeds × human model, each
/// policy and (with `opts.ceiling`) every fixed robot order.
pub fn run_suite(
    suite: &str,
    layouts: &[Layout],
    opts: &Options,
    jobs: usize,
    tick: impl Fn() + Sync,
) -> Result<(Vec<Run>, Vec<Ceiling>), BenchError> {
    let configs = suite_configs(layouts, opts);
    let orders: Vec<Vec<Vec<usize>>> = layouts
        .iter()
        .map(|l| {
            if opts.ceiling && l.tasks.len() <= CEILING_MAX_TASKS {
                permutations(l.tasks.len())
            } else {
                Vec::new()
            }
        })
        .collect();
    let mut work = Vec::new();
    for (ci, c) in configs.iter().enumerate() {
        for &p in &opts.policies {
            work.push((ci, Job::Policy(p)));
        }
        for p in opts.asking_policies() {
            work.push((ci, Job::Asking(p)));
        }
        for k in 0..orders[c.layout].len() {
            work.push((ci, Job::Order(k)));
        }
    }
    let outs = par_map(
        &work,
        jobs,
        |(ci, job)| {
            let c = &configs[*ci];
            let l = &layouts[c.layout];
            match job {
                Job::Policy(p) => {
                    run_config(suite, l, c, *p, opts.intent, None).map(|r| Out::Run(Box::new(r)))
                }
                Job::Asking(p) => run_config(suite, l, c, *p, opts.intent, opts.asking)
                    .map(|r| Out::Run(Box::new(r))),
                Job::Order(k) => {
                    run_order(l, c, &orders[c.layout][*k], opts.intent).map(Out::Order)
                }
            }
        },
        tick,
    );
    let mut runs = Vec::new();
    let mut best: Vec<Option<(f64, usize)>> = vec![None; configs.len()];
    for ((ci, job), out) in work.iter().zip(outs) {
        match (job, out?) {
            (_, Out::Run(r)) => runs.push(*r),
            (Job::Order(k), Out::Order(Some(t))) if best[*ci].is_none_or(|(b, _)| t < b) => {
                best[*ci] = Some((t, *k));
            }
            _ => {}
        }
    }
    let ceilings = if opts.ceiling {
        ceilings(suite, layouts, &configs, &orders, best)
    } else {
        Vec::new()
    };
    Ok((runs, ceilings))
}

/// A suite's configurations: human model × layout × pattern × operator × `repeat` seeds.
fn suite_configs(layouts: &[Layout], opts: &Options) -> Vec<Config> {
    let mut configs = Vec::new();
    for &model in &opts.human_models {
        for (li, _) in layouts.iter().enumerate() {
            for pattern in Pattern::ALL {
                for op in [1u8, 2] {
                    for r in 0..opts.repeat.max(1) {
                        configs.push(Config {
                            layout: li,
                            pattern,
                            op,
                            seed: 1000 + op as u64 + 100 * r as u64,
                            model,
                        });
                    }
                }
            }
        }
    }
    configs
}

/// The hindsight ceiling per configuration: its best fixed robot order (`best`: time and
/// index into the layout's `orders`), if any finished.
fn ceilings(
    suite: &str,
    layouts: &[Layout],
    configs: &[Config],
    orders: &[Vec<Vec<usize>>],
    best: Vec<Option<(f64, usize)>>,
) -> Vec<Ceiling> {
    configs
        .iter()
        .zip(best)
        .map(|(c, b)| {
            let l = &layouts[c.layout];
            Ceiling {
                suite: suite.into(),
                human_model: c.model.name().into(),
                layout: l.name.clone(),
                human: c.pattern.name().into(),
                operator: c.op,
                seed: c.seed,
                time: b.map(|(t, _)| t),
                order: b
                    .map(|(_, k)| {
                        orders[c.layout][k]
                            .iter()
                            .map(|&i| l.tasks[i].id.clone())
                            .collect()
                    })
                    .unwrap_or_default(),
            }
        })
        .collect()
}

fn pm(xs: &[f64], scale: f64, unit: &str) -> String {
    if xs.is_empty() {
        return "–".into();
    }
    let (m, se) = mean_se(xs);
    format!("{:.2}{unit} ± {:.2}{unit}", m * scale, se * scale)
}

/// The key of a configuration within a suite and human model.
fn key(layout: &str, human: &str, op: u8, seed: u64) -> (String, String, u8, u64) {
    (layout.to_string(), human.to_string(), op, seed)
}

fn display(policy: &str) -> &str {
    match policy {
        "noncoop" => "Non-cooperative (baseline)",
        "proposed" => "Proposed (paper's rules)",
        "lookahead" => "Look-ahead",
        "proposed+ask" => "Proposed, asking (beyond the paper)",
        "lookahead+ask" => "Look-ahead, asking (beyond the paper)",
        other => other,
    }
}

/// Table 1 of one group (a suite × human model): time and distances per policy, the change
/// against the baseline (the first policy), the share of the room each recovers, and the
/// hindsight ceiling.
pub fn table1(runs: &[Run], ceilings: &[Ceiling], policies: &[&str]) -> String {
    let col = |p: &str, f: fn(&Run) -> f64| -> Vec<f64> {
        runs.iter().filter(|r| r.policy == p).map(f).collect()
    };
    let base = policies.first().copied().unwrap_or("noncoop");
    let base_time = mean(&col(base, |r| r.time));
    let ceiling_of = |r: &Run| {
        ceilings
            .iter()
            .find(|c| {
                key(&c.layout, &c.human, c.operator, c.seed)
                    == key(&r.layout, &r.human, r.operator, r.seed)
            })
            .and_then(|c| c.time)
    };
    // The room: Σ (baseline − ceiling) over the configurations with a ceiling.
    let base_runs: Vec<&Run> = runs.iter().filter(|r| r.policy == base).collect();
    let room: f64 = base_runs
        .iter()
        .filter_map(|r| ceiling_of(r).map(|c| r.time - c))
        .sum();
    let mut s = String::from(
        "| method | runs | time (s) | vs baseline | share of room | timed out | total distance (m) | human distance (m) |\n| --- | --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for p in policies {
        let times = col(p, |r| r.time);
        let saved: f64 = runs
            .iter()
            .filter(|r| r.policy == *p)
            .filter_map(|r| {
                let b = base_runs.iter().find(|b| {
                    key(&b.layout, &b.human, b.operator, b.seed)
                        == key(&r.layout, &r.human, r.operator, r.seed)
                })?;
                ceiling_of(r).map(|_| b.time - r.time)
            })
            .sum();
        let share = if room > 1e-9 {
            format!("{:.0} %", 100.0 * saved / room)
        } else {
            "–".into()
        };
        s.push_str(&format!(
            "| {} | {} | {} | {:+.1} % | {share} | {} | {} | {} |\n",
            display(p),
            times.len(),
            pm(&times, 1.0, ""),
            100.0 * (mean(&times) - base_time) / base_time,
            runs.iter()
                .filter(|r| r.policy == *p && r.timed_out)
                .count(),
            pm(&col(p, |r| r.total_distance), 1.0, ""),
            pm(&col(p, |r| r.human_distance), 1.0, "")
        ));
    }
    let ct: Vec<f64> = ceilings.iter().filter_map(|c| c.time).collect();
    if !ct.is_empty() {
        s.push_str(&format!(
            "| Hindsight ceiling (best fixed robot order) | {} | {} | {:+.1} % | 100 % | | | |\n",
            ct.len(),
            pm(&ct, 1.0, ""),
            100.0 * (mean(&ct) - base_time) / base_time,
        ));
    }
    s
}

/// Per-layout rows of one group: the mean time of each policy and of the ceiling over the
/// layout's configurations.
pub fn per_layout(runs: &[Run], ceilings: &[Ceiling], policies: &[&str]) -> String {
    let mut layouts: Vec<&str> = Vec::new();
    for r in runs {
        if !layouts.contains(&r.layout.as_str()) {
            layouts.push(&r.layout);
        }
    }
    let mut s = String::from("| layout |");
    for p in policies {
        s.push_str(&format!(" {p} (s) |"));
    }
    s.push_str(" ceiling (s) | room (s) |\n| --- |");
    for _ in policies {
        s.push_str(" --- |");
    }
    s.push_str(" --- | --- |\n");
    for l in layouts {
        s.push_str(&format!("| {l} |"));
        for p in policies {
            let t: Vec<f64> = runs
                .iter()
                .filter(|r| r.layout == l && r.policy == *p)
                .map(|r| r.time)
                .collect();
            s.push_str(&format!(" {} |", pm(&t, 1.0, "")));
        }
        let c: Vec<f64> = ceilings
            .iter()
            .filter(|c| c.layout == l)
            .filter_map(|c| c.time)
            .collect();
        let base: Vec<f64> = runs
            .iter()
            .filter(|r| r.layout == l && Some(r.policy.as_str()) == policies.first().copied())
            .map(|r| r.time)
            .collect();
        let room = if c.is_empty() || base.is_empty() {
            "–".into()
        } else {
            format!("{:.2}", mean(&base) - mean(&c))
        };
        s.push_str(&format!(" {} | {room} |\n", pm(&c, 1.0, "")));
    }
    s
}

/// The paper's Table 2 (simulation): average true-target probability and top-1 accuracy.
pub const PAPER_TABLE2: (f64, f64) = (0.719, 0.840);

/// Table 2: intent recognition of the `policy` runs, rational / ambiguous / overall, with the
/// paper's overall figures.
pub fn table2(runs: &[Run], policy: &str) -> String {
    let sel = |f: &dyn Fn(&Run) -> bool, g: fn(&Run) -> f64| -> Vec<f64> {
        runs.iter()
            .filter(|r| r.policy == policy && f(r))
            .map(g)
            .collect()
    };
    let rational = |r: &Run| r.human != "ambiguous";
    let ambiguous = |r: &Run| r.human == "ambiguous";
    let all = |_: &Run| true;
    let mut s = String::from(
        "| metric | rational | ambiguous | overall | paper (overall) |\n| --- | --- | --- | --- | --- |\n",
    );
    for (name, g, paper) in [
        (
            "average true-target probability",
            (|r: &Run| r.avg_true_prob) as fn(&Run) -> f64,
            PAPER_TABLE2.0,
        ),
        ("top-1 accuracy", |r: &Run| r.top1, PAPER_TABLE2.1),
    ] {
        s.push_str(&format!(
            "| {name} | {} | {} | {} | {:.1} % |\n",
            pm(&sel(&rational, g), 100.0, " %"),
            pm(&sel(&ambiguous, g), 100.0, " %"),
            pm(&sel(&all, g), 100.0, " %"),
            paper * 100.0
        ));
    }
    s
}

/// A metric of the runs of one method on one human pattern.
type Column<'a> = Box<dyn Fn(&str, fn(&Run) -> f64) -> Vec<f64> + 'a>;

/// For each `<policy>+ask` among `methods` and each human pattern: the asking method, its
/// policy without asking, the pattern, and the metric column of either method on that pattern.
fn asking_pairs<'a>(
    runs: &'a [Run],
    methods: &'a [&'a str],
) -> impl Iterator<Item = (&'a str, &'a str, &'static str, Column<'a>)> + 'a {
    methods
        .iter()
        .filter(|m| m.ends_with("+ask"))
        .flat_map(move |m| {
            ["rational-a", "rational-b", "ambiguous"].map(move |human| {
                let col: Column<'a> = Box::new(move |p: &str, f: fn(&Run) -> f64| {
                    runs.iter()
                        .filter(|r| r.policy == p && r.human == human)
                        .map(f)
                        .collect()
                });
                (*m, m.trim_end_matches("+ask"), human, col)
            })
        })
}

/// Asking against not asking, per human pattern: for each `<policy>+ask` among `methods`, its
/// questions per episode, completion time and top-1 accuracy next to the policy's own.
pub fn asking_table(runs: &[Run], methods: &[&str]) -> String {
    let mut s = String::from(
        "| policy | human | questions / episode | time, not asking | time, asking | top-1, not asking | top-1, asking |\n| --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for (m, base, human, col) in asking_pairs(runs, methods) {
        s.push_str(&format!(
            "| {base} | {human} | {} | {} | {} | {} | {} |\n",
            pm(&col(m, |r| r.questions as f64), 1.0, ""),
            pm(&col(base, |r| r.time), 1.0, " s"),
            pm(&col(m, |r| r.time), 1.0, " s"),
            pm(&col(base, |r| r.top1), 100.0, " %"),
            pm(&col(m, |r| r.top1), 100.0, " %"),
        ));
    }
    s
}

/// One point of the price-of-a-question sweep: an asking policy on one human pattern at one
/// price, against the same policy not asking on the same episodes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepPoint {
    /// The question price, seconds.
    pub price: f64,
    /// The policy (without `+ask`).
    pub policy: String,
    /// The human pattern.
    pub human: String,
    /// Mean questions per episode.
    pub questions: f64,
    /// Mean completion time saved by asking, seconds (negative: asking was slower).
    pub saved: f64,
    /// Mean top-1 accuracy, asking.
    pub top1: f64,
    /// Mean top-1 accuracy, not asking.
    pub top1_base: f64,
}

/// The sweep points of `runs` (one suite and human model, run at `price`): one per asking
/// policy and human pattern.
pub fn sweep_points(price: f64, runs: &[Run], methods: &[&str]) -> Vec<SweepPoint> {
    let mean = |xs: Vec<f64>| xs.iter().sum::<f64>() / xs.len().max(1) as f64;
    asking_pairs(runs, methods)
        .map(|(m, base, human, col)| SweepPoint {
            price,
            policy: base.to_string(),
            human: human.to_string(),
            questions: mean(col(m, |r| r.questions as f64)),
            saved: mean(col(base, |r| r.time)) - mean(col(m, |r| r.time)),
            top1: mean(col(m, |r| r.top1)),
            top1_base: mean(col(base, |r| r.top1)),
        })
        .collect()
}

/// The sweep as a markdown table, by policy, human and price.
pub fn sweep_table(points: &[SweepPoint]) -> String {
    let mut s = String::from(
        "| policy | human | price | questions / episode | time saved | top-1, not asking | top-1, asking |\n| --- | --- | --- | --- | --- | --- | --- |\n",
    );
    let mut sorted: Vec<&SweepPoint> = points.iter().collect();
    sorted.sort_by(|a, b| {
        (&a.policy, &a.human)
            .cmp(&(&b.policy, &b.human))
            .then(a.price.total_cmp(&b.price))
    });
    for p in sorted {
        s.push_str(&format!(
            "| {} | {} | {} s | {:.2} | {:+.2} s | {:.1} % | {:.1} % |\n",
            p.policy,
            p.human,
            p.price,
            p.questions,
            p.saved,
            p.top1_base * 100.0,
            p.top1 * 100.0
        ));
    }
    s
}

/// One line per run: the header and rows of `mode2-runs.csv`.
pub fn runs_csv(runs: &[Run]) -> String {
    let mut s = String::from(
        "suite,human_model,layout,human,operator,policy,seed,time,timed_out,total_distance,human_distance,avg_true_prob,top1,robot_tasks,questions\n",
    );
    for r in runs {
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{:.2},{},{:.4},{:.4},{:.5},{:.5},{},{}\n",
            r.suite,
            r.human_model,
            r.layout,
            r.human,
            r.operator,
            r.policy,
            r.seed,
            r.time,
            r.timed_out,
            r.total_distance,
            r.human_distance,
            r.avg_true_prob,
            r.top1,
            r.robot_tasks,
            r.questions
        ));
    }
    s
}

/// One line per configuration: the header and rows of `mode2-ceilings.csv` (the best order's
/// task ids separated by `;`; an empty time when no order finished).
pub fn ceilings_csv(ceilings: &[Ceiling]) -> String {
    let mut s = String::from("suite,human_model,layout,human,operator,seed,time,order\n");
    for c in ceilings {
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{}\n",
            c.suite,
            c.human_model,
            c.layout,
            c.human,
            c.operator,
            c.seed,
            c.time.map_or(String::new(), |t| format!("{t:.2}")),
            c.order.join(";")
        ));
    }
    s
}

/// A group's (suite × human model) summary for `results.json`.
#[derive(Debug, Clone, Serialize)]
pub struct GroupSummary {
    /// Suite name.
    pub suite: String,
    /// Human model name.
    pub human_model: String,
    /// Per policy: runs, mean time and its standard error, timed-out runs.
    pub policies: Vec<PolicySummary>,
    /// The ceiling's mean time and standard error (when computed).
    pub ceiling: Option<(f64, f64)>,
}

/// One policy within a [`GroupSummary`].
#[derive(Debug, Clone, Serialize)]
pub struct PolicySummary {
    /// Policy name.
    pub policy: String,
    /// Runs.
    pub runs: usize,
    /// Mean completion time and its standard error, s.
    pub time: (f64, f64),
    /// Runs that reached the time limit.
    pub timed_out: usize,
    /// Mean true-target probability and top-1 accuracy.
    pub intent: (f64, f64),
}

/// The summary of one group's runs.
pub fn summary(
    suite: &str,
    human_model: &str,
    runs: &[Run],
    ceilings: &[Ceiling],
    policies: &[&str],
) -> GroupSummary {
    let ct: Vec<f64> = ceilings.iter().filter_map(|c| c.time).collect();
    GroupSummary {
        suite: suite.into(),
        human_model: human_model.into(),
        policies: policies
            .iter()
            .map(|p| {
                let rs: Vec<&Run> = runs.iter().filter(|r| r.policy == *p).collect();
                let col = |f: fn(&Run) -> f64| rs.iter().map(|r| f(r)).collect::<Vec<_>>();
                PolicySummary {
                    policy: p.to_string(),
                    runs: rs.len(),
                    time: mean_se(&col(|r| r.time)),
                    timed_out: rs.iter().filter(|r| r.timed_out).count(),
                    intent: (mean(&col(|r| r.avg_true_prob)), mean(&col(|r| r.top1))),
                }
            })
            .collect(),
        ceiling: (!ct.is_empty()).then(|| mean_se(&ct)),
    }
}

/// Mean time series: sample times, task progress, expected remaining distance.
pub type Series = (Vec<f64>, Vec<f64>, Vec<f64>);

/// The mean time series of a policy.
pub fn mean_series(runs: &[Run], policy: &str) -> Series {
    let rs: Vec<&Run> = runs.iter().filter(|r| r.policy == policy).collect();
    let len = rs.iter().map(|r| r.progress.len()).max().unwrap_or(0);
    let at = |v: &Vec<f64>, i: usize| *v.get(i).or(v.last()).unwrap_or(&0.0);
    let t: Vec<f64> = (0..len).map(|i| i as f64 * SAMPLE_DT).collect();
    let p: Vec<f64> = (0..len)
        .map(|i| mean(&rs.iter().map(|r| at(&r.progress, i)).collect::<Vec<_>>()))
        .collect();
    let d: Vec<f64> = (0..len)
        .map(|i| mean(&rs.iter().map(|r| at(&r.remaining, i)).collect::<Vec<_>>()))
        .collect();
    (t, p, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permutations_are_every_order_once() {
        let p = permutations(4);
        assert_eq!(p.len(), 24);
        let mut sorted = p.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), 24);
        assert!(p.iter().all(|o| {
            let mut s = o.clone();
            s.sort();
            s == vec![0, 1, 2, 3]
        }));
    }

    #[test]
    fn random_suites_follow_their_rules() {
        for (starts, far) in [(Starts::Apart, true), (Starts::Shared, false)] {
            let ls = random_suite(RANDOM_SEED, RANDOM_COUNT, starts);
            assert_eq!(ls.len(), RANDOM_COUNT);
            for l in &ls {
                l.validate().expect("valid");
                let d = coplan_core::scene::distance;
                assert_eq!(l.tasks.len(), 3);
                let coop = l
                    .tasks
                    .iter()
                    .filter(|t| t.kind == coplan_sim::layout::KindName::Cooperative)
                    .count();
                assert_eq!(coop, 1);
                for (i, t) in l.tasks.iter().enumerate() {
                    assert!((0.8..=11.2).contains(&t.pos[0]) && (0.8..=5.2).contains(&t.pos[1]));
                    for u in &l.tasks[..i] {
                        assert!(d(t.pos, u.pos) >= 2.0 - 1e-3);
                    }
                    assert!(d(t.pos, l.robot_start) >= 1.6 - 1e-3);
                    assert!(d(t.pos, l.human_start) >= 1.6 - 1e-3);
                }
                let apart = d(l.robot_start, l.human_start);
                if far {
                    assert!(apart > 4.0 - 1e-3);
                } else {
                    assert!((apart - 1.0).abs() < 1e-2, "{apart}");
                }
            }
            // Shuffled kinds: the cooperative task is not always in the same slot.
            let slots: std::collections::BTreeSet<usize> = ls
                .iter()
                .map(|l| {
                    l.tasks
                        .iter()
                        .position(|t| t.kind == coplan_sim::layout::KindName::Cooperative)
                        .unwrap_or(0)
                })
                .collect();
            assert_eq!(slots.len(), 3);
        }
    }

    #[test]
    fn the_ceiling_is_no_worse_than_the_best_order_and_the_room_adds_up() {
        let layouts = coplan_sim::example_layouts();
        let opts = Options::default();
        let (runs, ceilings) = run_suite("shipped", &layouts[..1], &opts, 2, || {}).expect("runs");
        assert_eq!(ceilings.len(), 6);
        assert_eq!(runs.len(), 18);
        for c in &ceilings {
            let t = c.time.expect("some order finishes");
            assert_eq!(c.order.len(), 3);
            // Recompute the best order by hand.
            let l = &layouts[0];
            let cfg = Config {
                layout: 0,
                pattern: c.human.parse().expect("pattern"),
                op: c.operator,
                seed: c.seed,
                model: HumanModel::OMNISCIENT,
            };
            let best = permutations(3)
                .iter()
                .filter_map(|o| run_order(l, &cfg, o, IntentParams::default()).expect("runs"))
                .fold(f64::INFINITY, f64::min);
            assert_eq!(t, best);
        }
        for r in &runs {
            assert!(!r.timed_out);
            assert_eq!(r.progress.last(), Some(&1.0), "every episode finishes");
            assert!(
                r.progress.windows(2).all(|w| w[0] <= w[1]),
                "progress never drops"
            );
        }
        let md = table1(&runs, &ceilings, &["noncoop", "proposed", "lookahead"]);
        assert!(md.contains("Hindsight ceiling"), "{md}");
        assert!(md.contains("| Non-cooperative (baseline) | 6 |"), "{md}");
    }
}
