//! Rendering the map into a camera: every Gaussian splatted as a disk with a z-buffer, giving
//! per pixel the depth and the front Gaussian (hence the object). Association validates
//! detections against this view, label fusion is gated by it, and negative evidence compares it
//! with the measured depth.
//!
//! The renderer reads only [`Splat`]s (mean and isotropic σ, 16 bytes each), kept up to date by
//! the map on every merge, so a frame's render streams far less memory than the Gaussians' sums.

use crate::geometry::{Camera, V3};
use crate::paged::Paged;

/// `x.floor()` in single precision for pixel coordinates, without the libm call the baseline
/// x86-64 target makes for `floor` (no SSE4.1 rounding instruction): a tenth of the splatting
/// time (|x| beyond 2³¹ saturates, which the caller clamps to the image anyway).
#[inline]
fn floor32(x: f32) -> f32 {
    let t = x as i32 as f32;
    if t > x {
        t - 1.0
    } else {
        t
    }
}

/// `x.ceil()`, as [`floor32`].
#[inline]
fn ceil32(x: f32) -> f32 {
    let t = x as i32 as f32;
    if t < x {
        t + 1.0
    } else {
        t
    }
}

/// `x.ceil()` as an integer, with [`ceil32`]'s value wherever the result can land inside the
/// image (|x| < 2²⁴, where an f32 holds every integer; beyond, both are far outside it, and
/// the caller's clamp to the splat's box, within 0 ..= width − 1, treats them alike). NaN gives
/// 0, as [`ceil32`] does; beyond ±2³¹ it saturates rather than wrapping.
#[inline]
fn ceil_i32(x: f32) -> i32 {
    let t = x as i32;
    t.saturating_add(((t as f32) < x) as i32)
}

/// `x.floor()` as an integer, as [`ceil_i32`] is to [`floor32`].
#[inline]
fn floor_i32(x: f32) -> i32 {
    let t = x as i32;
    t.saturating_sub(((t as f32) > x) as i32)
}

/// A Gaussian as the renderer draws it: its mean and an isotropic σ (from the trace of its
/// covariance, clamped to a quarter voxel .. one voxel); σ = 0 for a Gaussian of fewer than two
/// points, which is not drawn.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Splat {
    mean: [f32; 3],
    sigma: f32,
}

impl Splat {
    /// The splat of a Gaussian of `n` points with sums `sum` and sums of products `sq`
    /// (`[xx, xy, xz, yy, yz, zz]`).
    pub fn of(n: u32, sum: V3, sq: &[f64; 6], voxel: f64) -> Splat {
        if n < 2 {
            return Splat::default();
        }
        let inv = 1.0 / n as f64;
        let m = [sum[0] * inv, sum[1] * inv, sum[2] * inv];
        // Only the trace of the covariance is needed for an isotropic splat.
        let trace = (sq[0] + sq[3] + sq[5]) * inv - (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
        let sigma = (trace.max(0.0) / 3.0).sqrt().clamp(voxel / 4.0, voxel);
        Splat {
            mean: [m[0] as f32, m[1] as f32, m[2] as f32],
            sigma: sigma as f32,
        }
    }
}

/// A rendered view: per pixel the depth (0 for nothing) and the front Gaussian's index.
#[derive(Debug, Clone, PartialEq)]
pub struct Render {
    /// Width.
    pub width: usize,
    /// Height.
    pub height: usize,
    /// Per pixel, row-major: the depth in metres (0: empty) and the front Gaussian
    /// (`u32::MAX`: none), side by side as the splatting writes them.
    pub pixels: Vec<(f32, u32)>,
    /// Per pixel, the front Gaussian's object ([`super::NO_OBJECT`]: none), filled in by the
    /// map that rendered it (empty until then).
    pub objects: Vec<u32>,
}

impl Render {
    /// The rendered depth at pixel `k`, metres (0: empty).
    #[inline]
    pub fn depth(&self, k: usize) -> f32 {
        self.pixels[k].0
    }

