"""Flying a coplan path in the MuJoCo world, and measuring the flight.

The drone starts hovering at the flight height over the first waypoint. Each leg's reference
(``path.Reference``) is tracked by the cascaded controller at 500 Hz (the physics step); a leg
is *reached* when, after its reference has stopped, the drone is within ``REACH_RADIUS`` of the
leg's end at flight height and slower than 0.3 m/s; a leg not reached ``settle`` seconds after
its reference stopped is recorded as missed, and the next leg starts.

Measured on the way: every contact between the drone's collision geoms and a scene geom (an
event per touch: which object, when, where; the floor counts too), the minimum clearance to
every object (from the drone's centre and from its surface, both computed by MuJoCo's
``mj_geomDistance`` on the true geoms, and the planar distance of the centre to the footprint),
the tracking error (planar distance from the drone to the leg's planned polyline), and time.
"""

import math

import mujoco
import numpy as np

from . import quadrotor
from .path import Reference, distance_to_polyline
from .world import mjcf

REACH_RADIUS = 0.3
SETTLE_SPEED = 0.3
SAMPLE_DT = 0.01  # s: 100 Hz samples for clearance, tracking and the flown path


def build_model(world, start_xy, height, cameras=(), extra_bodies=""):
    """The world with the drone in it, hovering at (start_xy, height); `cameras` go on its
    body (`quadrotor.camera_xml`), `extra_bodies` (MJCF) into the world (a mocap human)."""
    xml = mjcf(world,
               quadrotor.body_xml((start_xy[0], start_xy[1], height), cameras=cameras) +
               extra_bodies +
               '\n    <body name="probe_holder" mocap="true"><geom name="probe" type="sphere"'
               ' size="0.001" contype="0" conaffinity="0" rgba="0 0 0 0"/></body>',
               quadrotor.actuators_xml(), quadrotor.sensors_xml())
    return mujoco.MjModel.from_xml_string(xml), xml


class Recorder:
    """Contacts, clearances and samples of one flight."""

    def __init__(self, m, world):
        self.m = m
        names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) for g in range(m.ngeom)]
        self.drone_geoms = [g for g, n in enumerate(names) if n and n.startswith("drone_")
                            and m.geom_contype[g]]
        self.probe = names.index("probe")
        self.scene_geoms = {t.id: names.index(t.id) for t in world.things}
        self.things = {t.id: t for t in world.things}
        self.names = names
        self.active = set()
        self.events = []
        self.contact_steps = {}
        self.clear = {t.id: {"centre": math.inf, "surface": math.inf, "planar": math.inf,
                             "t": None} for t in world.things}
        self.samples = []

    def contacts(self, d, leg):
        now = set()
        for c in d.contact[: d.ncon]:
            g1, g2 = int(c.geom1), int(c.geom2)
            if g1 in self.drone_geoms:
                other = g2
            elif g2 in self.drone_geoms:
                other = g1
            else:
                continue
            if c.dist > 0:
                continue
            name = self.names[other] or f"geom{other}"
            now.add(name)
            self.contact_steps[name] = self.contact_steps.get(name, 0) + 1
            if name not in self.active:
                self.events.append({"object": name, "time": round(float(d.time), 3),
                                    "leg": leg, "position": [round(float(x), 3) for x in c.pos],
                                    "penetration": round(float(-c.dist), 4)})
        self.active = now

    def sample(self, m, d, leg, planned):
        p = d.body("drone").xpos.copy()
        v = d.qvel[:3].copy()
        d.mocap_pos[0] = p
        mujoco.mj_kinematics(m, d)
        for oid, g in self.scene_geoms.items():
            t = self.things[oid]
            planar = rect_distance(p[:2], t.min, t.max)
            rec = self.clear[oid]
            # The true geom lies inside its footprint's prism, so neither distance can beat the
            # planar one: skip what cannot improve (the drone reaches 0.25 m from its centre).
            if planar >= rec["centre"] and planar - 0.25 >= rec["surface"]:
                rec["planar"] = min(rec["planar"], planar)
                continue
            centre = mujoco.mj_geomDistance(m, d, self.probe, g, 3.0, None)
            if centre - 0.25 < rec["surface"]:
                surf = min(mujoco.mj_geomDistance(m, d, dg, g, 3.0, None) for dg in self.drone_geoms)
            else:
                surf = math.inf
            if centre < rec["centre"]:
                rec["centre"], rec["t"] = centre, round(float(d.time), 3)
            rec["surface"] = min(rec["surface"], surf)
            rec["planar"] = min(rec["planar"], planar)
        err = distance_to_polyline(p[:2], planned)
        self.samples.append((float(d.time), *map(float, p), float(np.linalg.norm(v)), leg, err))


