//! The detector's output for one frame, in the three shapes detectors write:
//!
//! - coplan's own `detections.json`: a list of `{label, score, mask, embedding?}` with one mask
//!   PNG per detection;
//! - Grounded-SAM-2's results JSON (`{"annotations": [{"class_name", "bbox", "segmentation":
//!   {"size": [h, w], "counts": …}, "score"}], …}`, what its demos write with
//!   `DUMP_JSON_RESULTS`), masks as COCO run-length encodings, compressed strings or count lists;
//! - Grounded-SAM's `mask.json` with a label image `labels.png` whose pixel values (grey or
//!   palette indices) are the entries' `value`s.
//!
//! Every error names the file and the entry at fault.

use std::path::Path;

use serde::Deserialize;

use crate::io::{decode_png, read_json, MAX_IMAGE_PIXELS};
use crate::map::frame::Detection;
use crate::PerceptionError;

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

/// Grounded-SAM-2's results file.
#[derive(Deserialize)]
struct Gsam2Results {
    annotations: Vec<Gsam2Annotation>,
    #[serde(default)]
    img_width: Option<u32>,
    #[serde(default)]
    img_height: Option<u32>,
}

#[derive(Deserialize)]
struct Gsam2Annotation {
    class_name: String,
    segmentation: Rle,
    #[serde(default)]
    score: Option<ScoreField>,
    #[serde(default)]
    embedding: Option<Vec<f32>>,
}

/// Most detections one frame may have, in any format: each holds a mask of the image's size, so
/// a small file of many entries (a Grounded-SAM-2 RLE of one run is a few bytes) would otherwise
/// make gigabytes of masks. More are refused, naming the file.
pub const MAX_DETECTIONS: usize = 256;

fn check_count(path: &Path, n: usize) -> Result<(), PerceptionError> {
    if n > MAX_DETECTIONS {
        return Err(PerceptionError::file(
            path,
            format!("{n} detections: at most {MAX_DETECTIONS} per frame"),
        ));
    }
    Ok(())
}

/// The demos write a score as a number or, from SAM 2's per-mask scores, a one-element list.
#[derive(Deserialize)]
#[serde(untagged)]
enum ScoreField {
    One(f64),
    List(Vec<f64>),
}

/// A COCO run-length encoding: `size` is `[height, width]`; `counts` alternate runs of 0 and 1
/// in column-major order, starting with 0.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct Rle {
    /// `[height, width]`.
    pub size: [usize; 2],
    /// The runs, compressed (pycocotools' string) or plain.
    pub counts: RleCounts,
}

/// The two spellings of RLE counts.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum RleCounts {
    /// pycocotools' compressed string.
    Compressed(String),
    /// Plain run lengths.
    Plain(Vec<u64>),
}

/// Decodes pycocotools' compressed counts: each count is a little-endian sequence of 5-bit
/// groups (characters from 48), bit 0x20 meaning "more follows" and 0x10 in the last group the
/// sign; from the third count on, a count is stored as its difference from the count two
/// before. Returns `None` on a malformed string.
pub fn decode_counts(s: &str) -> Option<Vec<u64>> {
    let bytes = s.as_bytes();
    let mut counts: Vec<i64> = Vec::new();
    let mut p = 0;
    while p < bytes.len() {
        let mut x: i64 = 0;
        let mut k = 0;
        loop {
            let c = (*bytes.get(p)? as i64) - 48;
            // At most 12 groups (60 bits), so the sign extension below shifts by less than 64.
            if !(0..64).contains(&c) || k >= 12 {
                return None;
            }
            x |= (c & 0x1f) << (5 * k);
            p += 1;
            k += 1;
            if c & 0x20 == 0 {
                if c & 0x10 != 0 {
                    x |= -1i64 << (5 * k);
                }
                break;
            }
        }
        if counts.len() > 2 {
            x = x.checked_add(counts[counts.len() - 2])?;
        }
        counts.push(x);
    }
    counts.into_iter().map(|c| u64::try_from(c).ok()).collect()
}

