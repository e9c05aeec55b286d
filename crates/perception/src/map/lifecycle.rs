//! An object's life in the map beyond the evidence a frame adds: negative evidence (a frame
//! that sees an object's surface, unoccluded, and does not detect it lowers its existence) and
//! the merging of duplicates (the same physical object started twice).

use super::frame::FrameRef;
use super::freespace::Refusal;
use super::render::Render;
use super::{cosine, label_similarity, FuseReport, Map, MapObject, Scratch};
use crate::geometry::V3;

impl Map {
    /// Objects this frame should have detected and did not: their rendered pixels are in view,
    /// the measured depth there agrees with the rendering (nothing in front, the surface really
    /// seen), and no detection of the frame was associated with them. Each such frame lowers the
    /// object's existence.
    pub(super) fn negative_evidence(
        &mut self,
        frame: &FrameRef,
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
            let o = render.objects[k];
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

    /// Whether two objects (their bounds, their Gaussians' means) may become one object
    /// ([`super::freespace`]: never across a gap the robot passes through, never over floor
    /// seen free that neither stands on).
    pub fn may_merge(
        &self,
        (a, b): ((V3, V3), (V3, V3)),
        means: [&[V3]; 2],
    ) -> Result<(), Refusal> {
        let fp = |(lo, hi): (V3, V3)| ([lo[0], lo[1]], [hi[0], hi[1]]);
        let v = self.params.voxel;
        let occupied = super::freespace::occupied(means[0].iter().chain(means[1]).copied(), v);
        self.free
            .may_merge((fp(a), fp(b)), &occupied, v, self.params.max_merge_gap)
    }

    /// The pairs one detection saw as one object ([`Map::associate`]'s queue) join, the larger
    /// keeping its id, when [`Map::may_merge`] allows it; an object something already joins
    /// stays (merges are one step deep).
    fn join_pairs(&mut self, into: &mut [u32], bounds: &[Option<(V3, V3)>], means: &[Vec<V3>]) {
        let n = into.len();
        for (a, b) in std::mem::take(&mut self.joins) {
            let (a, b) = (a as usize, b as usize);
            if a >= n || b >= n || a == b || into[a] != a as u32 || into[b] != b as u32 {
                continue;
            }
            let (big, small) = if means[a].len() >= means[b].len() {
                (a, b)
            } else {
                (b, a)
            };
            let (Some(bb), Some(bs)) = (bounds[big], bounds[small]) else {
                continue;
            };
            let joined = |t: &u32| *t == small as u32;
            if into
                .iter()
                .enumerate()
                .any(|(i, t)| joined(t) && i != small)
            {
                continue;
            }
            if self
                .may_merge((bb, bs), [&means[big], &means[small]])
                .is_ok()
            {
                into[small] = big as u32;
            }
        }
    }

    /// Merges objects that are the same physical thing seen twice: when most (≥ 50 %) of one
    /// object's Gaussians fall inside the other's bounds (grown by a voxel), their labels (or
    /// embeddings) are similar and [`Map::may_merge`] allows it, the smaller joins the larger — whichever was seen first, so an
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
        self.join_pairs(&mut into, &bounds, &means);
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
                if (inside(&means[small], bb) || inside(&means[big], bs))
                    && self
                        .may_merge((bb, bs), [&means[big], &means[small]])
                        .is_ok()
                {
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
}
