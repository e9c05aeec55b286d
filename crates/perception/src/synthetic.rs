//! A synthetic RGB-D sequence for tests, benchmarks and trying `map build` without a camera:
//! axis-aligned objects on a floor (optionally inside a walled room), seen by a camera on a loop,
//! ray-cast exactly into depth, RGB and masks, then corrupted the way real sensors, trackers and
//! segmenters are:
//!
//! - depth: Gaussian noise with a constant σ, and missing readings (a share of pixels at 0);
//! - pose: each frame's *reported* pose off by a rotation of a fixed angle about a random axis
//!   and a translation of a fixed length in a random direction, independently per frame (the
//!   image is rendered from the true pose);
//! - masks: boundary pixels that bleed onto the neighbours, erosion or dilation by whole pixels;
//! - detections: one frame's detection relabelled, an object's label alternating between two
//!   synonyms across frames ("box" ↔ "crate"), and a false detection (a phantom mask on a
//!   patch of wall or floor).
//!
//! [`SynthConfig::default`] is the small sequence of `examples/frames`; [`SynthConfig::room`]
//! is the benchmark's: 640 × 480, fx = fy = 525, 16 poses on a loop 2 m up inside a 12 × 6 m
//! room, six boxes from 0.1 m to 1.6 m across ([`room_objects`]).

use std::path::Path;

use coplan_core::random::SplitMix64;

use crate::geometry::{cross, norm, Camera, Intrinsics, Pose, V3};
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

/// Where the camera goes: an ellipse at a fixed height, looking at a fixed point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Orbit {
    /// Centre of the ellipse (x, y), metres.
    pub centre: [f64; 2],
    /// Its radii along x and y, metres.
    pub radii: [f64; 2],
    /// Camera height, metres.
    pub height: f64,
    /// The point every frame looks at.
    pub target: V3,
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
    /// Number of frames around the orbit.
    pub frames: usize,
    /// The camera's path.
    pub orbit: Orbit,
    /// Walls around the arena `[0, x] × [0, y]` of this height, metres (`None`: open floor).
    pub walls: Option<([f64; 2], f64)>,
    /// Standard deviation of the depth noise, metres.
    pub depth_noise: f64,
    /// Share of depth pixels with no reading (0 in the PNG).
    pub missing_depth: f64,
    /// Reported-pose error per frame: rotation in degrees, translation in metres.
    pub pose_error: Option<(f64, f64)>,
    /// Mask-boundary errors per detection: boundary pixels whose neighbourhood bleeds in.
    pub boundary_errors: usize,
    /// Masks grown (positive) or shrunk (negative) by this many pixels.
    pub mask_morph: i32,
    /// `(frame, object, label)`: that detection gets this wrong label.
    pub wrong_label: Option<(usize, usize, String)>,
    /// `(object, label)`: the object is detected under this label in every odd frame.
    pub relabel: Option<(usize, String)>,
    /// `(frame, label)`: a false detection in that frame, a patch of background (wall, else
    /// floor) with this label.
    pub false_detection: Option<(usize, String)>,
    /// `(first frame, frames, label)`: a false detection fixed in the world (a detector fooled
    /// by a poster again and again): a 0.3 m-radius patch of background around the centre of the
    /// first frame's phantom patch, detected in that many consecutive frames.
    pub persistent_false: Option<(usize, usize, String)>,
    /// Depth units per metre in the PNG (1000: millimetres; 5000: TUM RGB-D).
    pub depth_scale: f64,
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
            orbit: Orbit {
                centre: [6.0, 3.0],
                radii: [7.0, 5.0],
                height: 3.5,
                target: [6.0, 3.0, 0.2],
            },
            walls: None,
            depth_noise: 0.005,
            missing_depth: 0.0,
            pose_error: None,
            boundary_errors: 6,
            mask_morph: 0,
            wrong_label: None,
            relabel: None,
            false_detection: None,
            persistent_false: None,
            depth_scale: 1000.0,
            seed: 7,
        }
    }
}

