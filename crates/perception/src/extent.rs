//! An object's extent from its Gaussians, robust to depth noise and outliers.
//!
//! Each Gaussian stands for the points of one voxel: its extent on an axis is mean ± √3 σ (the
//! exact range of points spread evenly), clamped to its voxel, so a face that fills part of a
//! voxel is not pulled half a voxel inwards. Then, per axis:
//!
//! 1. *statistical outlier removal*: Gaussians with fewer than two of the object's Gaussians
//!    among their 26 voxel neighbours are specks (noise, stray mask pixels) and dropped, unless
//!    the object is tiny;
//! 2. the paper's *trimming*: the extreme (1 − keep)/2 of the point weight at each end is
//!    discarded (keep = 92 %);
//! 3. *density-based extension*: trimming also cuts real surface, so each bound moves out again
//!    over voxel-thick slices whose point weight is at least half of the object's typical slice
//!    (the median over its trimmed range); a noise tail thins out within a slice or two and
//!    stops it, an evenly sampled surface does not. (Re-admitting every value up to a fixed gap,
//!    our earlier rule, also re-admitted every continuous noise tail.)

use rustc_hash::{FxHashMap, FxHashSet};

use crate::geometry::V3;

/// One Gaussian as the extent sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Its voxel.
    pub key: (i32, i32, i32),
    /// Mean.
    pub mean: V3,
    /// Lower end per axis.
    pub lo: V3,
    /// Upper end per axis.
    pub hi: V3,
    /// Points it holds.
    pub weight: f64,
}

/// Share of the typical slice weight a slice needs for a bound to extend over it.
pub const DENSITY_FRACTION: f64 = 0.5;

/// Objects with at most this many Gaussians skip the outlier removal.
const TINY: usize = 12;

/// The robust bounds of `samples` (voxel edge `voxel`, central share `keep`); `None` when no
/// sample is left.
pub fn robust_bounds(samples: &[Sample], keep: f64, voxel: f64) -> Option<(V3, V3)> {
    let kept = without_outliers(samples);
    if kept.is_empty() {
        return None;
    }
    // Point counts say how often a voxel was seen, not how much surface it holds: a face seen
    // head-on from near gathers hundreds of points per voxel, one seen from afar a few. Capping
    // each voxel's weight at the object's median count keeps the surface's share while still
    // discounting voxels only a few stray points reached.
    let cap = median(kept.iter().map(|s| s.weight).collect()).max(1.0);
    let kept: Vec<Sample> = kept
        .into_iter()
        .map(|s| Sample {
            weight: s.weight.min(cap),
            ..s
        })
        .collect();
    let total: f64 = kept.iter().map(|s| s.weight).sum();
    let cut = (1.0 - keep).max(0.0) / 2.0 * total;
    let mut lo = [0.0; 3];
    let mut hi = [0.0; 3];
    for axis in 0..3 {
        (lo[axis], hi[axis]) = axis_bounds(&kept, axis, cut, cap, voxel);
    }
    Some((lo, hi))
}

/// Statistical outlier removal: samples with fewer than two occupied neighbour voxels are
/// dropped (objects of at most [`TINY`] samples, and removals of over half, keep them all).
fn without_outliers(samples: &[Sample]) -> Vec<Sample> {
    if samples.len() > TINY {
        let keys: FxHashSet<(i32, i32, i32)> = samples.iter().map(|s| s.key).collect();
        let kept: Vec<Sample> = samples
            .iter()
            .copied()
            .filter(|s| {
                let mut n = 0;
                for dx in -1..=1 {
                    for dy in -1..=1 {
                        for dz in -1..=1 {
                            if (dx, dy, dz) != (0, 0, 0)
                                && keys.contains(&(s.key.0 + dx, s.key.1 + dy, s.key.2 + dz))
                            {
                                n += 1;
                            }
                        }
                    }
                }
                n >= 2
            })
            .collect();
        if kept.len() * 2 < samples.len() {
            samples.to_vec()
        } else {
            kept
        }
    } else {
        samples.to_vec()
    }
}

/// One axis's bounds: the trimmed ends (by point weight `cut` on each side), each extended over
/// the slices whose weight stays above [`DENSITY_FRACTION`] of the typical slice.
fn axis_bounds(kept: &[Sample], axis: usize, cut: f64, cap: f64, voxel: f64) -> (f64, f64) {
    // Trimmed bounds on the samples' ends, by point weight.
    let mut ends: Vec<(f64, f64)> = kept.iter().map(|s| (s.lo[axis], s.weight)).collect();
    ends.sort_by(|a, b| a.0.total_cmp(&b.0));
    let a0 = weighted_at(&ends, cut);
    let mut ends: Vec<(f64, f64)> = kept.iter().map(|s| (-s.hi[axis], s.weight)).collect();
    ends.sort_by(|a, b| a.0.total_cmp(&b.0));
    let b0 = -weighted_at(&ends, cut);
    let (a0, b0) = if a0 <= b0 { (a0, b0) } else { (b0, a0) };
    // Slices one voxel thick, by the voxel index along the axis.
    let mut slices: FxHashMap<i32, (f64, f64, f64)> = FxHashMap::default();
    for s in kept {
        let k = match axis {
            0 => s.key.0,
            1 => s.key.1,
            _ => s.key.2,
        };
        let e = slices
            .entry(k)
            .or_insert((0.0, f64::INFINITY, f64::NEG_INFINITY));
        e.0 += s.weight;
        // A slice extends the bound to its well-supported samples' ends only.
        if s.weight >= 0.5 * cap {
            e.1 = e.1.min(s.lo[axis]);
            e.2 = e.2.max(s.hi[axis]);
        }
    }
    let inner: Vec<f64> = slices
        .iter()
        .filter(|(&k, _)| {
            let (s0, s1) = (k as f64 * voxel, (k + 1) as f64 * voxel);
            s1 > a0 && s0 < b0
        })
        .map(|(_, v)| v.0)
        .collect();
    let typical = median(inner);
    let (mut a, mut b) = (a0, b0);
    if typical > 0.0 {
        let ka = (a0 / voxel).floor() as i32;
        let kb = (b0 / voxel).floor() as i32;
        let mut k = ka;
        loop {
            match slices.get(&k) {
                Some(&(wt, s_lo, _)) if wt >= DENSITY_FRACTION * typical => {
                    if s_lo.is_finite() {
                        a = a.min(s_lo);
                    }
                    k -= 1;
                }
                _ => break,
            }
        }
        let mut k = kb;
        loop {
            match slices.get(&k) {
                Some(&(wt, _, s_hi)) if wt >= DENSITY_FRACTION * typical => {
                    if s_hi.is_finite() {
                        b = b.max(s_hi);
                    }
                    k += 1;
                }
                _ => break,
            }
        }
    }
    (a, b)
}

