//! The occupancy grid the search runs on, rasterised from a scene.
//!
//! Every object is grown by robot radius + safety margin, and a cell is covered by an object when
//! the cell's centre lies in the grown box (the paper handles the uncertainty of an obstacle's
//! extent "by introducing safety margins"). A cell covered by a certain obstacle is blocked; a
//! cell covered by uncertain objects carries the set of them, which the hypothesis search adds to
//! a path's hypothesis when the path enters the cell. Objects can be exempted: when the robot
//! flies to (or from) an object, that object does not block its own goal (or start).
//!
//! Because coverage is decided at cell centres, a point of a free cell is at least
//! `radius + margin − resolution·√2/2` from any obstacle; the clearance the planner guarantees is
//! that figure, and `docs/scene-format.md` says so.

use crate::error::PlanError;
use crate::hyp::Hyp;
use crate::scene::{ObjectKind, Point, Rect, Scene};

/// Default upper bound on the number of grid cells (about 340 MB of grid at the worst).
pub const DEFAULT_MAX_CELLS: u64 = 16_000_000;

/// A cell index `(ix, iy)`.
pub type Cell = (u32, u32);

const NO_BLOCKER: u32 = u32::MAX;

/// A cell's eight neighbours, as offsets: the four sides, then the four diagonals (the search's
/// moves and the reachability flood both step this way).
pub(crate) const NEIGHBOURS: [(i32, i32); 8] = [
    (1, 0),
    (-1, 0),
    (0, 1),
    (0, -1),
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
];

/// The rasterised scene.
#[derive(Debug, Clone)]
pub struct Grid {
    nx: u32,
    ny: u32,
    res: f64,
    origin: Point,
    arena: Rect,
    /// Per cell: index of the first certain obstacle covering it, or `NO_BLOCKER`.
    blocker: Vec<u32>,
    /// Per cell: the uncertain objects covering it.
    unc: Vec<Hyp>,
    /// Bit `b` of a [`Hyp`] stands for scene object `uncertain[b]`.
    uncertain: Vec<usize>,
    /// The scene's object ids, for messages.
    ids: Vec<String>,
}

impl Grid {
    /// Rasterises `scene`, treating the objects at the indices in `exempt` as free space.
    ///
    /// `max_cells` bounds the grid's size (see [`DEFAULT_MAX_CELLS`]).
    pub fn new(scene: &Scene, exempt: &[usize], max_cells: u64) -> Result<Grid, PlanError> {
        let res = scene.resolution;
        let w = scene.arena.max[0] - scene.arena.min[0];
        let h = scene.arena.max[1] - scene.arena.min[1];
        let nx = ((w / res).ceil() as u64).max(1);
        let ny = ((h / res).ceil() as u64).max(1);
        let cells = nx.saturating_mul(ny);
        if cells > max_cells || nx > u32::MAX as u64 / 2 || ny > u32::MAX as u64 / 2 {
            return Err(PlanError::GridTooLarge {
                nx,
                ny,
                cells,
                max: max_cells,
            });
        }
        let (nx, ny) = (nx as u32, ny as u32);
        let mut grid = Grid {
            nx,
            ny,
            res,
            origin: scene.arena.min,
            arena: scene.arena,
            blocker: vec![NO_BLOCKER; cells as usize],
            unc: vec![Hyp::EMPTY; cells as usize],
            uncertain: Vec::new(),
            ids: scene.objects.iter().map(|o| o.id.clone()).collect(),
        };
        let grow = scene.inflation();
        for (oi, o) in scene.objects.iter().enumerate() {
            let kind = o.kind();
            // Uncertain objects keep their bit even when exempt, so hypothesis indices are the
            // same on every leg of a mission.
            let bit = if kind == ObjectKind::Uncertain {
                grid.uncertain.push(oi);
                Some(grid.uncertain.len() - 1)
            } else {
                None
            };
            if kind == ObjectKind::Free || exempt.contains(&oi) {
                continue;
            }
            let r = o.rect().inflate(grow);
            let Some((x0, x1)) = grid.span(r.min[0], r.max[0], 0) else {
                continue;
            };
            let Some((y0, y1)) = grid.span(r.min[1], r.max[1], 1) else {
                continue;
            };
            for iy in y0..=y1 {
                for ix in x0..=x1 {
                    if !r.contains(grid.centre((ix, iy))) {
                        continue;
                    }
                    let k = grid.index((ix, iy));
                    match bit {
                        Some(b) => grid.unc[k] = grid.unc[k].union(Hyp::single(b)),
                        None => {
                            if grid.blocker[k] == NO_BLOCKER {
                                grid.blocker[k] = oi as u32;
                            }
                        }
                    }
                }
            }
        }
        Ok(grid)
    }

