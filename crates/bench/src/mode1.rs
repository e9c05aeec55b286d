//! The mode-1 benchmark: the scenario suite (and a random-scene sweep) run through the dialogue
//! with a scripted human, for every method and seed.

use std::collections::BTreeMap;
use std::path::Path;

use coplan_core::random::{random_scene, SplitMix64};
use coplan_core::{Costs, ObjectKind, Scene};
use coplan_dialogue::{
    run_session, Config, KnowledgeBase, NoRecord, Offline, ScriptedHuman, Strategy, Truth,
};
use serde::{Deserialize, Serialize};

use crate::stats::{mean, par_map};
use crate::BenchError;

/// A scenario file: the scene, the instruction, and what the simulated human knows.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Scenario {
    /// Unique name.
    pub name: String,
    /// `simple` or `complex`.
    pub category: String,
    /// What the scenario is about, in words.
    #[serde(default)]
    pub description: String,
    /// The semantic map.
    pub scene: Scene,
    /// The instruction.
    pub instruction: String,
    /// The truth: targets and passability.
    pub truth: Truth,
}

/// Reads every `*.json` scenario in `dir`, sorted by name, validating each scene.
pub fn load_scenarios(dir: &Path) -> Result<Vec<Scenario>, BenchError> {
    let files = crate::json_files(dir)?;
    let mut out = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f)
            .map_err(|e| BenchError::Io(format!("{}: {e}", f.display())))?;
        let s: Scenario = serde_json::from_str(&text)
            .map_err(|e| BenchError::Input(format!("{}: {e}", f.display())))?;
        s.scene
            .validate()
            .map_err(|e| BenchError::Input(format!("{}: scene: {e}", f.display())))?;
        s.truth
            .validate(&s.scene)
            .map_err(|e| BenchError::Input(format!("{}: truth: {e}", f.display())))?;
        out.push(s);
    }
    if out.is_empty() {
        return Err(BenchError::Input(format!(
            "{}: no scenario files (*.json)",
            dir.display()
        )));
    }
    Ok(out)
}

/// The methods of the comparison, in table order.
pub const METHODS: [Strategy; 4] = [
    Strategy::Passive,
    Strategy::Exhaustive,
    Strategy::Optimistic,
    Strategy::Proposed,
];

/// One run of one scenario with one method and seed.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Run {
    /// Scenario name.
    pub scenario: String,
    /// `simple`, `complex` or `random`.
    pub category: String,
    /// Method name.
    pub method: String,
    /// Seed.
    pub seed: u64,
    /// Right targets and a safe path where one exists.
    pub success: bool,
    /// Targets right.
    pub targets_correct: bool,
    /// Paths pass only through truly passable objects.
    pub safe: bool,
    /// Every leg has a path.
    pub complete: bool,
    /// Questions asked.
    pub queries: usize,
    /// Target questions.
    pub target_queries: usize,
    /// Traversability questions.
    pub traversability_queries: usize,
    /// Objects verified.
    pub objects_verified: usize,
    /// Σ λ1 + |U|·λ2.
    pub interaction_cost: f64,
    /// Total length of the planned paths, metres (0 when incomplete).
    pub path_length: f64,
    /// LLM prompt + completion tokens.
    pub tokens: u64,
    /// LLM calls.
    pub llm_calls: u64,
    /// Planning time, ms.
    pub planning_ms: f64,
    /// The proposed policy's expected obstacle-query cost, when it ran.
    pub expected_cost: Option<f64>,
    /// A sound lower bound on the optimal expected obstacle-query cost (equal to
    /// `expected_cost` when the policy is exact), when the proposed policy ran.
    #[serde(default)]
    pub expected_cost_lower_bound: Option<f64>,
    /// The realised cost of the obstacle questions alone.
    pub obstacle_cost: f64,
    /// A fingerprint of the plan and dialogue, to check that seeds agree.
    pub fingerprint: String,
    /// Error message, if the session failed outright.
    pub error: Option<String>,
}

fn fingerprint(o: &coplan_dialogue::Outcome) -> String {
    let legs = serde_json::to_string(&o.legs).unwrap_or_default();
    let talk: Vec<&str> = o.transcript.iter().map(|t| t.text.as_str()).collect();
    format!("{:x}", coplan_dialogue::fnv1a64(&(legs + &talk.join("|"))))
}