impl SynthConfig {
    /// The benchmark sequence: 640 × 480 at fx = fy = 525, 16 poses on a loop 2 m up inside a
    /// walled 12 × 6 m room looking into it, clean depth and exact masks (add corruptions by
    /// changing fields).
    pub fn room() -> SynthConfig {
        SynthConfig {
            width: 640,
            height: 480,
            focal: 525.0,
            frames: 16,
            orbit: Orbit {
                centre: [6.0, 3.0],
                radii: [4.8, 2.1],
                height: 2.0,
                target: [6.0, 3.0, 0.3],
            },
            walls: Some(([12.0, 6.0], 2.5)),
            depth_noise: 0.0,
            boundary_errors: 0,
            ..SynthConfig::default()
        }
    }

    /// The intrinsics.
    pub fn intrinsics(&self) -> Intrinsics {
        Intrinsics {
            fx: self.focal,
            fy: self.focal,
            cx: self.width as f64 / 2.0,
            cy: self.height as f64 / 2.0,
            width: self.width,
            height: self.height,
        }
    }
}

/// Boxes and a person-shaped block in a 12 m × 6 m arena (the default sequence).
pub fn default_objects() -> Vec<SynthObject> {
    vec![
        obj("box", [200, 30, 30], [1.5, 1.0, 0.0], [2.3, 1.8, 0.6]),
        obj("box", [30, 60, 200], [8.0, 4.0, 0.0], [9.2, 4.8, 0.8]),
        obj("box", [230, 210, 40], [5.0, 1.5, 0.0], [5.6, 2.1, 0.5]),
        obj("person", [240, 130, 30], [9.5, 1.0, 0.0], [10.1, 2.6, 0.35]),
    ]
}

/// The benchmark room's six labelled boxes, 0.1 m to 1.6 m across.
pub fn room_objects() -> Vec<SynthObject> {
    vec![
        obj("box", [200, 30, 30], [2.4, 1.3, 0.0], [2.5, 1.4, 0.1]),
        obj("box", [30, 60, 200], [8.3, 3.9, 0.0], [9.0, 4.6, 0.6]),
        obj("crate", [120, 80, 40], [4.2, 4.0, 0.0], [5.0, 4.6, 0.7]),
        obj("person", [240, 130, 30], [9.0, 1.2, 0.0], [9.5, 2.8, 0.35]),
        obj("table", [150, 150, 150], [5.4, 1.5, 0.0], [6.6, 2.3, 0.75]),
        obj("cabinet", [40, 160, 60], [1.3, 3.6, 0.0], [2.9, 4.3, 1.2]),
    ]
}

fn obj(label: &str, colour: [u8; 3], min: V3, max: V3) -> SynthObject {
    SynthObject {
        label: label.into(),
        colour,
        min,
        max,
    }
}

/// The true camera of frame `i` of `n` on the orbit.
pub fn orbit_camera(orbit: &Orbit, i: usize, n: usize, k: Intrinsics) -> Camera {
    let a = std::f64::consts::TAU * i as f64 / n as f64;
    let eye = [
        orbit.centre[0] + orbit.radii[0] * a.cos(),
        orbit.centre[1] + orbit.radii[1] * a.sin(),
        orbit.height,
    ];
    Camera::new(k, Pose::look_at(eye, orbit.target))
}

/// The camera of frame `i` of `n` of the default sequence: on an ellipse around the arena,
/// 3.5 m up, looking at the centre of the floor.
pub fn camera(i: usize, n: usize, k: Intrinsics) -> Camera {
    orbit_camera(&SynthConfig::default().orbit, i, n, k)
}

/// What a pixel's ray hits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hit {
    /// Nothing within range.
    Nothing,
    /// The floor.
    Floor,
    /// A wall.
    Wall,
    /// Object `i`.
    Object(usize),
}

