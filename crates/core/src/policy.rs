//! The decision tree T and the exact query policy over it.
//!
//! After the hypothesis search, each leg of a mission has a cost-ordered list of candidates, each
//! resting on a hypothesis H (a set of uncertain objects assumed passable). For a truth
//! assignment of the objects, T picks per leg the cheapest candidate whose H holds, or "no safe
//! path". The robot asks the human batches U of objects, paying λ1 + |U|·λ2 a batch, until every
//! leg's outcome is certain; the paper's Bellman equation (section "Uncertainty-Mitigation Joint
//! Planning", Algorithm 1) gives the batches of least expected cost under independent
//! Bernoulli(p_i) answers.
//!
//! The dynamic program here is exact and provably keeps the optimum while pruning:
//! - A belief state is reduced to its *residual structure*: per leg, the candidates still
//!   possible, each with only its still-unknown objects, dropping any candidate whose residual
//!   contains an earlier one's (it can never be chosen). The value of a state depends on nothing
//!   else, so states with equal structure share one memo entry.
//! - After that reduction an object is relevant exactly when it occurs in some residual (a short
//!   proof is in `docs/policy.md`); asking an irrelevant object costs λ2 and changes no outcome,
//!   so batches are drawn from relevant objects only.
//! - For a state with k relevant objects, the expected value of every batch is read from a table
//!   of 2^k entries filled by conditioning on one object at a time, so each state costs O(2^k)
//!   rather than the O(3^k) of enumerating batches and answers separately. That table DP is the
//!   reference ([`Solver::reference_tables`]); by default the same equation is solved by a
//!   branch and bound (`search.rs`) that weighs a batch only while an admissible lower bound on
//!   its cost is below the best found, which at n = 16 needs a fraction of the tables.
//!
//! With a price on distance ([`Costs::distance`], the value of information) the same DP also
//! weighs stopping: at any belief the robot may fly each leg's cheapest candidate known to be
//! safe, and asks only while a question is worth it.
//!
//! Above a configurable number of relevant objects (or a memory budget) the solver says so and
//! falls back to the *bounded* policy: exact on a truncated problem (each leg's cheapest
//! candidates, as many as fit the limit, none for a leg whose cheapest does not fit), whose value is a sound lower bound on the optimum, so
//! the fallback certifies how far from optimal it may be ([`Solver::lower_bound`]). The last
//! resort is a documented greedy policy: at each step it asks, together, the unknown objects of
//! every undetermined leg's cheapest still-possible candidate.

use std::sync::Arc;

use rustc_hash::FxHashMap;

use crate::error::{ExecError, PolicyError};

/// Most objects one decision may involve (bit 63 is reserved as a separator).
pub const MAX_OBJECTS: usize = 63;

/// Default number of relevant objects up to which the exact DP runs (sized from
/// `crates/core/benches/policy.rs`; see `docs/benchmarks.md`).
pub const DEFAULT_EXACT_LIMIT: usize = 16;

/// Default memory budget of the exact solver in 8-byte words (table entries of the table DP,
/// memo words of the search): 2^26 words, 512 MiB.
pub const DEFAULT_MAX_TABLE_ENTRIES: u64 = 1 << 26;

/// Default step budget of the exact search (about 1–1.5 s on the benchmark machine; see
/// [`Solver::max_search_steps`]). 3 × 2^20: 2^21 before the batch walk's visits counted too
/// (they add about a third to the count for the same work).
pub const DEFAULT_MAX_SEARCH_STEPS: u64 = 3 << 20;

/// The factor on the search's lower bounds in the weighted search of the bounded fallback (see
/// `docs/policy.md`): 2 found the optimum or came within 2 % of it on the long-hypotheses sets
/// of 16 objects in a twentieth of the exact search's steps (`docs/benchmarks.md`).
const HEURISTIC_WEIGHT: f64 = 2.0;

/// The weighted search's second try, where the first did not fit its budget: at n = 24 on the
/// long-hypotheses sets, 16 fits in a quarter of the steps more often than 4 or 8 fit in half
/// (`docs/benchmarks.md`).
const FALLBACK_WEIGHT: f64 = 16.0;

/// How many step budgets the bounded policy's tail states (where every kept candidate of a leg
/// is blocked and what remains fits the exact limit) take for their exact solves together; past
/// them a tail takes the greedy batch. Half a budget made the policy worse by up to 32 % on long
/// hypotheses at n = 18–20, λ1 = λ2 = 1, four by up to 31 % on two of sixteen sets, eight on
/// none, while two and three legs at n = 24 take at most 10 s in all instead of up to 67 s
/// (under load; `docs/benchmarks.md`).
const TAIL_BUDGETS: u64 = 8;

/// The weighted search's third try (an eighth of the steps), where neither of the first two fit.
const LAST_WEIGHT: f64 = 64.0;

/// The weighted search's fourth try (a sixteenth of the steps), where none of the first three
/// fit: on the long-hypotheses sets of 32 objects it fits on five of eight, whose policies are
/// then 3–32 % cheaper than the truncated problem's (`docs/benchmarks.md`, issue 37's fourth
/// pass).
const FINAL_WEIGHT: f64 = 256.0;

const SEP: u64 = u64::MAX;

mod products;
mod search;

/// λ1 and λ2 of the paper, and optionally a price on flying (value of information).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Costs {
    /// λ1: the cost of asking one question (one batch), default 10.
    pub query: f64,
    /// λ2: the cost of verifying one object in a batch, default 1.
    pub verify: f64,
    /// μ: the cost of flying per unit of a candidate's path cost, in the units of λ1 and λ2.
    /// `None` (the default) is the paper's policy: questions only, asked until every leg's
    /// outcome is certain. With `Some(μ)` the objective is questions + μ × the flown paths' cost,
    /// and at any belief the robot may stop asking and fly each leg's cheapest candidate already
    /// known to be safe. `Some(0.0)` is not the paper's policy: flying is then free, so the robot
    /// never asks once every leg has a known-safe candidate.
    pub distance: Option<f64>,
}

impl Default for Costs {
    fn default() -> Self {
        Costs {
            query: 10.0,
            verify: 1.0,
            distance: None,
        }
    }
}

impl Costs {
    /// The names every front end gives the mode-1 cost parameters (flags in kebab case, JSON
    /// fields and ROS parameters as written): λ1, λ2, μ, and the solver's exact limit
    /// ([`Solver::exact_limit`], default [`DEFAULT_EXACT_LIMIT`]), which travels with them.
    pub const NAMES: [&'static str; 4] =
        ["query_cost", "verify_cost", "distance_cost", "exact_limit"];

    /// Checks λ1, λ2 and μ are finite and non-negative; the error names the first that is not.
    pub fn validate(&self) -> Result<(), PolicyError> {
        for (name, value) in [
            ("query_cost", self.query),
            ("verify_cost", self.verify),
            ("distance_cost", self.distance.unwrap_or(0.0)),
        ] {
            if !value.is_finite() || value < 0.0 {
                return Err(PolicyError::BadCostParameter { name, value });
            }
        }
        Ok(())
    }

    /// The cost of one batch of `size` objects.
    pub fn batch(&self, size: usize) -> f64 {
        self.query + size as f64 * self.verify
    }
}

/// A decision problem: named objects with priors, and per leg the hypotheses of its candidates
/// in cost order (bit i of a mask is object i).
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    names: Vec<String>,
    priors: Vec<f64>,
    legs: Vec<Vec<u64>>,
    /// Per leg, each candidate's path cost (what the A* minimised); all 0 unless given.
    path_costs: Vec<Vec<f64>>,
}

impl Problem {
    /// Builds a problem. `legs[l]` lists leg l's candidates cheapest first, each as the object
    /// indices its hypothesis assumes passable.
    pub fn new(
        names: Vec<String>,
        priors: Vec<f64>,
        legs: Vec<Vec<Vec<usize>>>,
    ) -> Result<Problem, PolicyError> {
        if names.len() > MAX_OBJECTS {
            return Err(PolicyError::TooManyObjects {
                count: names.len(),
                max: MAX_OBJECTS,
            });
        }
        assert_eq!(names.len(), priors.len(), "one prior per object name");
        for (id, &value) in names.iter().zip(&priors) {
            if !value.is_finite() || !(0.0..=1.0).contains(&value) {
                return Err(PolicyError::BadPrior {
                    id: id.clone(),
                    value,
                });
            }
        }
        let legs: Vec<Vec<u64>> = legs
            .into_iter()
            .map(|leg| {
                leg.into_iter()
                    .map(|h| {
                        h.into_iter().fold(0u64, |m, i| {
                            assert!(i < names.len(), "hypothesis index in range");
                            m | 1 << i
                        })
                    })
                    .collect()
            })
            .collect();
        let path_costs = legs.iter().map(|l| vec![0.0; l.len()]).collect();
        Ok(Problem {
            names,
            priors,
            legs,
            path_costs,
        })
    }

