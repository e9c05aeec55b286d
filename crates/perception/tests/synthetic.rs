//! The fused map of a synthetic sequence recovers every object: boxes within 5 cm per side,
//! labels right, and a wrong label's confidence decays and then recovers.

use coplan_perception::synthetic::{default_objects, render_frames, SynthConfig};
use coplan_perception::{build_map, map_to_scene, Params, SceneOptions};

fn tmp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("coplan-perception-{name}-{}", std::process::id()))
}

#[test]
fn fused_map_recovers_boxes_labels_and_confidence() {
    let dir = tmp("seq");
    let objects = default_objects();
    let wrong_frame = 8; // the red box is in view from frame 7 to 10
    let cfg = SynthConfig {
        wrong_label: Some((wrong_frame, 0, "person".into())),
        ..SynthConfig::default()
    };
    render_frames(&dir, &objects, &cfg).expect("render");
    let built = build_map(&dir, Params::default(), &Default::default()).expect("fuse");
    let (map, reports) = (built.map, built.reports);
    let scene = map_to_scene(&map, &SceneOptions::default());
    let seen = map_to_scene(
        &map,
        &SceneOptions {
            kind_height_floor: false,
            ..SceneOptions::default()
        },
    );
    assert_eq!(scene.objects.len(), objects.len(), "{:#?}", scene.objects);
    for truth in &objects {
        let c = [
            (truth.min[0] + truth.max[0]) / 2.0,
            (truth.min[1] + truth.max[1]) / 2.0,
        ];
        let got = scene
            .objects
            .iter()
            .find(|o| o.rect().contains(c))
            .unwrap_or_else(|| panic!("no object at {c:?}: {:#?}", scene.objects));
        assert_eq!(got.label, truth.label);
        for axis in 0..2 {
            let e0 = (got.min[axis] - truth.min[axis]).abs();
            let e1 = (got.max[axis] - truth.max[axis]).abs();
            assert!(
                e0 <= 0.05 && e1 <= 0.05,
                "{} axis {axis}: {:?}..{:?} vs {:?}..{:?}",
                got.id,
                got.min,
                got.max,
                truth.min,
                truth.max
            );
        }
        // The top seen, but never under the kind's default (a seen top is a lower bound).
        let h = got.height.expect("height");
        let want = truth.max[2].max(coplan_core::approach::default_height(&truth.label));
        assert!(
            (h - want).abs() <= 0.05,
            "{} height {h}, want {want}",
            got.id
        );
        // With the floor off, the seen top itself.
        let h = seen
            .objects
            .iter()
            .find(|o| o.id == got.id)
            .and_then(|o| o.height)
            .expect("the same object, with a height");
        assert!(
            (h - truth.max[2]).abs() <= 0.05,
            "{} seen height {h}",
            got.id
        );
    }
    // The wrong label conflicts with the red box, whose confidence then drops and recovers.
    let red = map
        .objects
        .iter()
        .position(|o| {
            o.colour.1 > 0 && {
                let c = o.colour.0.map(|v| v / o.colour.1 as f64);
                c[0] > 150.0 && c[2] < 100.0 && c[1] < 100.0
            }
        })
        .expect("the red box") as u32;
    assert!(
        reports[wrong_frame].conflict > 0,
        "{:?}",
        reports[wrong_frame]
    );
    assert!(reports[wrong_frame]
        .associations
        .iter()
        .any(|&(o, new)| o == red && !new));
    std::fs::remove_dir_all(&dir).ok();

    // Confidence over time: fuse frame by frame and watch the red box.
    let dir = tmp("seq2");
    render_frames(&dir, &objects, &cfg).expect("render");
    let mut m = coplan_perception::Map::new(Params::default());
    // Track the Gaussians the wrong label decayed, from just before it to the end.
    let seq = coplan_perception::sequence::Sequence::open(&dir, Default::default()).expect("open");
    let loaded: Vec<_> = (0..seq.frames.len())
        .map(|i| seq.load(i).expect("frame").expect("valid pose"))
        .collect();
    let mut probe = coplan_perception::Map::new(Params::default());
    let mut tracked = Vec::new();
    for (i, frame) in loaded.iter().enumerate().take(wrong_frame + 1) {
        let r = probe.fuse(frame);
        probe.merge_duplicates();
        if i == wrong_frame {
            tracked = r.conflicted;
        }
    }
    assert!(
        tracked.len() > 50,
        "the wrong label touched the box: {}",
        tracked.len()
    );
    let mut conf = Vec::new();
    for frame in &loaded {
        m.fuse(frame);
        m.merge_duplicates();
        conf.push(m.confidence_of(&tracked));
    }
    let before = conf[wrong_frame - 1];
    let during = conf[wrong_frame];
    let after = *conf.last().expect("frames");
    assert!(during < before - 0.01, "decays: {conf:?}");
    assert!(after > during + 0.01, "recovers: {conf:?}");
    assert_eq!(m.objects[0].label(), "box");
    std::fs::remove_dir_all(&dir).ok();
}
