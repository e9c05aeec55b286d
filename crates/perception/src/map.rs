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

use rustc_hash::FxHashMap;

use crate::geometry::{Camera, V3};

/// No object.
pub const NO_OBJECT: u32 = u32::MAX;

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
    /// ([`crate::register`], default on).
    pub register: bool,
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
            sensor_noise: (0.0012, 0.0019),
            surface_gate: 0.15,
            extent_gate: 0.85,
        }
    }
}

/// Point sums of consecutive pixels that fall into one voxel, merged with one hash lookup.
#[derive(Debug, Clone, Copy, Default)]
struct Run {
    sum: V3,
    sq: [f64; 6],
    n: u32,
}

impl Run {
    fn add(&mut self, p: V3) {
        for (s, v) in self.sum.iter_mut().zip(p) {
            *s += v;
        }
        let sq = [
            p[0] * p[0],
            p[0] * p[1],
            p[0] * p[2],
            p[1] * p[1],
            p[1] * p[2],
            p[2] * p[2],
        ];
        for (a, b) in self.sq.iter_mut().zip(sq) {
            *a += b;
        }
        self.n += 1;
    }

    /// Adds another run's points.
    fn join(&mut self, other: &Run) {
        for (s, v) in self.sum.iter_mut().zip(other.sum) {
            *s += v;
        }
        for (a, b) in self.sq.iter_mut().zip(other.sq) {
            *a += b;
        }
        self.n += other.n;
    }
}

/// `x.floor()` for pixel coordinates (|x| < 2⁶³), without the libm call the baseline x86-64
/// target makes for `floor` (no SSE4.1 rounding instruction): a tenth of the splatting time.
#[inline]
fn floor_fast(x: f64) -> f64 {
    let t = x as i64 as f64;
    if t > x {
        t - 1.0
    } else {
        t
    }
}

/// [`floor_fast`] in single precision, for splatting (|x| beyond 2³¹ saturates, which the
/// caller clamps to the image anyway).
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

/// A Gaussian as the renderer draws it: its mean and an isotropic σ (from the trace of its
/// covariance, clamped to a quarter voxel .. one voxel); σ = 0 for a Gaussian of fewer than two
/// points, which is not drawn.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Splat {
    mean: [f32; 3],
    sigma: f32,
}

