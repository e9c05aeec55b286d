//! A frame's points on their way into the map: runs of consecutive pixels that fall into one
//! voxel and vote for one object (merged with one hash lookup), and the per-thread scratch that
//! holds a frame's runs and z-buffers between frames.

use super::render::ZBuffer;
use crate::geometry::V3;

/// Point sums of consecutive pixels that fall into one voxel, merged with one hash lookup.
#[derive(Debug, Clone, Copy, Default)]
pub struct Run {
    pub sum: V3,
    pub sq: [f64; 6],
    pub n: u32,
    /// The points' least and greatest coordinates per axis (meaningless while `n` is 0).
    pub lo: V3,
    /// See `lo`.
    pub hi: V3,
}

/// Widens the range `lo..hi` (empty when `n` is 0) to cover `a..b`.
#[inline]
pub fn widen(lo: &mut V3, hi: &mut V3, n: u32, a: V3, b: V3) {
    if n == 0 {
        (*lo, *hi) = (a, b);
        return;
    }
    for i in 0..3 {
        lo[i] = lo[i].min(a[i]);
        hi[i] = hi[i].max(b[i]);
    }
}

impl Run {
    /// Adds one point.
    pub fn add(&mut self, p: V3) {
        widen(&mut self.lo, &mut self.hi, self.n, p, p);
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
    pub fn join(&mut self, other: &Run) {
        if other.n > 0 {
            widen(&mut self.lo, &mut self.hi, self.n, other.lo, other.hi);
        }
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
pub fn floor_fast(x: f64) -> f64 {
    let t = x as i64 as f64;
    if t > x {
        t - 1.0
    } else {
        t
    }
}

/// Consecutive back-projected pixels of one voxel voting for one object, with the voxel's
/// Gaussian as found before the frame (`u32::MAX`: none yet).
#[derive(Debug, Clone, Copy)]
pub struct VoxelRun {
    pub key: (i32, i32, i32),
    pub object: u32,
    pub run: Run,
    pub gaussian: u32,
    /// For a voxel without a Gaussian before the frame: the earlier run (of the same half) of the
    /// same voxel, whose Gaussian the merge reuses; `u32::MAX`: none.
    pub link: u32,
}

/// Per-frame scratch of [`super::Map::fuse`]: the two halves' voxel runs and the two splatting
/// z-buffers. At 640×480 that is about 13 MB, and fresh memory costs a page fault per 4 KiB on
/// first touch (measured: 3 300 faults and a quarter of a frame's time when every frame
/// allocated it), so it is kept per calling thread and reused across frames and maps (a map's
/// clone shares nothing with it, and two maps fused on one thread take turns).
#[derive(Default)]
pub struct FrameBuffers {
    pub runs: (Vec<VoxelRun>, Vec<VoxelRun>),
    pub zbuf: (ZBuffer, ZBuffer),
    /// Per pixel, the rendered object ([`super::render::Render::objects`]).
    pub objects: Vec<u32>,
}

thread_local! {
    static FRAME_BUFFERS: std::cell::RefCell<FrameBuffers> =
        std::cell::RefCell::new(FrameBuffers::default());
}

/// Takes this thread's frame buffers (empty ones if a caller up the stack holds them).
pub fn take_buffers() -> FrameBuffers {
    FRAME_BUFFERS.with(|b| std::mem::take(&mut *b.borrow_mut()))
}

/// Returns frame buffers to this thread for the next frame.
pub fn give_back(buffers: FrameBuffers) {
    FRAME_BUFFERS.with(|b| *b.borrow_mut() = buffers);
}
