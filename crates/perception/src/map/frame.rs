//! One frame as fusion takes it (camera, depth, colour, the detector's output), and what each
//! of its detections needs that does not depend on the map: its valid pixels, their median
//! depth, the mask's distance transform, and the depth median-filtered inside masks for noisy
//! frames. Everything here reads the frame only, so it runs before (and apart from) the map.

use super::median::{Image, Median, LANES};
use crate::geometry::Camera;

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

/// A frame as fusion's phases read it: the masks and colour borrowed from a [`FrameData`], with
/// a camera and depth that may be other than the frame's. Registration's corrected pose and the
/// smoothed depth stand in for the frame's this way without a copy of the rest (a 640×480 frame
/// with eight masks and colour is 4.5 MB, and each of the two was such a clone per fusion).
#[derive(Debug, Clone, Copy)]
pub struct FrameRef<'a> {
    /// The camera.
    pub camera: Camera,
    /// Depth per pixel, metres (0 or non-finite: no reading).
    pub depth: &'a [f32],
    /// Optional RGB per pixel.
    pub rgb: Option<&'a [[u8; 3]]>,
    /// Detections.
    pub detections: &'a [Detection],
}

impl FrameData {
    /// The frame as fusion reads it, as it is.
    pub fn view(&self) -> FrameRef<'_> {
        FrameRef {
            camera: self.camera,
            depth: &self.depth,
            rgb: self.rgb.as_deref(),
            detections: &self.detections,
        }
    }
}

/// A detection's map-independent data for one frame.
pub struct Prepared {
    /// Mask pixels with a valid depth.
    pub pixels: Vec<usize>,
    /// Their median depth.
    pub median: f32,
    /// The mask's distance transform.
    pub dt: crate::geometry::CroppedDistance,
    /// Its largest value over `pixels`, at least 1.
    pub max_dt: f32,
}

