//! Missions: one or more legs (start → box → person → home) planned on a scene and turned into
//! one joint decision problem.
//!
//! Each leg runs its own hypothesis search between points the vehicle can reach: over an object
//! lower than the flight height (which then does not block its own leg), or beside a taller one
//! (`approach`). The objects that matter to any leg form
//! the joint [`Problem`]: an object on two legs' routes is one variable, so it is asked about at
//! most once, and the policy ends when every leg is settled (the paper's multi-step missions).

use crate::error::{PlanError, SceneError};
use crate::grid::{Grid, DEFAULT_MAX_CELLS};
use crate::hyp::Hyp;
use crate::policy::{Problem, MAX_OBJECTS};
use crate::scene::{Point, Scene};
use crate::search::{hypothesis_astar, Candidate, CandidateSet, DEFAULT_MAX_STATES};
use crate::speed::SpeedModel;

/// Where a leg starts or ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Endpoint {
    /// A scene object (by index): the leg ends over it or beside it ([`crate::approach`]).
    Object(usize),
    /// A point in metres.
    Point(Point),
}

impl Endpoint {
    /// The object's centre, or the point. Where a leg to or from an object really ends is
    /// [`Endpoint::resolve`].
    pub fn point(&self, scene: &Scene) -> Point {
        match *self {
            Endpoint::Object(i) => scene.objects[i].rect().centre(),
            Endpoint::Point(p) => p,
        }
    }

    /// The point a leg to or from this endpoint ends at: over a low object's centre, beside a
    /// tall one (see [`crate::approach`]).
    pub fn resolve(&self, scene: &Scene, limits: PlanLimits) -> Result<Point, PlanError> {
        match *self {
            Endpoint::Object(i) => crate::approach::goal_point(
                scene,
                i,
                limits.max_cells,
                limits.stand_off,
                limits.stand_off_reach,
            ),
            Endpoint::Point(p) => Ok(p),
        }
    }

    /// Whether this endpoint's object does not block its own leg: an object approached from
    /// above (a tall one is approached beside, and blocks as any other).
    pub(crate) fn exempt(&self, scene: &Scene) -> Option<usize> {
        match *self {
            Endpoint::Object(i) => (crate::approach::approach(scene, &scene.objects[i])
                == crate::approach::Approach::Above)
                .then_some(i),
            Endpoint::Point(_) => None,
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

/// Limits on planning, and the one rule where legs end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanLimits {
    /// Largest grid, in cells (default [`DEFAULT_MAX_CELLS`]).
    pub max_cells: u64,
    /// Largest hypothesis search, in ⟨cell, H⟩ states (default [`DEFAULT_MAX_STATES`]).
    pub max_states: u64,
    /// Which stand-off point a tall object's legs end at (default
    /// [`crate::approach::StandOff::Nearest`]).
    pub stand_off: crate::approach::StandOff,
    /// How much farther out a stand-off point may lie when the first ring is covered, metres
    /// (default [`crate::approach::STAND_OFF_REACH`]; checked by
    /// [`crate::approach::validate_reach`]).
    pub stand_off_reach: f64,
}

impl Default for PlanLimits {
    fn default() -> Self {
        PlanLimits {
            max_cells: DEFAULT_MAX_CELLS,
            max_states: DEFAULT_MAX_STATES,
            stand_off: crate::approach::StandOff::Nearest,
            stand_off_reach: crate::approach::STAND_OFF_REACH,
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
    /// The speed limit at each waypoint of candidate `c` ([`crate::speed`]): the objects its
    /// hypothesis assumes passable and the leg's exempt endpoint objects do not limit it.
    pub fn speed_limits(&self, scene: &Scene, c: &Candidate, model: SpeedModel) -> Vec<f64> {
        let mut ignore = self.hyp_objects(c.hyp);
        ignore.extend([self.from, self.to].iter().filter_map(|e| e.exempt(scene)));
        crate::speed::speed_limits(scene, &c.waypoints, &ignore, model)
    }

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

/// Runs the hypothesis search for one leg between its endpoints' reachable points
/// ([`Endpoint::resolve`]), on a grid where an endpoint object approached from above does not
/// block.
pub fn plan_leg(
    scene: &Scene,
    from: Endpoint,
    to: Endpoint,
    limits: PlanLimits,
) -> Result<Leg, PlanError> {
    plan_leg_on(scene, scene, from, to, limits)
}

/// [`plan_leg`] on `scene` (a scene with answers or truth applied) with the endpoints resolved
/// on `map`, the same scene as mapped (same objects, uncertain ones with their priors): where a
/// leg to an object ends depends on the map only, so answers change only whether a path to it
/// exists.
pub fn plan_leg_on(
    map: &Scene,
    scene: &Scene,
    from: Endpoint,
    to: Endpoint,
    limits: PlanLimits,
) -> Result<Leg, PlanError> {
    let exempt: Vec<usize> = [from, to].iter().filter_map(|e| e.exempt(map)).collect();
    let grid = Grid::new(scene, &exempt, limits.max_cells)?;
    let a = from.resolve(map, limits)?;
    let b = to.resolve(map, limits)?;
    let set = hypothesis_astar(&grid, a, b, limits.max_states)?;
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
        Mission::plan_on(scene, scene, route, limits)
    }

    /// [`Mission::plan`] on `scene` (answers applied) with the legs' endpoints resolved on
    /// `map`, the scene as mapped ([`plan_leg_on`]).
    pub fn plan_on(
        map: &Scene,
        scene: &Scene,
        route: &[Endpoint],
        limits: PlanLimits,
    ) -> Result<Mission, PlanError> {
        let legs = route
            .windows(2)
            .map(|w| plan_leg_on(map, scene, w[0], w[1], limits))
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