    /// The range of cell indices along `axis` whose centres may lie in `[lo, hi]`, widened by
    /// one cell on each side (the exact test is done on the centre afterwards).
    fn span(&self, lo: f64, hi: f64, axis: usize) -> Option<(u32, u32)> {
        let n = if axis == 0 { self.nx } else { self.ny } as i64;
        let a = ((lo - self.origin[axis]) / self.res - 0.5).floor() as i64 - 1;
        let b = ((hi - self.origin[axis]) / self.res - 0.5).ceil() as i64 + 1;
        let a = a.max(0);
        let b = b.min(n - 1);
        (a <= b).then_some((a as u32, b as u32))
    }

    /// Cells along x.
    pub fn nx(&self) -> u32 {
        self.nx
    }

    /// Cells along y.
    pub fn ny(&self) -> u32 {
        self.ny
    }

    /// Cell size, metres.
    pub fn resolution(&self) -> f64 {
        self.res
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.blocker.len()
    }

    /// Whether the grid has no cells (never true for a valid scene).
    pub fn is_empty(&self) -> bool {
        self.blocker.is_empty()
    }

    /// Flat index of a cell.
    pub fn index(&self, c: Cell) -> usize {
        c.1 as usize * self.nx as usize + c.0 as usize
    }

    /// The cell of a flat index.
    pub fn cell(&self, k: usize) -> Cell {
        ((k % self.nx as usize) as u32, (k / self.nx as usize) as u32)
    }

    /// The centre of a cell, metres.
    pub fn centre(&self, c: Cell) -> Point {
        [
            self.origin[0] + (c.0 as f64 + 0.5) * self.res,
            self.origin[1] + (c.1 as f64 + 0.5) * self.res,
        ]
    }

    /// The cell holding `p`, or `None` outside the arena. Points on the upper boundary belong
    /// to the last cell.
    pub fn cell_of(&self, p: Point) -> Option<Cell> {
        if !p[0].is_finite() || !p[1].is_finite() || !self.arena.contains(p) {
            return None;
        }
        let ix = (((p[0] - self.origin[0]) / self.res).floor() as i64).clamp(0, self.nx as i64 - 1);
        let iy = (((p[1] - self.origin[1]) / self.res).floor() as i64).clamp(0, self.ny as i64 - 1);
        Some((ix as u32, iy as u32))
    }

    /// Whether a certain obstacle covers the cell.
    pub fn blocked(&self, c: Cell) -> bool {
        self.blocker[self.index(c)] != NO_BLOCKER
    }

    /// Whether a certain obstacle covers the cell at a flat index.
    pub fn blocked_at(&self, k: usize) -> bool {
        self.blocker[k] != NO_BLOCKER
    }

    /// The scene index of the certain obstacle covering the cell, if any.
    pub fn blocker(&self, c: Cell) -> Option<usize> {
        let b = self.blocker[self.index(c)];
        (b != NO_BLOCKER).then_some(b as usize)
    }

    /// The id of scene object `i`.
    pub fn object_id(&self, i: usize) -> &str {
        &self.ids[i]
    }

    /// The arena the grid covers.
    pub fn arena(&self) -> Rect {
        self.arena
    }

    /// The uncertain objects covering the cell.
    pub fn unc(&self, c: Cell) -> Hyp {
        self.unc[self.index(c)]
    }

    /// The uncertain objects covering the cell at a flat index.
    pub fn unc_at(&self, k: usize) -> Hyp {
        self.unc[k]
    }

    /// Scene object index of each hypothesis bit.
    pub fn uncertain_objects(&self) -> &[usize] {
        &self.uncertain
    }

    /// Whether a cell is traversable when the objects in `passable` are passable.
    pub fn free_under(&self, k: usize, passable: Hyp) -> bool {
        !self.blocked_at(k) && self.unc[k].is_subset(passable)
    }

