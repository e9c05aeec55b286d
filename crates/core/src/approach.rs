//! Where a leg to an object ends: a point the vehicle can reach, by kind and height.
//!
//! The paper's legs fly "to" an object without saying where a vehicle stops. Its centre is no
//! answer for a flying robot: inside a standing person, or in a tall shelf. Here every object
//! has a height (the scene's `height`, else its kind's [`default_height`]) and the vehicle
//! flies at [`FLIGHT_HEIGHT`]:
//!
//! - an object at most `FLIGHT_HEIGHT − safety_margin` high is approached [`Approach::Above`]:
//!   the leg ends over its centre (hover over a box to pick up), and the object does not block
//!   its own leg (the vehicle passes over it); unless that centre lies in another certain
//!   obstacle's grown footprint (a box on a shelf, or against a wall), where the vehicle may
//!   not stop, and the object is approached beside, as a tall one is;
//! - a taller one is approached [`Approach::Beside`]: the leg ends at a stand-off point outside
//!   the object's footprint grown by robot radius + safety margin (half a cell more, so that the
//!   point's grid cell is free by the grid's own rule), and the object blocks like any other.
//!   The stand-off point is the first free, reachable point of that ring (corners and points
//!   every half metre along its sides) nearest the robot's start, so every leg to or from the
//!   object uses the same point. "Free" means in no other object's grown footprint, whatever
//!   its prior; "reachable" means from the start, were every uncertain object passable. The
//!   point is chosen on the scene as mapped, never on one with answers applied, so answers
//!   change only whether a path to it exists. If every ring point lies in another object or
//!   outside the arena (a worker standing on stairs taller than the flight height), the ring
//!   is widened in steps of [`REACH_STEP`] up to `reach` metres farther out
//!   ([`STAND_OFF_REACH`] by default, the flag `--stand-off-reach`), and the nearest ring
//!   with a free point is used: the leg ends at the foot of the stairs. A ring covered by a wall
//!   or a door is never widened (beyond it is another room). If even the widest ring is
//!   covered, or no point is reachable from the start, planning fails naming both the target
//!   and the objects in the way.
//!
//! `docs/scene-format.md` documents the rule and the heights.

use crate::error::PlanError;
use crate::grid::Grid;
use crate::lexicon;
use crate::scene::{Object, Point, Rect, Scene};

/// The height the vehicle flies at, metres (the ROS bridge's goals carry the same 1.0 m).
pub const FLIGHT_HEIGHT: f64 = 1.0;

/// How much farther out than the first ring a stand-off point may lie when every point of that
/// ring is covered, metres (the default of `--stand-off-reach`; 0 keeps to the first ring).
pub const STAND_OFF_REACH: f64 = 1.0;

/// The step by which a covered ring is widened, metres.
pub const REACH_STEP: f64 = 0.25;

/// The largest stand-off reach, metres: a point farther out is not beside the target, and the
/// rings' work grows with the square of the reach.
pub const MAX_REACH: f64 = 5.0;

/// Checks a stand-off reach: between 0 and [`MAX_REACH`] metres (the error names
/// `stand_off_reach`).
pub fn validate_reach(reach: f64) -> Result<(), crate::error::ParamError> {
    if (0.0..=MAX_REACH).contains(&reach) {
        return Ok(());
    }
    Err(crate::error::ParamError {
        name: "stand_off_reach",
        value: reach,
        expected: "a number of metres from 0 to 5",
    })
}

/// Whether object `o` walls a target in: a wall or a door, past which a point is in another
/// room, not beside the target.
fn walls_in(o: &Object) -> bool {
    lexicon::words(&o.label)
        .iter()
        .filter_map(|w| lexicon::kind_of_word(w))
        .any(|k| k.label == "wall" || k.label == "door")
}

/// Height of an object whose scene entry gives none and whose kind is unknown, metres: taller
/// than the flight height, so an unknown object is never assumed low enough to fly over.
pub const UNKNOWN_HEIGHT: f64 = 2.0;

