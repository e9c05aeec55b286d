//! Camera geometry: intrinsics, poses (world from camera), back-projection and projection, and
//! the Euclidean distance transform of a mask.
//!
//! Camera frame as in OpenCV: x right, y down, z forward; depth is the z coordinate.

use serde::{Deserialize, Serialize};

/// A 3D vector.
pub type V3 = [f64; 3];

/// Pinhole intrinsics.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Intrinsics {
    /// Focal length along x, pixels.
    pub fx: f64,
    /// Focal length along y, pixels.
    pub fy: f64,
    /// Principal point x, pixels.
    pub cx: f64,
    /// Principal point y, pixels.
    pub cy: f64,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
}

/// A rigid transform world ← camera: a position and a unit quaternion `[x, y, z, w]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// Camera position in the world, metres.
    pub position: V3,
    /// Orientation as a unit quaternion `[x, y, z, w]`.
    pub orientation: [f64; 4],
}

impl Pose {
    /// Whether the quaternion is of unit length (within 1e-3).
    pub fn is_unit(&self) -> bool {
        let n: f64 = self.orientation.iter().map(|v| v * v).sum::<f64>().sqrt();
        n.is_finite() && (n - 1.0).abs() < 1e-3 && self.position.iter().all(|v| v.is_finite())
    }

    /// The rotation matrix (rows), world ← camera.
    pub fn rotation(&self) -> [[f64; 3]; 3] {
        let [x, y, z, w] = self.orientation;
        [
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y - z * w),
                2.0 * (x * z + y * w),
            ],
            [
                2.0 * (x * y + z * w),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z - x * w),
            ],
            [
                2.0 * (x * z - y * w),
                2.0 * (y * z + x * w),
                1.0 - 2.0 * (x * x + y * y),
            ],
        ]
    }

    /// A camera at `eye` looking at `target`, with world `up` (z up) kept up in the image.
    pub fn look_at(eye: V3, target: V3) -> Pose {
        let f = normalise(sub(target, eye));
        let up = [0.0, 0.0, 1.0];
        let mut right = cross(f, up);
        if norm(right) < 1e-9 {
            right = [1.0, 0.0, 0.0];
        }
        let right = normalise(right);
        let down = cross(f, right);
        // Columns: camera x = right, y = down, z = forward.
        let m = [
            [right[0], down[0], f[0]],
            [right[1], down[1], f[1]],
            [right[2], down[2], f[2]],
        ];
        Pose {
            position: eye,
            orientation: quaternion_of(m),
        }
    }
}

/// The unit quaternion `[x, y, z, w]` of a rotation matrix (rows).
pub fn quaternion_of(m: [[f64; 3]; 3]) -> [f64; 4] {
    let tr = m[0][0] + m[1][1] + m[2][2];
    let (x, y, z, w);
    if tr > 0.0 {
        let s = (tr + 1.0).sqrt() * 2.0;
        w = 0.25 * s;
        x = (m[2][1] - m[1][2]) / s;
        y = (m[0][2] - m[2][0]) / s;
        z = (m[1][0] - m[0][1]) / s;
    } else if m[0][0] > m[1][1] && m[0][0] > m[2][2] {
        let s = (1.0 + m[0][0] - m[1][1] - m[2][2]).sqrt() * 2.0;
        w = (m[2][1] - m[1][2]) / s;
        x = 0.25 * s;
        y = (m[0][1] + m[1][0]) / s;
        z = (m[0][2] + m[2][0]) / s;
    } else if m[1][1] > m[2][2] {
        let s = (1.0 + m[1][1] - m[0][0] - m[2][2]).sqrt() * 2.0;
        w = (m[0][2] - m[2][0]) / s;
        x = (m[0][1] + m[1][0]) / s;
        y = 0.25 * s;
        z = (m[1][2] + m[2][1]) / s;
    } else {
        let s = (1.0 + m[2][2] - m[0][0] - m[1][1]).sqrt() * 2.0;
        w = (m[1][0] - m[0][1]) / s;
        x = (m[0][2] + m[2][0]) / s;
        y = (m[1][2] + m[2][1]) / s;
        z = 0.25 * s;
    }
    [x, y, z, w]
}

