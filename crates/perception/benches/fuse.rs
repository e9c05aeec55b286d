//! Fusing one 640×480 RGB-D frame with four detections into a map of 500 k Gaussians (target:
//! under 50 ms). The map is a lattice of Gaussians filling the arena's lower 0.44 m; the frame is
//! the synthetic sequence's first view, ray-cast exactly.
#![allow(missing_docs)]

use coplan_perception::geometry::Intrinsics;
use coplan_perception::map::{Detection, FrameData, Map, Params, NO_OBJECT};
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

fn fuse(c: &mut Criterion) {
    let map = big_map();
    let f = frame();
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
    g.bench_function("render_640x480_500k", |b| b.iter(|| map.render(&f.camera)));
    g.finish();
}

criterion_group!(benches, fuse);
criterion_main!(benches);
