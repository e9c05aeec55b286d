//! The mode-2 task list's types: where each task is and whether one agent can do it alone; and
//! what a human knows of them ([`Knowledge`], a hypothesis of [`crate::knowledge`]).
//!
//! Their own module because both the intent belief and coordinator (`intent`) and the look-ahead's
//! makespan model (`lookahead`) read them, and the look-ahead and the knowledge posterior both
//! read [`Knowledge`]; none has to import another for them. `intent` re-exports the task types,
//! `knowledge` [`Knowledge`], where users find them.

use crate::scene::Point;

/// Whether one agent can finish a task alone.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TaskKind {
    /// Completable by either agent alone.
    Independent,
    /// Needs both agents at the task at once.
    Cooperative,
}

/// Which agents a cooperative task needs at once (a team, issue 38; beyond the paper, whose
/// cooperative task needs its one human and its one robot).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Needs {
    /// One human and one robot (the paper's cooperative task; the default).
    #[default]
    HumanRobot,
    /// Any two agents: two humans, two robots, or one of each.
    AnyTwo,
}

impl Needs {
    /// Its name, as layout files spell it.
    pub fn name(self) -> &'static str {
        match self {
            Needs::HumanRobot => "human_robot",
            Needs::AnyTwo => "any_two",
        }
    }
}

/// A task: where it is and what kind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Task {
    /// Location, metres.
    pub pos: Point,
    /// Independent or cooperative.
    pub kind: TaskKind,
}

/// The sight radius of the *sight* hypothesis of [`crate::knowledge`], metres.
pub const SIGHT_RADIUS: f64 = 2.5;

/// How a human learns of completions and reacts to the robot: one hypothesis of the posterior.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Knowledge {
    /// Within this distance of a finished task the human learns that it is done, metres;
    /// `None`: at once, wherever it is.
    pub sight_radius: Option<f64>,
    /// Whether the human defers an independent task the robot heads for and is clearly closer
    /// to.
    pub give_way: bool,
    /// Whether the human's heading says nothing of its next task.
    pub undecided: bool,
}

impl Knowledge {
    /// Learns of every completion at once; ignores the robot.
    pub const OMNISCIENT: Knowledge = Knowledge {
        sight_radius: None,
        give_way: false,
        undecided: false,
    };
    /// Learns that a task is done only within [`SIGHT_RADIUS`] of it.
    pub const SIGHT: Knowledge = Knowledge {
        sight_radius: Some(SIGHT_RADIUS),
        give_way: false,
        undecided: false,
    };
    /// Knows every completion; defers a task the robot is clearly closer to.
    pub const GIVE_WAY: Knowledge = Knowledge {
        sight_radius: None,
        give_way: true,
        undecided: false,
    };
    /// Does not react: learns that a task is done only on it.
    pub const UNREACTIVE: Knowledge = Knowledge {
        sight_radius: Some(0.0),
        give_way: false,
        undecided: false,
    };
    /// Hesitates: its motion says nothing of its next task.
    pub const UNDECIDED: Knowledge = Knowledge {
        sight_radius: None,
        give_way: false,
        undecided: true,
    };

    /// The distance from a finished task within which the human learns of it (infinite: at
    /// once).
    pub fn learns_within(self) -> f64 {
        self.sight_radius.unwrap_or(f64::INFINITY)
    }
}
