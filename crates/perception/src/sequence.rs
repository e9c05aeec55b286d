//! Sequences of RGB-D frames in the layouts people record in, read into [`FrameData`]:
//!
//! - **frames** (coplan's own, `docs/perception-format.md`): one folder per frame with
//!   `depth.png` (or `depth.npy`), `pose.json` (or a 4 × 4 `pose.txt`), optional `rgb.png` (or
//!   `rgb.jpg`) and the detections;
//! - **TUM RGB-D**: `rgb.txt`, `depth.txt` and `groundtruth.txt` (timestamps, files, poses as
//!   `tx ty tz qx qy qz qw`), depth at 5000 units per metre, frames matched by timestamp and
//!   poses interpolated;
//! - **ScanNet** (its exporter's layout): `depth/<i>.png`, `pose/<i>.txt` (4 × 4, world ←
//!   camera), `color/<i>.jpg` (the exporter's JPEG, or `.png`), `intrinsic/intrinsic_depth.txt`
//!   and, for colour of another size than the depth, `intrinsic/intrinsic_color.txt`.
//!
//! In the TUM and ScanNet layouts a frame's detections are in `detections/<stem>/` (the RGB
//! image's file stem), in any of the shapes [`crate::detections`] reads.
//!
//! Poses are checked: a quaternion within 5 % of unit length is normalised, one further off is
//! an error; and per frame the depth is back-projected to see whether the pose puts it inside
//! the arena. A pose that does not, but would if its quaternion were read in the other order or
//! the pose inverted, gets a warning naming the flag that fixes it (nothing is corrected on a
//! guess).

use std::path::{Path, PathBuf};

use coplan_core::Rect;
use serde::Deserialize;

use crate::detections::read_detections;
use crate::geometry::{quaternion_of, Camera, Intrinsics, Pose};
use crate::io::{read_depth, read_json, read_png};
use crate::map::frame::FrameData;
use crate::PerceptionError;

/// How a quaternion's four numbers are ordered in the input.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum QuaternionOrder {
    /// `[x, y, z, w]` (ROS, TUM, Eigen's coeffs): the default.
    #[default]
    Xyzw,
    /// `[w, x, y, z]` (Eigen's constructor, many SLAM outputs).
    Wxyz,
}

impl std::str::FromStr for QuaternionOrder {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "xyzw" => Ok(QuaternionOrder::Xyzw),
            "wxyz" => Ok(QuaternionOrder::Wxyz),
            _ => Err(format!("unknown quaternion order {s:?} (xyzw or wxyz)")),
        }
    }
}

/// Which way the input's poses map.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PoseDirection {
    /// World ← camera (the camera's position and orientation in the world): the default, as in
    /// TUM, ScanNet and ROS `tf`.
    #[default]
    WorldFromCamera,
    /// Camera ← world (a view matrix): inverted on reading.
    CameraFromWorld,
}

impl std::str::FromStr for PoseDirection {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "world-from-camera" => Ok(PoseDirection::WorldFromCamera),
            "camera-from-world" => Ok(PoseDirection::CameraFromWorld),
            _ => Err(format!(
                "unknown pose direction {s:?} (world-from-camera or camera-from-world)"
            )),
        }
    }
}

/// Which way the camera's axes point in the poses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CameraAxes {
    /// OpenCV, ROS optical frames, TUM, ScanNet: x right, y down, z forward (the default).
    #[default]
    Opencv,
    /// OpenGL, MuJoCo, Blender, many simulators: x right, y up, looking along −z; read as
    /// R·diag(1, −1, −1).
    Opengl,
}

impl std::str::FromStr for CameraAxes {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "opencv" => Ok(CameraAxes::Opencv),
            "opengl" => Ok(CameraAxes::Opengl),
            _ => Err(format!("unknown camera axes {s:?} (opencv or opengl)")),
        }
    }
}

/// A pose whose camera axes are flipped between OpenGL and OpenCV: R·diag(1, −1, −1) (its own
/// inverse).
pub fn flip_axes(p: Pose) -> Pose {
    let r = p.rotation();
    let f = [
        [r[0][0], -r[0][1], -r[0][2]],
        [r[1][0], -r[1][1], -r[1][2]],
        [r[2][0], -r[2][1], -r[2][2]],
    ];
    Pose {
        position: p.position,
        orientation: crate::geometry::quaternion_of(f),
    }
}

