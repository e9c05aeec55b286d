//! The floor plane of one frame, fitted to its depth (RANSAC, then least squares on the inliers),
//! instead of a fixed height cut.
//!
//! A fixed cut (z < 2 cm) fails as soon as the pose or the depth is off: 1° of tilt moves the
//! floor 8 cm at 5 m, and 1 cm of noise spreads it over 4 cm. Fitting the plane per frame, in the
//! world frame the frame's own pose gives, follows both: points within the gate of *that* plane
//! are floor. The gate is the larger of the configured one and 2.5 σ of the fit's residuals (σ
//! estimated robustly, from their median absolute deviation), so noisier depth widens it.

use coplan_core::random::SplitMix64;
use serde::Serialize;

use crate::geometry::{cross, norm, V3};
use crate::map::frame::FrameRef;

/// A plane n·p + d = 0 with n the unit normal pointing up.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Plane {
    /// Unit normal, z > 0.
    pub n: V3,
    /// Offset.
    pub d: f64,
    /// Points nearer than this to the plane (or below it) are floor, metres.
    pub gate: f64,
    /// Robust standard deviation of the inliers' distances, metres.
    pub sigma: f64,
    /// Inliers of the final fit.
    pub inliers: usize,
}

impl Plane {
    /// Signed height of `p` above the plane.
    pub fn height(&self, p: V3) -> f64 {
        self.n[0] * p[0] + self.n[1] * p[1] + self.n[2] * p[2] + self.d
    }
}

/// Most tilt of the floor normal from the world's up, degrees.
const MAX_TILT_DEG: f64 = 20.0;

/// Points higher than this (world z, from the frame's pose) are not floor candidates, metres.
const MAX_HEIGHT: f64 = 0.5;

/// RANSAC's inlier distance, metres.
const RANSAC_INLIER: f64 = 0.05;

/// Fits the floor of `frame`; `min_gate` is the least gate. `None` when too few points lie low
/// enough, or no plane near level holds enough of them.
pub fn fit(frame: &FrameRef, min_gate: f64) -> Option<Plane> {
    let cam = &frame.camera;
    let (w, h) = (cam.k.width as usize, cam.k.height as usize);
    let step = (w.max(h) / 100).max(1);
    let mut pts: Vec<V3> = Vec::new();
    for py in (0..h).step_by(step) {
        for px in (0..w).step_by(step) {
            let z = frame.depth[py * w + px];
            if z <= 0.0 || !z.is_finite() {
                continue;
            }
            let p = cam.back_project(px as f64 + 0.5, py as f64 + 0.5, z as f64);
            if p[2] < MAX_HEIGHT {
                pts.push(p);
            }
        }
    }
    if pts.len() < 50 {
        return None;
    }
    let cos_tilt = MAX_TILT_DEG.to_radians().cos();
    let mut rng = SplitMix64::new(0x000f_100f);
    let mut best: Option<(usize, V3, f64)> = None;
    for _ in 0..150 {
        let (a, b, c) = (
            pts[rng.below(pts.len())],
            pts[rng.below(pts.len())],
            pts[rng.below(pts.len())],
        );
        let mut n = cross(
            [b[0] - a[0], b[1] - a[1], b[2] - a[2]],
            [c[0] - a[0], c[1] - a[1], c[2] - a[2]],
        );
        let len = norm(n);
        if len < 1e-9 {
            continue;
        }
        n = [n[0] / len, n[1] / len, n[2] / len];
        if n[2] < 0.0 {
            n = [-n[0], -n[1], -n[2]];
        }
        if n[2] < cos_tilt {
            continue;
        }
        let d = -(n[0] * a[0] + n[1] * a[1] + n[2] * a[2]);
        let count = pts
            .iter()
            .filter(|p| (n[0] * p[0] + n[1] * p[1] + n[2] * p[2] + d).abs() < RANSAC_INLIER)
            .count();
        if best.is_none_or(|(bc, _, _)| count > bc) {
            best = Some((count, n, d));
        }
    }
    let (count, n, d) = best?;
    if count < 50 || count * 10 < pts.len() {
        return None;
    }
    // Least squares z = αx + βy + γ on the inliers (the plane is near level).
    let inl: Vec<V3> = pts
        .iter()
        .copied()
        .filter(|p| (n[0] * p[0] + n[1] * p[1] + n[2] * p[2] + d).abs() < RANSAC_INLIER)
        .collect();
    let (n, d) = least_squares(&inl).unwrap_or((n, d));
    let mut res: Vec<f64> = inl
        .iter()
        .map(|p| (n[0] * p[0] + n[1] * p[1] + n[2] * p[2] + d).abs())
        .collect();
    let mid = res.len() / 2;
    res.select_nth_unstable_by(mid, f64::total_cmp);
    let sigma = 1.4826 * res[mid];
    Some(Plane {
        n,
        d,
        gate: min_gate.max(2.5 * sigma),
        sigma,
        inliers: inl.len(),
    })
}

/// The plane z = αx + βy + γ fitting `pts` in least squares, as a unit normal and offset.
fn least_squares(pts: &[V3]) -> Option<(V3, f64)> {
    let n = pts.len() as f64;
    let (mut sx, mut sy, mut sz, mut sxx, mut sxy, mut syy, mut sxz, mut syz) =
        (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for p in pts {
        sx += p[0];
        sy += p[1];
        sz += p[2];
        sxx += p[0] * p[0];
        sxy += p[0] * p[1];
        syy += p[1] * p[1];
        sxz += p[0] * p[2];
        syz += p[1] * p[2];
    }
    // Normal equations [sxx sxy sx; sxy syy sy; sx sy n] [α β γ]ᵀ = [sxz syz sz]ᵀ (Cramer).
    let m = [[sxx, sxy, sx], [sxy, syy, sy], [sx, sy, n]];
    let r = [sxz, syz, sz];
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d0 = det(m);
    if d0.abs() < 1e-12 {
        return None;
    }
    let col = |c: usize| {
        let mut mm = m;
        for (row, &v) in mm.iter_mut().zip(&r) {
            row[c] = v;
        }
        det(mm) / d0
    };
    let (a, b, g) = (col(0), col(1), col(2));
    // z − αx − βy − γ = 0  →  normal (−α, −β, 1).
    let len = (a * a + b * b + 1.0).sqrt();
    Some(([-a / len, -b / len, 1.0 / len], -g / len))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn least_squares_recovers_a_tilted_plane() {
        let pts: Vec<V3> = (0..100)
            .map(|i| {
                let (x, y) = ((i % 10) as f64, (i / 10) as f64);
                [x, y, 0.01 * x - 0.02 * y + 0.05]
            })
            .collect();
        let (n, d) = least_squares(&pts).expect("fits");
        for p in &pts {
            assert!((n[0] * p[0] + n[1] * p[1] + n[2] * p[2] + d).abs() < 1e-9);
        }
        assert!(n[2] > 0.99);
    }
}