    /// Sets each candidate's path cost, `costs[leg][candidate]`, for the value-of-information
    /// objective ([`Costs::distance`]). Each must be finite, non-negative and no less than the
    /// previous candidate's (the candidates are in cost order: the reduction of belief states
    /// relies on it).
    pub fn with_path_costs(mut self, costs: Vec<Vec<f64>>) -> Result<Problem, PolicyError> {
        assert_eq!(
            costs.iter().map(Vec::len).collect::<Vec<_>>(),
            self.legs.iter().map(Vec::len).collect::<Vec<_>>(),
            "one path cost per candidate"
        );
        for (leg, cs) in costs.iter().enumerate() {
            let mut previous = 0.0;
            for (candidate, &value) in cs.iter().enumerate() {
                if !value.is_finite() || value < previous {
                    return Err(PolicyError::BadPathCost {
                        leg,
                        candidate,
                        value,
                    });
                }
                previous = value;
            }
        }
        self.path_costs = costs;
        Ok(self)
    }

    /// Per leg, each candidate's path cost.
    pub fn path_costs(&self) -> &[Vec<f64>] {
        &self.path_costs
    }

    /// Object names.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Object priors.
    pub fn priors(&self) -> &[f64] {
        &self.priors
    }

    /// Per leg, the candidate hypotheses as bit masks.
    pub fn legs(&self) -> &[Vec<u64>] {
        &self.legs
    }

    /// The initial belief: objects whose prior is exactly 0 or 1 are already known.
    pub fn initial_belief(&self) -> Belief {
        let mut b = Belief::default();
        for (i, &p) in self.priors.iter().enumerate() {
            if p <= 0.0 {
                b.blocked |= 1 << i;
            } else if p >= 1.0 {
                b.passable |= 1 << i;
            }
        }
        b
    }

    /// The residual structure of a belief (the memo key of the DP); with `tagged`, each residual
    /// follows its candidate's index (the value of information depends on which candidate a
    /// residual belongs to, through its path cost).
    fn key(&self, b: Belief, tagged: bool) -> Vec<u64> {
        let mut out = Vec::new();
        for leg in &self.legs {
            reduce_into(leg.iter().copied().enumerate(), b, &mut out, tagged);
            out.push(SEP);
        }
        out
    }

    /// Per leg, the cheapest candidate known to be safe under `b` (every object of its
    /// hypothesis answered passable), or `None` when none is.
    pub fn known_safe(&self, b: Belief) -> Vec<Option<usize>> {
        self.legs
            .iter()
            .map(|leg| leg.iter().position(|&h| h & !b.passable == 0))
            .collect()
    }

    /// Per leg, the candidate T picks when the belief has settled that leg, or `None` for "no
    /// safe path"; the outer `None` while some leg is still open.
    pub fn outcomes(&self, b: Belief) -> Option<Vec<Option<usize>>> {
        self.legs.iter().map(|leg| leg_outcome(leg, b)).collect()
    }

    /// Per leg, whether some candidate is still possible but not known safe (the leg is open
    /// for the value of information).
    fn outcomes_partial(&self, b: Belief) -> Vec<bool> {
        self.legs
            .iter()
            .map(|leg| {
                leg.iter().all(|&h| h & !b.passable != 0) && leg.iter().any(|&h| h & b.blocked == 0)
            })
            .collect()
    }

    /// T itself: per leg, the cheapest candidate whose hypothesis holds under a full truth
    /// assignment (bit set = passable).
    pub fn truth_outcome(&self, passable: u64) -> Vec<Option<usize>> {
        self.legs
            .iter()
            .map(|leg| leg.iter().position(|&h| h & !passable == 0))
            .collect()
    }

    /// The objects whose answer can still change some leg's outcome.
    pub fn relevant(&self, b: Belief) -> u64 {
        relevant_of(&self.key(b, false))
    }
}

/// What is known so far: bits of objects answered passable and answered blocked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Belief {
    /// Objects known passable.
    pub passable: u64,
    /// Objects known blocked (or left unknown by the human and so treated as blocked).
    pub blocked: u64,
}

impl Belief {
    /// The belief with object `i` set.
    pub fn with(self, i: usize, passable: bool) -> Belief {
        let bit = 1u64 << i;
        if passable {
            Belief {
                passable: self.passable | bit,
                blocked: self.blocked & !bit,
            }
        } else {
            Belief {
                passable: self.passable & !bit,
                blocked: self.blocked | bit,
            }
        }
    }

    /// Whether object `i` is known.
    pub fn known(self, i: usize) -> bool {
        (self.passable | self.blocked) >> i & 1 == 1
    }
}

/// Outcome of one leg under a belief: `Some(Some(c))` when candidate c is certain, `Some(None)`
/// when no candidate can hold, `None` while open.
fn leg_outcome(leg: &[u64], b: Belief) -> Option<Option<usize>> {
    let mut open = false;
    for (i, &h) in leg.iter().enumerate() {
        if h & b.blocked != 0 {
            continue;
        }
        if h & !b.passable == 0 {
            return if open { None } else { Some(Some(i)) };
        }
        open = true;
    }
    if open {
        None
    } else {
        Some(None)
    }
}

/// Marks a key word that holds a candidate index, not a residual (residuals use bits 0..63 and
/// the separator is all ones).
const TAG: u64 = 1 << 63;

/// Whether a key word is a residual (not a separator or a candidate tag).
#[inline]
fn is_residual(w: u64) -> bool {
    w & TAG == 0
}

/// Appends a leg's reduced residual list under belief `b` to `out`, from its (candidate index,
/// hypothesis or residual) pairs; with `tagged` each residual follows `TAG | index`.
///
/// A candidate is dropped when an earlier (no more expensive) one's residual is a subset of
/// its own: whenever it would be known safe, so would the earlier one, and the paper's T never
/// picks it either. The list ends at the first empty residual (a candidate known safe).
fn reduce_into(
    leg: impl Iterator<Item = (usize, u64)>,
    b: Belief,
    out: &mut Vec<u64>,
    tagged: bool,
) {
    let start = out.len();
    for (i, h) in leg {
        if h & b.blocked != 0 {
            continue;
        }
        let r = h & !b.passable;
        if out[start..].iter().any(|&q| is_residual(q) && q & !r == 0) {
            continue; // an earlier residual is a subset: this candidate is never chosen
        }
        if tagged {
            out.push(TAG | i as u64);
        }
        out.push(r);
        if r == 0 {
            break;
        }
    }
}

fn relevant_of(key: &[u64]) -> u64 {
    key.iter()
        .filter(|&&m| is_residual(m))
        .fold(0, |a, &m| a | m)
}

/// One leg of a key as (candidate index, residual) pairs (index 0 throughout when untagged).
fn leg_pairs(leg: &[u64]) -> impl Iterator<Item = (usize, u64)> + '_ {
    let mut index = 0usize;
    leg.iter().filter_map(move |&w| {
        if is_residual(w) {
            Some((index, w))
        } else {
            index = (w & !TAG) as usize;
            None
        }
    })
}

/// The legs of a key (without their separators).
fn key_legs(key: &[u64]) -> impl Iterator<Item = &[u64]> {
    // Every leg ends with its separator, so the last one's is the key's last word; a key of no
    // legs is empty and yields none.
    key.split_last()
        .into_iter()
        .flat_map(|(_, body)| body.split(|&w| w == SEP))
}

fn is_terminal(key: &[u64]) -> bool {
    // Every leg is `[]` (no path) or `[0]` (one certain candidate).
    let mut count = 0usize;
    let mut zero = true;
    for &m in key {
        if m != SEP && !is_residual(m) {
            continue; // a candidate tag
        }
        if m == SEP {
            if count > 1 || (count == 1 && !zero) {
                return false;
            }
            count = 0;
            zero = true;
        } else {
            count += 1;
            zero &= m == 0;
        }
    }
    true
}

/// Applies the answer `object = passable` to a residual structure (tagged or not).
fn apply(key: &[u64], object: usize, passable: bool) -> Vec<u64> {
    let mut out = Vec::with_capacity(key.len());
    apply_into(key, object, passable, &mut out);
    out
}

/// [`apply`] into `out` (cleared first), so a caller reuses one buffer for many children.
fn apply_into(key: &[u64], object: usize, passable: bool, out: &mut Vec<u64>) {
    let bit = 1u64 << object;
    let b = if passable {
        Belief {
            passable: bit,
            blocked: 0,
        }
    } else {
        Belief {
            passable: 0,
            blocked: bit,
        }
    };
    let tagged = key.iter().any(|&w| w != SEP && !is_residual(w));
    out.clear();
    for leg in key_legs(key) {
        reduce_into(leg_pairs(leg), b, out, tagged);
        out.push(SEP);
    }
}

/// How the solver produced its policy.
#[derive(Debug, Clone, PartialEq)]
pub enum Method {
    /// The exact dynamic program.
    Exact,
    /// Above the exact range: the cheaper (by its exact expected cost) of two policies, the
    /// weighted search's (the search with its lower bounds doubled, within half the step
    /// budget) and the truncated problem's (the exact policy of each leg's cheapest candidates,
    /// as many as fit in the exact limit, possibly none of a leg's, then, should every kept candidate of a leg turn out
    /// blocked, the exact or greedy policy of what remains), with a sound lower bound on the
    /// optimum: the larger of the truncated problem's exact value and the search's bound at the
    /// root ([`Solver::lower_bound`]).
    Bounded(String),
    /// The greedy fallback, with the reason.
    Greedy(String),
}

