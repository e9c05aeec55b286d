//! The 3D Gaussian semantic map and its recursive fusion (the paper's "3D Semantic Map
//! Representation", "Recursive Semantic Fusion" and "Object Localization and Outlier
//! Mitigation").
//!
//! Back-projected depth points are merged into Gaussians kept in a voxel hash: each Gaussian
//! accumulates the mean and covariance of its points (its opacity grows with the number of
//! points), and carries a semantic object id, a confidence in [0, 1] and, through its object, a
//! feature embedding (embeddings are stored once per object and shared by its Gaussians: 500 k
//! copies of a 256-float vector would not fit the frame budget). Rendering the map into a camera
//! (splatting each Gaussian as a disk with a z-buffer) gives the depth and object images used to
//! validate associations and to gate fusion.
//!
//! One concept per file: [`frame`] is a frame as fusion takes it (`median` its in-mask median
//! filter), [`render`] the splatting, `integrate` the phases that add a frame's evidence
//! (association, geometry, label fusion, points), `lifecycle` what the map does to objects
//! beyond that (negative evidence, duplicate merging), [`freespace`] the floor seen free that no
//! merge may cover, `buffers` the per-thread scratch. This file holds the map's data and
//! [`Map::fuse`], the list of phases in order.

mod buffers;
pub mod frame;
pub mod freespace;
mod integrate;
mod lifecycle;
mod median;
pub mod render;

use rustc_hash::FxHashMap;

use crate::geometry::{Camera, V3};
use buffers::{give_back, take_buffers, Run};
pub use frame::{smooth_in_masks, Detection, FrameData, FrameRef};
pub use render::Render;
use render::Splat;

/// No object.
pub const NO_OBJECT: u32 = u32::MAX;

/// A point of no object that the floor cut classified as floor (in a frame's voxel runs only;
/// it enters its Gaussian as [`NO_OBJECT`] and counts as floor seen free).
pub(crate) const FLOOR: u32 = u32::MAX - 1;

/// Depth noise (σ of the floor fit's residuals, metres) above which masks are median-filtered.
pub const SMOOTH_ABOVE_SIGMA: f64 = 0.008;

/// Cap on a Gaussian's accumulated fusion weight: each agreeing observation of full weight moves
/// its confidence at least 1/(1 + MAX_WEIGHT) of the way to the detector's score.
pub const MAX_WEIGHT: f32 = 4.0;

