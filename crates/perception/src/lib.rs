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
//! let build = build_map(std::path::Path::new("frames/"), Default::default(), &Default::default())
//!     .unwrap();
//! for w in &build.warnings {
//!     eprintln!("warning: {w}");
//! }
//! let scene = map_to_scene(&build.map, &SceneOptions::default());
//! println!("{}", scene.to_json());
//! ```

pub mod colour;
pub mod detections;
mod error;
pub mod eval;
pub mod extent;
pub mod floor;
pub mod geometry;
pub mod io;
pub mod map;
pub mod paged;
pub mod register;
pub mod retrieval;
pub mod sequence;
pub mod synthetic;
pub mod thickness;
pub mod voxels;

use std::collections::BTreeMap;
use std::path::Path;

use coplan_core::{Object, Rect, Robot, Scene};

pub use error::PerceptionError;
pub use map::{cosine, Map, Params};

/// A fused sequence: the map, each fused frame's report, and what the input looked wrong in.
#[derive(Debug)]
pub struct Build {
    /// The map.
    pub map: Map,
    /// Per fused frame, the fusion report.
    pub reports: Vec<map::FuseReport>,
    /// Warnings about the input (poses that do not see the arena, a depth scale that looks
    /// wrong, frames skipped), each once with the frames it concerns.
    pub warnings: Vec<String>,
    /// The layout read.
    pub layout: sequence::Layout,
}

fn list_frames(names: &[String]) -> String {
    let shown: Vec<&str> = names.iter().take(4).map(String::as_str).collect();
    let more = if names.len() > 4 {
        format!(" and {} more", names.len() - 4)
    } else {
        String::new()
    };
    format!("{}{more}", shown.join(", "))
}

/// Fuses every frame of a sequence folder (any layout [`sequence::Sequence`] reads), in time
/// order.
pub fn build_map(
    dir: &Path,
    params: Params,
    opts: &sequence::LoadOptions,
) -> Result<Build, PerceptionError> {
    let seq = sequence::Sequence::open(dir, *opts)?;
    // Frames are registered against the map fused so far ([`Map::fuse`]), a correction kept
    // only when it fits clearly better than the pose as given.
    let mut m = Map::new(params);
    let mut reports = Vec::new();
    let mut checks = Checks::default();
    for (i, f) in seq.frames.iter().enumerate() {
        let Some(frame) = seq.load(i)? else {
            checks.invalid.push(f.name.clone());
            continue;
        };
        checks.frame(&seq, &f.name, &frame);
        reports.push(m.fuse(&frame));
        m.merge_duplicates();
    }
    // A depth scale that is off shows as frames seeing outside too; its own warning names it.
    if checks.hopeless.len() * 2 > checks.loaded && checks.depth_plausible() {
        return Err(PerceptionError::file(
            dir,
            format!(
                "{} of {} frames see mostly outside the arena under every reading of their \
                 poses (quaternion order, direction, camera axes): the likely cause is a world \
                 frame that is not z up with the floor at z = 0, an --arena that is not where \
                 the frames were taken, or a wrong --depth-scale ({})",
                checks.hopeless.len(),
                checks.loaded,
                list_frames(&checks.hopeless)
            ),
        ));
    }
    let mut warnings = seq.warnings.clone();
    warnings.extend(checks.warnings(&seq));
    Ok(Build {
        map: m,
        reports,
        warnings,
        layout: seq.layout,
    })
}

/// What the input checks noticed across the frames.
#[derive(Default)]
struct Checks {
    loaded: usize,
    /// Frames that see mostly outside the arena under every reading of their pose.
    hopeless: Vec<String>,
    invalid: Vec<String>,
    blind: Vec<String>,
    fixes: BTreeMap<String, Vec<String>>,
    medians: Vec<f64>,
}

impl Checks {
    /// Checks one frame's depth and pose.
    fn frame(&mut self, seq: &sequence::Sequence, name: &str, frame: &map::FrameData) {
        let mut valid: Vec<f32> = frame
            .depth
            .iter()
            .step_by(7)
            .copied()
            .filter(|d| *d > 0.0)
            .collect();
        if !valid.is_empty() {
            let mid = valid.len() / 2;
            self.medians
                .push(*valid.select_nth_unstable_by(mid, f32::total_cmp).1 as f64);
        }
        self.loaded += 1;
        if let Some(check) = seq.check_pose(frame) {
            if check.best < 0.5 {
                self.hopeless.push(name.to_string());
            }
            match check.better {
                Some((flag, _)) => self.fixes.entry(flag).or_default().push(name.to_string()),
                None if check.seen < 0.5 => self.blind.push(name.to_string()),
                None => {}
            }
        }
    }

    /// Whether the median depth (of the frames' medians) is within 0.1–20 m.
    fn depth_plausible(&self) -> bool {
        let mut m = self.medians.clone();
        m.sort_by(f64::total_cmp);
        m.get(m.len() / 2).is_none_or(|d| (0.1..=20.0).contains(d))
    }

