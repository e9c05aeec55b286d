//! The pure planning core of coplan: the semantic map, its occupancy grid, the
//! hypothesis-augmented A*, and the exact query policy of the paper's mode 1 ("Knowing When to
//! Ask", section "Uncertainty-Mitigation Joint Planning").
//!
//! Nothing here does I/O, async or networking: scenes come in as text, answers through the
//! [`AnswerSource`] trait, and results go out as values.
//!
//! ```
//! use coplan_core::{Costs, Endpoint, Mission, PlanLimits, ScriptedSource, Scene, Solver, execute};
//!
//! let scene = Scene::from_json(r#"{
//!   "arena": {"min": [0, 0], "max": [6, 3]},
//!   "robot": {"start": [0.5, 1.5], "radius": 0.2},
//!   "objects": [
//!     {"id": "wall-a", "label": "wall", "min": [3, 0], "max": [3.2, 1.2], "passable": 0},
//!     {"id": "net", "label": "net", "min": [3, 1.2], "max": [3.2, 1.8], "passable": 0.5},
//!     {"id": "wall-b", "label": "wall", "min": [3, 1.8], "max": [3.2, 2.6], "passable": 0}
//!   ]
//! }"#).unwrap();
//! let route = [Endpoint::Point(scene.robot.start), Endpoint::Point([5.5, 1.5])];
//! let mission = Mission::plan(&scene, &route, PlanLimits::default()).unwrap();
//! // Two candidates: through the net, or around the wall's end.
//! assert_eq!(mission.legs[0].set.candidates.len(), 2);
//!
//! let mut solver = Solver::new(&mission.problem, Costs::default()).unwrap();
//! assert_eq!(solver.solve(mission.problem.initial_belief()), 11.0); // one question about the net
//! let mut human = ScriptedSource::new([("net".to_string(), false)].into_iter().collect());
//! let run = execute(&mut solver, &mut human).unwrap();
//! assert_eq!(run.outcomes, vec![Some(1)]); // the net is blocked: the way around
//! ```

pub mod approach;
pub mod error;
pub mod escalate;
pub mod grid;
pub mod hyp;
pub mod intent;
pub mod knowledge;
pub mod lexicon;
pub mod lookahead;
pub mod mission;
pub mod policy;
pub mod random;
pub mod scene;
pub mod search;
pub mod speed;
pub mod task;
pub mod team;
pub mod wire;

pub use error::{ExecError, ParamError, PlanError, PolicyError, SceneError};
pub use grid::Grid;
pub use hyp::Hyp;
pub use mission::{plan_leg, plan_leg_on, Endpoint, Leg, Mission, PlanLimits};
pub use policy::{
    execute, Answer, AnswerSource, Belief, Branch, Costs, Execution, Method, PolicyNode, Problem,
    Run, ScriptedSource, Solver, Turn,
};
pub use scene::{Object, ObjectKind, Rect, Robot, Scene};
pub use search::{hypothesis_astar, hypothesis_search, Candidate, CandidateSet, HypPaths};
