"""A survey flight: the quadrotor flies a loop of viewpoints with a camera rig on board and
writes coplan's frames layout (RGB, depth, the cameras' poses read back from the simulator, and
detections made from the segmentation buffer) for ``coplan map build``.

The route. Viewpoints lie on a rectangle inset ``INSET`` m from the arena's edge (less in a
small arena), one every ``SPACING`` m along it, starting from the one nearest the robot's
start; a viewpoint closer than the robot's radius + safety margin + ``VIEW_CLEARANCE`` to any
object of the floor plan is left out. Each leg is planned by ``coplan navigate`` on the floor
plan (the scene given) with **every uncertain object blocked**: the survey never flies through
what nobody confirmed. A viewpoint coplan finds no path to is skipped and listed in the
summary; the last leg returns to the start. The legs are flown with the real dynamics
(``flight.fly``) at the survey's cruise speed, obeying the paths' speed limits.

The rig. ``RIG``: four cameras a quarter-turn apart about the body's z axis (nose, left, tail,
right; the controller holds yaw at 0, so they face +x, +y, -x and -y), each pitched
``RIG_PITCH_DEG`` down, ``RIG_FOVY_DEG`` vertical field of view. They fire in turn, one every
``frame_dt / 4`` seconds of simulated flight, so each camera renders every ``frame_dt`` and
every image has a time of its own; the drone's own geoms are in a geom group the renderer
hides. The output is a **TUM RGB-D folder** by default (``sites.write_tum``: ``rgb/``,
``depth/`` at 5000 units per metre, ``rgb.txt``, ``depth.txt``, ``groundtruth.txt`` with each
image's camera pose read back from the simulator, world from camera, in OpenCV axes (x right,
y down, z forward; ``camera_axes="opengl"`` writes MuJoCo's own camera axes, y up, looking
along -z, instead), quaternion xyzw) with the detections as **Grounded-SAM-2 results JSON**
(``detections/<timestamp>/detections.json``, COCO RLE masks), or coplan's frames layout
(``layout="frames"``); ``camera.json`` with OpenCV pixel centres, cx = (W - 1) / 2.
Detections: one per scene object seen in at least 50 pixels, labelled with its scene label.
``errors=True`` adds issue 33's "realistic" sensor errors (``sites.sense``); none by default.
"""

import json
import math
import os
import subprocess

import numpy as np

from . import InputError, flight, quadrotor
from .path import read_path
from .sites import capture, write_camera, write_frame, write_tum

INSET = 1.0  # m from the arena's edge
SPACING = 2.5  # m between viewpoints along the inset rectangle
VIEW_CLEARANCE = 0.2  # m beyond the robot's radius + safety margin
RIG_PITCH_DEG = 20.0
RIG_FOVY_DEG = 60.0
RIG = [("survey_cam_nose", 0.0), ("survey_cam_left", 90.0), ("survey_cam_tail", 180.0),
       ("survey_cam_right", 270.0)]


def viewpoints(world):
    """The survey's viewpoints, in order around the inset rectangle from the one nearest the
    start (see the module doc)."""
    (x0, y0), (x1, y1) = world.arena_min, world.arena_max
    inset = min(INSET, 0.25 * (x1 - x0), 0.25 * (y1 - y0))
    corners = [(x0 + inset, y0 + inset), (x1 - inset, y0 + inset), (x1 - inset, y1 - inset),
               (x0 + inset, y1 - inset)]
    pts = []
    for a, b in zip(corners, corners[1:] + corners[:1]):
        n = max(1, math.ceil(math.dist(a, b) / SPACING))
        pts += [(a[0] + (b[0] - a[0]) * k / n, a[1] + (b[1] - a[1]) * k / n) for k in range(n)]
    keep = world.radius + world.margin + VIEW_CLEARANCE
    pts = [p for p in pts if all(flight.rect_distance(p, t.min, t.max) >= keep for t in world.things)]
    if not pts:
        return []
    first = min(range(len(pts)), key=lambda i: math.dist(pts[i], world.start))
    return pts[first:] + pts[:first]


def _navigate(coplan, scene_path, blocked_path, frm, to):
    args = [coplan, "navigate", "--scene", scene_path, "--truth", blocked_path,
            "--from", f"{frm[0]},{frm[1]}", "--to", to]
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        return None, (r.stderr.strip().splitlines() or ["no message"])[-1]
    return read_path(json.loads(r.stdout), f"coplan navigate to {to}")[0], None


