//! `coplan map build` and `coplan map query`: perception on the command line.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use coplan_core::{Rect, Robot};
use coplan_perception::{build_map, map_to_scene, Params, SceneOptions};
use serde_json::json;

use crate::exit::BadInput;
use crate::files::{load_scene, read_input};

/// `coplan map` subcommands.
#[derive(Subcommand, Debug)]
pub enum MapCmd {
    /// Fuse a folder of RGB-D frames with detections into a scene file (docs/perception-format.md).
    Build(BuildArgs),
    /// Rank a scene's objects for a prompt such as "the injured person".
    Query(QueryArgs),
    /// Write a synthetic RGB-D sequence (a 12 × 6 m room with labelled boxes, seen from a loop of
    /// camera poses) as a frames folder `map build` reads: for trying perception without a
    /// camera (`examples/frames` was made this way).
    Synth(SynthArgs),
    /// Compare a built scene with the true one: per true object the built object matched to it
    /// (one to one, best footprint IoU first, at least 0.1) and its IoU, the mean IoU over the
    /// true objects (a missed one counts 0), the missed and the spurious objects, as JSON.
    Eval(EvalArgs),
}

/// `coplan map eval` arguments.
#[derive(Args, Debug)]
pub struct EvalArgs {
    /// The scene `map build` wrote.
    built: PathBuf,
    /// The true scene (the same format).
    truth: PathBuf,
}

/// `coplan map synth` arguments.
#[derive(Args, Debug)]
pub struct SynthArgs {
    /// The folder to write (created).
    #[arg(long)]
    out: PathBuf,
    /// Number of frames around the room.
    #[arg(long, default_value_t = 8)]
    frames: usize,
    /// Image width, pixels.
    #[arg(long, default_value_t = 240)]
    width: u32,
    /// Image height, pixels.
    #[arg(long, default_value_t = 180)]
    height: u32,
    /// Standard deviation of the depth noise, metres.
    #[arg(long, default_value_t = 0.005)]
    depth_noise: f64,
    /// Seed of the noise.
    #[arg(long, default_value_t = 7)]
    seed: u64,
}

/// `coplan map build` arguments.
#[derive(Args, Debug)]
pub struct BuildArgs {
    /// The frames folder.
    #[arg(long)]
    frames: PathBuf,
    /// Where to write the scene (JSON), or - for standard output.
    #[arg(long)]
    out: PathBuf,
    /// The arena as x0,y0,x1,y1 (metres); objects outside are dropped.
    #[arg(long, default_value = "0,0,12,6", allow_hyphen_values = true)]
    arena: String,
    /// The robot's start x,y in the scene written.
    #[arg(long, default_value = "0.5,0.5", allow_hyphen_values = true)]
    start: String,
    /// The robot's radius in the scene written, metres: the robot's, not perceived, so give
    /// your vehicle's (the planner keeps its centre this far plus the margin from obstacles).
    #[arg(long, default_value_t = 0.25)]
    radius: f64,
    /// The safety margin in the scene written, metres, added to the radius.
    #[arg(long, default_value_t = 0.1)]
    safety_margin: f64,
    /// The planning grid's resolution in the scene written, metres.
    #[arg(long, default_value_t = 0.1)]
    resolution: f64,
    /// Passable prior for a label, label=p (repeatable), e.g. --passable net=0.5. Defaults:
    /// person, box, wall, rubble, debris, table 0; net 0.5; curtain 0.6; smoke 0.7; fire 0.1.
    #[arg(long)]
    passable: Vec<String>,
    /// Prior for labels with no rule (0: unknown things are obstacles).
    #[arg(long, default_value_t = 0.0)]
    default_passable: f64,
    /// Write each object's height as the highest point seen, even under its kind's default
    /// height (default: never under it, since a seen top is a lower bound and the robot flies
    /// over only low tops; with this flag it may hover over a person seen lying, or over a kind
    /// the lexicon does not know, trusting that the whole top was seen).
    #[arg(long)]
    seen_heights: bool,
    /// Voxel size of the Gaussian map, metres.
    #[arg(long, default_value_t = 0.04)]
    voxel: f64,
    /// Depth units per metre of integer depth images (default: the layout's own, 1000 =
    /// millimetres for frame folders and ScanNet, 5000 for TUM RGB-D); float `.npy` depth is in
    /// metres unless this is given.
    #[arg(long)]
    depth_scale: Option<f64>,
    /// Order of the quaternions in pose.json and groundtruth.txt: xyzw or wxyz.
    #[arg(long, default_value = "xyzw")]
    quaternion_order: coplan_perception::sequence::QuaternionOrder,
    /// What the poses map: world-from-camera (the camera's pose in the world, as TUM, ScanNet
    /// and ROS tf give it) or camera-from-world (a view matrix; inverted on reading).
    #[arg(long, default_value = "world-from-camera")]
    pose_direction: coplan_perception::sequence::PoseDirection,
    /// The camera axes of the poses: opencv (x right, y down, z forward: ROS optical frames,
    /// TUM, ScanNet) or opengl (y up, looking along −z: MuJoCo, OpenGL, Blender).
    #[arg(long, default_value = "opencv")]
    camera_axes: coplan_perception::sequence::CameraAxes,
    /// How far the poses are trusted: `estimated` (a tracker's, SLAM's: each frame's pose is
    /// corrected against the map of all frames when that fits clearly better) or `trusted`
    /// (ground truth from motion capture, a simulator or a good SLAM: used as given).
    #[arg(long, value_enum, default_value = "estimated")]
    poses: Poses,
    /// The estimated poses' uncertainty, one σ, as metres,degrees: corrections beyond 3 σ are
    /// refused (at most 0.15 m and 4° whatever the σ).
    #[arg(long, default_value = "0.05,1.333")]
    pose_sigma: String,
}