fn hit_box(o: V3, d: V3, min: V3, max: V3) -> Option<f64> {
    let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
    for i in 0..3 {
        if d[i].abs() < 1e-12 {
            if o[i] < min[i] || o[i] > max[i] {
                return None;
            }
        } else {
            let (mut a, mut c) = ((min[i] - o[i]) / d[i], (max[i] - o[i]) / d[i]);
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
    let (depth, hits) = cast_world(cam, objects, None);
    let label = hits
        .iter()
        .map(|h| match h {
            Hit::Object(i) => Some(*i),
            _ => None,
        })
        .collect();
    (depth, label)
}

/// Ray-casts one view with optional walls: depth (metres, 0 beyond 15 m) and what each pixel
/// sees.
pub fn cast_world(
    cam: &Camera,
    objects: &[SynthObject],
    walls: Option<([f64; 2], f64)>,
) -> (Vec<f64>, Vec<Hit>) {
    let (w, h) = (cam.k.width as usize, cam.k.height as usize);
    let mut depth = vec![0.0; w * h];
    let mut hits = vec![Hit::Nothing; w * h];
    let o = cam.pose.position;
    for py in 0..h {
        for px in 0..w {
            // The ray parameter is the camera-frame depth (the ray's z component is 1).
            let d = cam.ray(px as f64 + 0.5, py as f64 + 0.5);
            let mut best: Option<(f64, Hit)> = None;
            let mut consider = |t: f64, hit: Hit| {
                if t > 1e-6 && best.is_none_or(|(bt, _)| t < bt) {
                    best = Some((t, hit));
                }
            };
            if d[2] < -1e-9 {
                consider(-o[2] / d[2], Hit::Floor);
            }
            if let Some((size, top)) = walls {
                for axis in 0..2 {
                    for wall in [0.0, size[axis]] {
                        if d[axis].abs() < 1e-12 {
                            continue;
                        }
                        let t = (wall - o[axis]) / d[axis];
                        let p = [o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]];
                        let other = 1 - axis;
                        if p[2] >= 0.0 && p[2] <= top && p[other] >= 0.0 && p[other] <= size[other]
                        {
                            consider(t, Hit::Wall);
                        }
                    }
                }
            }
            for (i, b) in objects.iter().enumerate() {
                if let Some(t) = hit_box(o, d, b.min, b.max) {
                    consider(t, Hit::Object(i));
                }
            }
            if let Some((t, hit)) = best {
                if t < 15.0 {
                    depth[py * w + px] = t;
                    hits[py * w + px] = hit;
                }
            }
        }
    }
    (depth, hits)
}

/// A random unit vector.
fn unit_vector(rng: &mut SplitMix64) -> V3 {
    loop {
        let v = [rng.gaussian(), rng.gaussian(), rng.gaussian()];
        let n = norm(v);
        if n > 1e-6 {
            return [v[0] / n, v[1] / n, v[2] / n];
        }
    }
}

/// `pose` moved by `metres` in a random direction and rotated by `degrees` about a random axis
/// (applied on the world side: world ← camera becomes error · world ← camera).
pub fn perturb(pose: Pose, degrees: f64, metres: f64, rng: &mut SplitMix64) -> Pose {
    let axis = unit_vector(rng);
    let t = unit_vector(rng);
    let half = degrees.to_radians() / 2.0;
    let e = [
        axis[0] * half.sin(),
        axis[1] * half.sin(),
        axis[2] * half.sin(),
        half.cos(),
    ];
    let q = pose.orientation;
    // Hamilton product e · q, both [x, y, z, w].
    let v1 = [e[0], e[1], e[2]];
    let v2 = [q[0], q[1], q[2]];
    let c = cross(v1, v2);
    let w = e[3] * q[3] - (v1[0] * v2[0] + v1[1] * v2[1] + v1[2] * v2[2]);
    let xyz = [
        e[3] * v2[0] + q[3] * v1[0] + c[0],
        e[3] * v2[1] + q[3] * v1[1] + c[1],
        e[3] * v2[2] + q[3] * v1[2] + c[2],
    ];
    Pose {
        position: [
            pose.position[0] + metres * t[0],
            pose.position[1] + metres * t[1],
            pose.position[2] + metres * t[2],
        ],
        orientation: [xyz[0], xyz[1], xyz[2], w],
    }
}

/// Grows (`r > 0`) or shrinks (`r < 0`) a mask by |r| pixels (square neighbourhood).
pub fn morph(mask: &[bool], w: usize, h: usize, r: i32) -> Vec<bool> {
    if r == 0 {
        return mask.to_vec();
    }
    let grow = r > 0;
    let r = r.unsigned_abs() as i64;
    let mut out = vec![false; w * h];
    for y in 0..h as i64 {
        for x in 0..w as i64 {
            let mut any = false;
            let mut all = true;
            for dy in -r..=r {
                for dx in -r..=r {
                    let (nx, ny) = (x + dx, y + dy);
                    let v = nx >= 0
                        && ny >= 0
                        && nx < w as i64
                        && ny < h as i64
                        && mask[ny as usize * w + nx as usize];
                    any |= v;
                    all &= v;
                }
            }
            out[y as usize * w + x as usize] = if grow { any } else { all };
        }
    }
    out
}

/// One synthesised frame, before it is written in some layout.
#[derive(Debug, Clone)]
pub struct SynthFrame {
    /// The pose the frame reports (the true one, or perturbed by `pose_error`).
    pub reported: Pose,
    /// Depth in metres, noise and missing readings applied (0: no reading).
    pub depth: Vec<f64>,
    /// RGB, row-major.
    pub rgb: Vec<u8>,
    /// Detections: label, score, mask.
    pub detections: Vec<(String, f64, Vec<bool>)>,
}

/// The sequence's frames, in order: ray-cast from the true poses, corrupted as `cfg` says.
pub fn synthesise(objects: &[SynthObject], cfg: &SynthConfig) -> Vec<SynthFrame> {
    let k = cfg.intrinsics();
    let mut rng = SplitMix64::new(cfg.seed);
    let (w, h) = (cfg.width as usize, cfg.height as usize);
    let mut out = Vec::new();
    let mut poster: Option<V3> = None;
    for f in 0..cfg.frames {
        let cam = orbit_camera(&cfg.orbit, f, cfg.frames, k);
        let reported = match cfg.pose_error {
            Some((deg, m)) => perturb(cam.pose, deg, m, &mut rng),
            None => cam.pose,
        };
        let (true_depth, hits) = cast_world(&cam, objects, cfg.walls);
        let depth: Vec<f64> = true_depth
            .iter()
            .map(|&d| {
                if d <= 0.0 || (cfg.missing_depth > 0.0 && rng.unit() < cfg.missing_depth) {
                    0.0
                } else {
                    (d + cfg.depth_noise * rng.gaussian()).max(1e-3)
                }
            })
            .collect();
        let rgb: Vec<u8> = hits
            .iter()
            .flat_map(|hit| match hit {
                Hit::Object(i) => objects[*i].colour,
                Hit::Wall => [190, 185, 175],
                _ => [110, 110, 110],
            })
            .collect();
        let mut dets = Vec::new();
        for (i, o) in objects.iter().enumerate() {
            let mask: Vec<bool> = hits.iter().map(|l| *l == Hit::Object(i)).collect();
            if mask.iter().filter(|&&m| m).count() < 40 {
                continue;
            }
            let mut mask = morph(&mask, w, h, cfg.mask_morph);
            bleed(&mut mask, w, h, cfg.boundary_errors, &mut rng);
            let lab = match (&cfg.wrong_label, &cfg.relabel) {
                (Some((wf, wo, l)), _) if *wf == f && *wo == i => l.clone(),
                (_, Some((ro, l))) if *ro == i && f % 2 == 1 => l.clone(),
                _ => o.label.clone(),
            };
            dets.push((lab, 0.7 + 0.25 * rng.unit(), mask));
        }
        if let Some((ff, label)) = &cfg.false_detection {
            if *ff == f {
                if let Some(mask) = phantom(&hits, w, h) {
                    dets.push((label.clone(), 0.8, mask));
                }
            }
        }
        if let Some((first, count, label)) = &cfg.persistent_false {
            if f == *first {
                poster = phantom(&hits, w, h).and_then(|m| {
                    let ks: Vec<usize> = (0..w * h).filter(|&k| m[k]).collect();
                    let c = *ks.get(ks.len() / 2)?;
                    let (u, v) = ((c % w) as f64 + 0.5, (c / w) as f64 + 0.5);
                    Some(cam.back_project(u, v, true_depth[c]))
                });
            }
            if let Some(centre) = poster.filter(|_| f >= *first && f < first + count) {
                let td = &true_depth;
                let mask: Vec<bool> = (0..w * h)
                    .map(|k| {
                        matches!(hits[k], Hit::Wall | Hit::Floor) && td[k] > 0.0 && {
                            let p =
                                cam.back_project((k % w) as f64 + 0.5, (k / w) as f64 + 0.5, td[k]);
                            norm(crate::geometry::sub(p, centre)) < 0.3
                        }
                    })
                    .collect();
                if mask.iter().filter(|&&m| m).count() >= 40 {
                    dets.push((label.clone(), 0.8, mask));
                }
            }
        }
        out.push(SynthFrame {
            reported,
            depth,
            rgb,
            detections: dets,
        });
    }
    out
}

fn write(path: &Path, text: String) -> Result<(), PerceptionError> {
    std::fs::write(path, text).map_err(|e| PerceptionError::io(path, "cannot write", e))
}

fn create(dir: &Path) -> Result<(), PerceptionError> {
    std::fs::create_dir_all(dir).map_err(|e| PerceptionError::io(dir, "cannot create", e))
}

/// Depth in `scale` units per metre, as a 16-bit image stores it.
fn depth_units(depth: &[f64], scale: f64) -> Vec<u16> {
    depth
        .iter()
        .map(|&d| {
            if d <= 0.0 {
                0
            } else {
                (d * scale).round().clamp(1.0, 65535.0) as u16
            }
        })
        .collect()
}

/// Writes a frame's detections into `dir` as coplan's `detections.json` and mask PNGs.
fn write_detections(
    dir: &Path,
    frame: &SynthFrame,
    cfg: &SynthConfig,
) -> Result<(), PerceptionError> {
    let mut dets = Vec::new();
    for (i, (label, score, mask)) in frame.detections.iter().enumerate() {
        let name = format!("mask_{i}.png");
        let bytes: Vec<u8> = mask.iter().map(|&m| if m { 255 } else { 0 }).collect();
        write_png8(&dir.join(&name), cfg.width, cfg.height, 1, &bytes)?;
        dets.push(serde_json::json!({"label": label, "score": score, "mask": name}));
    }
    write(
        &dir.join("detections.json"),
        serde_json::to_string_pretty(&dets).expect("json"),
    )
}

/// Writes a frame's detections as Grounded-SAM-2's results JSON, masks as compressed RLE.
pub fn write_gsam2(
    dir: &Path,
    frame: &SynthFrame,
    cfg: &SynthConfig,
) -> Result<(), PerceptionError> {
    let (w, h) = (cfg.width as usize, cfg.height as usize);
    let annotations: Vec<serde_json::Value> = frame
        .detections
        .iter()
        .map(|(label, score, mask)| {
            let rle = crate::detections::Rle::encode(mask, w, h);
            let counts = match rle.counts {
                crate::detections::RleCounts::Compressed(s) => serde_json::json!(s),
                crate::detections::RleCounts::Plain(c) => serde_json::json!(c),
            };
            serde_json::json!({
                "class_name": label,
                "bbox": [0.0, 0.0, w as f64, h as f64],
                "segmentation": {"size": [h, w], "counts": counts},
                "score": [score],
            })
        })
        .collect();
    let results = serde_json::json!({
        "image_path": "rgb.png",
        "annotations": annotations,
        "box_format": "xyxy",
        "img_width": w,
        "img_height": h,
    });
    write(
        &dir.join("detections.json"),
        serde_json::to_string_pretty(&results).expect("json"),
    )
}

/// Renders the sequence into `dir` in the documented frames format (`depth.png` in
/// `cfg.depth_scale` units per metre).
pub fn render_frames(
    dir: &Path,
    objects: &[SynthObject],
    cfg: &SynthConfig,
) -> Result<(), PerceptionError> {
    create(dir)?;
    let k = cfg.intrinsics();
    write(
        &dir.join("camera.json"),
        serde_json::to_string_pretty(&k).expect("intrinsics serialise"),
    )?;
    for (f, frame) in synthesise(objects, cfg).iter().enumerate() {
        let fdir = dir.join(format!("frame_{f:04}"));
        create(&fdir)?;
        write(
            &fdir.join("pose.json"),
            serde_json::to_string_pretty(&frame.reported).expect("pose serialises"),
        )?;
        write_depth_png(
            &fdir.join("depth.png"),
            cfg.width,
            cfg.height,
            &depth_units(&frame.depth, cfg.depth_scale),
        )?;
        write_png8(&fdir.join("rgb.png"), cfg.width, cfg.height, 3, &frame.rgb)?;
        write_detections(&fdir, frame, cfg)?;
    }
    Ok(())
}

/// Renders the sequence in the TUM RGB-D layout: `rgb/` and `depth/` images named by
/// timestamp (depth at 5000 units per metre, TUM's scale), `rgb.txt`, `depth.txt`,
/// `groundtruth.txt` (`timestamp tx ty tz qx qy qz qw`, at twice the frame rate and offset in
/// time as motion capture is), `camera.json`, and detections in Grounded-SAM-2's JSON under
/// `detections/<rgb stem>/`.
pub fn render_tum(
    dir: &Path,
    objects: &[SynthObject],
    cfg: &SynthConfig,
) -> Result<(), PerceptionError> {
    for sub in ["rgb", "depth", "detections"] {
        create(&dir.join(sub))?;
    }
    let k = cfg.intrinsics();
    write(
        &dir.join("camera.json"),
        serde_json::to_string_pretty(&k).expect("intrinsics serialise"),
    )?;
    let frames = synthesise(objects, cfg);
    let mut rgb_txt = String::from("# color images\n# timestamp filename\n");
    let mut depth_txt = String::from("# depth maps\n# timestamp filename\n");
    let mut gt = String::from("# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n");
    let t0 = 1_305_031_102.0;
    for (f, frame) in frames.iter().enumerate() {
        // 10 frames per second; the depth image 4 ms after the colour one.
        let t = t0 + f as f64 * 0.1;
        let (tr, td) = (format!("{t:.6}"), format!("{:.6}", t + 0.004));
        let rgb = format!("rgb/{tr}.png");
        let depth = format!("depth/{td}.png");
        write_png8(&dir.join(&rgb), cfg.width, cfg.height, 3, &frame.rgb)?;
        write_depth_png(
            &dir.join(&depth),
            cfg.width,
            cfg.height,
            &depth_units(&frame.depth, 5000.0),
        )?;
        rgb_txt += &format!("{tr} {rgb}\n");
        depth_txt += &format!("{td} {depth}\n");
        let ddir = dir.join("detections").join(&tr);
        create(&ddir)?;
        write_gsam2(&ddir, frame, cfg)?;
        // The pose holds over the frame: samples just before and after the depth time.
        let p = frame.reported;
        for dt in [-0.003, 0.007] {
            gt += &format!(
                "{:.6} {} {} {} {} {} {} {}\n",
                t + 0.004 + dt,
                p.position[0],
                p.position[1],
                p.position[2],
                p.orientation[0],
                p.orientation[1],
                p.orientation[2],
                p.orientation[3]
            );
        }
    }
    write(&dir.join("rgb.txt"), rgb_txt)?;
    write(&dir.join("depth.txt"), depth_txt)?;
    write(&dir.join("groundtruth.txt"), gt)
}

/// Renders the sequence as ScanNet's exporter lays it out: `depth/<i>.png` (millimetres),
/// `color/<i>.png`, `pose/<i>.txt` (4 × 4, world ← camera), `intrinsic/intrinsic_depth.txt`,
/// and coplan detections under `detections/<i>/`.
pub fn render_scannet(
    dir: &Path,
    objects: &[SynthObject],
    cfg: &SynthConfig,
) -> Result<(), PerceptionError> {
    for sub in ["depth", "color", "pose", "intrinsic", "detections"] {
        create(&dir.join(sub))?;
    }
    let k = cfg.intrinsics();
    write(
        &dir.join("intrinsic").join("intrinsic_depth.txt"),
        format!(
            "{} 0 {} 0\n0 {} {} 0\n0 0 1 0\n0 0 0 1\n",
            k.fx, k.cx, k.fy, k.cy
        ),
    )?;
    for (f, frame) in synthesise(objects, cfg).iter().enumerate() {
        write_depth_png(
            &dir.join("depth").join(format!("{f}.png")),
            cfg.width,
            cfg.height,
            &depth_units(&frame.depth, 1000.0),
        )?;
        write_png8(
            &dir.join("color").join(format!("{f}.png")),
            cfg.width,
            cfg.height,
            3,
            &frame.rgb,
        )?;
        let m = crate::sequence::pose_matrix_text(&frame.reported);
        write(&dir.join("pose").join(format!("{f}.txt")), m)?;
        let ddir = dir.join("detections").join(f.to_string());
        create(&ddir)?;
        write_detections(&ddir, frame, cfg)?;
    }
    Ok(())
}

/// A few boundary pixels bleed a 2-pixel blob onto the neighbours.
fn bleed(mask: &mut [bool], w: usize, h: usize, errors: usize, rng: &mut SplitMix64) {
    if errors == 0 {
        return;
    }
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
    for _ in 0..errors.min(boundary.len()) {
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
}

/// A phantom mask: a square patch (a tenth of the image height) of wall pixels, else of floor
/// pixels, at the first place in raster order where one fits entirely.
fn phantom(hits: &[Hit], w: usize, h: usize) -> Option<Vec<bool>> {
    let s = (h / 10).max(4);
    for kind in [Hit::Wall, Hit::Floor] {
        for y0 in (0..h.saturating_sub(s)).step_by(s / 2) {
            for x0 in (0..w.saturating_sub(s)).step_by(s / 2) {
                let fits = (y0..y0 + s).all(|y| (x0..x0 + s).all(|x| hits[y * w + x] == kind));
                if fits {
                    let mut m = vec![false; w * h];
                    for y in y0..y0 + s {
                        for x in x0..x0 + s {
                            m[y * w + x] = true;
                        }
                    }
                    return Some(m);
                }
            }
        }
    }
    None
}

/// The true objects as a scene (ids `true-k`), to compare a built map with.
pub fn truth_scene(objects: &[SynthObject]) -> coplan_core::Scene {
    coplan_core::Scene {
        objects: objects
            .iter()
            .enumerate()
            .map(|(k, o)| coplan_core::Object {
                id: format!("true-{k}"),
                label: o.label.clone(),
                color: Some(crate::colour_name(o.colour.map(f64::from)).to_string()),
                min: [o.min[0], o.min[1]],
                max: [o.max[0], o.max[1]],
                height: Some(o.max[2]),
                confidence: None,
                passable: 0.0,
                embedding: None,
            })
            .collect(),
        ..crate::map_to_scene(
            &crate::Map::new(Default::default()),
            &crate::SceneOptions::default(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_perturbed_pose_is_off_by_exactly_the_given_angle_and_distance() {
        let mut rng = SplitMix64::new(5);
        let p = Pose::look_at([1.0, 2.0, 2.0], [6.0, 3.0, 0.3]);
        for _ in 0..50 {
            let q = perturb(p, 1.0, 0.02, &mut rng);
            assert!(q.is_unit());
            let d: f64 = (0..3)
                .map(|i| (q.position[i] - p.position[i]).powi(2))
                .sum();
            assert!((d.sqrt() - 0.02).abs() < 1e-9);
            // The angle between the orientations: 2·acos(|⟨p, q⟩|).
            let dot: f64 = (0..4).map(|i| p.orientation[i] * q.orientation[i]).sum();
            let angle = 2.0 * dot.abs().min(1.0).acos();
            assert!(
                (angle.to_degrees() - 1.0).abs() < 1e-6,
                "{}",
                angle.to_degrees()
            );
        }
    }

    #[test]
    fn morphology_grows_and_shrinks_by_whole_pixels() {
        let (w, h) = (9, 9);
        let mut m = vec![false; w * h];
        for y in 3..6 {
            for x in 3..6 {
                m[y * w + x] = true;
            }
        }
        assert_eq!(morph(&m, w, h, 1).iter().filter(|&&v| v).count(), 25);
        assert_eq!(morph(&m, w, h, -1).iter().filter(|&&v| v).count(), 1);
    }
}
