//! Agents that move: a point mass with a speed and an acceleration limit, following a waypoint
//! path, and the planner that gives it paths around obstacles.
//!
//! Paths come from the core's hypothesis A* on a grid of the layout's obstacles (with no
//! uncertain objects it is plain A* with line-of-sight smoothing), so the simulator and the
//! mode-1 planner never disagree about what is free. Without obstacles a path is the straight
//! line.

use coplan_core::grid::{Grid, DEFAULT_MAX_CELLS};
use coplan_core::scene::distance as dist;
use coplan_core::scene::{Object, Point, Robot, Scene};
use coplan_core::search::{hypothesis_astar, DEFAULT_MAX_STATES};

use crate::layout::Layout;

/// Speed and acceleration limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Maximum speed, m/s.
    pub speed: f64,
    /// Maximum acceleration, m/s².
    pub accel: f64,
}

/// A moving agent.
#[derive(Debug, Clone)]
pub struct Agent {
    /// Position, metres.
    pub pos: Point,
    /// Velocity, m/s.
    pub vel: Point,
    /// Its limits.
    pub limits: Limits,
    /// Distance travelled so far, metres.
    pub distance: f64,
    path: Vec<Point>,
    next: usize,
}

/// Distance at which an intermediate waypoint counts as reached.
const WAYPOINT_TOLERANCE: f64 = 0.15;

impl Agent {
    /// An agent at rest at `pos`.
    pub fn new(pos: Point, limits: Limits) -> Self {
        Agent {
            pos,
            vel: [0.0, 0.0],
            limits,
            distance: 0.0,
            path: Vec::new(),
            next: 0,
        }
    }

    /// Follows `path` from now on (its first point is normally the current position).
    pub fn set_path(&mut self, path: Vec<Point>) {
        self.next = usize::from(path.len() > 1);
        self.path = path;
    }

    /// Stops following any path (brakes to a halt).
    pub fn clear_path(&mut self) {
        self.path.clear();
        self.next = 0;
    }

    /// The speed, m/s.
    pub fn speed(&self) -> f64 {
        (self.vel[0].powi(2) + self.vel[1].powi(2)).sqrt()
    }

    /// Distance left along the path, metres.
    pub fn remaining(&self) -> f64 {
        if self.next >= self.path.len() {
            return 0.0;
        }
        let mut d = dist(self.pos, self.path[self.next]);
        for w in self.path[self.next..].windows(2) {
            d += dist(w[0], w[1]);
        }
        d
    }

    /// Advances `dt` seconds; the commanded heading is turned by `heading_noise` radians.
    pub fn step(&mut self, dt: f64, heading_noise: f64) {
        while self.next + 1 < self.path.len()
            && dist(self.pos, self.path[self.next]) < WAYPOINT_TOLERANCE
        {
            self.next += 1;
        }
        let desired = if self.next < self.path.len() {
            let w = self.path[self.next];
            let d = dist(self.pos, w);
            if d < 1e-9 {
                [0.0, 0.0]
            } else {
                // Slow down to stop at the end of the path.
                let rem = self.remaining();
                let speed = self
                    .limits
                    .speed
                    .min((2.0 * self.limits.accel * rem).sqrt());
                let (s, c) = heading_noise.sin_cos();
                let (ux, uy) = ((w[0] - self.pos[0]) / d, (w[1] - self.pos[1]) / d);
                [speed * (c * ux - s * uy), speed * (s * ux + c * uy)]
            }
        } else {
            [0.0, 0.0]
        };
        let mut dv = [desired[0] - self.vel[0], desired[1] - self.vel[1]];
        let n = (dv[0].powi(2) + dv[1].powi(2)).sqrt();
        let max_dv = self.limits.accel * dt;
        if n > max_dv {
            dv = [dv[0] * max_dv / n, dv[1] * max_dv / n];
        }
        self.vel = [self.vel[0] + dv[0], self.vel[1] + dv[1]];
        let step = [self.vel[0] * dt, self.vel[1] * dt];
        self.pos = [self.pos[0] + step[0], self.pos[1] + step[1]];
        self.distance += (step[0].powi(2) + step[1].powi(2)).sqrt();
    }
}

