//! Fusing one 640×480 RGB-D frame into a map of 500 k Gaussians. The map is a lattice of
//! Gaussians filling the arena's lower 0.44 m. Two frames:
//! - the synthetic sequence's first view, ray-cast exactly, with four exact masks, no colour
//!   and poses as given (issue 19's case; target under 50 ms);
//! - a frame rendered by MuJoCo (`benches/data/rendered-frame`: development site 3, frame 11, at
//!   issue 33's realistic level: masks eroded or dilated by up to 3 px, depth noise and holes,
//!   a false detection), with RGB, eight masks (the seven rendered and their two adjacent boxes
//!   as one more, overlapping "box" detection, as detectors emit) and registration running
//!   (issue 33's case; target 33 ms).
#![allow(missing_docs)]

use coplan_perception::geometry::Intrinsics;
use coplan_perception::map::{Detection, FrameData, Map, Params, NO_OBJECT};
use coplan_perception::sequence::{LoadOptions, Sequence};
use coplan_perception::synthetic::{camera, cast, default_objects};
use criterion::{criterion_group, criterion_main, BatchSize, Criterion};

fn big_map() -> Map {
    let mut m = Map::new(Params::default());
    let v = m.params.voxel;
    'outer: for iz in 0..11 {
        for iy in 0..150 {
            for ix in 0..304 {
                let p = [
                    (ix as f64 + 0.5) * v,
                    (iy as f64 + 0.5) * v,
                    (iz as f64 + 0.5) * v,
                ];
                m.insert_point(p, NO_OBJECT, 0.0);
                m.insert_point(p, NO_OBJECT, 0.0);
                if m.gaussians.len() >= 500_000 {
                    break 'outer;
                }
            }
        }
    }
    assert_eq!(m.gaussians.len(), 500_000);
    m
}

fn frame() -> FrameData {
    let k = Intrinsics {
        fx: 520.0,
        fy: 520.0,
        cx: 320.0,
        cy: 240.0,
        width: 640,
        height: 480,
    };
    let cam = camera(0, 16, k);
    let objects = default_objects();
    let (depth, label) = cast(&cam, &objects);
    let detections = (0..objects.len())
        .map(|i| Detection {
            label: objects[i].label.clone(),
            score: 0.9,
            mask: label.iter().map(|l| *l == Some(i)).collect(),
            embedding: None,
        })
        .filter(|d| d.mask.iter().any(|&m| m))
        .collect();
    FrameData {
        camera: cam,
        depth: depth.iter().map(|&d| d as f32).collect(),
        rgb: None,
        detections,
    }
}

/// The MuJoCo-rendered frames: the one before (fused into the map beforehand, so registration
/// has surfaces to pair with, as it has in a survey) and the timed one, with its eight
/// detections and colour.
fn rendered_frames() -> (FrameData, FrameData) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/data/rendered-frame");
    let seq = Sequence::open(&dir, LoadOptions::default()).expect("the rendered frames' folder");
    let load = |i| seq.load(i).expect("it loads").expect("it has a pose");
    let f = load(1);
    assert_eq!(f.detections.len(), 8);
    assert!(f.rgb.is_some());
    (load(0), f)
}

fn fuse(c: &mut Criterion) {
    let map = big_map();
    let f = frame();
    let (before, rendered) = rendered_frames();
    let mut g = c.benchmark_group("fuse");
    g.sample_size(10);
    g.bench_function("640x480_into_500k", |b| {
        b.iter_batched(
            || map.clone(),
            |mut m| {
                let r = m.fuse(&f);
                assert!(!r.associations.is_empty());
                m
            },
            BatchSize::LargeInput,
        )
    });
    let mut registered = map.clone();
    registered.fuse_as_given(&before);
    registered.params.register = true;
    g.bench_function("rendered_8_masks_rgb_registered_into_500k", |b| {
        b.iter_batched(
            || registered.clone(),
            |mut m| {
                let r = m.fuse(&rendered);
                assert_eq!(r.associations.len(), 8);
                assert!(
                    r.registration.pairs > 0,
                    "registration ran: {:?}",
                    r.registration
                );
                m
            },
            BatchSize::LargeInput,
        )
    });
    g.bench_function("render_640x480_500k", |b| b.iter(|| map.render(&f.camera)));
    // The in-mask median of the rendered frame (its depth is noisy enough that fusion runs it).
    g.bench_function("smooth_rendered_8_masks", |b| {
        b.iter(|| coplan_perception::map::smooth_in_masks(&rendered.view(), 2))
    });
    g.finish();
}

criterion_group!(benches, fuse);
criterion_main!(benches);
