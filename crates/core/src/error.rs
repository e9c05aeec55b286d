//! Typed errors of the planning core.
//!
//! Every variant carries the field, value or object at fault so that the binary can print one
//! line a user can act on. The core never prints and never panics on user input.

use thiserror::Error;

/// A scene file that cannot be used.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SceneError {
    /// The JSON is malformed, or a field is missing or has the wrong type.
    #[error("{}{message}", if path.is_empty() || path == "." || path == "?" { String::new() } else { format!("at `{path}`: ") })]
    Parse {
        /// Path of the offending field, e.g. `objects[2].min`.
        path: String,
        /// What the parser said.
        message: String,
    },
    /// A field has a value outside its domain.
    #[error("`{field}`: {reason}")]
    Invalid {
        /// The field, e.g. `objects[1].passable`.
        field: String,
        /// Why the value is refused.
        reason: String,
    },
    /// Two objects share an id.
    #[error("duplicate object id `{id}` (objects[{first}] and objects[{second}])")]
    DuplicateId {
        /// The repeated id.
        id: String,
        /// Index of the first object with it.
        first: usize,
        /// Index of the second.
        second: usize,
    },
    /// An id that no object of the scene has.
    #[error("unknown object id `{id}`; the scene has: {}", known.join(", "))]
    UnknownObject {
        /// The id asked for.
        id: String,
        /// The ids the scene does have.
        known: Vec<String>,
    },
    /// More uncertain objects than the hypothesis bit set holds.
    #[error(
        "the scene has {count} uncertain objects (0 < passable < 1); at most {max} are supported"
    )]
    TooManyUncertain {
        /// How many the scene has.
        count: usize,
        /// The limit.
        max: usize,
    },
}

impl SceneError {
    pub(crate) fn invalid(field: impl Into<String>, reason: impl Into<String>) -> Self {
        SceneError::Invalid {
            field: field.into(),
            reason: reason.into(),
        }
    }
}

/// A planning request the grid or the search cannot serve.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlanError {
    /// The grid would need more cells than allowed.
    #[error("the grid would have {nx} x {ny} = {cells} cells, more than the limit of {max}; use a coarser `resolution` or raise the limit")]
    GridTooLarge {
        /// Cells along x.
        nx: u64,
        /// Cells along y.
        ny: u64,
        /// Their product.
        cells: u64,
        /// The configured limit.
        max: u64,
    },
    /// A start or goal outside the arena.
    #[error("the {which} {point:?} lies outside the arena {min:?}..{max:?}")]
    OutsideArena {
        /// `"start"` or `"goal"`.
        which: &'static str,
        /// The point.
        point: [f64; 2],
        /// Arena lower corner.
        min: [f64; 2],
        /// Arena upper corner.
        max: [f64; 2],
    },
    /// A start or goal inside a certain obstacle (after inflation by radius and margin).
    #[error("the {which} {point:?} lies inside certain obstacle `{object}` (inflated by robot radius + safety margin)")]
    InsideObstacle {
        /// `"start"` or `"goal"`.
        which: &'static str,
        /// The point.
        point: [f64; 2],
        /// The obstacle's id.
        object: String,
    },
    /// Every stand-off point beside a tall target, out to the widest ring, lies in another
    /// object or outside the arena (see `approach`).
    #[error("no stand-off point beside `{object}`: every point at robot radius + safety margin from it{} lies inside {by}", if *reach > 0.0 { format!(", and up to {reach} m farther out,") } else { String::new() })]
    StandOffBlocked {
        /// The target's id.
        object: String,
        /// The obstacle covering the nearest point of the first ring (its id in backquotes),
        /// or the arena's edge.
        by: String,
        /// How much farther out the ring was widened, metres (up to `stand_off_reach`; 0 when
        /// a wall or a door covers it, since beyond that is another room).
        reach: f64,
    },
    /// The stand-off points beside a tall target are free but none is reachable from the
    /// robot's start, even with every uncertain object passable.
    #[error("no stand-off point beside `{object}` is reachable from the robot's start: {separated_by} stand between them")]
    StandOffUnreachable {
        /// The target's id.
        object: String,
        /// The certain obstacles that separate the target's region from the start's (ids in
        /// backquotes).
        separated_by: String,
    },
    /// More objects matter to the mission's routes than the query policy handles.
    #[error(
        "{count} uncertain objects lie on candidate routes; the query policy handles at most {max}"
    )]
    TooManyDecisionObjects {
        /// How many.
        count: usize,
        /// The limit.
        max: usize,
    },
    /// The hypothesis search grew past its state budget.
    #[error("the hypothesis search exceeded its budget of {max} states; raise the budget or coarsen the grid")]
    SearchBudget {
        /// The budget, in ⟨cell, hypothesis⟩ states.
        max: u64,
    },
}