/// Default height by canonical kind, metres (`python/coplan_mujoco/world.py` builds its MuJoCo
/// geoms from the same table; a test there checks that the two agree).
pub const KIND_HEIGHTS: &[(&str, f64)] = &[
    ("box", 0.5),
    ("person", 1.75),
    ("net", 2.5),
    ("smoke", 2.5),
    ("fire", 1.5),
    ("door", 2.1),
    ("wall", 3.0),
    ("rubble", 0.8),
    ("table", 0.75),
    ("shelf", 1.8),
    ("bag", 0.4),
    ("curtain", 2.5),
];

/// How a leg to an object ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Approach {
    /// Over the object's centre; the object does not block its own leg.
    Above,
    /// At a stand-off point beside the object; the object blocks as any other.
    Beside,
}

/// The default height of the kinds a label names: the tallest of them ("a man carrying a box"
/// is as tall as a person, not a box), a kind without a default counting as
/// [`UNKNOWN_HEIGHT`]; [`UNKNOWN_HEIGHT`] when it names none.
pub fn default_height(label: &str) -> f64 {
    let kind_height = |k: &lexicon::Kind| {
        KIND_HEIGHTS
            .iter()
            .find(|(l, _)| *l == k.label)
            .map_or(UNKNOWN_HEIGHT, |&(_, h)| h)
    };
    lexicon::words(label)
        .iter()
        .filter_map(|w| lexicon::kind_of_word(w))
        .map(kind_height)
        .reduce(f64::max)
        .unwrap_or(UNKNOWN_HEIGHT)
}

/// The object's height: the scene's, else its kind's default.
pub fn height(o: &Object) -> f64 {
    o.height.unwrap_or_else(|| default_height(&o.label))
}

/// How the vehicle approaches object `o` of `scene`: from above only when the object's top,
/// with the safety margin and the vehicle's own half-size below its centre (its radius, an
/// upper bound for a flat drone), stays under the flight height, and its centre is clear of
/// every other certain obstacle's grown footprint. A box on a shelf, or pushed against a wall,
/// has no point above it the vehicle may stop at, so it is approached beside, like a tall one.
pub fn approach(scene: &Scene, o: &Object) -> Approach {
    let low = height(o) + scene.safety_margin + scene.robot.radius <= FLIGHT_HEIGHT;
    let centre = o.rect().centre();
    // The grid blocks a cell whose centre is in a grown footprint, so a centre within half a
    // cell's diagonal of one may already lie in a blocked cell.
    let grow = scene.inflation() + 0.5 * scene.resolution * std::f64::consts::SQRT_2;
    let hemmed = scene.objects.iter().any(|other| {
        other.id != o.id
            && other.kind() == crate::scene::ObjectKind::Obstacle
            && other.rect().inflate(grow).contains(centre)
    });
    if low && !hemmed {
        Approach::Above
    } else {
        Approach::Beside
    }
}

/// The points of the stand-off ring around `r` at distance `d`: corners, then points about
/// every `step` metres along each side, in a fixed order.
fn ring(r: Rect, d: f64, step: f64) -> Vec<Point> {
    let g = r.inflate(d);
    let corners = [
        [g.min[0], g.min[1]],
        [g.max[0], g.min[1]],
        [g.max[0], g.max[1]],
        [g.min[0], g.max[1]],
    ];
    let mut out = Vec::new();
    for k in 0..4 {
        let (a, b) = (corners[k], corners[(k + 1) % 4]);
        let n = ((crate::scene::distance(a, b) / step).ceil() as usize).max(1);
        for j in 0..n {
            let t = j as f64 / n as f64;
            out.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
        }
    }
    out
}