/// How to read a sequence.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LoadOptions {
    /// Depth units per metre; `None`: the layout's own (1000 for frames and ScanNet, 5000 for
    /// TUM; float `.npy` depth is in metres).
    pub depth_scale: Option<f64>,
    /// Quaternion order of `pose.json` and `groundtruth.txt`.
    pub quaternion_order: QuaternionOrder,
    /// Direction of the poses.
    pub pose_direction: PoseDirection,
    /// The camera axes of the poses.
    pub camera_axes: CameraAxes,
    /// The arena the frames should see (the pose check); `None`: no check.
    pub arena: Option<Rect>,
}

/// The layout of a sequence folder.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// coplan's folder per frame.
    Frames,
    /// TUM RGB-D.
    Tum,
    /// ScanNet's exporter.
    ScanNet,
}

impl Layout {
    /// Its name in messages.
    pub fn name(self) -> &'static str {
        match self {
            Layout::Frames => "frames",
            Layout::Tum => "TUM RGB-D",
            Layout::ScanNet => "ScanNet",
        }
    }
}

#[derive(Debug, Clone)]
enum PoseSource {
    /// `pose.json`.
    Json(PathBuf),
    /// A 4 × 4 matrix file.
    Matrix(PathBuf),
    /// Already read (TUM, interpolated).
    Given(Pose),
}

/// One frame of a sequence, not yet read.
#[derive(Debug, Clone)]
pub struct FrameSource {
    /// Its name in messages (folder or file stem).
    pub name: String,
    depth: PathBuf,
    rgb: Option<PathBuf>,
    pose: PoseSource,
    detections: PathBuf,
    camera: Option<Intrinsics>,
}

/// A sequence: its frames in order, and what reading the layout noticed.
#[derive(Debug, Clone)]
pub struct Sequence {
    /// The layout found.
    pub layout: Layout,
    /// The frames, in time order.
    pub frames: Vec<FrameSource>,
    /// Warnings about the input as a whole (frames skipped, colour not read).
    pub warnings: Vec<String>,
    camera: Option<Intrinsics>,
    /// The colour camera, where it is not the depth camera (ScanNet's `intrinsic_color.txt`).
    colour: Option<crate::colour::ColourCamera>,
    depth_scale: f64,
    opts: LoadOptions,
}

fn read_text(path: &Path) -> Result<String, PerceptionError> {
    std::fs::read_to_string(path).map_err(|e| PerceptionError::io(path, "cannot read", e))
}

fn check_intrinsics(path: &Path, k: Intrinsics) -> Result<Intrinsics, PerceptionError> {
    if !(k.fx > 0.0 && k.fy > 0.0 && k.width > 0 && k.height > 0)
        || !(k.cx.is_finite() && k.cy.is_finite() && k.fx.is_finite() && k.fy.is_finite())
    {
        return Err(PerceptionError::file(
            path,
            "intrinsics need positive fx, fy, width, height and finite cx, cy",
        ));
    }
    Ok(k)
}

fn optional_camera(path: &Path) -> Result<Option<Intrinsics>, PerceptionError> {
    if path.exists() {
        Ok(Some(check_intrinsics(path, read_json(path)?)?))
    } else {
        Ok(None)
    }
}

/// A ScanNet export's colour camera (`intrinsic/intrinsic_color.txt`, a 4 × 4 matrix), if the
/// export has one.
fn scannet_colour_camera(
    dir: &Path,
) -> Result<Option<crate::colour::ColourCamera>, PerceptionError> {
    let p = dir.join("intrinsic").join("intrinsic_color.txt");
    if !p.exists() {
        return Ok(None);
    }
    let m = numbers(&read_text(&p)?).map_err(|e| PerceptionError::file(&p, e))?;
    if m.len() != 16 {
        return Err(PerceptionError::file(
            &p,
            format!("expected a 4 × 4 matrix, got {} numbers", m.len()),
        ));
    }
    let (fx, fy, cx, cy) = (m[0], m[5], m[2], m[6]);
    if !(fx > 0.0
        && fy > 0.0
        && fx.is_finite()
        && fy.is_finite()
        && cx.is_finite()
        && cy.is_finite())
    {
        return Err(PerceptionError::file(
            &p,
            "intrinsics need positive, finite fx, fy and finite cx, cy",
        ));
    }
    Ok(Some(crate::colour::ColourCamera { fx, fy, cx, cy }))
}

