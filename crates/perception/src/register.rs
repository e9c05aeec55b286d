//! Frame-to-map registration: a frame's reported pose corrected by point-to-plane ICP against
//! the map before it is fused.
//!
//! Trackers drift and motion capture jitters; fusing a frame whose pose is 1° and 2 cm off smears
//! every object by 5–15 cm across a room. The map already holds the room (floor, walls, objects)
//! as Gaussians in a voxel hash, each with a normal (the direction of least spread of its
//! points), so the frame can be aligned to it: a sample of the frame's pixels is back-projected
//! with the current estimate, each point is paired with the nearest Gaussian mean among its voxel
//! and the 26 around it, and the small rotation and translation minimising the point-to-plane
//! distances is solved from the 6 × 6 normal equations; five rounds, the pairing distance
//! shrinking. The correction is kept only when it is well conditioned (enough pairs, geometry
//! that constrains all six directions), plausible (within three of the pose's stated σ,
//! [`PoseSigma`], and at most [`MAX_ROTATION_DEG`] and [`MAX_TRANSLATION`]) and clearly better
//! than the pose as given: its truncated point-to-plane residual must be at least [`MIN_GAIN`]
//! lower. Otherwise the reported pose stands, so registration never makes a good pose worse.

use crate::geometry::{cross, Camera, Pose, V3};
use crate::map::frame::FrameData;

/// What registration needs of a map: its surface Gaussians near a point. The map implements it
/// ([`crate::map::Map`]), so this module does not depend on the map's internals. It is shared
/// between the two threads that pair a round's points.
pub trait Surfaces: Sync {
    /// The voxel edge, metres.
    fn voxel(&self) -> f64;
    /// How many Gaussians the map holds.
    fn len(&self) -> usize;
    /// Whether the map holds none.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Whether `p`'s own voxel holds a surface Gaussian (one lookup).
    fn surface_in_voxel(&self, p: V3) -> bool;
    /// The mean and surface normal of the nearest surface Gaussian within `max_d` of `p`.
    fn nearest_surface(&self, p: V3, max_d: f64) -> Option<(V3, V3)>;
}

/// Largest rotation correction accepted, degrees.
pub const MAX_ROTATION_DEG: f64 = 4.0;

/// Largest translation correction accepted, metres.
pub const MAX_TRANSLATION: f64 = 0.15;

/// Least number of point pairs for a correction.
const MIN_PAIRS: usize = 300;

/// Least relative drop of the truncated residual for a correction to be kept (5 %): on exact
/// poses ICP still moves a little (voxel means, sensor noise), and such moves must not stand.
pub const MIN_GAIN: f64 = 0.05;

/// Distance at which the acceptance test truncates each point's residual, metres.
const TEST_DISTANCE: f64 = 0.05;

/// The stated uncertainty of the input poses (one σ); a correction is accepted only within
/// 3 σ (and within [`MAX_ROTATION_DEG`], [`MAX_TRANSLATION`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PoseSigma {
    /// Position σ, metres (default 0.05: a 0.15 m cap).
    pub translation: f64,
    /// Orientation σ, degrees (default 4/3: a 4° cap).
    pub rotation_deg: f64,
}

impl Default for PoseSigma {
    fn default() -> Self {
        PoseSigma {
            translation: MAX_TRANSLATION / 3.0,
            rotation_deg: MAX_ROTATION_DEG / 3.0,
        }
    }
}

impl PoseSigma {
    /// A σ from its two values, which must be positive and finite.
    pub fn new(translation: f64, rotation_deg: f64) -> Result<PoseSigma, String> {
        if !(translation.is_finite() && translation > 0.0) {
            return Err(format!(
                "the position σ must be a positive number of metres, got {translation}"
            ));
        }
        if !(rotation_deg.is_finite() && rotation_deg > 0.0) {
            return Err(format!(
                "the orientation σ must be a positive number of degrees, got {rotation_deg}"
            ));
        }
        Ok(PoseSigma {
            translation,
            rotation_deg,
        })
    }

    /// The largest correction accepted: (rotation in degrees, translation in metres).
    pub fn caps(&self) -> (f64, f64) {
        (
            (3.0 * self.rotation_deg).min(MAX_ROTATION_DEG),
            (3.0 * self.translation).min(MAX_TRANSLATION),
        )
    }
}

/// What a registration did.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Registration {
    /// Whether the correction was applied.
    pub applied: bool,
    /// Its rotation, degrees.
    pub rotation_deg: f64,
    /// Its translation, metres.
    pub translation: f64,
    /// Point pairs in the last round.
    pub pairs: usize,
    /// RMS point-to-plane distance of the last round, metres.
    pub rms: f64,
    /// Truncated residual (mean of min(r², d²) over the sampled points paired at either pose,
    /// d = 5 cm) at the pose
    /// as given, and at the corrected pose, m².
    pub residual_given: f64,
    /// See `residual_given`.
    pub residual_corrected: f64,
}