/// Fusion parameters (defaults from the paper where it gives them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// Voxel edge, metres (default 0.04).
    pub voxel: f64,
    /// Depth-continuity gate for label fusion, metres (the paper's Δz = 0.05).
    pub delta_z: f64,
    /// Confidence decay on a label conflict (the paper's γ = 0.85).
    pub decay: f64,
    /// Minimum semantic similarity for an association candidate (default 0.5).
    pub min_similarity: f64,
    /// Minimum mask overlap with the candidate's rendered pixels (default 0.2).
    pub min_overlap: f64,
    /// Overlap at which a detection joins an object whatever its label (a conflicting
    /// observation of the same physical object), default 0.5.
    pub strong_overlap: f64,
    /// Least distance from the floor plane for a point to belong to an object, metres (default
    /// 0.02; widened to 2.5 σ of the floor fit's residuals when the depth is noisier).
    pub floor: f64,
    /// Share of points kept per axis when computing object bounds (the paper's 92 %).
    pub keep: f64,
    /// Frames an object must be detected in before it enters the scene (default 2).
    pub min_frames: u32,
    /// Existence log-odds added per detection (default 1.0).
    pub hit: f32,
    /// Existence log-odds removed per frame that sees the object's region, unoccluded, and does
    /// not detect it (default 0.7).
    pub miss: f32,
    /// Rendered, visible pixels an object needs in a frame for a missed detection to count
    /// against it (default 150).
    pub min_visible: usize,
    /// Radius of the median filter applied to the depth inside each detection's mask when the
    /// frame's depth is noisy (the floor fit's σ above [`SMOOTH_ABOVE_SIGMA`]), pixels (default
    /// 2: 5 × 5; 0 turns it off). Only pixels of the same mask are mixed, so object edges stay
    /// sharp.
    pub smooth: usize,
    /// Whether each frame's pose is corrected against the map before fusion
    /// ([`crate::register`], default on; off: the poses are trusted as given).
    pub register: bool,
    /// The input poses' stated uncertainty: registration accepts corrections within 3 σ.
    pub pose_sigma: crate::register::PoseSigma,
    /// The depth sensor's noise model σ(z) = a + b·z² metres (default a = 0.0012, b = 0.0019:
    /// a structured-light or stereo sensor, Nguyen et al. 2012). The frame's own noise, measured
    /// by the floor fit, replaces it when larger.
    pub sensor_noise: (f64, f64),
    /// Geometry gate: a mask pixel belongs to its object's rendered surface when its depth is
    /// within `surface_gate + 3 σ(z)` of it (default 0.15 m: voxel spread and the object's
    /// thickness along the ray), and a pixel of a new object when within `extent_gate + 3 σ(z)`
    /// of the mask's median depth (default 0.85 m: the object's depth extent).
    pub surface_gate: f64,
    /// See [`Params::surface_gate`].
    pub extent_gate: f64,
    /// Same-label pieces separated by more than this (metres) never merge: 2 × (robot radius +
    /// safety margin), the gap the robot passes through (default 0.7 = 2 × (0.25 + 0.1),
    /// [`crate::SceneOptions`]' defaults).
    pub max_merge_gap: f64,
}

impl Params {
    /// The depth noise σ at range `z` (metres), at least `measured` (the frame's floor fit).
    pub fn sigma(&self, z: f64, measured: f64) -> f64 {
        (self.sensor_noise.0 + self.sensor_noise.1 * z * z).max(measured)
    }
}

impl Default for Params {
    fn default() -> Self {
        Params {
            voxel: 0.04,
            delta_z: 0.05,
            decay: 0.85,
            min_similarity: 0.5,
            min_overlap: 0.2,
            strong_overlap: 0.5,
            floor: 0.02,
            keep: 0.92,
            min_frames: 2,
            hit: 1.0,
            miss: 0.7,
            min_visible: 150,
            smooth: 2,
            register: true,
            pose_sigma: crate::register::PoseSigma::default(),
            sensor_noise: (0.0012, 0.0019),
            surface_gate: 0.15,
            extent_gate: 0.85,
            max_merge_gap: 0.7,
        }
    }
}

/// One Gaussian of the map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gaussian {
    sum: V3,
    sq: [f64; 6],
    /// Points merged.
    pub n: u32,
    /// Semantic object id, or [`NO_OBJECT`].
    pub object: u32,
    votes: u32,
    /// Confidence of its label, in [0, 1].
    pub confidence: f32,
    weight: f32,
}

/// The points of a Gaussian that voted for its current object only (the floor or background
/// points sharing its voxel are left out of the object's extent). Kept beside the Gaussians, not
/// in them: rendering streams every Gaussian once per frame and needs none of this.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ObjectMoments {
    sum: V3,
    /// Per-axis sums of squares (the extents need only the variances).
    sq: V3,
    n: u32,
    /// The points' least and greatest coordinates per axis.
    lo: V3,
    /// See `lo`.
    hi: V3,
}

impl ObjectMoments {
    /// The points' least and greatest coordinates per axis (`None` without any).
    pub fn range(&self) -> Option<(V3, V3)> {
        (self.n > 0).then_some((self.lo, self.hi))
    }