/// How far `map build` trusts the poses.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum Poses {
    /// Corrected by registration when that fits clearly better.
    Estimated,
    /// Used as given.
    Trusted,
}

/// `coplan map query` arguments.
#[derive(Args, Debug)]
pub struct QueryArgs {
    /// The scene file.
    scene: PathBuf,
    /// The prompt.
    prompt: String,
    /// The prompt's embedding (a JSON array of numbers) in the detector's feature space; objects
    /// with embeddings are then ranked by cosine similarity.
    #[arg(long)]
    embedding: Option<PathBuf>,
}

fn numbers(text: &str, n: usize, flag: &str) -> Result<Vec<f64>> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| {
            BadInput::msg(format!(
                "--{flag} {text}: expected {n} comma-separated numbers"
            ))
        })?;
    if v.len() != n || v.iter().any(|x| !x.is_finite()) {
        return Err(BadInput::msg(format!(
            "--{flag} {text}: expected {n} comma-separated finite numbers"
        )));
    }
    Ok(v)
}

/// Runs `coplan map`.
pub fn map(cmd: &MapCmd) -> Result<()> {
    match cmd {
        MapCmd::Build(a) => build(a),
        MapCmd::Query(a) => query(a),
        MapCmd::Synth(a) => synth(a),
        MapCmd::Eval(a) => eval(a),
    }
}

fn eval(a: &EvalArgs) -> Result<()> {
    let e = coplan_perception::eval::evaluate(&load_scene(&a.built)?, &load_scene(&a.truth)?);
    println!("{}", serde_json::to_string_pretty(&e)?);
    Ok(())
}

fn synth(a: &SynthArgs) -> Result<()> {
    use coplan_perception::synthetic::{default_objects, render_frames, SynthConfig};
    if a.frames == 0 || a.width < 16 || a.height < 16 {
        return Err(BadInput::msg(format!(
            "--frames must be at least 1 and the image at least 16 × 16, got {} frames of {} × {}",
            a.frames, a.width, a.height
        )));
    }
    if !(a.depth_noise.is_finite() && a.depth_noise >= 0.0) {
        return Err(BadInput::msg(format!(
            "--depth-noise must be a non-negative number of metres, got {}",
            a.depth_noise
        )));
    }
    let cfg = SynthConfig {
        width: a.width,
        height: a.height,
        // The field of view of the default 320 × 240 camera at 260 px.
        focal: 260.0 * a.width as f64 / 320.0,
        frames: a.frames,
        depth_noise: a.depth_noise,
        seed: a.seed,
        ..SynthConfig::default()
    };
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let objects = default_objects();
    render_frames(&a.out, &objects, &cfg)
        .with_context(|| format!("writing frames into {}", a.out.display()))?;
    // The true objects as a scene, to compare `map build`'s result with.
    let truth = coplan_perception::synthetic::truth_scene(&objects);
    let path = a.out.join("truth-scene.json");
    std::fs::write(&path, truth.to_json() + "\n")
        .with_context(|| format!("writing {}", path.display()))?;
    eprintln!(
        "coplan: wrote {} frames of {} × {} into {}, and the true objects as {}",
        a.frames,
        a.width,
        a.height,
        a.out.display(),
        path.display()
    );
    Ok(())
}