/// Encodes counts the way pycocotools does (the inverse of [`decode_counts`]).
pub fn encode_counts(counts: &[u64]) -> String {
    let mut out = String::new();
    for (i, &c) in counts.iter().enumerate() {
        let mut x = c as i64;
        if i > 2 {
            x -= counts[i - 2] as i64;
        }
        loop {
            let mut c = x & 0x1f;
            x >>= 5;
            let more = if c & 0x10 != 0 { x != -1 } else { x != 0 };
            if more {
                c |= 0x20;
            }
            out.push((c as u8 + 48) as char);
            if !more {
                break;
            }
        }
    }
    out
}

impl Rle {
    /// The mask, row-major `width × height`, or why it cannot be decoded.
    pub fn decode(&self, width: usize, height: usize) -> Result<Vec<bool>, String> {
        let [h, w] = self.size;
        if (w, h) != (width, height) {
            return Err(format!(
                "segmentation size is [{h}, {w}] (height, width), the image is {height} × {width}"
            ));
        }
        let counts = match &self.counts {
            RleCounts::Plain(c) => c.clone(),
            RleCounts::Compressed(s) => {
                decode_counts(s).ok_or("segmentation counts are not a valid COCO RLE string")?
            }
        };
        let pixels = (w as u64)
            .checked_mul(h as u64)
            .filter(|&n| n <= MAX_IMAGE_PIXELS)
            .ok_or_else(|| {
                format!("segmentation size [{h}, {w}] is more than {MAX_IMAGE_PIXELS} pixels")
            })?;
        let total = counts
            .iter()
            .try_fold(0u64, |a, &c| a.checked_add(c))
            .filter(|&t| t == pixels)
            .ok_or_else(|| {
                let sum: u128 = counts.iter().map(|&c| u128::from(c)).sum();
                format!("segmentation runs cover {sum} pixels, the image has {pixels}")
            })?;
        let mut mask = vec![false; total as usize];
        let mut i = 0usize;
        for (k, &c) in counts.iter().enumerate() {
            if k % 2 == 1 {
                for j in i..i + c as usize {
                    // Column-major: index j is column j / h, row j % h.
                    mask[(j % h) * w + j / h] = true;
                }
            }
            i += c as usize;
        }
        Ok(mask)
    }

    /// The RLE of a row-major mask (for writing test data).
    pub fn encode(mask: &[bool], width: usize, height: usize) -> Rle {
        let mut counts = Vec::new();
        let mut current = false;
        let mut run = 0u64;
        for x in 0..width {
            for y in 0..height {
                let m = mask[y * width + x];
                if m != current {
                    counts.push(run);
                    run = 0;
                    current = m;
                }
                run += 1;
            }
        }
        counts.push(run);
        Rle {
            size: [height, width],
            counts: RleCounts::Compressed(encode_counts(&counts)),
        }
    }
}

fn check_score(path: &Path, what: &str, score: f64) -> Result<f64, PerceptionError> {
    if !(0.0..=1.0).contains(&score) {
        return Err(PerceptionError::file(
            path,
            format!("{what} must be in [0, 1], got {score}"),
        ));
    }
    Ok(score)
}

/// A label as a detector phrased it, trimmed; an empty one is an error naming the entry.
fn check_label(path: &Path, what: &str, label: &str) -> Result<String, PerceptionError> {
    let l = label.split_whitespace().collect::<Vec<_>>().join(" ");
    if l.is_empty() {
        return Err(PerceptionError::file(
            path,
            format!("{what} is empty (a detection needs a label)"),
        ));
    }
    Ok(l)
}

/// A binary mask from a PNG: non-zero pixels (first channel) are the object.
fn mask_png(path: &Path, width: usize, height: usize) -> Result<Vec<bool>, PerceptionError> {
    let labels = label_image(path, width, height)?;
    Ok(labels.into_iter().map(|v| v != 0).collect())
}

/// A label image's values per pixel: grey level or palette index (first channel of colour).
fn label_image(path: &Path, width: usize, height: usize) -> Result<Vec<u16>, PerceptionError> {
    let bytes = std::fs::read(path).map_err(|e| PerceptionError::io(path, "cannot open", e))?;
    label_image_from_bytes(&bytes, path, width, height)
}