/// Which ring point a tall object's legs end at ([`goal_point`]). The paper flies "to" an
/// object and says no more, so both readings are ours; `docs/scene-format.md` has their
/// measured effect.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StandOff {
    /// The free ring point nearest the start among those reachable were every uncertain object
    /// passable (the default). A "no" about an object on the way can then leave it with no
    /// path, although another ring point is reachable: the mission fails (exit 3).
    #[default]
    Nearest,
    /// The free ring point nearest the start among those reachable from the start were every
    /// uncertain object blocked, so no answer can cut off a leg from the start's region; where
    /// there is none, or the start lies in an uncertain object's grown footprint, as
    /// [`StandOff::Nearest`]. The point may be farther away than the nearest.
    Assured,
}

impl StandOff {
    /// Every rule's name, as the command line spells it.
    pub const NAMES: &'static [&'static str] = &["nearest", "assured"];

    /// Whether this is the default rule (a recording leaves the default out).
    pub fn is_nearest(&self) -> bool {
        *self == StandOff::Nearest
    }
}

impl std::str::FromStr for StandOff {
    type Err = crate::error::UnknownName;
    fn from_str(s: &str) -> Result<StandOff, Self::Err> {
        match s {
            "nearest" => Ok(StandOff::Nearest),
            "assured" => Ok(StandOff::Assured),
            _ => Err(crate::error::UnknownName {
                what: "stand-off rule",
                given: s.to_string(),
                expected: Self::NAMES,
            }),
        }
    }
}

/// The point a leg to or from object `i` ends at (see the module doc), by `rule`, widening a
/// covered ring by up to `reach` metres.
///
/// `scene` is the scene as mapped, uncertain objects with their priors: a stand-off point lies
/// in no object's grown footprint (certain, uncertain or free), and "reachable" is `rule`'s. So
/// the point depends on the map only, never on the answers: once answers block the way to it,
/// the leg's search finds no path ("no safe path"), which is not this function's error.
pub fn goal_point(
    scene: &Scene,
    i: usize,
    max_cells: u64,
    rule: StandOff,
    reach: f64,
) -> Result<Point, PlanError> {
    let o = &scene.objects[i];
    if approach(scene, o) == Approach::Above {
        return Ok(o.rect().centre());
    }
    let d = scene.inflation() + 0.5 * scene.resolution * (1.0 + 1e-3);
    let grid = Grid::new(scene, &[], max_cells)?;
    let start = scene.robot.start;
    // A reach outside its domain (the front ends refuse one, `validate_reach`) tries the first
    // ring only, and no reach goes past MAX_REACH.
    let reach = if reach.is_finite() {
        reach.clamp(0.0, MAX_REACH)
    } else {
        0.0
    };
    let widenings = (reach / REACH_STEP + 1e-9).floor() as usize;
    let mut first_cover = None;
    let mut free = Vec::new();
    let mut tried = 0.0;
    for k in 0..=widenings {
        let (f, cover) = free_ring_points(scene, &grid, i, d + k as f64 * REACH_STEP);
        if first_cover.is_none() {
            first_cover = cover;
        }
        tried = k as f64 * REACH_STEP;
        if !f.is_empty() {
            free = f;
            break;
        }
        // Walled in (a wall or a door covers the ring): a point beyond it is on the wall's
        // other side, not beside the target, so the ring is not widened.
        if first_cover.is_some_and(|j| walls_in(&scene.objects[j])) {
            break;
        }
    }
    let Some(&(nearest, _)) = free.first() else {
        return Err(PlanError::StandOffBlocked {
            object: o.id.clone(),
            by: first_cover.map_or_else(
                || "the arena's edge".to_string(),
                |j| format!("`{}`", scene.objects[j].id),
            ),
            reach: tried,
        });
    };
    if rule == StandOff::Assured {
        let sure = grid.reachable_under(start, crate::hyp::Hyp::EMPTY);
        if let Some(&(p, _)) = sure.and_then(|r| free.iter().find(|(_, c)| r[grid.index(*c)])) {
            return Ok(p);
        }
    }
    // A start outside the arena or in an obstacle is the search's error, which names it.
    let Some(reachable) = grid.reachable_from(start) else {
        return Ok(nearest);
    };
    free.iter()
        .find(|(_, c)| reachable[grid.index(*c)])
        .map(|&(p, _)| p)
        .ok_or_else(|| PlanError::StandOffUnreachable {
            object: o.id.clone(),
            separated_by: separating(scene, &grid, i, nearest, start),
        })
}