impl Method {
    /// Why the policy is not the exact one, if it is not.
    pub fn fallback_reason(&self) -> Option<&str> {
        match self {
            Method::Exact => None,
            Method::Bounded(why) | Method::Greedy(why) => Some(why),
        }
    }
}

/// The bounded fallback: which candidates the truncated problem keeps, and what it bounds.
struct Truncation {
    /// Per leg, the indices of the candidates kept (a prefix of the leg's residual list at the
    /// belief it was made for).
    kept: Vec<Vec<usize>>,
    /// The exact value of the truncated problem at the belief it was made for.
    lower_bound: f64,
    /// Values of the bounded policy by (truncated key, full key).
    memo: FxHashMap<Box<[u64]>, f64>,
    /// The tail states (full keys within the exact limit) whose exact solve ran out of budget:
    /// the policy asks them the greedy batch.
    greedy_tails: rustc_hash::FxHashSet<Box<[u64]>>,
    /// The search steps the tail states' exact solves may still take, together (see
    /// [`TAIL_BUDGETS`]).
    tail_steps: u64,
}

struct Node {
    /// The state's residual structure (shared with the index).
    key: Arc<[u64]>,
    rel: u64,
    /// V(s) once solved; before, a proven lower bound on it (the search's memo).
    value: f64,
    solved: bool,
    /// The reference table DP only: G(s, U) for every U ⊆ rel, indexed by U compressed over
    /// `rel`; entry 0 is V(s).
    table: Vec<f64>,
    /// The optimal batch (global bit mask), 0 at terminal states and where stopping is best.
    best: u64,
    /// The search only: the child states per relevant object (ascending), [no, yes]; `u32::MAX`
    /// until first needed.
    kids: Box<[[u32; 2]]>,
    /// The search only, the paper's objective: the terms of the lower bound on the objects
    /// still to verify (see `search.rs`), computed when the search first needs them.
    chosen: Option<Box<[(f64, u64)]>>,
}

/// The exact query-policy solver, with its memo (reusable across calls on one problem).
pub struct Solver<'p> {
    problem: &'p Problem,
    costs: Costs,
    exact_limit: usize,
    max_entries: u64,
    used_entries: u64,
    nodes: Vec<Node>,
    index: FxHashMap<Arc<[u64]>, u32>,
    /// The search's memo of G(s, P), by state and pending set (see `search.rs`).
    pending: FxHashMap<u64, f64>,
    /// Whether to use the table DP (the reference) instead of the search.
    tables: bool,
    /// A key buffer reused for children (the search).
    scratch: Vec<u64>,
    /// The search's step budget, and the steps taken since the last reset.
    max_steps: u64,
    steps: u64,
    greedy_memo: FxHashMap<Box<[u64]>, f64>,
    method: Method,
    truncation: Option<Truncation>,
    /// The factor on the search's lower bounds: 1 for the exact search, [`HEURISTIC_WEIGHT`] in
    /// the weighted search of the bounded fallback (its values are then those of the policy it
    /// finds, not optima).
    inflate: f64,
    /// The bounded fallback, when it follows the weighted search's policy.
    weighted: Option<Box<Solver<'p>>>,
    /// The bounded fallback's certified lower bound, and the belief it was computed for.
    certified: Option<(Belief, f64)>,
    /// Products of the priors by table lookup (the search's bounds).
    products: products::Products,
    /// The exact search's proven lower bound at the root when it ran out of budget (for the
    /// bounded fallback's certificate).
    exhausted: Option<f64>,
    /// Whether the bounded fallback's certified bound is the optimum itself (a probe solved it).
    optimum_proven: bool,
}

/// Which budget the exact solver ran out of.
#[derive(Debug, Clone, Copy, PartialEq)]
enum OverBudget {
    /// Memory: table entries (the table DP) or memo words (the search).
    Memory,
    /// The search's steps.
    Steps,
}

