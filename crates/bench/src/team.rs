//! The team suites of `coplan bench mode2` (issue 38, beyond the paper): random team layouts
//! with 2 humans + 1 robot, 1 human + 2 robots and 2 + 2 (docs/mode2-seeds.md fixes them and
//! their seeds), every pattern × operator × human model, the per-robot baseline (`noncoop`),
//! the paper's rules per robot (`proposed`) and the joint look-ahead (`lookahead`).
//!
//! The hindsight ceiling of a configuration is the best time over every fixed assignment of the
//! tasks to the robots with every order ([`assignments`]: every ordered partition, n! for one
//! robot, (n + 1)! for two), each simulated against the same humans; it is exact, not a bound,
//! up to [`TEAM_CEILING_MAX`] assignments, and skipped beyond (reported as missing). Runs and
//! ceilings use the one-human suites' records ([`Run`], [`Ceiling`]; a run's human distance is
//! the humans' sum, its intent metrics the humans' mean), so [`crate::mode2::table1`] reads
//! them; [`losses`] adds the per-configuration losses against the baseline.

use coplan_core::intent::{IntentParams, Policy};
use coplan_sim::layout::random_team_suite;
use coplan_sim::team::AgentId;
use coplan_sim::{run_team, HumanModel, Layout, Pattern, TeamEpisode};

use crate::mode2::{Ceiling, Options, Run};
use crate::stats::{mean, par_map};
use crate::BenchError;

/// Layouts per team suite.
pub const TEAM_COUNT: usize = 20;

/// Most fixed assignments the team ceiling simulates per configuration.
pub const TEAM_CEILING_MAX: usize = 5040;

/// A team suite.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TeamSuite {
    /// Humans per layout.
    pub humans: usize,
    /// Robots per layout.
    pub robots: usize,
}

impl TeamSuite {
    /// Every team suite's name.
    pub const NAMES: &'static [&'static str] = &["team-2h1r", "team-1h2r", "team-2h2r"];

    /// Every team suite, in the order of [`TeamSuite::NAMES`].
    pub const ALL: [TeamSuite; 3] = [
        TeamSuite {
            humans: 2,
            robots: 1,
        },
        TeamSuite {
            humans: 1,
            robots: 2,
        },
        TeamSuite {
            humans: 2,
            robots: 2,
        },
    ];

    /// Its name.
    pub fn name(self) -> &'static str {
        let k = Self::ALL.iter().position(|s| *s == self).unwrap_or(0);
        Self::NAMES[k]
    }

    /// Its layouts from the suite seed `seed` (the suite's offset added: 0, 1, 2 in the order
    /// of [`TeamSuite::ALL`]).
    pub fn layouts(self, seed: u64) -> Vec<Layout> {
        let k = Self::ALL.iter().position(|s| *s == self).unwrap_or(0) as u64;
        random_team_suite(seed.wrapping_add(k), TEAM_COUNT, self.humans, self.robots)
    }
}

impl std::str::FromStr for TeamSuite {
    type Err = coplan_core::error::UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::NAMES
            .iter()
            .position(|n| *n == s)
            .map(|k| Self::ALL[k])
            .ok_or_else(|| coplan_core::error::UnknownName {
                what: "team suite",
                given: s.to_string(),
                expected: Self::NAMES,
            })
    }
}

/// Every assignment of tasks `0..n` to `robots` robots with an order each: every ordered
/// partition (each permutation cut into `robots` consecutive lists, possibly empty), sorted.
pub fn assignments(n: usize, robots: usize) -> Vec<Vec<Vec<usize>>> {
    let mut out = Vec::new();
    for perm in crate::mode2::permutations(n) {
        cuts(&perm, robots.max(1), &mut Vec::new(), &mut out);
    }
    out.sort();
    out.dedup();
    out
}

