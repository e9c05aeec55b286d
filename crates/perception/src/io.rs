//! Images: reading PNG (8/16-bit, low bit depths, palette indices kept), JPEG colour images
//! (ScanNet exports its colour as JPEG; decoded by `zune-jpeg`) and NumPy depth arrays,
//! writing the PNGs and arrays the synthetic sequences render. The layouts that use them are in
//! [`crate::sequence`], the detector formats in [`crate::detections`].

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use crate::PerceptionError;

/// Largest image any reader decodes, in pixels (width × height): 2²⁴, e.g. 4096 × 4096. A PNG
/// or `.npy` header declaring more is refused before any buffer is allocated, so one
/// allocation is at most 2²⁴ × 4 channels × 2 bytes = 128 MiB, whatever the header claims.
pub const MAX_IMAGE_PIXELS: u64 = 1 << 24;

/// A decoded image: width, height, channels, and samples widened to u16 (8- or 16-bit, or
/// 1/2/4-bit unpacked). A palette image keeps its indices (one channel), not the colours they
/// map to: label images are written as palette PNGs by PIL and many annotation tools, and their
/// indices are the labels.
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Samples per pixel.
    pub channels: usize,
    /// `width × height × channels` samples, row-major.
    pub data: Vec<u16>,
    /// 16-bit samples.
    pub bits16: bool,
    /// Palette indices, not colours.
    pub indexed: bool,
}

pub(crate) fn read_png(path: &Path) -> Result<Image, PerceptionError> {
    let bytes = std::fs::read(path).map_err(|e| PerceptionError::io(path, "cannot open", e))?;
    decode_png(&bytes, path)
}

/// Reads a colour image, PNG or JPEG, told apart by their signatures (not by the file name's
/// extension, which exporters get wrong).
pub(crate) fn read_colour(path: &Path) -> Result<Image, PerceptionError> {
    let bytes = std::fs::read(path).map_err(|e| PerceptionError::io(path, "cannot open", e))?;
    if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
        decode_jpeg(&bytes, path)
    } else if bytes.starts_with(b"\x89PNG") {
        decode_png(&bytes, path)
    } else {
        Err(PerceptionError::file(
            path,
            "is neither a PNG nor a JPEG (colour images must be one of them)",
        ))
    }
}

/// Decodes a JPEG held in memory to 8-bit RGB (greyscale and CMYK JPEGs are converted; `path`
/// names it in errors). At most [`MAX_IMAGE_PIXELS`] pixels, checked from the header before the
/// image is decoded.
pub fn decode_jpeg(bytes: &[u8], path: &Path) -> Result<Image, PerceptionError> {
    use zune_jpeg::zune_core::colorspace::ColorSpace;
    use zune_jpeg::zune_core::options::DecoderOptions;
    let side = 1usize << 14;
    // Strict: a truncated or corrupt file is an error. zune-jpeg's lenient default decodes a
    // JPEG cut at a third and fills the rest grey, and grey objects are wrong colours to ground
    // "the red box" on.
    let options = DecoderOptions::default()
        .set_strict_mode(true)
        .jpeg_set_out_colorspace(ColorSpace::RGB)
        .set_max_width(side)
        .set_max_height(side);
    let mut decoder = zune_jpeg::JpegDecoder::new_with_options(bytes, options);
    let bad = |e: zune_jpeg::errors::DecodeErrors| {
        PerceptionError::file(path, format!("not a readable JPEG: {e:?}"))
    };
    decoder.decode_headers().map_err(bad)?;
    let (w, h) = decoder
        .dimensions()
        .ok_or_else(|| PerceptionError::file(path, "not a readable JPEG: no image size"))?;
    if (w as u64) * (h as u64) > MAX_IMAGE_PIXELS {
        return Err(PerceptionError::file(
            path,
            format!("is {w} × {h}: more than {MAX_IMAGE_PIXELS} pixels"),
        ));
    }
    // zune-jpeg decodes a file cut short, even in strict mode, filling the rest grey. A whole
    // file ends its last scan with an end-of-image marker: inside a scan's entropy-coded data a
    // 0xFF byte is always followed by 0x00 or a restart marker, so the last FF D9 after the
    // last start-of-scan (FF DA) is the image's own end, not an embedded thumbnail's.
    let last = |m: [u8; 2]| bytes.windows(2).rposition(|p| p == m);
    if !matches!((last([0xFF, 0xDA]), last([0xFF, 0xD9])), (Some(sos), Some(eoi)) if eoi > sos) {
        return Err(PerceptionError::file(
            path,
            "not a readable JPEG: it ends before its image does (no end-of-image marker after \
             the last scan; a file cut short?)",
        ));
    }
    let rgb = decoder.decode().map_err(bad)?;
    if rgb.len() != w * h * 3 {
        return Err(PerceptionError::file(
            path,
            format!(
                "not a readable JPEG: {} bytes decoded for {w} × {h} RGB",
                rgb.len()
            ),
        ));
    }
    Ok(Image {
        width: w as u32,
        height: h as u32,
        channels: 3,
        data: rgb.into_iter().map(u16::from).collect(),
        bits16: false,
        indexed: false,
    })
}