/// Runs one scenario with one method, at the default costs.
pub fn run_one(s: &Scenario, method: Strategy, seed: u64) -> Run {
    run_with(s, method, seed, &Config::default())
}

/// Runs one scenario with one method from the session settings `base` (its costs λ1, λ2, μ and
/// exact limit; strategy and seed are this run's).
pub fn run_with(s: &Scenario, method: Strategy, seed: u64, base: &Config) -> Run {
    let mut human = ScriptedHuman::new(s.truth.clone(), &s.scene);
    let config = Config {
        strategy: method,
        seed,
        ..*base
    };
    let result = run_session(
        &s.scene,
        &s.instruction,
        &mut Offline::new(),
        &mut human,
        &mut NoRecord,
        config,
        KnowledgeBase::default(),
    );
    let mut run = Run {
        scenario: s.name.clone(),
        category: s.category.clone(),
        method: method.name().into(),
        seed,
        success: false,
        targets_correct: false,
        safe: false,
        complete: false,
        queries: 0,
        target_queries: 0,
        traversability_queries: 0,
        objects_verified: 0,
        interaction_cost: 0.0,
        path_length: 0.0,
        tokens: 0,
        llm_calls: 0,
        planning_ms: 0.0,
        expected_cost: None,
        expected_cost_lower_bound: None,
        obstacle_cost: 0.0,
        fingerprint: String::new(),
        error: None,
    };
    match result {
        Ok(o) => {
            let e = coplan_dialogue::session::evaluate_with(&s.scene, &o, &s.truth, config.limits);
            let m = &o.metrics;
            run.success = e.success;
            run.targets_correct = e.targets_correct;
            run.safe = e.safe;
            run.complete = e.complete;
            run.queries = m.queries();
            run.target_queries = m.target_queries;
            run.traversability_queries = m.traversability_queries;
            run.objects_verified = m.objects_verified;
            run.interaction_cost = m.interaction_cost;
            run.path_length = if o.complete() {
                o.legs
                    .iter()
                    .filter_map(|l| l.path.as_ref())
                    .map(|p| p.length)
                    .sum()
            } else {
                0.0
            };
            run.tokens = m.usage.prompt_tokens + m.usage.completion_tokens;
            run.llm_calls = m.usage.calls;
            run.planning_ms = m.planning_time_ms;
            run.expected_cost = m.expected_obstacle_cost;
            run.expected_cost_lower_bound = m.obstacle_cost_lower_bound;
            run.obstacle_cost =
                m.interaction_cost - m.target_queries as f64 * config.costs.batch(1);
            run.fingerprint = fingerprint(&o);
        }
        Err(e) => run.error = Some(e.to_string()),
    }
    run
}

/// A random-scene sweep: `count` scenes from `random_scene` with 2–8 uncertain objects, truths
/// drawn from the priors, the instruction "Fly to the person".
pub fn random_scenarios(count: usize, seed: u64) -> Vec<Scenario> {
    let mut rng = SplitMix64::new(seed);
    (0..count)
        .map(|i| {
            let n = 2 + 2 * (i % 4);
            let (scene, _) = random_scene(seed.wrapping_add(i as u64), n, 0.1);
            let passable: BTreeMap<String, bool> = scene
                .objects
                .iter()
                .filter(|o| o.kind() == ObjectKind::Uncertain)
                .map(|o| (o.id.clone(), rng.unit() < o.passable))
                .collect();
            Scenario {
                name: format!("random-{i}-n{n}"),
                category: "random".into(),
                description: format!("random scene, {n} uncertain objects"),
                scene,
                instruction: "Fly to the person".into(),
                truth: Truth {
                    items: BTreeMap::new(),
                    targets: BTreeMap::new(),
                    passable,
                },
            }
        })
        .collect()
}

/// Runs every scenario × method × seed from the settings `base` (see [`run_with`]) on `jobs`
/// threads; `tick` after each run.
pub fn run_all(
    scenarios: &[Scenario],
    methods: &[Strategy],
    seeds: &[u64],
    base: &Config,
    jobs: usize,
    tick: impl Fn() + Sync,
) -> Vec<Run> {
    let work: Vec<(usize, Strategy, u64)> = scenarios
        .iter()
        .enumerate()
        .flat_map(|(i, _)| {
            methods
                .iter()
                .flat_map(move |&m| seeds.iter().map(move |&s| (i, m, s)))
        })
        .collect();
    par_map(
        &work,
        jobs,
        |&(i, m, s)| run_with(&scenarios[i], m, s, base),
        tick,
    )
}

