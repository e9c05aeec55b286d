//! Integrating one frame into the map, the phases of [`Map::fuse`] that add evidence:
//! association of each detection (semantic similarity, then validation against the rendered
//! reprojection), the object's statistics, the geometry assignment of its pixels, recursive
//! label fusion gated by depth continuity, and the frame's points merged into the Gaussians.

use rustc_hash::FxHashMap;

use super::buffers::{floor_fast, Run, VoxelRun};
use super::frame::{Detection, FrameRef, Prepared};
use super::render::Render;
use super::{
    cosine, label_similarity, FuseReport, Map, MapObject, Scratch, FLOOR, MAX_WEIGHT, NO_OBJECT,
};
use crate::geometry::{Camera, V3};

/// An object's surface as a frame's rendering shows it: its box and its pixels.
pub(super) type Shown = (V3, V3, usize);

impl Map {
    fn similarity(&self, o: usize, d: &Detection) -> f64 {
        let obj = &self.objects[o];
        match (&obj.embedding, &d.embedding) {
            (Some(a), Some(b)) => cosine(a, b),
            _ => label_similarity(obj.label(), &d.label),
        }
    }

    /// Fills `render.objects` (reusing `into`): per pixel the object of the Gaussian it shows.
    /// Looked up once per frame, on two cores, because the lookups miss the cache (the
    /// Gaussians are 50 MB at 500 k) and the phases up to the points' merge read them for
    /// every pixel several times; no Gaussian changes its object before that merge.
    pub(super) fn see_objects(&self, render: &mut Render, mut into: Vec<u32>) {
        let object_of = |px: &[(f32, u32)], out: &mut [u32]| {
            for (o, &(_, g)) in out.iter_mut().zip(px) {
                *o = match g {
                    u32::MAX => NO_OBJECT,
                    g => self.gaussians[g as usize].object,
                };
            }
        };
        into.clear();
        into.resize(render.pixels.len(), NO_OBJECT);
        let mid = render.pixels.len() / 2;
        let (top, bottom) = into.split_at_mut(mid);
        let (above, below) = render.pixels.split_at(mid);
        std::thread::scope(|sc| {
            sc.spawn(|| object_of(below, bottom));
            object_of(above, top);
        });
        render.objects = into;
    }

    /// The object whose Gaussian `render` shows at pixel `k`, or [`NO_OBJECT`].
    fn object_at(&self, render: &Render, k: usize) -> u32 {
        render.objects[k]
    }

    /// Per object, the box of its surface as `render` shows it (each shown pixel back-projected
    /// at its rendered depth: the part of the object this frame sees), and its shown pixels.
    pub(super) fn shown_boxes(&self, render: &Render, camera: &Camera) -> Vec<Option<Shown>> {
        let mut boxes: Vec<Option<Shown>> = vec![None; self.objects.len()];
        let w = camera.k.width as usize;
        for k in 0..render.pixels.len() {
            let o = self.object_at(render, k) as usize;
            if o >= boxes.len() {
                continue;
            }
            let (u, v) = ((k % w) as f64 + 0.5, (k / w) as f64 + 0.5);
            let p = camera.back_project(u, v, render.depth(k) as f64);
            let b = boxes[o].get_or_insert((p, p, 0));
            for (a, &x) in p.iter().enumerate() {
                b.0[a] = b.0[a].min(x);
                b.1[a] = b.1[a].max(x);
            }
            b.2 += 1;
        }
        boxes
    }