impl<'p> Solver<'p> {
    /// A solver with λ1, λ2 from `costs`, [`DEFAULT_EXACT_LIMIT`] and
    /// [`DEFAULT_MAX_TABLE_ENTRIES`].
    pub fn new(problem: &'p Problem, costs: Costs) -> Result<Solver<'p>, PolicyError> {
        costs.validate()?;
        Ok(Solver {
            problem,
            costs,
            exact_limit: DEFAULT_EXACT_LIMIT,
            max_entries: DEFAULT_MAX_TABLE_ENTRIES,
            used_entries: 0,
            nodes: Vec::new(),
            index: FxHashMap::default(),
            pending: FxHashMap::default(),
            tables: false,
            scratch: Vec::new(),
            max_steps: DEFAULT_MAX_SEARCH_STEPS,
            steps: 0,
            greedy_memo: FxHashMap::default(),
            method: Method::Exact,
            truncation: None,
            inflate: 1.0,
            weighted: None,
            certified: None,
            products: products::Products::new(&problem.priors),
            exhausted: None,
            optimum_proven: false,
        })
    }

    /// Sets the largest number of relevant objects the exact DP takes on (default
    /// [`DEFAULT_EXACT_LIMIT`]); above it the greedy policy is used.
    pub fn exact_limit(mut self, n: usize) -> Self {
        self.exact_limit = n;
        self
    }

    /// Sets the DP's memory budget in table entries (default [`DEFAULT_MAX_TABLE_ENTRIES`]).
    pub fn max_table_entries(mut self, n: u64) -> Self {
        self.max_entries = n;
        self
    }

    /// Solves with the table DP, the reference the search is tested against: every batch of
    /// every reachable state, 2^k table entries for a state of k relevant objects.
    pub fn reference_tables(mut self) -> Self {
        self.tables = true;
        self
    }

    /// Sets the exact search's budget of steps (default [`DEFAULT_MAX_SEARCH_STEPS`]): a step is
    /// one batch considered or one expectation expanded, about half a microsecond on the
    /// benchmark machine. Past it the bounded policy is used, as past the memory budget.
    pub fn max_search_steps(mut self, n: u64) -> Self {
        self.max_steps = n;
        self
    }

    /// Why the exact solver stopped, for the fallback reason.
    fn over_budget(&self, over: OverBudget) -> String {
        match (over, self.tables) {
            (OverBudget::Memory, true) => format!(
                "the exact DP needed more than {} table entries",
                self.max_entries
            ),
            (OverBudget::Memory, false) => format!(
                "the exact search needed more than {} words of memory",
                self.max_entries
            ),
            (OverBudget::Steps, _) => {
                format!("the exact search needed more than {} steps", self.max_steps)
            }
        }
    }

    /// Forgets every solved state (after the budget ran out).
    fn reset(&mut self) {
        self.nodes.clear();
        self.index.clear();
        self.pending.clear();
        self.used_entries = 0;
        self.steps = 0;
    }

    /// The problem being solved.
    pub fn problem(&self) -> &Problem {
        self.problem
    }

    /// The costs in use.
    pub fn costs(&self) -> Costs {
        self.costs
    }

    /// Solves from `belief` and returns the expected interaction cost V. Falls back to the
    /// greedy policy (see [`Solver::method`]) when the exact DP is out of bounds.
    pub fn solve(&mut self, belief: Belief) -> f64 {
        let key = self.problem.key(belief, self.priced());
        if matches!(self.method, Method::Exact) {
            let k = relevant_of(&key).count_ones() as usize;
            let why = if k > self.exact_limit {
                format!(
                    "{k} relevant objects exceed the exact limit of {}",
                    self.exact_limit
                )
            } else {
                match self.solve_key(key.clone()) {
                    Ok(id) => return self.nodes[id as usize].value,
                    Err(over) => {
                        // What the search proved before it stopped bounds the optimum.
                        self.exhausted = self
                            .index
                            .get(&key[..])
                            .map(|&id| self.nodes[id as usize].value);
                        self.reset();
                        self.over_budget(over)
                    }
                }
            };
            // The paper's objective only: with a price on distance, dropping candidates can
            // remove a leg's known-safe one, so the truncated value bounds nothing. (The
            // weighted search itself, and an exact limit of 0, go straight to the greedy policy.)
            if !self.priced() && self.inflate == 1.0 && self.exact_limit > 0 {
                if let Some(v) = self.fall_back(belief, &key, k) {
                    self.method = Method::Bounded(why);
                    return v;
                }
            }
            self.method = Method::Greedy(why);
        }
        if matches!(self.method, Method::Bounded(_)) {
            if let Some(w) = self.weighted.as_mut() {
                return w.solve(belief);
            }
            let t = self.truncated_key(belief);
            match self.bounded_value(key.clone(), t) {
                Ok(v) => return v,
                Err(over) => {
                    let why = self.over_budget(over);
                    self.method = Method::Greedy(format!("the bounded policy: {why}"));
                }
            }
        }
        self.greedy_value(&key)
    }

    /// The bounded fallback from `belief` (untagged key `key`, `k` relevant objects): the
    /// truncated problem's policy and the weighted search's, the cheaper one kept, with the
    /// certified lower bound; its expected cost, or `None` when neither fits its budget.
    fn fall_back(&mut self, belief: Belief, key: &[u64], k: usize) -> Option<f64> {
        let mut bound = self
            .root_bound(key)
            .max(self.exhausted.take().unwrap_or(0.0));
        let weighted = self.weighted_policy(key);
        let mut truncated = None;
        if self.truncate(belief, key, k) {
            if let Some(t) = self.truncation.as_ref() {
                bound = bound.max(t.lower_bound);
            }
            truncated = self
                .bounded_value(key.to_vec(), self.truncated_key(belief))
                .ok();
        }
        // The cheaper of the two (on a tie, the truncated problem's).
        let chosen = match (truncated, weighted) {
            (Some(tv), Some((_, wv))) if tv <= wv => Some(tv),
            (_, Some((w, wv))) => {
                self.weighted = Some(w);
                Some(wv)
            }
            (tv, None) => tv,
        };
        // Where neither fits, the greedy last resort runs; its bound is raised all the same (by
        // the search's bound at the root and the probes below the greedy policy's value), not
        // left at one question.
        let ub = chosen.unwrap_or_else(|| self.greedy_value(key));
        (bound, self.optimum_proven) = self.probe_bound(key, bound, ub);
        self.certified = Some((belief, bound));
        chosen
    }

    /// The weighted search from `key`: with weight [`HEURISTIC_WEIGHT`] within half the step
    /// budget and half the memory, and should that not finish, with [`FALLBACK_WEIGHT`] within a
    /// quarter of the steps, then [`LAST_WEIGHT`] within an eighth. The solver that holds its policy, and that policy's expected cost
    /// (the weighted search weighs each batch by its exact expected cost under the policy below
    /// it; it only prunes more, so it may miss the optimum).
    fn weighted_policy(&self, key: &[u64]) -> Option<(Box<Solver<'p>>, f64)> {
        for (weight, share) in [
            (HEURISTIC_WEIGHT, 2),
            (FALLBACK_WEIGHT, 4),
            (LAST_WEIGHT, 8),
            (FINAL_WEIGHT, 16),
        ] {
            let Ok(w) = Solver::new(self.problem, self.costs) else {
                return None;
            };
            let mut w = w
                .exact_limit(MAX_OBJECTS)
                .max_table_entries(self.max_entries / 2)
                .max_search_steps(self.max_steps / share);
            w.inflate = weight;
            if let Ok(id) = w.solve_key(key.to_vec()) {
                let v = w.nodes[id as usize].value;
                return Some((Box::new(w), v));
            }
        }
        None
    }

    /// A sound lower bound on the optimal expected cost from `belief` (solving first): the
    /// optimum itself when the solver is exact; with the bounded fallback, the exact value of
    /// the truncated problem (dropping a leg's most expensive candidates can only make the
    /// outcome easier to settle: any policy for the whole problem settles the truncated one no
    /// later, asking no more); with the greedy fallback, the search's bound at the root raised
    /// by the probes where the bounded fallback was tried and fitted no policy, else λ1 + λ2
    /// while some leg is open (at least one question about one object). `None` with a price on distance outside the exact
    /// range (no bound is computed there).
    pub fn lower_bound(&mut self, belief: Belief) -> Option<f64> {
        let v = self.solve(belief);
        match self.method {
            Method::Exact => Some(v),
            Method::Bounded(_) => self.certified.filter(|c| c.0 == belief).map(|c| c.1),
            Method::Greedy(_) if self.priced() => None,
            Method::Greedy(_) => Some(match self.certified {
                Some((b, lb)) if b == belief => lb,
                _ if self.problem.outcomes(belief).is_some() => 0.0,
                _ => self.costs.batch(1),
            }),
        }
    }

    /// Where the last solve's policy and its lower bound come from, as (policy, bound): the
    /// policy "exact", "weighted search", "truncated problem" or "greedy"; the bound "exact",
    /// "truncated problem" (the truncated problem's exact value), "search bound" (the search's
    /// admissible bound at the root, where it beats the truncated value), "one question" or
    /// "none" (with a price on distance).
    pub fn certificate_sources(&self) -> (&'static str, &'static str) {
        let truncated = self.truncation.as_ref().map(|t| t.lower_bound);
        let from_truncation = |lb: f64| truncated.is_some_and(|t| t >= lb);
        match (&self.method, self.certified) {
            (Method::Exact, _) => ("exact", "exact"),
            (Method::Bounded(_), Some((_, lb))) => (
                if self.weighted.is_some() {
                    "weighted search"
                } else {
                    "truncated problem"
                },
                if from_truncation(lb) {
                    "truncated problem"
                } else {
                    "search bound"
                },
            ),
            (Method::Bounded(_), None) => ("truncated problem", "truncated problem"),
            (Method::Greedy(_), _) if self.priced() => ("greedy", "none"),
            (Method::Greedy(_), Some(_)) => ("greedy", "search bound"),
            (Method::Greedy(_), None) => ("greedy", "one question"),
        }
    }

    /// Which side of the certificate's gap is known to make it up: "none" when the policy is
    /// exact (no gap); "policy" when the bounded fallback's lower bound is the optimum itself
    /// (a probe of the admissible search solved the problem, so the whole gap is the policy's
    /// distance from the optimum); "unknown" otherwise (the bound, the policy or both may be
    /// loose).
    pub fn gap_side(&self) -> &'static str {
        match (&self.method, self.certified) {
            (Method::Exact, _) => "none",
            (Method::Bounded(_) | Method::Greedy(_), Some(_)) if self.optimum_proven => "policy",
            _ => "unknown",
        }
    }

    /// Chooses the truncation for `belief` (whose untagged key is `key`, with `k` relevant
    /// objects) and solves it exactly, shrinking it until it fits the table budget; whether one
    /// did.
    fn truncate(&mut self, belief: Belief, key: &[u64], k: usize) -> bool {
        let tagged = self.problem.key(belief, true);
        let mut limit = self.exact_limit.min(k.saturating_sub(1));
        // Each try, from the largest truncation down, gets a quarter of the step budget, so a
        // hard problem reaches a truncation it can solve in a bounded time.
        let full = self.max_steps;
        self.max_steps = full / 4;
        let found = self.truncate_within(belief, key, &tagged, &mut limit);
        self.max_steps = full;
        found
    }

    /// [`Solver::truncate`]'s tries, from `limit` objects down.
    fn truncate_within(
        &mut self,
        belief: Belief,
        key: &[u64],
        tagged: &[u64],
        limit: &mut usize,
    ) -> bool {
        while *limit > 0 {
            let limit_now = *limit;
            let Some(kept) = prefix_within(tagged, limit_now) else {
                return false;
            };
            let t = truncated(self.problem, &kept, belief);
            debug_assert!(relevant_of(&t) & !relevant_of(key) == 0);
            match self.solve_key(t) {
                Ok(id) => {
                    self.truncation = Some(Truncation {
                        kept,
                        lower_bound: self.nodes[id as usize].value,
                        memo: FxHashMap::default(),
                        greedy_tails: Default::default(),
                        tail_steps: self.max_steps.saturating_mul(TAIL_BUDGETS),
                    });
                    return true;
                }
                Err(_) => {
                    self.reset();
                    *limit -= 1;
                }
            }
        }
        false
    }

    /// The truncated problem's key at `belief`.
    fn truncated_key(&self, belief: Belief) -> Vec<u64> {
        let kept = &self
            .truncation
            .as_ref()
            .expect("a bounded solver has its truncation")
            .kept;
        truncated(self.problem, kept, belief)
    }

    /// The expected cost of the bounded policy from full key `s` whose truncated key is `t`:
    /// the truncated problem's exact batches while it is open, then what remains exactly (or
    /// greedily above the exact limit).
    fn bounded_value(&mut self, s: Vec<u64>, t: Vec<u64>) -> Result<f64, OverBudget> {
        if is_terminal(&s) {
            return Ok(0.0);
        }
        if is_terminal(&t) {
            // Every kept candidate of an open leg is blocked: the rest, afresh.
            return self.tail_value(s);
        }
        let mut pair = t.clone();
        pair.push(SEP);
        pair.extend_from_slice(&s);
        if let Some(&v) = self
            .truncation
            .as_ref()
            .and_then(|tr| tr.memo.get(pair.as_slice()))
        {
            return Ok(v);
        }
        let tid = self.solve_key(t.clone())?;
        let batch: Vec<usize> = bits(self.nodes[tid as usize].best).collect();
        let expect = self.bounded_answers(&batch, &s, &t, 1.0)?;
        let v = self.costs.batch(batch.len()) + expect;
        if let Some(tr) = self.truncation.as_mut() {
            tr.memo.insert(pair.into_boxed_slice(), v);
        }
        Ok(v)
    }

