//! JPEG colour (issue 33, item 7): ScanNet exports its colour as JPEG, at another size than the
//! depth. The JPEGs here are written by an encoder of its own (`jpeg-encoder`), not by coplan:
//! the synthetic ScanNet export's PNG colour re-encoded at twice the depth's size with its own
//! `intrinsic_color.txt`, and at the depth's size in the frames layout. Each build must give every
//! object the colour the PNG build gives it (within JPEG's error), so the colour names agree.

use std::path::{Path, PathBuf};

use coplan_perception::io::decode_png;
use coplan_perception::sequence::LoadOptions;
use coplan_perception::synthetic::{render_frames, render_scannet, room_objects, SynthConfig};
use coplan_perception::{build_map, colour_name, Build, Params};
use jpeg_encoder::{ColorType, Encoder};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("coplan-jpeg-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn small() -> SynthConfig {
    SynthConfig {
        frames: 6,
        ..SynthConfig::room()
    }
}

fn build(dir: &Path) -> Build {
    build_map(dir, Params::default(), &LoadOptions::default()).expect("the build")
}

/// An RGB8 PNG's pixels and size.
fn png_rgb(path: &Path) -> (Vec<[u8; 3]>, usize, usize) {
    let im = decode_png(&std::fs::read(path).expect("png"), path).expect("decodes");
    let c = im.channels;
    let px = (0..(im.width * im.height) as usize)
        .map(|i| [0, 1, 2].map(|k| im.data[i * c + k] as u8))
        .collect();
    (px, im.width as usize, im.height as usize)
}

/// Writes `px` (w × h) scaled up `s` times (each pixel an s × s block) as a JPEG at quality 92.
fn write_jpeg(path: &Path, px: &[[u8; 3]], w: usize, h: usize, s: usize) {
    let (sw, sh) = (w * s, h * s);
    let mut data = Vec::with_capacity(sw * sh * 3);
    for y in 0..sh {
        for x in 0..sw {
            data.extend_from_slice(&px[(y / s) * w + x / s]);
        }
    }
    Encoder::new_file(path, 92)
        .expect("create")
        .encode(&data, sw as u16, sh as u16, ColorType::Rgb)
        .expect("encode");
}

/// Every object's mean colour, in map order.
fn colours(b: &Build) -> Vec<[f64; 3]> {
    b.map
        .objects
        .iter()
        .map(|o| {
            let n = o.colour.1.max(1) as f64;
            o.colour.0.map(|c| c / n)
        })
        .collect()
}

fn assert_same_colours(png: &Build, jpeg: &Build) {
    let (a, b) = (colours(png), colours(jpeg));
    assert_eq!(a.len(), b.len(), "the same objects");
    let coloured = png.map.objects.iter().filter(|o| o.colour.1 > 0).count();
    assert!(
        coloured >= 3,
        "PNG colour read: {coloured} objects coloured"
    );
    for (i, (p, j)) in a.iter().zip(&b).enumerate() {
        if png.map.objects[i].colour.1 == 0 {
            assert_eq!(jpeg.map.objects[i].colour.1, 0, "object {i}");
            continue;
        }
        let off = (0..3).map(|k| (p[k] - j[k]).abs()).fold(0.0, f64::max);
        assert!(off < 12.0, "object {i}: PNG {p:?}, JPEG {j:?}");
        assert_eq!(colour_name(*p), colour_name(*j), "object {i}");
    }
}

