//! Perception: RGB-D frames and open-vocabulary detections fused into the semantic map the
//! planner reads (the paper's "Details of System Design": Grounded-SAM detections, a 3D Gaussian
//! semantic map, two-stage association, recursive semantic fusion, object localisation with
//! outlier trimming, language retrieval).
//!
//! The detector (Grounding DINO + SAM) stays outside, as a Python or ROS node; this crate takes
//! its output per frame (label, score, mask, optional embedding) with the depth image and the
//! camera pose, and builds a [`coplan_core::Scene`].
//!
//! ```no_run
//! use coplan_perception::{build_map, map_to_scene, SceneOptions};
//! let map = build_map(std::path::Path::new("frames/"), Default::default()).unwrap();
//! let scene = map_to_scene(&map.0, &SceneOptions::default());
//! println!("{}", scene.to_json());
//! ```

pub mod eval;
pub mod extent;
pub mod floor;
pub mod geometry;
pub mod io;
pub mod map;
pub mod retrieval;
pub mod synthetic;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use coplan_core::{Object, Rect, Robot, Scene};
use thiserror::Error;

pub use map::{cosine, Map, Params};

/// Errors of the perception pipeline; each names the file at fault.
#[derive(Debug, Error)]
pub enum PerceptionError {
    /// A file is malformed (bad input).
    #[error("{}: {reason}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A file or folder could not be read or written (missing, no permission, disk full).
    #[error("{}: {what}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What was being done ("cannot open").
        what: &'static str,
        /// The error (in the message, not a source: a chain would print it twice).
        error: std::io::Error,
    },
}

impl PerceptionError {
    pub(crate) fn file(path: &Path, reason: impl Into<String>) -> Self {
        PerceptionError::File {
            path: path.to_path_buf(),
            reason: reason.into(),
        }
    }

    pub(crate) fn io(path: &Path, what: &'static str, error: std::io::Error) -> Self {
        PerceptionError::Io {
            path: path.to_path_buf(),
            what,
            error,
        }
    }
}

/// Fuses every frame of a folder, in name order. Returns the map and, per frame, the fusion
/// report.
pub fn build_map(
    dir: &Path,
    params: Params,
) -> Result<(Map, Vec<map::FuseReport>), PerceptionError> {
    let cam = io::folder_camera(dir)?;
    let mut m = Map::new(params);
    let mut reports = Vec::new();
    for f in io::frame_dirs(dir)? {
        let frame = io::load_frame(&f, cam)?;
        reports.push(m.fuse(&frame));
        m.merge_duplicates();
    }
    Ok((m, reports))
}

/// How a map becomes a scene.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneOptions {
    /// Objects whose footprint centre lies outside are dropped.
    pub arena: Rect,
    /// Grid resolution of the scene.
    pub resolution: f64,
    /// The robot.
    pub robot: Robot,
    /// Safety margin.
    pub safety_margin: f64,
    /// Passable prior per label (lower case); a label not listed takes its head noun's entry
    /// ("fishing net" → "net"), else `default_passable`.
    pub passable: BTreeMap<String, f64>,
    /// Prior for labels not in `passable` (default 0: an unknown thing is an obstacle).
    pub default_passable: f64,
    /// Objects with fewer Gaussians are noise and dropped (default 8).
    pub min_gaussians: usize,
}

impl Default for SceneOptions {
    fn default() -> Self {
        // The lexicon's prior per kind; a detection's head noun picks its kind.
        let passable = coplan_core::lexicon::KINDS
            .iter()
            .map(|k| (k.label.to_string(), k.passable_prior))
            .collect();
        SceneOptions {
            arena: Rect {
                min: [0.0, 0.0],
                max: [12.0, 6.0],
            },
            resolution: 0.1,
            robot: Robot {
                start: [0.5, 0.5],
                radius: 0.25,
            },
            safety_margin: 0.1,
            passable,
            default_passable: 0.0,
            min_gaussians: 8,
        }
    }
}

/// The nearest colour name to an RGB mean (the lexicon's colours).
pub fn colour_name(rgb: [f64; 3]) -> &'static str {
    coplan_core::lexicon::nearest_colour(rgb)
}

/// The scene the planner reads: one object per fused map object (footprint from the trimmed
/// bounds, height from the top, colour from the RGB pixels, confidence from its Gaussians),
/// dropping objects outside the arena or with too little evidence. Ids are `label-k`.
pub fn map_to_scene(map: &Map, opt: &SceneOptions) -> Scene {
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    let mut objects = Vec::new();
    for (i, o) in map.objects.iter().enumerate() {
        let n = map
            .gaussians
            .iter()
            .filter(|g| g.object == i as u32)
            .count();
        if n < opt.min_gaussians || !o.confirmed(&map.params) {
            continue;
        }
        let Some((lo, hi)) = map.object_bounds(i as u32) else {
            continue;
        };
        let centre = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
        if !opt.arena.contains(centre) {
            continue;
        }
        let label = o.label().to_lowercase();
        let k = counts.entry(label.clone()).or_default();
        let id = format!("{label}-{k}");
        *k += 1;
        let color = (o.colour.1 > 0).then(|| {
            let c = o.colour.0.map(|v| v / o.colour.1 as f64);
            colour_name(c).to_string()
        });
        let clamp = |p: f64, axis: usize| p.clamp(opt.arena.min[axis], opt.arena.max[axis]);
        let round = |v: f64| (v * 1000.0).round() / 1000.0;
        objects.push(Object {
            id,
            label: label.clone(),
            color,
            min: [round(clamp(lo[0], 0)), round(clamp(lo[1], 1))],
            max: [round(clamp(hi[0], 0)), round(clamp(hi[1], 1))],
            height: Some(round(hi[2].max(0.0))),
            confidence: Some(round(map.object_confidence(i as u32).clamp(0.0, 1.0))),
            passable: *opt
                .passable
                .get(&label)
                .or_else(|| {
                    opt.passable
                        .get(&coplan_core::lexicon::canonical_phrase(&label))
                })
                .unwrap_or(&opt.default_passable),
            embedding: o.embedding.clone(),
        });
    }
    Scene {
        arena: opt.arena,
        resolution: opt.resolution,
        robot: opt.robot,
        safety_margin: opt.safety_margin,
        objects,
    }
}