    /// The mean and per-axis variance of the points (`None` without any).
    pub fn get(&self) -> Option<(V3, V3)> {
        if self.n == 0 {
            return None;
        }
        let n = self.n as f64;
        let m = [self.sum[0] / n, self.sum[1] / n, self.sum[2] / n];
        let var = [
            self.sq[0] / n - m[0] * m[0],
            self.sq[1] / n - m[1] * m[1],
            self.sq[2] / n - m[2] * m[2],
        ];
        Some((m, var))
    }
}

impl Gaussian {
    /// The mean.
    pub fn mean(&self) -> V3 {
        let n = self.n.max(1) as f64;
        [self.sum[0] / n, self.sum[1] / n, self.sum[2] / n]
    }

    /// The covariance `[xx, xy, xz, yy, yz, zz]`.
    pub fn covariance(&self) -> [f64; 6] {
        let n = self.n.max(1) as f64;
        let m = self.mean();
        let idx = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];
        let mut c = [0.0; 6];
        for (k, (i, j)) in idx.iter().enumerate() {
            c[k] = self.sq[k] / n - m[*i] * m[*j];
        }
        c
    }

    /// Opacity from the evidence: 1 − exp(−n/3).
    pub fn opacity(&self) -> f64 {
        1.0 - (-(self.n as f64) / 3.0).exp()
    }
}

/// An object of the map.
#[derive(Debug, Clone, PartialEq)]
pub struct MapObject {
    /// Label votes (label, accumulated score), in first-seen order.
    pub votes: Vec<(String, f64)>,
    /// Mean embedding of its detections, if they had any.
    pub embedding: Option<Vec<f32>>,
    embed_n: u32,
    /// Sum of RGB colours of its pixels, and their count.
    pub colour: ([f64; 3], u64),
    /// Frames it was detected in.
    pub observations: u32,
    /// Frames that saw its region, unoccluded, without detecting it.
    pub misses: u32,
    /// Existence log-odds: raised by detections, lowered by misses.
    pub existence: f32,
}

impl MapObject {
    fn empty() -> MapObject {
        MapObject {
            votes: Vec::new(),
            embedding: None,
            embed_n: 0,
            colour: ([0.0; 3], 0),
            observations: 0,
            misses: 0,
            existence: 0.0,
        }
    }

    /// Whether the evidence says it is there: detected in at least `min_frames` frames and more
    /// evidence for than against.
    pub fn confirmed(&self, params: &Params) -> bool {
        self.observations >= params.min_frames && self.existence > 0.0
    }

    /// The label with the most accumulated detector score.
    pub fn label(&self) -> &str {
        let mut best: Option<&(String, f64)> = None;
        for v in &self.votes {
            if best.is_none_or(|b| v.1 > b.1) {
                best = Some(v);
            }
        }
        best.map_or("", |b| b.0.as_str())
    }
}

/// The map.
#[derive(Debug, Clone)]
pub struct Map {
    /// Parameters.
    pub params: Params,
    /// The Gaussians.
    pub gaussians: crate::paged::Paged<Gaussian>,
    /// The moments of each Gaussian's object points, by Gaussian index, for the Gaussians that
    /// ever held an object (a small share of the map: floor and walls have none).
    pub moments: FxHashMap<u32, ObjectMoments>,
    /// Per Gaussian, what rendering reads: kept up to date by every merge, so a frame's render
    /// streams 16 bytes per Gaussian instead of its sums (a third of a frame's time went there).
    splats: crate::paged::Paged<Splat>,
    index: crate::voxels::VoxelIndex,
    /// The objects.
    pub objects: Vec<MapObject>,
    /// The floor seen free.
    pub free: freespace::FreeFloor,
    /// Pairs of objects one detection saw as one (its object, another mostly covered), for
    /// [`Map::merge_duplicates`] to join.
    joins: Vec<(u32, u32)>,
}