impl Splat {
    fn of(g: &Gaussian, voxel: f64) -> Splat {
        if g.n < 2 {
            return Splat::default();
        }
        let inv = 1.0 / g.n as f64;
        let m = [g.sum[0] * inv, g.sum[1] * inv, g.sum[2] * inv];
        // Only the trace of the covariance is needed for an isotropic splat.
        let trace = (g.sq[0] + g.sq[3] + g.sq[5]) * inv - (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
        let sigma = (trace.max(0.0) / 3.0).sqrt().clamp(voxel / 4.0, voxel);
        Splat {
            mean: [m[0] as f32, m[1] as f32, m[2] as f32],
            sigma: sigma as f32,
        }
    }
}

/// A detection's map-independent data for one frame.
struct Prepared {
    /// Mask pixels with a valid depth.
    pixels: Vec<usize>,
    /// Their median depth.
    median: f32,
    /// The mask's distance transform.
    dt: crate::geometry::CroppedDistance,
    /// Its largest value over `pixels`, at least 1.
    max_dt: f32,
}

fn prepare(frame: &FrameData, d: &Detection) -> Option<Prepared> {
    let (w, h) = (
        frame.camera.k.width as usize,
        frame.camera.k.height as usize,
    );
    let pixels: Vec<usize> = (0..w * h)
        .filter(|&k| d.mask[k] && frame.depth[k] > 0.0 && frame.depth[k].is_finite())
        .collect();
    if pixels.is_empty() {
        return None;
    }
    let mut ds: Vec<f32> = pixels.iter().map(|&k| frame.depth[k]).collect();
    let mid = ds.len() / 2;
    let median = *ds.select_nth_unstable_by(mid, f32::total_cmp).1;
    let dt = crate::geometry::distance_transform_cropped(&d.mask, w, h);
    let max_dt = pixels
        .iter()
        .map(|&k| dt.get(k))
        .fold(0.0f32, f32::max)
        .max(1.0);
    Some(Prepared {
        pixels,
        median,
        dt,
        max_dt,
    })
}

/// [`prepare`] for every detection of the frame, in order, split over two threads.
fn prepare_detections(frame: &FrameData) -> Vec<Option<Prepared>> {
    let n = frame.detections.len();
    if n < 2 {
        return frame.detections.iter().map(|d| prepare(frame, d)).collect();
    }
    // Alternate detections between the threads: masks differ in size, neighbours less so.
    let (even, odd) = std::thread::scope(|sc| {
        let odd = sc.spawn(|| {
            frame
                .detections
                .iter()
                .skip(1)
                .step_by(2)
                .map(|d| prepare(frame, d))
                .collect::<Vec<_>>()
        });
        let even: Vec<_> = frame
            .detections
            .iter()
            .step_by(2)
            .map(|d| prepare(frame, d))
            .collect();
        (
            even,
            odd.join().expect("the preparing thread does not panic"),
        )
    });
    let mut out = Vec::with_capacity(n);
    let (mut e, mut o) = (even.into_iter(), odd.into_iter());
    for i in 0..n {
        out.push(if i % 2 == 0 { e.next() } else { o.next() }.flatten());
    }
    out
}

/// Consecutive back-projected pixels of one voxel voting for one object, with the voxel's
/// Gaussian as found before the frame (`u32::MAX`: none yet).
#[derive(Debug, Clone, Copy)]
struct VoxelRun {
    key: (i32, i32, i32),
    object: u32,
    run: Run,
    gaussian: u32,
    /// For a voxel without a Gaussian before the frame: the earlier run (of the same half) of the
    /// same voxel, whose Gaussian the merge reuses; `u32::MAX`: none.
    link: u32,
}

/// A splatting z-buffer: per pixel, depth and front Gaussian.
type ZBuffer = Vec<(f32, u32)>;

/// Per-frame scratch of [`Map::fuse`]: the two halves' voxel runs and the two splatting
/// z-buffers. At 640×480 that is about 13 MB, and fresh memory costs a page fault per 4 KiB on
/// first touch (measured: 3 300 faults and a quarter of a frame's time when every frame
/// allocated it), so it is kept per calling thread and reused across frames and maps (a map's
/// clone shares nothing with it, and two maps fused on one thread take turns).
#[derive(Default)]
struct FrameBuffers {
    runs: (Vec<VoxelRun>, Vec<VoxelRun>),
    zbuf: (ZBuffer, ZBuffer),
}

thread_local! {
    static FRAME_BUFFERS: std::cell::RefCell<FrameBuffers> =
        std::cell::RefCell::new(FrameBuffers::default());
}

/// Takes this thread's frame buffers (empty ones if a caller up the stack holds them).
fn take_buffers() -> FrameBuffers {
    FRAME_BUFFERS.with(|b| std::mem::take(&mut *b.borrow_mut()))
}

/// Returns frame buffers to this thread for the next frame.
fn give_back(buffers: FrameBuffers) {
    FRAME_BUFFERS.with(|b| *b.borrow_mut() = buffers);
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
}

impl ObjectMoments {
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

/// One detection as fusion sees it.
#[derive(Debug, Clone)]
pub struct Detection {
    /// Label text.
    pub label: String,
    /// Detector score in [0, 1].
    pub score: f64,
    /// Mask, row-major, same size as the depth image.
    pub mask: Vec<bool>,
    /// Optional embedding.
    pub embedding: Option<Vec<f32>>,
}

/// One frame as fusion sees it.
#[derive(Debug, Clone)]
pub struct FrameData {
    /// The camera.
    pub camera: Camera,
    /// Depth per pixel, metres (0 or non-finite: no reading).
    pub depth: Vec<f32>,
    /// Optional RGB per pixel.
    pub rgb: Option<Vec<[u8; 3]>>,
    /// Detections.
    pub detections: Vec<Detection>,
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
        self.splats[gi as usize] = Splat::of(&self.gaussians[gi as usize], self.params.voxel);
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
                    },
                );
            }
        }
    }

    /// Splats the map into `camera`: each Gaussian with at least 2 points is a disk of radius
    /// 1.5 σ (σ from its covariance, at least a quarter voxel) at its mean's depth.
    pub fn render(&self, camera: &Camera) -> Render {
        self.render_into(camera, (Vec::new(), Vec::new())).0
    }

    /// [`Map::render`] into the given buffers (their contents are overwritten): the render
    /// holds the first, the second is handed back for reuse.
    fn render_into(
        &self,
        camera: &Camera,
        (mut first, mut second): (ZBuffer, ZBuffer),
    ) -> (Render, ZBuffer) {
        let (w, h) = (camera.k.width as usize, camera.k.height as usize);
        // Two halves of the Gaussians splat on two threads into their own buffers; the merge
        // keeps the nearer depth and, on a tie, the lower index, exactly as one serial pass.
        let threads = std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .min(2);
        if threads < 2 || self.gaussians.len() < 20_000 {
            self.splat(camera, 0, self.gaussians.len(), &mut first);
        } else {
            let mid = self.gaussians.len() / 2;
            std::thread::scope(|sc| {
                let lower = sc.spawn(|| self.splat(camera, mid, self.gaussians.len(), &mut second));
                self.splat(camera, 0, mid, &mut first);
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
            },
            second,
        )
    }

    /// Splats Gaussians `from..to` into `zbuf` (resized to the image; +∞ depth where empty).
    fn splat(&self, camera: &Camera, from: usize, to: usize, zbuf: &mut ZBuffer) {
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
        for (gi, sp) in self.splats.range(from, to) {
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
            for py in y0 as usize..=y1 as usize {
                // The disk's span on this row: the pixels whose centre is within it, solved
                // for directly rather than tested one by one.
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
                    let nearer = z < px.0;
                    px.0 = if nearer { z } else { px.0 };
                    px.1 = if nearer { id } else { px.1 };
                }
            }
        }
    }

    fn similarity(&self, o: usize, d: &Detection) -> f64 {
        let obj = &self.objects[o];
        match (&obj.embedding, &d.embedding) {
            (Some(a), Some(b)) => cosine(a, b),
            _ => label_similarity(obj.label(), &d.label),
        }
    }

    /// The object whose Gaussian `render` shows at pixel `k`, or [`NO_OBJECT`].
    fn object_at(&self, render: &Render, k: usize) -> u32 {
        match render.gaussian(k) {
            u32::MAX => NO_OBJECT,
            g => self.gaussians[g as usize].object,
        }
    }

    /// Fuses one frame, in the paper's order: per detection, association (semantic similarity,
    /// then validation against the rendered reprojection), the object's statistics and the
    /// geometry assignment of its pixels; then recursive label fusion gated by depth continuity
    /// and weighted by the mask's distance transform; then the frame's points into the
    /// Gaussians.
    pub fn fuse(&mut self, frame: &FrameData) -> FuseReport {
        let (w, h) = (
            frame.camera.k.width as usize,
            frame.camera.k.height as usize,
        );
        let mut report = FuseReport::default();

        let mut scratch = Scratch {
            pixel_object: vec![NO_OBJECT; w * h],
            fuse_ops: Vec::new(),
            detections: Vec::new(),
        };
        let registered;
        let frame = if self.params.register {
            let (pose, reg) = crate::register::register(self, frame);
            report.registration = reg;
            if reg.applied {
                registered = FrameData {
                    camera: crate::geometry::Camera::new(frame.camera.k, pose),
                    ..frame.clone()
                };
                &registered
            } else {
                frame
            }
        } else {
            frame
        };
        let mut buffers = take_buffers();
        let (render, spare) = self.render_into(&frame.camera, std::mem::take(&mut buffers.zbuf));
        let smoothed;
        let frame_in = frame;
        // The floor's fit residuals measure this frame's depth noise: smooth only noisy depth
        // (on clean depth the median rounds corners and edges for nothing).
        let floor = crate::floor::fit(frame_in, self.params.floor);
        let noisy = floor.is_some_and(|f| f.sigma > SMOOTH_ABOVE_SIGMA);
        let frame: &FrameData = if noisy && self.params.smooth > 0 && !frame.detections.is_empty() {
            smoothed = FrameData {
                depth: smooth_in_masks(frame, self.params.smooth),
                ..frame.clone()
            };
            &smoothed
        } else {
            frame
        };
        // What each detection needs that does not depend on the map (its valid pixels, their
        // median depth, the mask's distance transform) is computed on both cores first; the
        // association and updates then run in order, as the paper's loop does.
        let prepared = prepare_detections(frame);
        for (d, prep) in frame.detections.iter().zip(&prepared) {
            let Some(prep) = prep else {
                continue;
            };
            let (obj, new) = self.associate(d, &prep.pixels, &render);
            report.associations.push((obj, new));
            scratch.detections.push((obj, d.label.clone(), d.score));
            self.observe(obj, d, &prep.pixels, frame);
            let measured = floor.map_or(0.0, |f| f.sigma);
            self.assign_pixels(obj, new, prep, frame, &render, measured, &mut scratch);
        }
        self.fuse_labels(&render, &scratch, &mut report);
        self.negative_evidence(frame_in, &render, &scratch, &mut report);
        report.floor = floor;
        self.add_points(frame, &scratch, floor, &mut buffers.runs);
        buffers.zbuf = (render.pixels, spare);
        give_back(buffers);
        report
    }

    /// Objects this frame should have detected and did not: their rendered pixels are in view,
    /// the measured depth there agrees with the rendering (nothing in front, the surface really
    /// seen), and no detection of the frame was associated with them. Each such frame lowers the
    /// object's existence.
    fn negative_evidence(
        &mut self,
        frame: &FrameData,
        render: &Render,
        scratch: &Scratch,
        report: &mut FuseReport,
    ) {
        let detected: Vec<u32> = scratch.detections.iter().map(|d| d.0).collect();
        if (0..self.objects.len() as u32).all(|o| detected.contains(&o)) {
            return; // every object was detected: nothing to count against
        }
        let mut visible = vec![0usize; self.objects.len()];
        for (k, &(r, g)) in render.pixels.iter().enumerate() {
            if g == u32::MAX {
                continue;
            }
            let o = self.gaussians[g as usize].object;
            if o as usize >= visible.len() {
                continue;
            }
            let z = frame.depth[k];
            if z > 0.0 && z.is_finite() && (z - r).abs() < 0.1 + 0.03 * r {
                visible[o as usize] += 1;
            }
        }
        let miss = self.params.miss;
        for (o, &v) in visible.iter().enumerate() {
            if v >= self.params.min_visible && !detected.contains(&(o as u32)) {
                let obj = &mut self.objects[o];
                obj.misses += 1;
                obj.existence -= miss;
                report.missed.push(o as u32);
            }
        }
    }

    /// Association: the object a detection belongs to, and whether it is new. Stage 1 ranks the
    /// objects the mask overlaps in the rendering; stage 2 takes the most-overlapped one that is
    /// semantically similar enough, or any object overlapped strongly enough; else a new object.
    fn associate(&mut self, d: &Detection, pixels: &[usize], render: &Render) -> (u32, bool) {
        let mut overlap = vec![0usize; self.objects.len()];
        for &k in pixels {
            let o = self.object_at(render, k);
            if (o as usize) < overlap.len() {
                overlap[o as usize] += 1;
            }
        }
        let mut ranked: Vec<(u32, f64, f64)> = overlap
            .iter()
            .enumerate()
            .filter(|(_, &c)| c > 0)
            .map(|(o, &c)| {
                (
                    o as u32,
                    self.similarity(o, d),
                    c as f64 / pixels.len() as f64,
                )
            })
            .collect();
        ranked.sort_by(|a, b| b.2.total_cmp(&a.2).then(a.0.cmp(&b.0)));
        let semantic = ranked
            .iter()
            .find(|(_, s, ov)| *s >= self.params.min_similarity && *ov >= self.params.min_overlap);
        let geometric = ranked
            .first()
            .filter(|(_, _, ov)| *ov >= self.params.strong_overlap);
        match semantic.or(geometric) {
            Some(&(o, _, _)) => (o, false),
            None => {
                self.objects.push(MapObject::empty());
                ((self.objects.len() - 1) as u32, true)
            }
        }
    }

    /// Object statistics from one detection: label votes, the running mean embedding, colour.
    fn observe(&mut self, obj: u32, d: &Detection, pixels: &[usize], frame: &FrameData) {
        let hit = self.params.hit;
        let o = &mut self.objects[obj as usize];
        o.observations += 1;
        o.existence += hit;
        match o.votes.iter_mut().find(|v| v.0 == d.label) {
            Some(v) => v.1 += d.score,
            None => o.votes.push((d.label.clone(), d.score)),
        }
        if let Some(e) = &d.embedding {
            match &mut o.embedding {
                Some(m) if m.len() == e.len() => {
                    let n = o.embed_n as f32;
                    for (a, b) in m.iter_mut().zip(e) {
                        *a = (*a * n + b) / (n + 1.0);
                    }
                }
                _ => o.embedding = Some(e.clone()),
            }
            o.embed_n += 1;
        }
        if let Some(rgb) = &frame.rgb {
            for &k in pixels {
                for (acc, v) in o.colour.0.iter_mut().zip(rgb[k]) {
                    *acc += v as f64;
                }
                o.colour.1 += 1;
            }
        }
    }

    /// Geometry assignment: the mask's depth-consistent pixels become the object's; where the
    /// measured depth matches the rendered surface (the Δz gate) a label-fusion step is queued,
    /// weighted by the pixel's distance from the mask's edge.
    #[allow(clippy::too_many_arguments)] // one phase of `fuse`, over that call's state
    fn assign_pixels(
        &self,
        obj: u32,
        new: bool,
        prep: &Prepared,
        frame: &FrameData,
        render: &Render,
        measured_sigma: f64,
        scratch: &mut Scratch,
    ) {
        let (pixels, median, dt, max_dt) = (&prep.pixels, prep.median, &prep.dt, prep.max_dt);
        for &k in pixels {
            let z = frame.depth[k];
            let rendered = render.depth(k);
            // Gates that widen with range and with the frame's measured noise (the paper's
            // Δz gate is for label fusion, below; geometry needs the object's thickness too).
            let noise = 3.0 * self.params.sigma(z as f64, measured_sigma) as f32;
            let consistent = if rendered > 0.0 && self.object_at(render, k) == obj {
                (z - rendered).abs() < self.params.surface_gate as f32 + noise
            } else {
                (z - median).abs() < self.params.extent_gate as f32 + noise
            };
            if consistent {
                scratch.pixel_object[k] = obj;
            }
            // Label fusion only where the measured depth matches the rendered surface.
            if !new && rendered > 0.0 && ((z - rendered).abs() as f64) < self.params.delta_z {
                scratch.fuse_ops.push((k, obj, dt.get(k) / max_dt));
            }
        }
    }

    /// Recursive label fusion on the Gaussians the queued pixels see: an agreeing label averages
    /// the stored confidence with the detector's score; a conflicting one decays it.
    fn fuse_labels(&mut self, render: &Render, scratch: &Scratch, report: &mut FuseReport) {
        for &(k, obj, wgt) in &scratch.fuse_ops {
            let gi = render.gaussian(k);
            if gi == u32::MAX {
                continue;
            }
            let g_obj = self.gaussians[gi as usize].object;
            if g_obj == NO_OBJECT || g_obj as usize >= self.objects.len() {
                continue;
            }
            let Some((_, label, score)) = scratch.detections.iter().find(|(o, _, _)| *o == obj)
            else {
                continue;
            };
            let map_label = self.objects[g_obj as usize].label().to_string();
            let g = &mut self.gaussians[gi as usize];
            if label_similarity(&map_label, label) >= 1.0 && g_obj == obj {
                // Weighted average of the stored confidence and the detector's score.
                let total = g.weight + wgt;
                g.confidence = ((g.confidence * g.weight + *score as f32 * wgt) / total).min(1.0);
                // The weight saturates so that the confidence keeps following recent evidence
                // (the map self-corrects after a conflict) instead of freezing.
                g.weight = total.min(MAX_WEIGHT);
                report.agree += 1;
            } else {
                g.confidence *= 1.0 - wgt * (1.0 - self.params.decay as f32);
                report.conflict += 1;
                report.conflicted.push(gi);
            }
        }
        report.conflicted.sort_unstable();
        report.conflicted.dedup();
    }

    /// Geometry: every valid pixel becomes a point of the Gaussian of its voxel, carrying the
    /// object its pixel was assigned (none below the floor cut).
    fn add_points(
        &mut self,
        frame: &FrameData,
        scratch: &Scratch,
        floor_plane: Option<crate::floor::Plane>,
        bufs: &mut (Vec<VoxelRun>, Vec<VoxelRun>),
    ) {
        let cam = &frame.camera;
        let (w, h) = (cam.k.width as usize, cam.k.height as usize);
        let score_of: FxHashMap<u32, f32> = scratch
            .detections
            .iter()
            .map(|(o, _, score)| (*o, *score as f32))
            .collect();
        // Back-projection runs on both cores (rows split in two, concatenated in order, so the
        // result is that of one serial pass); consecutive pixels of a row usually land in the
        // same voxel and are merged as a run with one hash lookup.
        let floor = self.params.floor;
        let voxel = self.params.voxel;
        // Floor: within the gate of the plane fitted to this frame, else below the fixed height.
        let is_floor = |p: V3| match &floor_plane {
            Some(pl) => pl.height(p) < pl.gate,
            None => p[2] < floor,
        };
        let pixel_object = &scratch.pixel_object;
        let index = &self.index;
        // Each half's runs (consecutive pixels of one voxel and one object), with the voxel's
        // Gaussian looked up there and then: the lookups miss the cache, and on two cores they
        // cost half.
        let runs_of_rows = |rows: std::ops::Range<usize>, out: &mut Vec<VoxelRun>| {
            out.clear();
            let mut cur: Option<VoxelRun> = None;
            // The runs that started on the row above (first pixel, voxel, Gaussian): a voxel
            // spans several rows, so the run above usually names the same voxel and the hash
            // lookup (a cache miss) is skipped.
            // A voxel new to the map has no Gaussian to copy yet: its run links to the run
            // above, and the merge reuses the Gaussian it made there.
            type Above = (usize, (i32, i32, i32), u32, u32);
            let (mut above, mut this_row): (Vec<Above>, Vec<Above>) =
                (Vec::with_capacity(w), Vec::with_capacity(w));
            for py in rows {
                std::mem::swap(&mut above, &mut this_row);
                this_row.clear();
                let mut j = 0;
                for px in 0..w {
                    let k = py * w + px;
                    let z = frame.depth[k];
                    if z <= 0.0 || !z.is_finite() {
                        continue;
                    }
                    let p = cam.back_project(px as f64 + 0.5, py as f64 + 0.5, z as f64);
                    let obj = if is_floor(p) {
                        NO_OBJECT
                    } else {
                        pixel_object[k]
                    };
                    let key = (
                        floor_fast(p[0] / voxel) as i32,
                        floor_fast(p[1] / voxel) as i32,
                        floor_fast(p[2] / voxel) as i32,
                    );
                    match &mut cur {
                        Some(r) if r.key == key && r.object == obj => r.run.add(p),
                        _ => {
                            out.extend(cur.take());
                            let mut run = Run::default();
                            run.add(p);
                            while j + 1 < above.len() && above[j + 1].0 <= px {
                                j += 1;
                            }
                            let (gaussian, link) = match above
                                .get(j.saturating_sub(1)..(j + 2).min(above.len()))
                                .and_then(|near| near.iter().find(|a| a.1 == key))
                            {
                                Some(&(_, _, g, at)) => (g, at),
                                None => (index.get(key).unwrap_or(u32::MAX), u32::MAX),
                            };
                            // `cur` is pushed next, so this is its index.
                            let at = out.len() as u32;
                            this_row.push((px, key, gaussian, at));
                            cur = Some(VoxelRun {
                                key,
                                object: obj,
                                run,
                                gaussian,
                                link: if gaussian == u32::MAX { link } else { u32::MAX },
                            });
                        }
                    }
                }
            }
            out.extend(cur);
        };
        {
            let (top, bottom) = (&mut bufs.0, &mut bufs.1);
            std::thread::scope(|sc| {
                let lower = sc.spawn(|| runs_of_rows(h / 2..h, bottom));
                runs_of_rows(0..h / 2, top);
                lower
                    .join()
                    .expect("the back-projection thread does not panic");
            });
        }
        // A run may continue across the halves' seam: join it, so the runs are those of one
        // serial pass over the image.
        let mut seam = 0;
        if let (Some(last), Some(first)) = (bufs.0.last_mut(), bufs.1.first()) {
            if last.key == first.key && last.object == first.object {
                last.run.join(&first.run);
                seam = 1;
            }
        }
        // A Gaussian takes several runs per frame (one per image row it spans); its splat is
        // recomputed after each, while the Gaussian is in cache (cheaper than collecting,
        // sorting and revisiting the touched Gaussians once), and the last one stands.
        for half in 0..2 {
            let runs = if half == 0 { &mut bufs.0 } else { &mut bufs.1 };
            let from = if half == 1 { seam } else { 0 };
            for i in from..runs.len() {
                let r = runs[i];
                let gi = match (r.gaussian, r.link) {
                    (u32::MAX, u32::MAX) => self.gaussian_of(r.key),
                    // Linked runs come later than the run they link to, which is resolved.
                    (u32::MAX, at) => runs[at as usize].gaussian,
                    (gi, _) => gi,
                };
                // New voxels were looked up before this frame added any Gaussian: resolved
                // here, in order, for the runs that link to this one.
                runs[i].gaussian = gi;
                let conf = score_of.get(&r.object).copied().unwrap_or(0.0);
                self.merge_into(gi, &r.run, r.object, conf);
                self.update_splat(gi);
            }
            if half == 0 && seam == 1 {
                // The seam's run was merged as the top half's last: runs below link to it.
                bufs.1[0].gaussian = bufs.0.last().map_or(u32::MAX, |r| r.gaussian);
            }
        }
    }

    /// Merges objects that are the same physical thing seen twice: when most (≥ 50 %) of one
    /// object's Gaussians fall inside the other's bounds (grown by a voxel) and their labels (or
    /// embeddings) are similar, the smaller joins the larger — whichever was seen first, so an
    /// early partial view (an object at the image edge) folds into the fuller object a later
    /// frame starts, as a later sliver folds into an earlier object. Returns how many objects
    /// were merged away.
    pub fn merge_duplicates(&mut self) -> usize {
        let n = self.objects.len();
        let bounds: Vec<Option<(V3, V3)>> = (0..n as u32).map(|o| self.object_bounds(o)).collect();
        let mut means: Vec<Vec<V3>> = vec![Vec::new(); n];
        for g in &self.gaussians {
            if (g.object as usize) < n {
                means[g.object as usize].push(g.mean());
            }
        }
        let mut into: Vec<u32> = (0..n as u32).collect();
        let grow = self.params.voxel;
        let inside = |pts: &[V3], b: (V3, V3)| {
            let (lo, hi) = b;
            let k = pts
                .iter()
                .filter(|m| (0..3).all(|a| m[a] >= lo[a] - grow && m[a] <= hi[a] + grow))
                .count();
            !pts.is_empty() && k * 2 >= pts.len()
        };
        // Larger objects first: each smaller one looks for a larger one to join.
        let mut order: Vec<usize> = (0..n).filter(|&o| !means[o].is_empty()).collect();
        order.sort_by(|&a, &b| means[b].len().cmp(&means[a].len()).then(a.cmp(&b)));
        for (rank, &small) in order.iter().enumerate().rev() {
            if self.objects[small].observations == 0 {
                continue;
            }
            for &big in &order[..rank] {
                if into[big] != big as u32 {
                    continue;
                }
                let (Some(bb), Some(bs)) = (bounds[big], bounds[small]) else {
                    continue;
                };
                let sim = match (&self.objects[big].embedding, &self.objects[small].embedding) {
                    (Some(a), Some(b)) => cosine(a, b),
                    _ => label_similarity(self.objects[big].label(), self.objects[small].label()),
                };
                if sim < self.params.min_similarity {
                    continue;
                }
                if inside(&means[small], bb) || inside(&means[big], bs) {
                    into[small] = big as u32;
                    break;
                }
            }
        }
        let mut merged = 0;
        for (later, &target) in into.iter().enumerate() {
            if target == later as u32 {
                continue;
            }
            merged += 1;
            for g in self
                .gaussians
                .iter_mut()
                .filter(|g| g.object == later as u32)
            {
                g.object = target;
            }
            let src = std::mem::replace(&mut self.objects[later], MapObject::empty());
            let dst = &mut self.objects[target as usize];
            for (l, s) in src.votes {
                match dst.votes.iter_mut().find(|v| v.0 == l) {
                    Some(v) => v.1 += s,
                    None => dst.votes.push((l, s)),
                }
            }
            for c in 0..3 {
                dst.colour.0[c] += src.colour.0[c];
            }
            dst.colour.1 += src.colour.1;
            dst.observations += src.observations;
            dst.misses += src.misses;
            dst.existence += src.existence;
            if dst.embedding.is_none() {
                dst.embedding = src.embedding;
            }
        }
        merged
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
                let key = self.key(m);
                let cell = [key.0, key.1, key.2];
                let mut lo = [0.0; 3];
                let mut hi = [0.0; 3];
                for a in 0..3 {
                    let half = 3f64.sqrt() * var[a].max(0.0).sqrt();
                    let (c0, c1) = (cell[a] as f64 * v, (cell[a] + 1) as f64 * v);
                    lo[a] = (m[a] - half).max(c0);
                    hi[a] = (m[a] + half).min(c1);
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
        crate::extent::robust_bounds(&samples, self.params.keep, v)
    }
}

