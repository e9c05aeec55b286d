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

/// A map object of `label`, detected in two frames.
fn seen_object(label: &str) -> MapObject {
    let mut o = MapObject::empty();
    o.votes.push((label.to_string(), 1.8));
    o.observations = 2;
    o.existence = 2.0;
    o
}

/// Points every `step` metres over the box `lo..hi` (inclusive), as object `o`.
fn fill(m: &mut Map, lo: V3, hi: V3, step: f64, o: u32) {
    let n = |a: usize| ((hi[a] - lo[a]) / step).round() as i32;
    for i in 0..=n(0) {
        for j in 0..=n(1) {
            for k in 0..=n(2) {
                let s = |a: usize, c: i32| lo[a] + c as f64 * step;
                m.insert_point([s(0, i), s(1, j), s(2, k)], o, 0.9);
            }
        }
    }
}

/// Marks the floor seen free over `lo..hi` (x, y), except under `blocked` boxes.
fn see_floor(m: &mut Map, lo: [f64; 2], hi: [f64; 2], blocked: &[([f64; 2], [f64; 2])]) {
    let v = m.params.voxel;
    for i in (lo[0] / v) as i32..(hi[0] / v) as i32 {
        for j in (lo[1] / v) as i32..(hi[1] / v) as i32 {
            let c = [(i as f64 + 0.5) * v, (j as f64 + 0.5) * v];
            let under = blocked
                .iter()
                .any(|b| (0..2).all(|a| c[a] >= b.0[a] - v && c[a] <= b.1[a] + v));
            if !under {
                m.free.record((i, j), 10);
            }
        }
    }
}

/// A frame of `cam()` whose depth is the plane `depth` metres ahead, with one "wall" mask over
/// the central 60 × 60 pixels.
fn wall_frame(depth: f32) -> FrameData {
    let (w, h) = (160, 120);
    let mask = (0..w * h)
        .map(|k| (50..110).contains(&(k % w)) && (30..90).contains(&(k / w)))
        .collect();
    FrameData {
        camera: cam(),
        depth: vec![depth; w * h],
        rgb: None,
        detections: vec![Detection {
            label: "wall".into(),
            score: 0.9,
            mask,
            embedding: None,
        }],
    }
}

#[test]
fn a_wall_rendered_behind_the_wall_a_mask_sees_is_not_that_wall() {
    // The map holds a wall 5 m ahead; the frame's wall mask sees a surface 3 m ahead, in front
    // of it (the T-junction's stem in front of the partition).
    let mut m = Map::new(Params::default());
    m.objects.push(seen_object("wall"));
    fill(&mut m, [5.0, -2.0, 0.0], [5.0, 2.0, 2.0], 0.01, 0);
    let mut near = m.clone();
    let report = near.fuse_as_given(&wall_frame(3.0));
    assert_eq!(report.associations, vec![(1, true)], "a new object");
    // The same wall seen where it is joins it.
    let report = m.fuse_as_given(&wall_frame(5.0));
    assert_eq!(report.associations, vec![(0, false)]);
}

#[test]
fn a_piece_inside_an_l_shaped_box_is_not_merged_over_the_free_floor() {
    // A wall object shaped like an L (a partition and its stem, already one object) and a
    // short wall piece standing free inside the L's box, the floor between them seen free.
    let mut m = Map::new(Params::default());
    m.objects.push(seen_object("wall"));
    m.objects.push(seen_object("wall"));
    fill(&mut m, [0.0, 1.0, 0.0], [4.0, 1.08, 2.0], 0.02, 0);
    fill(&mut m, [0.5, 1.08, 0.0], [0.58, 3.0, 2.0], 0.02, 0);
    fill(&mut m, [2.5, 2.0, 0.0], [3.5, 2.08, 2.0], 0.02, 1);
    let walls = [
        ([0.0, 1.0], [4.0, 1.08]),
        ([0.5, 1.08], [0.58, 3.0]),
        ([2.5, 2.0], [3.5, 2.08]),
    ];
    see_floor(&mut m, [0.0, 0.0], [4.0, 3.2], &walls);
    assert_eq!(m.merge_duplicates(), 0);
    // Without any floor seen (nothing says the space between is free) they merge.
    let mut unseen = m.clone();
    unseen.free = super::freespace::FreeFloor::default();
    assert_eq!(unseen.merge_duplicates(), 1);
}

#[test]
fn a_net_seen_as_one_face_keeps_its_prior_thickness_behind_the_face() {
    // A net's near face, 5 mm deep at y = 2.0, seen from y < 2 (the floor there seen free).
    let mut m = Map::new(Params::default());
    m.objects.push(seen_object("net"));
    fill(&mut m, [1.0, 2.0, 0.1], [2.5, 2.005, 1.8], 0.005, 0);
    see_floor(&mut m, [0.0, 0.0], [4.0, 2.0], &[]);
    let (lo, hi) = m.object_bounds(0).expect("bounds");
    let prior = crate::thickness::prior("net");
    assert!(hi[1] - lo[1] >= prior - 1e-9, "{lo:?} {hi:?}");
    // It grew behind the face, away from the free side.
    assert!(lo[1] >= 1.99 && hi[1] >= 2.03, "{lo:?} {hi:?}");
}

