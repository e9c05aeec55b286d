"""Mode 2 in MuJoCo: a layout's tasks, the human replayed from a trajectory file, and the
completion rule.

The layout is coplan's (docs/layout-format.md): its arena and obstacles become the world (each
obstacle a colliding box, ``OBSTACLE_HEIGHT`` tall), its tasks are points. The human walks a
trajectory file (``coplan sim --trace``'s CSV, or the ``t,x,y,completed`` file ``coplan intent``
reads; only time and position are used), linearly between its samples, standing at the last one
after it ends; in the world it is a mocap capsule ``HUMAN_RADIUS`` wide, ``HUMAN_HEIGHT`` tall,
that collides, so a drone touching it is a contact. Completions follow coplan's simulator
(``crates/sim``): an independent task is done by whoever has stayed within the layout's
``completion_radius`` of its point for ``dwell`` seconds, a cooperative one when both have and
both are still inside.
"""

import csv
import math

from . import InputError

HUMAN_RADIUS = 0.2
HUMAN_HEIGHT = 1.75
OBSTACLE_HEIGHT = 2.0
# The layout format's defaults (crates/sim/src/layout.rs; checked by tests/test_episode.py).
DEFAULTS = {"completion_radius": 0.5, "dwell": 0.5, "arena": {"min": [0.0, 0.0], "max": [12.0, 6.0]},
            "robot_start": [1.0, 1.0], "human_start": [11.0, 5.0]}


def layout_scene(layout, where="layout"):
    """The layout as a coplan scene dict (for ``world.build_world``): arena, robot start,
    obstacles as blocked boxes."""
    if not isinstance(layout, dict) or not isinstance(layout.get("tasks"), list):
        raise InputError(f"{where}: expected a layout with a \"tasks\" array")
    objs = []
    for i, o in enumerate(layout.get("obstacles", [])):
        if not isinstance(o, dict) or "min" not in o or "max" not in o:
            raise InputError(f"{where}: obstacles[{i}]: expected {{\"min\": [x, y], \"max\": [x, y]}}")
        objs.append({"id": str(o.get("id", f"obstacle-{i}")), "label": "obstacle",
                     "min": o["min"], "max": o["max"], "height": OBSTACLE_HEIGHT,
                     "passable": 0.0})
    return {"arena": layout.get("arena", DEFAULTS["arena"]), "resolution": 0.1,
            "robot": {"start": layout.get("robot_start", DEFAULTS["robot_start"]),
                      "radius": 0.25},
            "safety_margin": 0.0, "objects": objs}


def read_trajectory(path):
    """[(t, x, y)] from a trajectory CSV (``t,x,y,…`` or a trace's ``t,…,human_x,human_y,…``)."""
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        raise InputError(f"trajectory {path}: {e.strerror}") from e
    if not rows:
        raise InputError(f"trajectory {path}: no samples")
    cols = rows[0].keys()
    xk, yk = ("x", "y") if "x" in cols else ("human_x", "human_y")
    if "t" not in cols or xk not in cols or yk not in cols:
        raise InputError(f"trajectory {path}: needs columns t and x, y (or human_x, human_y)")
    out = []
    for i, r in enumerate(rows):
        try:
            s = (float(r["t"]), float(r[xk]), float(r[yk]))
        except (TypeError, ValueError) as e:
            raise InputError(f"trajectory {path}: line {i + 2}: not a number ({e})") from e
        if not all(math.isfinite(v) for v in s) or (out and s[0] <= out[-1][0]):
            raise InputError(f"trajectory {path}: line {i + 2}: times must rise, values be finite")
        out.append(s)
    return out


class Replay:
    """The human's position at time t along a trajectory."""

    def __init__(self, samples):
        self.s = samples
        self.i = 0

    def at(self, t):
        s = self.s
        if t <= s[0][0]:
            return s[0][1:]
        while self.i + 1 < len(s) and s[self.i + 1][0] <= t:
            self.i += 1
        if self.i + 1 >= len(s):
            return s[-1][1:]
        (t0, x0, y0), (t1, x1, y1) = s[self.i], s[self.i + 1]
        a = (t - t0) / (t1 - t0)
        return (x0 + a * (x1 - x0), y0 + a * (y1 - y0))


class Tasks:
    """The layout's tasks and their completions by the dwell rule."""

    def __init__(self, layout):
        self.ids = [str(t["id"]) for t in layout["tasks"]]
        self.pos = [tuple(map(float, t["pos"])) for t in layout["tasks"]]
        self.kind = [t.get("kind", "independent") for t in layout["tasks"]]
        self.radius = float(layout.get("completion_radius", DEFAULTS["completion_radius"]))
        self.dwell = float(layout.get("dwell", DEFAULTS["dwell"]))
        n = len(self.ids)
        self.done = [False] * n
        self.dwell_r, self.dwell_h = [0.0] * n, [0.0] * n
        self.completions = []

    def step(self, t, dt, robot, human):
        """Advances the dwell clocks by dt; returns the completions made now."""
        new = []
        for i, p in enumerate(self.pos):
            if self.done[i]:
                continue
            r_in = math.dist(robot, p) <= self.radius
            h_in = math.dist(human, p) <= self.radius
            self.dwell_r[i] = self.dwell_r[i] + dt if r_in else 0.0
            self.dwell_h[i] = self.dwell_h[i] + dt if h_in else 0.0
            r_ok, h_ok = self.dwell_r[i] >= self.dwell, self.dwell_h[i] >= self.dwell
            if self.kind[i] == "cooperative":
                by = "both" if r_ok and h_ok and r_in and h_in else None
            else:
                by = "both" if r_ok and h_ok else "robot" if r_ok else "human" if h_ok else None
            if by:
                self.done[i] = True
                c = {"task": self.ids[i], "t": round(t, 3), "by": by}
                self.completions.append(c)
                new.append(c)
        return new

    def all_done(self):
        return all(self.done)


def human_xml(pos):
    """The human: a mocap body with a colliding capsule named ``human``."""
    half = HUMAN_HEIGHT / 2 - HUMAN_RADIUS
    return (f'    <body name="human_body" mocap="true" pos="{pos[0]:.4f} {pos[1]:.4f} '
            f'{HUMAN_HEIGHT / 2:.4f}">\n'
            f'      <geom name="human" type="capsule" size="{HUMAN_RADIUS} {half:.4f}" '
            f'rgba="0.85 0.65 0.5 1"/>\n    </body>')
