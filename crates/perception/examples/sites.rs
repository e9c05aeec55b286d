//! Builds rendered sites (folders written by `python/coplan_mujoco/sites.py`) and prints, per
//! object kind, footprint IoU, found and spurious (as `eval.rs` defines them), and each
//! doorway's width as built: `cargo run --release -p coplan-perception --example sites --
//! [--poses trusted|estimated] [--name NAME] DIR...`. `scripts/site-study` runs the 8 + 4-site
//! study with it.
#![allow(missing_docs)]
use std::collections::BTreeMap;
use std::path::Path;

use coplan_core::Scene;
use coplan_perception::eval::evaluate;
use coplan_perception::{build_map, map_to_scene, Params, SceneOptions};
use serde::Deserialize;

#[derive(Deserialize)]
struct SiteObject {
    id: String,
    kind: String,
}

#[derive(Deserialize)]
struct Doorway {
    at: f64,
    lo: f64,
    hi: f64,
    width: f64,
}

#[derive(Deserialize)]
struct Site {
    seed: u64,
    objects: Vec<SiteObject>,
    doorways: Vec<Doorway>,
}

/// Per kind: IoUs, found count, total.
type Kinds = BTreeMap<String, (Vec<f64>, usize, usize)>;

/// The free width of a doorway in the built scene: the gap around the doorway's centre between
/// the built objects that cross its line (0 when one covers the centre).
fn doorway_width(scene: &Scene, d: &Doorway) -> f64 {
    let c = (d.lo + d.hi) / 2.0;
    let (mut left, mut right) = (d.lo - 2.0, d.hi + 2.0);
    for o in &scene.objects {
        if o.min[1] > d.at || o.max[1] < d.at {
            continue;
        }
        if o.min[0] <= c && o.max[0] >= c {
            return 0.0;
        }
        if o.max[0] < c {
            left = left.max(o.max[0]);
        } else {
            right = right.min(o.min[0]);
        }
    }
    right - left
}

fn read<T: for<'a> Deserialize<'a>>(path: &Path) -> T {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn run_site(dir: &Path, params: Params, kinds: &mut Kinds) -> (usize, Vec<(f64, f64)>, String) {
    let site: Site = read(&dir.join("site.json"));
    let truth = Scene::from_json(
        &std::fs::read_to_string(dir.join("truth-scene.json")).expect("truth-scene.json"),
    )
    .expect("a valid truth scene");
    let build = build_map(dir, params, &Default::default())
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    let scene = map_to_scene(&build.map, &SceneOptions::default());
    let ev = evaluate(&scene, &truth);
    let mut line = format!("seed {:>3}: mean IoU {:.3}", site.seed, ev.mean_iou);
    for m in &ev.matches {
        let kind = site
            .objects
            .iter()
            .find(|o| o.id == m.truth)
            .map_or("?", |o| o.kind.as_str());
        let k = kinds.entry(kind.to_string()).or_default();
        k.0.push(m.iou);
        k.1 += usize::from(m.built.is_some());
        k.2 += 1;
        line += &format!(", {} {:.2}", m.truth, m.iou);
    }
    line += &format!(", spurious {}", ev.spurious.len());
    let doors: Vec<(f64, f64)> = site
        .doorways
        .iter()
        .map(|d| (d.width, doorway_width(&scene, d)))
        .collect();
    for (t, b) in &doors {
        line += &format!(", doorway {t:.3} → {b:.3} m");
    }
    for w in &build.warnings {
        line += &format!("\n    warning: {w}");
    }
    (ev.spurious.len(), doors, line)
}

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut params = Params::default();
    let mut name = String::from("sites");
    while args.first().is_some_and(|a| a.starts_with("--")) {
        let flag = args.remove(0);
        let value = args.remove(0);
        match flag.as_str() {
            "--poses" => params.register = value != "trusted",
            "--name" => name = value,
            _ => panic!("unknown flag {flag}"),
        }
    }
    let mut kinds = Kinds::new();
    let (mut spurious, mut worst_door, mut max_spurious) = (0, 0.0f64, 0);
    for dir in &args {
        let (s, doors, line) = run_site(Path::new(dir), params, &mut kinds);
        println!("{line}");
        spurious += s;
        max_spurious = max_spurious.max(s);
        for (t, b) in doors {
            worst_door = worst_door.max((t - b).abs());
        }
    }
    println!("\n{name}: {} sites\n", args.len());
    println!("| kind | IoU | found | spurious |\n| --- | --- | --- | --- |");
    let mut all = Vec::new();
    for (kind, (ious, found, total)) in &kinds {
        let mean = ious.iter().sum::<f64>() / ious.len().max(1) as f64;
        all.extend(ious.iter().copied());
        println!("| {kind} | {mean:.3} | {found}/{total} | |");
    }
    let mean = all.iter().sum::<f64>() / all.len().max(1) as f64;
    let found: usize = kinds.values().map(|k| k.1).sum();
    println!(
        "| all | {mean:.3} | {found}/{} | {spurious} (at most {max_spurious} per site) |",
        all.len()
    );
    println!("\nworst doorway width error: {worst_door:.3} m");
}