#[test]
fn the_merge_gap_is_what_the_default_robot_passes_through() {
    let s = crate::SceneOptions::default();
    let gap = 2.0 * (s.robot.radius + s.safety_margin);
    assert!((Params::default().max_merge_gap - gap).abs() < 1e-12);
}

#[test]
fn a_voxel_holding_a_face_and_a_few_side_points_does_not_reach_past_the_face() {
    // A box's face at y = 2.01 (inside the voxel row 2.00..2.04) and its side, 2.01..2.03: the
    // even-spread range (mean − √3 σ) would reach y = 2.00; the points' own range stops at 2.01.
    let mut m = Map::new(Params::default());
    m.objects.push(seen_object("box"));
    fill(&mut m, [1.0, 2.01, 0.1], [1.5, 2.01, 0.5], 0.005, 0);
    fill(&mut m, [1.5, 2.01, 0.1], [1.5, 2.03, 0.5], 0.005, 0);
    let (lo, hi) = m.object_bounds(0).expect("bounds");
    assert!((lo[1] - 2.01).abs() < 1e-6, "{lo:?} {hi:?}");
}

/// The median filter as first written (one thread, floats compared with `total_cmp`): the
/// oracle for [`smooth_in_masks`].
fn smooth_reference(frame: &FrameData, radius: usize) -> Vec<f32> {
    let (w, h) = (
        frame.camera.k.width as usize,
        frame.camera.k.height as usize,
    );
    let mut owner = vec![u16::MAX; w * h];
    for (i, d) in frame.detections.iter().enumerate() {
        for (k, &m) in d.mask.iter().enumerate() {
            if m && owner[k] == u16::MAX {
                owner[k] = i as u16;
            }
        }
    }
    let valid = |z: f32| z > 0.0 && z.is_finite();
    let mut out = frame.depth.clone();
    let r = radius as i64;
    for y in 0..h as i64 {
        for x in 0..w as i64 {
            let k = y as usize * w + x as usize;
            if owner[k] == u16::MAX || !valid(frame.depth[k]) {
                continue;
            }
            let mut buf = Vec::new();
            for ny in (y - r).max(0)..=(y + r).min(h as i64 - 1) {
                for nx in (x - r).max(0)..=(x + r).min(w as i64 - 1) {
                    let j = ny as usize * w + nx as usize;
                    if owner[j] == owner[k] && valid(frame.depth[j]) {
                        buf.push(frame.depth[j]);
                    }
                }
            }
            let mid = buf.len() / 2;
            out[k] = *buf.select_nth_unstable_by(mid, f32::total_cmp).1;
        }
    }
    out
}

#[test]
fn smoothing_inside_masks_matches_the_one_thread_reference() {
    use coplan_core::random::SplitMix64;
    let mut rng = SplitMix64::new(7);
    for (case, (w, h)) in [(160u32, 120u32), (33, 7), (1, 1), (5, 2), (2, 9)]
        .into_iter()
        .enumerate()
    {
        let mut c = cam();
        (c.k.width, c.k.height) = (w, h);
        let n = (w * h) as usize;
        // Depth with holes, NaNs, infinities and zeros; masks as random overlapping blobs.
        let depth: Vec<f32> = (0..n)
            .map(|_| match rng.below(20) {
                0 => 0.0,
                1 => f32::NAN,
                2 => f32::INFINITY,
                3 => -1.0,
                _ => rng.range(0.3, 8.0) as f32,
            })
            .collect();
        let detections = (0..3)
            .map(|_| {
                let (cx, cy) = (rng.range(0.0, w as f64), rng.range(0.0, h as f64));
                let rad = rng.range(1.0, (w.max(h) as f64) / 2.0);
                Detection {
                    label: "box".into(),
                    score: 0.9,
                    mask: (0..n)
                        .map(|k| {
                            let (x, y) = ((k % w as usize) as f64, (k / w as usize) as f64);
                            // Every other case frays the blob: owners change mid-row often.
                            (x - cx).hypot(y - cy) < rad && (case % 2 == 0 || rng.below(3) > 0)
                        })
                        .collect(),
                    embedding: None,
                }
            })
            .collect();
        let f = FrameData {
            camera: c,
            depth,
            rgb: None,
            detections,
        };
        for radius in [0, 1, 2, 3, 4] {
            let (got, want) = (
                smooth_in_masks(&f.view(), radius),
                smooth_reference(&f, radius),
            );
            let same = got
                .iter()
                .zip(&want)
                .all(|(a, b)| a.to_bits() == b.to_bits());
            assert!(same, "case {case} ({w}×{h}), radius {radius}");
        }
    }
}

/// The benchmark's rendered frame (eight masks, realistic noise and holes) as it comes.
fn rendered_frame() -> FrameData {
    use crate::sequence::{LoadOptions, Sequence};
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/data/rendered-frame");
    let seq = Sequence::open(&dir, LoadOptions::default()).expect("the rendered frames' folder");
    seq.load(1).expect("it loads").expect("it has a pose")
}

