//! The map's unit tests: rendering, merging, and fusion's independence from buffer reuse.

use super::buffers::Run;
use super::*;
use crate::geometry::{Intrinsics, Pose};

fn cam() -> Camera {
    Camera::new(
        Intrinsics {
            fx: 200.0,
            fy: 200.0,
            cx: 80.0,
            cy: 60.0,
            width: 160,
            height: 120,
        },
        Pose::look_at([0.0, 0.0, 1.0], [5.0, 0.0, 1.0]),
    )
}

#[test]
fn a_single_gaussian_renders_at_its_projection() {
    let mut m = Map::new(Params::default());
    for _ in 0..3 {
        m.insert_point([5.0, 0.0, 1.0], NO_OBJECT, 0.0);
    }
    let r = m.render(&cam());
    let k = 60 * 160 + 80;
    assert!((r.depth(k) - 5.0).abs() < 1e-6, "{}", r.depth(k));
    assert_eq!(r.gaussian(k), 0);
    // A point disk: σ clamps to a quarter voxel, r = 1.5·0.01·200/5 = 0.6 px.
    let covered = r.pixels.iter().filter(|p| p.0 > 0.0).count();
    assert!((1..=9).contains(&covered), "{covered}");
}

#[test]
fn a_merged_run_equals_its_points_one_by_one() {
    let mut rng = coplan_core::random::SplitMix64::new(11);
    for _ in 0..200 {
        let (mut a, mut b) = (Map::new(Params::default()), Map::new(Params::default()));
        let mut pending: Option<(u32, Run)> = None;
        for _ in 0..rng.below(30) + 1 {
            let p = [
                1.0 + 0.03 * rng.unit(),
                2.0 + 0.03 * rng.unit(),
                0.49 + 0.02 * rng.unit(),
            ];
            let obj = [NO_OBJECT, 0, 1][rng.below(3)];
            a.insert_point(p, obj, 0.7);
            match &mut pending {
                Some((o, r)) if *o == obj => r.add(p),
                _ => {
                    if let Some((o, r)) = pending.take() {
                        b.merge_run(b.key(p), &r, o, 0.7);
                    }
                    let mut r = Run::default();
                    r.add(p);
                    pending = Some((obj, r));
                }
            }
        }
        if let Some((o, r)) = pending.take() {
            b.merge_run((25, 50, 12), &r, o, 0.7);
        }
        let (ga, gb) = (a.gaussians[0], b.gaussians[0]);
        assert_eq!((ga.n, ga.object, ga.votes), (gb.n, gb.object, gb.votes));
        assert!((0..3).all(|i| (ga.sum[i] - gb.sum[i]).abs() < 1e-9));
    }
}

#[test]
fn the_two_thread_render_equals_one_serial_pass() {
    let mut m = Map::new(Params::default());
    let mut rng = coplan_core::random::SplitMix64::new(3);
    for _ in 0..60_000 {
        let p = [
            rng.range(2.0, 8.0),
            rng.range(-2.0, 2.0),
            rng.range(0.0, 2.0),
        ];
        m.insert_point(p, NO_OBJECT, 0.0);
        m.insert_point(p, NO_OBJECT, 0.0);
    }
    assert!(m.gaussians.len() > 20_000);
    let r = m.render(&cam());
    let mut serial = Vec::new();
    render::splat(&m.splats, &cam(), 0, m.gaussians.len(), &mut serial);
    let (d, g): (Vec<f32>, Vec<u32>) = serial
        .into_iter()
        .map(|(z, g)| (if z == f32::INFINITY { 0.0 } else { z }, g))
        .unzip();
    assert_eq!(r.pixels.iter().map(|p| p.0).collect::<Vec<_>>(), d);
    assert_eq!(r.pixels.iter().map(|p| p.1).collect::<Vec<_>>(), g);
}

/// The room sequence's first frames as fusion takes them.
fn room_frames(n: usize) -> Vec<FrameData> {
    use crate::synthetic::{room_objects, synthesise, SynthConfig};
    let cfg = SynthConfig {
        frames: n,
        ..SynthConfig::room()
    };
    let k = cfg.intrinsics();
    synthesise(&room_objects(), &cfg)
        .into_iter()
        .map(|f| FrameData {
            camera: Camera::new(k, f.reported),
            depth: f.depth.iter().map(|&d| d as f32).collect(),
            rgb: None,
            detections: f
                .detections
                .into_iter()
                .map(|(label, score, mask)| Detection {
                    label,
                    score,
                    mask,
                    embedding: None,
                })
                .collect(),
        })
        .collect()
}

fn same_map(a: &Map, b: &Map) -> bool {
    a.gaussians.iter().eq(b.gaussians.iter())
        && a.objects.len() == b.objects.len()
        && a.objects
            .iter()
            .zip(&b.objects)
            .all(|(x, y)| x.label() == y.label() && x.observations == y.observations)
}

#[test]
fn frame_buffers_reused_across_maps_and_threads_change_nothing() {
    // Fusion keeps its per-frame scratch per thread: two maps fused in turn on one thread,
    // and a map fused on a fresh thread, must equal maps fused alone.
    let frames = room_frames(4);
    let fuse_all = |order: &mut dyn Iterator<Item = &FrameData>| {
        let mut m = Map::new(Params::default());
        for f in order {
            m.fuse(f);
        }
        m
    };
    let forward = fuse_all(&mut frames.iter());
    let backward = fuse_all(&mut frames.iter().rev());
    let (mut a, mut b) = (Map::new(Params::default()), Map::new(Params::default()));
    for (fa, fb) in frames.iter().zip(frames.iter().rev()) {
        a.fuse(fa);
        b.fuse(fb);
    }
    assert!(same_map(&a, &forward));
    assert!(same_map(&b, &backward));
    assert!(
        !same_map(&forward, &backward),
        "the orders differ, so should the maps"
    );
    let elsewhere = std::thread::scope(|sc| {
        sc.spawn(|| fuse_all(&mut frames.iter()))
            .join()
            .expect("fusing does not panic")
    });
    assert!(same_map(&elsewhere, &forward));
}

#[test]
fn the_nearer_gaussian_wins_the_z_buffer() {
    let mut m = Map::new(Params::default());
    for _ in 0..3 {
        m.insert_point([5.0, 0.0, 1.0], NO_OBJECT, 0.0);
        m.insert_point([3.0, 0.0, 1.0], NO_OBJECT, 0.0);
    }
    let r = m.render(&cam());
    let k = 60 * 160 + 80;
    assert!((r.depth(k) - 3.0).abs() < 1e-6);
    assert_eq!(r.gaussian(k), 1);
}

#[test]
fn points_merge_per_voxel_with_mean_and_covariance() {
    let mut m = Map::new(Params::default());
    m.insert_point([1.001, 1.001, 1.001], NO_OBJECT, 0.0);
    m.insert_point([1.011, 1.001, 1.001], NO_OBJECT, 0.0);
    assert_eq!(m.gaussians.len(), 1);
    let g = m.gaussians[0];
    assert!((g.mean()[0] - 1.006).abs() < 1e-12);
    assert!((g.covariance()[0] - 0.000025).abs() < 1e-12);
    assert!(g.opacity() > 0.4);
    m.insert_point([2.0, 1.0, 1.0], NO_OBJECT, 0.0);
    assert_eq!(m.gaussians.len(), 2);
}