fn cuts(rest: &[usize], robots: usize, cur: &mut Vec<Vec<usize>>, out: &mut Vec<Vec<Vec<usize>>>) {
    if robots == 1 {
        cur.push(rest.to_vec());
        out.push(cur.clone());
        cur.pop();
        return;
    }
    for k in 0..=rest.len() {
        cur.push(rest[..k].to_vec());
        cuts(&rest[k..], robots - 1, cur, out);
        cur.pop();
    }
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
) -> Result<TeamEpisode, BenchError> {
    let bad = |e: coplan_sim::SimError| BenchError::Input(format!("layout {}: {e}", layout.name));
    Ok(TeamEpisode::new(layout, c.pattern, c.op, policy, c.seed)
        .map_err(bad)?
        .with_intent(intent)
        .map_err(bad)?
        .with_human_model(c.model))
}

fn run_policy(
    suite: &str,
    layout: &Layout,
    c: &Config,
    policy: Policy,
    intent: IntentParams,
) -> Result<Run, BenchError> {
    let ep = episode(layout, c, policy, intent)?;
    let r = run_team(&ep, None);
    let mi = r.mean_intent();
    Ok(Run {
        suite: suite.into(),
        human_model: c.model.name().into(),
        layout: layout.name.clone(),
        human: c.pattern.name().into(),
        operator: c.op,
        policy: policy.name().into(),
        seed: c.seed,
        time: r.completion_time,
        timed_out: r.timed_out,
        total_distance: r.total_distance,
        human_distance: r.human_distances.iter().sum(),
        avg_true_prob: mi.avg_true_prob,
        top1: mi.top1,
        robot_tasks: r
            .completions
            .iter()
            .filter(|c| c.by.iter().all(|a| matches!(a, AgentId::Robot(_))))
            .count(),
        progress: Vec::new(),
        remaining: Vec::new(),
        questions: 0,
    })
}

fn run_orders(
    layout: &Layout,
    c: &Config,
    orders: &[Vec<usize>],
    intent: IntentParams,
) -> Result<Option<f64>, BenchError> {
    let ep = episode(layout, c, Policy::NonCooperative, intent)?
        .with_robot_orders(orders.to_vec())
        .map_err(|e| BenchError::Input(format!("layout {}: {e}", layout.name)))?;
    let r = run_team(&ep, None);
    Ok((!r.timed_out).then_some(r.completion_time))
}

