//! Procedural scenes for the generated corpus: coplan scene JSON built from a seed.
//!
//! Each scene has the same zones, filled differently: a row of same-kind objects (crates, boxes,
//! barrels or pallets) across the robot's view, a second kind scattered behind it, one or two
//! vans with ladders beside them, sometimes stairs with a worker on them, a wall whose openings
//! hold doors and soft obstacles (net, curtain, smoke, tarp, paper screen, window, gate, sheet),
//! and people beyond the wall. So "left of the van", "the second crate from the right", "the
//! worker, not the one on the stairs" and "between the two ladders" all have a meaning. Ids are
//! the label for a label that occurs once, else `label-1`, `label-2`, … from west to east.

use std::collections::BTreeMap;

use coplan_core::{Object, Rect, Robot, Scene};

use super::rng::Rng;

/// A generated scene with its name and the truth about its uncertain objects.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneFile {
    /// The scene's name (what a case's `scene` field holds; the file stem when dumped).
    pub name: String,
    /// The scene, valid per `Scene::validate`.
    pub scene: Scene,
    /// For a scripted human: whether each uncertain object is really passable.
    pub truth: BTreeMap<String, bool>,
}

impl SceneFile {
    /// The scene as coplan scene JSON.
    pub fn json(&self) -> String {
        self.scene.to_json()
    }
}

/// The themes, one scene each; the name is `gen-<theme>`.
pub const THEMES: &[&str] = &["yard", "depot", "station", "block", "hall", "dock"];

const ROW_KINDS: &[&str] = &["crate", "box", "barrel", "pallet"];
const SECOND_KINDS: &[&str] = &["shelf", "cart", "stretcher", "table"];
const SOFT: &[(&str, f64)] = &[
    ("door", 0.5),
    ("net", 0.5),
    ("curtain", 0.7),
    ("smoke", 0.6),
    ("tarp", 0.6),
    ("paper screen", 0.8),
    ("window", 0.3),
    ("gate", 0.5),
    ("sheet", 0.7),
];
/// Roles of the people beyond the wall (a worker may stand elsewhere too).
pub const PEOPLE: &[&str] = &[
    "firefighter",
    "driver",
    "nurse",
    "mechanic",
    "medic",
    "guard",
    "pilot",
];
const EXTRAS: &[&str] = &["toolbox", "generator", "forklift"];
/// Colours given to objects.
pub const PALETTE: &[&str] = &[
    "red", "blue", "green", "yellow", "white", "black", "orange", "purple", "grey", "brown",
];

/// Every scene of the corpus for `seed`, in `THEMES` order.
pub fn scenes(seed: u64) -> Vec<SceneFile> {
    let root = Rng::new(seed);
    THEMES
        .iter()
        .enumerate()
        .map(|(i, theme)| {
            let mut rng = root.fork(1000 + i as u64);
            let scene = build(i, &mut rng);
            let truth = scene
                .objects
                .iter()
                .filter(|o| o.passable > 0.0 && o.passable < 1.0)
                .map(|o| (o.id.clone(), rng.chance(0.5)))
                .collect();
            SceneFile {
                name: format!("gen-{theme}"),
                scene,
                truth,
            }
        })
        .collect()
}

/// Objects being placed: label, colour, footprint, height, prior.
struct Layout {
    items: Vec<(String, Option<String>, Rect, f64, f64)>,
}

impl Layout {
    /// Whether a footprint keeps 0.6 m from everything placed (walls excepted when `walls`).
    fn free(&self, r: &Rect) -> bool {
        let g = r.inflate(0.6);
        self.items.iter().all(|(_, _, o, _, _)| {
            g.max[0] <= o.min[0]
                || o.max[0] <= g.min[0]
                || g.max[1] <= o.min[1]
                || o.max[1] <= g.min[1]
        })
    }

    fn put(&mut self, label: &str, colour: Option<&str>, r: Rect, height: f64, prior: f64) {
        self.items
            .push((label.into(), colour.map(str::to_string), r, height, prior));
    }

    /// Tries random centres in a box until the footprint is free.
    #[allow(clippy::too_many_arguments)]
    fn scatter(
        &mut self,
        rng: &mut Rng,
        label: &str,
        colour: Option<&str>,
        (x0, x1, y0, y1): (f64, f64, f64, f64),
        (w, h): (f64, f64),
        height: f64,
        prior: f64,
    ) -> Option<Rect> {
        for _ in 0..200 {
            let c = [rng.uniform(x0, x1), rng.uniform(y0, y1)];
            let r = rect(c, w, h);
            if self.free(&r) {
                self.put(label, colour, r, height, prior);
                return Some(r);
            }
        }
        None
    }
}

