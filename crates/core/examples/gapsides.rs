//! Which side of the bounded fallback's certificate is loose: per instance, the exact optimum
//! (the search with its budgets raised, offline), the bounded policy's value and its certified
//! lower bound with the exact limit lowered below the instance's size, so that
//! policy − optimum (the policy's excess) and optimum − bound (the bound's shortfall) can be
//! told apart (issue 37, "land first").
//!
//! `cargo run --release -p coplan-core --example gapsides -- [--family long|random]
//! [--ns 12,14,16,18,20] [--costs 10:1,1:1] [--legs 1] [--seeds 8] [--below 4] [--exact-steps N]`
//! prints one line per instance as it is solved, then a markdown table. The bounded run uses
//! the default budgets and `exact_limit = n − below`; the exact run has no object limit, a
//! 2^28-word memory budget, `--exact-steps` steps (default 4 × 10^8) and `--exact-seconds` of
//! wall-clock time (default 60, in a child process), and an instance whose exact search does
//! not finish in them is reported without an optimum. The families and their
//! seeds are those of `tests/common/families.rs` (long hypotheses: seeds 300–307).
#![allow(missing_docs)]
use std::time::Instant;

use coplan_core::random::random_problem;
use coplan_core::{Costs, Method, Problem, Solver};

#[path = "../tests/common/families.rs"]
mod families;

/// What the command line asks for.
struct Options {
    long: bool,
    /// Legs the long family's candidates are dealt round (`--legs`, default 1).
    legs: usize,
    ns: Vec<usize>,
    costs: Vec<(f64, f64)>,
    seeds: usize,
    below: usize,
    exact_steps: u64,
    /// Wall-clock limit of one exact solve (`--exact-seconds`, default 60).
    exact_seconds: f64,
    /// `--one-exact n:λ1:λ2:seed`: solve that instance exactly, print `OPT value steps`, exit.
    one: Option<(usize, (f64, f64), u64)>,
}

impl Options {
    fn parse() -> Options {
        let mut o = Options {
            long: true,
            legs: 1,
            ns: vec![12, 14, 16, 18, 20],
            costs: vec![(10.0, 1.0), (1.0, 1.0)],
            seeds: 8,
            below: 4,
            exact_steps: 400_000_000,
            exact_seconds: 60.0,
            one: None,
        };
        let args: Vec<String> = std::env::args().skip(1).collect();
        for pair in args.chunks(2) {
            let [flag, value] = pair else {
                panic!("flags take a value: {pair:?}")
            };
            let list = || value.split(',').map(str::trim);
            match flag.as_str() {
                "--family" => o.long = value == "long",
                "--ns" => o.ns = list().map(|v| v.parse().expect("n")).collect(),
                "--costs" => {
                    o.costs = list()
                        .map(|c| {
                            let (q, v) = c.split_once(':').expect("costs as λ1:λ2");
                            (q.parse().expect("λ1"), v.parse().expect("λ2"))
                        })
                        .collect()
                }
                "--seeds" => o.seeds = value.parse().expect("seeds"),
                "--legs" => o.legs = value.parse().expect("legs"),
                "--below" => o.below = value.parse().expect("below"),
                "--exact-steps" => o.exact_steps = value.parse().expect("steps"),
                "--exact-seconds" => o.exact_seconds = value.parse().expect("seconds"),
                "--one-exact" => {
                    let f: Vec<&str> = value.split(':').collect();
                    let [n, q, v, seed] = f.as_slice() else {
                        panic!("--one-exact n:λ1:λ2:seed")
                    };
                    o.one = Some((
                        n.parse().expect("n"),
                        (q.parse().expect("λ1"), v.parse().expect("λ2")),
                        seed.parse().expect("seed"),
                    ));
                }
                _ => panic!("unknown flag {flag}"),
            }
        }
        o
    }

    fn problem(&self, seed: u64, n: usize) -> Problem {
        if self.long {
            families::long_hypotheses_legs(seed, n, self.legs)
        } else {
            random_problem(seed, n)
        }
    }

    fn seeds(&self) -> impl Iterator<Item = u64> {
        let all = if self.long {
            families::LONG_SEEDS
        } else {
            families::RANDOM_SEEDS
        };
        all.into_iter().take(self.seeds)
    }
}

/// One instance's figures.
struct Row {
    n: usize,
    costs: (f64, f64),
    seed: u64,
    /// The exact optimum and its search's steps, when it finished within its budget.
    optimum: Option<(f64, u64)>,
    policy: f64,
    bound: f64,
    /// Which fallback produced the policy and the bound (`certificate_sources`).
    method: String,
    seconds: f64,
}

fn costs(c: (f64, f64)) -> Costs {
    Costs {
        query: c.0,
        verify: c.1,
        distance: None,
    }
}

/// The exact optimum with raised budgets, or `None` when the search ran out of them.
fn optimum_here(p: &Problem, c: (f64, f64), steps: u64) -> Option<(f64, u64)> {
    let mut s = Solver::new(p, costs(c))
        .expect("valid costs")
        .exact_limit(coplan_core::policy::MAX_OBJECTS)
        .max_table_entries(1 << 28)
        .max_search_steps(steps);
    let v = s.solve(p.initial_belief());
    matches!(s.method(), Method::Exact).then_some((v, s.steps()))
}