/// Decodes a PNG held in memory (`path` names it in errors); the file readers call this. At
/// most [`MAX_IMAGE_PIXELS`] pixels.
pub fn decode_png(bytes: &[u8], path: &Path) -> Result<Image, PerceptionError> {
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::IDENTITY);
    let mut reader = decoder
        .read_info()
        .map_err(|e| PerceptionError::file(path, format!("not a readable PNG: {e}")))?;
    let (iw, ih) = (reader.info().width, reader.info().height);
    if u64::from(iw) * u64::from(ih) > MAX_IMAGE_PIXELS {
        return Err(PerceptionError::file(
            path,
            format!("is {iw} × {ih}: more than {MAX_IMAGE_PIXELS} pixels"),
        ));
    }
    let mut buf = vec![0u8; reader.output_buffer_size()];
    let info = reader
        .next_frame(&mut buf)
        .map_err(|e| PerceptionError::file(path, format!("not a readable PNG: {e}")))?;
    let channels = info.color_type.samples();
    let bits = info.bit_depth as usize;
    let (w, h) = (info.width as usize, info.height as usize);
    let line = info.line_size;
    let mut data = Vec::with_capacity(w * h * channels);
    for row in buf[..info.buffer_size()].chunks_exact(line).take(h) {
        match bits {
            16 => data.extend(
                row.chunks_exact(2)
                    .take(w * channels)
                    .map(|c| u16::from_be_bytes([c[0], c[1]])),
            ),
            8 => data.extend(row.iter().take(w * channels).map(|&b| b as u16)),
            b => {
                // 1, 2 or 4 bits per sample, most significant first, rows byte-aligned.
                let per = 8 / b;
                let mask = (1u16 << b) - 1;
                data.extend((0..w * channels).map(|i| {
                    let byte = row[i / per] as u16;
                    let shift = 8 - b * (i % per + 1);
                    (byte >> shift) & mask
                }));
            }
        }
    }
    Ok(Image {
        width: info.width,
        height: info.height,
        channels,
        data,
        bits16: bits == 16,
        indexed: info.color_type == png::ColorType::Indexed,
    })
}

/// A depth image in metres (0: no reading) and its size, from a 16-bit PNG (`scale` units per
/// metre) or a NumPy `.npy` array of shape (height, width): float32/float64 in metres (divided
/// by `float_scale` if one is given), or uint16 in `scale` units.
pub(crate) fn read_depth(
    path: &Path,
    scale: f64,
    float_scale: Option<f64>,
) -> Result<(u32, u32, Vec<f32>), PerceptionError> {
    let bytes = std::fs::read(path).map_err(|e| PerceptionError::io(path, "cannot read", e))?;
    decode_depth(&bytes, path, scale, float_scale)
}