    /// The bounded policy once its truncated problem is settled and the whole is not: exact
    /// from where the rest fits the exact limit, greedy batches until then.
    fn tail_value(&mut self, s: Vec<u64>) -> Result<f64, OverBudget> {
        if is_terminal(&s) {
            return Ok(0.0);
        }
        if relevant_of(&s).count_ones() as usize <= self.exact_limit && !self.greedy_tail(&s) {
            // Out of budget here, this state alone takes the greedy batch (the policy and its
            // bound are kept).
            match self.solve_tail(&s) {
                Some(id) => return Ok(self.nodes[id as usize].value),
                None => {
                    if let Some(tr) = self.truncation.as_mut() {
                        tr.greedy_tails.insert(s.clone().into_boxed_slice());
                    }
                }
            }
        }
        // Memoised beside the (truncated, full) pairs as a pair with no truncated legs.
        let mut pair = vec![SEP];
        pair.extend_from_slice(&s);
        if let Some(&v) = self
            .truncation
            .as_ref()
            .and_then(|tr| tr.memo.get(pair.as_slice()))
        {
            return Ok(v);
        }
        let batch: Vec<usize> = bits(greedy_batch(&s)).collect();
        let mut expect = 0.0;
        for (prob, k) in self.answer_outcomes(&s, &batch) {
            expect += prob * self.tail_value(k)?;
        }
        let v = self.costs.batch(batch.len()) + expect;
        if let Some(tr) = self.truncation.as_mut() {
            tr.memo.insert(pair.into_boxed_slice(), v);
        }
        Ok(v)
    }

    /// Solves tail state `s` exactly within what is left of the tails' shared step budget
    /// ([`Truncation::tail_steps`]), charging it the steps taken; `None` when it did not fit.
    /// Each tail had the whole step budget before: on long hypotheses dealt round three legs
    /// (n = 24, λ1 = λ2 = 1) hundreds of tails took a minute together.
    fn solve_tail(&mut self, s: &[u64]) -> Option<u32> {
        // A state solved already (inside another tail's exact policy) costs nothing, and must
        // keep its exact batch: the run asks it that one whichever way it is reached.
        if let Some(&id) = self.index.get(s) {
            if self.nodes[id as usize].solved {
                return Some(id);
            }
        }
        let left = self.truncation.as_ref().map_or(0, |tr| tr.tail_steps);
        if left == 0 {
            return None;
        }
        let full = self.max_steps;
        self.max_steps = full.min(left);
        // A state solved before takes no steps (`solve_slice` returns before counting).
        self.steps = 0;
        let solved = self.solve_slice(s);
        let used = self.steps.min(self.max_steps);
        self.max_steps = full;
        if let Some(tr) = self.truncation.as_mut() {
            tr.tail_steps = tr.tail_steps.saturating_sub(used.max(1));
        }
        solved.ok()
    }

    /// Whether the bounded policy asks tail state `s` the greedy batch (its exact solve ran out
    /// of budget).
    fn greedy_tail(&self, s: &[u64]) -> bool {
        self.truncation
            .as_ref()
            .is_some_and(|tr| tr.greedy_tails.contains(s))
    }

    /// Σ over the answers to `batch` of probability × the bounded policy's value after them,
    /// one object at a time (answers leading to the same keys share the work below them).
    fn bounded_answers(
        &mut self,
        batch: &[usize],
        s: &[u64],
        t: &[u64],
        prob: f64,
    ) -> Result<f64, OverBudget> {
        let Some((&o, rest)) = batch.split_first() else {
            return Ok(prob * self.bounded_value(s.to_vec(), t.to_vec())?);
        };
        let p = self.problem.priors[o];
        let mut total = 0.0;
        for (yes, w) in [(true, p), (false, 1.0 - p)] {
            if w > 0.0 {
                let (s2, t2) = (apply(s, o, yes), apply(t, o, yes));
                total += self.bounded_answers(rest, &s2, &t2, prob * w)?;
            }
        }
        Ok(total)
    }

    /// Memo statistics: (states, DP table entries, or words of the search's memo).
    pub fn stats(&self) -> (usize, u64) {
        (self.nodes.len(), self.used_entries)
    }

    /// The exact search's steps in its last solve.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Whether the last solve was exact, or why not.
    pub fn method(&self) -> &Method {
        &self.method
    }

    /// The batch to ask at `belief` (object indices, ascending); empty when every leg is
    /// settled. Solves first if needed.
    pub fn batch(&mut self, belief: Belief) -> Vec<usize> {
        let key = self.problem.key(belief, self.priced());
        if is_terminal(&key) {
            return Vec::new();
        }
        let mask = match self.method {
            Method::Exact => {
                let id = match self.index.get(key.as_slice()) {
                    Some(&id) if self.nodes[id as usize].solved => Some(id),
                    _ => {
                        self.solve(belief);
                        self.index.get(key.as_slice()).copied()
                    }
                };
                match (id, &self.method) {
                    (Some(id), Method::Exact) => self.nodes[id as usize].best,
                    _ => greedy_batch(&key),
                }
            }
            Method::Bounded(_) if self.weighted.is_some() => {
                return self
                    .weighted
                    .as_mut()
                    .map_or_else(Vec::new, |w| w.batch(belief));
            }
            Method::Bounded(_) => {
                let t = self.truncated_key(belief);
                let k = relevant_of(&key).count_ones() as usize;
                if !is_terminal(&t) {
                    match self.solve_key(t) {
                        Ok(id) => self.nodes[id as usize].best,
                        Err(_) => greedy_batch(&key),
                    }
                } else if k <= self.exact_limit && !self.greedy_tail(&key) {
                    match self.solve_key(key.clone()) {
                        Ok(id) => self.nodes[id as usize].best,
                        Err(_) => greedy_batch(&key),
                    }
                } else {
                    greedy_batch(&key)
                }
            }
            Method::Greedy(_) => {
                // With a price on distance the greedy policy, too, stops where flying a known
                // safe path is no dearer than going on asking.
                if self.priced() && self.stop_cost(&key) <= self.greedy_value(&key) {
                    0
                } else {
                    greedy_batch(&key)
                }
            }
        };
        bits(mask).collect()
    }

    /// Whether distance has a price (the value-of-information objective).
    fn priced(&self) -> bool {
        self.costs.distance.is_some()
    }

    /// What stopping now costs under the value-of-information objective: per leg 0 when no
    /// candidate can be safe, μ × the path cost of its cheapest known-safe candidate when there
    /// is one, and +∞ (stopping is not allowed) while a leg has neither. Always +∞ for the
    /// paper's policy, whose only stop is the terminal state.
    fn stop_cost(&self, key: &[u64]) -> f64 {
        let Some(mu) = self.costs.distance else {
            return f64::INFINITY;
        };
        let mut total = 0.0;
        for (leg, residuals) in key_legs(key).enumerate() {
            match leg_pairs(residuals).last() {
                None => {}
                Some((c, 0)) => total += mu * self.problem.path_costs[leg][c],
                Some(_) => return f64::INFINITY,
            }
        }
        total
    }

    /// The state of `key`, added (unsolved) if new; the key is stored once, in the index.
    fn intern(&mut self, key: &[u64]) -> u32 {
        if let Some(&id) = self.index.get(key) {
            return id;
        }
        let id = self.nodes.len() as u32;
        let key: Arc<[u64]> = key.into();
        let (value, solved) = self.initial_value(&key);
        // What a state holds, in 8-byte words, against the budget (the search's nodes; the
        // table DP counts its tables).
        if !self.tables {
            self.used_entries += 12 + key.len() as u64;
        }
        self.nodes.push(Node {
            key: key.clone(),
            rel: relevant_of(&key),
            value,
            solved,
            table: Vec::new(),
            best: 0,
            kids: Box::default(),
            chosen: None,
        });
        self.index.insert(key, id);
        id
    }

    fn solve_key(&mut self, key: Vec<u64>) -> Result<u32, OverBudget> {
        self.solve_slice(&key)
    }

    fn solve_slice(&mut self, key: &[u64]) -> Result<u32, OverBudget> {
        if !self.tables {
            let id = self.intern(key);
            if self.nodes[id as usize].solved {
                return Ok(id);
            }
            if self.used_entries > self.max_entries {
                return Err(OverBudget::Memory);
            }
            // The step budget is per solve (the memo, and so the memory, carries over).
            self.steps = 0;
            self.search_value(id, f64::INFINITY)?;
            return Ok(id);
        }
        self.solve_tables(key)
    }