/// The free points of object `i`'s ring at distance `d`, nearest the robot's start first, with
/// their cells; and the object covering the nearest covered one, if any.
fn free_ring_points(
    scene: &Scene,
    grid: &Grid,
    i: usize,
    d: f64,
) -> (Vec<(Point, crate::grid::Cell)>, Option<usize>) {
    let start = scene.robot.start;
    let mut points = ring(scene.objects[i].rect(), d, 0.5);
    points.sort_by(|a, b| {
        crate::scene::distance(*a, start).total_cmp(&crate::scene::distance(*b, start))
    });
    let mut first_cover = None;
    let mut free = Vec::new();
    for p in points {
        let Some(c) = grid.cell_of(p) else { continue };
        match covering(scene, grid, i, c) {
            Some(j) => {
                first_cover.get_or_insert(j);
            }
            None => free.push((p, c)),
        }
    }
    (free, first_cover)
}

/// The object other than `i` whose grown footprint covers cell `c` (the grid's rule: the cell's
/// centre inside the footprint grown by robot radius + safety margin), whatever its prior.
fn covering(scene: &Scene, grid: &Grid, i: usize, c: crate::grid::Cell) -> Option<usize> {
    if let Some(b) = grid.blocker(c) {
        return Some(b);
    }
    let centre = grid.centre(c);
    let grow = scene.inflation();
    (0..scene.objects.len())
        .find(|&j| j != i && scene.objects[j].rect().inflate(grow).contains(centre))
}

/// The certain obstacles (other than the target `i`) that separate the region around the
/// stand-off point `p` from the robot's region around `start`, named for an error message,
/// sorted: those bordering both regions (cells reachable with uncertain objects passable);
/// when none borders both, those bordering `p`'s region.
fn separating(scene: &Scene, grid: &Grid, i: usize, p: Point, start: Point) -> String {
    let around_goal = grid.reachable_from(p).map(|r| border(grid, &r, i));
    let around_start = grid.reachable_from(start).map(|r| border(grid, &r, i));
    let ids: Vec<usize> = match (around_goal, around_start) {
        (Some(g), Some(s)) if g.iter().any(|b| s.contains(b)) => {
            g.into_iter().filter(|b| s.contains(b)).collect()
        }
        (Some(g), _) => g,
        _ => Vec::new(),
    };
    let mut names: Vec<String> = ids
        .iter()
        .map(|&b| format!("`{}`", scene.objects[b].id))
        .collect();
    names.sort_unstable();
    if names.is_empty() {
        return "certain obstacles".to_string();
    }
    names.join(", ")
}