/// The value at which the accumulated weight of the sorted `(value, weight)` pairs first exceeds
/// `cut`.
fn weighted_at(sorted: &[(f64, f64)], cut: f64) -> f64 {
    let mut acc = 0.0;
    for &(v, w) in sorted {
        acc += w;
        if acc > cut {
            return v;
        }
    }
    sorted.last().map_or(0.0, |x| x.0)
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let mid = v.len() / 2;
    *v.select_nth_unstable_by(mid, f64::total_cmp).1
}

/// Per axis, the bounds of the central `keep` share of the values (the extreme (1 − keep)/2 on
/// each side are discarded, the paper's outlier trimming).
pub fn trimmed_bounds(points: &[V3], keep: f64) -> (V3, V3) {
    trimmed_bounds_contiguous(points, keep, 0.0)
}

/// Like [`trimmed_bounds`], then each bound is extended again over trimmed values that continue
/// the kept cluster without a gap wider than `gap`. Trimming alone shrinks a surface whose points
/// are spread evenly (a 1.6 m long body loses 6 cm at each end at 92 %); outliers are what lies
/// beyond a gap, so re-admitting the contiguous ones removes the bias and keeps the outlier
/// rejection. `gap = 0` is plain trimming.
pub fn trimmed_bounds_contiguous(points: &[V3], keep: f64, gap: f64) -> (V3, V3) {
    let mut lo = [0.0; 3];
    let mut hi = [0.0; 3];
    let cut = ((1.0 - keep).max(0.0) / 2.0 * points.len() as f64).floor() as usize;
    for axis in 0..3 {
        let mut v: Vec<f64> = points.iter().map(|p| p[axis]).collect();
        v.sort_by(f64::total_cmp);
        let mut a = cut.min(v.len() - 1);
        let mut b = (v.len() - 1 - cut).max(a);
        if gap > 0.0 {
            while a > 0 && v[a] - v[a - 1] <= gap {
                a -= 1;
            }
            while b + 1 < v.len() && v[b + 1] - v[b] <= gap {
                b += 1;
            }
        }
        lo[axis] = v[a];
        hi[axis] = v[b];
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(x: f64, y: f64, z: f64, w: f64, voxel: f64) -> Sample {
        let key = (
            (x / voxel).floor() as i32,
            (y / voxel).floor() as i32,
            (z / voxel).floor() as i32,
        );
        Sample {
            key,
            mean: [x, y, z],
            lo: [x - voxel / 2.0, y - voxel / 2.0, z - voxel / 2.0],
            hi: [x + voxel / 2.0, y + voxel / 2.0, z + voxel / 2.0],
            weight: w,
        }
    }

    #[test]
    fn an_evenly_sampled_slab_keeps_its_full_extent_and_a_thin_tail_is_cut() {
        let v = 0.04;
        let mut s = Vec::new();
        // A 1.2 × 0.4 × 0.4 m slab of voxel centres, 30 points each.
        for i in 0..30 {
            for j in 0..10 {
                for k in 0..10 {
                    let c = |n: i32| (n as f64 + 0.5) * v;
                    s.push(sample(c(i), c(j), c(k), 30.0, v));
                }
            }
        }
        // A noise tail: sparse voxels continuing beyond x = 1.2 for 12 cm.
        for i in 30..33 {
            s.push(sample((i as f64 + 0.5) * v, 0.2, 0.2, 3.0, v));
        }
        let (lo, hi) = robust_bounds(&s, 0.92, v).expect("bounds");
        assert!((lo[0] - 0.0).abs() < 1e-9, "{lo:?}");
        assert!((hi[0] - 1.2).abs() < 1e-9, "{hi:?}");
        assert!((hi[1] - 0.4).abs() < 1e-9);
    }

    #[test]
    fn trimmed_bounds_drop_the_extremes() {
        let mut pts: Vec<V3> = (0..100).map(|i| [i as f64, 0.0, 0.0]).collect();
        pts.push([1000.0, 0.0, 0.0]);
        pts.push([-1000.0, 0.0, 0.0]);
        let (lo, hi) = trimmed_bounds(&pts, 0.92);
        // 102 points, 4 % each side = 4 dropped per side.
        assert_eq!(lo[0], 3.0);
        assert_eq!(hi[0], 96.0);
        // Contiguous points come back, the outliers beyond a gap do not.
        let (lo, hi) = trimmed_bounds_contiguous(&pts, 0.92, 1.5);
        assert_eq!((lo[0], hi[0]), (0.0, 99.0));
    }
}
