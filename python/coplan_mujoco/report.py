"""The flight report: JSON with every measurement, and a top-down SVG of planned against flown.

The JSON (documented in docs/mujoco.md): the legs (target, the objects whose geom contains it,
reached within 0.3 m, when, how close), how many legs' goals lie inside an object, contacts (count, per object, each event with time and place), clearance per object
(minimum distance from the drone's centre and from its surface to the true geom, planar
distance of the centre to the footprint, whether the geom collides), tracking error against
the planned path (mean, max, 95th percentile), flight time, top speed, and the model's numbers.
"""

import math
from xml.sax.saxutils import escape

import numpy as np

from . import quadrotor
from .flight import REACH_RADIUS


def _r(x, n=3):
    return None if x is None or not math.isfinite(x) else round(float(x), n)


def build(world, legs, flown, speed, height, scene_name=""):
    rec = flown["recorder"]
    errs = np.array([s[6] for s in rec.samples]) if rec.samples else np.zeros(1)
    speeds = [s[4] for s in rec.samples]
    by_object = {}
    for e in rec.events:
        by_object[e["object"]] = by_object.get(e["object"], 0) + 1
    targets = {leg.to for leg in legs if leg.to}
    clearance = []
    for t in world.things:
        c = rec.clear[t.id]
        clearance.append({"object": t.id, "label": t.label, "collides": t.collides,
                          "target": t.id in targets, "centre": _r(c["centre"]),
                          "surface": _r(c["surface"]), "planar": _r(c["planar"]),
                          "time": c["t"]})
    colliding = [c for c in clearance if c["collides"] and not c["target"]]
    worst = min(colliding, key=lambda c: c["planar"] if c["planar"] is not None else math.inf,
                default=None)
    return {
        "scene": scene_name,
        "speed": speed,
        "flight_height": height,
        "reach_radius": REACH_RADIUS,
        "all_reached": all(lg["reached"] for lg in flown["legs"]),
        "goals_inside_objects": sum(1 for lg in flown["legs"] if lg["goal_inside"]),
        "legs": flown["legs"],
        "contacts": {"count": len(rec.events), "by_object": dict(sorted(by_object.items())),
                     "events": rec.events},
        "clearance": clearance,
        "min_planar_clearance": None if worst is None else {
            "object": worst["object"], "planar": worst["planar"],
            "planner_guarantee": _r(world.radius + world.margin - world.resolution * math.sqrt(0.5))},
        "tracking_error": {"mean": _r(float(errs.mean())), "max": _r(float(errs.max())),
                           "p95": _r(float(np.percentile(errs, 95)))},
        "flight_time": _r(flown["flight_time"], 2),
        "max_speed": _r(max(speeds, default=0.0)),
        "model": {"params": quadrotor.PARAMS, "gains": quadrotor.GAINS,
                  "physics_timestep_s": float(flown["model"].opt.timestep)},
    }


def svg(world, legs, flown, report, scale=60.0):
    """The top-down plot: true geoms (solid: colliding; pale: passable), planned (dashed) and
    flown paths, target circles of the reach radius, contacts as red crosses."""
    (x0, y0), (x1, y1) = world.arena_min, world.arena_max
    pad = 0.5
    w, h = (x1 - x0 + 2 * pad) * scale, (y1 - y0 + 2 * pad) * scale + 40

    def X(x):
        return (x - x0 + pad) * scale

    def Y(y):
        return (y1 - y + pad) * scale

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0f}" height="{h:.0f}" '
           f'viewBox="0 0 {w:.0f} {h:.0f}" font-family="sans-serif" font-size="11">',
           f'<rect x="0" y="0" width="{w:.0f}" height="{h:.0f}" fill="white"/>',
           f'<rect x="{X(x0):.1f}" y="{Y(y1):.1f}" width="{(x1 - x0) * scale:.1f}" '
           f'height="{(y1 - y0) * scale:.1f}" fill="#f4f4f0" stroke="#999"/>']
    for t in world.things:
        r, g, b = (int(255 * c) for c in t.rgb)
        style = (f'fill="rgb({r},{g},{b})" fill-opacity="0.85" stroke="black"' if t.collides else
                 f'fill="rgb({r},{g},{b})" fill-opacity="0.25" stroke="rgb({r},{g},{b})" '
                 'stroke-dasharray="3,2"')
        out.append(f'<rect x="{X(t.min[0]):.1f}" y="{Y(t.max[1]):.1f}" '
                   f'width="{(t.max[0] - t.min[0]) * scale:.1f}" '
                   f'height="{(t.max[1] - t.min[1]) * scale:.1f}" {style}/>')
        cx, cy = t.centre()
        out.append(f'<text x="{X(cx):.1f}" y="{Y(cy):.1f}" text-anchor="middle">{escape(t.id)}</text>')
    for leg in legs:
        pts = " ".join(f"{X(x):.1f},{Y(y):.1f}" for x, y in leg.waypoints)
        out.append(f'<polyline points="{pts}" fill="none" stroke="#1f5fd0" stroke-width="2" '
                   'stroke-dasharray="6,4"/>')
        ex, ey = leg.end()
        out.append(f'<circle cx="{X(ex):.1f}" cy="{Y(ey):.1f}" r="{REACH_RADIUS * scale:.1f}" '
                   'fill="none" stroke="#1f5fd0"/>')
    flown_pts = " ".join(f"{X(s[1]):.1f},{Y(s[2]):.1f}" for s in flown["recorder"].samples[::5])
    out.append(f'<polyline points="{flown_pts}" fill="none" stroke="#d02f1f" stroke-width="1.5"/>')
    for e in report["contacts"]["events"]:
        px, py = X(e["position"][0]), Y(e["position"][1])
        out.append(f'<path d="M{px - 6:.1f},{py - 6:.1f}L{px + 6:.1f},{py + 6:.1f}'
                   f'M{px - 6:.1f},{py + 6:.1f}L{px + 6:.1f},{py - 6:.1f}" stroke="red" '
                   'stroke-width="3"/>')
    te = report["tracking_error"]
    caption = (f'{escape(report["scene"])} at {report["speed"]} m/s: planned (blue, dashed), '
               f'flown (red); contacts {report["contacts"]["count"]}; tracking error mean '
               f'{te["mean"]} m, max {te["max"]} m; flight {report["flight_time"]} s')
    out.append(f'<text x="10" y="{h - 15:.0f}">{caption}</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n"
