//! The session's settings: the strategy that decides when to ask, the grounding threshold τ,
//! the costs and limits, and how often an unreadable answer is asked again. Declared once here;
//! every front end builds a [`Config`].

use coplan_core::error::UnknownName;
use coplan_core::{Costs, PlanLimits};
use serde::{Deserialize, Serialize};

/// Default grounding threshold τ: an object is a target candidate when its prior is at least
/// this. The offline grounder scores a label match 1 and a colour mismatch 0.02, so 0.5 keeps
/// every object of the right kind and colour and drops the rest; an LLM's priors are scores of
/// the same kind.
pub const DEFAULT_TAU: f64 = 0.5;

/// The rule of every front end's τ (`--tau`, the ROS parameter `tau`): a number in [0, 1].
pub fn check_tau(tau: f64) -> Result<f64, TauOutOfRange> {
    if tau.is_finite() && (0.0..=1.0).contains(&tau) {
        Ok(tau)
    } else {
        Err(TauOutOfRange(tau))
    }
}

/// A grounding threshold outside [0, 1] ([`check_tau`]).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("tau must be in [0, 1], got {0}")]
pub struct TauOutOfRange(pub f64);

/// How many times an unreadable answer is followed by the question in other words.
pub const MAX_REPHRASE: u8 = 2;

/// Which strategy decides when to ask.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Strategy {
    /// The paper's method: tools first, questions only when they change the plan, the exact
    /// joint query policy for obstacles.
    Proposed,
    /// No questions: the most probable target (ties by distance from the robot), uncertain
    /// objects treated as obstacles. It may fail.
    Passive,
    /// Asks about the target whenever it is ambiguous and about every uncertain object in the
    /// map, one question each, then plans.
    Exhaustive,
    /// Targets as proposed; obstacles: plan as if every uncertain object were passable, ask
    /// about the first uncertain object on the chosen route, replan (a common robotics
    /// heuristic, the benchmark's extra baseline).
    Optimistic,
}

impl Strategy {
    /// Every strategy's name, as the command line and the APIs spell it.
    pub const NAMES: &'static [&'static str] = &["proposed", "passive", "exhaustive", "optimistic"];

    /// Every strategy, in the order of [`Strategy::NAMES`].
    pub const ALL: [Strategy; 4] = [
        Strategy::Proposed,
        Strategy::Passive,
        Strategy::Exhaustive,
        Strategy::Optimistic,
    ];

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Strategy::Proposed => "proposed",
            Strategy::Passive => "passive",
            Strategy::Exhaustive => "exhaustive",
            Strategy::Optimistic => "optimistic",
        }
    }
}

impl std::str::FromStr for Strategy {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Strategy::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| UnknownName {
                what: "strategy",
                given: s.to_string(),
                expected: Strategy::NAMES,
            })
    }
}

/// Session settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Config {
    /// The strategy.
    pub strategy: Strategy,
    /// Grounding threshold τ (default [`DEFAULT_TAU`]).
    pub tau: f64,
    /// λ1 and λ2.
    pub costs: Costs,
    /// Seed of the random-choice tool.
    pub seed: u64,
    /// Grid and search limits.
    pub limits: PlanLimits,
    /// Exact-DP limit (relevant objects) before the greedy fallback.
    pub exact_limit: usize,
    /// Whether the instruction came from speech recognition: a "through X" in it is then read
    /// back before the robot relies on it, like any spoken passable.
    pub spoken_instruction: bool,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            strategy: Strategy::Proposed,
            tau: DEFAULT_TAU,
            costs: Costs::default(),
            seed: 0,
            limits: PlanLimits::default(),
            exact_limit: coplan_core::policy::DEFAULT_EXACT_LIMIT,
            spoken_instruction: false,
        }
    }
}
