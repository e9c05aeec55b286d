//! Floor observed free, and the rule that merging never swallows it (issue 33, item 4).
//!
//! Every depth point the floor cut classifies as floor says that the floor there was seen, so no
//! object standing on it covers that spot: such points are counted per floor cell (the voxel's
//! footprint). Two same-label pieces of the map (a wall each side of a doorway, the two walls of
//! a T-junction) must not become one object when the box of their union would cover cells seen
//! free that neither piece's points stand on (the floor under a table is seen, and the table
//! stands there), nor when an observed gap the robot could pass through (wider than
//! 2 × (robot radius + safety margin)) separates them: the planner would lose the way through.

use rustc_hash::{FxHashMap, FxHashSet};

/// Floor points per floor cell (voxel column), as observed by every fused frame.
#[derive(Debug, Clone, Default)]
pub struct FreeFloor {
    cells: FxHashMap<(i32, i32), u32>,
}

/// A footprint box: `(min, max)` in x and y, metres.
pub type Footprint = ([f64; 2], [f64; 2]);

/// Why two pieces may not merge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Refusal {
    /// An observed gap between the pieces (metres) wider than the robot needs.
    Gap(f64),
    /// Cells seen free that the union would cover outside both pieces.
    Free(usize),
}

/// A floor cell needs this many floor points to count as seen free (one stray point is noise).
pub const MIN_FLOOR_POINTS: u32 = 3;

/// Cells seen free under the union (occupied by neither piece) that forbid a merge: 8 cells of
/// 4 cm are 0.013 m², far below the floor a junction's box covers, above what stray floor
/// points leave.
pub const MIN_FREE_CELLS: usize = 8;

/// Cells an object's points occupy around their own (each way): depth noise puts floor points
/// a few centimetres behind a surface's foot (σ(z) is 5 cm at 5 m on a stereo sensor).
pub const OCCUPIED_GROW: i32 = 2;

impl FreeFloor {
    /// Counts `n` floor points in the cell `(ix, iy)`.
    pub fn record(&mut self, cell: (i32, i32), n: u32) {
        *self.cells.entry(cell).or_default() += n;
    }

    /// Whether the cell was seen free.
    pub fn is_free(&self, cell: (i32, i32)) -> bool {
        self.cells
            .get(&cell)
            .is_some_and(|&n| n >= MIN_FLOOR_POINTS)
    }

    /// The cells (edge `cell`) seen free inside the union of the boxes `a` and `b` that neither
    /// piece occupies (`occupied`: the cells under either piece's Gaussians, grown by a cell).
    pub fn swallowed(
        &self,
        a: Footprint,
        b: Footprint,
        occupied: &FxHashSet<(i32, i32)>,
        cell: f64,
    ) -> usize {
        let lo = [a.0[0].min(b.0[0]), a.0[1].min(b.0[1])];
        let hi = [a.1[0].max(b.1[0]), a.1[1].max(b.1[1])];
        let (i0, i1) = ((lo[0] / cell).floor() as i32, (hi[0] / cell).ceil() as i32);
        let (j0, j1) = ((lo[1] / cell).floor() as i32, (hi[1] / cell).ceil() as i32);
        let mut n = 0;
        for i in i0..i1 {
            for j in j0..j1 {
                let p = [(i as f64 + 0.5) * cell, (j as f64 + 0.5) * cell];
                let inside = (0..2).all(|k| p[k] >= lo[k] && p[k] <= hi[k]);
                if inside && !occupied.contains(&(i, j)) && self.is_free((i, j)) {
                    n += 1;
                }
            }
        }
        n
    }

    /// The cells seen free in the strip `depth` metres deep beside `f`'s side `side` (0 below,
    /// 1 above) on `axis` (0 = x, 1 = y), as long as `f` on the other axis.
    pub fn beside(&self, f: Footprint, axis: usize, side: usize, depth: f64, cell: f64) -> usize {
        let other = 1 - axis;
        let (a0, a1) = if side == 0 {
            (f.0[axis] - depth, f.0[axis])
        } else {
            (f.1[axis], f.1[axis] + depth)
        };
        let range = |x0: f64, x1: f64| (x0 / cell).floor() as i32..(x1 / cell).ceil() as i32;
        let mut n = 0;
        for i in range(a0, a1) {
            for j in range(f.0[other], f.1[other]) {
                let c = if axis == 0 { (i, j) } else { (j, i) };
                n += usize::from(self.is_free(c));
            }
        }
        n
    }