/// One row of the summary table.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Row {
    /// Method.
    pub method: String,
    /// Category.
    pub category: String,
    /// Runs.
    pub runs: usize,
    /// Share of successful runs.
    pub success_rate: f64,
    /// Mean questions.
    pub queries: f64,
    /// Mean objects verified.
    pub objects_verified: f64,
    /// Mean interaction cost.
    pub interaction_cost: f64,
    /// Mean path length over scenarios every method solved (NaN if none).
    pub path_length: f64,
    /// Scenarios in the path-length comparison.
    pub path_scenarios: usize,
    /// Mean LLM tokens.
    pub tokens: f64,
    /// Mean planning time, ms.
    pub planning_ms: f64,
}

/// The summary per method and category (categories in order of first appearance, then `all`).
pub fn summarise(runs: &[Run], methods: &[String]) -> Vec<Row> {
    let mut cats: Vec<String> = Vec::new();
    for r in runs {
        if !cats.contains(&r.category) {
            cats.push(r.category.clone());
        }
    }
    if cats.len() > 1 {
        cats.push("all".into());
    }
    // Scenarios solved by every method (in every seed).
    let mut solved_by_all: Vec<String> = Vec::new();
    let mut names: Vec<&String> = runs.iter().map(|r| &r.scenario).collect();
    names.sort();
    names.dedup();
    for n in names {
        let ok = methods.iter().all(|m| {
            let rs: Vec<&Run> = runs
                .iter()
                .filter(|r| &r.scenario == n && &r.method == m)
                .collect();
            !rs.is_empty() && rs.iter().all(|r| r.success && r.complete)
        });
        if ok {
            solved_by_all.push(n.clone());
        }
    }
    let mut rows = Vec::new();
    for c in &cats {
        for m in methods {
            let rs: Vec<&Run> = runs
                .iter()
                .filter(|r| &r.method == m && (c == "all" || &r.category == c))
                .collect();
            if rs.is_empty() {
                continue;
            }
            let f = |g: &dyn Fn(&Run) -> f64| mean(&rs.iter().map(|r| g(r)).collect::<Vec<_>>());
            let lengths: Vec<f64> = rs
                .iter()
                .filter(|r| solved_by_all.contains(&r.scenario))
                .map(|r| r.path_length)
                .collect();
            let mut path_names: Vec<&String> = rs
                .iter()
                .filter(|r| solved_by_all.contains(&r.scenario))
                .map(|r| &r.scenario)
                .collect();
            path_names.dedup();
            rows.push(Row {
                method: m.clone(),
                category: c.clone(),
                runs: rs.len(),
                success_rate: rs.iter().filter(|r| r.success).count() as f64 / rs.len() as f64,
                queries: f(&|r| r.queries as f64),
                objects_verified: f(&|r| r.objects_verified as f64),
                interaction_cost: f(&|r| r.interaction_cost),
                path_length: mean(&lengths),
                path_scenarios: path_names.len(),
                tokens: f(&|r| r.tokens as f64),
                planning_ms: f(&|r| r.planning_ms),
            });
        }
    }
    rows
}

/// (scenario, method) pairs whose seeds disagree.
pub fn disagreements(runs: &[Run]) -> Vec<(String, String)> {
    let mut by: BTreeMap<(String, String), Vec<&str>> = BTreeMap::new();
    for r in runs {
        by.entry((r.scenario.clone(), r.method.clone()))
            .or_default()
            .push(&r.fingerprint);
    }
    by.into_iter()
        .filter(|(_, f)| f.windows(2).any(|w| w[0] != w[1]))
        .map(|(k, _)| k)
        .collect()
}

/// The summary as a markdown table.
pub fn table(rows: &[Row]) -> String {
    let mut s = String::from(
        "| category | method | runs | success | queries | objects verified | interaction cost | path length (m) | LLM tokens | planning (ms) |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for r in rows {
        let path = if r.path_length.is_nan() {
            "–".to_string()
        } else {
            format!("{:.2} ({} sc.)", r.path_length, r.path_scenarios)
        };
        s.push_str(&format!(
            "| {} | {} | {} | {:.1} % | {:.2} | {:.2} | {:.2} | {} | {:.0} | {:.2} |\n",
            r.category,
            r.method,
            r.runs,
            100.0 * r.success_rate,
            r.queries,
            r.objects_verified,
            r.interaction_cost,
            path,
            r.tokens,
            r.planning_ms
        ));
    }
    s
}