/// Plans paths on a layout's obstacles.
#[derive(Debug, Clone)]
pub struct Planner {
    grid: Option<Grid>,
}

impl Planner {
    /// A planner for `layout` (no grid at all when the layout has no obstacles).
    pub fn new(layout: &Layout) -> Result<Planner, coplan_core::PlanError> {
        if layout.obstacles.is_empty() {
            return Ok(Planner { grid: None });
        }
        let scene = Scene {
            arena: layout.arena,
            resolution: layout.resolution,
            robot: Robot {
                start: layout.robot_start,
                radius: layout.agent_radius,
            },
            safety_margin: 0.0,
            objects: layout
                .obstacles
                .iter()
                .enumerate()
                .map(|(i, o)| Object {
                    id: o.id.clone().unwrap_or_else(|| format!("obstacle-{i}")),
                    label: "obstacle".into(),
                    color: None,
                    min: o.min,
                    max: o.max,
                    height: None,
                    confidence: None,
                    passable: 0.0,
                    embedding: None,
                })
                .collect(),
        };
        Ok(Planner {
            grid: Some(Grid::new(&scene, &[], DEFAULT_MAX_CELLS)?),
        })
    }

    /// A path from `from` to `to`, or `None` when none exists. A start that drifted into an
    /// obstacle's margin is first led to the nearest free cell.
    pub fn path(&self, from: Point, to: Point) -> Option<Vec<Point>> {
        let Some(grid) = &self.grid else {
            return Some(vec![from, to]);
        };
        match hypothesis_astar(grid, from, to, DEFAULT_MAX_STATES) {
            Ok(set) => set.candidates.first().map(|c| c.waypoints.clone()),
            Err(coplan_core::PlanError::InsideObstacle { which: "start", .. }) => {
                let escape = nearest_free(grid, from)?;
                let set = hypothesis_astar(grid, escape, to, DEFAULT_MAX_STATES).ok()?;
                let mut path = vec![from];
                path.extend(set.candidates.first()?.waypoints.iter().copied());
                Some(path)
            }
            Err(_) => None,
        }
    }

    /// Shortest-path length between two points (for the expected-remaining-distance metric).
    pub fn distance(&self, from: Point, to: Point) -> f64 {
        match self.path(from, to) {
            Some(p) => p.windows(2).map(|w| dist(w[0], w[1])).sum(),
            None => f64::INFINITY,
        }
    }
}

/// Path distances to the tasks for the look-ahead coordinator: per task, a Dijkstra field over
/// the planner's grid (8-connected, octile steps; straight lines where the layout has no
/// obstacles), so a distance from anywhere is one lookup, and the task-to-task distances of
/// the planner's smoothed paths.
#[derive(Debug)]
pub struct PathDistances {
    grid: Option<Grid>,
    /// Per task, the distance of every cell to it, metres.
    fields: Vec<Vec<f64>>,
    /// Task-to-task path lengths.
    between: Vec<Vec<f64>>,
    tasks: Vec<Point>,
}

impl PathDistances {
    /// The fields of `tasks` on `planner`'s grid.
    pub fn new(planner: &Planner, tasks: &[Point]) -> PathDistances {
        let between = tasks
            .iter()
            .map(|&a| tasks.iter().map(|&b| planner.distance(a, b)).collect())
            .collect();
        let fields = match &planner.grid {
            None => Vec::new(),
            Some(g) => tasks.iter().map(|&t| field(g, t)).collect(),
        };
        PathDistances {
            grid: planner.grid.clone(),
            fields,
            between,
            tasks: tasks.to_vec(),
        }
    }
}