/// a − b.
pub fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// a × b.
pub fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// ‖a‖.
pub fn norm(a: V3) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

fn normalise(a: V3) -> V3 {
    let n = norm(a);
    [a[0] / n, a[1] / n, a[2] / n]
}

/// A camera: intrinsics and pose, with the rotation cached.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Intrinsics.
    pub k: Intrinsics,
    /// Pose.
    pub pose: Pose,
    r: [[f64; 3]; 3],
}

impl Camera {
    /// A camera from intrinsics and a pose.
    pub fn new(k: Intrinsics, pose: Pose) -> Camera {
        Camera {
            k,
            pose,
            r: pose.rotation(),
        }
    }

    /// The world point seen at pixel `(u, v)` (pixel centres at +0.5) with depth `z` metres.
    pub fn back_project(&self, u: f64, v: f64, z: f64) -> V3 {
        let xc = (u - self.k.cx) / self.k.fx * z;
        let yc = (v - self.k.cy) / self.k.fy * z;
        let r = &self.r;
        let p = self.pose.position;
        [
            p[0] + r[0][0] * xc + r[0][1] * yc + r[0][2] * z,
            p[1] + r[1][0] * xc + r[1][1] * yc + r[1][2] * z,
            p[2] + r[2][0] * xc + r[2][1] * yc + r[2][2] * z,
        ]
    }

    /// The camera-to-world rotation (its columns: the camera's x, y and z axes in the world).
    pub fn rotation(&self) -> [[f64; 3]; 3] {
        self.r
    }

    /// A world point in the camera frame.
    pub fn to_camera(&self, w: V3) -> V3 {
        let d = sub(w, self.pose.position);
        let r = &self.r;
        [
            r[0][0] * d[0] + r[1][0] * d[1] + r[2][0] * d[2],
            r[0][1] * d[0] + r[1][1] * d[1] + r[2][1] * d[2],
            r[0][2] * d[0] + r[1][2] * d[1] + r[2][2] * d[2],
        ]
    }

    /// The pixel `(u, v)` and depth of a world point, if it is in front of the camera.
    pub fn project(&self, w: V3) -> Option<(f64, f64, f64)> {
        let c = self.to_camera(w);
        (c[2] > 1e-6).then(|| {
            (
                self.k.fx * c[0] / c[2] + self.k.cx,
                self.k.fy * c[1] / c[2] + self.k.cy,
                c[2],
            )
        })
    }

    /// The direction of the ray through pixel `(u, v)`, in the world (not normalised; its
    /// camera-z component is 1, so the ray parameter is the depth).
    pub fn ray(&self, u: f64, v: f64) -> V3 {
        sub(self.back_project(u, v, 1.0), self.pose.position)
    }
}

/// The exact Euclidean distance transform of a mask: per pixel, the distance (pixels) to the
/// nearest pixel outside the mask (0 outside). Felzenszwalb–Huttenlocher's separable algorithm on
/// squared distances, O(width · height).
pub fn distance_transform(mask: &[bool], width: usize, height: usize) -> Vec<f32> {
    const INF: f64 = 1e20;
    let mut f = vec![0.0f64; width * height];
    for (i, &m) in mask.iter().enumerate() {
        f[i] = if m { INF } else { 0.0 };
    }
    let n = width.max(height);
    let mut d = vec![0.0f64; n];
    let mut v = vec![0usize; n];
    let mut z = vec![0.0f64; n + 1];
    let mut line = vec![0.0f64; n];
    // Columns, then rows.
    for x in 0..width {
        for y in 0..height {
            line[y] = f[y * width + x];
        }
        edt_1d(&line[..height], &mut d[..height], &mut v, &mut z);
        for y in 0..height {
            f[y * width + x] = d[y];
        }
    }
    for y in 0..height {
        line[..width].copy_from_slice(&f[y * width..(y + 1) * width]);
        edt_1d(&line[..width], &mut d[..width], &mut v, &mut z);
        f[y * width..(y + 1) * width].copy_from_slice(&d[..width]);
    }
    // Pixels at the image border count as one pixel from the outside.
    f.iter().map(|&s| s.sqrt() as f32).collect()
}

