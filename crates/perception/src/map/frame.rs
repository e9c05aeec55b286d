//! One frame as fusion takes it (camera, depth, colour, the detector's output), and what each
//! of its detections needs that does not depend on the map: its valid pixels, their median
//! depth, the mask's distance transform, and the depth median-filtered inside masks for noisy
//! frames. Everything here reads the frame only, so it runs before (and apart from) the map.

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
pub fn prepare(frame: &FrameData, d: &Detection) -> Option<Prepared> {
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
pub fn prepare_detections(frame: &FrameData) -> Vec<Option<Prepared>> {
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
pub fn smooth_in_masks(frame: &FrameData, radius: usize) -> Vec<f32> {
    let (w, h) = (
        frame.camera.k.width as usize,
        frame.camera.k.height as usize,
    );
    let owner = mask_owners(frame, w * h);
    let mut out = frame.depth.clone();
    if w == 0 || h == 0 {
        return out;
    }
    // Two halves of the rows on two threads: every output pixel reads the input only.
    let split = h.div_ceil(2) * w;
    let (top, bottom) = out.split_at_mut(split.min(w * h));
    let rows = (0..h.div_ceil(2), h.div_ceil(2)..h);
    let input = Window {
        depth: &frame.depth,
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
fn mask_owners(frame: &FrameData, n: usize) -> Vec<u16> {
    let mut owner = vec![u16::MAX; n];
    for (i, d) in frame.detections.iter().enumerate() {
        let i = i.min(u16::MAX as usize - 1) as u16;
        for (o, &m) in owner.iter_mut().zip(&d.mask) {
            if m && *o == u16::MAX {
                *o = i;
            }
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
    ///
    /// A valid depth is positive and finite, so its bits as a `u32` order as the values do
    /// (IEEE 754): the median is selected among integers, which is exact and cheaper than
    /// comparing floats with `total_cmp`.
    fn smooth_rows(&self, rows: std::ops::Range<usize>, out: &mut [f32]) {
        let (w, r) = (self.w, self.r);
        let mut buf: Vec<u32> = Vec::with_capacity((2 * r + 1).pow(2));
        let y0 = rows.start;
        for y in rows {
            let (ya, yb) = (y.saturating_sub(r), (y + r).min(self.h - 1));
            for x in 0..w {
                let k = y * w + x;
                let o = self.owner[k];
                if o == u16::MAX || !valid_depth(self.depth[k]) {
                    continue;
                }
                let (xa, xb) = (x.saturating_sub(r), (x + r).min(w - 1));
                buf.clear();
                for ny in ya..=yb {
                    let row = ny * w;
                    let owners = &self.owner[row + xa..=row + xb];
                    let depths = &self.depth[row + xa..=row + xb];
                    for (&oj, &z) in owners.iter().zip(depths) {
                        if oj == o && valid_depth(z) {
                            buf.push(z.to_bits());
                        }
                    }
                }
                out[(y - y0) * w + x] = f32::from_bits(median_bits(&mut buf));
            }
        }
    }
}

/// The median (the element at `len / 2` in ascending order) of `v`, reordering it.
pub(crate) fn median_bits(v: &mut [u32]) -> u32 {
    let n = v.len();
    *v.select_nth_unstable(n / 2).1
}

fn valid_depth(z: f32) -> bool {
    z > 0.0 && z.is_finite()
}