    /// The warnings, in a fixed order.
    fn warnings(mut self, seq: &sequence::Sequence) -> Vec<String> {
        let mut warnings = Vec::new();
        if !self.invalid.is_empty() {
            warnings.push(format!(
                "{} frame(s) skipped, their poses are not finite (lost tracking): {}",
                self.invalid.len(),
                list_frames(&self.invalid)
            ));
        }
        for (flag, frames) in &self.fixes {
            warnings.push(format!(
                "{} frame(s) see mostly outside the arena as their poses are read, but inside it \
                 with {flag}: {}",
                frames.len(),
                list_frames(frames)
            ));
        }
        if !self.blind.is_empty() {
            warnings.push(format!(
                "{} frame(s) see mostly outside the arena (check the poses and --arena): {}",
                self.blind.len(),
                list_frames(&self.blind)
            ));
        }
        if !self.medians.is_empty() {
            self.medians.sort_by(f64::total_cmp);
            let med = self.medians[self.medians.len() / 2];
            if !(0.1..=20.0).contains(&med) {
                warnings.push(format!(
                    "the median depth is {med:.2} m at {} units per metre: is --depth-scale right? \
                     (1000 for millimetres, 5000 for TUM RGB-D, 1 for metres)",
                    seq.depth_scale()
                ));
            }
        }
        warnings
    }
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
    /// Whether an object's height is never under its kind's default (default true): what a
    /// camera saw of a top is a lower bound on it (a top above the view, or hidden), and the
    /// planner flies over an object only when its top is low enough, so the safe reading takes
    /// the kind's height where the seen top is lower. False: the seen top alone, which lets the
    /// robot hover over a person seen lying (0.3 m) or an object of a kind the lexicon does not
    /// know (2 m by default), and trusts that the whole top was seen.
    pub kind_height_floor: bool,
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
            kind_height_floor: true,
        }
    }
}

/// The least height a perceived object of `label` is written with: its kind's default height
/// unless [`SceneOptions::kind_height_floor`] is off, then 0.
fn height_floor(opt: &SceneOptions, label: &str) -> f64 {
    if opt.kind_height_floor {
        coplan_core::approach::default_height(label)
    } else {
        0.0
    }
}

/// The colour name of an object's mean RGB (0–255), read so that shading does not change it.
///
/// A face turned from the light is a darker shade of the same colour: a blue box's sides
/// average (15, 30, 90), which is nearer black than blue in plain RGB distance, and a yellow
/// box's (70, 64, 13) is nearer brown. So a clearly coloured mean (saturation
/// (max − min) / max of at least [`CHROMATIC_SATURATION`], and brighter than [`TOO_DARK`]) is
/// named by the lexicon's coloured entry nearest to it once both are scaled to the same
/// brightness (their largest channel), and a grey-ish or too dark one by the nearest of the
/// lexicon's greys (black, grey, silver, white) in plain RGB distance: never a hue it may not
/// have (a dark grey is nearer brown than grey in plain distance).
pub fn colour_name(rgb: [f64; 3]) -> &'static str {
    let hi = rgb.iter().copied().fold(f64::MIN, f64::max);
    let coloured = hi > TOO_DARK && saturation(rgb) >= CHROMATIC_SATURATION;
    // Coloured: compare chromaticities (each scaled to its brightest channel); grey: plain RGB.
    let view = |c: [f64; 3]| {
        let m = c.iter().copied().fold(f64::MIN, f64::max).max(1e-9);
        if coloured {
            c.map(|v| v / m)
        } else {
            c
        }
    };
    let seen = view(rgb);
    let dist = |c: &[f64; 3]| {
        let u = view(*c);
        (0..3).map(|i| (u[i] - seen[i]).powi(2)).sum::<f64>()
    };
    coplan_core::lexicon::COLOURS
        .iter()
        .filter(|(_, c)| (saturation(*c) >= CHROMATIC_SATURATION) == coloured)
        .min_by(|a, b| dist(&a.1).total_cmp(&dist(&b.1)))
        .map_or("grey", |c| c.0)
}

/// (max − min) / max of the channels; 0 for black.
fn saturation(c: [f64; 3]) -> f64 {
    let (h, l) = (c[0].max(c[1]).max(c[2]), c[0].min(c[1]).min(c[2]));
    if h > 0.0 {
        (h - l) / h
    } else {
        0.0
    }
}

/// The least saturation, (max − min) / max of the channels, of a colour named by its hue
/// ([`colour_name`]); below it a colour is named by brightness among the greys.
pub const CHROMATIC_SATURATION: f64 = 0.3;

/// The brightest channel (0–255) below which a colour is too dark to name by hue: black.
pub const TOO_DARK: f64 = 30.0;

/// An id stem from a label: lower-case words joined by hyphens ("Cardboard box" →
/// "cardboard-box"), anything but letters and digits dropped.
pub fn slug(label: &str) -> String {
    let parts: Vec<String> = label
        .split(|c: char| !c.is_alphanumeric())
        .filter(|w| !w.is_empty())
        .map(|w| w.to_lowercase())
        .collect();
    if parts.is_empty() {
        "object".to_string()
    } else {
        parts.join("-")
    }
}

/// The scene the planner reads: one object per fused map object (footprint from the trimmed
/// bounds, height from the top, colour from the RGB pixels, confidence from its Gaussians),
/// dropping objects outside the arena or with too little evidence. Ids are the label's
/// [`slug`] and a count (`cardboard-box-0`).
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
        // The label as the detector phrased it, whitespace collapsed; an empty phrase is an
        // "object" (a scene needs a label to ground and an id to name it by).
        let label = match coplan_core::lexicon::words(o.label()).join(" ") {
            l if l.is_empty() => "object".to_string(),
            l => l,
        };
        let slug = slug(&label);
        let k = counts.entry(slug.clone()).or_default();
        let id = format!("{slug}-{k}");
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
            // The highest point seen is a lower bound on the top: by default never less than
            // the kind's height ([`SceneOptions::kind_height_floor`]).
            height: Some(round(hi[2].max(height_floor(opt, &label)))),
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