/// A mask's distance transform kept only over the mask's bounding box grown by one pixel (0
/// everywhere else, as outside the mask): a full-image field is 1.2 MB of fresh memory per
/// detection at 640×480, read only at the mask's pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct CroppedDistance {
    width: usize,
    x0: usize,
    y0: usize,
    cw: usize,
    ch: usize,
    data: Vec<f32>,
}

impl CroppedDistance {
    /// The distance at image pixel `k` (row-major, `width` pixels a row).
    pub fn get(&self, k: usize) -> f32 {
        let (x, y) = (k % self.width, k / self.width);
        if x < self.x0 || y < self.y0 || x >= self.x0 + self.cw || y >= self.y0 + self.ch {
            return 0.0;
        }
        self.data[(y - self.y0) * self.cw + x - self.x0]
    }

    /// The full-image field, as [`distance_transform`] returns it.
    pub fn to_full(&self, height: usize) -> Vec<f32> {
        let mut out = vec![0.0f32; self.width * height];
        for y in 0..self.ch {
            let row = (y + self.y0) * self.width + self.x0;
            out[row..row + self.cw].copy_from_slice(&self.data[y * self.cw..(y + 1) * self.cw]);
        }
        out
    }
}

/// [`distance_transform`] computed only over the mask's bounding box grown by one pixel where the
/// image allows: the ring around the box is outside the mask, and any outside pixel beyond the
/// ring is at least as far from an inside pixel as the ring pixel it projects to (projection onto
/// a rectangle brings a point nearer to everything inside it), so the result is the same. Where
/// the box reaches the image border there is no ring on that side, and nothing beyond it either.
pub fn distance_transform_cropped(mask: &[bool], width: usize, height: usize) -> CroppedDistance {
    // The bounding box, row by row (no division per mask pixel).
    let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0usize, 0usize);
    for (y, row) in mask.chunks_exact(width.max(1)).take(height).enumerate() {
        if let Some(first) = row.iter().position(|&m| m) {
            let last = row.iter().rposition(|&m| m).unwrap_or(first);
            x0 = x0.min(first);
            x1 = x1.max(last);
            y0 = y0.min(y);
            y1 = y;
        }
    }
    if x0 == usize::MAX {
        return CroppedDistance {
            width,
            x0: 0,
            y0: 0,
            cw: 0,
            ch: 0,
            data: Vec::new(),
        };
    }
    let (cx0, cy0) = (x0.saturating_sub(1), y0.saturating_sub(1));
    let (cx1, cy1) = ((x1 + 1).min(width - 1), (y1 + 1).min(height - 1));
    let (cw, ch) = (cx1 - cx0 + 1, cy1 - cy0 + 1);
    let mut sub = Vec::with_capacity(cw * ch);
    for y in cy0..=cy1 {
        sub.extend_from_slice(&mask[y * width + cx0..=y * width + cx1]);
    }
    CroppedDistance {
        width,
        x0: cx0,
        y0: cy0,
        cw,
        ch,
        data: distance_transform(&sub, cw, ch),
    }
}

