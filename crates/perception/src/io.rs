//! Reading a folder of frames (format in `docs/perception-format.md`), and writing the PNGs the
//! synthetic tests render.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::geometry::{Camera, Intrinsics, Pose};
use crate::map::{Detection, FrameData};
use crate::PerceptionError;

/// A decoded image: width, height, channels, and 8- or 16-bit samples widened to u16.
struct Image {
    width: u32,
    height: u32,
    channels: usize,
    data: Vec<u16>,
    bits16: bool,
}

fn read_png(path: &Path) -> Result<Image, PerceptionError> {
    let file = File::open(path).map_err(|e| PerceptionError::io(path, "cannot open", e))?;
    let mut decoder = png::Decoder::new(file);
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder
        .read_info()
        .map_err(|e| PerceptionError::file(path, format!("not a readable PNG: {e}")))?;
    let mut buf = vec![0u8; reader.output_buffer_size()];
    let info = reader
        .next_frame(&mut buf)
        .map_err(|e| PerceptionError::file(path, format!("not a readable PNG: {e}")))?;
    let channels = info.color_type.samples();
    let bits16 = info.bit_depth == png::BitDepth::Sixteen;
    let bytes = &buf[..info.buffer_size()];
    let data: Vec<u16> = if bits16 {
        bytes
            .chunks_exact(2)
            .map(|c| u16::from_be_bytes([c[0], c[1]]))
            .collect()
    } else {
        bytes.iter().map(|&b| b as u16).collect()
    };
    Ok(Image {
        width: info.width,
        height: info.height,
        channels,
        data,
        bits16,
    })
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

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DetectionFile {
    label: String,
    score: f64,
    mask: String,
    #[serde(default)]
    embedding: Option<Vec<f32>>,
}

/// An entry of Grounded-SAM's `mask.json` (written by its `grounded_sam_demo.py`):
/// `{"value": 0, "label": "background"}` then `{"value": i, "label": name, "logit": score,
/// "box": [x0, y0, x1, y1]}` per detection.
#[derive(Deserialize)]
struct GroundedSamEntry {
    value: u16,
    label: String,
    #[serde(default)]
    logit: Option<f64>,
}

fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T, PerceptionError> {
    let text =
        std::fs::read_to_string(path).map_err(|e| PerceptionError::io(path, "cannot read", e))?;
    serde_json::from_str(&text).map_err(|e| PerceptionError::file(path, e.to_string()))
}

/// The frame folders of `dir`, sorted by name.
pub fn frame_dirs(dir: &Path) -> Result<Vec<PathBuf>, PerceptionError> {
    let entries = std::fs::read_dir(dir).map_err(|e| PerceptionError::io(dir, "cannot list", e))?;
    let mut frames: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .collect();
    frames.sort();
    if frames.is_empty() {
        return Err(PerceptionError::file(
            dir,
            "no frame folders (each frame is a folder with depth.png and pose.json)",
        ));
    }
    Ok(frames)
}

/// Loads one frame folder; `camera` is the intrinsics from the top-level `camera.json`, if any.
pub fn load_frame(dir: &Path, camera: Option<Intrinsics>) -> Result<FrameData, PerceptionError> {
    let local = dir.join("camera.json");
    let k: Intrinsics = if local.exists() {
        read_json(&local)?
    } else {
        camera.ok_or_else(|| {
            PerceptionError::file(
                &local,
                "no camera intrinsics (camera.json here or in the frames folder)",
            )
        })?
    };
    if !(k.fx > 0.0 && k.fy > 0.0 && k.width > 0 && k.height > 0) {
        return Err(PerceptionError::file(
            &local,
            "intrinsics need positive fx, fy, width, height",
        ));
    }
    let pose_path = dir.join("pose.json");
    let pose: Pose = read_json(&pose_path)?;
    if !pose.is_unit() {
        let n: f64 = pose.orientation.iter().map(|v| v * v).sum::<f64>().sqrt();
        return Err(PerceptionError::file(
            &pose_path,
            format!("orientation must be a unit quaternion [x, y, z, w], its norm is {n}"),
        ));
    }
    let depth_path = dir.join("depth.png");
    if !depth_path.exists() {
        return Err(PerceptionError::file(
            &depth_path,
            "missing (16-bit PNG, millimetres)",
        ));
    }
    let d = read_png(&depth_path)?;
    if d.width != k.width || d.height != k.height {
        return Err(PerceptionError::file(
            &depth_path,
            format!(
                "is {}×{}, the camera is {}×{}",
                d.width, d.height, k.width, k.height
            ),
        ));
    }
    if !d.bits16 || d.channels != 1 {
        return Err(PerceptionError::file(
            &depth_path,
            "must be a 16-bit greyscale PNG in millimetres",
        ));
    }
    let depth: Vec<f32> = d.data.iter().map(|&mm| mm as f32 / 1000.0).collect();
    let n = (k.width * k.height) as usize;
    let rgb_path = dir.join("rgb.png");
    let rgb = if rgb_path.exists() {
        let im = read_png(&rgb_path)?;
        if im.width != k.width || im.height != k.height || im.channels < 3 {
            return Err(PerceptionError::file(
                &rgb_path,
                format!("must be an RGB image of {}×{}", k.width, k.height),
            ));
        }
        let scale = |v: u16| if im.bits16 { (v >> 8) as u8 } else { v as u8 };
        Some(
            (0..n)
                .map(|i| {
                    let b = i * im.channels;
                    [
                        scale(im.data[b]),
                        scale(im.data[b + 1]),
                        scale(im.data[b + 2]),
                    ]
                })
                .collect(),
        )
    } else {
        None
    };
    let mask_of = |path: &Path, value: Option<u16>| -> Result<Vec<bool>, PerceptionError> {
        let im = read_png(path)?;
        if im.width != k.width || im.height != k.height {
            return Err(PerceptionError::file(
                path,
                format!(
                    "mask is {}×{}, the depth image is {}×{}",
                    im.width, im.height, k.width, k.height
                ),
            ));
        }
        Ok((0..n)
            .map(|i| {
                let v = im.data[i * im.channels];
                match value {
                    Some(x) => v == x,
                    None => v != 0,
                }
            })
            .collect())
    };
    let mut detections = Vec::new();
    let det_path = dir.join("detections.json");
    let gsam = dir.join("mask.json");
    if det_path.exists() {
        let list: Vec<DetectionFile> = read_json(&det_path)?;
        for (i, d) in list.into_iter().enumerate() {
            if !(0.0..=1.0).contains(&d.score) {
                return Err(PerceptionError::file(
                    &det_path,
                    format!("[{i}].score must be in [0, 1], got {}", d.score),
                ));
            }
            let mask = mask_of(&dir.join(&d.mask), None)?;
            detections.push(Detection {
                label: d.label,
                score: d.score,
                mask,
                embedding: d.embedding,
            });
        }
    } else if gsam.exists() {
        let entries: Vec<GroundedSamEntry> = read_json(&gsam)?;
        let labels = dir.join("labels.png");
        for e in entries.into_iter().filter(|e| e.value != 0) {
            // The demo writes names as "label(0.85)" in some versions: split the score off.
            let (label, score) = match e.label.split_once('(') {
                Some((l, s)) => (l.trim().to_string(), s.trim_end_matches(')').parse().ok()),
                None => (e.label.trim().to_string(), None),
            };
            let score: f64 = e.logit.or(score).unwrap_or(0.5).clamp(0.0, 1.0);
            detections.push(Detection {
                label,
                score,
                mask: mask_of(&labels, Some(e.value))?,
                embedding: None,
            });
        }
    }
    Ok(FrameData {
        camera: Camera::new(k, pose),
        depth,
        rgb,
        detections,
    })
}

/// The top-level intrinsics of a frames folder, if it has `camera.json`.
pub fn folder_camera(dir: &Path) -> Result<Option<Intrinsics>, PerceptionError> {
    let p = dir.join("camera.json");
    if p.exists() {
        Ok(Some(read_json(&p)?))
    } else {
        Ok(None)
    }
}