#[test]
fn smoothing_a_rendered_frame_matches_the_reference() {
    let f = rendered_frame();
    let (got, want) = (smooth_in_masks(&f.view(), 2), smooth_reference(&f, 2));
    assert!(got
        .iter()
        .zip(&want)
        .all(|(a, b)| a.to_bits() == b.to_bits()));
    assert!(got.iter().zip(&f.depth).any(|(a, b)| a != b), "it smooths");
}

/// Registration of the benchmark's rendered frame against a map holding the frame before it:
/// the pose and report, bit for bit those of the serial pairing it was first written with.
#[test]
fn registering_a_rendered_frame_gives_the_serial_result() {
    use crate::sequence::{LoadOptions, Sequence};
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/data/rendered-frame");
    let seq = Sequence::open(&dir, LoadOptions::default()).expect("the rendered frames' folder");
    let mut m = Map::new(Params::default());
    m.fuse_as_given(&seq.load(0).expect("it loads").expect("it has a pose"));
    let f = rendered_frame();
    let (pose, reg) = crate::register::register(&m, &f, m.params.pose_sigma);
    let got = format!("{pose:?} {reg:?}");
    assert_eq!(got, GOLDEN_REGISTRATION);
}

/// Printed by the serial pairing (commit 69c2877a) for this test.
const GOLDEN_REGISTRATION: &str = "Pose { position: [11.614704028883043, 3.1495773477347053, 1.686868171046259], orientation: [0.5954120839074619, 0.5083445840563544, -0.4029750977729222, -0.47400559571849954] } Registration { applied: true, rotation_deg: 0.589226035894119, translation: 0.019343793670147304, pairs: 1035, rms: 0.0064480612412414475, residual_given: 0.0005100145807474043, residual_corrected: 0.0004240111242344557 }";

/// FNV-1a over formatted text, so a map's whole state is compared without building its text.
struct Fnv(u64);

impl std::fmt::Write for Fnv {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        for b in s.bytes() {
            self.0 = (self.0 ^ b as u64).wrapping_mul(0x100_0000_01b3);
        }
        Ok(())
    }
}

/// Fusing the benchmark's rendered frame with registration (a correction applied) and the
/// in-mask smoothing (its depth is noisy enough) leaves the map and report bit for bit as the
/// fusion that cloned the frame for each did: the digest of every Gaussian, object and the
/// report was printed by d31f2f33 for this test.
#[test]
fn fusing_a_rendered_frame_registered_and_smoothed_gives_the_cloning_result() {
    use crate::sequence::{LoadOptions, Sequence};
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/data/rendered-frame");
    let seq = Sequence::open(&dir, LoadOptions::default()).expect("the rendered frames' folder");
    let mut m = Map::new(Params::default());
    m.fuse_as_given(&seq.load(0).expect("it loads").expect("it has a pose"));
    m.params.register = true;
    let r = m.fuse(&rendered_frame());
    assert!(r.registration.applied, "{:?}", r.registration);
    assert!(
        r.floor.is_some_and(|f| f.sigma > SMOOTH_ABOVE_SIGMA),
        "{:?}",
        r.floor
    );
    assert_eq!(digest(&m, &[r]), GOLDEN_FUSION);
}

/// The number of Gaussians and a digest of every Gaussian, object and report.
fn digest(m: &Map, reports: &[FuseReport]) -> (usize, u64) {
    use std::fmt::Write;
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    for g in m.gaussians.iter() {
        write!(h, "{g:?}").expect("hashing does not fail");
    }
    write!(h, "{:?} {reports:?}", m.objects).expect("hashing does not fail");
    (m.gaussians.len(), h.0)
}

/// Eight room frames with registration, a detection dropped in turn from every other frame (so
/// objects in view go undetected: negative evidence) leave the map and reports bit for bit as
/// d31f2f33 left them (before fusion borrowed the frame and looked each pixel's object up once).
#[test]
fn fusing_room_frames_with_misses_gives_the_earlier_result() {
    let mut m = Map::new(Params {
        register: true,
        ..Params::default()
    });
    let mut reports = Vec::new();
    for (i, mut f) in room_frames(8).into_iter().enumerate() {
        if i % 2 == 1 && !f.detections.is_empty() {
            f.detections.remove(i % f.detections.len());
        }
        reports.push(m.fuse(&f));
    }
    assert!(
        reports.iter().any(|r| !r.missed.is_empty()),
        "negative evidence counted"
    );
    assert!(
        reports.iter().any(|r| r.agree > 0 && r.conflict > 0),
        "labels fused"
    );
    assert_eq!(digest(&m, &reports), GOLDEN_ROOM);
}

/// Printed by d31f2f33 for this test.
const GOLDEN_ROOM: (usize, u64) = (165_875, 2_961_854_575_955_741_653);

/// Printed by d31f2f33 (each of registration and smoothing cloning the frame).
const GOLDEN_FUSION: (usize, u64) = (43_849, 7_206_975_163_290_130_274);
