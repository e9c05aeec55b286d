"""Seeded indoor sites for MuJoCo, and RGB-D frames with detections rendered from them.

A site is a 12 x 6 m arena split by a partition wall with a doorway, a second wall meeting the
partition in a T-junction, a net or curtain, a standing person, small boxes and a large box,
all axis-aligned so the true footprints are exact boxes. `make_site(seed)` gives the MJCF,
the true scene (coplan's scene format) and the segmentation ids of each object;
`render_site(site, out)` renders it offscreen (MUJOCO_GL=egl) into coplan's frames layout,
ideal (exact poses and masks) or realistic (issue 33's sensor errors). See README.md.
"""

import argparse
import json
import math
import os
import sys

import numpy as np

ARENA = (12.0, 6.0)
WALL_T = 0.12
WALL_H = 2.2

# Passability of each kind in the true scene (docs/perception-format.md's label rules).
PASSABLE = {"wall": 0.0, "person": 0.0, "box": 0.0, "net": 0.5, "curtain": 0.6}
COLOURS = {"wall": (0.8, 0.8, 0.78), "person": (0.2, 0.3, 0.8), "box": (0.7, 0.5, 0.3),
           "net": (0.1, 0.6, 0.2), "curtain": (0.7, 0.1, 0.2)}
COLOUR_NAMES = {"wall": "white", "person": "blue", "box": "brown", "net": "green",
                "curtain": "red"}


def _box(name, lo, hi, rgba):
    c = [(a + b) / 2 for a, b in zip(lo, hi)]
    s = [(b - a) / 2 for a, b in zip(lo, hi)]
    return (f'<geom name="{name}" type="box" pos="{c[0]:.4f} {c[1]:.4f} {c[2]:.4f}" '
            f'size="{s[0]:.4f} {s[1]:.4f} {s[2]:.4f}" rgba="{rgba[0]} {rgba[1]} {rgba[2]} 1"/>')


def _overlaps(a, b, gap):
    return not (a[1][0] + gap <= b[0][0] or b[1][0] + gap <= a[0][0]
                or a[1][1] + gap <= b[0][1] or b[1][1] + gap <= a[0][1])


def _layout(rng):
    """The true objects: list of (kind, label, [(lo, hi), ...] boxes), and the doorways."""
    w, h = ARENA
    y0 = rng.uniform(2.7, 3.3)  # the partition's centre line
    door_w = rng.uniform(0.9, 1.3)
    door_x = rng.uniform(3.0, 9.0 - door_w)
    xj = rng.uniform(door_x + door_w + 1.0, 11.0) if door_x < 6.0 else rng.uniform(1.0, door_x - 1.0)
    north = rng.random() < 0.5  # which side of the partition the T wall stands on
    yl, yh = y0 - WALL_T / 2, y0 + WALL_T / 2
    objs = [
        ("wall", "wall", [((0.0, yl, 0.0), (door_x, yh, WALL_H))]),
        ("wall", "wall", [((door_x + door_w, yl, 0.0), (w, yh, WALL_H))]),
    ]
    t = ((xj - WALL_T / 2, yh, 0.0), (xj + WALL_T / 2, h, WALL_H)) if north else \
        ((xj - WALL_T / 2, 0.0, 0.0), (xj + WALL_T / 2, yl, WALL_H))
    objs.append(("wall", "wall", [t]))
    doorways = [{"between": [0, 1], "axis": "x", "at": y0, "lo": door_x, "hi": door_x + door_w,
                 "width": door_w}]
    placed = [((b[0][0], b[0][1]), (b[1][0], b[1][1])) for _, _, bs in objs for b in bs]
    placed.append(((door_x - 0.2, y0 - 1.2), (door_x + door_w + 0.2, y0 + 1.2)))  # keep doorway free
    placed.append(((0.0, 0.0), (1.0, 1.0)))  # the robot's start

    def place(sx, sy, gap=0.4):
        for _ in range(500):
            x = rng.uniform(0.6, w - 0.6 - sx)
            y = rng.uniform(0.6, h - 0.6 - sy)
            fp = ((x, y), (x + sx, y + sy))
            if all(not _overlaps(fp, p, gap) for p in placed):
                placed.append(fp)
                return x, y
        raise RuntimeError("no room left for an object")

    thin = "net" if rng.random() < 0.5 else "curtain"
    width, depth = rng.uniform(1.2, 2.0), rng.uniform(0.04, 0.08)
    if rng.random() < 0.5:
        width, depth = depth, width
    x, y = place(width, depth)
    objs.append((thin, thin, [((x, y, 0.0), (x + width, y + depth, 1.8))]))
    # A person: a body box and a head.
    x, y = place(0.45, 0.3)
    objs.append(("person", "person", [((x, y, 0.0), (x + 0.45, y + 0.3, 1.45)),
                                        ((x + 0.12, y + 0.05, 1.45), (x + 0.33, y + 0.25, 1.72))]))
    for _ in range(int(rng.integers(1, 3))):
        s = rng.uniform(0.25, 0.4)
        x, y = place(s, s * rng.uniform(0.8, 1.2))
        objs.append(("box", "box", [((x, y, 0.0), (x + s, y + s, s))]))
    sx, sy = rng.uniform(0.8, 1.2), rng.uniform(0.8, 1.2)
    x, y = place(sx, sy)
    objs.append(("box", "cardboard box", [((x, y, 0.0), (x + sx, y + sy, rng.uniform(0.6, 1.0)))]))
    return objs, doorways, y0