#[test]
fn scannet_jpeg_colour_at_twice_the_depths_size_gives_the_pngs_colours() {
    let dir = tmp("scannet");
    render_scannet(&dir, &room_objects(), &small()).expect("render");
    let png = build(&dir);
    let k = std::fs::read_to_string(dir.join("intrinsic").join("intrinsic_depth.txt"))
        .expect("test I/O");
    let m: Vec<f64> = k
        .split_whitespace()
        .map(|t| t.parse().expect("test I/O"))
        .collect();
    // The colour camera: the same rays at twice the resolution (pixel centres at +0.5, so
    // every coordinate doubles).
    let mut c = m.clone();
    for i in [0, 2, 5, 6] {
        c[i] *= 2.0;
    }
    let text: Vec<String> = c.iter().map(|v| format!("{v}")).collect();
    std::fs::write(
        dir.join("intrinsic").join("intrinsic_color.txt"),
        text.chunks(4)
            .map(|r| r.join(" ") + "\n")
            .collect::<String>(),
    )
    .expect("test I/O");
    let colour = dir.join("color");
    let mut names: Vec<PathBuf> = std::fs::read_dir(&colour)
        .expect("test I/O")
        .map(|e| e.expect("test I/O").path())
        .collect();
    names.sort();
    for p in names {
        let (px, w, h) = png_rgb(&p);
        write_jpeg(&p.with_extension("jpg"), &px, w, h, 2);
        std::fs::remove_file(&p).expect("test I/O");
    }
    let jpeg = build(&dir);
    assert!(jpeg.warnings.is_empty(), "{:?}", jpeg.warnings);
    assert_same_colours(&png, &jpeg);
    // Without the colour camera, colour of another size is refused, naming both sizes.
    std::fs::remove_file(dir.join("intrinsic").join("intrinsic_color.txt")).expect("test I/O");
    let e = match build_map(&dir, Params::default(), &LoadOptions::default()) {
        Ok(_) => panic!("colour of another size without its camera was read"),
        Err(e) => e.to_string(),
    };
    assert!(
        e.contains(".jpg") && e.contains("intrinsic_color.txt"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn frames_layout_rgb_jpg_at_the_depths_size_gives_the_pngs_colours() {
    let dir = tmp("frames");
    render_frames(&dir, &room_objects(), &small()).expect("render");
    let png = build(&dir);
    let mut frames: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("test I/O")
        .map(|e| e.expect("test I/O").path())
        .filter(|p| p.join("rgb.png").exists())
        .collect();
    frames.sort();
    assert!(!frames.is_empty());
    for f in &frames {
        let (px, w, h) = png_rgb(&f.join("rgb.png"));
        write_jpeg(&f.join("rgb.jpg"), &px, w, h, 1);
        std::fs::remove_file(f.join("rgb.png")).expect("test I/O");
    }
    let jpeg = build(&dir);
    assert_same_colours(&png, &jpeg);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn broken_colour_images_are_errors_naming_the_file() {
    let dir = tmp("broken");
    render_frames(&dir, &room_objects(), &small()).expect("render");
    let mut frames: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("test I/O")
        .map(|e| e.expect("test I/O").path())
        .filter(|p| p.join("rgb.png").exists())
        .collect();
    frames.sort();
    let f = &frames[0];
    let (px, w, h) = png_rgb(&f.join("rgb.png"));
    std::fs::remove_file(f.join("rgb.png")).expect("test I/O");
    write_jpeg(&f.join("rgb.jpg"), &px, w, h, 1);
    let whole = std::fs::read(f.join("rgb.jpg")).expect("test I/O");
    for (what, bytes) in [
        ("truncated", whole[..whole.len() / 3].to_vec()),
        ("header only", whole[..20].to_vec()),
        ("not an image", b"GIF89a not really".to_vec()),
        ("empty", Vec::new()),
    ] {
        std::fs::write(f.join("rgb.jpg"), &bytes).expect("test I/O");
        let e = match build_map(&dir, Params::default(), &LoadOptions::default()) {
            Ok(_) => panic!("{what}: built"),
            Err(e) => e.to_string(),
        };
        assert!(e.contains("rgb.jpg"), "{what}: {e}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn mutated_jpegs_decode_or_are_refused_without_a_panic() {
    use coplan_core::random::SplitMix64;
    let dir = tmp("mutated");
    std::fs::create_dir_all(&dir).expect("test I/O");
    let px: Vec<[u8; 3]> = (0..64 * 48)
        .map(|i| [(i % 64 * 4) as u8, (i / 64 * 5) as u8, 90])
        .collect();
    let path = dir.join("c.jpg");
    write_jpeg(&path, &px, 64, 48, 1);
    let whole = std::fs::read(&path).expect("test I/O");
    let mut rng = SplitMix64::new(5);
    for _ in 0..400 {
        let mut b = whole.clone();
        for _ in 0..1 + rng.below(8) {
            let i = rng.below(b.len());
            b[i] = rng.below(256) as u8;
        }
        if rng.below(4) == 0 {
            b.truncate(rng.below(b.len()));
        }
        if let Ok(im) = coplan_perception::io::decode_jpeg(&b, &path) {
            assert_eq!(im.data.len(), (im.width * im.height * 3) as usize);
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}