/// Cosine similarity of two vectors (0 for mismatched or zero vectors).
pub fn cosine(a: &[f32], b: &[f32]) -> f64 {
    if a.len() != b.len() || a.is_empty() {
        return 0.0;
    }
    let (mut ab, mut aa, mut bb) = (0.0f64, 0.0f64, 0.0f64);
    for (x, y) in a.iter().zip(b) {
        ab += (*x as f64) * (*y as f64);
        aa += (*x as f64).powi(2);
        bb += (*y as f64).powi(2);
    }
    if aa == 0.0 || bb == 0.0 {
        0.0
    } else {
        ab / (aa.sqrt() * bb.sqrt())
    }
}

/// Label similarity through the one lexicon ([`coplan_core::lexicon::label_similarity`]): the
/// dialogue's synonyms are perception's synonyms.
pub fn label_similarity(a: &str, b: &str) -> f64 {
    coplan_core::lexicon::label_similarity(a, b)
}

/// What fusing one frame did (for logs and tests).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FuseReport {
    /// Per detection: the object it joined (or created), and whether it was new.
    pub associations: Vec<(u32, bool)>,
    /// Pixels whose label agreed with the map, and pixels that conflicted.
    pub agree: usize,
    /// See `agree`.
    pub conflict: usize,
    /// The Gaussians whose confidence a conflict decayed, ascending.
    pub conflicted: Vec<u32>,
    /// Objects whose region this frame saw without detecting them.
    pub missed: Vec<u32>,
    /// The floor plane fitted to this frame, if one was found.
    pub floor: Option<crate::floor::Plane>,
    /// The pose correction against the map.
    pub registration: crate::register::Registration,
}

/// What one call of [`Map::fuse`] collects across its phases.
struct Scratch {
    /// Per pixel, the object the frame assigns it to.
    pixel_object: Vec<u32>,
    /// Queued label-fusion steps: (pixel, object, weight).
    fuse_ops: Vec<(usize, u32, f32)>,
    /// Per associated detection: its object, label and score.
    detections: Vec<(u32, String, f64)>,
}

impl Map {
    /// An empty map.
    pub fn new(params: Params) -> Map {
        Map {
            params,
            gaussians: crate::paged::Paged::new(),
            moments: FxHashMap::default(),
            splats: crate::paged::Paged::new(),
            index: crate::voxels::VoxelIndex::new(),
            objects: Vec::new(),
            free: freespace::FreeFloor::default(),
            joins: Vec::new(),
        }
    }

    /// Whether `p`'s own voxel holds a surface Gaussian (of at least 5 points): one lookup, for
    /// telling quickly whether a view overlaps the map at all.
    pub fn surface_in_voxel(&self, p: V3) -> bool {
        self.index.get(self.key(p)).is_some_and(|gi| {
            let g = &self.gaussians[gi as usize];
            g.n >= 5 && crate::register::surface_normal(g.covariance()).is_some()
        })
    }

