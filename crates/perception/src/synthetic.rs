//! A synthetic RGB-D sequence for tests and benchmarks: axis-aligned objects on a floor, seen by
//! a camera circling the arena, ray-cast exactly into depth, RGB and masks, then corrupted the
//! way real sensors and segmenters are: Gaussian depth noise, masks whose boundaries bleed onto
//! the background, and (optionally) one detection with a wrong label.

use std::path::Path;

use coplan_core::random::SplitMix64;

use crate::geometry::{Camera, Intrinsics, Pose, V3};
use crate::io::{write_depth_png, write_png8};
use crate::PerceptionError;

/// An object of the synthetic world.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthObject {
    /// Its label.
    pub label: String,
    /// Its colour.
    pub colour: [u8; 3],
    /// Lower corner, metres (z = 0 on the floor).
    pub min: V3,
    /// Upper corner.
    pub max: V3,
}

/// How to render and corrupt the sequence.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthConfig {
    /// Image size.
    pub width: u32,
    /// Image size.
    pub height: u32,
    /// Focal length, pixels.
    pub focal: f64,
    /// Number of frames around the circle.
    pub frames: usize,
    /// Standard deviation of the depth noise, metres.
    pub depth_noise: f64,
    /// Mask-boundary errors per detection: boundary pixels whose neighbourhood bleeds in.
    pub boundary_errors: usize,
    /// `(frame, object, label)`: that detection gets this wrong label.
    pub wrong_label: Option<(usize, usize, String)>,
    /// Seed.
    pub seed: u64,
}

impl Default for SynthConfig {
    fn default() -> Self {
        SynthConfig {
            width: 320,
            height: 240,
            focal: 260.0,
            frames: 16,
            depth_noise: 0.005,
            boundary_errors: 6,
            wrong_label: None,
            seed: 7,
        }
    }
}

/// Boxes and a person-shaped block in a 12 m × 6 m arena.
pub fn default_objects() -> Vec<SynthObject> {
    let o = |label: &str, colour: [u8; 3], min: V3, max: V3| SynthObject {
        label: label.into(),
        colour,
        min,
        max,
    };
    vec![
        o("box", [200, 30, 30], [1.5, 1.0, 0.0], [2.3, 1.8, 0.6]),
        o("box", [30, 60, 200], [8.0, 4.0, 0.0], [9.2, 4.8, 0.8]),
        o("box", [230, 210, 40], [5.0, 1.5, 0.0], [5.6, 2.1, 0.5]),
        o("person", [240, 130, 30], [9.5, 1.0, 0.0], [10.1, 2.6, 0.35]),
    ]
}

/// The camera of frame `i` of `n`: on an ellipse around the arena, 3.5 m up, looking at the
/// centre of the floor.
pub fn camera(i: usize, n: usize, k: Intrinsics) -> Camera {
    let a = std::f64::consts::TAU * i as f64 / n as f64;
    let eye = [6.0 + 7.0 * a.cos(), 3.0 + 5.0 * a.sin(), 3.5];
    Camera::new(k, Pose::look_at(eye, [6.0, 3.0, 0.2]))
}

fn hit_box(o: V3, d: V3, b: &SynthObject) -> Option<f64> {
    let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
    for i in 0..3 {
        if d[i].abs() < 1e-12 {
            if o[i] < b.min[i] || o[i] > b.max[i] {
                return None;
            }
        } else {
            let (mut a, mut c) = ((b.min[i] - o[i]) / d[i], (b.max[i] - o[i]) / d[i]);
            if a > c {
                std::mem::swap(&mut a, &mut c);
            }
            t0 = t0.max(a);
            t1 = t1.min(c);
            if t0 > t1 {
                return None;
            }
        }
    }
    (t0 > 1e-6).then_some(t0)
}

/// Ray-casts one view: depth (metres, 0 beyond 15 m) and the object index per pixel.
pub fn cast(cam: &Camera, objects: &[SynthObject]) -> (Vec<f64>, Vec<Option<usize>>) {
    let (w, h) = (cam.k.width as usize, cam.k.height as usize);
    let mut depth = vec![0.0; w * h];
    let mut label = vec![None; w * h];
    let o = cam.pose.position;
    for py in 0..h {
        for px in 0..w {
            // The ray parameter is the camera-frame depth (the ray's z component is 1).
            let d = cam.ray(px as f64 + 0.5, py as f64 + 0.5);
            let mut best: Option<(f64, Option<usize>)> = None;
            if d[2] < -1e-9 {
                best = Some((-o[2] / d[2], None));
            }
            for (i, b) in objects.iter().enumerate() {
                if let Some(t) = hit_box(o, d, b) {
                    if best.is_none_or(|(bt, _)| t < bt) {
                        best = Some((t, Some(i)));
                    }
                }
            }
            if let Some((t, l)) = best {
                if t < 15.0 {
                    depth[py * w + px] = t;
                    label[py * w + px] = l;
                }
            }
        }
    }
    (depth, label)
}