def _cameras(rng, y0, n):
    """n camera (position, target) pairs: half in each half of the partition, on the half's
    inset perimeter, looking at its centre (1.5 m up, a little jitter)."""
    w, h = ARENA
    out = []
    halves = [(0.3, y0 - 0.4), (y0 + 0.4, h - 0.3)]
    for i in range(n):
        ylo, yhi = halves[i % 2]
        k = i // 2
        m = (n + 1) // 2
        t = (k + 0.5) / m  # position along the perimeter
        per = 2 * (w - 0.6) + 2 * (yhi - ylo)
        s = t * per
        if s < w - 0.6:
            p = (0.3 + s, ylo)
        elif s < w - 0.6 + (yhi - ylo):
            p = (w - 0.3, ylo + s - (w - 0.6))
        elif s < 2 * (w - 0.6) + (yhi - ylo):
            p = (w - 0.3 - (s - (w - 0.6) - (yhi - ylo)), yhi)
        else:
            p = (0.3, yhi - (s - 2 * (w - 0.6) - (yhi - ylo)))
        pos = (p[0], p[1], 1.5 + rng.uniform(-0.1, 0.2))
        target = (w / 2 + rng.uniform(-1.5, 1.5), (ylo + yhi) / 2 + rng.uniform(-0.4, 0.4), 0.4)
        out.append((pos, target))
    return out


def _xyaxes(pos, target):
    f = np.subtract(target, pos)
    f /= np.linalg.norm(f)
    right = np.cross(f, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, f)
    return right, up


def make_site(seed, frames=24):
    """The site of `seed`: a dict with "mjcf" (string), "truth" (coplan scene dict), "objects"
    (per true object: id, kind, label, geom names), "doorways", "cameras" (names)."""
    rng = np.random.default_rng(seed)
    objs, doorways, y0 = _layout(rng)
    geoms, objects, truth_objs = [], [], []
    counts = {}
    for kind, label, boxes in objs:
        n = counts.get(kind, 0)
        counts[kind] = n + 1
        oid = f"{kind}-{n}"
        names = []
        for j, (lo, hi) in enumerate(boxes):
            name = f"{oid}.{j}"
            geoms.append(_box(name, lo, hi, COLOURS[kind]))
            names.append(name)
        lo = [min(b[0][a] for b in boxes) for a in range(3)]
        hi = [max(b[1][a] for b in boxes) for a in range(3)]
        objects.append({"id": oid, "kind": kind, "label": label, "geoms": names,
                        "min": lo, "max": hi})
        truth_objs.append({"id": oid, "label": label, "color": COLOUR_NAMES[kind],
                           "min": [round(lo[0], 4), round(lo[1], 4)],
                           "max": [round(hi[0], 4), round(hi[1], 4)],
                           "height": round(hi[2], 4), "passable": PASSABLE[kind]})
    for d in doorways:
        d["between"] = [objects[i]["id"] for i in d["between"]]
    cams = []
    for i, (pos, target) in enumerate(_cameras(rng, y0, frames)):
        right, up = _xyaxes(pos, target)
        cams.append(f'<camera name="frame_{i:04d}" pos="{pos[0]:.4f} {pos[1]:.4f} {pos[2]:.4f}" '
                    f'xyaxes="{right[0]:.6f} {right[1]:.6f} {right[2]:.6f} '
                    f'{up[0]:.6f} {up[1]:.6f} {up[2]:.6f}" fovy="60"/>')
    w, h = ARENA
    mjcf = f"""<mujoco model="coplan-site-{seed}">
  <visual><map znear="0.05" zfar="30"/><quality shadowsize="0"/></visual>
  <asset><texture name="grid" type="2d" builtin="checker" rgb1=".45 .45 .45" rgb2=".55 .55 .55"
    width="256" height="256"/><material name="floor" texture="grid" texrepeat="24 12"/></asset>
  <worldbody>
    <light pos="{w / 2} {h / 2} 6" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" pos="{w / 2} {h / 2} 0" size="{w / 2 + 0.5} {h / 2 + 0.5} 0.1"
      material="floor"/>
    {chr(10).join('    ' + g for g in geoms).strip()}
    {chr(10).join('    ' + c for c in cams).strip()}
  </worldbody>
</mujoco>
"""
    truth = {"arena": {"min": [0.0, 0.0], "max": [w, h]}, "resolution": 0.1,
             "robot": {"start": [0.5, 0.5], "radius": 0.25}, "safety_margin": 0.1,
             "objects": truth_objs}
    return {"seed": seed, "mjcf": mjcf, "truth": truth, "objects": objects,
            "doorways": doorways, "cameras": [f"frame_{i:04d}" for i in range(frames)]}