/// Expected against realised obstacle-query cost of the proposed method, per scenario
/// category: (category, runs, mean expected, mean realised).
pub fn expected_vs_realised(runs: &[Run]) -> Vec<(String, usize, f64, f64)> {
    let mut cats: Vec<String> = Vec::new();
    for r in runs {
        if !cats.contains(&r.category) {
            cats.push(r.category.clone());
        }
    }
    cats.into_iter()
        .filter_map(|c| {
            let rs: Vec<&Run> = runs
                .iter()
                .filter(|r| r.category == c && r.expected_cost.is_some())
                .collect();
            (!rs.is_empty()).then(|| {
                let e = mean(
                    &rs.iter()
                        .filter_map(|r| r.expected_cost)
                        .collect::<Vec<_>>(),
                );
                let o = mean(&rs.iter().map(|r| r.obstacle_cost).collect::<Vec<_>>());
                (c, rs.len(), e, o)
            })
        })
        .collect()
}

/// One point of the sweep over the price on distance: the proposed method on every scenario with
/// `--distance-cost μ` (`mu: None`: the paper's policy, for reference).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct SweepRow {
    /// μ, or `None` for the paper's policy.
    pub mu: Option<f64>,
    /// Runs.
    pub runs: usize,
    /// Share of successful runs.
    pub success_rate: f64,
    /// Mean passability questions (the ones μ trades against flight).
    pub traversability_queries: f64,
    /// Mean questions of any kind.
    pub queries: f64,
    /// Mean interaction cost (λ1 and λ2).
    pub interaction_cost: f64,
    /// Mean flown path length over complete runs, metres.
    pub path_length: f64,
}

/// The sweep: the proposed method on every scenario (seed 0) for the paper's policy and for
/// each μ in `mus` (the other settings from `base`), on `jobs` threads; `tick` after each run.
pub fn distance_sweep(
    scenarios: &[Scenario],
    mus: &[f64],
    base: &Config,
    jobs: usize,
    tick: impl Fn() + Sync,
) -> Vec<SweepRow> {
    let points: Vec<Option<f64>> = std::iter::once(None)
        .chain(mus.iter().map(|&m| Some(m)))
        .collect();
    let work: Vec<(usize, Option<f64>)> = points
        .iter()
        .flat_map(|&mu| (0..scenarios.len()).map(move |i| (i, mu)))
        .collect();
    let runs = par_map(
        &work,
        jobs,
        |&(i, mu)| {
            let config = Config {
                costs: Costs {
                    distance: mu,
                    ..base.costs
                },
                ..*base
            };
            run_with(&scenarios[i], Strategy::Proposed, 0, &config)
        },
        tick,
    );
    points
        .iter()
        .map(|&mu| {
            let rs: Vec<&Run> = work
                .iter()
                .zip(&runs)
                .filter(|((_, m), _)| *m == mu)
                .map(|(_, r)| r)
                .collect();
            let complete: Vec<f64> = rs
                .iter()
                .filter(|r| r.complete)
                .map(|r| r.path_length)
                .collect();
            SweepRow {
                mu,
                runs: rs.len(),
                success_rate: mean(
                    &rs.iter()
                        .map(|r| f64::from(u8::from(r.success)))
                        .collect::<Vec<_>>(),
                ),
                traversability_queries: mean(
                    &rs.iter()
                        .map(|r| r.traversability_queries as f64)
                        .collect::<Vec<_>>(),
                ),
                queries: mean(&rs.iter().map(|r| r.queries as f64).collect::<Vec<_>>()),
                interaction_cost: mean(&rs.iter().map(|r| r.interaction_cost).collect::<Vec<_>>()),
                path_length: mean(&complete),
            }
        })
        .collect()
}

/// The sweep as a markdown table.
pub fn sweep_table(rows: &[SweepRow]) -> String {
    let mut t = String::from(
        "| μ | runs | success | passability questions | questions | interaction cost | path length (m) |\n| --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for r in rows {
        let mu = r.mu.map_or("paper (none)".to_string(), |m| format!("{m}"));
        t.push_str(&format!(
            "| {mu} | {} | {:.0} % | {:.2} | {:.2} | {:.2} | {:.2} |\n",
            r.runs,
            100.0 * r.success_rate,
            r.traversability_queries,
            r.queries,
            r.interaction_cost,
            r.path_length
        ));
    }
    t
}
