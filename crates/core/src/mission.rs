//! Missions: one or more legs (start → box → person → home) planned on a scene and turned into
//! one joint decision problem.
//!
//! Each leg runs its own hypothesis search on a grid where the leg's own endpoints do not block
//! (the robot flies to an object, and leaves from it). The objects that matter to any leg form
//! the joint [`Problem`]: an object on two legs' routes is one variable, so it is asked about at
//! most once, and the policy ends when every leg is settled (the paper's multi-step missions).

use crate::error::{PlanError, SceneError};
use crate::grid::{Grid, DEFAULT_MAX_CELLS};
use crate::hyp::Hyp;
use crate::policy::{Problem, MAX_OBJECTS};
use crate::scene::{Point, Scene};
use crate::search::{hypothesis_astar, CandidateSet, DEFAULT_MAX_STATES};

/// Where a leg starts or ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Endpoint {
    /// The centre of a scene object (by index); that object does not block this leg.
    Object(usize),
    /// A point in metres.
    Point(Point),
}

impl Endpoint {
    /// The point the robot flies to or from.
    pub fn point(&self, scene: &Scene) -> Point {
        match *self {
            Endpoint::Object(i) => scene.objects[i].rect().centre(),
            Endpoint::Point(p) => p,
        }
    }

    /// A label for messages: the object id or the coordinates.
    pub fn label(&self, scene: &Scene) -> String {
        match *self {
            Endpoint::Object(i) => scene.objects[i].id.clone(),
            Endpoint::Point(p) => format!("({}, {})", p[0], p[1]),
        }
    }

    /// Parses an object id, `start` (the robot's start, unless an object is called `start`) or
    /// `x,y`.
    pub fn parse(scene: &Scene, text: &str) -> Result<Endpoint, SceneError> {
        if let Some(i) = scene.object_index(text) {
            return Ok(Endpoint::Object(i));
        }
        if text == "start" {
            return Ok(Endpoint::Point(scene.robot.start));
        }
        if let Some(p) = crate::scene::parse_point(text) {
            return Ok(Endpoint::Point(p));
        }
        Err(SceneError::UnknownObject {
            id: text.to_string(),
            known: scene.objects.iter().map(|o| o.id.clone()).collect(),
        })
    }
}

/// Limits on planning.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanLimits {
    /// Largest grid, in cells (default [`DEFAULT_MAX_CELLS`]).
    pub max_cells: u64,
    /// Largest hypothesis search, in ⟨cell, H⟩ states (default [`DEFAULT_MAX_STATES`]).
    pub max_states: u64,
}

impl Default for PlanLimits {
    fn default() -> Self {
        PlanLimits {
            max_cells: DEFAULT_MAX_CELLS,
            max_states: DEFAULT_MAX_STATES,
        }
    }
}

/// One planned leg.
#[derive(Debug, Clone)]
pub struct Leg {
    /// Where it starts.
    pub from: Endpoint,
    /// Where it ends.
    pub to: Endpoint,
    /// Its candidates.
    pub set: CandidateSet,
    /// The grid it was planned on (its endpoints exempt).
    pub grid: Grid,
}

impl Leg {
    /// Scene object indices of a hypothesis of this leg.
    pub fn hyp_objects(&self, h: Hyp) -> Vec<usize> {
        h.iter().map(|b| self.grid.uncertain_objects()[b]).collect()
    }
}

/// A mission planned on a scene: its legs and their joint decision problem.
#[derive(Debug, Clone)]
pub struct Mission {
    /// The legs, in order.
    pub legs: Vec<Leg>,
    /// The joint decision over the objects that matter.
    pub problem: Problem,
    /// Scene object index of each problem object.
    pub objects: Vec<usize>,
}

/// Builds a grid exempting the endpoints' objects and runs the hypothesis search for one leg.
pub fn plan_leg(
    scene: &Scene,
    from: Endpoint,
    to: Endpoint,
    limits: PlanLimits,
) -> Result<Leg, PlanError> {
    let mut exempt = Vec::new();
    for e in [from, to] {
        if let Endpoint::Object(i) = e {
            exempt.push(i);
        }
    }
    let grid = Grid::new(scene, &exempt, limits.max_cells)?;
    let set = hypothesis_astar(&grid, from.point(scene), to.point(scene), limits.max_states)?;
    Ok(Leg {
        from,
        to,
        set,
        grid,
    })
}

impl Mission {
    /// Plans every leg of `route` (consecutive endpoints) and builds the joint problem.
    pub fn plan(
        scene: &Scene,
        route: &[Endpoint],
        limits: PlanLimits,
    ) -> Result<Mission, PlanError> {
        let legs = route
            .windows(2)
            .map(|w| plan_leg(scene, w[0], w[1], limits))
            .collect::<Result<Vec<_>, _>>()?;
        Mission::from_legs(scene, legs)
    }

    /// Builds the joint problem over already planned legs.
    pub fn from_legs(scene: &Scene, legs: Vec<Leg>) -> Result<Mission, PlanError> {
        let mut objects: Vec<usize> = legs
            .iter()
            .flat_map(|l| l.hyp_objects(l.set.relevant))
            .collect();
        objects.sort_unstable();
        objects.dedup();
        if objects.len() > MAX_OBJECTS {
            return Err(PlanError::TooManyDecisionObjects {
                count: objects.len(),
                max: MAX_OBJECTS,
            });
        }
        let index_of = |o: usize| objects.binary_search(&o).expect("object collected above");
        let hyps: Vec<Vec<Vec<usize>>> = legs
            .iter()
            .map(|l| {
                l.set
                    .candidates
                    .iter()
                    .map(|c| l.hyp_objects(c.hyp).into_iter().map(index_of).collect())
                    .collect()
            })
            .collect();
        let names = objects
            .iter()
            .map(|&o| scene.objects[o].id.clone())
            .collect();
        let priors = objects.iter().map(|&o| scene.objects[o].passable).collect();
        // The path costs (metres, what the A* minimised) price flying for the value of
        // information; the candidates come cheapest first.
        let path_costs = legs
            .iter()
            .map(|l| l.set.candidates.iter().map(|c| c.cost).collect())
            .collect();
        let problem = Problem::new(names, priors, hyps)
            .and_then(|p| p.with_path_costs(path_costs))
            .expect(
                "scene priors are validated probabilities, the object count is checked and the \
                 candidates come in cost order",
            );
        Ok(Mission {
            legs,
            problem,
            objects,
        })
    }
}