def plan_route(coplan, scene_path, world, out):
    """The survey's legs (``path.Leg``), and the viewpoints skipped with coplan's reason."""
    blocked = os.path.join(out, "survey-blocked.json")
    with open(blocked, "w", encoding="utf-8") as f:
        json.dump({}, f)  # every uncertain object "unknown", so blocked
    legs, skipped, here = [], [], world.start
    for p in viewpoints(world):
        if math.dist(p, here) < 0.3:
            continue
        leg, why = _navigate(coplan, scene_path, blocked, here, f"{p[0]:.3f},{p[1]:.3f}")
        if leg is None:
            skipped.append({"viewpoint": [round(p[0], 3), round(p[1], 3)], "reason": why})
            continue
        leg.to = f"viewpoint {len(legs) + 1}"
        legs.append(leg)
        here = leg.end()
    if legs:
        leg, why = _navigate(coplan, scene_path, blocked, here, "start")
        if leg is None:
            raise InputError(f"survey: no way back to the start from {here}: {why}")
        leg.to = "start"
        legs.append(leg)
    if not legs:
        raise InputError("survey: no viewpoint is reachable from the robot's start "
                         f"({len(skipped)} tried)")
    return legs, skipped


class _Camera:
    """Renders the rig's next camera every time it is called (they take turns)."""

    def __init__(self, world, out, width, height, errors, noise_seed, camera_axes, layout):
        self.world, self.out, self.size = world, out, (width, height)
        self.errors, self.camera_axes, self.layout = errors, camera_axes, layout
        self.rng = np.random.default_rng(noise_seed)
        self.renderer = None
        self.frames = 0

    def __call__(self, m, d):
        import mujoco

        if self.renderer is None:
            self.renderer = mujoco.Renderer(m, self.size[1], self.size[0])
            self.geom_object = {mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, t.id): i
                                for i, t in enumerate(self.world.things)}
            self.labels = [t.label for t in self.world.things]
        name = RIG[self.frames % len(RIG)][0]
        rgb, depth, seg = capture(self.renderer, d, name)
        cid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_CAMERA, name)
        pos = d.cam_xpos[cid].copy()
        r_gl = d.cam_xmat[cid].reshape(3, 3).copy()
        view = (rgb, depth, seg, pos, r_gl, self.geom_object, self.labels, self.rng,
                self.errors, self.camera_axes)
        if self.layout == "tum":
            write_tum(self.out, float(d.time), *view)
        else:
            write_frame(os.path.join(self.out, f"frame_{self.frames:04d}"), *view)
        self.frames += 1

    def close(self):
        if self.renderer is not None:
            self.renderer.close()


def survey(coplan, scene_path, world, out, speed=1.0, height=1.0, frame_dt=1.0, width=640,
           height_px=480, errors=False, noise_seed=0, camera_axes="opencv", layout="tum"):
    """Plans and flies the survey, writing frames under `out`; returns its summary (a dict:
    viewpoints flown and skipped, frames written, the flight's contacts and time)."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    if os.path.isdir(out) and os.listdir(out):
        # Frames left from another survey would be fused with these: never mix them.
        raise InputError(f"survey: {out} is not empty: give a new or empty folder")
    os.makedirs(out, exist_ok=True)
    legs, skipped = plan_route(coplan, scene_path, world, out)
    write_camera(out, width, height_px, RIG_FOVY_DEG)
    cam = _Camera(world, out, width, height_px, errors, noise_seed, camera_axes, layout)
    rig = [quadrotor.camera_xml(n, yaw, RIG_PITCH_DEG, RIG_FOVY_DEG) for n, yaw in RIG]
    try:
        flown = flight.fly(world, legs, speed, height, cameras=rig, hook=cam,
                           hook_dt=frame_dt / len(RIG))
    finally:
        cam.close()
    rec = flown["recorder"]
    summary = {
        "viewpoints": [list(map(lambda v: round(v, 3), leg.end())) for leg in legs[:-1]],
        "skipped": skipped,
        "frames": cam.frames,
        "frame_dt": frame_dt,
        "layout": layout,
        "image": [width, height_px],
        "errors": errors,
        "legs_reached": sum(1 for r in flown["legs"] if r["reached"]),
        "legs": len(legs),
        "contacts": len(rec.events),
        "contact_events": rec.events,
        "flight_time": round(flown["flight_time"], 3),
    }
    with open(os.path.join(out, "survey.json"), "w", encoding="utf-8") as f:
        json.dump(summary, f, indent=1)
    return summary
