//! The pruned, memoised DP against an unpruned brute-force DP over full belief states, and (for
//! n ≤ 3) against the enumeration of every policy tree; plus execution invariants.

use coplan_core::policy::{Belief, Costs, Problem, Solver};
use coplan_core::{execute, Execution, ScriptedSource};
use proptest::prelude::*;

/// Distinct outcome vectors over every completion of belief `b`.
fn outcomes_over_completions(p: &Problem, b: Belief) -> usize {
    let n = p.names().len();
    let unknown: Vec<usize> = (0..n).filter(|&i| !b.known(i)).collect();
    let mut seen = Vec::new();
    for m in 0u64..1 << unknown.len() {
        let mut truth = b.passable;
        for (t, &o) in unknown.iter().enumerate() {
            if m >> t & 1 == 1 {
                truth |= 1 << o;
            }
        }
        let out = p.truth_outcome(truth);
        if !seen.contains(&out) {
            seen.push(out);
        }
    }
    seen.len()
}

fn answers(b: Belief, batch: &[usize], m: u64, priors: &[f64]) -> (Belief, f64) {
    let mut nb = b;
    let mut prob = 1.0;
    for (t, &o) in batch.iter().enumerate() {
        let yes = m >> t & 1 == 1;
        prob *= if yes { priors[o] } else { 1.0 - priors[o] };
        nb = nb.with(o, yes);
    }
    (nb, prob)
}

fn subsets_of(items: &[usize]) -> impl Iterator<Item = Vec<usize>> + '_ {
    (1u64..1 << items.len()).map(move |m| {
        items
            .iter()
            .enumerate()
            .filter(|(t, _)| m >> t & 1 == 1)
            .map(|(_, &o)| o)
            .collect()
    })
}

/// The Bellman equation over {0, 1, unknown}^n with every non-empty batch of unknown objects
/// (relevant or not) and terminality by enumerating completions.
fn brute_force(p: &Problem, c: Costs, b: Belief) -> f64 {
    if outcomes_over_completions(p, b) == 1 {
        return 0.0;
    }
    best_question(p, c, b, &|nb| brute_force(p, c, nb))
}

/// min over non-empty batches U of unknown objects (relevant or not) of λ1 + |U|λ2 + E value(b′).
fn best_question(p: &Problem, c: Costs, b: Belief, value: &dyn Fn(Belief) -> f64) -> f64 {
    let unknown: Vec<usize> = (0..p.names().len()).filter(|&i| !b.known(i)).collect();
    subsets_of(&unknown)
        .map(|u| {
            let e: f64 = (0u64..1 << u.len())
                .map(|m| {
                    let (nb, prob) = answers(b, &u, m, p.priors());
                    if prob == 0.0 {
                        0.0
                    } else {
                        prob * value(nb)
                    }
                })
                .sum();
            c.batch(u.len()) + e
        })
        .fold(f64::INFINITY, f64::min)
}

/// The value-of-information Bellman equation over {0, 1, unknown}^n, written from the issue's
/// definition with no reduction: V(b) = min(stop(b), min over non-empty batches U of unknown
/// objects of λ1 + |U|λ2 + E V(b′)), where stop(b) sums per leg 0 when every candidate holds a
/// known-blocked object, μ × the path cost of the cheapest candidate whose objects are all known
/// passable when there is one, and is +∞ otherwise.
fn brute_force_voi(p: &Problem, c: Costs, b: Belief) -> f64 {
    let mu = c.distance.expect("a price on distance");
    let mut stop = 0.0;
    for (leg, hyps) in p.legs().iter().enumerate() {
        if let Some(k) = hyps.iter().position(|&h| h & !b.passable == 0) {
            stop += mu * p.path_costs()[leg][k];
        } else if hyps.iter().any(|&h| h & b.blocked == 0) {
            stop = f64::INFINITY;
        }
    }
    stop.min(best_question(p, c, b, &|nb| brute_force_voi(p, c, nb)))
}

/// Problems with path costs: per leg ascending costs from random increments.
fn priced_problem_strategy(max_n: usize) -> impl Strategy<Value = Problem> {
    (
        problem_strategy(max_n),
        prop::collection::vec(0.0..8.0f64, 12),
    )
        .prop_map(|(p, steps)| {
            let mut k = 0;
            let costs = p
                .legs()
                .iter()
                .map(|leg| {
                    let mut total = 2.0;
                    leg.iter()
                        .map(|_| {
                            total += steps[k % steps.len()];
                            k += 1;
                            total
                        })
                        .collect()
                })
                .collect();
            p.with_path_costs(costs).expect("ascending costs")
        })
}