/// The unit normal of a Gaussian's covariance `[xx, xy, xz, yy, yz, zz]` (its eigenvector of
/// least eigenvalue), when its points lie on a surface (least eigenvalue under a fifth of the
/// middle one).
pub fn surface_normal(c: [f64; 6]) -> Option<V3> {
    let [a, b, d, e, f, g] = c; // [[a b d] [b e f] [d f g]]
                                // Eigenvalues of a symmetric 3 × 3 matrix (trigonometric method).
    let p1 = b * b + d * d + f * f;
    let q = (a + e + g) / 3.0;
    let p2 = (a - q).powi(2) + (e - q).powi(2) + (g - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    if p < 1e-12 {
        return None;
    }
    let bm = [
        [(a - q) / p, b / p, d / p],
        [b / p, (e - q) / p, f / p],
        [d / p, f / p, (g - q) / p],
    ];
    let det = bm[0][0] * (bm[1][1] * bm[2][2] - bm[1][2] * bm[2][1])
        - bm[0][1] * (bm[1][0] * bm[2][2] - bm[1][2] * bm[2][0])
        + bm[0][2] * (bm[1][0] * bm[2][1] - bm[1][1] * bm[2][0]);
    let r = (det / 2.0).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    let l1 = q + 2.0 * p * phi.cos();
    let l3 = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
    let l2 = 3.0 * q - l1 - l3;
    if l2 <= 0.0 || l3 > 0.2 * l2 {
        return None;
    }
    // The eigenvector of l3: the largest cross product of two rows of (C − l3 I).
    let m = [[a - l3, b, d], [b, e - l3, f], [d, f, g - l3]];
    let cands = [cross(m[0], m[1]), cross(m[0], m[2]), cross(m[1], m[2])];
    let best = cands
        .iter()
        .copied()
        .max_by(|x, y| crate::geometry::norm(*x).total_cmp(&crate::geometry::norm(*y)))?;
    let n = crate::geometry::norm(best);
    (n > 1e-12).then(|| [best[0] / n, best[1] / n, best[2] / n])
}

/// Solves the 6 × 6 system `a x = b` (Gaussian elimination with partial pivoting); `None` when
/// it is singular or badly conditioned.
fn solve6(mut a: [[f64; 6]; 6], mut b: [f64; 6]) -> Option<[f64; 6]> {
    let scale = (0..6).map(|i| a[i][i].abs()).fold(0.0, f64::max).max(1e-30);
    for col in 0..6 {
        let piv = (col..6).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[piv][col].abs() < 1e-9 * scale {
            return None;
        }
        a.swap(col, piv);
        b.swap(col, piv);
        for row in col + 1..6 {
            let f = a[row][col] / a[col][col];
            let pivot_row = a[col];
            for (v, p) in a[row].iter_mut().zip(pivot_row).skip(col) {
                *v -= f * p;
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; 6];
    for row in (0..6).rev() {
        let mut s = b[row];
        for k in row + 1..6 {
            s -= a[row][k] * x[k];
        }
        x[row] = s / a[row][row];
    }
    Some(x)
}

/// Rotation by the vector ω (axis × angle), as a matrix.
fn rotation(w: V3) -> [[f64; 3]; 3] {
    let th = crate::geometry::norm(w);
    if th < 1e-15 {
        return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    }
    let k = [w[0] / th, w[1] / th, w[2] / th];
    let (s, c) = th.sin_cos();
    let v = 1.0 - c;
    [
        [
            c + k[0] * k[0] * v,
            k[0] * k[1] * v - k[2] * s,
            k[0] * k[2] * v + k[1] * s,
        ],
        [
            k[1] * k[0] * v + k[2] * s,
            c + k[1] * k[1] * v,
            k[1] * k[2] * v - k[0] * s,
        ],
        [
            k[2] * k[0] * v - k[1] * s,
            k[2] * k[1] * v + k[0] * s,
            c + k[2] * k[2] * v,
        ],
    ]
}

fn mat_vec(m: &[[f64; 3]; 3], v: V3) -> V3 {
    [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]
}

fn mat_mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut m = [[0.0; 3]; 3];
    for (i, row) in m.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}

/// A sample of the frame's points in the camera frame: about 1 800 at 640 × 480, enough for
/// six unknowns (each costs 27 hash lookups per round).
fn sample_points(frame: &FrameData) -> Vec<V3> {
    let cam = frame.camera;
    let (w, h) = (cam.k.width as usize, cam.k.height as usize);
    let step = (w.max(h) / 80).max(1);
    let mut local: Vec<V3> = Vec::new();
    for py in (step / 2..h).step_by(step) {
        for px in (step / 2..w).step_by(step) {
            let z = frame.depth[py * w + px] as f64;
            if z > 0.0 && z.is_finite() {
                let xc = (px as f64 + 0.5 - cam.k.cx) / cam.k.fx * z;
                let yc = (py as f64 + 0.5 - cam.k.cy) / cam.k.fy * z;
                local.push([xc, yc, z]);
            }
        }
    }
    local
}

/// `f` of every point, in order: the two halves on two threads (the pairing's hash lookups are
/// most of registration's time), the results collected in order so that the sums over them are
/// those of one serial pass.
fn map_points<T: Send>(local: &[V3], f: impl Fn(V3) -> T + Sync) -> Vec<T> {
    if local.len() < 256 {
        return local.iter().map(|&l| f(l)).collect();
    }
    let (a, b) = local.split_at(local.len() / 2);
    let f = &f;
    let (mut first, second) = std::thread::scope(|sc| {
        let second = sc.spawn(|| b.iter().map(|&l| f(l)).collect::<Vec<T>>());
        let first: Vec<T> = a.iter().map(|&l| f(l)).collect();
        (
            first,
            second.join().expect("the pairing thread does not panic"),
        )
    });
    first.extend(second);
    first
}

/// One round of point-to-plane ICP at pose (`rot`, `pos`): the 6 × 6 normal equations of the
/// pairs within `max_d`, how many pairs, and their sum of squared distances.
fn icp_round(
    map: &impl Surfaces,
    local: &[V3],
    rot: &[[f64; 3]; 3],
    pos: V3,
    max_d: f64,
) -> ([[f64; 6]; 6], [f64; 6], usize, f64) {
    let paired = map_points(local, |l| {
        let c = mat_vec(rot, l);
        let p = [pos[0] + c[0], pos[1] + c[1], pos[2] + c[2]];
        let (q, n) = map.nearest_surface(p, max_d)?;
        let r = (p[0] - q[0]) * n[0] + (p[1] - q[1]) * n[1] + (p[2] - q[2]) * n[2];
        // As the serial loop had it: a pair is dropped only when farther than `max_d`.
        if r.abs() > max_d {
            None
        } else {
            Some((p, n, r))
        }
    });
    let mut ata = [[0.0f64; 6]; 6];
    let mut atb = [0.0f64; 6];
    let (mut pairs, mut sq) = (0usize, 0.0f64);
    for (p, n, r) in paired.into_iter().flatten() {
        let pn = cross(p, n);
        let j = [pn[0], pn[1], pn[2], n[0], n[1], n[2]];
        for a in 0..6 {
            for b in 0..6 {
                ata[a][b] += j[a] * j[b];
            }
            atb[a] -= j[a] * r;
        }
        pairs += 1;
        sq += r * r;
    }
    (ata, atb, pairs, sq)
}

/// A point's squared point-to-plane distance to its nearest surface within `d`, if any.
fn residual2(map: &impl Surfaces, l: V3, rot: &[[f64; 3]; 3], pos: V3, d: f64) -> Option<f64> {
    let c = mat_vec(rot, l);
    let p = [pos[0] + c[0], pos[1] + c[1], pos[2] + c[2]];
    let (q, n) = map.nearest_surface(p, d)?;
    let r = (p[0] - q[0]) * n[0] + (p[1] - q[1]) * n[1] + (p[2] - q[2]) * n[2];
    Some((r * r).min(d * d))
}

/// The mean truncated point-to-plane residuals of the points at two poses, the given `a` and
/// the corrected `b`: over the points that find a surface within `d` at either pose, each
/// one's squared distance capped at `d²` (no surface within `d` counts as `d²`). Points
/// unpaired at both poses (no surface there, or depth too noisy for one) tell neither apart.
fn truncated_residuals(
    map: &impl Surfaces,
    local: &[V3],
    a: (&[[f64; 3]; 3], V3),
    b: (&[[f64; 3]; 3], V3),
    d: f64,
) -> (f64, f64) {
    let both = map_points(local, |l| {
        (
            residual2(map, l, a.0, a.1, d),
            residual2(map, l, b.0, b.1, d),
        )
    });
    let (mut sa, mut sb, mut n) = (0.0, 0.0, 0usize);
    for (ra, rb) in both {
        if ra.is_none() && rb.is_none() {
            continue;
        }
        sa += ra.unwrap_or(d * d);
        sb += rb.unwrap_or(d * d);
        n += 1;
    }
    let n = n.max(1) as f64;
    (sa / n, sb / n)
}

/// The pose of `frame` corrected against `map` (see the module docs), and what was done.
pub fn register(map: &impl Surfaces, frame: &FrameData, sigma: PoseSigma) -> (Pose, Registration) {
    let cam = frame.camera;
    let local = sample_points(frame);
    let mut report = Registration::default();
    if local.len() < MIN_PAIRS || map.len() < 1000 {
        return (cam.pose, report);
    }
    let mut rot = cam.pose.rotation();
    let mut pos = cam.pose.position;
    let r0 = rot;
    let p0 = pos;
    // A map with no surface near this view (the first frames, a new area) cannot register it:
    // an eighth of the points, one voxel lookup each, tells. A point near a surface finds one in
    // its own voxel about half the time, so under a quarter of the needed pairs means no.
    let probe = local
        .iter()
        .step_by(8)
        .filter(|l| {
            let c = mat_vec(&rot, **l);
            map.surface_in_voxel([pos[0] + c[0], pos[1] + c[1], pos[2] + c[2]])
        })
        .count();
    if probe * 8 * 4 < MIN_PAIRS {
        return (cam.pose, report);
    }
    for max_d in [0.12, 0.08, 0.05, 0.04, 0.03] {
        let (ata, atb, pairs, sq) = icp_round(map, &local, &rot, pos, max_d);
        report.pairs = pairs;
        report.rms = if pairs > 0 {
            (sq / pairs as f64).sqrt()
        } else {
            0.0
        };
        if pairs < MIN_PAIRS {
            return (cam.pose, Registration::default());
        }
        let Some(x) = solve6(ata, atb) else {
            return (cam.pose, Registration::default());
        };
        // Apply the small motion on the world side: p' = R_d p + t_d.
        let rd = rotation([x[0], x[1], x[2]]);
        rot = mat_mul(&rd, &rot);
        let moved = mat_vec(&rd, pos);
        pos = [moved[0] + x[3], moved[1] + x[4], moved[2] + x[5]];
    }
    // The total correction.
    let r_corr = mat_mul(&rot, &transpose(&r0));
    let angle = ((r_corr[0][0] + r_corr[1][1] + r_corr[2][2] - 1.0) / 2.0)
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees();
    let dt = crate::geometry::norm(crate::geometry::sub(pos, p0));
    report.rotation_deg = angle;
    report.translation = dt;
    let (max_rotation, max_translation) = sigma.caps();
    if angle > max_rotation || dt > max_translation {
        return (cam.pose, report);
    }
    (report.residual_given, report.residual_corrected) =
        truncated_residuals(map, &local, (&r0, p0), (&rot, pos), TEST_DISTANCE);
    if report.residual_corrected > (1.0 - MIN_GAIN) * report.residual_given {
        return (cam.pose, report);
    }
    report.applied = true;
    let pose = Pose {
        position: pos,
        orientation: crate::geometry::quaternion_of(rot),
    };
    (pose, report)
}

fn transpose(m: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut t = [[0.0; 3]; 3];
    for (i, row) in m.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            t[j][i] = *v;
        }
    }
    t
}

