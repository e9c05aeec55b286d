//! Builds the benchmark room sequence under each corruption and prints footprint IoU, spurious
//! and missed objects: `cargo run --release -p coplan-perception --example robustness`.
#![allow(missing_docs)]
use coplan_perception::eval::evaluate;
use coplan_perception::synthetic::{render_frames, room_objects, truth_scene, SynthConfig};
use coplan_perception::{build_map, map_to_scene, Params, SceneOptions};

/// The corruptions the table lists, by name.
fn conditions() -> Vec<(&'static str, SynthConfig)> {
    vec![
        ("clean", SynthConfig::room()),
        (
            "depth noise 3 cm",
            SynthConfig {
                depth_noise: 0.03,
                ..SynthConfig::room()
            },
        ),
        (
            "pose error 1° + 2 cm",
            SynthConfig {
                pose_error: Some((1.0, 0.02)),
                ..SynthConfig::room()
            },
        ),
        (
            "false detection",
            SynthConfig {
                false_detection: Some((5, "person".into())),
                ..SynthConfig::room()
            },
        ),
        (
            "phantom in 2 frames",
            SynthConfig {
                persistent_false: Some((5, 2, "person".into())),
                ..SynthConfig::room()
            },
        ),
        (
            "phantom in 3 frames",
            SynthConfig {
                persistent_false: Some((5, 3, "person".into())),
                ..SynthConfig::room()
            },
        ),
        (
            "box/crate relabel",
            SynthConfig {
                relabel: Some((1, "crate".into())),
                ..SynthConfig::room()
            },
        ),
        (
            "missing depth 20 %",
            SynthConfig {
                missing_depth: 0.2,
                ..SynthConfig::room()
            },
        ),
        (
            "masks dilated 3 px",
            SynthConfig {
                mask_morph: 3,
                ..SynthConfig::room()
            },
        ),
        (
            "masks eroded 2 px",
            SynthConfig {
                mask_morph: -2,
                ..SynthConfig::room()
            },
        ),
        (
            "masks eroded 3 px",
            SynthConfig {
                mask_morph: -3,
                ..SynthConfig::room()
            },
        ),
        (
            "all together",
            SynthConfig {
                depth_noise: 0.03,
                pose_error: Some((1.0, 0.02)),
                false_detection: Some((5, "person".into())),
                relabel: Some((1, "crate".into())),
                ..SynthConfig::room()
            },
        ),
    ]
}

fn main() {
    let only: Option<String> = std::env::args().nth(1);
    let objects = room_objects();
    let truth = truth_scene(&objects);
    for (name, cfg) in conditions() {
        if only.as_deref().is_some_and(|o| !name.contains(o)) {
            continue;
        }
        let dir = std::env::temp_dir().join(format!(
            "coplan-robust-{}",
            name.replace([' ', '/', '%', '°', '+'], "_")
        ));
        let _ = std::fs::remove_dir_all(&dir);
        render_frames(&dir, &objects, &cfg).expect("render");
        let t = std::time::Instant::now();
        let build = build_map(&dir, Params::default(), &Default::default()).expect("build");
        if std::env::var("VERBOSE").is_ok() {
            for r in &build.reports {
                let g = &r.registration;
                println!(
                    "    registration applied {} {:.2}° {:.3} m rms {:.4} residual {:.6} → {:.6}",
                    g.applied,
                    g.rotation_deg,
                    g.translation,
                    g.rms,
                    g.residual_given,
                    g.residual_corrected
                );
            }
        }
        let map = build.map;
        let el = t.elapsed();
        let scene = map_to_scene(&map, &SceneOptions::default());
        let e = evaluate(&scene, &truth);
        println!(
            "{name:22} IoU {:.3}  spurious {} {:?}  missed {:?}  ({:.0} ms/frame)",
            e.mean_iou,
            e.spurious.len(),
            e.spurious,
            e.missed,
            el.as_secs_f64() * 1000.0 / cfg.frames as f64
        );
        for m in &e.matches {
            println!(
                "    {:8} -> {:?} iou {:.3} centre {:?} label {}",
                m.truth,
                m.built,
                m.iou,
                m.centre_error.map(|c| (c * 1000.0).round() / 1000.0),
                m.label_ok
            );
            if std::env::var("VERBOSE").is_ok() {
                let t = truth
                    .objects
                    .iter()
                    .find(|o| o.id == m.truth)
                    .expect("every match names a true object");
                if let Some(b) = m
                    .built
                    .as_ref()
                    .and_then(|b| scene.objects.iter().find(|o| &o.id == b))
                {
                    println!(
                        "        truth {:?}..{:?} h {:?}   built {:?}..{:?} h {:?}",
                        t.min, t.max, t.height, b.min, b.max, b.height
                    );
                }
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