/// The depth reader (`read_depth`) on bytes held in memory: a `.npy` if `path` ends so, else a
/// PNG (`path` also names the file in errors). At most [`MAX_IMAGE_PIXELS`] pixels.
pub fn decode_depth(
    bytes: &[u8],
    path: &Path,
    scale: f64,
    float_scale: Option<f64>,
) -> Result<(u32, u32, Vec<f32>), PerceptionError> {
    let clean = |v: f32| if v.is_finite() && v > 0.0 { v } else { 0.0 };
    if path.extension().is_some_and(|e| e == "npy") {
        let (h, w, values) = decode_npy(bytes, path)?;
        let div = match values {
            NpyData::Float(_) => float_scale.unwrap_or(1.0),
            NpyData::U16(_) => scale,
        };
        let depth = match values {
            NpyData::Float(v) => v.into_iter().map(|d| clean((d / div) as f32)).collect(),
            NpyData::U16(v) => v
                .into_iter()
                .map(|d| clean((d as f64 / div) as f32))
                .collect(),
        };
        return Ok((w as u32, h as u32, depth));
    }
    let d = decode_png(bytes, path)?;
    if !d.bits16 || d.channels != 1 {
        return Err(PerceptionError::file(
            path,
            "must be a 16-bit greyscale PNG (depth units set by --depth-scale; millimetres by default)",
        ));
    }
    let depth = d
        .data
        .iter()
        .map(|&v| clean((v as f64 / scale) as f32))
        .collect();
    Ok((d.width, d.height, depth))
}

enum NpyData {
    Float(Vec<f64>),
    U16(Vec<u16>),
}

/// A 2-D NumPy array (format versions 1–3, C order, little-endian float32, float64 or uint16).
fn decode_npy(bytes: &[u8], path: &Path) -> Result<(usize, usize, NpyData), PerceptionError> {
    let bad = |why: &str| PerceptionError::file(path, format!("not a depth .npy: {why}"));
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return Err(bad("no NumPy magic"));
    }
    let (hlen, start) = match bytes[6] {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10),
        2 | 3 if bytes.len() >= 12 => (
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
            12,
        ),
        v => return Err(bad(&format!("format version {v}"))),
    };
    let header = bytes
        .get(start..start + hlen)
        .and_then(|h| std::str::from_utf8(h).ok())
        .ok_or_else(|| bad("truncated header"))?;
    let field = |key: &str| -> Option<&str> {
        let i = header.find(&format!("'{key}'"))? + key.len() + 2;
        Some(header[i..].trim_start_matches([' ', ':']))
    };
    let descr = field("descr")
        .and_then(|r| r.strip_prefix('\'').and_then(|r| r.split('\'').next()))
        .ok_or_else(|| bad("no descr"))?;
    if field("fortran_order").is_some_and(|r| r.starts_with("True")) {
        return Err(bad("Fortran order (save with np.ascontiguousarray)"));
    }
    let shape: Vec<usize> = field("shape")
        .and_then(|r| r.strip_prefix('(').and_then(|r| r.split(')').next()))
        .map(|r| {
            r.split(',')
                .map(str::trim)
                .filter(|t| !t.is_empty())
                .map(|t| t.parse().unwrap_or(0))
                .collect()
        })
        .ok_or_else(|| bad("no shape"))?;
    let [h, w] = shape[..] else {
        return Err(bad(&format!("shape {shape:?}, expected (height, width)")));
    };
    let n = h
        .checked_mul(w)
        .filter(|&n| n as u64 <= MAX_IMAGE_PIXELS)
        .ok_or_else(|| {
            bad(&format!(
                "shape ({h}, {w}): more than {MAX_IMAGE_PIXELS} pixels"
            ))
        })?;
    let body = &bytes[start + hlen..];
    let take = |size: usize| -> Result<&[u8], PerceptionError> {
        body.get(..n * size)
            .ok_or_else(|| bad(&format!("{} bytes of data for {h} × {w}", body.len())))
    };
    let data = match descr {
        "<f4" => NpyData::Float(
            take(4)?
                .chunks_exact(4)
                .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]) as f64)
                .collect(),
        ),
        "<f8" => NpyData::Float(
            take(8)?
                .chunks_exact(8)
                .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
                .collect(),
        ),
        "<u2" => NpyData::U16(
            take(2)?
                .chunks_exact(2)
                .map(|c| u16::from_le_bytes([c[0], c[1]]))
                .collect(),
        ),
        d => {
            return Err(bad(&format!(
                "dtype {d}, expected float32, float64 or uint16"
            )))
        }
    };
    Ok((h, w, data))
}

