//! A speed limit per waypoint, from the turn there and the clearance there.
//!
//! A path of straight segments says nothing about speed, so a follower that holds its cruise
//! speed through a corner overshoots it (flown in MuJoCo at 2 m/s: 0.6 m and more, into walls;
//! docs/mujoco.md). At a waypoint where the path turns by θ, a vehicle arriving at speed v
//! carries v·sin θ across the new segment (all of v for θ ≥ 90°), and stopping that at
//! deceleration a takes (v·sin θ)² / 2a. That must fit in the slack the plan leaves there: the
//! waypoint's distance to the nearest object that can block it, less the robot's radius. So
//!
//! ```text
//! v_max = √(2 · a · slack) / s(θ),   s(θ) = sin θ (θ < 90°), 1 (θ ≥ 90°),
//! ```
//!
//! capped at [`SPEED_CAP`]; the first and last waypoints have 0 (a leg starts and ends at rest).
//! A follower flies min(cruise, v_max) at each waypoint and changes speed between them at most
//! at a; one that ignores the limits still has the plain waypoints.

use crate::scene::{distance, Point, Scene};

/// Deceleration the limits assume, m/s² ([`SpeedModel::default`]).
pub const DEFAULT_DECEL: f64 = 2.0;
/// The limit where nothing else limits (a straight-through waypoint far from everything), m/s.
pub const SPEED_CAP: f64 = 10.0;

/// The follower the limits are computed for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedModel {
    /// Deceleration the follower can hold, m/s² (default [`DEFAULT_DECEL`]).
    pub decel: f64,
}

impl Default for SpeedModel {
    fn default() -> Self {
        SpeedModel {
            decel: DEFAULT_DECEL,
        }
    }
}

/// Planar distance from `p` to the nearest object of `scene` that can block (prior below 1),
/// leaving out the objects in `ignore` (a leg's exempt endpoints and the objects its hypothesis
/// assumes passable); infinite when there is none.
pub fn clearance(scene: &Scene, p: Point, ignore: &[usize]) -> f64 {
    scene
        .objects
        .iter()
        .enumerate()
        .filter(|(i, o)| o.passable < 1.0 && !ignore.contains(i))
        .map(|(_, o)| {
            let r = o.rect();
            let dx = (r.min[0] - p[0]).max(0.0).max(p[0] - r.max[0]);
            let dy = (r.min[1] - p[1]).max(0.0).max(p[1] - r.max[1]);
            dx.hypot(dy)
        })
        .fold(f64::INFINITY, f64::min)
}

/// The turn at `b` of the path a → b → c, radians in [0, π] (0: straight on).
fn turn(a: Point, b: Point, c: Point) -> f64 {
    let (u, v) = ([b[0] - a[0], b[1] - a[1]], [c[0] - b[0], c[1] - b[1]]);
    let (nu, nv) = (distance(a, b), distance(b, c));
    if nu == 0.0 || nv == 0.0 {
        return 0.0;
    }
    ((u[0] * v[0] + u[1] * v[1]) / (nu * nv))
        .clamp(-1.0, 1.0)
        .acos()
}

/// One limit per waypoint, m/s (see the module doc), rounded to the millimetre per second.
pub fn speed_limits(
    scene: &Scene,
    waypoints: &[Point],
    ignore: &[usize],
    model: SpeedModel,
) -> Vec<f64> {
    let n = waypoints.len();
    (0..n)
        .map(|i| {
            if i == 0 || i + 1 == n {
                return 0.0;
            }
            let theta = turn(waypoints[i - 1], waypoints[i], waypoints[i + 1]);
            let s = if theta >= std::f64::consts::FRAC_PI_2 {
                1.0
            } else {
                theta.sin()
            };
            // Straight on (s = 0) carries nothing across the next segment: the cap, said
            // outright rather than left to √0 / 0 = NaN, which `min` would happen to turn into
            // the cap too.
            if s == 0.0 {
                return SPEED_CAP;
            }
            let slack = (clearance(scene, waypoints[i], ignore) - scene.robot.radius).max(0.0);
            let v = (2.0 * model.decel * slack).sqrt() / s;
            (v.min(SPEED_CAP) * 1000.0).floor() / 1000.0
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene() -> Scene {
        Scene::from_json(
            r#"{"arena": {"min": [0, 0], "max": [10, 10]}, "robot": {"start": [1, 1], "radius": 0.25},
                "safety_margin": 0.15,
                "objects": [{"id": "w", "label": "wall", "min": [4, 0], "max": [4.2, 5], "passable": 0},
                            {"id": "net", "label": "net", "min": [8, 0], "max": [8.2, 5], "passable": 0.5}]}"#,
        )
        .expect("valid")
    }

    #[test]
    fn limits_fall_with_the_turn_and_rise_with_the_clearance() {
        let s = scene();
        let m = SpeedModel::default();
        // a right-angle turn 0.4 m beside the wall's end: slack 0.15, v = √(2·2·0.15) = 0.774
        let corner = [4.1, 5.4];
        let v = speed_limits(&s, &[[1.0, 5.4], corner, [4.1, 9.0]], &[], m);
        assert_eq!(v[0], 0.0);
        assert_eq!(v[2], 0.0);
        assert!((v[1] - 0.774).abs() < 1e-3, "{v:?}");
        // a gentler turn is faster, and straight on is the cap
        let gentle = speed_limits(&s, &[[1.0, 5.4], corner, [7.0, 7.0]], &[], m)[1];
        assert!(gentle > v[1]);
        let straight = speed_limits(&s, &[[1.0, 5.4], corner, [7.0, 5.4]], &[], m)[1];
        assert_eq!(straight, SPEED_CAP);
        // farther from the wall: faster
        let far = speed_limits(&s, &[[1.0, 6.4], [4.1, 6.4], [4.1, 9.0]], &[], m)[1];
        assert!(far > v[1]);
    }

    #[test]
    fn straight_on_against_a_wall_is_the_cap_and_no_limit_is_nan() {
        let s = scene();
        let m = SpeedModel::default();
        // straight on along the wall's face, closer than the robot's radius: slack 0, sin 0
        let v = speed_limits(&s, &[[4.3, 1.0], [4.3, 2.0], [4.3, 3.0]], &[], m);
        assert_eq!(v[1], SPEED_CAP, "{v:?}");
        // a sharp turn there: slack 0, so 0
        let v = speed_limits(&s, &[[4.3, 1.0], [4.3, 2.0], [6.0, 2.0]], &[], m);
        assert_eq!(v[1], 0.0, "{v:?}");
        for w in [[0.0, 0.0], [4.3, 2.0], [9.9, 9.9]] {
            let v = speed_limits(
                &s,
                &[[1.0, 1.0], w, [2.0, 2.0], [2.0, 2.0], [3.0, 1.0]],
                &[],
                m,
            );
            assert!(v.iter().all(|x| x.is_finite() && *x >= 0.0), "{v:?}");
        }
    }

    #[test]
    fn ignored_objects_do_not_limit() {
        let s = scene();
        let p = [8.1, 5.3];
        assert!((clearance(&s, p, &[]) - 0.3).abs() < 1e-9);
        assert!(clearance(&s, p, &[1]) > 3.0);
    }
}