/// Renders the sequence into `dir` in the documented frames format.
pub fn render_frames(
    dir: &Path,
    objects: &[SynthObject],
    cfg: &SynthConfig,
) -> Result<(), PerceptionError> {
    std::fs::create_dir_all(dir).map_err(|e| PerceptionError::io(dir, "cannot create", e))?;
    let k = Intrinsics {
        fx: cfg.focal,
        fy: cfg.focal,
        cx: cfg.width as f64 / 2.0,
        cy: cfg.height as f64 / 2.0,
        width: cfg.width,
        height: cfg.height,
    };
    let cam_json = serde_json::to_string_pretty(&k).expect("intrinsics serialise");
    std::fs::write(dir.join("camera.json"), cam_json)
        .map_err(|e| PerceptionError::file(dir, e.to_string()))?;
    let mut rng = SplitMix64::new(cfg.seed);
    let (w, h) = (cfg.width as usize, cfg.height as usize);
    for f in 0..cfg.frames {
        let cam = camera(f, cfg.frames, k);
        let fdir = dir.join(format!("frame_{f:04}"));
        std::fs::create_dir_all(&fdir)
            .map_err(|e| PerceptionError::io(&fdir, "cannot create", e))?;
        let pose = serde_json::to_string_pretty(&cam.pose).expect("pose serialises");
        std::fs::write(fdir.join("pose.json"), pose)
            .map_err(|e| PerceptionError::file(&fdir, e.to_string()))?;
        let (depth, label) = cast(&cam, objects);
        let mm: Vec<u16> = depth
            .iter()
            .map(|&d| {
                if d <= 0.0 {
                    0
                } else {
                    ((d + cfg.depth_noise * rng.gaussian()) * 1000.0)
                        .round()
                        .clamp(1.0, 65535.0) as u16
                }
            })
            .collect();
        write_depth_png(&fdir.join("depth.png"), cfg.width, cfg.height, &mm)?;
        let rgb: Vec<u8> = label
            .iter()
            .flat_map(|l| match l {
                Some(i) => objects[*i].colour,
                None => [110, 110, 110],
            })
            .collect();
        write_png8(&fdir.join("rgb.png"), cfg.width, cfg.height, 3, &rgb)?;
        let mut dets = Vec::new();
        for (i, obj) in objects.iter().enumerate() {
            let mut mask: Vec<bool> = label.iter().map(|l| *l == Some(i)).collect();
            if mask.iter().filter(|&&m| m).count() < 40 {
                continue;
            }
            // Boundary errors: a few boundary pixels bleed a 2-pixel blob onto the neighbours.
            let boundary: Vec<usize> = (0..w * h)
                .filter(|&k| {
                    mask[k] && {
                        let (x, y) = (k % w, k / w);
                        x == 0
                            || y == 0
                            || x == w - 1
                            || y == h - 1
                            || !mask[k - 1]
                            || !mask[k + 1]
                            || !mask[k - w]
                            || !mask[k + w]
                    }
                })
                .collect();
            for _ in 0..cfg.boundary_errors.min(boundary.len()) {
                let k = boundary[rng.below(boundary.len())];
                let (x, y) = ((k % w) as i64, (k / w) as i64);
                for dy in -2..=2i64 {
                    for dx in -2..=2i64 {
                        let (nx, ny) = (x + dx, y + dy);
                        if nx >= 0 && ny >= 0 && nx < w as i64 && ny < h as i64 {
                            mask[ny as usize * w + nx as usize] = true;
                        }
                    }
                }
            }
            let name = format!("mask_{i}.png");
            let bytes: Vec<u8> = mask.iter().map(|&m| if m { 255 } else { 0 }).collect();
            write_png8(&fdir.join(&name), cfg.width, cfg.height, 1, &bytes)?;
            let lab = match &cfg.wrong_label {
                Some((wf, wo, l)) if *wf == f && *wo == i => l.clone(),
                _ => obj.label.clone(),
            };
            dets.push(
                serde_json::json!({"label": lab, "score": 0.7 + 0.25 * rng.unit(), "mask": name}),
            );
        }
        std::fs::write(
            fdir.join("detections.json"),
            serde_json::to_string_pretty(&dets).expect("json"),
        )
        .map_err(|e| PerceptionError::file(&fdir, e.to_string()))?;
    }
    Ok(())
}