/// The frame's depth with every pixel of a detection's mask replaced by the median of the valid
/// depths of the same mask within `radius` pixels (the first detection covering a pixel owns
/// it). Pixels outside every mask are unchanged.
pub fn smooth_in_masks(frame: &FrameData, radius: usize) -> Vec<f32> {
    let (w, h) = (
        frame.camera.k.width as usize,
        frame.camera.k.height as usize,
    );
    let mut owner = vec![u16::MAX; w * h];
    for (i, d) in frame.detections.iter().enumerate() {
        for (k, &m) in d.mask.iter().enumerate() {
            if m && owner[k] == u16::MAX {
                owner[k] = i.min(u16::MAX as usize - 1) as u16;
            }
        }
    }
    let valid = |z: f32| z > 0.0 && z.is_finite();
    let mut out = frame.depth.clone();
    let r = radius as i64;
    let mut buf: Vec<f32> = Vec::with_capacity((2 * radius + 1).pow(2));
    for y in 0..h as i64 {
        for x in 0..w as i64 {
            let k = y as usize * w + x as usize;
            let o = owner[k];
            if o == u16::MAX || !valid(frame.depth[k]) {
                continue;
            }
            buf.clear();
            for dy in -r..=r {
                let ny = y + dy;
                if ny < 0 || ny >= h as i64 {
                    continue;
                }
                for dx in -r..=r {
                    let nx = x + dx;
                    if nx < 0 || nx >= w as i64 {
                        continue;
                    }
                    let j = ny as usize * w + nx as usize;
                    if owner[j] == o && valid(frame.depth[j]) {
                        buf.push(frame.depth[j]);
                    }
                }
            }
            let mid = buf.len() / 2;
            out[k] = *buf.select_nth_unstable_by(mid, f32::total_cmp).1;
        }
    }
    out
}