/// [`optimum_here`] in a child process (this example, `--one-exact`) killed after `seconds`:
/// a search that runs out of steps falls back to the bounded policy, which at these budgets
/// costs as much again, so a wall-clock limit is what keeps an unsolvable row cheap.
fn optimum(o: &Options, seed: u64, n: usize, c: (f64, f64)) -> Option<(f64, u64)> {
    let me = std::env::current_exe().expect("the example's own path");
    let mut child = std::process::Command::new(me)
        .args(["--family", if o.long { "long" } else { "random" }])
        .args(["--legs", &o.legs.to_string()])
        .args(["--exact-steps", &o.exact_steps.to_string()])
        .args(["--one-exact", &format!("{n}:{}:{}:{seed}", c.0, c.1)])
        .stdout(std::process::Stdio::piped())
        .spawn()
        .expect("the example can run itself");
    let start = Instant::now();
    while child.try_wait().expect("child status").is_none() {
        if start.elapsed().as_secs_f64() > o.exact_seconds {
            child.kill().expect("kill the child it started");
            child.wait().expect("reap it");
            return None;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let out = child.wait_with_output().expect("child output");
    let text = String::from_utf8_lossy(&out.stdout);
    let mut words = text.split_whitespace();
    match (words.next(), words.next(), words.next()) {
        (Some("OPT"), Some(v), Some(st)) => Some((v.parse().ok()?, st.parse().ok()?)),
        _ => None,
    }
}

/// The bounded policy with the default budgets and exact limit `limit`: (value, bound,
/// where they come from, seconds).
fn bounded(p: &Problem, c: (f64, f64), limit: usize) -> (f64, f64, String, f64) {
    let t = Instant::now();
    let mut s = Solver::new(p, costs(c))
        .expect("valid costs")
        .exact_limit(limit);
    let v = s.solve(p.initial_belief());
    let lb = s.lower_bound(p.initial_belief()).unwrap_or(f64::NAN);
    let (policy, bound) = s.certificate_sources();
    let kind = match s.method() {
        Method::Exact => "exact".to_string(),
        Method::Bounded(_) => "bounded".to_string(),
        Method::Greedy(why) => format!("GREEDY ({why})"),
    };
    (
        v,
        lb,
        format!("{kind}: {policy} / {bound}"),
        t.elapsed().as_secs_f64(),
    )
}

/// A percentage of the optimum, or a dash without one.
fn pct(part: f64, opt: Option<(f64, u64)>) -> String {
    opt.map_or("—".into(), |(o, _)| format!("{:+.1} %", 100.0 * part / o))
}

fn markdown(rows: &[Row]) {
    println!();
    println!("| n | λ1, λ2 | seed | optimum (steps) | policy | bound | policy − opt | opt − bound | gap | looser side | policy / bound from | time |");
    println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    for r in rows {
        let opt = r.optimum.map_or("—".into(), |(o, st)| {
            format!("{o:.3} ({:.1} M)", st as f64 / 1e6)
        });
        let side = match r.optimum {
            None => "—",
            Some((o, _)) if (r.policy - o) > (o - r.bound) => "policy",
            Some((o, _)) if (r.policy - o) < (o - r.bound) => "bound",
            Some(_) => "neither",
        };
        println!(
            "| {} | {}, {} | {} | {opt} | {:.3} | {:.3} | {} | {} | {:.1} % | {side} | {} | {:.2} s |",
            r.n,
            r.costs.0,
            r.costs.1,
            r.seed,
            r.policy,
            r.bound,
            r.optimum.map_or("—".into(), |(o, _)| pct(r.policy - o, r.optimum)),
            r.optimum.map_or("—".into(), |(o, _)| pct(o - r.bound, r.optimum)),
            100.0 * (r.policy - r.bound) / r.bound,
            r.method,
            r.seconds,
        );
    }
}

fn main() {
    let o = Options::parse();
    if let Some((n, c, seed)) = o.one {
        if let Some((v, steps)) = optimum_here(&o.problem(seed, n), c, o.exact_steps) {
            println!("OPT {v} {steps}");
        }
        return;
    }
    let mut rows = Vec::new();
    for &c in &o.costs {
        for &n in &o.ns {
            for seed in o.seeds() {
                let p = o.problem(seed, n);
                let (policy, bound, method, seconds) = bounded(&p, c, n.saturating_sub(o.below));
                let optimum = optimum(&o, seed, n, c);
                let r = Row {
                    n,
                    costs: c,
                    seed,
                    optimum,
                    policy,
                    bound,
                    method,
                    seconds,
                };
                println!(
                    "n={n} costs={c:?} seed={seed} optimum={:?} policy={policy:.3} bound={bound:.3} {} {seconds:.2}s",
                    r.optimum, r.method
                );
                rows.push(r);
            }
        }
    }
    markdown(&rows);
}