/// A unit quaternion `[x, y, z, w]` from the input's four numbers in `order`: normalised if
/// its norm is within 5 % of 1 (rounding in a file), an error otherwise.
pub fn unit_quaternion(q: [f64; 4], order: QuaternionOrder) -> Result<[f64; 4], String> {
    let q = match order {
        QuaternionOrder::Xyzw => q,
        QuaternionOrder::Wxyz => [q[1], q[2], q[3], q[0]],
    };
    let n: f64 = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !n.is_finite() || (n - 1.0).abs() > 0.05 {
        return Err(format!(
            "orientation must be a unit quaternion, its norm is {n} (more than 5 % off)"
        ));
    }
    Ok(q.map(|v| v / n))
}

/// The inverse of a rigid transform.
pub fn invert(p: Pose) -> Pose {
    let r = p.rotation();
    let t = p.position;
    // Rᵀ and −Rᵀ t.
    let rt = [
        [r[0][0], r[1][0], r[2][0]],
        [r[0][1], r[1][1], r[2][1]],
        [r[0][2], r[1][2], r[2][2]],
    ];
    let pos = [0, 1, 2].map(|i| -(rt[i][0] * t[0] + rt[i][1] * t[1] + rt[i][2] * t[2]));
    Pose {
        position: pos,
        orientation: quaternion_of(rt),
    }
}

/// A pose from a 4 × 4 homogeneous matrix (rows), checked to be rigid. `Ok(None)` for a matrix
/// of non-finite numbers (ScanNet's mark of a frame where tracking was lost).
pub fn pose_from_matrix(m: &[f64]) -> Result<Option<Pose>, String> {
    if m.len() != 16 {
        return Err(format!(
            "expected 16 numbers (a 4 × 4 matrix), got {}",
            m.len()
        ));
    }
    if m.iter().any(|v| !v.is_finite()) {
        return Ok(None);
    }
    let last = [m[12], m[13], m[14], m[15]];
    if (last[0].abs() + last[1].abs() + last[2].abs()) > 1e-6 || (last[3] - 1.0).abs() > 1e-6 {
        return Err(format!("the last row must be 0 0 0 1, got {last:?}"));
    }
    let r = [[m[0], m[1], m[2]], [m[4], m[5], m[6]], [m[8], m[9], m[10]]];
    for i in 0..3 {
        for j in 0..3 {
            let d: f64 = (0..3).map(|k| r[i][k] * r[j][k]).sum();
            let want = if i == j { 1.0 } else { 0.0 };
            if (d - want).abs() > 1e-3 {
                return Err("the rotation part is not orthonormal (is it scaled?)".into());
            }
        }
    }
    let det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
        - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
        + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
    if det < 0.0 {
        return Err("the rotation part is a reflection (determinant −1)".into());
    }
    // The rotation is orthonormal only to 1e-3: normalise its quaternion, so the pose is a rigid
    // motion and written back (`pose_matrix_text`) reads as the same pose.
    let q = quaternion_of(r);
    let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    Ok(Some(Pose {
        position: [m[3], m[7], m[11]],
        orientation: q.map(|v| v / n),
    }))
}

/// A pose as a 4 × 4 homogeneous matrix (rows), the inverse of [`pose_from_matrix`].
pub fn pose_matrix(p: &Pose) -> [f64; 16] {
    let r = p.rotation();
    let t = p.position;
    [
        r[0][0], r[0][1], r[0][2], t[0], r[1][0], r[1][1], r[1][2], t[1], r[2][0], r[2][1],
        r[2][2], t[2], 0.0, 0.0, 0.0, 1.0,
    ]
}

/// A pose as the text of a 4 × 4 matrix file (ScanNet's `pose/<i>.txt`): four rows of four
/// numbers.
pub fn pose_matrix_text(p: &Pose) -> String {
    pose_matrix(p)
        .chunks(4)
        .map(|row| {
            row.iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join(" ")
                + "\n"
        })
        .collect()
}

fn numbers(text: &str) -> Result<Vec<f64>, String> {
    text.split_whitespace()
        .map(|t| {
            t.parse::<f64>()
                .map_err(|_| format!("{t:?} is not a number"))
        })
        .collect()
}

/// Largest index file (TUM `depth.txt`, `rgb.txt`, `groundtruth.txt`) read, in lines: 10⁷,
/// some 30 times the longest TUM RGB-D sequence; a longer file is refused before its entries
/// are kept, so memory stays within some hundreds of bytes a line of the file's own size.
pub const MAX_INDEX_LINES: usize = 10_000_000;

