"""A coplan scene (and its truth file) as a MuJoCo world in MJCF.

Every scene object becomes one geom named by the object's id, so a segmentation buffer maps
back to the scene's labels. Footprints are the scene's; heights are the scene's ``height`` or,
when it has none, the default of the object's kind (``KIND_HEIGHTS``, documented in
docs/mujoco.md). What is physically there decides collision, not the planner's prior: an object
collides unless it is free space (prior 1) or the truth file says it is passable (a loose net,
smoke, a curtain); passable objects still render and appear in segmentation
(``contype = conaffinity = 0``). A person is a capsule: standing (vertical) when it is at
least as tall as its footprint is long, else lying along its footprint's long side.
"""

import json
import math
from dataclasses import dataclass
from xml.sax.saxutils import quoteattr

from . import InputError

# Height in metres of an object whose scene entry has no `height`, by label: the planner's table
# (crates/core/src/approach.rs, checked equal by tests/test_world.py) under the lexicon's
# canonical labels, matched by the label's last word (the lexicon's synonyms, such as "crate",
# are not known here: give such objects a `height`). Anything else: UNKNOWN_HEIGHT, taller than
# the flight height, so an unknown object is never assumed to be something the drone flies over.
KIND_HEIGHTS = {
    "box": 0.5,
    "person": 1.75,
    "net": 2.5,
    "smoke": 2.5,
    "fire": 1.5,
    "door": 2.1,
    "wall": 3.0,
    "rubble": 0.8,
    "table": 0.75,
    "shelf": 1.8,
    "bag": 0.4,
    "curtain": 2.5,
}
UNKNOWN_HEIGHT = 2.0

# RGB of the lexicon's colour names (0-1).
COLOURS = {
    "black": (0.08, 0.08, 0.08), "white": (0.94, 0.94, 0.94), "grey": (0.5, 0.5, 0.5),
    "gray": (0.5, 0.5, 0.5), "red": (0.78, 0.12, 0.12), "green": (0.12, 0.63, 0.24),
    "blue": (0.12, 0.24, 0.78), "yellow": (0.9, 0.82, 0.16), "orange": (0.94, 0.51, 0.12),
    "brown": (0.47, 0.31, 0.16), "purple": (0.47, 0.2, 0.63), "pink": (0.9, 0.47, 0.67),
    "silver": (0.75, 0.75, 0.75), "gold": (0.83, 0.69, 0.22),
}
KIND_COLOURS = {"wall": (0.7, 0.68, 0.62), "person": (0.85, 0.65, 0.5), "smoke": (0.6, 0.6, 0.6),
                "fire": (0.94, 0.4, 0.1), "net": (0.1, 0.5, 0.2), "rubble": (0.45, 0.4, 0.35)}


@dataclass(frozen=True)
class Thing:
    """One scene object as the world holds it."""

    id: str
    label: str
    min: tuple
    max: tuple
    height: float
    collides: bool
    rgb: tuple

    def centre(self):
        return (0.5 * (self.min[0] + self.max[0]), 0.5 * (self.min[1] + self.max[1]))


@dataclass(frozen=True)
class World:
    """The arena and its objects, in scene order."""

    arena_min: tuple
    arena_max: tuple
    start: tuple
    radius: float
    margin: float
    resolution: float
    things: tuple

    def thing(self, oid):
        for t in self.things:
            if t.id == oid:
                return t
        return None


def _point(v, where):
    if (not isinstance(v, list) or len(v) != 2
            or not all(isinstance(c, (int, float)) and not isinstance(c, bool) and math.isfinite(c)
                       for c in v)):
        raise InputError(f"{where}: expected [x, y] of two finite numbers, got {json.dumps(v)}")
    return (float(v[0]), float(v[1]))


def _number(v, where, lo=None):
    if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
        raise InputError(f"{where}: expected a finite number, got {json.dumps(v)}")
    if lo is not None and v < lo:
        raise InputError(f"{where}: must be at least {lo}, got {v}")
    return float(v)


def load_json(path, what):
    """Reads a JSON file, naming it in any error."""
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except OSError as e:
        raise InputError(f"{what} {path}: {e.strerror}") from e
    except json.JSONDecodeError as e:
        raise InputError(f"{what} {path}: not JSON ({e})") from e


def read_truth(doc, ids, where):
    """The truth file: {"id": true|false} (or a `plan --answers` file's "passable" map).

    Every id must name a scene object, and every value must be a boolean.
    """
    if isinstance(doc, dict) and isinstance(doc.get("passable"), dict):
        doc = doc["passable"]
    if not isinstance(doc, dict):
        raise InputError(f"{where}: expected {{\"object id\": true|false, ...}}")
    for k, v in doc.items():
        if k not in ids:
            raise InputError(f"{where}: unknown object {k!r} (the scene has {', '.join(ids)})")
        if not isinstance(v, bool):
            raise InputError(f"{where}: {k!r} must be true or false, got {json.dumps(v)}")
    return dict(doc)