    /// The front Gaussian at pixel `k` (`u32::MAX`: none).
    #[inline]
    pub fn gaussian(&self, k: usize) -> u32 {
        self.pixels[k].1
    }
}

/// A splatting z-buffer: per pixel, depth and front Gaussian.
pub type ZBuffer = Vec<(f32, u32)>;

/// Renders `splats` into `camera` using the given buffers (their contents are overwritten):
/// the render holds the first, the second is handed back for reuse.
pub fn render_into(
    splats: &Paged<Splat>,
    camera: &Camera,
    (mut first, mut second): (ZBuffer, ZBuffer),
) -> (Render, ZBuffer) {
    let (w, h) = (camera.k.width as usize, camera.k.height as usize);
    // Two halves of the Gaussians splat on two threads into their own buffers; the merge
    // keeps the nearer depth and, on a tie, the lower index, exactly as one serial pass.
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(2);
    if threads < 2 || splats.len() < 20_000 {
        splat(splats, camera, 0, splats.len(), &mut first);
    } else {
        let mid = splats.len() / 2;
        std::thread::scope(|sc| {
            let lower = sc.spawn(|| splat(splats, camera, mid, splats.len(), &mut second));
            splat(splats, camera, 0, mid, &mut first);
            lower.join().expect("the splatting thread does not panic");
        });
        // Empty pixels are +∞ in both: nearer wins, a tie keeps the first half's.
        for (a, b) in first.iter_mut().zip(&second) {
            if b.0 < a.0 {
                *a = *b;
            }
        }
    }
    for px in &mut first {
        if px.0 == f32::INFINITY {
            px.0 = 0.0;
        }
    }
    (
        Render {
            width: w,
            height: h,
            pixels: first,
            objects: Vec::new(),
        },
        second,
    )
}

/// Splats Gaussians `from..to` into `zbuf` (resized to the image; +∞ depth where empty).
pub fn splat(splats: &Paged<Splat>, camera: &Camera, from: usize, to: usize, zbuf: &mut ZBuffer) {
    let (w, h) = (camera.k.width as usize, camera.k.height as usize);
    // Depth and Gaussian side by side: a splat's row touches one cache line, not two.
    // Empty pixels hold +∞ while splatting, so the depth test is one comparison the compiler
    // turns into a conditional move (overlapping splats make the branch unpredictable).
    zbuf.clear();
    zbuf.resize(w * h, (f32::INFINITY, u32::MAX));
    // Single precision throughout: the splats are f32 already, a pixel position is needed to
    // a hundredth of a pixel at most, and f32 division and square root are the cheaper ones.
    let (wf, hf) = (w as f32 - 1.0, h as f32 - 1.0);
    let k = &camera.k;
    let (fx, fy, cx, cy) = (k.fx as f32, k.fy as f32, k.cx as f32, k.cy as f32);
    let f = fx.max(fy);
    // World to camera: the rows are the camera's axes (the columns of its rotation).
    let cr = camera.rotation();
    let rot = [0, 1, 2].map(|i| [cr[0][i] as f32, cr[1][i] as f32, cr[2][i] as f32]);
    let origin = camera.pose.position.map(|x| x as f32);
    for (gi, sp) in splats.range(from, to) {
        if sp.sigma == 0.0 {
            continue;
        }
        let d = [
            sp.mean[0] - origin[0],
            sp.mean[1] - origin[1],
            sp.mean[2] - origin[2],
        ];
        let dot = |r: [f32; 3]| r[0] * d[0] + r[1] * d[1] + r[2] * d[2];
        let z = dot(rot[2]);
        if z <= 1e-6 {
            continue;
        }
        let iz = 1.0 / z;
        let (u, v) = (fx * dot(rot[0]) * iz + cx, fy * dot(rot[1]) * iz + cy);
        let r = (1.5 * sp.sigma * f * iz).max(0.5);
        let (x0, x1) = (floor32(u - r).max(0.0), ceil32(u + r).min(wf));
        let (y0, y1) = (floor32(v - r).max(0.0), ceil32(v + r).min(hf));
        if x0 > x1 || y0 > y1 {
            continue;
        }
        let r2 = r * r + 0.5;
        let id = gi as u32;
        let (xa, xb) = (x0 as i32, x1 as i32);
        for py in y0 as usize..=y1 as usize {
            // The disk's span on this row: the pixels whose centre is within it, solved
            // for directly rather than tested one by one. In integers once the square root
            // is taken: a float's rounding to a pixel and the clamps to the box cost a third
            // of the row's instructions when done in floats and converted to an index.
            let dy = py as u32 as f32 + 0.5 - v;
            let rest = r2 - dy * dy;
            if rest < 0.0 {
                continue;
            }
            let s = rest.sqrt();
            let a = ceil_i32(u - 0.5 - s).max(xa);
            let b = floor_i32(u - 0.5 + s).min(xb);
            if a > b {
                continue;
            }
            let row = py * w;
            for px in &mut zbuf[row + a as usize..=row + b as usize] {
                let nearer = z < px.0;
                px.0 = if nearer { z } else { px.0 };
                px.1 = if nearer { id } else { px.1 };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Intrinsics, Pose};

    /// The serial splatting as d31f2f33 had it (spans in floats), kept as the reference the
    /// renderer must match bit for bit.
    fn old_splat(splats: &Paged<Splat>, camera: &Camera) -> ZBuffer {
        let (w, h) = (camera.k.width as usize, camera.k.height as usize);
        let mut zbuf = vec![(f32::INFINITY, u32::MAX); w * h];
        let (wf, hf) = (w as f32 - 1.0, h as f32 - 1.0);
        let k = &camera.k;
        let (fx, fy, cx, cy) = (k.fx as f32, k.fy as f32, k.cx as f32, k.cy as f32);
        let f = fx.max(fy);
        let cr = camera.rotation();
        let rot = [0, 1, 2].map(|i| [cr[0][i] as f32, cr[1][i] as f32, cr[2][i] as f32]);
        let origin = camera.pose.position.map(|x| x as f32);
        for (gi, sp) in splats.range(0, splats.len()) {
            if sp.sigma == 0.0 {
                continue;
            }
            let d = [0, 1, 2].map(|i| sp.mean[i] - origin[i]);
            let dot = |r: [f32; 3]| r[0] * d[0] + r[1] * d[1] + r[2] * d[2];
            let z = dot(rot[2]);
            if z <= 1e-6 {
                continue;
            }
            let iz = 1.0 / z;
            let (u, v) = (fx * dot(rot[0]) * iz + cx, fy * dot(rot[1]) * iz + cy);
            let r = (1.5 * sp.sigma * f * iz).max(0.5);
            let (x0, x1) = (floor32(u - r).max(0.0), ceil32(u + r).min(wf));
            let (y0, y1) = (floor32(v - r).max(0.0), ceil32(v + r).min(hf));
            if x0 > x1 || y0 > y1 {
                continue;
            }
            let r2 = r * r + 0.5;
            for py in y0 as usize..=y1 as usize {
                let dy = py as f32 + 0.5 - v;
                let rest = r2 - dy * dy;
                if rest < 0.0 {
                    continue;
                }
                let s = rest.sqrt();
                let a = ceil32(u - 0.5 - s).max(x0);
                let b = floor32(u - 0.5 + s).min(x1);
                if a > b {
                    continue;
                }
                for px in &mut zbuf[py * w + a as usize..=py * w + b as usize] {
                    if z < px.0 {
                        *px = (z, gi as u32);
                    }
                }
            }
        }
        for px in zbuf.iter_mut() {
            if px.0 == f32::INFINITY {
                px.0 = 0.0;
            }
        }
        zbuf
    }

    /// Random splats around and behind a 640×470 camera (some near enough to cover a large
    /// part of the image, some off it or straddling its edges, some σ = 0) and a lattice
    /// repeated in the second half with larger disks (equal depths across the two threads'
    /// halves, where only index order decides) render exactly as the old serial pass did.
    #[test]
    fn the_render_matches_the_old_serial_splatting() {
        let k = Intrinsics {
            fx: 520.0,
            fy: 520.0,
            cx: 320.0,
            cy: 240.0,
            width: 640,
            height: 470,
        };
        let camera = Camera::new(k, Pose::look_at([0.0, 0.0, 1.2], [3.0, 0.5, 0.3]));
        let mut rng = coplan_core::random::SplitMix64::new(11);
        let mut splats = Paged::new();
        for i in 0..90_000 {
            let sp = if i % 3 == 0 {
                let j = (i % 45_000) / 3;
                let (a, b) = (j % 150, j / 150);
                Splat {
                    mean: [0.5 + 0.04 * a as f32, -3.0 + 0.04 * b as f32, 0.2],
                    sigma: if i < 45_000 { 0.01 } else { 0.02 },
                }
            } else {
                let mean = [0, 1, 2].map(|_| rng.range(-2.0, 6.0) as f32);
                let sigma = if i % 17 == 0 {
                    0.0
                } else {
                    rng.range(0.01, 0.04) as f32
                };
                Splat { mean, sigma }
            };
            splats.push(sp);
        }
        let want = old_splat(&splats, &camera);
        assert!(want.iter().filter(|p| p.1 != u32::MAX).count() > 100_000);
        let got = render_into(&splats, &camera, (Vec::new(), Vec::new())).0;
        let differ = |got: &[(f32, u32)]| {
            got.iter()
                .zip(&want)
                .filter(|(a, b)| a.0.to_bits() != b.0.to_bits() || a.1 != b.1)
                .count()
        };
        assert_eq!(differ(&got.pixels), 0, "pixels differing from the old pass");
    }

    /// The integer roundings agree with the float ones wherever a pixel can be, and clamp
    /// alike beyond.
    #[test]
    fn integer_roundings_match_the_float_ones() {
        let mut rng = coplan_core::random::SplitMix64::new(5);
        let mut xs: Vec<f32> = (0..100_000)
            .map(|_| rng.range(-2000.0, 2000.0) as f32)
            .collect();
        xs.extend([
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            639.0,
            639.5,
            f32::NAN,
            3e9,
            -3e9,
            1e20,
        ]);
        xs.extend([
            16_777_217.0,
            -16_777_217.0,
            f32::INFINITY,
            f32::NEG_INFINITY,
        ]);
        for x in xs {
            for (i, f) in [(ceil_i32(x), ceil32(x)), (floor_i32(x), floor32(x))] {
                let clamp_f = f.clamp(0.0, 639.0);
                let clamp_i = i.clamp(0, 639);
                assert_eq!(clamp_i as f32, clamp_f, "{x}");
                if x.abs() < 16_777_216.0 {
                    assert_eq!(i as f32, f, "{x}");
                }
            }
        }
    }
}