/// Writes a 2-D little-endian float32 `.npy` (the synthetic sequences' float depth).
pub fn write_npy_f32(
    path: &Path,
    width: u32,
    height: u32,
    v: &[f32],
) -> Result<(), PerceptionError> {
    let mut header =
        format!("{{'descr': '<f4', 'fortran_order': False, 'shape': ({height}, {width}), }}");
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend((header.len() as u16).to_le_bytes());
    out.extend(header.as_bytes());
    out.extend(v.iter().flat_map(|x| x.to_le_bytes()));
    std::fs::write(path, out).map_err(|e| PerceptionError::io(path, "cannot write", e))
}

/// A JSON file parsed as `T`; errors name the file.
pub(crate) fn read_json<T: for<'de> serde::Deserialize<'de>>(
    path: &Path,
) -> Result<T, PerceptionError> {
    let text =
        std::fs::read_to_string(path).map_err(|e| PerceptionError::io(path, "cannot read", e))?;
    serde_json::from_str(&text).map_err(|e| PerceptionError::file(path, e.to_string()))
}

/// Writes a 16-bit greyscale PNG (depth in millimetres).
pub fn write_depth_png(
    path: &Path,
    width: u32,
    height: u32,
    mm: &[u16],
) -> Result<(), PerceptionError> {
    let f = File::create(path).map_err(|e| PerceptionError::io(path, "cannot create", e))?;
    let mut enc = png::Encoder::new(BufWriter::new(f), width, height);
    enc.set_color(png::ColorType::Grayscale);
    enc.set_depth(png::BitDepth::Sixteen);
    let mut w = enc
        .write_header()
        .map_err(|e| PerceptionError::file(path, e.to_string()))?;
    let bytes: Vec<u8> = mm.iter().flat_map(|v| v.to_be_bytes()).collect();
    w.write_image_data(&bytes)
        .map_err(|e| PerceptionError::file(path, e.to_string()))
}

/// Writes an 8-bit greyscale or RGB PNG.
pub fn write_png8(
    path: &Path,
    width: u32,
    height: u32,
    channels: usize,
    data: &[u8],
) -> Result<(), PerceptionError> {
    let f = File::create(path).map_err(|e| PerceptionError::io(path, "cannot create", e))?;
    let mut enc = png::Encoder::new(BufWriter::new(f), width, height);
    enc.set_color(if channels == 3 {
        png::ColorType::Rgb
    } else {
        png::ColorType::Grayscale
    });
    enc.set_depth(png::BitDepth::Eight);
    let mut w = enc
        .write_header()
        .map_err(|e| PerceptionError::file(path, e.to_string()))?;
    w.write_image_data(data)
        .map_err(|e| PerceptionError::file(path, e.to_string()))
}

/// Writes an 8-bit palette PNG whose pixel values are `indices` (a label image as PIL writes
/// one); the palette gives index i a distinct colour.
pub fn write_indexed_png(
    path: &Path,
    width: u32,
    height: u32,
    indices: &[u8],
) -> Result<(), PerceptionError> {
    let f = File::create(path).map_err(|e| PerceptionError::io(path, "cannot create", e))?;
    let mut enc = png::Encoder::new(BufWriter::new(f), width, height);
    enc.set_color(png::ColorType::Indexed);
    enc.set_depth(png::BitDepth::Eight);
    let palette: Vec<u8> = (0..=255u8)
        .flat_map(|i| [i.wrapping_mul(67), i.wrapping_mul(151), i.wrapping_mul(29)])
        .collect();
    enc.set_palette(palette);
    let mut w = enc
        .write_header()
        .map_err(|e| PerceptionError::file(path, e.to_string()))?;
    w.write_image_data(indices)
        .map_err(|e| PerceptionError::file(path, e.to_string()))
}