/// Per axis, the bounds of the central `keep` share of the values (the extreme (1 − keep)/2 on
/// each side are discarded, the paper's outlier trimming).
pub fn trimmed_bounds(points: &[V3], keep: f64) -> (V3, V3) {
    trimmed_bounds_contiguous(points, keep, 0.0)
}

/// Like [`trimmed_bounds`], then each bound is extended again over trimmed values that continue
/// the kept cluster without a gap wider than `gap`. Trimming alone shrinks a surface whose points
/// are spread evenly (a 1.6 m long body loses 6 cm at each end at 92 %); outliers are what lies
/// beyond a gap, so re-admitting the contiguous ones removes the bias and keeps the outlier
/// rejection. `gap = 0` is plain trimming.
pub fn trimmed_bounds_contiguous(points: &[V3], keep: f64, gap: f64) -> (V3, V3) {
    let mut lo = [0.0; 3];
    let mut hi = [0.0; 3];
    let cut = ((1.0 - keep).max(0.0) / 2.0 * points.len() as f64).floor() as usize;
    for axis in 0..3 {
        let mut v: Vec<f64> = points.iter().map(|p| p[axis]).collect();
        v.sort_by(f64::total_cmp);
        let mut a = cut.min(v.len() - 1);
        let mut b = (v.len() - 1 - cut).max(a);
        if gap > 0.0 {
            while a > 0 && v[a] - v[a - 1] <= gap {
                a -= 1;
            }
            while b + 1 < v.len() && v[b + 1] - v[b] <= gap {
                b += 1;
            }
        }
        lo[axis] = v[a];
        hi[axis] = v[b];
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Intrinsics, Pose};

    fn cam() -> Camera {
        Camera::new(
            Intrinsics {
                fx: 200.0,
                fy: 200.0,
                cx: 80.0,
                cy: 60.0,
                width: 160,
                height: 120,
            },
            Pose::look_at([0.0, 0.0, 1.0], [5.0, 0.0, 1.0]),
        )
    }

    #[test]
    fn a_single_gaussian_renders_at_its_projection() {
        let mut m = Map::new(Params::default());
        for _ in 0..3 {
            m.insert_point([5.0, 0.0, 1.0], NO_OBJECT, 0.0);
        }
        let r = m.render(&cam());
        let k = 60 * 160 + 80;
        assert!((r.depth(k) - 5.0).abs() < 1e-6, "{}", r.depth(k));
        assert_eq!(r.gaussian(k), 0);
        // A point disk: σ clamps to a quarter voxel, r = 1.5·0.01·200/5 = 0.6 px.
        let covered = r.pixels.iter().filter(|p| p.0 > 0.0).count();
        assert!((1..=9).contains(&covered), "{covered}");
    }

    #[test]
    fn a_merged_run_equals_its_points_one_by_one() {
        let mut rng = coplan_core::random::SplitMix64::new(11);
        for _ in 0..200 {
            let (mut a, mut b) = (Map::new(Params::default()), Map::new(Params::default()));
            let mut pending: Option<(u32, Run)> = None;
            for _ in 0..rng.below(30) + 1 {
                let p = [
                    1.0 + 0.03 * rng.unit(),
                    2.0 + 0.03 * rng.unit(),
                    0.49 + 0.02 * rng.unit(),
                ];
                let obj = [NO_OBJECT, 0, 1][rng.below(3)];
                a.insert_point(p, obj, 0.7);
                match &mut pending {
                    Some((o, r)) if *o == obj => r.add(p),
                    _ => {
                        if let Some((o, r)) = pending.take() {
                            b.merge_run(b.key(p), &r, o, 0.7);
                        }
                        let mut r = Run::default();
                        r.add(p);
                        pending = Some((obj, r));
                    }
                }
            }
            if let Some((o, r)) = pending.take() {
                b.merge_run((25, 50, 12), &r, o, 0.7);
            }
            let (ga, gb) = (a.gaussians[0], b.gaussians[0]);
            assert_eq!((ga.n, ga.object, ga.votes), (gb.n, gb.object, gb.votes));
            assert!((0..3).all(|i| (ga.sum[i] - gb.sum[i]).abs() < 1e-9));
        }
    }

    #[test]
    fn the_two_thread_render_equals_one_serial_pass() {
        let mut m = Map::new(Params::default());
        let mut rng = coplan_core::random::SplitMix64::new(3);
        for _ in 0..60_000 {
            let p = [
                rng.range(2.0, 8.0),
                rng.range(-2.0, 2.0),
                rng.range(0.0, 2.0),
            ];
            m.insert_point(p, NO_OBJECT, 0.0);
            m.insert_point(p, NO_OBJECT, 0.0);
        }
        assert!(m.gaussians.len() > 20_000);
        let r = m.render(&cam());
        let mut serial = Vec::new();
        m.splat(&cam(), 0, m.gaussians.len(), &mut serial);
        let (d, g): (Vec<f32>, Vec<u32>) = serial
            .into_iter()
            .map(|(z, g)| (if z == f32::INFINITY { 0.0 } else { z }, g))
            .unzip();
        assert_eq!(r.pixels.iter().map(|p| p.0).collect::<Vec<_>>(), d);
        assert_eq!(r.pixels.iter().map(|p| p.1).collect::<Vec<_>>(), g);
    }

    /// The room sequence's first frames as fusion takes them.
    fn room_frames(n: usize) -> Vec<FrameData> {
        use crate::synthetic::{room_objects, synthesise, SynthConfig};
        let cfg = SynthConfig {
            frames: n,
            ..SynthConfig::room()
        };
        let k = cfg.intrinsics();
        synthesise(&room_objects(), &cfg)
            .into_iter()
            .map(|f| FrameData {
                camera: Camera::new(k, f.reported),
                depth: f.depth.iter().map(|&d| d as f32).collect(),
                rgb: None,
                detections: f
                    .detections
                    .into_iter()
                    .map(|(label, score, mask)| Detection {
                        label,
                        score,
                        mask,
                        embedding: None,
                    })
                    .collect(),
            })
            .collect()
    }

    fn same_map(a: &Map, b: &Map) -> bool {
        a.gaussians.iter().eq(b.gaussians.iter())
            && a.objects.len() == b.objects.len()
            && a.objects
                .iter()
                .zip(&b.objects)
                .all(|(x, y)| x.label() == y.label() && x.observations == y.observations)
    }

    #[test]
    fn frame_buffers_reused_across_maps_and_threads_change_nothing() {
        // Fusion keeps its per-frame scratch per thread: two maps fused in turn on one thread,
        // and a map fused on a fresh thread, must equal maps fused alone.
        let frames = room_frames(4);
        let fuse_all = |order: &mut dyn Iterator<Item = &FrameData>| {
            let mut m = Map::new(Params::default());
            for f in order {
                m.fuse(f);
            }
            m
        };
        let forward = fuse_all(&mut frames.iter());
        let backward = fuse_all(&mut frames.iter().rev());
        let (mut a, mut b) = (Map::new(Params::default()), Map::new(Params::default()));
        for (fa, fb) in frames.iter().zip(frames.iter().rev()) {
            a.fuse(fa);
            b.fuse(fb);
        }
        assert!(same_map(&a, &forward));
        assert!(same_map(&b, &backward));
        assert!(
            !same_map(&forward, &backward),
            "the orders differ, so should the maps"
        );
        let elsewhere = std::thread::scope(|sc| {
            sc.spawn(|| fuse_all(&mut frames.iter()))
                .join()
                .expect("fusing does not panic")
        });
        assert!(same_map(&elsewhere, &forward));
    }

    #[test]
    fn the_nearer_gaussian_wins_the_z_buffer() {
        let mut m = Map::new(Params::default());
        for _ in 0..3 {
            m.insert_point([5.0, 0.0, 1.0], NO_OBJECT, 0.0);
            m.insert_point([3.0, 0.0, 1.0], NO_OBJECT, 0.0);
        }
        let r = m.render(&cam());
        let k = 60 * 160 + 80;
        assert!((r.depth(k) - 3.0).abs() < 1e-6);
        assert_eq!(r.gaussian(k), 1);
    }

    #[test]
    fn points_merge_per_voxel_with_mean_and_covariance() {
        let mut m = Map::new(Params::default());
        m.insert_point([1.001, 1.001, 1.001], NO_OBJECT, 0.0);
        m.insert_point([1.011, 1.001, 1.001], NO_OBJECT, 0.0);
        assert_eq!(m.gaussians.len(), 1);
        let g = m.gaussians[0];
        assert!((g.mean()[0] - 1.006).abs() < 1e-12);
        assert!((g.covariance()[0] - 0.000025).abs() < 1e-12);
        assert!(g.opacity() > 0.4);
        m.insert_point([2.0, 1.0, 1.0], NO_OBJECT, 0.0);
        assert_eq!(m.gaussians.len(), 2);
    }

    #[test]
    fn trimmed_bounds_drop_the_extremes() {
        let mut pts: Vec<V3> = (0..100).map(|i| [i as f64, 0.0, 0.0]).collect();
        pts.push([1000.0, 0.0, 0.0]);
        pts.push([-1000.0, 0.0, 0.0]);
        let (lo, hi) = trimmed_bounds(&pts, 0.92);
        // 102 points, 4 % each side = 4 dropped per side.
        assert_eq!(lo[0], 3.0);
        assert_eq!(hi[0], 96.0);
        // Contiguous points come back, the outliers beyond a gap do not.
        let (lo, hi) = trimmed_bounds_contiguous(&pts, 0.92, 1.5);
        assert_eq!((lo[0], hi[0]), (0.0, 99.0));
    }
}