    /// Whether pieces with the boxes `a` and `b` may become one object: not across a gap wider
    /// than `max_gap`, and not over floor seen free that neither occupies (`occupied`, cells of
    /// edge `cell`; see [`FreeFloor::swallowed`]).
    pub fn may_merge(
        &self,
        (a, b): (Footprint, Footprint),
        occupied: &FxHashSet<(i32, i32)>,
        cell: f64,
        max_gap: f64,
    ) -> Result<(), Refusal> {
        let g = gap(a, b);
        if g > max_gap {
            return Err(Refusal::Gap(g));
        }
        match self.swallowed(a, b, occupied, cell) {
            n if n >= MIN_FREE_CELLS => Err(Refusal::Free(n)),
            _ => Ok(()),
        }
    }
}

/// The floor cells under `points` (cells of edge `cell`), grown by [`OCCUPIED_GROW`] cells each
/// way.
pub fn occupied(points: impl IntoIterator<Item = [f64; 3]>, cell: f64) -> FxHashSet<(i32, i32)> {
    let mut out = FxHashSet::default();
    let g = OCCUPIED_GROW;
    for p in points {
        let (i, j) = ((p[0] / cell).floor() as i32, (p[1] / cell).floor() as i32);
        for di in -g..=g {
            for dj in -g..=g {
                out.insert((i + di, j + dj));
            }
        }
    }
    out
}

/// The distance between two footprints (0 when they touch or overlap).
pub fn gap(a: Footprint, b: Footprint) -> f64 {
    let d = |i: usize| (b.0[i] - a.1[i]).max(a.0[i] - b.1[i]).max(0.0);
    d(0).hypot(d(1))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A floor seen everywhere in a 4 × 2 m room except under `blocked` footprints.
    fn floor_seen_around(blocked: &[Footprint]) -> FreeFloor {
        let mut f = FreeFloor::default();
        for i in 0..100 {
            for j in 0..50 {
                let p = [(i as f64 + 0.5) * 0.04, (j as f64 + 0.5) * 0.04];
                let under = blocked
                    .iter()
                    .any(|b| (0..2).all(|k| p[k] >= b.0[k] && p[k] <= b.1[k]));
                if !under {
                    f.record((i, j), 10);
                }
            }
        }
        f
    }

    /// The cells a straight piece's points occupy (points every 2 cm over its box).
    fn occupied_by(pieces: &[Footprint]) -> FxHashSet<(i32, i32)> {
        let mut pts = Vec::new();
        for f in pieces {
            let (nx, ny) = (
                ((f.1[0] - f.0[0]) / 0.02) as i32,
                ((f.1[1] - f.0[1]) / 0.02) as i32,
            );
            for i in 0..=nx {
                for j in 0..=ny {
                    pts.push([f.0[0] + i as f64 * 0.02, f.0[1] + j as f64 * 0.02, 1.0]);
                }
            }
        }
        occupied(pts, 0.04)
    }

    #[test]
    fn a_doorway_between_two_walls_is_never_merged_over() {
        // Two wall pieces on one line with a 0.9 m doorway between them.
        let left = ([0.0, 0.94], [1.5, 1.06]);
        let right = ([2.4, 0.94], [4.0, 1.06]);
        let f = floor_seen_around(&[left, right]);
        let occ = occupied_by(&[left, right]);
        assert!(matches!(
            f.may_merge((left, right), &occ, 0.04, 0.7),
            Err(Refusal::Gap(g)) if (g - 0.9).abs() < 1e-9
        ));
        // A narrower doorway (0.5 m): the gap rule lets it by, the floor seen in it does not.
        let right = ([2.0, 0.94], [4.0, 1.06]);
        let f = floor_seen_around(&[left, right]);
        let occ = occupied_by(&[left, right]);
        assert!(matches!(
            f.may_merge((left, right), &occ, 0.04, 0.7),
            Err(Refusal::Free(_))
        ));
    }

    #[test]
    fn a_t_junction_is_not_merged_into_an_l_shaped_box() {
        let partition = ([0.0, 0.94], [4.0, 1.06]);
        let stem = ([2.0, 1.06], [2.12, 2.0]);
        let f = floor_seen_around(&[partition, stem]);
        let occ = occupied_by(&[partition, stem]);
        assert!(matches!(
            f.may_merge((partition, stem), &occ, 0.04, 0.7),
            Err(Refusal::Free(_))
        ));
    }

    #[test]
    fn two_faces_of_one_wall_may_merge() {
        // The floor is never seen between a wall's faces.
        let near = ([0.0, 0.94], [4.0, 0.96]);
        let far = ([0.0, 1.04], [4.0, 1.06]);
        let f = floor_seen_around(&[([0.0, 0.94], [4.0, 1.06])]);
        let occ = occupied_by(&[near, far]);
        assert_eq!(f.may_merge((near, far), &occ, 0.04, 0.7), Ok(()));
    }
}