/// The entries of a TUM list (`depth.txt`, `rgb.txt`: `timestamp filename` lines, `#`
/// comments), sorted by time; the error names the line. The file reader calls this.
pub fn parse_tum_list(text: &str) -> Result<Vec<(f64, String)>, String> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if i >= MAX_INDEX_LINES {
            return Err(format!("more than {MAX_INDEX_LINES} lines"));
        }
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let mut parts = line.split_whitespace();
        let t = parts.next().and_then(|t| t.parse::<f64>().ok());
        match (t, parts.next()) {
            (Some(t), Some(f)) if t.is_finite() => out.push((t, f.to_string())),
            _ => return Err(format!("line {}: expected \"timestamp filename\"", i + 1)),
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(out)
}

/// The poses of a TUM `groundtruth.txt` (`timestamp tx ty tz qx qy qz qw` lines, quaternion in
/// `order`), sorted by time; the error names the line. The file reader calls this.
pub fn parse_tum_groundtruth(
    text: &str,
    order: QuaternionOrder,
) -> Result<Vec<(f64, Pose)>, String> {
    let mut gt: Vec<(f64, Pose)> = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if i >= MAX_INDEX_LINES {
            return Err(format!("more than {MAX_INDEX_LINES} lines"));
        }
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let bad = |why: String| format!("line {}: {why}", i + 1);
        let v = numbers(line).map_err(bad)?;
        if v.len() != 8 {
            return Err(bad(format!(
                "expected \"timestamp tx ty tz qx qy qz qw\" (8 numbers), got {}",
                v.len()
            )));
        }
        let q = unit_quaternion([v[4], v[5], v[6], v[7]], order).map_err(bad)?;
        gt.push((
            v[0],
            Pose {
                position: [v[1], v[2], v[3]],
                orientation: q,
            },
        ));
    }
    gt.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(gt)
}