fn configs(layouts: &[Layout], opts: &Options) -> Vec<Config> {
    let mut out = Vec::new();
    for &model in &opts.human_models {
        for li in 0..layouts.len() {
            for pattern in Pattern::ALL {
                for op in [1u8, 2] {
                    for r in 0..opts.repeat.max(1) {
                        out.push(Config {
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
    out
}

/// The ceiling's assignments for a layout (empty beyond [`TEAM_CEILING_MAX`] or without it).
fn ceiling_orders(layout: &Layout, opts: &Options) -> Vec<Vec<Vec<usize>>> {
    let (n, m) = (layout.tasks.len(), layout.robot_starts().len());
    let count: usize = (1..=n + m - 1).product::<usize>() / (1..m).product::<usize>().max(1);
    if !opts.ceiling || count > TEAM_CEILING_MAX {
        return Vec::new();
    }
    assignments(n, m)
}

/// Episodes a team suite needs (for progress bars).
pub fn episodes(layouts: &[Layout], opts: &Options) -> usize {
    let per: usize = layouts
        .iter()
        .map(|l| opts.policies.len() + ceiling_orders(l, opts).len())
        .sum();
    per * 3 * 2 * opts.repeat.max(1) * opts.human_models.len()
}

enum Job {
    Policy(Policy),
    Orders(usize),
}

enum Out {
    Run(Box<Run>),
    Orders(Option<f64>),
}

/// Runs a team suite: every layout × 3 patterns × 2 operators × `repeat` seeds × human model,
/// each policy of `opts` (asking is not part of the team suites) and the ceiling.
pub fn run_team_suite(
    suite: &str,
    layouts: &[Layout],
    opts: &Options,
    jobs: usize,
    tick: impl Fn() + Sync,
) -> Result<(Vec<Run>, Vec<Ceiling>), BenchError> {
    let configs = configs(layouts, opts);
    let orders: Vec<Vec<Vec<Vec<usize>>>> =
        layouts.iter().map(|l| ceiling_orders(l, opts)).collect();
    let mut work = Vec::new();
    for (ci, c) in configs.iter().enumerate() {
        work.extend(opts.policies.iter().map(|&p| (ci, Job::Policy(p))));
        work.extend((0..orders[c.layout].len()).map(|k| (ci, Job::Orders(k))));
    }
    let outs = par_map(
        &work,
        jobs,
        |(ci, job)| {
            let c = &configs[*ci];
            let l = &layouts[c.layout];
            match job {
                Job::Policy(p) => {
                    run_policy(suite, l, c, *p, opts.intent).map(|r| Out::Run(Box::new(r)))
                }
                Job::Orders(k) => {
                    run_orders(l, c, &orders[c.layout][*k], opts.intent).map(Out::Orders)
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
            (Job::Orders(k), Out::Orders(Some(t))) if best[*ci].is_none_or(|(b, _)| t < b) => {
                best[*ci] = Some((t, *k));
            }
            _ => {}
        }
    }
    let ceilings = if opts.ceiling {
        configs
            .iter()
            .zip(best)
            .map(|(c, b)| ceiling_record(suite, &layouts[c.layout], c, &orders[c.layout], b))
            .collect()
    } else {
        Vec::new()
    };
    Ok((runs, ceilings))
}

fn ceiling_record(
    suite: &str,
    l: &Layout,
    c: &Config,
    orders: &[Vec<Vec<usize>>],
    b: Option<(f64, usize)>,
) -> Ceiling {
    Ceiling {
        suite: suite.into(),
        human_model: c.model.name().into(),
        layout: l.name.clone(),
        human: c.pattern.name().into(),
        operator: c.op,
        seed: c.seed,
        time: b.map(|(t, _)| t),
        // Robot k's list as `rk:id,id`, the lists joined by `|`.
        order: b
            .map(|(_, k)| {
                orders[k]
                    .iter()
                    .enumerate()
                    .map(|(r, o)| {
                        let ids: Vec<&str> = o.iter().map(|&i| l.tasks[i].id.as_str()).collect();
                        format!("r{r}:{}", ids.join(","))
                    })
                    .collect()
            })
            .unwrap_or_default(),
    }
}

/// Per-configuration losses against the baseline (the first policy): for every other policy,
/// the configurations where it is slower, their share, the mean and the worst loss.
pub fn losses(runs: &[Run], policies: &[&str]) -> String {
    let base = policies.first().copied().unwrap_or("noncoop");
    let mut s = String::from(
        "| method | configurations | slower than the baseline | mean loss where slower (s) | worst loss (s) | faster | mean change (s) |\n| --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for p in policies.iter().skip(1) {
        let pairs: Vec<f64> = runs
            .iter()
            .filter(|r| r.policy == *p)
            .filter_map(|r| {
                runs.iter()
                    .find(|b| {
                        b.policy == base
                            && b.layout == r.layout
                            && b.human == r.human
                            && b.operator == r.operator
                            && b.seed == r.seed
                    })
                    .map(|b| r.time - b.time)
            })
            .collect();
        let slower: Vec<f64> = pairs.iter().copied().filter(|&d| d > 1e-9).collect();
        let faster = pairs.iter().filter(|&&d| d < -1e-9).count();
        s.push_str(&format!(
            "| {p} | {} | {} ({:.0} %) | {} | {:.2} | {faster} | {:+.2} |\n",
            pairs.len(),
            slower.len(),
            100.0 * slower.len() as f64 / pairs.len().max(1) as f64,
            if slower.is_empty() {
                "–".into()
            } else {
                format!("{:.2}", mean(&slower))
            },
            slower.iter().copied().fold(0.0, f64::max),
            mean(&pairs),
        ));
    }
    s
}