fn priced_costs_strategy() -> impl Strategy<Value = Costs> {
    (
        prop_oneof![Just((10.0, 1.0)), (0.0..20.0f64, 0.0..5.0f64)],
        prop_oneof![Just(0.0), 0.0..10.0f64],
    )
        .prop_map(|((query, verify), mu)| Costs {
            query,
            verify,
            distance: Some(mu),
        })
}

/// Every policy tree's expected cost, enumerated (the cross product of the children's trees).
fn all_tree_costs(p: &Problem, c: Costs, b: Belief) -> Vec<f64> {
    if outcomes_over_completions(p, b) == 1 {
        return vec![0.0];
    }
    let unknown: Vec<usize> = (0..p.names().len()).filter(|&i| !b.known(i)).collect();
    let mut out = Vec::new();
    for u in subsets_of(&unknown) {
        let mut acc = vec![c.batch(u.len())];
        for m in 0u64..1 << u.len() {
            let (nb, prob) = answers(b, &u, m, p.priors());
            let child = all_tree_costs(p, c, nb);
            acc = acc
                .iter()
                .flat_map(|a| child.iter().map(move |x| a + prob * x))
                .collect();
        }
        out.extend(acc);
    }
    out
}

fn problem_strategy(max_n: usize) -> impl Strategy<Value = Problem> {
    problems(1, max_n, 5)
}

/// Problems with more candidates per leg (up to 9), to give the search's bounds room.
fn wide_problem_strategy(max_n: usize) -> impl Strategy<Value = Problem> {
    problems(2, max_n, 9)
}

/// Problems of `min_n..=max_n` objects, 1–2 legs of 1..=`max_candidates` candidates of 0–3
/// objects each; a tenth of the priors are exactly 0 and a tenth exactly 1.
fn problems(min_n: usize, max_n: usize, max_candidates: usize) -> impl Strategy<Value = Problem> {
    (min_n..=max_n).prop_flat_map(move |n| {
        let prior = prop_oneof![
            8 => 0.05..0.95f64,
            1 => Just(0.0),
            1 => Just(1.0),
        ];
        let hyp = prop::collection::vec(0..n, 0..=3);
        let leg = prop::collection::vec(hyp, 1..=max_candidates);
        (
            prop::collection::vec(prior, n),
            prop::collection::vec(leg, 1..=2),
        )
            .prop_map(move |(priors, legs)| {
                let names = (0..n).map(|i| format!("o{i}")).collect();
                Problem::new(names, priors, legs).expect("valid")
            })
    })
}

/// The solver's run under every truth assignment of positive prior probability: (the truth,
/// its probability, the run).
fn every_truth(p: &Problem, s: &mut Solver<'_>) -> Vec<(u64, f64, Execution)> {
    let n = p.names().len();
    (0u64..1 << n)
        .filter_map(|truth| {
            let prob: f64 = (0..n)
                .map(|i| {
                    let q = p.priors()[i];
                    if truth >> i & 1 == 1 {
                        q
                    } else {
                        1.0 - q
                    }
                })
                .product();
            if prob == 0.0 {
                return None;
            }
            let map = (0..n)
                .map(|i| (format!("o{i}"), truth >> i & 1 == 1))
                .collect();
            let run = execute(s, &mut ScriptedSource::new(map)).expect("runs");
            Some((truth, prob, run))
        })
        .collect()
}

/// Questions cheap against verifications (λ1 ≤ λ2): the hardest case for the search's pruning.
fn cheap_question_costs() -> impl Strategy<Value = Costs> {
    (0.0..2.0f64, 0.5..3.0f64).prop_map(|(query, verify)| Costs {
        query,
        verify,
        distance: None,
    })
}