/// A ScanNet pose file (`pose/<i>.txt`: a 4 × 4 matrix as text), as [`pose_from_matrix`]
/// reads it. The file reader calls this.
pub fn parse_pose_matrix(text: &str) -> Result<Option<Pose>, String> {
    pose_from_matrix(&numbers(text)?)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PoseFile {
    position: [f64; 3],
    orientation: [f64; 4],
}

impl Sequence {
    /// Opens the sequence in `dir`, recognising its layout.
    pub fn open(dir: &Path, opts: LoadOptions) -> Result<Sequence, PerceptionError> {
        if !dir.is_dir() {
            return Err(PerceptionError::io(
                dir,
                "cannot open the frames folder",
                std::io::Error::new(std::io::ErrorKind::NotFound, "not a folder"),
            ));
        }
        if let Some(s) = opts.depth_scale {
            if !(s.is_finite() && s > 0.0) {
                return Err(PerceptionError::file(
                    dir,
                    format!("--depth-scale must be a positive number of units per metre, got {s}"),
                ));
            }
        }
        if dir.join("depth.txt").exists() || dir.join("groundtruth.txt").exists() {
            Self::tum(dir, opts)
        } else if dir.join("pose").is_dir() && dir.join("depth").is_dir() {
            Self::scannet(dir, opts)
        } else {
            Self::frames(dir, opts)
        }
    }

    fn frames(dir: &Path, opts: LoadOptions) -> Result<Sequence, PerceptionError> {
        let entries =
            std::fs::read_dir(dir).map_err(|e| PerceptionError::io(dir, "cannot list", e))?;
        let mut dirs: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_dir())
            .collect();
        dirs.sort();
        if dirs.is_empty() {
            return Err(PerceptionError::file(
                dir,
                "no frames: expected frame folders (depth.png and pose.json each), or a TUM RGB-D \
                 folder (depth.txt, groundtruth.txt), or a ScanNet export (depth/, pose/)",
            ));
        }
        let camera = optional_camera(&dir.join("camera.json"))?;
        let mut frames = Vec::new();
        for d in dirs {
            let pick = |a: &str, b: &str| {
                let pa = d.join(a);
                if pa.exists() {
                    pa
                } else if d.join(b).exists() {
                    d.join(b)
                } else {
                    pa
                }
            };
            let depth = pick("depth.png", "depth.npy");
            let pose_json = d.join("pose.json");
            let pose = if pose_json.exists() || !d.join("pose.txt").exists() {
                PoseSource::Json(pose_json)
            } else {
                PoseSource::Matrix(d.join("pose.txt"))
            };
            let rgb = ["rgb.png", "rgb.jpg", "rgb.jpeg"]
                .map(|n| d.join(n))
                .into_iter()
                .find(|p| p.exists());
            frames.push(FrameSource {
                name: d
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default(),
                depth,
                rgb,
                pose,
                detections: d.clone(),
                camera: optional_camera(&d.join("camera.json"))?,
            });
        }
        Ok(Sequence {
            layout: Layout::Frames,
            frames,
            warnings: Vec::new(),
            camera,
            colour: None,
            depth_scale: opts.depth_scale.unwrap_or(1000.0),
            opts,
        })
    }

    /// `timestamp file` lines of a TUM list, sorted by time.
    fn tum_list(path: &Path) -> Result<Vec<(f64, String)>, PerceptionError> {
        parse_tum_list(&read_text(path)?).map_err(|e| PerceptionError::file(path, e))
    }

    fn tum(dir: &Path, opts: LoadOptions) -> Result<Sequence, PerceptionError> {
        let need = |name: &str| {
            let p = dir.join(name);
            if p.exists() {
                Ok(p)
            } else {
                Err(PerceptionError::file(
                    &p,
                    "missing: a TUM RGB-D folder has depth.txt, groundtruth.txt and camera.json \
                     (rgb.txt optional)",
                ))
            }
        };
        let camera_path = need("camera.json")?;
        let camera = Some(check_intrinsics(&camera_path, read_json(&camera_path)?)?);
        let depth = Self::tum_list(&need("depth.txt")?)?;
        let rgb = if dir.join("rgb.txt").exists() {
            Self::tum_list(&dir.join("rgb.txt"))?
        } else {
            Vec::new()
        };
        let gt_path = need("groundtruth.txt")?;
        let gt = parse_tum_groundtruth(&read_text(&gt_path)?, opts.quaternion_order)
            .map_err(|e| PerceptionError::file(&gt_path, e))?;
        let mut warnings = Vec::new();
        let mut frames = Vec::new();
        let mut no_pose = Vec::new();
        for (t, file) in &depth {
            // The colour image nearest in time, within TUM's association tolerance of 20 ms.
            let colour = rgb
                .iter()
                .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()))
                .filter(|c| (c.0 - t).abs() <= 0.02);
            let Some(pose) = interpolate(&gt, *t) else {
                no_pose.push(format!("{t}"));
                continue;
            };
            let stem = |f: &str| {
                Path::new(f)
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default()
            };
            let det_stem = colour.map(|c| stem(&c.1)).unwrap_or_else(|| stem(file));
            frames.push(FrameSource {
                name: format!("{t}"),
                depth: dir.join(file),
                rgb: colour.map(|c| dir.join(&c.1)),
                pose: PoseSource::Given(pose),
                detections: dir.join("detections").join(det_stem),
                camera: None,
            });
        }
        if !no_pose.is_empty() {
            warnings.push(format!(
                "{} depth frame(s) skipped: no ground-truth pose within 50 ms (first at {})",
                no_pose.len(),
                no_pose[0]
            ));
        }
        if frames.is_empty() {
            return Err(PerceptionError::file(
                &gt_path,
                "no depth frame has a ground-truth pose within 50 ms",
            ));
        }
        Ok(Sequence {
            layout: Layout::Tum,
            frames,
            warnings,
            camera,
            colour: None,
            depth_scale: opts.depth_scale.unwrap_or(5000.0),
            opts,
        })
    }

    fn scannet(dir: &Path, opts: LoadOptions) -> Result<Sequence, PerceptionError> {
        let depth_dir = dir.join("depth");
        let entries = std::fs::read_dir(&depth_dir)
            .map_err(|e| PerceptionError::io(&depth_dir, "cannot list", e))?;
        let mut ids: Vec<(u64, String)> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "png"))
            .filter_map(|p| {
                let stem = p.file_stem()?.to_string_lossy().into_owned();
                Some((stem.parse().ok()?, stem))
            })
            .collect();
        ids.sort();
        if ids.is_empty() {
            return Err(PerceptionError::file(
                &depth_dir,
                "no depth images named <frame number>.png",
            ));
        }
        let camera = match optional_camera(&dir.join("camera.json"))? {
            Some(k) => Some(k),
            None => {
                let p = dir.join("intrinsic").join("intrinsic_depth.txt");
                if !p.exists() {
                    return Err(PerceptionError::file(
                        &p,
                        "missing: a ScanNet export needs intrinsic/intrinsic_depth.txt (or \
                         camera.json)",
                    ));
                }
                let m = numbers(&read_text(&p)?).map_err(|e| PerceptionError::file(&p, e))?;
                if m.len() != 16 {
                    return Err(PerceptionError::file(
                        &p,
                        format!("expected a 4 × 4 matrix, got {} numbers", m.len()),
                    ));
                }
                // The image size comes from the first depth image.
                let first = read_png(&depth_dir.join(format!("{}.png", ids[0].1)))?;
                Some(check_intrinsics(
                    &p,
                    Intrinsics {
                        fx: m[0],
                        fy: m[5],
                        cx: m[2],
                        cy: m[6],
                        width: first.width,
                        height: first.height,
                    },
                )?)
            }
        };
        let frames = ids
            .iter()
            .map(|(_, stem)| FrameSource {
                name: stem.clone(),
                depth: depth_dir.join(format!("{stem}.png")),
                rgb: ["png", "jpg", "jpeg"]
                    .map(|e| dir.join("color").join(format!("{stem}.{e}")))
                    .into_iter()
                    .find(|p| p.exists()),
                pose: PoseSource::Matrix(dir.join("pose").join(format!("{stem}.txt"))),
                detections: dir.join("detections").join(stem),
                camera: None,
            })
            .collect();
        let colour = scannet_colour_camera(dir)?;
        let warnings = Vec::new();
        Ok(Sequence {
            layout: Layout::ScanNet,
            frames,
            warnings,
            camera,
            colour,
            depth_scale: opts.depth_scale.unwrap_or(1000.0),
            opts,
        })
    }

    /// Depth units per metre used for integer depth.
    pub fn depth_scale(&self) -> f64 {
        self.depth_scale
    }

    fn pose(&self, f: &FrameSource) -> Result<Option<Pose>, PerceptionError> {
        let pose = match &f.pose {
            PoseSource::Given(p) => *p,
            PoseSource::Json(path) => {
                let p: PoseFile = read_json(path)?;
                if p.position.iter().any(|v| !v.is_finite()) {
                    return Err(PerceptionError::file(path, "position must be finite"));
                }
                let q = unit_quaternion(p.orientation, self.opts.quaternion_order)
                    .map_err(|e| PerceptionError::file(path, e))?;
                Pose {
                    position: p.position,
                    orientation: q,
                }
            }
            PoseSource::Matrix(path) => {
                if !path.exists() {
                    return Err(PerceptionError::file(
                        path,
                        "missing (each frame needs a pose)",
                    ));
                }
                match parse_pose_matrix(&read_text(path)?)
                    .map_err(|e| PerceptionError::file(path, e))?
                {
                    Some(p) => p,
                    None => return Ok(None),
                }
            }
        };
        let pose = match self.opts.pose_direction {
            PoseDirection::WorldFromCamera => pose,
            PoseDirection::CameraFromWorld => invert(pose),
        };
        Ok(Some(match self.opts.camera_axes {
            CameraAxes::Opencv => pose,
            CameraAxes::Opengl => flip_axes(pose),
        }))
    }

    /// Reads frame `i`; `Ok(None)` if its pose marks it invalid (lost tracking).
    pub fn load(&self, i: usize) -> Result<Option<FrameData>, PerceptionError> {
        let f = &self.frames[i];
        let Some(pose) = self.pose(f)? else {
            return Ok(None);
        };
        let k = match f.camera.or(self.camera) {
            Some(k) => k,
            None => {
                return Err(PerceptionError::file(
                    &f.depth.with_file_name("camera.json"),
                    "no camera intrinsics (camera.json here or in the frames folder)",
                ))
            }
        };
        if !f.depth.exists() {
            return Err(PerceptionError::file(
                &f.depth,
                "missing (a 16-bit PNG in depth units, or a float .npy in metres)",
            ));
        }
        let (w, h, depth) = read_depth(&f.depth, self.depth_scale, self.opts.depth_scale)?;
        if (w, h) != (k.width, k.height) {
            return Err(PerceptionError::file(
                &f.depth,
                format!("is {w}×{h}, the camera is {}×{}", k.width, k.height),
            ));
        }
        let rgb = match &f.rgb {
            Some(p) => Some(crate::colour::read_rgb(p, &k, self.colour)?),
            None => None,
        };
        let detections = if f.detections.is_dir() {
            read_detections(&f.detections, w as usize, h as usize)?
        } else {
            Vec::new()
        };
        Ok(Some(FrameData {
            camera: Camera::new(k, pose),
            depth,
            rgb,
            detections,
        }))
    }

    /// The pose check of one loaded frame against the arena, if the options give one.
    pub fn check_pose(&self, frame: &FrameData) -> Option<PoseCheck> {
        let arena = self.opts.arena?;
        let seen = share_inside(frame, &frame.camera.pose, arena)?;
        // A right pose puts nearly everything inside (1.0 on the generator's room); a wrong
        // one from inside the room still puts 55–75 % there, so alternatives are tried below
        // 0.9 and suggested only when they do clearly better.
        if seen >= 0.9 {
            return Some(PoseCheck {
                seen,
                better: None,
                best: seen,
            });
        }
        let quaternion_pose = matches!(
            self.frames.first().map(|f| &f.pose),
            Some(PoseSource::Json(_) | PoseSource::Given(_))
        );
        let better = self
            .readings(frame.camera.pose, quaternion_pose)
            .into_iter()
            .filter_map(|(flag, q)| Some((flag, share_inside(frame, &q, arena)?)))
            .filter(|(_, s)| *s >= 0.9 && *s >= seen + 0.2)
            .max_by(|a, b| a.1.total_cmp(&b.1));
        let best = self
            .readings(frame.camera.pose, quaternion_pose)
            .into_iter()
            .filter_map(|(_, q)| share_inside(frame, &q, arena))
            .fold(seen, f64::max);
        Some(PoseCheck { seen, better, best })
    }

    /// Every other reading of pose `p` (as read with the options): each combination of the
    /// other quaternion order (for quaternion files), the other direction and the other camera
    /// axes, with the flags that give it.
    fn readings(&self, p: Pose, quaternion_pose: bool) -> Vec<(String, Pose)> {
        let o = self.opts;
        // Undo the reading's axis flip and inversion: the file's pose in the current order.
        let p = match o.camera_axes {
            CameraAxes::Opencv => p,
            CameraAxes::Opengl => flip_axes(p),
        };
        let raw = match o.pose_direction {
            PoseDirection::WorldFromCamera => p,
            PoseDirection::CameraFromWorld => invert(p),
        };
        let reorder = |p: Pose| {
            let q = p.orientation;
            let orientation = match o.quaternion_order {
                // Read as [x, y, z, w] from [a, b, c, d]; as [w, x, y, z] it is [b, c, d, a].
                QuaternionOrder::Xyzw => [q[1], q[2], q[3], q[0]],
                QuaternionOrder::Wxyz => [q[3], q[0], q[1], q[2]],
            };
            Pose {
                position: p.position,
                orientation,
            }
        };
        let other_order = match o.quaternion_order {
            QuaternionOrder::Xyzw => "--quaternion-order wxyz",
            QuaternionOrder::Wxyz => "--quaternion-order xyzw",
        };
        let (other_dir, inverted) = match o.pose_direction {
            PoseDirection::WorldFromCamera => ("--pose-direction camera-from-world", true),
            PoseDirection::CameraFromWorld => ("--pose-direction world-from-camera", false),
        };
        let (other_axes, flipped) = match o.camera_axes {
            CameraAxes::Opencv => ("--camera-axes opengl", true),
            CameraAxes::Opengl => ("--camera-axes opencv", false),
        };
        let mut out = Vec::new();
        for change in 1..8u8 {
            let (ord, dir, axes) = (change & 1 != 0, change & 2 != 0, change & 4 != 0);
            if ord && !quaternion_pose {
                continue;
            }
            let mut q = if ord { reorder(raw) } else { raw };
            // The direction as it would be read: inverted for camera-from-world.
            if dir == inverted {
                q = invert(q);
            }
            if axes == flipped {
                q = flip_axes(q);
            }
            let flags: Vec<&str> = [(ord, other_order), (dir, other_dir), (axes, other_axes)]
                .iter()
                .filter(|(on, _)| *on)
                .map(|(_, f)| *f)
                .collect();
            out.push((flags.join(" "), q));
        }
        out
    }
}