/// A label image held in memory (`path` names it in errors), which must be `width × height`:
/// its values per pixel, row-major; the file reader calls this.
pub fn label_image_from_bytes(
    bytes: &[u8],
    path: &Path,
    width: usize,
    height: usize,
) -> Result<Vec<u16>, PerceptionError> {
    let im = decode_png(bytes, path)?;
    if (im.width as usize, im.height as usize) != (width, height) {
        return Err(PerceptionError::file(
            path,
            format!(
                "mask is {}×{}, the depth image is {width}×{height}",
                im.width, im.height
            ),
        ));
    }
    Ok((0..width * height)
        .map(|i| im.data[i * im.channels])
        .collect())
}

/// The detections in folder `dir` (for the frames layout, the frame's folder): `detections.json`
/// (coplan's list or a Grounded-SAM-2 results object), or `mask.json` with `labels.png`; none
/// if neither exists. Masks must be `width × height`.
pub fn read_detections(
    dir: &Path,
    width: usize,
    height: usize,
) -> Result<Vec<Detection>, PerceptionError> {
    let det_path = dir.join("detections.json");
    let gsam = dir.join("mask.json");
    if det_path.exists() {
        let value: serde_json::Value = read_json(&det_path)?;
        if value.get("annotations").is_some() {
            return gsam2(&det_path, value, width, height);
        }
        let list: Vec<DetectionFile> = serde_json::from_value(value)
            .map_err(|e| PerceptionError::file(&det_path, e.to_string()))?;
        check_count(&det_path, list.len())?;
        let mut out = Vec::new();
        for (i, d) in list.into_iter().enumerate() {
            let score = check_score(&det_path, &format!("[{i}].score"), d.score)?;
            let label = check_label(&det_path, &format!("[{i}].label"), &d.label)?;
            out.push(Detection {
                label,
                score,
                mask: mask_png(&dir.join(&d.mask), width, height)?,
                embedding: d.embedding,
            });
        }
        Ok(out)
    } else if gsam.exists() {
        let entries: Vec<GroundedSamEntry> = read_json(&gsam)?;
        check_count(&gsam, entries.len())?;
        let labels_path = dir.join("labels.png");
        if !labels_path.exists() {
            return Err(PerceptionError::file(
                &labels_path,
                "missing: mask.json names its detections by their values in labels.png",
            ));
        }
        let labels = label_image(&labels_path, width, height)?;
        let mut out = Vec::new();
        for (i, e) in entries
            .into_iter()
            .enumerate()
            .filter(|(_, e)| e.value != 0)
        {
            // The demo writes names as "label(0.85)" in some versions: split the score off.
            let (label, score) = match e.label.split_once('(') {
                Some((l, s)) => (l.to_string(), s.trim_end_matches(')').parse().ok()),
                None => (e.label.clone(), None),
            };
            let label = check_label(&gsam, &format!("[{i}].label"), &label)?;
            let score: f64 = e.logit.or(score).unwrap_or(0.5).clamp(0.0, 1.0);
            let mask: Vec<bool> = labels.iter().map(|&v| v == e.value).collect();
            if !mask.iter().any(|&m| m) {
                return Err(PerceptionError::file(
                    &labels_path,
                    format!(
                        "no pixel has value {} ({label} in mask.json); is it an RGB rendering \
                         rather than the index image?",
                        e.value
                    ),
                ));
            }
            out.push(Detection {
                label,
                score,
                mask,
                embedding: None,
            });
        }
        Ok(out)
    } else {
        Ok(Vec::new())
    }
}