/// The detection's map-independent data (`None` when no mask pixel has a valid depth).
pub fn prepare(frame: &FrameRef, d: &Detection) -> Option<Prepared> {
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
pub fn prepare_detections(frame: &FrameRef) -> Vec<Option<Prepared>> {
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

/// The frame's depth with every pixel of a detection's mask replaced by the median of the valid
/// depths of the same mask within `radius` pixels (the first detection covering a pixel owns
/// it). Pixels outside every mask are unchanged.
pub fn smooth_in_masks(frame: &FrameRef, radius: usize) -> Vec<f32> {
    let (w, h) = (
        frame.camera.k.width as usize,
        frame.camera.k.height as usize,
    );
    let owner = mask_owners(frame, w * h);
    let mut out = frame.depth.to_vec();
    if w == 0 || h == 0 {
        return out;
    }
    // Two halves of the rows on two threads: every output pixel reads the input only.
    let split = h.div_ceil(2) * w;
    let (top, bottom) = out.split_at_mut(split.min(w * h));
    let rows = (0..h.div_ceil(2), h.div_ceil(2)..h);
    let input = Window {
        depth: frame.depth,
        owner: &owner,
        w,
        h,
        r: radius,
    };
    std::thread::scope(|sc| {
        sc.spawn(|| input.smooth_rows(rows.1, bottom));
        input.smooth_rows(rows.0, top);
    });
    out
}

/// Per pixel, the first detection whose mask covers it (`u16::MAX`: none).
fn mask_owners(frame: &FrameRef, n: usize) -> Vec<u16> {
    let mut owner = vec![u16::MAX; n];
    for (i, d) in frame.detections.iter().enumerate() {
        let i = i.min(u16::MAX as usize - 1) as u16;
        // Branch-free, so the compiler can take sixteen pixels at a time.
        for (o, &m) in owner.iter_mut().zip(&d.mask) {
            *o = if m & (*o == u16::MAX) { i } else { *o };
        }
    }
    owner
}

/// What [`smooth_in_masks`] reads: the depth, the pixels' owners, the image size, the radius.
struct Window<'a> {
    depth: &'a [f32],
    owner: &'a [u16],
    w: usize,
    h: usize,
    r: usize,
}

impl Window<'_> {
    /// Smooths `rows` into `out` (those rows of the output, row-major).
    fn smooth_rows(&self, rows: std::ops::Range<usize>, out: &mut [f32]) {
        match Median::new(self.r) {
            Some(mut m) => self.smooth_rows_in_blocks(&mut m, rows, out),
            None => self.smooth_rows_sliding(rows, out),
        }
    }

    /// [`Window::smooth_rows`] through the sorting network, [`LANES`] pixels at a time; the
    /// pixels near the left and right edges, whose windows the image cuts, one at a time.
    fn smooth_rows_in_blocks(&self, m: &mut Median, rows: std::ops::Range<usize>, out: &mut [f32]) {
        let w = self.w;
        let img = Image {
            depth: self.depth,
            owner: self.owner,
            w,
            h: self.h,
        };
        let y0 = rows.start;
        let mut buf = Vec::new();
        for y in rows {
            let row = &mut out[(y - y0) * w..(y - y0 + 1) * w];
            let mut x = 0;
            while x < w {
                if m.fits(x, w) {
                    m.block(&img, y, x, &mut row[x..x + LANES]);
                    x += LANES;
                    continue;
                }
                let k = y * w + x;
                let o = self.owner[k];
                if o != u16::MAX && valid_depth(self.depth[k]) {
                    buf.clear();
                    let ys = y.saturating_sub(self.r)..=(y + self.r).min(self.h - 1);
                    for c in x.saturating_sub(self.r)..=(x + self.r).min(w - 1) {
                        self.column(c, ys.clone(), o, &mut buf);
                    }
                    insertion_sort(&mut buf);
                    row[x] = f32::from_bits(buf[buf.len() / 2]);
                }
                x += 1;
            }
        }
    }

    /// [`Window::smooth_rows`] by a sliding window, for radii too wide for a network.
    ///
    /// A valid depth is positive and finite, so its bits as a `u32` order as the values do
    /// (IEEE 754): the window is kept sorted as integers. Along a row the window slides: for the
    /// next pixel of the same mask (a few holes on) the columns passed leave and as many enter,
    /// merged into the sorted window in one pass, instead of gathering and selecting among all
    /// its pixels again. The element at `len / 2` of the sorted window is the median the simple
    /// filter selects.
    fn smooth_rows_sliding(&self, rows: std::ops::Range<usize>, out: &mut [f32]) {
        let (w, r) = (self.w, self.r);
        let mut win = Sorted::default();
        let y0 = rows.start;
        for y in rows {
            let ys = y.saturating_sub(r)..=(y + r).min(self.h - 1);
            // The window held: the owner it gathers and the centre column it is at.
            let mut held: Option<(u16, usize)> = None;
            for x in 0..w {
                let k = y * w + x;
                let o = self.owner[k];
                if o == u16::MAX || !valid_depth(self.depth[k]) {
                    continue;
                }
                match held {
                    Some((ho, hx)) if ho == o && x - hx <= 2 * r + 1 => {
                        win.gone.clear();
                        win.new.clear();
                        for c in
                            (hx.saturating_sub(r)..x.saturating_sub(r)).filter(|&c| c + r >= hx)
                        {
                            self.column(c, ys.clone(), o, &mut win.gone);
                        }
                        for c in (hx + r + 1..=x + r).filter(|&c| c < w) {
                            self.column(c, ys.clone(), o, &mut win.new);
                        }
                        win.update();
                    }
                    _ => {
                        win.now.clear();
                        for c in x.saturating_sub(r)..=(x + r).min(w - 1) {
                            self.column(c, ys.clone(), o, &mut win.now);
                        }
                        insertion_sort(&mut win.now);
                    }
                }
                held = Some((o, x));
                out[(y - y0) * w + x] = f32::from_bits(win.now[win.now.len() / 2]);
            }
        }
    }

    /// Appends the depth bits of column `x`'s pixels in `rows` that `owner` owns and that hold
    /// a valid depth.
    #[inline]
    fn column(
        &self,
        x: usize,
        rows: std::ops::RangeInclusive<usize>,
        owner: u16,
        to: &mut Vec<u32>,
    ) {
        for ny in rows {
            let j = ny * self.w + x;
            if self.owner[j] == owner && valid_depth(self.depth[j]) {
                to.push(self.depth[j].to_bits());
            }
        }
    }
}

/// A sliding window's values in ascending order, and the values leaving and entering it.
#[derive(Default)]
struct Sorted {
    now: Vec<u32>,
    gone: Vec<u32>,
    new: Vec<u32>,
    spare: Vec<u32>,
}

impl Sorted {
    /// `now` without `gone` (each a value it holds) and with `new`, still sorted: one merge.
    fn update(&mut self) {
        insertion_sort(&mut self.gone);
        insertion_sort(&mut self.new);
        let next = &mut self.spare;
        next.clear();
        let (mut g, mut n) = (0, 0);
        for &v in &self.now {
            if g < self.gone.len() && self.gone[g] == v {
                g += 1;
                continue;
            }
            while n < self.new.len() && self.new[n] < v {
                next.push(self.new[n]);
                n += 1;
            }
            next.push(v);
        }
        next.extend_from_slice(&self.new[n..]);
        std::mem::swap(&mut self.now, &mut self.spare);
    }
}

/// Sorts a short slice (a window's column or its 25 values) in place: for so few, plain
/// insertion beats the library's general sort.
#[inline]
fn insertion_sort(v: &mut [u32]) {
    for i in 1..v.len() {
        let x = v[i];
        let mut j = i;
        while j > 0 && v[j - 1] > x {
            v[j] = v[j - 1];
            j -= 1;
        }
        v[j] = x;
    }
}

fn valid_depth(z: f32) -> bool {
    z > 0.0 && z.is_finite()
}