/// What the pose check found for a frame.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseCheck {
    /// The share of the frame's depth points the pose puts inside the arena.
    pub seen: f64,
    /// A reading that would put most of them inside: the flags and their share.
    pub better: Option<(String, f64)>,
    /// The largest share any reading (this one included) puts inside.
    pub best: f64,
}

/// The share of a frame's depth points (every 8th pixel each way) that `pose` puts inside the
/// arena (1 m margin, from 0.3 m below the floor to 5 m up: a wrongly rotated pose swings
/// much of what it sees under the floor); `None` if the frame has no depth.
fn share_inside(frame: &FrameData, pose: &Pose, arena: Rect) -> Option<f64> {
    let cam = Camera::new(frame.camera.k, *pose);
    let (w, h) = (
        frame.camera.k.width as usize,
        frame.camera.k.height as usize,
    );
    let (mut inside, mut total) = (0usize, 0usize);
    for v in (0..h).step_by(8) {
        for u in (0..w).step_by(8) {
            let z = frame.depth[v * w + u];
            if !(z > 0.0 && z.is_finite()) {
                continue;
            }
            total += 1;
            let p = cam.back_project(u as f64 + 0.5, v as f64 + 0.5, z as f64);
            if p[0] >= arena.min[0] - 1.0
                && p[0] <= arena.max[0] + 1.0
                && p[1] >= arena.min[1] - 1.0
                && p[1] <= arena.max[1] + 1.0
                && (-0.3..=5.0).contains(&p[2])
            {
                inside += 1;
            }
        }
    }
    (total > 0).then(|| inside as f64 / total as f64)
}