# --- rendering -------------------------------------------------------------------------------

def _grow(mask, r):
    """Dilates (r > 0) or erodes (r < 0) a boolean mask by |r| pixels (4-neighbour steps)."""
    m = mask.copy()
    for _ in range(abs(r)):
        p = np.pad(m, 1, constant_values=(r < 0) and False)
        if r < 0:
            p = np.pad(m, 1, constant_values=False)
            m = m & p[:-2, 1:-1] & p[2:, 1:-1] & p[1:-1, :-2] & p[1:-1, 2:]
        else:
            m = m | p[:-2, 1:-1] | p[2:, 1:-1] | p[1:-1, :-2] | p[1:-1, 2:]
    return m


def _rot_small(rng, deg):
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    th = math.radians(deg) * rng.normal()
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(th) * k + (1 - math.cos(th)) * k @ k


def _quat_xyzw(r):
    t = np.trace(r)
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        w, x, y, z = 0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s
    else:
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = math.sqrt(1.0 + r[i, i] - r[j, j] - r[k, k]) * 2
        q = [0.0, 0.0, 0.0]
        q[i] = 0.25 * s
        q[j] = (r[j, i] + r[i, j]) / s
        q[k] = (r[k, i] + r[i, k]) / s
        w = (r[k, j] - r[j, k]) / s
        x, y, z = q
    return [float(x), float(y), float(z), float(w)]


def write_camera(out, width, height, fovy):
    """Writes `camera.json` for a MuJoCo camera of vertical field of view `fovy` degrees."""
    os.makedirs(out, exist_ok=True)
    f = (height / 2) / math.tan(math.radians(fovy) / 2)
    # OpenCV pixel centres: pixel i's centre at coordinate i, so a centred camera has
    # cx = (W - 1) / 2 (MuJoCo's image centre, W / 2 in OpenGL window coordinates).
    cam = {"fx": f, "fy": f, "cx": (width - 1) / 2, "cy": (height - 1) / 2,
           "width": width, "height": height}
    with open(os.path.join(out, "camera.json"), "w") as fh:
        json.dump(cam, fh)


