//! Mode 2's clearance from the human (`--human-clearance`, beyond the paper): the goal rule
//! checked against geometry over a grid, and the setting's validation.

use super::tests::{layout, options};
use super::*;

/// `keep_clear` over a grid of goals, robots and clearances around a human: the goal it gives
/// is never nearer the human than the clearance, a goal already that far is kept, and the
/// straight flight from the robot to it never enters the circle of that radius (when the robot
/// is outside it); a moved goal is on the circle, in the goal's direction when that is in view.
#[test]
fn mode2_goals_keep_their_clearance_from_the_human() {
    let h = [0.3, -0.2];
    let mut moved = 0;
    for gi in -6..=6 {
        for gj in -6..=6 {
            let goal = [h[0] + gi as f64 * 0.1, h[1] + gj as f64 * 0.1];
            for (ri, rj) in [(3.0, 0.0), (-1.0, 2.0), (0.0, -0.7), (0.1, 0.1), (0.0, 0.0)] {
                let r = [h[0] + ri, h[1] + rj];
                for c in [0.0, 0.2, 0.47] {
                    let g = mode2::keep_clear(goal, r, h, c);
                    let d0 = (goal[0] - h[0]).hypot(goal[1] - h[1]);
                    if d0 >= c {
                        assert_eq!(g, goal);
                        continue;
                    }
                    moved += 1;
                    let d = (g[0] - h[0]).hypot(g[1] - h[1]);
                    assert!((d - c).abs() < 1e-9, "{goal:?} -> {g:?} ({d} against {c})");
                    if (r[0] - h[0]).hypot(r[1] - h[1]) > c {
                        // The segment r -> g stays outside the open disk (sampled).
                        for k in 0..=100 {
                            let t = k as f64 / 100.0;
                            let p = [r[0] + t * (g[0] - r[0]), r[1] + t * (g[1] - r[1])];
                            let dp = (p[0] - h[0]).hypot(p[1] - h[1]);
                            assert!(dp >= c - 1e-6, "{r:?} -> {g:?} passes {dp} from the human");
                        }
                    }
                }
            }
        }
    }
    assert!(moved > 100, "{moved}");
}

/// A clearance the layout's cooperative tasks could not be done with is refused, naming both.
#[test]
fn a_human_clearance_at_the_completion_radius_is_refused() {
    for (c, ok) in [
        (0.0, true),
        (0.47, true),
        (0.5, false),
        (-0.1, false),
        (f64::NAN, false),
    ] {
        let r = PlannerCore::new(
            RosConfig::default(),
            PlannerOptions {
                human_clearance: c,
                ..options(Some(layout()), false)
            },
        );
        assert_eq!(r.is_ok(), ok, "{c}");
        if let Err(e) = r {
            assert!(e.to_string().contains("human clearance"), "{e}");
        }
    }
}