    /// The cells reachable from `p` through cells no certain obstacle covers (8-connected,
    /// no corner cutting, uncertain objects assumed passable), by flat index; `None` when `p`
    /// lies outside the arena or in a certain obstacle.
    pub fn reachable_from(&self, p: Point) -> Option<Vec<bool>> {
        self.flood(p, |k| !self.blocked_at(k))
    }

    /// [`Grid::reachable_from`] with only the uncertain objects in `passable` passable (the
    /// rest block like certain obstacles); `None` also when such an object covers `p`.
    pub fn reachable_under(&self, p: Point, passable: Hyp) -> Option<Vec<bool>> {
        self.flood(p, |k| self.free_under(k, passable))
    }

    /// The cells reachable from `p` through cells `open` lets through (8-connected, a diagonal
    /// step only where both cells beside it are open too).
    fn flood(&self, p: Point, open: impl Fn(usize) -> bool) -> Option<Vec<bool>> {
        let c = self.cell_of(p)?;
        if !open(self.index(c)) {
            return None;
        }
        let mut seen = vec![false; self.len()];
        let mut stack = vec![c];
        seen[self.index(c)] = true;
        let (nx, ny) = (self.nx as i64, self.ny as i64);
        while let Some((x, y)) = stack.pop() {
            for (dx, dy) in NEIGHBOURS {
                let (u, v) = (x as i64 + i64::from(dx), y as i64 + i64::from(dy));
                if u < 0 || v < 0 || u >= nx || v >= ny {
                    continue;
                }
                let n = (u as u32, v as u32);
                let side_blocked = dx != 0
                    && dy != 0
                    && (!open(self.index((u as u32, y))) || !open(self.index((x, v as u32))));
                let k = self.index(n);
                if !seen[k] && open(k) && !side_blocked {
                    seen[k] = true;
                    stack.push(n);
                }
            }
        }
        Some(seen)
    }

    /// Every cell the segment `a`–`b` touches, in order (a supercover: where the segment passes
    /// exactly through a cell corner, both cells beside the corner are included).
    pub fn segment_cells(&self, a: Point, b: Point) -> Vec<Cell> {
        let mut out = Vec::new();
        let (Some(ca), Some(cb)) = (self.cell_of(a), self.cell_of(b)) else {
            return out;
        };
        let (mut x, mut y) = (ca.0 as i64, ca.1 as i64);
        let (tx, ty) = (cb.0 as i64, cb.1 as i64);
        let dx = b[0] - a[0];
        let dy = b[1] - a[1];
        let step_x: i64 = if dx > 0.0 { 1 } else { -1 };
        let step_y: i64 = if dy > 0.0 { 1 } else { -1 };
        // Parametric distance to the next vertical / horizontal cell boundary.
        let next_boundary = |pos: f64, origin: f64, idx: i64, step: i64| -> f64 {
            let edge = origin + (idx + if step > 0 { 1 } else { 0 }) as f64 * self.res;
            edge - pos
        };
        let (mut t_max_x, t_delta_x) = if dx.abs() < 1e-12 {
            (f64::INFINITY, f64::INFINITY)
        } else {
            (
                next_boundary(a[0], self.origin[0], x, step_x) / dx,
                self.res / dx.abs(),
            )
        };
        let (mut t_max_y, t_delta_y) = if dy.abs() < 1e-12 {
            (f64::INFINITY, f64::INFINITY)
        } else {
            (
                next_boundary(a[1], self.origin[1], y, step_y) / dy,
                self.res / dy.abs(),
            )
        };
        out.push((x as u32, y as u32));
        let max_steps = (self.nx as i64 + self.ny as i64) * 2 + 4;
        let in_bounds =
            |x: i64, y: i64| x >= 0 && y >= 0 && x < self.nx as i64 && y < self.ny as i64;
        for _ in 0..max_steps {
            if x == tx && y == ty {
                break;
            }
            let diff = t_max_x - t_max_y;
            let corner = t_max_x.is_finite()
                && t_max_y.is_finite()
                && diff.abs() <= 1e-9 * (1.0 + t_max_x.abs());
            if corner {
                // Through a corner: include both side cells, then move diagonally.
                if in_bounds(x + step_x, y) {
                    out.push(((x + step_x) as u32, y as u32));
                }
                if in_bounds(x, y + step_y) {
                    out.push((x as u32, (y + step_y) as u32));
                }
                x += step_x;
                y += step_y;
                t_max_x += t_delta_x;
                t_max_y += t_delta_y;
            } else if diff < 0.0 {
                x += step_x;
                t_max_x += t_delta_x;
            } else {
                y += step_y;
                t_max_y += t_delta_y;
            }
            if !in_bounds(x, y) {
                break;
            }
            out.push((x as u32, y as u32));
        }
        if out.last() != Some(&cb) {
            // Floating-point drift at the very end: close the walk conservatively.
            out.push(cb);
        }
        out
    }