/// The certain obstacles other than `i` covering a cell next to (4-connected) a cell of
/// `region`, by scene index, sorted.
fn border(grid: &Grid, region: &[bool], i: usize) -> Vec<usize> {
    let (nx, ny) = (i64::from(grid.nx()), i64::from(grid.ny()));
    let mut ids = Vec::new();
    for (k, _) in region.iter().enumerate().filter(|(_, &r)| r) {
        let (x, y) = grid.cell(k);
        for (dx, dy) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
            let (u, v) = (i64::from(x) + dx, i64::from(y) + dy);
            if u < 0 || v < 0 || u >= nx || v >= ny {
                continue;
            }
            if let Some(b) = grid.blocker((u as u32, v as u32)) {
                if b != i {
                    ids.push(b);
                }
            }
        }
    }
    ids.sort_unstable();
    ids.dedup();
    ids
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(objects: &str) -> Scene {
        Scene::from_json(&format!(
            r#"{{"arena": {{"min": [0, 0], "max": [6, 4]}}, "resolution": 0.1,
                "robot": {{"start": [0.5, 2.0], "radius": 0.25}}, "safety_margin": 0.15,
                "objects": [{objects}]}}"#
        ))
        .expect("valid test scene")
    }

    #[test]
    fn heights_by_kind_and_scene() {
        assert_eq!(default_height("injured person"), 1.75);
        assert_eq!(default_height("cardboard box"), 0.5);
        assert_eq!(default_height("sofa"), UNKNOWN_HEIGHT);
        let s = scene(
            r#"{"id":"b","label":"box","min":[2,1],"max":[2.5,1.5],"passable":0},
               {"id":"p","label":"person","min":[4,1.8],"max":[4.4,2.2],"passable":0},
               {"id":"lying","label":"person","min":[4,0.2],"max":[5.6,0.8],"height":0.3,"passable":0},
               {"id":"tall","label":"box","min":[2,3],"max":[2.5,3.5],"height":0.9,"passable":0}"#,
        );
        let a: Vec<Approach> = s.objects.iter().map(|o| approach(&s, o)).collect();
        use Approach::*;
        assert_eq!(a, vec![Above, Beside, Above, Beside]); // 0.9 + 0.15 > 1.0
    }

    /// Review of issue 34: a label naming several kinds is as tall as the tallest; the vehicle's
    /// own size counts under it (rubble, 0.8 m + 0.15 + 0.25 > 1.0, is approached from beside).
    #[test]
    fn several_kinds_take_the_tallest_and_the_vehicle_counts() {
        assert_eq!(default_height("man carrying a box"), 1.75);
        assert_eq!(default_height("person with a backpack bag"), 1.75);
        assert_eq!(default_height("box on a table"), 0.75);
        let s = scene(
            r#"{"id":"r","label":"rubble","min":[2,1],"max":[2.5,1.5],"passable":0},
               {"id":"m","label":"man carrying a box","min":[4,1.8],"max":[4.4,2.2],"passable":0},
               {"id":"b","label":"box","min":[2,3],"max":[2.5,3.5],"height":0.55,"passable":0}"#,
        );
        let a: Vec<Approach> = s.objects.iter().map(|o| approach(&s, o)).collect();
        use Approach::*;
        // 0.55 + 0.15 + 0.25 = 0.95: a box still hovered over.
        assert_eq!(a, vec![Beside, Beside, Above]);
    }

    #[test]
    fn stand_off_is_outside_the_grown_footprint_on_the_start_side() {
        let s = scene(r#"{"id":"p","label":"person","min":[4,1.8],"max":[4.4,2.2],"passable":0}"#);
        let p = goal_point(&s, 0, u64::MAX, StandOff::Nearest, STAND_OFF_REACH)
            .expect("a stand-off point");
        let grown = s.objects[0].rect().inflate(s.inflation());
        assert!(!grown.contains(p), "{p:?} inside {grown:?}");
        assert!(p[0] < 4.0, "on the start's side: {p:?}");
        let g = Grid::new(&s, &[], u64::MAX).expect("grid");
        assert!(!g.blocked(g.cell_of(p).expect("inside the arena")));
        // the above rule keeps the centre
        let s = scene(r#"{"id":"b","label":"box","min":[2,1],"max":[2.5,1.5],"passable":0}"#);
        assert_eq!(
            goal_point(&s, 0, u64::MAX, StandOff::Nearest, STAND_OFF_REACH),
            Ok([2.25, 1.25])
        );
    }

    #[test]
    fn stand_off_inside_other_objects_is_an_error_naming_both() {
        // A person in a crate of walls: every ring point is in a wall, and a ring is never
        // widened past a wall (beyond it is another room).
        let s = scene(
            r#"{"id":"p","label":"person","min":[3,1.8],"max":[3.4,2.2],"passable":0},
               {"id":"crate","label":"wall","min":[1.5,0.3],"max":[4.9,3.7],"height":3,"passable":0}"#,
        );
        let e = goal_point(&s, 0, u64::MAX, StandOff::Nearest, STAND_OFF_REACH)
            .expect_err("no stand-off");
        assert_eq!(
            e,
            PlanError::StandOffBlocked {
                object: "p".into(),
                by: "`crate`".into(),
                reach: 0.0,
            }
        );
        assert!(e.to_string().contains("`p`") && e.to_string().contains("`crate`"));
    }

    #[test]
    fn a_person_on_stairs_is_approached_at_the_foot_of_the_stairs() {
        // Stairs 1.5 m high, above the flight height, with a worker standing on them: the
        // first ring lies on the stairs, so the leg ends on the nearest wider ring with a free
        // point, outside both grown footprints; with no reach, that is an error naming both.
        let s = scene(
            r#"{"id":"w","label":"worker","min":[3.05,1.75],"max":[3.55,2.25],"passable":0},
               {"id":"stairs","label":"stairs","min":[2.0,1.3],"max":[4.2,2.7],"height":1.5,"passable":0}"#,
        );
        let p = goal_point(&s, 0, u64::MAX, StandOff::Nearest, STAND_OFF_REACH).expect("a point");
        for o in &s.objects {
            assert!(
                !o.rect().inflate(s.inflation()).contains(p),
                "{p:?} in `{}`",
                o.id
            );
        }
        let first = s.inflation() + 0.5 * s.resolution;
        let off = s.objects[0].rect().inflate(first + STAND_OFF_REACH);
        assert!(off.contains(p), "{p:?} within the reach");
        assert!(
            s.objects[1].rect().inflate(s.inflation() + 0.3).contains(p),
            "at the foot: {p:?}"
        );
        let g = Grid::new(&s, &[], u64::MAX).expect("grid");
        assert!(!g.blocked(g.cell_of(p).expect("inside the arena")));
        assert_eq!(
            goal_point(&s, 0, u64::MAX, StandOff::Nearest, 0.0),
            Err(PlanError::StandOffBlocked {
                object: "w".into(),
                by: "`stairs`".into(),
                reach: 0.0,
            })
        );
        // The widest ring is the nearest that has a free point: a reach twice as long gives
        // the same point.
        assert_eq!(
            goal_point(&s, 0, u64::MAX, StandOff::Nearest, 2.0 * STAND_OFF_REACH),
            Ok(p)
        );
    }

    #[test]
    fn a_box_on_a_shelf_or_against_a_wall_is_approached_beside() {
        // The box's centre lies in the shelf's grown footprint: no stopping over it, so the leg
        // ends beside the shelf, outside every grown footprint. An uncertain neighbour (smoke)
        // does not count: the leg may end in it once the operator clears it.
        let s = scene(
            r#"{"id":"box","label":"box","min":[4.3,1.8],"max":[4.7,2.2],"passable":0},
               {"id":"shelf","label":"shelf","min":[4.0,1.0],"max":[5.0,3.0],"passable":0},
               {"id":"low","label":"box","min":[1.8,0.3],"max":[2.2,0.7],"passable":0},
               {"id":"wall","label":"wall","min":[1.0,0.0],"max":[3.0,0.2],"passable":0},
               {"id":"free","label":"box","min":[2.8,3.0],"max":[3.2,3.4],"passable":0},
               {"id":"smoke","label":"smoke","min":[2.6,3.2],"max":[3.4,3.9],"passable":0.5}"#,
        );
        let a: Vec<Approach> = s.objects.iter().map(|o| approach(&s, o)).collect();
        assert_eq!(a[0], Approach::Beside, "on the shelf");
        assert_eq!(a[2], Approach::Beside, "against the wall");
        assert_eq!(a[4], Approach::Above, "in smoke, uncertain");
        for i in [0, 2] {
            let p = goal_point(&s, i, u64::MAX, StandOff::Nearest, STAND_OFF_REACH)
                .expect("a point beside");
            for o in s
                .objects
                .iter()
                .filter(|o| o.kind() == crate::scene::ObjectKind::Obstacle)
            {
                assert!(
                    !o.rect().inflate(s.inflation()).contains(p),
                    "{p:?} in `{}`",
                    o.id
                );
            }
        }
    }

    #[test]
    fn a_reach_is_finite_and_not_negative() {
        assert!(validate_reach(0.0).is_ok() && validate_reach(2.5).is_ok());
        for bad in [-0.1, f64::NAN, f64::INFINITY, 5.5, 1e9] {
            let e = validate_reach(bad).expect_err("refused");
            assert_eq!(e.name, "stand_off_reach");
        }
    }

    #[test]
    fn unreachable_stand_off_is_an_error_naming_both() {
        // A person inside a closed room of four walls, the start outside.
        let s = scene(
            r#"{"id":"p","label":"person","min":[3.8,1.8],"max":[4.2,2.2],"passable":0},
               {"id":"w1","label":"wall","min":[2.5,0.5],"max":[5.5,0.7],"passable":0},
               {"id":"w2","label":"wall","min":[2.5,3.3],"max":[5.5,3.5],"passable":0},
               {"id":"w3","label":"wall","min":[2.5,0.5],"max":[2.7,3.5],"passable":0},
               {"id":"w4","label":"wall","min":[5.3,0.5],"max":[5.5,3.5],"passable":0}"#,
        );
        let e = goal_point(&s, 0, u64::MAX, StandOff::Nearest, STAND_OFF_REACH)
            .expect_err("unreachable");
        match &e {
            PlanError::StandOffUnreachable {
                object,
                separated_by,
            } => {
                assert_eq!(object, "p");
                assert_eq!(separated_by, "`w1`, `w2`, `w3`, `w4`");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn stand_off_is_in_no_object_whatever_its_prior() {
        // Smoke (uncertain) and a free mat cover the start side of the person: the stand-off
        // point goes elsewhere, outside both.
        let s = scene(
            r#"{"id":"p","label":"person","min":[3,1.8],"max":[3.4,2.2],"passable":0},
               {"id":"smoke","label":"smoke","min":[2.0,1.0],"max":[2.6,3.0],"passable":0.5},
               {"id":"mat","label":"mat","min":[2.6,2.6],"max":[3.8,3.0],"passable":1}"#,
        );
        let p = goal_point(&s, 0, u64::MAX, StandOff::Nearest, STAND_OFF_REACH)
            .expect("a stand-off point");
        for o in &s.objects {
            assert!(
                !o.rect().inflate(s.inflation()).contains(p),
                "{p:?} in `{}`",
                o.id
            );
        }
    }

    #[test]
    fn answers_change_whether_a_path_exists_not_where_the_leg_ends() {
        // The person is behind a wall whose only gap is a curtain (uncertain).
        let map = scene(
            r#"{"id":"p","label":"person","min":[4.6,1.8],"max":[5.0,2.2],"passable":0},
               {"id":"w1","label":"wall","min":[3.0,0],"max":[3.2,1.5],"passable":0},
               {"id":"curtain","label":"curtain","min":[3.0,1.5],"max":[3.2,2.5],"passable":0.5},
               {"id":"w2","label":"wall","min":[3.0,2.5],"max":[3.2,4],"passable":0}"#,
        );
        let p = goal_point(&map, 0, u64::MAX, StandOff::Nearest, STAND_OFF_REACH)
            .expect("reachable through the curtain");
        assert!(p[0] > 3.2, "{p:?}");
        // The operator said no to the curtain: the same goal, and no path to it.
        let mut known = map.clone();
        known.objects[2].passable = 0.0;
        let route = [
            crate::mission::Endpoint::Point(map.robot.start),
            crate::mission::Endpoint::Object(0),
        ];
        let m = crate::mission::Mission::plan_on(
            &map,
            &known,
            &route,
            crate::mission::PlanLimits::default(),
        )
        .expect("planned");
        assert!(m.legs[0].set.candidates.is_empty());
        // Resolved on the scene with the answer applied, the same goal would be an error.
        assert!(matches!(
            goal_point(&known, 0, u64::MAX, StandOff::Nearest, STAND_OFF_REACH),
            Err(PlanError::StandOffUnreachable { .. })
        ));
    }

    /// A room split by a partition through the person: its west half opens through a net
    /// (uncertain), its east half through a doorway. The start is west.
    fn split_room() -> Scene {
        Scene::from_json(include_str!("../../../examples/scenes/split-room.json"))
            .expect("valid example scene")
    }

    #[test]
    fn an_assured_stand_off_is_never_cut_off_by_a_no() {
        let map = split_room();
        let near =
            goal_point(&map, 0, u64::MAX, StandOff::Nearest, STAND_OFF_REACH).expect("a point");
        let sure =
            goal_point(&map, 0, u64::MAX, StandOff::Assured, STAND_OFF_REACH).expect("a point");
        assert!(
            near[0] < 4.0,
            "nearest is the west side, through the net: {near:?}"
        );
        assert!(
            sure[0] > 4.0,
            "assured is the east side, through the doorway: {sure:?}"
        );
        // The operator said no to the net: the nearest point has no path, the assured one has.
        let mut known = map.clone();
        known.objects[1].passable = 0.0;
        let route = [
            crate::mission::Endpoint::Point(map.robot.start),
            crate::mission::Endpoint::Object(0),
        ];
        let plan = |rule| {
            let limits = crate::mission::PlanLimits {
                stand_off: rule,
                ..Default::default()
            };
            crate::mission::Mission::plan_on(&map, &known, &route, limits).expect("planned")
        };
        assert!(plan(StandOff::Nearest).legs[0].set.candidates.is_empty());
        assert!(!plan(StandOff::Assured).legs[0].set.candidates.is_empty());
        // With no point reachable whatever the answers, assured is nearest.
        let mut shut = map.clone();
        shut.objects.retain(|o| o.id != "e1" && o.id != "e2");
        shut.objects.push(shut.objects[2].clone());
        let last = shut.objects.len() - 1;
        shut.objects[last].id = "east".into();
        shut.objects[last].min = [5.8, 1.0];
        shut.objects[last].max = [6.0, 5.0];
        assert_eq!(
            goal_point(&shut, 0, u64::MAX, StandOff::Assured, STAND_OFF_REACH),
            goal_point(&shut, 0, u64::MAX, StandOff::Nearest, STAND_OFF_REACH)
        );
        assert_eq!("assured".parse::<StandOff>(), Ok(StandOff::Assured));
        assert!("safest".parse::<StandOff>().is_err());
    }

    #[test]
    fn an_enclosed_start_names_the_walls_between_not_everything_around_the_target() {
        // The start is shut in a corner room by `a` and `b`; the person stands in the open,
        // with a box nearby that bounds its region but separates nothing.
        let s = scene(
            r#"{"id":"p","label":"person","min":[4.0,1.8],"max":[4.4,2.2],"passable":0},
               {"id":"a","label":"wall","min":[0,3.0],"max":[1.5,3.2],"passable":0},
               {"id":"b","label":"wall","min":[1.3,0],"max":[1.5,3.2],"passable":0},
               {"id":"box","label":"box","min":[5.0,0.5],"max":[5.5,1.0],"passable":0}"#,
        );
        match goal_point(&s, 0, u64::MAX, StandOff::Nearest, STAND_OFF_REACH) {
            Err(PlanError::StandOffUnreachable { separated_by, .. }) => {
                assert_eq!(separated_by, "`a`, `b`")
            }
            other => panic!("{other:?}"),
        }
    }
}