fn rect(c: [f64; 2], w: f64, h: f64) -> Rect {
    let r2 = |v: f64| (v * 100.0).round() / 100.0;
    Rect {
        min: [r2(c[0] - w / 2.0), r2(c[1] - h / 2.0)],
        max: [r2(c[0] + w / 2.0), r2(c[1] + h / 2.0)],
    }
}

fn build(index: usize, rng: &mut Rng) -> Scene {
    let mut l = Layout { items: Vec::new() };
    let row_kind = ROW_KINDS[index % ROW_KINDS.len()];
    let second_kind = SECOND_KINDS[(index + 1) % SECOND_KINDS.len()];
    place_row(&mut l, rng, row_kind);
    place_wall(&mut l, rng, index);
    place_vans(&mut l, rng, index % 2 == 0);
    if index % 3 != 1 {
        place_stairs(&mut l, rng);
    }
    let n2 = 2 + rng.below(2);
    for _ in 0..n2 {
        let c = *rng.pick(PALETTE);
        l.scatter(
            rng,
            second_kind,
            Some(c),
            (2.0, 22.0, 6.3, 8.0),
            (1.6, 0.6),
            1.0,
            0.0,
        );
    }
    place_people(&mut l, rng);
    let extra = EXTRAS[index % EXTRAS.len()];
    let c = *rng.pick(PALETTE);
    l.scatter(
        rng,
        extra,
        Some(c),
        (2.0, 22.0, 2.5, 10.5),
        (0.8, 0.6),
        0.6,
        0.0,
    );
    let start = [(rng.uniform(7.0, 17.0) * 10.0).round() / 10.0, 0.8];
    finish(l, start)
}

/// A row of 3–5 same-kind objects across the view, distinct colours but sometimes one repeated.
fn place_row(l: &mut Layout, rng: &mut Rng, kind: &str) {
    let n = 3 + rng.below(3);
    let mut colours: Vec<&str> = PALETTE.to_vec();
    rng.shuffle(&mut colours);
    colours.truncate(n);
    if rng.chance(0.4) {
        let (a, b) = (rng.below(n), rng.below(n));
        colours[a] = colours[b];
    }
    let span = 18.0 / n as f64;
    for (i, c) in colours.iter().enumerate() {
        let x = 3.0 + span * (i as f64 + 0.5) + rng.uniform(-0.4, 0.4);
        let y = 4.6 + rng.uniform(-0.5, 0.5);
        let (w, h) = (rng.uniform(0.5, 1.4), rng.uniform(0.5, 1.2));
        l.put(kind, Some(c), rect([x, y], w, h), 0.6, 0.0);
    }
}

/// A wall at y ≈ 11.6 from x = 2 to 22 with 3–4 openings held by doors and soft obstacles.
fn place_wall(l: &mut Layout, rng: &mut Rng, index: usize) {
    let n = if index % 2 == 1 { 4 } else { 3 + rng.below(2) };
    // Soft obstacles in rotation, so that every kind appears in some scene.
    let kinds: Vec<(&str, f64)> = SOFT.iter().copied().filter(|(l, _)| *l != "door").collect();
    let mut soft: Vec<(&str, f64)> = (0..n)
        .map(|k| kinds[(index * 3 + k) % kinds.len()])
        .collect();
    rng.shuffle(&mut soft);
    if index % 2 == 1 {
        soft[0] = ("door", 0.5);
        soft[n - 1] = ("door", 0.4);
    } else if rng.chance(0.5) {
        soft[0] = ("door", 0.5);
    }
    let y = 11.6;
    let step = 20.0 / n as f64;
    let mut x = 2.0;
    for (i, (label, prior)) in soft.iter().enumerate() {
        let gap = 2.0 + step * i as f64 + rng.uniform(0.8, step - 2.4);
        l.put(
            "wall",
            None,
            Rect {
                min: [x, y - 0.15],
                max: [gap, y + 0.15],
            },
            2.5,
            0.0,
        );
        let colour =
            (*label == "door" || *label == "tarp" || *label == "net").then(|| *rng.pick(PALETTE));
        l.put(
            label,
            colour,
            Rect {
                min: [gap, y - 0.1],
                max: [gap + 1.4, y + 0.1],
            },
            2.2,
            *prior,
        );
        x = gap + 1.4;
    }
    l.put(
        "wall",
        None,
        Rect {
            min: [x, y - 0.15],
            max: [22.0, y + 0.15],
        },
        2.5,
        0.0,
    );
}