def rect_distance(p, lo, hi):
    """Planar distance from `p` to the rectangle [lo, hi] (0 inside)."""
    dx = max(lo[0] - p[0], 0.0, p[0] - hi[0])
    dy = max(lo[1] - p[1], 0.0, p[1] - hi[1])
    return math.hypot(dx, dy)


def goal_inside(m, d, world, point):
    """The ids of the objects whose MuJoCo geom (box or capsule, as the simulator holds it)
    contains `point`, colliding or not, sorted: a leg's goal a vehicle cannot reach."""
    out = []
    for t in world.things:
        g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, t.id)
        if g < 0:
            continue
        local = d.geom_xmat[g].reshape(3, 3).T @ (np.asarray(point, float) - d.geom_xpos[g])
        size = m.geom_size[g]
        if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
            inside = bool(np.all(np.abs(local) < size))
        elif m.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE:
            z = float(np.clip(local[2], -size[1], size[1]))
            inside = bool(np.linalg.norm(local - np.array([0.0, 0.0, z])) < size[0])
        else:
            inside = False
        if inside:
            out.append(t.id)
    return sorted(out)


class Drone:
    """The drone in the world under its controller: `step` advances one physics step
    tracking a reference point at flight height, recording contacts and (at 100 Hz) samples."""

    def __init__(self, world, start_xy, height, cameras=(), extra_bodies=""):
        self.m, _ = build_model(world, start_xy, height, cameras, extra_bodies)
        m = self.m
        self.d = mujoco.MjData(m)
        hover = quadrotor.PARAMS["mass_kg"] * quadrotor.G / 4
        self.d.ctrl[:] = hover
        self.d.act[:] = hover
        mujoco.mj_forward(m, self.d)
        self.ctl = quadrotor.Controller()
        self.rec = Recorder(m, world)
        self.body = m.body("drone").id
        self.height = height
        self.next_sample = 0.0

    def step(self, p_ref, v_ref, a_ref, leg, planned):
        m, d = self.m, self.d
        p, v = d.qpos[:3].copy(), d.qvel[:3].copy()
        R = d.xmat[self.body].reshape(3, 3).copy()
        omega = d.qvel[3:6].copy()
        acc = self.ctl.desired_acc(p, v, np.array([*p_ref, self.height]),
                                   np.array([*v_ref, 0.0]), np.array([*a_ref, 0.0]))
        d.ctrl[:] = self.ctl.rotor_thrusts(R, omega, acc)
        force, torque = quadrotor.drag(v, R @ omega)
        d.xfrc_applied[self.body, :3], d.xfrc_applied[self.body, 3:] = force, torque
        mujoco.mj_step(m, d)
        self.rec.contacts(d, leg)
        if d.time >= self.next_sample:
            self.rec.sample(m, d, leg, planned)
            self.next_sample += SAMPLE_DT

    def settled_at(self, target):
        """Whether the drone is within REACH_RADIUS of `target` (x, y, z) and slow."""
        d = self.d
        return (float(np.linalg.norm(d.qpos[:3] - target)) <= REACH_RADIUS
                and np.linalg.norm(d.qvel[:3]) < SETTLE_SPEED)


def leg_result(drone, world, li, leg, ref, target, reached_at):
    """One leg's entry of the flight's measurements."""
    closest = min((math.dist(s[1:4], target) for s in drone.rec.samples if s[5] == li),
                  default=math.inf)
    return {"to": leg.to, "target": [round(float(x), 3) for x in target],
            "goal_inside": goal_inside(drone.m, drone.d, world, target),
            "reached": reached_at is not None,
            "time": None if reached_at is None else round(reached_at, 3),
            "closest": round(closest, 3),
            "planned_length": round(ref.length, 3),
            "reference_duration": round(ref.duration, 3)}


def fly(world, legs, speed=1.0, height=1.0, accel=1.0, settle=8.0, cameras=(), hook=None,
        hook_dt=1.0):
    """Flies the legs in order; returns the flight's measurements (a dict, see report).
    `hook(m, d)`, when given, is called every `hook_dt` seconds of simulated time (a survey
    renders its cameras there)."""
    drone = Drone(world, legs[0].waypoints[0], height, cameras)
    m, d = drone.m, drone.d
    results = []
    next_hook = 0.0
    for li, leg in enumerate(legs):
        ref = Reference(leg.waypoints, speed, accel, leg.speed_limits, m.opt.timestep)
        t0 = d.time
        target = np.array([*leg.end(), height])
        reached_at = None
        while True:
            tau = d.time - t0
            drone.step(*ref.at(tau), li, leg.waypoints)
            if hook is not None and d.time >= next_hook:
                hook(m, d)
                next_hook += hook_dt
            if tau >= ref.duration:
                if drone.settled_at(target):
                    reached_at = float(d.time)
                    break
                if tau > ref.duration + settle:
                    break
        results.append(leg_result(drone, world, li, leg, ref, target, reached_at))
    return {"legs": results, "recorder": drone.rec, "flight_time": float(d.time), "model": m}
