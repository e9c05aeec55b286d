//! The simulator's one error type: a layout or trajectory file that does not parse or holds a
//! value outside its domain, or a layout the planner cannot work on.

use thiserror::Error;

/// Errors of the simulator.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// The layout JSON is malformed or a field has the wrong type.
    #[error("{}{message}", if path.is_empty() || path == "." || path == "?" { String::new() } else { format!("at `{path}`: ") })]
    Parse {
        /// Field path.
        path: String,
        /// Parser message.
        message: String,
    },
    /// A field has a value outside its domain.
    #[error("`{field}`: {reason}")]
    Invalid {
        /// The field.
        field: String,
        /// Why.
        reason: String,
    },
    /// A trajectory file's line is malformed.
    #[error("line {line}: {reason}")]
    Trajectory {
        /// The line, from 1.
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// An operator profile that does not exist.
    #[error("operator {0} does not exist; use 1 or 2")]
    UnknownOperator(u8),
    /// A task that an agent cannot reach around the obstacles.
    #[error("task `{task}` cannot be reached from the {agent}'s start around the obstacles")]
    Unreachable {
        /// The task id.
        task: String,
        /// `robot` or `human`.
        agent: &'static str,
    },
    /// The obstacle grid could not be built.
    #[error("planning grid: {0}")]
    Grid(#[from] coplan_core::PlanError),
    /// Intent parameters out of range.
    #[error("intent parameter {0}")]
    Intent(#[from] coplan_core::ParamError),
}
