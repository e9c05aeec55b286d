"""coplan's paths as the follower reads them, and the reference it tracks.

A path file is what coplan prints: ``coplan navigate``'s JSON (``legs[].waypoints``),
``coplan plan --json``'s (``legs[].path.waypoints``), or a hand-made ``{"waypoints": [[x, y],
...]}``. A leg may carry ``speed_limits`` (one per waypoint, m/s) as coplan's paths do when
asked; the follower obeys them, and without them flies the cruise speed, braking only for the
leg's end.

The reference moves along the polyline with a trapezoidal speed profile: at most the cruise
speed, at most each waypoint's limit there, accelerating and braking at ``accel``, from rest and
to rest. It gives the position, velocity and acceleration fed to the position loop.
"""

import math
from dataclasses import dataclass

import numpy as np

from . import InputError
from .world import _number, _point


@dataclass
class Leg:
    """One leg: its waypoints (x, y), its target object (if any), its per-waypoint limits."""

    waypoints: list
    to: str
    speed_limits: list

    def end(self):
        return self.waypoints[-1]


def _endpoint_name(v):
    if isinstance(v, str):
        return v
    if isinstance(v, dict):
        for k in ("object", "id"):
            if isinstance(v.get(k), str):
                return v[k]
    return None


def _leg(v, where):
    if not isinstance(v, dict):
        raise InputError(f"{where}: expected an object")
    body = v.get("path", v) if "waypoints" not in v else v
    if body is None:
        raise InputError(f"{where}: the leg has no path (coplan found no safe path)")
    wps = body.get("waypoints") if isinstance(body, dict) else None
    if not isinstance(wps, list) or not wps:
        raise InputError(f"{where}: missing field 'waypoints' (a non-empty array of [x, y])")
    pts = [_point(p, f"{where}.waypoints[{i}]") for i, p in enumerate(wps)]
    limits = body.get("speed_limits")
    if limits is not None:
        if not isinstance(limits, list) or len(limits) != len(pts):
            raise InputError(f"{where}.speed_limits: expected one number per waypoint")
        limits = [_number(s, f"{where}.speed_limits[{i}]", 0.0) for i, s in enumerate(limits)]
    return Leg(pts, _endpoint_name(v.get("to")), limits)


def read_path(doc, where="path"):
    """The legs of a path document (see the module doc)."""
    if isinstance(doc, dict) and "legs" in doc:
        legs = doc["legs"]
        if not isinstance(legs, list) or not legs:
            raise InputError(f"{where}: legs: expected a non-empty array")
        return [_leg(v, f"{where}: legs[{i}]") for i, v in enumerate(legs)]
    if isinstance(doc, dict) and "waypoints" in doc:
        return [_leg(doc, where)]
    raise InputError(f"{where}: expected {{\"legs\": [...]}} or {{\"waypoints\": [[x, y], ...]}}")


class Reference:
    """The moving set-point along one leg's polyline."""

    def __init__(self, waypoints, cruise, accel, limits=None, dt=0.002):
        pts = [np.array(p, dtype=float) for p in waypoints]
        if len(pts) == 1:
            pts.append(pts[0].copy())
        self.pts = pts
        seg = [float(np.linalg.norm(b - a)) for a, b in zip(pts, pts[1:])]
        self.s_at = np.concatenate([[0.0], np.cumsum(seg)])
        self.length = float(self.s_at[-1])
        v = [min(cruise, lim) if limits else cruise for lim in (limits or [cruise] * len(pts))]
        v[0] = v[-1] = 0.0
        # Limits reachable under the acceleration bound (forward, then backward pass).
        for i in range(1, len(v)):
            v[i] = min(v[i], math.sqrt(v[i - 1] ** 2 + 2 * accel * seg[i - 1]))
        for i in range(len(v) - 2, -1, -1):
            v[i] = min(v[i], math.sqrt(v[i + 1] ** 2 + 2 * accel * seg[i]))
        self.v_wp, self.cruise, self.accel = v, cruise, accel
        self._profile(dt)

    def speed_at(self, s):
        """The profile's speed at arc length s."""
        i = int(np.clip(np.searchsorted(self.s_at, s, side="right") - 1, 0, len(self.pts) - 2))
        a = self.accel
        up = math.sqrt(self.v_wp[i] ** 2 + 2 * a * max(s - self.s_at[i], 0.0))
        down = math.sqrt(self.v_wp[i + 1] ** 2 + 2 * a * max(self.s_at[i + 1] - s, 0.0))
        return min(self.cruise, up, down)

    def _profile(self, dt):
        ts, ss, s, t = [0.0], [0.0], 0.0, 0.0
        floor = 0.02  # m/s: so the reference leaves rest and reaches the end
        while s < self.length:
            v = max(self.speed_at(s), floor)
            s = min(s + v * dt, self.length)
            t += dt
            ts.append(t)
            ss.append(s)
        self.ts, self.ss = np.array(ts), np.array(ss)
        self.duration = t

    def point(self, s):
        i = int(np.clip(np.searchsorted(self.s_at, s, side="right") - 1, 0, len(self.pts) - 2))
        a, b = self.pts[i], self.pts[i + 1]
        d = self.s_at[i + 1] - self.s_at[i]
        u = (b - a) / d if d > 0 else np.zeros(2)
        return a + u * (s - self.s_at[i]), u

    def at(self, t):
        """Position, velocity and acceleration (x, y) of the reference at time t."""
        s = float(np.interp(t, self.ts, self.ss))
        p, u = self.point(s)
        if t >= self.duration:
            return p, np.zeros(2), np.zeros(2)
        v = self.speed_at(s)
        h = 0.01
        dv = (self.speed_at(min(s + v * h, self.length)) - v) / h
        return p, u * v, u * dv


def distance_to_polyline(p, pts):
    """Planar distance from p to the polyline pts."""
    best = math.inf
    for a, b in zip(pts, pts[1:] or pts):
        a, b = np.asarray(a, float), np.asarray(b, float)
        ab = b - a
        den = float(ab @ ab)
        u = 0.0 if den == 0 else min(max(float((p - a) @ ab) / den, 0.0), 1.0)
        best = min(best, float(np.linalg.norm(p - (a + u * ab))))
    return best
