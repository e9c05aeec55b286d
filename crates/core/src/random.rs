//! Seeded generators of random scenes and decision problems, for benchmarks, sweeps and tests.
//!
//! The generator is a SplitMix64 (small, fast, and good enough for workload generation), so the
//! core needs no random-number dependency and a seed always gives the same scene on every
//! platform. Scenes follow a search-and-rescue pattern: walls across the arena with doorways,
//! some doorways held by uncertain objects (net, smoke, fire, debris), boxes scattered in the
//! rooms, and a person to reach on the far side.

use crate::policy::Problem;
use crate::scene::{Object, Rect, Robot, Scene};

/// SplitMix64: a seeded 64-bit generator.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform float in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A uniform float in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// A uniform integer in `0..n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    /// A standard normal draw (Box–Muller, one of the pair).
    pub fn gaussian(&mut self) -> f64 {
        let u1 = self.unit().max(1e-300);
        let u2 = self.unit();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

fn obj(id: String, label: &str, min: [f64; 2], max: [f64; 2], passable: f64) -> Object {
    Object {
        id,
        label: label.to_string(),
        color: None,
        min,
        max,
        height: None,
        confidence: None,
        passable,
        embedding: None,
    }
}

/// A random 12 m × 6 m search-and-rescue scene with exactly `uncertain` uncertain objects.
///
/// Two walls cross the arena, each with three doorways; doorways take uncertain objects first
/// (one free doorway per wall is kept so the goal stays reachable), the remaining uncertain
/// objects and a few certain boxes go into the rooms. The robot starts on the left; the person
/// lies on the right. Returns the scene and the person's object index.
pub fn random_scene(seed: u64, uncertain: usize, resolution: f64) -> (Scene, usize) {
    let mut rng = SplitMix64::new(seed);
    let mut objects = Vec::new();
    let placed = walls_with_doorways(&mut rng, &mut objects, uncertain);
    room_objects(&mut rng, &mut objects, placed, uncertain);
    let person = objects.len();
    objects.push(obj(
        "person".into(),
        "person",
        [10.9, 2.7],
        [11.5, 3.3],
        0.0,
    ));
    let scene = Scene {
        arena: Rect {
            min: [0.0, 0.0],
            max: [12.0, 6.0],
        },
        resolution,
        robot: Robot {
            start: [0.8, 3.0],
            radius: 0.2,
        },
        safety_margin: 0.1,
        objects,
    };
    (scene, person)
}

/// The labels of the random scenes' uncertain objects.
const UNCERTAIN_LABELS: [&str; 5] = ["net", "smoke", "fire", "debris", "curtain"];

/// The two walls of [`random_scene`] with their doorways, uncertain objects in the doorways
/// (up to `uncertain`; one doorway per wall kept free); returns the number placed.
fn walls_with_doorways(rng: &mut SplitMix64, objects: &mut Vec<Object>, uncertain: usize) -> usize {
    let labels = UNCERTAIN_LABELS;
    let mut placed = 0usize;
    let mut free_slots = Vec::new();
    for (w, x) in [(0usize, rng.range(3.5, 4.5)), (1, rng.range(7.5, 8.5))] {
        // Three doorways of 1.1 m at random heights, in three bands of the wall.
        let doors: Vec<f64> = (0..3)
            .map(|b| rng.range(0.1 + 2.0 * b as f64, 0.8 + 2.0 * b as f64))
            .collect();
        let keep_free = rng.below(3);
        let mut y = 0.0;
        for (d, &dy) in doors.iter().enumerate() {
            objects.push(obj(
                format!("wall-{w}{d}"),
                "wall",
                [x, y],
                [x + 0.2, dy],
                0.0,
            ));
            let door = Rect {
                min: [x, dy],
                max: [x + 0.2, dy + 1.1],
            };
            if d != keep_free && placed < uncertain {
                let label = labels[rng.below(labels.len())];
                objects.push(obj(
                    format!("{label}-{placed}"),
                    label,
                    [door.min[0] - 0.1, door.min[1]],
                    [door.max[0] + 0.1, door.max[1]],
                    rng.range(0.05, 0.95),
                ));
                placed += 1;
            } else {
                free_slots.push(door);
            }
            y = dy + 1.1;
        }
        objects.push(obj(
            format!("wall-{w}3"),
            "wall",
            [x, y],
            [x + 0.2, 6.0],
            0.0,
        ));
    }
    placed
}

/// The remaining uncertain objects (`placed` of `uncertain` are) and three certain boxes, in
/// the rooms of [`random_scene`], clear of the walls and the endpoints.
fn room_objects(
    rng: &mut SplitMix64,
    objects: &mut Vec<Object>,
    mut placed: usize,
    uncertain: usize,
) {
    let labels = UNCERTAIN_LABELS;
    // Remaining uncertain objects, and three certain boxes, in the rooms.
    let mut k = 0;
    while placed < uncertain || k < 3 {
        let cx = rng.range(1.5, 10.5);
        let cy = rng.range(0.6, 5.4);
        let (wx, wy) = (rng.range(0.3, 0.9), rng.range(0.3, 0.9));
        let r = Rect {
            min: [cx - wx / 2.0, cy - wy / 2.0],
            max: [cx + wx / 2.0, cy + wy / 2.0],
        };
        // Keep clear of the walls (so doorways keep their meaning) and of the endpoints.
        let near_wall = objects
            .iter()
            .filter(|o| o.label == "wall")
            .any(|o| r.max[0] > o.min[0] - 0.5 && r.min[0] < o.max[0] + 0.5);
        let near_ends = r.inflate(0.6).contains([0.8, 3.0]) || r.inflate(0.6).contains([11.2, 3.0]);
        if near_wall || near_ends {
            continue;
        }
        if placed < uncertain {
            let label = labels[rng.below(labels.len())];
            objects.push(obj(
                format!("{label}-{placed}"),
                label,
                r.min,
                r.max,
                rng.range(0.05, 0.95),
            ));
            placed += 1;
        } else {
            objects.push(obj(format!("box-{k}"), "box", r.min, r.max, 0.0));
            k += 1;
        }
    }
}

/// A random single-leg decision problem over `n` objects: `n` candidates in cost order, each
/// assuming 1–3 objects, every object used, no candidate dominated by an earlier one, and a
/// final certain route with probability ½. Priors are uniform in [0.05, 0.95].
pub fn random_problem(seed: u64, n: usize) -> Problem {
    let mut rng = SplitMix64::new(seed);
    let priors: Vec<f64> = (0..n).map(|_| rng.range(0.05, 0.95)).collect();
    let mut leg: Vec<Vec<usize>> = Vec::new();
    let mut used = vec![false; n];
    let mut attempts = 0;
    while leg.len() < n && attempts < 100 * n.max(1) {
        attempts += 1;
        let size = 1 + rng.below(3.min(n));
        let mut h: Vec<usize> = Vec::new();
        // Prefer unused objects so every object takes part.
        if let Some(u) = (0..n).find(|&i| !used[i]) {
            h.push(u);
        }
        while h.len() < size {
            let o = rng.below(n);
            if !h.contains(&o) {
                h.push(o);
            }
        }
        h.sort_unstable();
        let dominated = leg.iter().any(|e| e.iter().all(|o| h.contains(o)));
        if dominated {
            continue;
        }
        for &o in &h {
            used[o] = true;
        }
        leg.push(h);
    }
    if rng.below(2) == 0 {
        leg.push(Vec::new());
    }
    let names = (0..n).map(|i| format!("o{i}")).collect();
    Problem::new(names, priors, vec![leg]).expect("generated priors are probabilities")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scenes_are_valid_and_deterministic() {
        for seed in 0..20 {
            for n in [0, 2, 5, 10] {
                let (a, person) = random_scene(seed, n, 0.1);
                a.validate().expect("valid");
                let (b, _) = random_scene(seed, n, 0.1);
                assert_eq!(a, b);
                assert_eq!(a.objects[person].id, "person");
                let count = a
                    .objects
                    .iter()
                    .filter(|o| o.kind() == crate::ObjectKind::Uncertain)
                    .count();
                assert_eq!(count, n);
            }
        }
    }

    #[test]
    fn problems_use_every_object() {
        for seed in 0..20 {
            let p = random_problem(seed, 8);
            assert_eq!(
                p.relevant(p.initial_belief()).count_ones(),
                8,
                "seed {seed}"
            );
        }
    }
}
