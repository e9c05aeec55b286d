//! The hypothesis-augmented A* against per-assignment Dijkstra, on random small scenes.
//!
//! For every truth assignment S of the uncertain objects, the cheapest candidate whose
//! hypothesis holds under S must cost exactly what a plain Dijkstra with the objects of S
//! passable (and the rest blocked) finds, and "no candidate" must mean "no path".

use coplan_core::grid::{Grid, DEFAULT_MAX_CELLS};
use coplan_core::search::{dijkstra_under, hypothesis_astar, DEFAULT_MAX_STATES};
use coplan_core::{Hyp, Scene};
use proptest::prelude::*;

#[derive(Debug, Clone)]
struct Case {
    scene: Scene,
    goal: [f64; 2],
}

fn object_json(id: &str, x: f64, y: f64, w: f64, h: f64, p: f64) -> String {
    format!(
        r#"{{"id":"{id}","label":"thing","min":[{x},{y}],"max":[{},{}],"passable":{p}}}"#,
        x + w,
        y + h
    )
}

fn case_strategy() -> impl Strategy<Value = Case> {
    let rect = (0.0..3.0f64, 0.0..2.0f64, 0.05..1.2f64, 0.05..1.2f64);
    (
        prop::collection::vec(rect.clone(), 0..4),
        prop::collection::vec((rect, 0.05..0.95f64), 1..6),
        (0.0..0.5f64, 0.0..2.0f64),
        (2.5..3.0f64, 0.0..2.0f64),
        0.0..0.15f64,
    )
        .prop_map(|(certain, uncertain, start, goal, radius)| {
            let mut objs = Vec::new();
            for (i, (x, y, w, h)) in certain.iter().enumerate() {
                objs.push(object_json(&format!("c{i}"), *x, *y, *w, *h, 0.0));
            }
            for (i, ((x, y, w, h), p)) in uncertain.iter().enumerate() {
                objs.push(object_json(&format!("u{i}"), *x, *y, *w, *h, *p));
            }
            let text = format!(
                r#"{{"arena":{{"min":[0,0],"max":[3,2]}},"resolution":0.1,
                   "robot":{{"start":[{},{}],"radius":{radius}}},"objects":[{}]}}"#,
                start.0,
                start.1,
                objs.join(",")
            );
            Case {
                scene: Scene::from_json(&text).expect("generated scenes are valid"),
                goal: [goal.0, goal.1],
            }
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 160, ..ProptestConfig::default() })]

    #[test]
    fn candidates_match_dijkstra_for_every_assignment(case in case_strategy()) {
        let grid = Grid::new(&case.scene, &[], DEFAULT_MAX_CELLS).expect("grid");
        let start = case.scene.robot.start;
        let (Some(sc), Some(gc)) = (grid.cell_of(start), grid.cell_of(case.goal)) else {
            return Ok(());
        };
        if grid.blocked(sc) || grid.blocked(gc) {
            // Refused with an error; checked by unit tests.
            prop_assert!(hypothesis_astar(&grid, start, case.goal, DEFAULT_MAX_STATES).is_err());
            return Ok(());
        }
        let set = hypothesis_astar(&grid, start, case.goal, DEFAULT_MAX_STATES).expect("search");
        let n = grid.uncertain_objects().len();

        // Sorted by cost and Pareto-minimal.
        for w in set.candidates.windows(2) {
            prop_assert!(w[0].cost_units <= w[1].cost_units);
        }
        for (i, a) in set.candidates.iter().enumerate() {
            for (j, b) in set.candidates.iter().enumerate() {
                if i != j {
                    prop_assert!(!(a.hyp.is_subset(b.hyp) && a.cost_units <= b.cost_units),
                        "candidate {j} is dominated by {i}");
                }
            }
        }

        for s in 0u128..(1u128 << n) {
            let truth = Hyp(s);
            let t = set.candidates.iter().find(|c| c.hyp.is_subset(truth));
            let d = dijkstra_under(&grid, sc, gc, truth);
            prop_assert_eq!(t.map(|c| c.cost_units), d, "assignment {:?}", truth);
        }

        // Paths stay on cells free under their hypothesis; so does the smoothed polyline.
        let start_unc = grid.unc(sc);
        for c in &set.candidates {
            for (k, &cell) in c.cells.iter().enumerate() {
                prop_assert!(!grid.blocked(cell));
                if k > 0 {
                    prop_assert!(grid.unc(cell).is_subset(c.hyp));
                }
            }
            for w in c.waypoints.windows(2) {
                prop_assert!(grid.line_of_sight(w[0], w[1], c.hyp.union(start_unc)));
            }
            // Clearance: every point of the polyline keeps radius + margin − half a cell diagonal
            // from every certain obstacle and every uncertain one the path does not assume.
            let clearance = case.scene.inflation() - grid.resolution() * std::f64::consts::FRAC_1_SQRT_2;
            for w in c.waypoints.windows(2) {
                let steps = 40;
                for t in 0..=steps {
                    let f = t as f64 / steps as f64;
                    let q = [w[0][0] + f * (w[1][0] - w[0][0]), w[0][1] + f * (w[1][1] - w[0][1])];
                    for (oi, o) in case.scene.objects.iter().enumerate() {
                        let bit = grid.uncertain_objects().iter().position(|&u| u == oi);
                        let assumed = bit.is_some_and(|b| c.hyp.union(start_unc).contains(b));
                        if assumed || o.passable >= 1.0 {
                            continue;
                        }
                        let dx = (o.min[0] - q[0]).max(q[0] - o.max[0]).max(0.0);
                        let dy = (o.min[1] - q[1]).max(q[1] - o.max[1]).max(0.0);
                        let d = (dx * dx + dy * dy).sqrt();
                        prop_assert!(d >= clearance - 1e-9, "point {:?} is {} from {}", q, d, o.id);
                    }
                }
            }
            // Waypoints start and end at the exact points, not cell centres: allow that offset.
            prop_assert!(c.length <= c.cost + grid.resolution() * 1.4143, "smoothing never lengthens");
        }
    }
}