    /// The reference table DP from `key`.
    fn solve_tables(&mut self, key: &[u64]) -> Result<u32, OverBudget> {
        let id = self.intern(key);
        if !self.nodes[id as usize].table.is_empty() {
            return Ok(id);
        }
        let stop = self.stop_cost(key);
        if is_terminal(key) {
            self.nodes[id as usize].table = vec![if stop.is_finite() { stop } else { 0.0 }];
            return Ok(id);
        }
        let rel = self.nodes[id as usize].rel;
        let objs: Vec<usize> = bits(rel).collect();
        let k = objs.len();
        let entries = 1u64 << k;
        if self.used_entries + entries > self.max_entries {
            return Err(OverBudget::Memory);
        }
        // Children for each relevant object and answer (solved first; the recursion depth is
        // at most the number of objects).
        let mut kids: Vec<[u32; 2]> = Vec::with_capacity(k);
        let mut child = Vec::with_capacity(key.len());
        for &o in &objs {
            apply_into(key, o, false, &mut child);
            let c0 = self.solve_tables(&child)?;
            apply_into(key, o, true, &mut child);
            let c1 = self.solve_tables(&child)?;
            kids.push([c0, c1]);
        }
        self.used_entries += entries;
        // Fill G(s, U) for every U ≠ ∅, conditioning on U's highest object u_j:
        //   G(s, U) = p_j · G(s|u_j=1, U∖u_j) + (1 − p_j) · G(s|u_j=0, U∖u_j),
        // where the pending set U∖u_j is re-indexed over the child's relevant objects (objects
        // that became irrelevant drop out: their answers no longer matter). For a fixed j the
        // entries are U = t | 1 << j over the subsets t of the objects below j: one contiguous
        // run of the table. A child's relevant objects are some of the parent's, so those below
        // u_j are the child's lowest and U∖u_j indexes the start of the child's table: writing
        // t = a | b with a the part still relevant in the child and b the rest, the child index
        // is pext(a), a plain counter when the subsets a are enumerated in increasing order. Both
        // the writes and the child reads run forward through memory (conditioning on the lowest
        // object instead read the children with a stride and was cache-bound).
        let mut table = vec![0.0f64; entries as usize];
        for j in 0..k {
            let lower: u64 = (1u64 << j) - 1;
            let p = self.problem.priors[objs[j]];
            let run = &mut table[1 << j..1 << (j + 1)];
            for (side, w) in [(0usize, 1.0 - p), (1usize, p)] {
                let child = &self.nodes[kids[j][side] as usize];
                let crel = child.rel;
                let m: u64 = (0..j)
                    .filter(|&q| crel >> objs[q] & 1 == 1)
                    .fold(0u64, |acc, q| acc | 1 << q);
                add_conditioned(run, w, &child.table, lower & !m, m);
            }
        }
        let (best_i, best_v) = self.best_batch(&table, stop);
        table[0] = best_v;
        let best = bits(best_i as u64).fold(0u64, |a, pos| a | 1u64 << objs[pos]);
        let node = &mut self.nodes[id as usize];
        node.table = table;
        node.best = best;
        node.value = best_v;
        node.solved = true;
        Ok(id)
    }

    /// The best entry of a filled table (`i` indexes a batch of the relevant objects) against
    /// stopping at `stop`: (batch index, value), index 0 for the stop.
    fn best_batch(&self, table: &[f64], stop: f64) -> (usize, f64) {
        let (lq, lv) = (self.costs.query, self.costs.verify);
        let mut best_i = 0usize;
        let mut best_v = f64::INFINITY;
        for (i, &g) in table.iter().enumerate().skip(1) {
            let v = lq + lv * i.count_ones() as f64 + g;
            // Near-ties go to the smaller batch, then the lower index: deterministic output.
            let tol = 1e-12 * (1.0 + best_v.abs());
            let better = best_i == 0
                || v < best_v - tol
                || (v <= best_v + tol && i.count_ones() < best_i.count_ones());
            if better {
                best_v = v;
                best_i = i;
            }
        }
        // Value of information: stop and fly when that is no dearer than the best question
        // (ties go to stopping: fewer questions). `best` 0 marks the stop.
        if stop <= best_v + 1e-12 * (1.0 + best_v.abs()) {
            best_v = stop;
            best_i = 0;
        }
        (best_i, best_v)
    }

    /// Every answer pattern to `batch` at `key` with a positive probability: the probability
    /// and the key after it.
    fn answer_outcomes(&self, key: &[u64], batch: &[usize]) -> Vec<(f64, Vec<u64>)> {
        (0u64..1 << batch.len())
            .filter_map(|answers| {
                let mut k = key.to_vec();
                let mut prob = 1.0;
                for (t, &o) in batch.iter().enumerate() {
                    let yes = answers >> t & 1 == 1;
                    let p = self.problem.priors[o];
                    prob *= if yes { p } else { 1.0 - p };
                    k = apply(&k, o, yes);
                }
                (prob > 0.0).then_some((prob, k))
            })
            .collect()
    }

    fn greedy_value(&mut self, key: &[u64]) -> f64 {
        let stop = self.stop_cost(key);
        if is_terminal(key) {
            return if stop.is_finite() { stop } else { 0.0 };
        }
        if let Some(&v) = self.greedy_memo.get(key) {
            return v;
        }
        let batch: Vec<usize> = bits(greedy_batch(key)).collect();
        let mut expect = 0.0;
        for (prob, k) in self.answer_outcomes(key, &batch) {
            expect += prob * self.greedy_value(&k);
        }
        let v = (self.costs.batch(batch.len()) + expect).min(stop);
        self.greedy_memo.insert(key.into(), v);
        v
    }
}

/// Adds `w` times the child's table `ct` into `run` (the table entries U = t | 1 << j for the
/// subsets t of the objects below u_j): `m` marks those objects still relevant in the child
/// (t's part in `m` indexes the child's table, as a counter), `gone` the rest (their answers no
/// longer matter there, so each child entry spreads over every subset of `gone`).
fn add_conditioned(run: &mut [f64], w: f64, ct: &[f64], gone: u64, m: u64) {
    if gone == 0 {
        // Every object below u_j is still relevant in the child: entry for entry.
        let n = run.len();
        for (t, &g) in run.iter_mut().zip(&ct[..n]) {
            *t += w * g;
        }
        return;
    }
    let mut a = 0u64;
    let mut c = 0usize;
    loop {
        let val = w * ct[c];
        let mut b = 0u64;
        loop {
            run[(a | b) as usize] += val;
            if b == gone {
                break;
            }
            b = (b | !gone).wrapping_add(1) & gone;
        }
        if a == m {
            break;
        }
        a = (a | !m).wrapping_add(1) & m;
        c += 1;
    }
}

/// The candidates to keep for a truncated problem: per leg a prefix of its residual list in the
/// tagged key `key`, extended one candidate per leg in turn while the kept residuals' objects
/// number at most `limit`; `None` when no candidate fits at all.
///
/// A leg whose cheapest candidate does not fit beside those of the legs before it keeps none
/// (in the truncated problem it is settled from the start). That is still a relaxation: a
/// policy that settles the whole problem has settled every kept prefix too (a leg settled on
/// candidate j has, for each kept candidate before j, a blocked object, and an empty prefix
/// is settled from the start), so the truncated value stays a lower bound on the optimum.
/// Requiring every open leg's cheapest candidate instead left no truncation at all once those
/// together exceeded the limit (three legs of 6–12 objects each against 16), and the solver
/// fell to the greedy last resort, bounded by one question.
fn prefix_within(key: &[u64], limit: usize) -> Option<Vec<Vec<usize>>> {
    let legs: Vec<Vec<(usize, u64)>> = key_legs(key).map(|l| leg_pairs(l).collect()).collect();
    let mut kept: Vec<Vec<usize>> = vec![Vec::new(); legs.len()];
    let mut objects = 0u64;
    let mut open = vec![true; legs.len()];
    let mut depth = 0;
    while open.iter().any(|&o| o) {
        for (leg, pairs) in legs.iter().enumerate() {
            if !open[leg] {
                continue;
            }
            match pairs.get(depth) {
                Some(&(c, r)) if (objects | r).count_ones() as usize <= limit => {
                    objects |= r;
                    kept[leg].push(c);
                }
                _ => open[leg] = false,
            }
        }
        depth += 1;
    }
    kept.iter().any(|k| !k.is_empty()).then_some(kept)
}

/// The residual structure at `belief` of the problem restricted to the `kept` candidates.
fn truncated(problem: &Problem, kept: &[Vec<usize>], belief: Belief) -> Vec<u64> {
    let mut out = Vec::new();
    for (leg, cs) in kept.iter().enumerate() {
        reduce_into(
            cs.iter().map(|&c| (c, problem.legs[leg][c])),
            belief,
            &mut out,
            false,
        );
        out.push(SEP);
    }
    out
}

/// The greedy batch: the unknown objects of every open leg's cheapest possible candidate.
fn greedy_batch(key: &[u64]) -> u64 {
    let mut mask = 0;
    let mut first = true;
    let mut count = 0;
    let mut first_mask = 0;
    for &m in key {
        if m != SEP && !is_residual(m) {
            continue; // a candidate tag
        }
        if m == SEP {
            if count > 1 || (count == 1 && first_mask != 0) {
                mask |= first_mask;
            }
            first = true;
            count = 0;
        } else {
            if first {
                first_mask = m;
                first = false;
            }
            count += 1;
        }
    }
    mask
}

fn bits(mut m: u64) -> impl Iterator<Item = usize> {
    std::iter::from_fn(move || {
        if m == 0 {
            None
        } else {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            Some(i)
        }
    })
}

/// One node of a policy tree.
#[derive(Debug, Clone, PartialEq)]
pub enum PolicyNode {
    /// Every leg is settled: per leg the chosen candidate index, or `None` for no safe path.
    Done(Vec<Option<usize>>),
    /// Ask these objects together, then follow the branch the answers select.
    Ask {
        /// The batch (object indices).
        batch: Vec<usize>,
        /// Disjoint, exhaustive partial answers (objects not named do not matter there).
        branches: Vec<Branch>,
    },
    /// Value of information: stop asking and fly, per leg, this candidate (known safe), or
    /// nothing for a leg with no safe path, although the paper's T is not settled yet.
    Stop(Vec<Option<usize>>),
    /// The tree was cut here to bound its size.
    Truncated,
}