def render_site(site, out, width=640, height=480, realistic=False, noise_seed=0,
                camera_axes="opencv"):
    """Renders `site` into coplan's frames layout under `out` (see README.md). Returns the list
    of frame folders written."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    import mujoco

    model = mujoco.MjModel.from_xml_string(site["mjcf"])
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    renderer = mujoco.Renderer(model, height, width)
    geom_object = {}
    for oi, o in enumerate(site["objects"]):
        for g in o["geoms"]:
            geom_object[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, g)] = oi
    rng = np.random.default_rng(noise_seed * 7919 + site["seed"])
    write_camera(out, width, height, 60.0)
    with open(os.path.join(out, "truth-scene.json"), "w") as fh:
        json.dump(site["truth"], fh, indent=1)
    with open(os.path.join(out, "site.json"), "w") as fh:
        json.dump({k: site[k] for k in ("seed", "objects", "doorways")}, fh, indent=1)
    with open(os.path.join(out, "site.xml"), "w") as fh:
        fh.write(site["mjcf"])
    folders = []
    for i, name in enumerate(site["cameras"]):
        folders.append(_render_frame(site, out, i, name, model, data, renderer, geom_object,
                                     rng, realistic, camera_axes))
    renderer.close()
    return folders


def _render_frame(site, out, i, name, model, data, renderer, geom_object, rng, realistic,
                  camera_axes):
    import mujoco

    rgb, depth, seg = capture(renderer, data, name)
    cid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, name)
    pos = data.cam_xpos[cid].copy()
    r_gl = data.cam_xmat[cid].reshape(3, 3).copy()  # columns: camera x, y, z in the world
    labels = [o["label"] for o in site["objects"]]
    return write_frame(os.path.join(out, f"frame_{i:04d}"), rgb, depth, seg, pos, r_gl,
                       geom_object, labels, rng, realistic, camera_axes)


def capture(renderer, data, camera, scene_option=None):
    """RGB, depth (metres) and segmentation of one camera (the renderer's three passes)."""
    renderer.update_scene(data, camera=camera, scene_option=scene_option)
    rgb = renderer.render().copy()
    renderer.enable_depth_rendering()
    renderer.update_scene(data, camera=camera, scene_option=scene_option)
    depth = renderer.render().copy()
    renderer.disable_depth_rendering()
    renderer.enable_segmentation_rendering()
    renderer.update_scene(data, camera=camera, scene_option=scene_option)
    seg = renderer.render().copy()
    renderer.disable_segmentation_rendering()
    return rgb, depth, seg


def sense(depth, seg, pos, r_gl, geom_object, labels, rng, realistic, camera_axes="opencv"):
    """What a sensor and a detector give of one rendered view: depth in metres (0: none), the
    pose (position, rotation world <- camera in `camera_axes`: OpenCV by default, x right, y
    down, z forward; `r_gl` is MuJoCo's camera frame, y up, looking along -z) and the
    detections made from the segmentation buffer, [(label, score, mask)] (`geom_object` maps a
    geom id to an index into `labels`). `realistic` adds issue 33's sensor errors, drawn from
    `rng`."""
    import mujoco

    depth = depth.copy()
    depth[(depth <= 0) | (depth > 25.0)] = 0.0
    if realistic:
        z = depth
        noisy = z + rng.normal(size=z.shape) * (0.0012 + 0.0019 * z * z)
        noisy[rng.random(z.shape) < 0.02] = 0.0
        depth = np.where(z > 0, noisy, 0.0)
        r_gl = _rot_small(rng, 0.5) @ r_gl
        pos = pos + rng.normal(size=3) * (0.01 / math.sqrt(3))
    r = r_gl if camera_axes == "opengl" else r_gl @ np.diag([1.0, -1.0, -1.0])
    dets = []
    ids = seg[..., 0]
    types = seg[..., 1]
    obj_img = np.full(ids.shape, -1)
    for g, oi in geom_object.items():
        obj_img[(ids == g) & (types == int(mujoco.mjtObj.mjOBJ_GEOM))] = oi
    for oi, label in enumerate(labels):
        mask = obj_img == oi
        if mask.sum() < 50:
            continue
        if realistic:
            if rng.random() < 0.10:
                continue
            mask = _grow(mask, int(rng.integers(-3, 4)))
            if mask.sum() < 20:
                continue
        dets.append((label, 0.9, mask))
    if realistic and rng.random() < 0.05:
        h, w = ids.shape
        bw, bh = int(rng.integers(30, 120)), int(rng.integers(30, 120))
        x0, y0 = int(rng.integers(0, w - bw)), int(rng.integers(0, h - bh))
        m = np.zeros(ids.shape, bool)
        m[y0:y0 + bh, x0:x0 + bw] = True
        dets.append(("box", 0.6, m))
    return depth, pos, r, dets


def write_frame(d, rgb, depth, seg, pos, r_gl, geom_object, labels, rng, realistic,
                camera_axes="opencv"):
    """Writes one frame folder of coplan's frames layout (``sense``'s view): depth in
    millimetres, RGB, the pose (world from camera, xyzw) and the detections as coplan's list
    with one mask PNG each. Returns the folder."""
    from PIL import Image

    depth, pos, r, dets = sense(depth, seg, pos, r_gl, geom_object, labels, rng, realistic,
                                camera_axes)
    os.makedirs(d, exist_ok=True)
    Image.fromarray(np.round(depth * 1000).clip(0, 65535).astype(np.uint16)).save(
        os.path.join(d, "depth.png"))
    Image.fromarray(rgb).save(os.path.join(d, "rgb.png"))
    with open(os.path.join(d, "pose.json"), "w") as fh:
        json.dump({"position": [float(v) for v in pos], "orientation": _quat_xyzw(r)}, fh)
    entries = []
    for j, (label, score, mask) in enumerate(dets):
        Image.fromarray(mask.astype(np.uint8) * 255).save(os.path.join(d, f"mask_{j}.png"))
        entries.append({"label": label, "score": score, "mask": f"mask_{j}.png"})
    with open(os.path.join(d, "detections.json"), "w") as fh:
        json.dump(entries, fh)
    return d


def rle(mask):
    """COCO run-length encoding of a boolean mask as a plain count list: column-major runs,
    starting with a (possibly empty) run of 0s."""
    flat = np.asarray(mask, bool).flatten(order="F")
    edges = np.flatnonzero(np.diff(flat.astype(np.int8))) + 1
    bounds = np.concatenate(([0], edges, [flat.size]))
    counts = np.diff(bounds).tolist()
    if flat.size and flat[0]:
        counts = [0] + counts
    return {"size": [int(mask.shape[0]), int(mask.shape[1])], "counts": counts}


def write_tum(out, t, rgb, depth, seg, pos, r_gl, geom_object, labels, rng, realistic,
              camera_axes="opencv"):
    """Appends one view to a TUM RGB-D folder (``sense``'s view): `rgb/<t>.png`,
    `depth/<t>.png` (16-bit, 5000 units per metre, TUM's), a line in `rgb.txt`, `depth.txt`
    and `groundtruth.txt` (timestamp tx ty tz qx qy qz qw, world <- camera), and
    `detections/<t>/detections.json` in Grounded-SAM-2's results format (COCO RLE masks)."""
    from PIL import Image

    depth, pos, r, dets = sense(depth, seg, pos, r_gl, geom_object, labels, rng, realistic,
                                camera_axes)
    stamp = f"{t:.6f}"
    for sub in ("rgb", "depth", os.path.join("detections", stamp)):
        os.makedirs(os.path.join(out, sub), exist_ok=True)
    Image.fromarray(rgb).save(os.path.join(out, "rgb", f"{stamp}.png"))
    Image.fromarray(np.round(depth * 5000).clip(0, 65535).astype(np.uint16)).save(
        os.path.join(out, "depth", f"{stamp}.png"))
    q = _quat_xyzw(r)
    for name, line in (("rgb.txt", f"{stamp} rgb/{stamp}.png"),
                       ("depth.txt", f"{stamp} depth/{stamp}.png"),
                       ("groundtruth.txt", f"{stamp} {pos[0]:.6f} {pos[1]:.6f} {pos[2]:.6f} "
                                           f"{q[0]:.8f} {q[1]:.8f} {q[2]:.8f} {q[3]:.8f}")):
        with open(os.path.join(out, name), "a", encoding="utf-8") as fh:
            fh.write(line + "\n")
    h, w = depth.shape
    anns = []
    for label, score, mask in dets:
        ys, xs = np.nonzero(mask)
        anns.append({"class_name": label, "score": score,
                     "bbox": [int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1],
                     "segmentation": rle(mask)})
    with open(os.path.join(out, "detections", stamp, "detections.json"), "w") as fh:
        json.dump({"annotations": anns, "img_width": w, "img_height": h,
                   "image_path": f"rgb/{stamp}.png", "box_format": "xyxy"}, fh)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seed", type=int, required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--frames", type=int, default=24)
    ap.add_argument("--width", type=int, default=640)
    ap.add_argument("--height", type=int, default=480)
    ap.add_argument("--realistic", action="store_true")
    ap.add_argument("--noise-seed", type=int, default=0)
    ap.add_argument("--camera-axes", choices=["opencv", "opengl"], default="opencv")
    a = ap.parse_args(argv)
    site = make_site(a.seed, a.frames)
    render_site(site, a.out, a.width, a.height, a.realistic, a.noise_seed, a.camera_axes)
    print(a.out)


if __name__ == "__main__":
    sys.exit(main())