    /// Association: the object a detection belongs to, and whether it is new. Stage 1 ranks the
    /// objects the mask overlaps in the rendering, in 3D: a mask pixel counts for the object
    /// shown there only when its measured point lies on that object's shown surface (depth
    /// within the surface gate) or inside the box of it (grown by the gate: the far face of a
    /// wall seen before from the other side); a wall rendered behind the wall the mask sees is
    /// not that wall. Stage 2 takes the most-overlapped one that is semantically similar
    /// enough, or any object overlapped strongly enough; else a new object.
    pub(super) fn associate(
        &mut self,
        d: &Detection,
        pixels: &[usize],
        frame: &FrameRef,
        render: &Render,
        shown: &[Option<Shown>],
        measured_sigma: f64,
    ) -> (u32, bool) {
        let mut overlap = vec![0usize; self.objects.len()];
        let w = frame.camera.k.width as usize;
        for &k in pixels {
            let o = self.object_at(render, k);
            let Some(Some(b)) = shown.get(o as usize).copied() else {
                continue;
            };
            let (z, r) = (frame.depth[k] as f64, render.depth(k) as f64);
            let gate = self.params.surface_gate + 3.0 * self.params.sigma(z, measured_sigma);
            let on_surface = (z - r).abs() < gate;
            let in_box = || {
                let p = frame
                    .camera
                    .back_project((k % w) as f64 + 0.5, (k / w) as f64 + 0.5, z);
                (0..3).all(|a| p[a] >= b.0[a] - gate && p[a] <= b.1[a] + gate)
            };
            if on_surface || in_box() {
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
        let chosen = semantic.or(geometric).map(|c| c.0);
        // Another similar object whose shown surface the mask covers mostly is the same thing
        // started twice (a wall's two ends seen first apart): queued to join, if the free
        // floor allows ([`Map::merge_duplicates`]).
        for &(o2, s, _) in &ranked {
            let covered = shown[o2 as usize].is_some_and(|b| overlap[o2 as usize] * 2 >= b.2);
            if Some(o2) != chosen && s >= self.params.min_similarity && covered {
                if let Some(o) = chosen {
                    self.joins.push((o, o2));
                }
            }
        }
        match chosen {
            Some(o) => (o, false),
            None => {
                self.objects.push(MapObject::empty());
                ((self.objects.len() - 1) as u32, true)
            }
        }
    }

    /// Object statistics from one detection: label votes, the running mean embedding, colour.
    pub(super) fn observe(&mut self, obj: u32, d: &Detection, pixels: &[usize], frame: &FrameRef) {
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
    pub(super) fn assign_pixels(
        &self,
        obj: u32,
        new: bool,
        prep: &Prepared,
        frame: &FrameRef,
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
    pub(super) fn fuse_labels(
        &mut self,
        render: &Render,
        scratch: &Scratch,
        report: &mut FuseReport,
    ) {
        for &(k, obj, wgt) in &scratch.fuse_ops {
            let gi = render.gaussian(k);
            if gi == u32::MAX {
                continue;
            }
            let g_obj = render.objects[k];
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
    /// object its pixel was assigned (none below the floor cut, where it counts as floor seen
    /// free).
    pub(super) fn add_points(
        &mut self,
        frame: &FrameRef,
        scratch: &Scratch,
        floor_plane: Option<crate::floor::Plane>,
        bufs: &mut (Vec<VoxelRun>, Vec<VoxelRun>),
    ) {
        let h = frame.camera.k.height as usize;
        let score_of: FxHashMap<u32, f32> = scratch
            .detections
            .iter()
            .map(|(o, _, score)| (*o, *score as f32))
            .collect();
        // Back-projection runs on both cores (rows split in two, concatenated in order, so the
        // result is that of one serial pass); consecutive pixels of a row usually land in the
        // same voxel and are merged as a run with one hash lookup.
        let floor = FloorCut {
            plane: floor_plane,
            height: self.params.floor,
        };
        let voxel = self.params.voxel;
        let pixel_object = &scratch.pixel_object[..];
        let index = &self.index;
        let runs_of_rows = |rows: std::ops::Range<usize>, out: &mut Vec<VoxelRun>| {
            runs_of_rows(frame, pixel_object, floor, index, voxel, rows, out)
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
        self.merge_runs(bufs, &score_of);
    }

    /// Merges the frame's runs (two halves, in image order) into their Gaussians.
    fn merge_runs(
        &mut self,
        bufs: &mut (Vec<VoxelRun>, Vec<VoxelRun>),
        score_of: &FxHashMap<u32, f32>,
    ) {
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
                let object = if r.object == FLOOR {
                    self.free.record((r.key.0, r.key.1), r.run.n);
                    NO_OBJECT
                } else {
                    r.object
                };
                let conf = score_of.get(&object).copied().unwrap_or(0.0);
                self.merge_into(gi, &r.run, object, conf);
                self.update_splat(gi);
            }
            if half == 0 && seam == 1 {
                // The seam's run was merged as the top half's last: runs below link to it.
                bufs.1[0].gaussian = bufs.0.last().map_or(u32::MAX, |r| r.gaussian);
            }
        }
    }
}

/// Where the floor is in a frame: within the gate of the plane fitted to it, else below a fixed
/// height.
#[derive(Clone, Copy)]
struct FloorCut {
    plane: Option<crate::floor::Plane>,
    height: f64,
}

impl FloorCut {
    #[inline]
    fn is_floor(&self, p: V3) -> bool {
        match &self.plane {
            Some(pl) => pl.height(p) < pl.gate,
            None => p[2] < self.height,
        }
    }
}

/// The runs of image rows `rows` (consecutive pixels of one voxel and one object), with the
/// voxel's Gaussian looked up there and then: the lookups miss the cache, and on two cores they
/// cost half.
fn runs_of_rows(
    frame: &FrameRef,
    pixel_object: &[u32],
    floor: FloorCut,
    index: &crate::voxels::VoxelIndex,
    voxel: f64,
    rows: std::ops::Range<usize>,
    out: &mut Vec<VoxelRun>,
) {
    let cam = &frame.camera;
    let w = cam.k.width as usize;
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
            let obj = if floor.is_floor(p) {
                FLOOR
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
}