/// The pose at time `t` from time-sorted samples: linear in position and normalised-linear in
/// orientation between the two around `t` (at 100 Hz motion capture this is slerp to within
/// rounding), the nearest if `t` is just outside; `None` when no sample is within 50 ms.
fn interpolate(gt: &[(f64, Pose)], t: f64) -> Option<Pose> {
    let i = gt.partition_point(|g| g.0 < t);
    let near = |g: &(f64, Pose)| (g.0 - t).abs() <= 0.05;
    match (i.checked_sub(1).map(|j| &gt[j]), gt.get(i)) {
        (Some(a), Some(b)) if near(a) && near(b) => {
            let s = if b.0 > a.0 {
                (t - a.0) / (b.0 - a.0)
            } else {
                0.0
            };
            let (qa, mut qb) = (a.1.orientation, b.1.orientation);
            if (0..4).map(|k| qa[k] * qb[k]).sum::<f64>() < 0.0 {
                qb = qb.map(|v| -v);
            }
            let q: Vec<f64> = (0..4).map(|k| qa[k] + s * (qb[k] - qa[k])).collect();
            let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
            Some(Pose {
                position: [0, 1, 2]
                    .map(|k| a.1.position[k] + s * (b.1.position[k] - a.1.position[k])),
                orientation: [q[0] / n, q[1] / n, q[2] / n, q[3] / n],
            })
        }
        (Some(a), _) if near(a) => Some(a.1),
        (_, Some(b)) if near(b) => Some(b.1),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn near_unit_quaternions_are_normalised_and_far_ones_refused() {
        let q = unit_quaternion([0.6, -0.6, 0.37, -0.37], QuaternionOrder::Xyzw).expect("near");
        let n: f64 = q.iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!((n - 1.0).abs() < 1e-12);
        let e = unit_quaternion([1.0, 1.0, 0.0, 0.0], QuaternionOrder::Xyzw).expect_err("far");
        assert!(e.contains("1.414"), "{e}");
        assert_eq!(
            unit_quaternion([1.0, 0.0, 0.0, 0.0], QuaternionOrder::Wxyz),
            Ok([0.0, 0.0, 0.0, 1.0])
        );
    }

    #[test]
    fn matrices_become_poses_and_inversion_is_an_involution() {
        let p = Pose::look_at([1.0, 2.0, 3.0], [4.0, 2.5, 0.0]);
        let m = pose_matrix(&p);
        let q = pose_from_matrix(&m).expect("rigid").expect("finite");
        let back = invert(invert(q));
        for k in 0..3 {
            assert!((q.position[k] - p.position[k]).abs() < 1e-9);
            assert!((back.position[k] - p.position[k]).abs() < 1e-9);
        }
        let dot: f64 = (0..4).map(|k| q.orientation[k] * p.orientation[k]).sum();
        assert!((dot.abs() - 1.0).abs() < 1e-9);
        let mut inf = m;
        inf[0] = f64::NEG_INFINITY;
        assert_eq!(pose_from_matrix(&inf), Ok(None));
        let mut scaled = m;
        scaled[0] *= 2.0;
        assert!(pose_from_matrix(&scaled).is_err());
        assert!(pose_from_matrix(&m[..12]).is_err());
    }

    #[test]
    fn interpolation_lies_between_samples_and_gaps_give_none() {
        let a = Pose {
            position: [0.0, 0.0, 0.0],
            orientation: [0.0, 0.0, 0.0, 1.0],
        };
        let b = Pose {
            position: [1.0, 0.0, 0.0],
            orientation: [0.0, 0.0, 0.0, 1.0],
        };
        let gt = vec![(10.0, a), (10.02, b)];
        let p = interpolate(&gt, 10.01).expect("between");
        assert!((p.position[0] - 0.5).abs() < 1e-9);
        assert!(interpolate(&gt, 11.0).is_none());
        assert_eq!(interpolate(&gt, 10.05).map(|p| p.position[0]), Some(1.0));
    }
}