/// The scene's settings from `map build`'s flags, each checked, naming the flag.
fn scene_options(a: &BuildArgs) -> Result<SceneOptions> {
    let ar = numbers(&a.arena, 4, "arena")?;
    if ar[0] >= ar[2] || ar[1] >= ar[3] {
        return Err(BadInput::msg(format!(
            "--arena {}: x0 < x1 and y0 < y1 needed",
            a.arena
        )));
    }
    let st = numbers(&a.start, 2, "start")?;
    for (name, v, zero_ok) in [
        ("radius", a.radius, false),
        ("safety-margin", a.safety_margin, true),
        ("resolution", a.resolution, false),
    ] {
        if !(v.is_finite() && (v > 0.0 || (zero_ok && v == 0.0))) {
            let want = if zero_ok { "at least 0" } else { "positive" };
            return Err(BadInput::msg(format!(
                "--{name} must be a finite number, {want}, in metres; got {v}"
            )));
        }
    }
    if !(a.voxel.is_finite() && a.voxel > 0.0) {
        return Err(BadInput::msg(format!(
            "--voxel must be positive, got {}",
            a.voxel
        )));
    }
    let mut opt = SceneOptions {
        arena: Rect {
            min: [ar[0], ar[1]],
            max: [ar[2], ar[3]],
        },
        robot: Robot {
            start: [st[0], st[1]],
            radius: a.radius,
        },
        safety_margin: a.safety_margin,
        resolution: a.resolution,
        default_passable: a.default_passable,
        kind_height_floor: !a.seen_heights,
        ..SceneOptions::default()
    };
    for rule in &a.passable {
        let (l, p) = rule.split_once('=').ok_or_else(|| {
            BadInput::msg(format!("--passable {rule}: expected label=probability"))
        })?;
        let p: f64 = p
            .trim()
            .parse()
            .ok()
            .filter(|p: &f64| (0.0..=1.0).contains(p))
            .ok_or_else(|| {
                BadInput::msg(format!(
                    "--passable {rule}: the probability must be in [0, 1]"
                ))
            })?;
        opt.passable.insert(l.trim().to_lowercase(), p);
    }
    Ok(opt)
}

fn build(a: &BuildArgs) -> Result<()> {
    let opt = scene_options(a)?;
    let sigma = numbers(&a.pose_sigma, 2, "pose-sigma")?;
    let pose_sigma = coplan_perception::register::PoseSigma::new(sigma[0], sigma[1])
        .map_err(|e| BadInput::msg(format!("--pose-sigma {}: {e}", a.pose_sigma)))?;
    let params = Params {
        voxel: a.voxel,
        register: a.poses == Poses::Estimated,
        pose_sigma,
        ..Params::default()
    };
    let arena = opt.arena;
    let load = coplan_perception::sequence::LoadOptions {
        depth_scale: a.depth_scale,
        quaternion_order: a.quaternion_order,
        pose_direction: a.pose_direction,
        camera_axes: a.camera_axes,
        arena: Some(arena),
    };
    if let Some(s) = a.depth_scale {
        if !(s.is_finite() && s > 0.0) {
            return Err(BadInput::msg(format!(
                "--depth-scale must be a positive number of depth units per metre, got {s}"
            )));
        }
    }
    let built = build_map(&a.frames, params, &load).map_err(|e| match e {
        // A missing folder or unreadable file is an I/O failure (exit 1), a malformed one bad
        // input (exit 2).
        e @ coplan_perception::PerceptionError::Io { .. } => anyhow::Error::new(e),
        e => BadInput::wrap(e),
    })?;
    for w in &built.warnings {
        eprintln!("coplan: warning: {w}");
    }
    let (map, reports) = (built.map, built.reports);
    let scene = map_to_scene(&map, &opt);
    scene
        .validate()
        .map_err(|e| anyhow::anyhow!("the built scene is invalid: {e}"))?;
    let text = scene.to_json();
    if a.out == std::path::Path::new("-") {
        println!("{text}");
    } else {
        std::fs::write(&a.out, text + "\n")
            .with_context(|| format!("writing {}", a.out.display()))?;
    }
    eprintln!(
        "coplan: fused {} frames ({} layout) into {} Gaussians, {} objects",
        reports.len(),
        built.layout.name(),
        map.gaussians.len(),
        scene.objects.len()
    );
    Ok(())
}

fn query(a: &QueryArgs) -> Result<()> {
    let scene = load_scene(&a.scene)?;
    let prompt_embedding: Option<Vec<f32>> = match &a.embedding {
        Some(p) => Some(
            serde_json::from_str(&read_input(p)?)
                .map_err(|e| BadInput::msg(format!("embedding {}: {e}", p.display())))?,
        ),
        None => None,
    };
    if let Some(p) = &prompt_embedding {
        // An embedding of another model's dimension would score 0 everywhere, silently.
        if let Some(o) = scene
            .objects
            .iter()
            .find(|o| o.embedding.as_ref().is_some_and(|e| e.len() != p.len()))
        {
            return Err(BadInput::msg(format!(
                "--embedding has {} dimensions, object {} has {}: embed the prompt with the \
                 detector's model",
                p.len(),
                o.id,
                o.embedding.as_ref().map_or(0, Vec::len)
            )));
        }
        if p.is_empty() || p.iter().any(|v| !v.is_finite()) {
            return Err(BadInput::msg(
                "--embedding must be a non-empty array of finite numbers".to_string(),
            ));
        }
    }
    let (ranking, by) =
        coplan_perception::retrieval::rank(&scene, &a.prompt, prompt_embedding.as_deref());
    let out = json!({"prompt": a.prompt, "ranking": ranking, "by": by});
    crate::files::print(&out)
}
