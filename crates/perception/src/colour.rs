//! Colour images as fusion takes them: one RGB triple per depth pixel. The image is a PNG or a
//! JPEG (read by `io`, [`crate::io::decode_jpeg`]). Where the colour camera differs from the depth camera, as
//! in a ScanNet export (colour 1296 × 968 with `intrinsic_color.txt`, depth 640 × 480 with
//! `intrinsic_depth.txt`), each depth pixel takes the colour pixel its ray falls in: the two
//! cameras are taken to share a centre of projection and axes, which is what ScanNet's exporter
//! writes (its depth is registered to the colour camera). Without the colour camera's
//! intrinsics an image of another size is refused, never stretched by a guess.

use std::path::Path;

use crate::geometry::Intrinsics;
use crate::PerceptionError;

/// A colour camera's focal lengths and principal point (pixels, the same pixel-centre
/// convention as the depth camera's); its size is the image's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColourCamera {
    /// Focal length along x, pixels.
    pub fx: f64,
    /// Focal length along y, pixels.
    pub fy: f64,
    /// Principal point x.
    pub cx: f64,
    /// Principal point y.
    pub cy: f64,
}

/// The colour at each pixel of the depth camera `k`, read from `path`. `colour` is the colour
/// camera, used when the image's size is not the depth's.
pub fn read_rgb(
    path: &Path,
    k: &Intrinsics,
    colour: Option<ColourCamera>,
) -> Result<Vec<[u8; 3]>, PerceptionError> {
    let im = crate::io::read_colour(path)?;
    if im.channels < 3 || im.indexed {
        return Err(PerceptionError::file(
            path,
            "must be an RGB image (this one is greyscale or palette)",
        ));
    }
    let scale = |v: u16| if im.bits16 { (v >> 8) as u8 } else { v as u8 };
    let at = |i: usize| {
        let b = i * im.channels;
        [
            scale(im.data[b]),
            scale(im.data[b + 1]),
            scale(im.data[b + 2]),
        ]
    };
    let (w, h) = (k.width as usize, k.height as usize);
    // Colour of the depth's size is taken as registered to it pixel for pixel (the usual
    // preprocessing of a ScanNet export resizes colour to the depth's size and keeps the full
    // size's intrinsics file, which then describes another image).
    if (im.width, im.height) == (k.width, k.height) {
        return Ok((0..w * h).map(at).collect());
    }
    let Some(c) = colour else {
        return Err(PerceptionError::file(
            path,
            format!(
                "is {}×{}, the depth camera is {}×{}: give the colour camera's intrinsics \
                 (ScanNet: intrinsic/intrinsic_color.txt) or colour of the depth's size",
                im.width, im.height, k.width, k.height
            ),
        ));
    };
    let (cw, ch) = (im.width as f64, im.height as f64);
    let mut out = Vec::with_capacity(w * h);
    for v in 0..h {
        // The ray through the depth pixel's centre, then the colour pixel it falls in; a ray
        // outside the colour image takes the nearest edge pixel.
        let y = (v as f64 + 0.5 - k.cy) / k.fy;
        let row = (c.fy * y + c.cy).floor().clamp(0.0, ch - 1.0) as usize;
        for u in 0..w {
            let x = (u as f64 + 0.5 - k.cx) / k.fx;
            let col = (c.fx * x + c.cx).floor().clamp(0.0, cw - 1.0) as usize;
            out.push(at(row * im.width as usize + col));
        }
    }
    Ok(out)
}