    /// Whether the straight segment `a`–`b` stays on cells that are free and whose uncertain
    /// objects all lie in `allowed`.
    pub fn line_of_sight(&self, a: Point, b: Point, allowed: Hyp) -> bool {
        self.segment_cells(a, b)
            .into_iter()
            .all(|c| self.free_under(self.index(c), allowed))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(objects: &str) -> Scene {
        Scene::from_json(&format!(
            r#"{{"arena": {{"min": [0, 0], "max": [2, 1]}}, "resolution": 0.1,
                "robot": {{"start": [0.05, 0.05], "radius": 0.1}}, "safety_margin": 0.0,
                "objects": [{objects}]}}"#
        ))
        .expect("valid test scene")
    }

    #[test]
    fn inflation_covers_centres_only() {
        // Box [1.0,1.2]x[0.4,0.6] grown by 0.1 → [0.9,1.3]x[0.3,0.7]; centres 0.95..1.25.
        let s = scene(r#"{"id":"b","label":"box","min":[1.0,0.4],"max":[1.2,0.6],"passable":0}"#);
        let g = Grid::new(&s, &[], DEFAULT_MAX_CELLS).expect("grid");
        assert_eq!((g.nx(), g.ny()), (20, 10));
        let blocked: Vec<Cell> = (0..g.len())
            .filter(|&k| g.blocked_at(k))
            .map(|k| g.cell(k))
            .collect();
        let xs: Vec<u32> = blocked.iter().map(|c| c.0).collect();
        let ys: Vec<u32> = blocked.iter().map(|c| c.1).collect();
        assert_eq!(*xs.iter().min().expect("some"), 9);
        assert_eq!(*xs.iter().max().expect("some"), 12);
        assert_eq!(*ys.iter().min().expect("some"), 3);
        assert_eq!(*ys.iter().max().expect("some"), 6);
        assert_eq!(blocked.len(), 16);
    }

    #[test]
    fn exempt_and_uncertain_bits() {
        let s = scene(
            r#"{"id":"a","label":"box","min":[0.5,0.4],"max":[0.6,0.6],"passable":0},
               {"id":"n","label":"net","min":[1.5,0.4],"max":[1.6,0.6],"passable":0.5}"#,
        );
        let g = Grid::new(&s, &[0], DEFAULT_MAX_CELLS).expect("grid");
        assert!((0..g.len()).all(|k| !g.blocked_at(k)));
        assert_eq!(g.uncertain_objects(), &[1]);
        let c = g.cell_of([1.55, 0.5]).expect("inside");
        assert_eq!(g.unc(c), Hyp::single(0));
    }

    #[test]
    fn supercover_includes_corner_neighbours() {
        let s = scene("");
        let g = Grid::new(&s, &[], DEFAULT_MAX_CELLS).expect("grid");
        let cells = g.segment_cells([0.05, 0.05], [0.25, 0.25]);
        assert_eq!(cells.first(), Some(&(0, 0)));
        assert_eq!(cells.last(), Some(&(2, 2)));
        assert!(cells.contains(&(1, 0)) && cells.contains(&(0, 1)));
        assert!(cells.contains(&(1, 1)));
        let straight = g.segment_cells([0.05, 0.55], [1.95, 0.55]);
        assert_eq!(straight.len(), 20);
        assert!(straight.iter().all(|c| c.1 == 5));
    }

    #[test]
    fn too_large_grid_is_refused() {
        let s = scene("");
        let err = Grid::new(&s, &[], 100).expect_err("too large");
        assert!(matches!(err, PlanError::GridTooLarge { cells: 200, .. }));
    }
}