/// One answer pattern of a batch and what follows it.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch {
    /// Objects answered passable in this pattern.
    pub passable: Vec<usize>,
    /// Objects answered blocked in this pattern.
    pub blocked: Vec<usize>,
    /// The prior probability of the pattern.
    pub probability: f64,
    /// The policy after these answers.
    pub then: PolicyNode,
}

/// Default cap on policy tree nodes when building a tree for output.
pub const DEFAULT_MAX_TREE_NODES: usize = 100_000;

impl Solver<'_> {
    /// The whole policy tree from `belief` (solving first), with at most `max_nodes` nodes.
    /// Answer combinations that lead to the same continuation are merged into one branch.
    pub fn tree(&mut self, belief: Belief, max_nodes: usize) -> PolicyNode {
        self.solve(belief);
        let mut budget = max_nodes;
        self.subtree(belief, &mut budget)
    }

    fn subtree(&mut self, belief: Belief, budget: &mut usize) -> PolicyNode {
        if *budget == 0 {
            return PolicyNode::Truncated;
        }
        *budget -= 1;
        if let Some(out) = self.problem.outcomes(belief) {
            return PolicyNode::Done(out);
        }
        let batch = self.batch(belief);
        if batch.is_empty() {
            return PolicyNode::Stop(self.problem.known_safe(belief));
        }
        let mut branches = Vec::new();
        self.answer_tree(&batch, 0, belief, belief, &mut branches, budget);
        PolicyNode::Ask { batch, branches }
    }

    /// Enumerates answers to `batch[t..]` as a reduced decision diagram: an object whose two
    /// answers lead to identical continuations is left out of the branch pattern.
    fn answer_tree(
        &mut self,
        batch: &[usize],
        t: usize,
        origin: Belief,
        belief: Belief,
        out: &mut Vec<Branch>,
        budget: &mut usize,
    ) {
        if t == batch.len() {
            let then = self.subtree(belief, budget);
            let passable: Vec<usize> = batch
                .iter()
                .copied()
                .filter(|&o| belief.passable >> o & 1 == 1 && origin.passable >> o & 1 == 0)
                .collect();
            let blocked: Vec<usize> = batch
                .iter()
                .copied()
                .filter(|&o| belief.blocked >> o & 1 == 1 && origin.blocked >> o & 1 == 0)
                .collect();
            out.push(Branch {
                probability: 1.0,
                passable,
                blocked,
                then,
            });
            return;
        }
        let o = batch[t];
        let p = self.problem.priors[o];
        let mut yes = Vec::new();
        self.answer_tree(batch, t + 1, origin, belief.with(o, true), &mut yes, budget);
        let mut no = Vec::new();
        self.answer_tree(batch, t + 1, origin, belief.with(o, false), &mut no, budget);
        let same = yes.len() == no.len()
            && yes.iter().zip(&no).all(|(a, b)| {
                a.then == b.then
                    && strip(&a.passable, o) == strip(&b.passable, o)
                    && strip(&a.blocked, o) == strip(&b.blocked, o)
            });
        if same {
            for mut br in yes {
                br.passable.retain(|&x| x != o);
                out.push(br);
            }
        } else {
            for mut br in yes {
                br.probability *= p;
                out.push(br);
            }
            for mut br in no {
                br.probability *= 1.0 - p;
                out.push(br);
            }
        }
    }
}

fn strip(v: &[usize], o: usize) -> Vec<usize> {
    v.iter().copied().filter(|&x| x != o).collect()
}

/// An answer about one object.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Answer {
    /// The robot can pass.
    Passable,
    /// The robot cannot pass.
    Blocked,
    /// The human does not know; the object is then treated as blocked (a plan never rests on an
    /// unverified assumption) and never asked again.
    Unknown,
}

/// The seam between the policy and whoever answers: a terminal, a web page, a simulated human,
/// a ROS topic. Like ripgrep's `Sink`, it names its own error type, so a source's real failure
/// reaches the caller intact.
pub trait AnswerSource {
    /// What can go wrong while asking.
    type Error;

    /// Asks about `objects` (their names) in one question; returns one answer per object, in
    /// order.
    fn ask(&mut self, objects: &[&str]) -> Result<Vec<Answer>, Self::Error>;
}

/// An answer source that reads the truth: object name → passable. Objects it has no entry for
/// are answered [`Answer::Unknown`].
#[derive(Debug, Clone, Default)]
pub struct ScriptedSource {
    truth: std::collections::BTreeMap<String, bool>,
}

impl ScriptedSource {
    /// A source answering from `truth`.
    pub fn new(truth: std::collections::BTreeMap<String, bool>) -> Self {
        ScriptedSource { truth }
    }
}

impl AnswerSource for ScriptedSource {
    type Error = std::convert::Infallible;

    fn ask(&mut self, objects: &[&str]) -> Result<Vec<Answer>, Self::Error> {
        Ok(objects
            .iter()
            .map(|o| match self.truth.get(*o) {
                Some(true) => Answer::Passable,
                Some(false) => Answer::Blocked,
                None => Answer::Unknown,
            })
            .collect())
    }
}

/// One question and its answers.
#[derive(Debug, Clone, PartialEq)]
pub struct Turn {
    /// Object indices asked.
    pub asked: Vec<usize>,
    /// The answers, in order.
    pub answers: Vec<Answer>,
}

/// The result of running a policy to the end.
#[derive(Debug, Clone, PartialEq)]
pub struct Execution {
    /// Per leg, the chosen candidate, or `None` for no safe path.
    pub outcomes: Vec<Option<usize>>,
    /// Questions asked (batches).
    pub queries: usize,
    /// Objects verified (sum of batch sizes).
    pub verified: usize,
    /// Interaction cost Σ λ1 + |U|·λ2.
    pub cost: f64,
    /// With a price on distance: μ × the path cost of the candidates flown (0 otherwise).
    pub flight_cost: f64,
    /// Every question and answer.
    pub turns: Vec<Turn>,
    /// The final belief.
    pub belief: Belief,
}

/// A policy run one question at a time: the caller asks [`Run::next_batch`], gets the answers
/// however it can (at once, or after an `await`, or when a message arrives) and gives them to
/// [`Run::answer`]. [`execute`] is this loop with a synchronous [`AnswerSource`].
pub struct Run<'s, 'p> {
    solver: &'s mut Solver<'p>,
    belief: Belief,
    turns: Vec<Turn>,
    queries: usize,
    verified: usize,
    cost: f64,
}

impl<'s, 'p> Run<'s, 'p> {
    /// A run from the problem's initial belief (solving it first).
    pub fn new(solver: &'s mut Solver<'p>) -> Self {
        let belief = solver.problem().initial_belief();
        solver.solve(belief);
        Run {
            solver,
            belief,
            turns: Vec::new(),
            queries: 0,
            verified: 0,
            cost: 0.0,
        }
    }

    /// The objects to ask about next (problem indices), or `None` once every leg is settled.
    pub fn next_batch(&mut self) -> Option<Vec<usize>> {
        if self.solver.problem().outcomes(self.belief).is_some() {
            return None;
        }
        let batch = self.solver.batch(self.belief);
        if batch.is_empty() && self.solver.priced() {
            return None; // the value of information says stop and fly a known-safe path
        }
        // Relevant objects of an open state are never empty, and the policy asks only unknown
        // objects; this guards the loop's progress all the same.
        assert!(
            !batch.is_empty() && batch.iter().all(|&o| !self.belief.known(o)),
            "an open state has a non-empty batch of unknown objects"
        );
        Some(batch)
    }

    /// The names of `batch`'s objects.
    pub fn names(&self, batch: &[usize]) -> Vec<&str> {
        batch
            .iter()
            .map(|&o| self.solver.problem().names[o].as_str())
            .collect()
    }

    /// Records the answers to `batch` (one per object, in order).
    pub fn answer(
        &mut self,
        batch: Vec<usize>,
        answers: Vec<Answer>,
    ) -> Result<(), (usize, usize)> {
        if answers.len() != batch.len() {
            return Err((batch.len(), answers.len()));
        }
        self.queries += 1;
        self.verified += batch.len();
        self.cost += self.solver.costs().batch(batch.len());
        for (&o, a) in batch.iter().zip(&answers) {
            self.belief = self.belief.with(o, *a == Answer::Passable);
        }
        self.turns.push(Turn {
            asked: batch,
            answers,
        });
        Ok(())
    }