/// The camera with `pose`.
pub fn with_pose(cam: &Camera, pose: Pose) -> Camera {
    Camera::new(cam.k, pose)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_normal_of_a_flat_spread_is_its_thin_axis() {
        // Points spread in x and y, thin in z.
        let n = surface_normal([0.01, 0.0, 0.0, 0.02, 0.0, 0.00001]).expect("planar");
        assert!(n[2].abs() > 0.999, "{n:?}");
        // A tilted plane: spread along (1, 0, 1)/√2 and y.
        let s = 0.01;
        let c = [s / 2.0, 0.0, s / 2.0, s, 0.0, s / 2.0];
        let n = surface_normal(c).expect("planar");
        assert!(
            (n[0] + n[2]).abs() < 1e-6 || (n[0] - n[2]).abs() > 1.0,
            "{n:?}"
        );
        assert!(
            surface_normal([0.01, 0.0, 0.0, 0.01, 0.0, 0.01]).is_none(),
            "a blob"
        );
    }

    #[test]
    fn small_systems_solve() {
        let mut a = [[0.0; 6]; 6];
        for (i, row) in a.iter_mut().enumerate() {
            row[i] = 2.0;
        }
        let x = solve6(a, [2.0, 4.0, 6.0, 8.0, 10.0, 12.0]).expect("regular");
        assert_eq!(x, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    }
}