/// Dijkstra from the cell of `goal` over free cells, octile steps (a diagonal needs both side
/// cells free, as in the planner); unreachable cells are infinite.
fn field(g: &Grid, goal: Point) -> Vec<f64> {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    let (nx, ny) = (g.nx() as i64, g.ny() as i64);
    let mut d = vec![u64::MAX; g.len()];
    let mut heap = BinaryHeap::new();
    if let Some(c) = g.cell_of(goal) {
        let k = g.index(c);
        d[k] = 0;
        heap.push(Reverse((0u64, k)));
    }
    const S: u64 = 1_000;
    const D: u64 = 1_414;
    while let Some(Reverse((dk, k))) = heap.pop() {
        if dk > d[k] {
            continue;
        }
        let (x, y) = g.cell(k);
        for (dx, dy, step) in [
            (1, 0, S),
            (-1, 0, S),
            (0, 1, S),
            (0, -1, S),
            (1, 1, D),
            (1, -1, D),
            (-1, 1, D),
            (-1, -1, D),
        ] {
            let (ax, ay) = (x as i64 + dx, y as i64 + dy);
            if ax < 0 || ay < 0 || ax >= nx || ay >= ny {
                continue;
            }
            let n = (ax as u32, ay as u32);
            if g.blocked(n) {
                continue;
            }
            if dx != 0 && dy != 0 && (g.blocked((ax as u32, y)) || g.blocked((x, ay as u32))) {
                continue;
            }
            let nk = g.index(n);
            let nd = dk + step;
            if nd < d[nk] {
                d[nk] = nd;
                heap.push(Reverse((nd, nk)));
            }
        }
    }
    let res = g.resolution();
    d.into_iter()
        .map(|v| {
            if v == u64::MAX {
                f64::INFINITY
            } else {
                v as f64 / S as f64 * res
            }
        })
        .collect()
}

impl coplan_core::lookahead::Distances for PathDistances {
    fn to_task(&self, from: Point, i: usize) -> f64 {
        match &self.grid {
            None => dist(from, self.tasks[i]),
            Some(g) => match g.cell_of(from) {
                Some(c) => {
                    let v = self.fields[i][g.index(c)];
                    if v.is_finite() {
                        v
                    } else {
                        // Drifted into an obstacle's margin: measure from the task itself.
                        dist(from, self.tasks[i]) * 1.5
                    }
                }
                None => dist(from, self.tasks[i]) * 1.5,
            },
        }
    }

    fn between(&self, i: usize, j: usize) -> f64 {
        self.between[i][j]
    }
}

fn nearest_free(grid: &Grid, p: Point) -> Option<Point> {
    let c = grid.cell_of(p)?;
    for r in 1..=10i64 {
        let mut best: Option<(f64, Point)> = None;
        for dy in -r..=r {
            for dx in -r..=r {
                if dx.abs() != r && dy.abs() != r {
                    continue;
                }
                let (x, y) = (c.0 as i64 + dx, c.1 as i64 + dy);
                if x < 0 || y < 0 || x >= grid.nx() as i64 || y >= grid.ny() as i64 {
                    continue;
                }
                let cell = (x as u32, y as u32);
                if grid.blocked(cell) {
                    continue;
                }
                let q = grid.centre(cell);
                let d = dist(p, q);
                if best.is_none_or(|(b, _)| d < b) {
                    best = Some((d, q));
                }
            }
        }
        if let Some((_, q)) = best {
            return Some(q);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agent_reaches_and_stops_at_goal() {
        let mut a = Agent::new(
            [0.0, 0.0],
            Limits {
                speed: 1.0,
                accel: 1.0,
            },
        );
        a.set_path(vec![[0.0, 0.0], [5.0, 0.0]]);
        for _ in 0..1000 {
            a.step(0.01, 0.0);
        }
        assert!(dist(a.pos, [5.0, 0.0]) < 0.05, "{:?}", a.pos);
        assert!(a.speed() < 0.05);
        assert!(a.distance > 4.9 && a.distance < 5.2);
    }

    #[test]
    fn speed_and_acceleration_are_limited() {
        let lim = Limits {
            speed: 0.8,
            accel: 0.5,
        };
        let mut a = Agent::new([0.0, 0.0], lim);
        a.set_path(vec![[0.0, 0.0], [10.0, 0.0]]);
        let mut prev = a.vel;
        for _ in 0..500 {
            a.step(0.01, 0.0);
            assert!(a.speed() <= lim.speed + 1e-9);
            let dv = ((a.vel[0] - prev[0]).powi(2) + (a.vel[1] - prev[1]).powi(2)).sqrt();
            assert!(dv <= lim.accel * 0.01 + 1e-9);
            prev = a.vel;
        }
    }
}