fn costs_strategy() -> impl Strategy<Value = Costs> {
    prop_oneof![
        2 => Just(Costs::default()),
        1 => (0.0..20.0f64, 0.0..5.0f64).prop_map(|(query, verify)| Costs { query, verify, distance: None }),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn dp_equals_brute_force(p in problem_strategy(5), c in costs_strategy()) {
        let b = p.initial_belief();
        let mut s = Solver::new(&p, c).expect("solver");
        let v = s.solve(b);
        let bf = brute_force(&p, c, b);
        prop_assert!((v - bf).abs() <= 1e-9 * (1.0 + bf), "dp {} vs brute force {}", v, bf);
    }

    #[test]
    fn value_of_information_equals_brute_force(
        p in priced_problem_strategy(6),
        c in priced_costs_strategy(),
    ) {
        let b = p.initial_belief();
        let mut s = Solver::new(&p, c).expect("solver");
        let v = s.solve(b);
        let bf = brute_force_voi(&p, c, b);
        prop_assert!((v - bf).abs() <= 1e-9 * (1.0 + bf), "dp {} vs brute force {}", v, bf);
        // The greedy fallback with stopping is a policy too: never below the optimum.
        let greedy = Solver::new(&p, c).expect("solver").exact_limit(0).solve(b);
        prop_assert!(greedy + 1e-9 >= v, "greedy {} below the optimum {}", greedy, v);
    }

    #[test]
    fn value_of_information_runs_average_to_expected_and_fly_known_safe_paths(
        p in priced_problem_strategy(5),
        c in priced_costs_strategy(),
    ) {
        // E over all truths of (questions + μ × flown path) equals V; every flown candidate's
        // objects were answered passable (or were certain).
        let mut s = Solver::new(&p, c).expect("solver");
        let v = s.solve(p.initial_belief());
        let mut mean = 0.0;
        for (_, prob, run) in every_truth(&p, &mut s) {
            for (leg, out) in run.outcomes.iter().enumerate() {
                match out {
                    Some(k) => prop_assert!(p.legs()[leg][*k] & !run.belief.passable == 0,
                        "leg {} flies candidate {} without every object known passable", leg, k),
                    None => prop_assert!(p.legs()[leg].iter().all(|&h| h & run.belief.blocked != 0),
                        "leg {} gives up while a candidate may be safe", leg),
                }
            }
            mean += prob * (run.cost + run.flight_cost);
        }
        prop_assert!((mean - v).abs() <= 1e-9 * (1.0 + v), "mean {} vs V {}", mean, v);
    }

    #[test]
    fn dp_equals_best_enumerated_tree(p in problem_strategy(3), c in costs_strategy()) {
        let b = p.initial_belief();
        let mut s = Solver::new(&p, c).expect("solver");
        let v = s.solve(b);
        let best = all_tree_costs(&p, c, b).into_iter().fold(f64::INFINITY, f64::min);
        prop_assert!((v - best).abs() <= 1e-9 * (1.0 + best), "dp {} vs trees {}", v, best);
    }

    #[test]
    fn execution_ends_with_the_true_outcome(p in problem_strategy(8), truth in any::<u64>()) {
        let n = p.names().len();
        let truth = {
            // Objects with prior 0 or 1 are what their prior says.
            let mut t = truth & ((1u64 << n) - 1);
            for (i, &q) in p.priors().iter().enumerate() {
                if q <= 0.0 { t &= !(1 << i); }
                if q >= 1.0 { t |= 1 << i; }
            }
            t
        };
        let mut s = Solver::new(&p, Costs::default()).expect("solver");
        let expected = s.solve(p.initial_belief());
        let map = (0..n).map(|i| (format!("o{i}"), truth >> i & 1 == 1)).collect();
        let run = execute(&mut s, &mut ScriptedSource::new(map)).expect("runs");
        prop_assert_eq!(run.outcomes, p.truth_outcome(truth));
        // Never asks about an object twice, never asks an object with a certain prior.
        let mut asked = 0u64;
        for t in &run.turns {
            for &o in &t.asked {
                prop_assert!(asked >> o & 1 == 0);
                prop_assert!(p.priors()[o] > 0.0 && p.priors()[o] < 1.0);
                asked |= 1 << o;
            }
        }
        prop_assert!(run.cost >= 0.0 && expected >= 0.0);
    }

    #[test]
    fn realised_cost_averages_to_expected(p in problem_strategy(5)) {
        // E over all truths (weighted by priors) of the realised cost equals V(s0).
        let mut s = Solver::new(&p, Costs::default()).expect("solver");
        let v = s.solve(p.initial_belief());
        let mut mean = 0.0;
        for (_, prob, run) in every_truth(&p, &mut s) {
            mean += prob * run.cost;
        }
        prop_assert!((mean - v).abs() <= 1e-9 * (1.0 + v), "mean {} vs V {}", mean, v);
    }

    #[test]
    fn the_bounded_fallback_brackets_the_optimum_and_runs_to_its_expected_cost(
        p in problem_strategy(7),
        c in costs_strategy(),
        cut in 1usize..5,
    ) {
        // Forced: the exact limit below the number of relevant objects.
        let b = p.initial_belief();
        let k = p.relevant(b).count_ones() as usize;
        prop_assume!(k >= 2);
        let limit = k.saturating_sub(cut).max(1);
        let exact = Solver::new(&p, c).expect("solver").solve(b);
        let mut s = Solver::new(&p, c).expect("solver").exact_limit(limit);
        let ub = s.solve(b);
        let lb = s.lower_bound(b).expect("a bound for the paper's objective");
        let tol = 1e-9 * (1.0 + exact);
        prop_assert!(lb <= exact + tol, "lower bound {} above the optimum {}", lb, exact);
        prop_assert!(exact <= ub + tol, "policy {} below the optimum {}", ub, exact);
        prop_assert!(s.method().fallback_reason().is_some());
        // The reported expected cost is the policy's: the mean realised cost over every truth.
        let mut mean = 0.0;
        for (truth, prob, run) in every_truth(&p, &mut s) {
            prop_assert_eq!(&run.outcomes, &p.truth_outcome(truth));
            mean += prob * run.cost;
        }
        prop_assert!((mean - ub).abs() <= 1e-9 * (1.0 + ub), "mean {} vs expected {}", mean, ub);
    }

    #[test]
    fn the_bounded_fallback_on_few_steps_runs_to_its_expected_cost(
        p in problem_strategy(7),
        c in costs_strategy(),
        cut in 1usize..5,
        steps in 1u64..200,
    ) {
        // With few steps the tail states' shared budget (issue 37) runs out part way: the
        // tails past it take the greedy batch, in the value and in the run alike.
        let b = p.initial_belief();
        let k = p.relevant(b).count_ones() as usize;
        prop_assume!(k >= 2);
        let limit = k.saturating_sub(cut).max(1);
        let exact = Solver::new(&p, c).expect("solver").solve(b);
        let mut s = Solver::new(&p, c)
            .expect("solver")
            .exact_limit(limit)
            .max_search_steps(steps);
        let ub = s.solve(b);
        let tol = 1e-9 * (1.0 + exact);
        prop_assert!(exact <= ub + tol, "policy {} below the optimum {}", ub, exact);
        let lb = s.lower_bound(b).expect("a bound for the paper's objective");
        prop_assert!(lb <= exact + tol, "lower bound {} above the optimum {}", lb, exact);
        let mut mean = 0.0;
        for (truth, prob, run) in every_truth(&p, &mut s) {
            prop_assert_eq!(&run.outcomes, &p.truth_outcome(truth));
            mean += prob * run.cost;
        }
        prop_assert!((mean - ub).abs() <= 1e-9 * (1.0 + ub), "mean {} vs expected {}", mean, ub);
    }

    #[test]
    fn the_search_equals_the_table_dp_and_runs_to_its_value(
        p in wide_problem_strategy(9),
        c in prop_oneof![costs_strategy(), cheap_question_costs()],
    ) {
        // The branch and bound (default) against the reference tables, at every cost ratio,
        // and its stored batches achieve its value (the mean realised cost over every truth).
        let b = p.initial_belief();
        let mut tables = Solver::new(&p, c).expect("solver").reference_tables();
        let want = tables.solve(b);
        let mut s = Solver::new(&p, c).expect("solver");
        let v = s.solve(b);
        prop_assert!(matches!(s.method(), coplan_core::Method::Exact));
        prop_assert!((v - want).abs() <= 1e-9 * (1.0 + want), "search {} vs tables {}", v, want);
        // Near-ties are broken alike: the same first question.
        prop_assert_eq!(s.batch(b), tables.batch(b));
        let mut mean = 0.0;
        for (truth, prob, run) in every_truth(&p, &mut s) {
            prop_assert_eq!(&run.outcomes, &p.truth_outcome(truth));
            mean += prob * run.cost;
        }
        prop_assert!((mean - v).abs() <= 1e-9 * (1.0 + v), "mean {} vs V {}", mean, v);
    }

    #[test]
    fn the_search_equals_the_table_dp_with_a_price_on_distance(
        p in priced_problem_strategy(8),
        c in priced_costs_strategy(),
    ) {
        let b = p.initial_belief();
        let mut tables = Solver::new(&p, c).expect("solver").reference_tables();
        let want = tables.solve(b);
        let mut s = Solver::new(&p, c).expect("solver");
        let v = s.solve(b);
        prop_assert!((v - want).abs() <= 1e-9 * (1.0 + want), "search {} vs tables {}", v, want);
        prop_assert_eq!(s.batch(b), tables.batch(b));
    }

    #[test]
    fn out_of_steps_the_search_falls_back_with_a_sound_bound(
        p in wide_problem_strategy(8),
        c in costs_strategy(),
        steps in 1u64..40,
    ) {
        let b = p.initial_belief();
        let exact = Solver::new(&p, c).expect("solver").reference_tables().solve(b);
        let mut s = Solver::new(&p, c).expect("solver").max_search_steps(steps);
        let ub = s.solve(b);
        let tol = 1e-9 * (1.0 + exact);
        prop_assert!(exact <= ub + tol, "policy {} below the optimum {}", ub, exact);
        if let Some(why) = s.method().fallback_reason() {
            prop_assert!(why.contains("steps"), "{}", why);
            let lb = s.lower_bound(b).expect("a bound for the paper's objective");
            prop_assert!(lb <= exact + tol, "lower bound {} above the optimum {}", lb, exact);
        } else {
            prop_assert!((ub - exact).abs() <= tol);
        }
    }

    #[test]
    fn greedy_is_never_better_than_exact(p in problem_strategy(6)) {
        let b = p.initial_belief();
        let exact = Solver::new(&p, Costs::default()).expect("solver").solve(b);
        let mut g = Solver::new(&p, Costs::default()).expect("solver").exact_limit(0);
        let greedy = g.solve(b);
        prop_assert!(greedy + 1e-9 >= exact);
        if p.relevant(b) != 0 {
            // An exact limit of 0 leaves no room for a truncated problem either.
            prop_assert!(matches!(g.method(), coplan_core::Method::Greedy(_)));
        }
    }
}

#[test]
fn value_of_information_equals_brute_force_on_planned_scenes() {
    // Random search-and-rescue scenes, planned by the hypothesis A* (path costs in metres), one
    // leg to the person and a second one back to the start: the DP with a price on distance
    // against the brute-force reference, for prices from free to dear.
    use coplan_core::mission::{Endpoint, Mission, PlanLimits};
    use coplan_core::random::random_scene;
    let mut compared = 0;
    for seed in 0..30u64 {
        let (scene, person) = random_scene(seed, 2 + (seed % 5) as usize, 0.1);
        let start = Endpoint::Point(scene.robot.start);
        let route = [start, Endpoint::Object(person), start];
        let Ok(mission) = Mission::plan(&scene, &route, PlanLimits::default()) else {
            continue;
        };
        let p = &mission.problem;
        if p.names().is_empty() || p.names().len() > 6 {
            continue; // nothing to decide, or too big for the brute force
        }
        for mu in [0.0, 0.5, 2.0, 10.0, 100.0] {
            let c = Costs {
                distance: Some(mu),
                ..Costs::default()
            };
            let b = p.initial_belief();
            let v = Solver::new(p, c).expect("solver").solve(b);
            let bf = brute_force_voi(p, c, b);
            assert!(
                (v - bf).abs() <= 1e-9 * (1.0 + bf),
                "seed {seed}, μ = {mu}: dp {v} vs brute force {bf}"
            );
            compared += 1;
        }
    }
    assert!(compared >= 50, "only {compared} scene comparisons");
}

#[test]
fn the_search_equals_the_table_dp_on_the_benchmark_sets() {
    // The benchmark's random sets (seeds 100–107) up to 11 objects, at the default costs and
    // with λ1 = λ2 = 1.
    let unit = Costs {
        query: 1.0,
        verify: 1.0,
        distance: None,
    };
    for n in [6, 9, 11] {
        for seed in 100..108 {
            let p = coplan_core::random::random_problem(seed, n);
            for c in [Costs::default(), unit] {
                let b = p.initial_belief();
                let want = Solver::new(&p, c)
                    .expect("solver")
                    .reference_tables()
                    .solve(b);
                let got = Solver::new(&p, c).expect("solver").solve(b);
                assert!(
                    (got - want).abs() <= 1e-9 * (1.0 + want),
                    "n={n} seed={seed} {c:?}: search {got} vs tables {want}"
                );
            }
        }
    }
}

#[test]
fn tree_branches_are_disjoint_and_exhaustive() {
    let names = ["fire", "net", "smoke"].map(String::from).to_vec();
    let p = Problem::new(
        names,
        vec![0.05, 0.5, 0.5],
        vec![vec![vec![0, 1], vec![2], vec![]]],
    )
    .expect("valid");
    let mut s = Solver::new(&p, Costs::default()).expect("solver");
    let tree = s.tree(p.initial_belief(), 1000);
    let coplan_core::PolicyNode::Ask { batch, branches } = tree else {
        panic!("the root asks");
    };
    assert_eq!(batch, vec![0, 2]);
    let total: f64 = branches.iter().map(|b| b.probability).sum();
    assert!((total - 1.0).abs() < 1e-12);
    // Fire blocked: the net does not matter and the smoke decides; fire passable: ask the net.
    assert!(branches.iter().any(|b| b.blocked == vec![0]
        && b.passable == vec![2]
        && matches!(b.then, coplan_core::PolicyNode::Done(_))));
}