/// The detections of a Grounded-SAM-2 results object (`detections.json` with `annotations`)
/// already parsed as JSON; `path` names the file in errors. Masks must be `width × height`.
pub fn gsam2(
    path: &Path,
    value: serde_json::Value,
    width: usize,
    height: usize,
) -> Result<Vec<Detection>, PerceptionError> {
    let r: Gsam2Results = serde_json::from_value(value).map_err(|e| {
        PerceptionError::file(path, format!("a Grounded-SAM-2 results file, but {e}"))
    })?;
    if let (Some(w), Some(h)) = (r.img_width, r.img_height) {
        if (w as usize, h as usize) != (width, height) {
            return Err(PerceptionError::file(
                path,
                format!(
                    "img_width × img_height is {w} × {h}, the depth image is {width} × {height}"
                ),
            ));
        }
    }
    check_count(path, r.annotations.len())?;
    let mut out = Vec::new();
    for (i, a) in r.annotations.into_iter().enumerate() {
        let what = format!("annotations[{i}]");
        let score = match a.score {
            Some(ScoreField::One(s)) => s,
            Some(ScoreField::List(l)) => *l.first().unwrap_or(&0.5),
            None => 0.5,
        };
        let score = check_score(path, &format!("{what}.score"), score)?;
        let label = check_label(path, &format!("{what}.class_name"), &a.class_name)?;
        let mask = a
            .segmentation
            .decode(width, height)
            .map_err(|e| PerceptionError::file(path, format!("{what}: {e}")))?;
        out.push(Detection {
            label,
            score,
            mask,
            embedding: a.embedding,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_round_trip_including_large_and_shrinking_runs() {
        let cases: Vec<Vec<u64>> = vec![
            vec![0],
            vec![12],
            vec![3, 4, 5],
            vec![100, 2, 1, 70000, 3, 1, 0, 999_999],
            vec![5, 40, 3, 2, 60, 1, 1, 1, 31, 32, 33, 15, 16, 17],
        ];
        for c in cases {
            let s = encode_counts(&c);
            assert!(s.bytes().all(|b| (48..112).contains(&b)), "{s}");
            assert_eq!(decode_counts(&s), Some(c.clone()), "{s}");
        }
    }

    #[test]
    fn known_pycocotools_strings_decode() {
        // A 4×4 mask with rows 1–2, columns 1–2 set: runs (column-major) of 5 zeros, 2 ones,
        // 2 zeros, 2 ones, 5 zeros. From the fourth count on the string holds the difference
        // from the count two before (2 − 2 = 0, 5 − 2 = 3).
        assert_eq!(encode_counts(&[5, 2, 2, 2, 5]), "52203");
        let c = Rle {
            size: [4, 4],
            counts: RleCounts::Compressed("52203".into()),
        };
        let mask = c.decode(4, 4).expect("decodes");
        let set: Vec<usize> = (0..16).filter(|&i| mask[i]).collect();
        assert_eq!(set, vec![5, 6, 9, 10]);
        // A negative difference (1 − 2 = −1) is one group with the sign bit: 31 + 48 = 'O'.
        assert_eq!(encode_counts(&[10, 2, 1, 1, 2]), ":21O1");
        let n = Rle {
            size: [4, 4],
            counts: RleCounts::Compressed(":21O1".into()),
        };
        let mask = n.decode(4, 4).expect("decodes");
        let set: Vec<usize> = (0..16).filter(|&i| mask[i]).collect();
        assert_eq!(set, vec![7, 10, 14]);
        let plain = Rle {
            size: [4, 4],
            counts: RleCounts::Plain(vec![10, 2, 1, 1, 2]),
        };
        assert_eq!(plain.decode(4, 4), Ok(mask));
    }

    #[test]
    fn masks_round_trip_through_rle_and_bad_sizes_are_named() {
        let (w, h) = (7, 5);
        let mask: Vec<bool> = (0..w * h).map(|i| (i * 7 + i / 3) % 5 < 2).collect();
        let r = Rle::encode(&mask, w, h);
        assert_eq!(r.decode(w, h), Ok(mask));
        let e = r.decode(5, 7).expect_err("wrong size");
        assert!(e.contains("[5, 7]"), "{e}");
        let short = Rle {
            size: [h, w],
            counts: RleCounts::Plain(vec![3, 4]),
        };
        assert!(short.decode(w, h).expect_err("short").contains("cover 7"));
        assert!(decode_counts("\u{7f}").is_none());
    }
}