    /// The result, once every leg is settled (or, with a price on distance, once the policy
    /// stops asking: each leg then flies its cheapest known-safe candidate).
    pub fn finish(mut self) -> Option<Execution> {
        let problem = self.solver.problem();
        let (outcomes, flight_cost) = match self.solver.costs().distance {
            None => (problem.outcomes(self.belief)?, 0.0),
            Some(mu) => {
                if self.next_batch().is_some() {
                    return None;
                }
                let problem = self.solver.problem();
                let flown = problem.known_safe(self.belief);
                // A leg without a known-safe candidate stops only when none can be safe.
                if flown
                    .iter()
                    .zip(problem.outcomes_partial(self.belief))
                    .any(|(f, open)| f.is_none() && open)
                {
                    return None;
                }
                let cost: f64 = flown
                    .iter()
                    .enumerate()
                    .filter_map(|(leg, c)| c.map(|c| problem.path_costs()[leg][c]))
                    .sum();
                (flown, mu * cost)
            }
        };
        Some(Execution {
            outcomes,
            queries: self.queries,
            verified: self.verified,
            cost: self.cost,
            flight_cost,
            turns: self.turns,
            belief: self.belief,
        })
    }
}

/// Runs the policy against `source` until every leg is settled.
pub fn execute<S: AnswerSource + ?Sized>(
    solver: &mut Solver<'_>,
    source: &mut S,
) -> Result<Execution, ExecError<S::Error>> {
    let mut run = Run::new(solver);
    while let Some(batch) = run.next_batch() {
        let answers = source.ask(&run.names(&batch)).map_err(ExecError::Source)?;
        run.answer(batch, answers)
            .map_err(|(asked, got)| ExecError::AnswerCount { asked, got })?;
    }
    Ok(run
        .finish()
        .expect("the loop ends when every leg is settled"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn problem(priors: &[f64], legs: Vec<Vec<Vec<usize>>>) -> Problem {
        let names = (0..priors.len()).map(|i| format!("o{i}")).collect();
        Problem::new(names, priors.to_vec(), legs).expect("valid problem")
    }

    #[test]
    fn key_legs_splits_at_each_legs_separator() {
        let legs = |k: &[u64]| key_legs(k).map(<[u64]>::to_vec).collect::<Vec<_>>();
        assert!(legs(&[]).is_empty());
        assert_eq!(legs(&[SEP]), vec![Vec::<u64>::new()]);
        assert_eq!(legs(&[3, 0, SEP, SEP]), vec![vec![3, 0], vec![]]);
        assert_eq!(legs(&[SEP, 5, SEP]), vec![vec![], vec![5]]);
    }

    #[test]
    fn single_uncertain_door_costs_one_question() {
        let p = problem(&[0.5], vec![vec![vec![0], vec![]]]);
        let mut s = Solver::new(&p, Costs::default()).expect("solver");
        assert!((s.solve(p.initial_belief()) - 11.0).abs() < 1e-12);
        assert_eq!(s.batch(p.initial_belief()), vec![0]);
    }

    #[test]
    fn certain_candidate_first_needs_no_question() {
        let p = problem(&[0.5], vec![vec![vec![], vec![0]]]);
        let mut s = Solver::new(&p, Costs::default()).expect("solver");
        assert_eq!(s.solve(p.initial_belief()), 0.0);
        assert!(s.batch(p.initial_belief()).is_empty());
    }

    #[test]
    fn paper_example_asks_fire_and_smoke_first() {
        // Candidates: through the fire+net (cheapest), through the smoke, around (certain).
        // Objects: 0 fire (p = 0.05), 1 net (p = 0.5), 2 smoke (p = 0.5). Asking all three
        // costs 13; fire and smoke first costs 12 + 0.05 · 11 = 12.55.
        let p = problem(&[0.05, 0.5, 0.5], vec![vec![vec![0, 1], vec![2], vec![]]]);
        let mut s = Solver::new(&p, Costs::default()).expect("solver");
        let v = s.solve(p.initial_belief());
        let batch = s.batch(p.initial_belief());
        assert_eq!(
            batch,
            vec![0, 2],
            "ask fire and smoke, defer the net (V = {v})"
        );
        assert!((v - 12.55).abs() < 1e-9);
    }

    #[test]
    fn reduction_drops_dominated_candidates() {
        // {0} before {0,1}: the second is never chosen, object 1 is irrelevant.
        let p = problem(&[0.5, 0.5], vec![vec![vec![0], vec![0, 1], vec![]]]);
        assert_eq!(p.relevant(p.initial_belief()), 0b01);
    }

    #[test]
    fn joint_legs_ask_a_shared_object_once() {
        let p = problem(&[0.5], vec![vec![vec![0], vec![]], vec![vec![0], vec![]]]);
        let mut s = Solver::new(&p, Costs::default()).expect("solver");
        assert!((s.solve(p.initial_belief()) - 11.0).abs() < 1e-12);
        let mut src = ScriptedSource::new([("o0".to_string(), false)].into_iter().collect());
        let run = execute(&mut s, &mut src).expect("runs");
        assert_eq!(run.queries, 1);
        assert_eq!(run.outcomes, vec![Some(1), Some(1)]);
    }

    #[test]
    fn bounded_fallback_is_reported_with_its_bound() {
        // Exact limit 1: the truncated problem keeps o0's route (value 11; its policy asks o0,
        // then o1 if o0 is blocked: 16.5); the weighted search finds asking both at once (12,
        // the optimum), which is kept; the search's bound at the root is 10 + 1.5 objects (o0
        // alone half the time, o1 and a witness in o0, or a witness in each), and the probes of
        // the admissible search below 12 raise it to the optimum itself.
        let p = problem(&[0.5, 0.5], vec![vec![vec![0], vec![1], vec![]]]);
        let mut s = Solver::new(&p, Costs::default())
            .expect("solver")
            .exact_limit(1);
        let v = s.solve(p.initial_belief());
        assert!(matches!(s.method(), Method::Bounded(_)));
        assert!((v - 12.0).abs() < 1e-12, "{v}");
        let lb = s.lower_bound(p.initial_belief()).expect("a bound");
        assert!((lb - 12.0).abs() < 1e-12, "{lb}");
        assert_eq!(s.batch(p.initial_belief()), vec![0, 1]);
        assert_eq!(s.gap_side(), "policy");
    }

    /// Issue 37: three legs whose cheapest candidates (6 objects each) exceed the exact limit of
    /// 16 together, over 36 objects (more than the search takes, so no weighted search either).
    /// The truncation used to need every open leg's cheapest candidate, so none fitted and the
    /// greedy last resort ran, certified by one question (λ1 + λ2 = 11); a truncation keeping
    /// the first two legs' cheapest candidates fits, and bounds the optimum by their exact value.
    #[test]
    fn issue_37_no_greedy_where_a_truncation_of_some_legs_fits() {
        let n = 36;
        let priors: Vec<f64> = (0..n).map(|i| 0.3 + 0.4 * (i % 5) as f64 / 4.0).collect();
        let block = |b: usize| (6 * b..6 * b + 6).collect::<Vec<usize>>();
        let legs = (0..3)
            .map(|l| vec![block(2 * l), block(2 * l + 1)])
            .collect();
        let p = problem(&priors, legs);
        let mut s = Solver::new(&p, Costs::default()).expect("solver");
        let v = s.solve(p.initial_belief());
        assert!(matches!(s.method(), Method::Bounded(_)), "{:?}", s.method());
        let lb = s.lower_bound(p.initial_belief()).expect("a bound");
        assert!(lb > Costs::default().batch(1) + 1.0, "bound {lb}");
        assert!(lb <= v, "bound {lb} above the policy's value {v}");
        assert_eq!(s.certificate_sources().1, "truncated problem");
    }

    /// Issue 37: where no bounded policy fits (every candidate has more objects than the exact
    /// limit, and 36 objects are more than the search takes), the greedy last resort runs, but
    /// its bound is the search's at the root, not one question (λ1 + λ2 = 11): the first
    /// candidate's 9 objects must be verified whenever it holds, and so on.
    #[test]
    fn issue_37_the_greedy_last_resort_keeps_the_search_bound() {
        let n = 36;
        let priors: Vec<f64> = (0..n).map(|i| 0.3 + 0.4 * (i % 5) as f64 / 4.0).collect();
        let legs = vec![(0..4).map(|b| (9 * b..9 * b + 9).collect()).collect()];
        let p = problem(&priors, legs);
        let mut s = Solver::new(&p, Costs::default())
            .expect("solver")
            .exact_limit(8);
        let v = s.solve(p.initial_belief());
        assert!(matches!(s.method(), Method::Greedy(_)), "{:?}", s.method());
        let lb = s.lower_bound(p.initial_belief()).expect("a bound");
        assert!(lb > Costs::default().batch(1) + 1.0, "bound {lb}");
        assert!(lb <= v, "bound {lb} above the policy's value {v}");
        assert_eq!(s.certificate_sources(), ("greedy", "search bound"));
    }

    #[test]
    fn greedy_fallback_is_reported() {
        let p = problem(&[0.5, 0.5], vec![vec![vec![0], vec![1], vec![]]]);
        let mut s = Solver::new(&p, Costs::default())
            .expect("solver")
            .exact_limit(0);
        let v = s.solve(p.initial_belief());
        assert!(matches!(s.method(), Method::Greedy(_)));
        // Greedy asks o0 (11), then o1 if o0 is blocked (prob 0.5 → 5.5).
        assert!((v - 16.5).abs() < 1e-12);
        assert_eq!(s.gap_side(), "unknown");
    }
}