/// A decision problem the query policy cannot solve.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PolicyError {
    /// More objects in the decision than the policy's bit sets hold.
    #[error("{count} objects take part in the decision; at most {max} are supported")]
    TooManyObjects {
        /// How many.
        count: usize,
        /// The limit.
        max: usize,
    },
    /// A prior outside [0, 1] or not finite.
    #[error("prior of `{id}` must be a probability in [0, 1], got {value}")]
    BadPrior {
        /// The object.
        id: String,
        /// The value given.
        value: f64,
    },
    /// A candidate cost that is negative or not finite.
    #[error("candidates[{index}].cost must be a finite non-negative number, got {value}")]
    BadCost {
        /// Candidate index.
        index: usize,
        /// The value given.
        value: f64,
    },
    /// A hypothesis names an object with no prior.
    #[error("candidates[{index}].hypothesis names `{id}`, which has no entry in `priors`")]
    MissingPrior {
        /// Candidate index.
        index: usize,
        /// The object.
        id: String,
    },
    /// A candidate's path cost that is not finite, negative, or below the previous candidate's
    /// (candidates come in cost order).
    #[error(
        "leg {leg}, candidate {candidate}: path cost must be finite, non-negative and no less than the previous candidate's, got {value}"
    )]
    BadPathCost {
        /// The leg.
        leg: usize,
        /// The candidate (in cost order).
        candidate: usize,
        /// The value given.
        value: f64,
    },
    /// λ1, λ2 or μ negative or not finite.
    #[error("`{name}` must be a finite non-negative number, got {value}")]
    BadCostParameter {
        /// `query_cost`, `verify_cost` or `distance_cost`.
        name: &'static str,
        /// The value given.
        value: f64,
    },
}

/// A parameter outside its domain, named as every front end names it (the flag `--gamma`, the
/// JSON field and ROS parameter `gamma`).
#[derive(Debug, Clone, PartialEq, Error)]
#[error("`{name}` must be {expected}, got {value}")]
pub struct ParamError {
    /// The parameter's name (`alpha`, `tau_intent`, …).
    pub name: &'static str,
    /// The value given.
    pub value: f64,
    /// Its domain, in words ("a finite number > 0").
    pub expected: &'static str,
}

/// A failure while executing a policy against an answer source whose errors are `E`.
#[derive(Debug, Error)]
pub enum ExecError<E> {
    /// The answer source failed (closed input, network error, …).
    #[error("answer source failed: {0}")]
    Source(#[source] E),
    /// The answer source returned the wrong number of answers.
    #[error("asked about {asked} objects but got {got} answers")]
    AnswerCount {
        /// Batch size.
        asked: usize,
        /// Answers received.
        got: usize,
    },
}

/// A name (of a strategy, policy, human pattern, …) that is not one of the known ones.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("unknown {what} {given:?}: use {}", expected.join(", "))]
pub struct UnknownName {
    /// What kind of name it is ("strategy", "policy", …).
    pub what: &'static str,
    /// What was given.
    pub given: String,
    /// Every accepted name.
    pub expected: &'static [&'static str],
}

/// A JSON parser's message, with a hint when the text uses NaN or Infinity, which JSON does
/// not have ("expected value at line 1 column 866" says nothing of it).
pub fn json_message(text: &str, message: String) -> String {
    let bare = |w: &str| {
        text.match_indices(w).any(|(i, _)| {
            let before = text[..i].chars().next_back();
            let after = text[i + w.len()..].chars().next();
            // Not inside a string: not preceded by a quote or letter, nor followed by one.
            !before.is_some_and(|c| c == '"' || c.is_alphanumeric())
                && !after.is_some_and(|c| c == '"' || c.is_alphanumeric())
        })
    };
    if message.starts_with("expected value") && (bare("NaN") || bare("Infinity") || bare("inf")) {
        format!("{message} (JSON has no NaN or Infinity: write a finite number)")
    } else {
        message
    }
}