/// One or two vans parked east–west with ladders beside them.
fn place_vans(l: &mut Layout, rng: &mut Rng, two: bool) {
    let mut colours: Vec<&str> = vec!["white", "black", "red", "silver", "blue"];
    rng.shuffle(&mut colours);
    let xs: Vec<f64> = if two {
        vec![rng.uniform(5.0, 8.0), rng.uniform(15.0, 18.5)]
    } else {
        vec![rng.uniform(9.0, 15.0)]
    };
    for (i, x) in xs.iter().enumerate() {
        let y = 9.3 + rng.uniform(-0.4, 0.4);
        l.put("van", Some(colours[i]), rect([*x, y], 4.2, 1.9), 2.2, 0.0);
        let sides: &[f64] = if two {
            if rng.chance(0.5) {
                &[-1.0]
            } else {
                &[1.0]
            }
        } else {
            &[-1.0, 1.0]
        };
        for s in sides {
            let lx = x + s * rng.uniform(2.9, 3.4);
            let r = rect([lx, y + rng.uniform(-0.3, 0.3)], 0.5, 1.6);
            if l.free(&r) {
                let c = *rng.pick(&["grey", "yellow", "silver", "orange"]);
                l.put("ladder", Some(c), r, 2.5, 0.0);
            }
        }
    }
}

/// Stairs with one worker on them and another worker elsewhere.
fn place_stairs(l: &mut Layout, rng: &mut Rng) {
    if let Some(s) = l.scatter(
        rng,
        "stairs",
        Some("grey"),
        (3.0, 21.0, 6.4, 8.4),
        (2.2, 1.4),
        1.5,
        0.0,
    ) {
        let c = s.centre();
        l.put(
            "worker",
            Some("orange"),
            rect([c[0] + 0.2, c[1]], 0.5, 0.5),
            1.8,
            0.0,
        );
        l.scatter(
            rng,
            "worker",
            Some("yellow"),
            (3.0, 21.0, 2.6, 10.4),
            (0.5, 0.5),
            1.8,
            0.0,
        );
    }
}

/// Two or three people beyond the wall, of different roles.
fn place_people(l: &mut Layout, rng: &mut Rng) {
    let mut roles: Vec<&str> = PEOPLE.to_vec();
    rng.shuffle(&mut roles);
    let n = 2 + rng.below(2);
    for role in roles.iter().take(n) {
        l.scatter(
            rng,
            role,
            None,
            (3.0, 21.0, 12.8, 15.0),
            (0.6, 0.6),
            1.8,
            0.0,
        );
    }
}

/// Names the objects (label, or label-k from west to east) and builds the scene.
fn finish(l: Layout, start: [f64; 2]) -> Scene {
    let mut count: BTreeMap<&str, usize> = BTreeMap::new();
    for (label, ..) in &l.items {
        *count.entry(label.as_str()).or_default() += 1;
    }
    let mut order: Vec<usize> = (0..l.items.len()).collect();
    order.sort_by(|&a, &b| {
        let (la, ra) = (&l.items[a].0, l.items[a].2.centre());
        let (lb, rb) = (&l.items[b].0, l.items[b].2.centre());
        la.cmp(lb)
            .then(ra[0].total_cmp(&rb[0]))
            .then(ra[1].total_cmp(&rb[1]))
    });
    let mut seen: BTreeMap<&str, usize> = BTreeMap::new();
    let mut objects = Vec::new();
    for i in order {
        let (label, colour, r, height, prior) = &l.items[i];
        let base = label.replace(' ', "-");
        let k = seen.entry(label.as_str()).or_default();
        *k += 1;
        let id = if count[label.as_str()] == 1 {
            base
        } else {
            format!("{base}-{k}")
        };
        objects.push(Object {
            id,
            label: label.clone(),
            color: colour.clone(),
            min: r.min,
            max: r.max,
            height: Some(*height),
            confidence: None,
            passable: *prior,
            embedding: None,
        });
    }
    Scene {
        arena: Rect {
            min: [0.0, 0.0],
            max: [24.0, 16.0],
        },
        resolution: 0.1,
        robot: Robot {
            start,
            radius: 0.25,
        },
        safety_margin: 0.15,
        objects,
    }
}