fn edt_1d(f: &[f64], d: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    if n == 0 {
        return;
    }
    let mut k = 0usize;
    v[0] = 0;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    for q in 1..n {
        loop {
            let p = v[k];
            let s =
                ((f[q] + (q * q) as f64) - (f[p] + (p * p) as f64)) / (2.0 * (q as f64 - p as f64));
            if s <= z[k] && k > 0 {
                k -= 1;
                continue;
            }
            if s <= z[k] {
                // k == 0: replace the first parabola.
                v[0] = q;
                z[0] = f64::NEG_INFINITY;
                z[1] = f64::INFINITY;
                break;
            }
            k += 1;
            v[k] = q;
            z[k] = s;
            z[k + 1] = f64::INFINITY;
            break;
        }
    }
    k = 0;
    for (q, out) in d.iter_mut().enumerate().take(n) {
        while z[k + 1] < q as f64 {
            k += 1;
        }
        let p = v[k];
        *out = (q as f64 - p as f64).powi(2) + f[p];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn k() -> Intrinsics {
        Intrinsics {
            fx: 100.0,
            fy: 100.0,
            cx: 50.0,
            cy: 40.0,
            width: 100,
            height: 80,
        }
    }

    #[test]
    fn back_projection_and_projection_are_inverse() {
        let cam = Camera::new(k(), Pose::look_at([1.0, -2.0, 3.0], [4.0, 2.0, 0.0]));
        for (u, v, z) in [(10.5, 20.5, 2.0), (50.0, 40.0, 5.0), (99.0, 1.0, 0.7)] {
            let w = cam.back_project(u, v, z);
            let (u2, v2, z2) = cam.project(w).expect("in front");
            assert!((u - u2).abs() < 1e-9 && (v - v2).abs() < 1e-9 && (z - z2).abs() < 1e-9);
        }
    }

    #[test]
    fn principal_ray_points_at_the_target() {
        let cam = Camera::new(k(), Pose::look_at([0.0, 0.0, 2.0], [3.0, 0.0, 2.0]));
        let w = cam.back_project(50.0, 40.0, 3.0);
        assert!((w[0] - 3.0).abs() < 1e-9 && w[1].abs() < 1e-9 && (w[2] - 2.0).abs() < 1e-9);
        // Image "down" (larger v) is world −z.
        let below = cam.back_project(50.0, 60.0, 3.0);
        assert!(below[2] < 2.0);
        assert!(cam.pose.is_unit());
    }

    #[test]
    fn cropped_distance_transform_equals_the_full_one() {
        let (w, h) = (40usize, 30usize);
        // Inside, at a corner, at the far corner, along one edge, along two opposite edges.
        for (ox, oy, bw, bh) in [
            (5usize, 4usize, 14usize, 9usize),
            (0, 0, 14, 9),
            (25, 20, 14, 9),
            (10, 0, 8, 6),
            (0, 7, 40, 5),
            (0, 0, 40, 30),
        ] {
            let mut mask = vec![false; w * h];
            for y in oy..(oy + bh).min(h) {
                for x in ox..(ox + bw).min(w) {
                    if (x * 5 + y * 3) % 7 != 0 {
                        mask[y * w + x] = true;
                    }
                }
            }
            let cropped = distance_transform_cropped(&mask, w, h);
            let full = distance_transform(&mask, w, h);
            assert_eq!(cropped.to_full(h), full, "box at ({ox}, {oy}) {bw}×{bh}");
            for (k, &d) in full.iter().enumerate() {
                assert_eq!(cropped.get(k), d);
            }
        }
        let empty = distance_transform_cropped(&vec![false; w * h], w, h);
        assert_eq!(empty.to_full(h), vec![0.0; w * h]);
    }

    #[test]
    fn distance_transform_matches_brute_force() {
        let (w, h) = (23usize, 17usize);
        let mut mask = vec![false; w * h];
        for y in 2..14 {
            for x in 3..20 {
                if (x * 7 + y * 3) % 11 != 0 {
                    mask[y * w + x] = true;
                }
            }
        }
        let dt = distance_transform(&mask, w, h);
        for y in 0..h {
            for x in 0..w {
                let mut best = f64::INFINITY;
                if mask[y * w + x] {
                    for yy in 0..h {
                        for xx in 0..w {
                            if !mask[yy * w + xx] {
                                let d = ((x as f64 - xx as f64).powi(2)
                                    + (y as f64 - yy as f64).powi(2))
                                .sqrt();
                                best = best.min(d);
                            }
                        }
                    }
                } else {
                    best = 0.0;
                }
                assert!(
                    (dt[y * w + x] as f64 - best).abs() < 1e-4,
                    "({x},{y}): {} vs {best}",
                    dt[y * w + x]
                );
            }
        }
    }
}
