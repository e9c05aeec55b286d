//! The mode-2 task list's types: where each task is and whether one agent can do it alone.
//!
//! Their own module because both the intent belief and coordinator (`intent`) and the look-ahead's
//! makespan model (`lookahead`) read them; neither has to import the other for them. `intent`
//! re-exports both, where users have always found them.

use crate::scene::Point;

/// Whether one agent can finish a task alone.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TaskKind {
    /// Completable by either agent alone.
    Independent,
    /// Needs both agents at the task at once.
    Cooperative,
}

/// A task: where it is and what kind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Task {
    /// Location, metres.
    pub pos: Point,
    /// Independent or cooperative.
    pub kind: TaskKind,
}