    /// The mean and surface normal of the nearest Gaussian to `p` among its voxel and the 26
    /// around it, within `max_d` metres (Gaussians of at least 5 points on a surface only).
    pub fn nearest_surface(&self, p: V3, _voxel: f64, max_d: f64) -> Option<(V3, V3)> {
        let (kx, ky, kz) = self.key(p);
        let mut best: Option<(f64, u32)> = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(gi) = self.index.get((kx + dx, ky + dy, kz + dz)) {
                        let g = &self.gaussians[gi as usize];
                        if g.n < 5 {
                            continue;
                        }
                        let m = g.mean();
                        let d2 =
                            (m[0] - p[0]).powi(2) + (m[1] - p[1]).powi(2) + (m[2] - p[2]).powi(2);
                        if d2 <= max_d * max_d && best.is_none_or(|(b, _)| d2 < b) {
                            best = Some((d2, gi));
                        }
                    }
                }
            }
        }
        let g = &self.gaussians[best?.1 as usize];
        let n = crate::register::surface_normal(g.covariance())?;
        Some((g.mean(), n))
    }

    fn key(&self, p: V3) -> (i32, i32, i32) {
        let v = self.params.voxel;
        (
            (p[0] / v).floor() as i32,
            (p[1] / v).floor() as i32,
            (p[2] / v).floor() as i32,
        )
    }

    /// Adds one point, optionally belonging to `object` with confidence `conf`; returns the
    /// Gaussian's index.
    pub fn insert_point(&mut self, p: V3, object: u32, conf: f32) -> u32 {
        let mut run = Run::default();
        run.add(p);
        let gi = self.merge_run(self.key(p), &run, object, conf);
        self.update_splat(gi);
        gi
    }

    /// Recomputes Gaussian `gi`'s splat after its points changed.
    fn update_splat(&mut self, gi: u32) {
        let g = &self.gaussians[gi as usize];
        self.splats[gi as usize] = Splat::of(g.n, g.sum, &g.sq, self.params.voxel);
    }

    /// Merges `run` (points of one voxel, all voting for `object`) into that voxel's Gaussian;
    /// the same as inserting the points one by one.
    fn merge_run(&mut self, key: (i32, i32, i32), run: &Run, object: u32, conf: f32) -> u32 {
        let gi = self.gaussian_of(key);
        self.merge_into(gi, run, object, conf);
        gi
    }

    /// The Gaussian of voxel `key`, made (empty) if the voxel has none.
    fn gaussian_of(&mut self, key: (i32, i32, i32)) -> u32 {
        let next = self.gaussians.len() as u32;
        let (gi, new) = self.index.get_or_insert(key, next);
        if new {
            self.gaussians.push(Gaussian {
                sum: [0.0; 3],
                sq: [0.0; 6],
                n: 0,
                object: NO_OBJECT,
                votes: 0,
                confidence: 0.0,
                weight: 0.0,
            });
            self.splats.push(Splat::default());
        }
        gi
    }

    /// Merges `run` into Gaussian `gi`.
    fn merge_into(&mut self, gi: u32, run: &Run, object: u32, conf: f32) {
        let g = &mut self.gaussians[gi as usize];
        g.n += run.n;
        for (s, v) in g.sum.iter_mut().zip(run.sum) {
            *s += v;
        }
        for (a, b) in g.sq.iter_mut().zip(run.sq) {
            *a += b;
        }
        // Majority vote on the object id (Boyer–Moore, `run.n` votes at once): a few stray
        // pixels do not relabel a Gaussian.
        if object != NO_OBJECT {
            let c = run.n;
            if g.object == object {
                g.votes += c;
                let om = self.moments.entry(gi).or_default();
                buffers::widen(&mut om.lo, &mut om.hi, om.n, run.lo, run.hi);
                om.n += run.n;
                for (s, v) in om.sum.iter_mut().zip(run.sum) {
                    *s += v;
                }
                for (a, b) in om.sq.iter_mut().zip([run.sq[0], run.sq[3], run.sq[5]]) {
                    *a += b;
                }
            } else if c <= g.votes {
                g.votes -= c;
            } else {
                g.object = object;
                g.votes = c - g.votes;
                g.confidence = conf;
                g.weight = 1.0;
                self.moments.insert(
                    gi,
                    ObjectMoments {
                        sum: run.sum,
                        sq: [run.sq[0], run.sq[3], run.sq[5]],
                        n: run.n,
                        lo: run.lo,
                        hi: run.hi,
                    },
                );
            }
        }
    }

    /// Splats the map into `camera`: each Gaussian with at least 2 points is a disk of radius
    /// 1.5 σ (σ from its covariance, at least a quarter voxel) at its mean's depth.
    pub fn render(&self, camera: &Camera) -> Render {
        let mut r = render::render_into(&self.splats, camera, (Vec::new(), Vec::new())).0;
        self.see_objects(&mut r, Vec::new());
        r
    }

    /// Fuses one frame, in the paper's order: per detection, association (semantic similarity,
    /// then validation against the rendered reprojection), the object's statistics and the
    /// geometry assignment of its pixels; then recursive label fusion gated by depth continuity
    /// and weighted by the mask's distance transform; then the frame's points into the
    /// Gaussians.
    pub fn fuse(&mut self, frame: &FrameData) -> FuseReport {
        if !self.params.register {
            return self.fuse_as_given(frame);
        }
        let (pose, reg) = crate::register::register(&*self, frame, self.params.pose_sigma);
        let mut view = frame.view();
        if reg.applied {
            view.camera = crate::geometry::Camera::new(frame.camera.k, pose);
        }
        let mut report = self.fuse_view(view);
        report.registration = reg;
        report
    }

    /// [`Map::fuse`] at the frame's pose as given, without registration (poses trusted, or
    /// corrected beforehand against another map).
    pub fn fuse_as_given(&mut self, frame: &FrameData) -> FuseReport {
        self.fuse_view(frame.view())
    }

    /// [`Map::fuse_as_given`] of a frame as borrowed, at its camera.
    fn fuse_view(&mut self, frame_in: FrameRef) -> FuseReport {
        let (w, h) = (
            frame_in.camera.k.width as usize,
            frame_in.camera.k.height as usize,
        );
        let mut report = FuseReport::default();
        let mut scratch = Scratch {
            pixel_object: vec![NO_OBJECT; w * h],
            fuse_ops: Vec::new(),
            detections: Vec::new(),
        };
        let mut buffers = take_buffers();
        let zbuf = std::mem::take(&mut buffers.zbuf);
        let (mut render, spare) = render::render_into(&self.splats, &frame_in.camera, zbuf);
        self.see_objects(&mut render, std::mem::take(&mut buffers.objects));
        // The floor's fit residuals measure this frame's depth noise: smooth only noisy depth
        // (on clean depth the median rounds corners and edges for nothing).
        let floor = crate::floor::fit(&frame_in, self.params.floor);
        let noisy = floor.is_some_and(|f| f.sigma > SMOOTH_ABOVE_SIGMA);
        let smoothed;
        let frame = if noisy && self.params.smooth > 0 && !frame_in.detections.is_empty() {
            smoothed = smooth_in_masks(&frame_in, self.params.smooth);
            FrameRef {
                depth: &smoothed,
                ..frame_in
            }
        } else {
            frame_in
        };
        // What each detection needs that does not depend on the map (its valid pixels, their
        // median depth, the mask's distance transform) is computed on both cores first; the
        // association and updates then run in order, as the paper's loop does.
        let prepared = frame::prepare_detections(&frame);
        let shown = if frame.detections.is_empty() {
            Vec::new()
        } else {
            self.shown_boxes(&render, &frame.camera)
        };
        for (d, prep) in frame.detections.iter().zip(&prepared) {
            let Some(prep) = prep else {
                continue;
            };
            let measured = floor.map_or(0.0, |f| f.sigma);
            let (obj, new) = self.associate(d, &prep.pixels, &frame, &render, &shown, measured);
            report.associations.push((obj, new));
            scratch.detections.push((obj, d.label.clone(), d.score));
            self.observe(obj, d, &prep.pixels, &frame);
            self.assign_pixels(obj, new, prep, &frame, &render, measured, &mut scratch);
        }
        self.fuse_labels(&render, &scratch, &mut report);
        self.negative_evidence(&frame_in, &render, &scratch, &mut report);
        report.floor = floor;
        self.add_points(&frame, &scratch, floor, &mut buffers.runs);
        (buffers.zbuf, buffers.objects) = ((render.pixels, spare), render.objects);
        give_back(buffers);
        report
    }

    /// The mean confidence of the Gaussians at these indices (indices past the map's end are
    /// skipped; 0 when none exists).
    pub fn confidence_of(&self, gaussians: &[u32]) -> f64 {
        let c: Vec<f64> = gaussians
            .iter()
            .filter_map(|&g| self.gaussians.get(g as usize))
            .map(|g| g.confidence as f64)
            .collect();
        if c.is_empty() {
            0.0
        } else {
            c.iter().sum::<f64>() / c.len() as f64
        }
    }

    /// The mean confidence of an object's Gaussians.
    pub fn object_confidence(&self, o: u32) -> f64 {
        let (mut s, mut n) = (0.0, 0usize);
        for g in &self.gaussians {
            if g.object == o {
                s += g.confidence as f64;
                n += 1;
            }
        }
        if n == 0 {
            0.0
        } else {
            s / n as f64
        }
    }

    /// An object's axis-aligned bounds from its Gaussians ([`crate::extent::robust_bounds`]:
    /// per-Gaussian extents, outlier removal, the paper's trimming, density-based extension);
    /// `None` with fewer than 3 Gaussians.
    pub fn object_bounds(&self, o: u32) -> Option<(V3, V3)> {
        let v = self.params.voxel;
        let samples: Vec<crate::extent::Sample> = self
            .gaussians
            .iter()
            .enumerate()
            .filter(|(_, g)| g.object == o && g.n >= 1)
            .filter_map(|(i, _)| {
                let om = self.moments.get(&(i as u32))?;
                let (m, var) = om.get()?;
                let (p_lo, p_hi) = om.range()?;
                let key = self.key(m);
                let cell = [key.0, key.1, key.2];
                let mut lo = [0.0; 3];
                let mut hi = [0.0; 3];
                for a in 0..3 {
                    let half = 3f64.sqrt() * var[a].max(0.0).sqrt();
                    let (c0, c1) = (cell[a] as f64 * v, (cell[a] + 1) as f64 * v);
                    // The tighter of the even-spread range and the points' own: a voxel
                    // holding a face and a few points of a side is not spread evenly.
                    lo[a] = (m[a] - half).max(c0).max(p_lo[a]);
                    hi[a] = (m[a] + half).min(c1).min(p_hi[a]);
                }
                Some(crate::extent::Sample {
                    key,
                    mean: m,
                    lo,
                    hi,
                    weight: om.n as f64,
                })
            })
            .collect();
        if samples.len() < 3 {
            return None;
        }
        let bounds = crate::extent::robust_bounds(&samples, self.params.keep, v)?;
        Some(self.thicken(o, bounds))
    }

    /// An object's bounds grown on their thin horizontal axis to its label's prior thickness
    /// ([`crate::thickness`]), away from the floor seen free beside it (a strip as deep as the
    /// prior plus a voxel, the first voxel beside the face left out: its floor is seen up to
    /// the face).
    fn thicken(&self, o: u32, bounds: (V3, V3)) -> (V3, V3) {
        let least = self
            .objects
            .get(o as usize)
            .map_or(0.0, |obj| crate::thickness::prior(obj.label()));
        if least <= 0.0 {
            return bounds;
        }
        let v = self.params.voxel;
        let (lo, hi) = bounds;
        crate::thickness::thicken(bounds, least, |axis, side| {
            let mut f = ([lo[0], lo[1]], [hi[0], hi[1]]);
            f.0[axis] -= v;
            f.1[axis] += v;
            self.free.beside(f, axis, side, least + v, v)
        })
    }
}

impl crate::register::Surfaces for Map {
    fn voxel(&self) -> f64 {
        self.params.voxel
    }

    fn len(&self) -> usize {
        self.gaussians.len()
    }

    fn surface_in_voxel(&self, p: V3) -> bool {
        Map::surface_in_voxel(self, p)
    }

    fn nearest_surface(&self, p: V3, max_d: f64) -> Option<(V3, V3)> {
        Map::nearest_surface(self, p, self.params.voxel, max_d)
    }
}

#[cfg(test)]
mod tests;