def build_world(scene, truth, scene_name="scene", truth_name="truth"):
    """The world of a parsed scene and truth file (JSON values); errors name the field."""
    if not isinstance(scene, dict):
        raise InputError(f"{scene_name}: expected a JSON object")
    try:
        arena, robot = scene["arena"], scene["robot"]
        amin = _point(arena["min"], f"{scene_name}: arena.min")
        amax = _point(arena["max"], f"{scene_name}: arena.max")
        start = _point(robot["start"], f"{scene_name}: robot.start")
        radius = _number(robot["radius"], f"{scene_name}: robot.radius", 0.0)
    except (KeyError, TypeError) as e:
        raise InputError(f"{scene_name}: missing field {e}") from e
    margin = _number(scene.get("safety_margin", 0.0), f"{scene_name}: safety_margin", 0.0)
    res = _number(scene.get("resolution", 0.1), f"{scene_name}: resolution", 1e-9)
    objects = scene.get("objects", [])
    if not isinstance(objects, list):
        raise InputError(f"{scene_name}: objects: expected an array")
    ids = [o.get("id") if isinstance(o, dict) else None for o in objects]
    truth = read_truth(truth, [i for i in ids if isinstance(i, str)], truth_name) if truth is not None else {}
    things = []
    for i, o in enumerate(objects):
        things.append(_thing(o, f"{scene_name}: objects[{i}]", truth))
    if len(set(ids)) != len(ids):
        raise InputError(f"{scene_name}: object ids must be unique")
    return World(amin, amax, start, radius, margin, res, tuple(things))


def _thing(o, where, truth):
    if not isinstance(o, dict):
        raise InputError(f"{where}: expected an object")
    for k in ("id", "label", "min", "max", "passable"):
        if k not in o:
            raise InputError(f"{where}: missing field {k!r}")
    oid, label = o["id"], o["label"]
    if not isinstance(oid, str) or not oid or not isinstance(label, str):
        raise InputError(f"{where}: id and label must be non-empty strings")
    lo, hi = _point(o["min"], f"{where}.min"), _point(o["max"], f"{where}.max")
    if lo[0] > hi[0] or lo[1] > hi[1]:
        raise InputError(f"{where} ({oid}): min must not exceed max")
    prior = _number(o["passable"], f"{where}.passable", 0.0)
    kind = label.strip().lower().split()[-1] if label.strip() else label
    if o.get("height") is not None:
        height = _number(o["height"], f"{where}.height", 0.0)
    else:
        height = KIND_HEIGHTS.get(kind, UNKNOWN_HEIGHT)
    collides = not truth.get(oid, prior >= 1.0)
    colour = o.get("color")
    rgb = COLOURS.get(colour.lower() if isinstance(colour, str) else "",
                      KIND_COLOURS.get(kind, (0.55, 0.45, 0.35)))
    return Thing(oid, kind, lo, hi, height, collides, rgb)


def load_world(scene_path, truth_path=None):
    """Reads a scene file and an optional truth file."""
    scene = load_json(scene_path, "scene")
    truth = load_json(truth_path, "truth file") if truth_path else None
    return build_world(scene, truth, f"scene {scene_path}", f"truth file {truth_path}")


def _f(*xs):
    return " ".join(f"{x:.6g}" for x in xs)


def geom_xml(t):
    """The MJCF geom of one object (named by its id)."""
    (x0, y0), (x1, y1) = t.min, t.max
    h = max(t.height, 0.01)
    sx, sy = max(0.5 * (x1 - x0), 0.005), max(0.5 * (y1 - y0), 0.005)
    cx, cy = t.centre()
    alpha = 1.0 if t.collides else 0.35
    col = "1" if t.collides else "0"
    common = (f'name={quoteattr(t.id)} contype="{col}" conaffinity="{col}" '
              f'rgba="{_f(*t.rgb, alpha)}"')
    if t.label == "person":
        return _capsule(t, common, cx, cy, sx, sy, h)
    return f'<geom {common} type="box" pos="{_f(cx, cy, 0.5 * h)}" size="{_f(sx, sy, 0.5 * h)}"/>'


def _capsule(t, common, cx, cy, sx, sy, h):
    long_x = sx >= sy
    half_long, half_short = (sx, sy) if long_x else (sy, sx)
    if h >= 2 * half_long:  # standing
        r = min(half_short, half_long, 0.5 * h)
        half = max(0.5 * h - r, 0.0)
        return (f'<geom {common} type="capsule" pos="{_f(cx, cy, 0.5 * h)}" '
                f'size="{_f(r, half)}"/>')
    r = min(half_short, 0.5 * h)
    half = max(half_long - r, 0.0)
    # A capsule's axis is its local z; lying, it is turned onto x or y.
    euler = "0 90 0" if long_x else "90 0 0"
    return (f'<geom {common} type="capsule" pos="{_f(cx, cy, r)}" euler="{euler}" '
            f'size="{_f(r, half)}"/>')


def mjcf(world, extra_bodies="", extra_actuators="", extra_sensors="", timestep=0.002):
    """The world as an MJCF document; `extra_*` splice in a vehicle (see quadrotor)."""
    (ax0, ay0), (ax1, ay1) = world.arena_min, world.arena_max
    cx, cy = 0.5 * (ax0 + ax1), 0.5 * (ay0 + ay1)
    sx, sy = 0.5 * (ax1 - ax0) + 1.0, 0.5 * (ay1 - ay0) + 1.0
    geoms = "\n    ".join(geom_xml(t) for t in world.things)
    return f"""<mujoco model="coplan-site">
  <compiler angle="degree"/>
  <option timestep="{timestep}" gravity="0 0 -9.81" integrator="implicitfast"/>
  <visual><global offwidth="1280" offheight="960"/></visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" width="512" height="512"
             rgb1="0.82 0.82 0.8" rgb2="0.72 0.72 0.7"/>
    <material name="floor" texture="grid" texrepeat="{_f(sx, sy)}"/>
  </asset>
  <worldbody>
    <light name="sun" pos="{_f(cx, cy, 8)}" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" pos="{_f(cx, cy, 0)}" size="{_f(sx, sy, 0.1)}" material="floor"/>
    {geoms}
{extra_bodies}
  </worldbody>
  <actuator>
{extra_actuators}
  </actuator>
  <sensor>
{extra_sensors}
  </sensor>
</mujoco>
"""
