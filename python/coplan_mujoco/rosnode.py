"""The MuJoCo world as a ROS 2 node, in place of ``coplan ros sim`` for mode 1.

The node ``/coplan/sim`` (rclpy) holds the scene's world (``world.py``, collision from the truth
file) and the quadrotor under its cascaded controller (``flight.Drone``), stepped at 500 Hz and
paced to the wall clock. On the same topics and QoS as ``coplan ros sim`` (docs/ros2.md):

- it takes ``/coplan/path`` (``nav_msgs/Path``; the leg to fly, flown from where the drone is
  along its poses at the cruise speed, braking to rest at its end) and ``/coplan/goal``
  (``geometry_msgs/PoseStamped``; flown straight to, unless it is the end of the path being
  flown); both are read reliable and transient-local, as the planner latches them;
- it publishes ``/coplan/robot_pose`` (``PoseStamped``, 100 Hz, reliable, volatile, frame
  ``map``, heading along the velocity), ``/coplan/odom`` (``nav_msgs/Odometry``) and
  ``/coplan/sim_status`` (``std_msgs/String``, JSON events, reliable, transient-local, depth
  16): ``{"event": "contact", "object", "t"}`` for each touch of a geom,
  ``{"event": "leg_flown", "end", "reached", "t"}`` when a path's reference has ended, and
  ``{"event": "finished", ...}`` with the flight report's summary when the node stops.

``/clock`` carries the simulated time from 0 (``rosgraph_msgs/Clock``); every stamp is the wall
clock. ``/tf`` (``map`` -> ``base_link``, and ``map`` -> ``human`` in mode 2) goes out through
Cyclone DDS (``tf.py``: no ``tf2_msgs`` wheel exists for rclpy), at 100 Hz. Mode 2's human (a mocap body) is not here yet.

    python -m coplan_mujoco rosnode --scene S.json --truth T.json [--report R.json]
        [--exit-when-done] [--duration SECONDS]

``--exit-when-done`` stops once the planner's ``/coplan/status`` says ``mission_complete``
and the drone has settled; the report (``report.build``'s, over the legs flown) is written on
exit.
"""

import json
import math
import os
import secrets
import sys
import time

import numpy as np

from .flight import REACH_RADIUS, Drone, leg_result, rect_distance
from . import episode
from .path import Leg, Reference

RATE_HZ = 100.0
STAND_OFF_SLACK = 0.25  # m: see Flight._named
RETARGET = 0.5  # m: a new goal nearer than this to the one flown to re-aims, no new leg


class Carrot:
    """The reference for a goal that may move (mode 2's goal stream, 100 Hz): a point that
    moves toward the goal at most at the cruise speed, and at most √(2·a·d) at distance d so
    it comes to rest on it, its velocity changing by at most `accel`; a new goal nearby
    re-aims it without stopping. The same interface as ``path.Reference`` (``at(tau)``)."""

    def __init__(self, start, goal, speed, accel, v0=(0.0, 0.0)):
        self.p, self.v = np.array(start, float), np.array(v0, float)
        self.goal = np.array(goal, float)
        self.speed, self.accel = speed, accel
        self.tau = 0.0
        self.length = float(np.linalg.norm(self.goal - self.p))

    @property
    def duration(self):
        return self.tau

    def retarget(self, goal):
        self.goal = np.array(goal, float)

    def at(self, tau):
        dt, self.tau = tau - self.tau, max(tau, self.tau)
        a = np.zeros(2)
        if dt > 0:
            d = self.goal - self.p
            n = float(np.linalg.norm(d))
            want = d / n * min(self.speed, math.sqrt(2 * self.accel * n)) if n > 1e-6 else 0 * d
            dv = want - self.v
            lim = self.accel * dt
            if np.linalg.norm(dv) > lim:
                dv *= lim / np.linalg.norm(dv)
            a = dv / dt
            self.v = self.v + dv
            self.p = self.p + self.v * dt
        return tuple(self.p), tuple(self.v), tuple(a)

    def arrived(self):
        return np.linalg.norm(self.goal - self.p) < 0.01 and np.linalg.norm(self.v) < 0.05


class Flight:
    """The drone and the legs it was told to fly (ROS-free, so the tests can step it)."""

    def __init__(self, world, speed, height, accel, human=None):
        self.world, self.speed, self.height, self.accel = world, speed, height, accel
        self.human = human  # mode 2: (episode.Replay, episode.Tasks)
        extra = "" if human is None else episode.human_xml(human[0].at(0.0))
        self.drone = Drone(world, world.start, height, extra_bodies=extra)
        m = self.drone.m
        self.mocap = None if human is None else int(m.body_mocapid[m.body("human_body").id])
        self.human_clearance = math.inf
        self.all_done_said = False
        self.legs, self.results, self.events = [], [], []
        self.ref = None
        self.t0 = 0.0
        self.hold = tuple(world.start)  # where the drone hovers between legs

    def now(self):
        return float(self.drone.d.time)

    def position(self):
        return self.drone.d.qpos[:3].copy(), self.drone.d.qvel[:3].copy()

    def fly(self, points, what):
        """Starts a leg along `points` (x, y) from where the drone is. A path that arrives
        after its own goal (the planner latches both; DDS may deliver them in either order)
        replaces the goal's straight leg."""
        if (self.ref is not None and isinstance(self.ref, Carrot) and points
                and math.dist(self.legs[-1].end(), points[-1]) < 0.05):
            self.legs.pop()
            self.ref = None
        self._close_leg()
        here = tuple(float(v) for v in self.drone.d.qpos[:2])
        pts = [here] + [p for p in points if math.dist(p, here) > 1e-6]
        if len(pts) < 2:
            return
        self.legs.append(Leg(pts, self._named(pts[-1], what), None))
        self.ref = Reference(pts, self.speed, self.accel, None, self.drone.m.opt.timestep)
        self.t0 = self.now()

    def heading_to(self, goal):
        """A goal: flown straight to (``Carrot``), unless the path being flown ends there; a
        goal within ``RETARGET`` of the one being flown to moves it without a new leg."""
        if self.ref is not None and math.dist(self.legs[-1].end(), goal) < 0.05:
            return
        goal = (float(goal[0]), float(goal[1]))
        if isinstance(self.ref, Carrot) and math.dist(self.legs[-1].end(), goal) < RETARGET:
            self.ref.retarget(goal)
            self.legs[-1].waypoints[-1] = goal
            return
        if isinstance(self.ref, Carrot):
            start, v0 = tuple(self.ref.p), tuple(self.ref.v)
        else:
            start, v0 = self.hold, (0.0, 0.0)
        self._close_leg()
        self.legs.append(Leg([start, goal], self._named(goal, "goal"), None))
        self.ref = Carrot(start, goal, self.speed, self.accel, v0)
        self.t0 = self.now()

    def _named(self, end, what):
        """The report names a leg by the object its end is over (a box, a lying person), else
        by the object nearest its end within the stand-off distance of a tall one (robot
        radius + safety margin, docs/scene-format.md, and ``STAND_OFF_SLACK``), so clearance to
        the leg's own target is not counted against it; else by `what`."""
        dist = [(rect_distance(end, t.min, t.max), t.id) for t in self.world.things]
        near = [d for d in dist if d[0] <= self.world.radius + self.world.margin
                + STAND_OFF_SLACK]
        return min(near)[1] if near else what

    def human_at(self):
        return self.human[0].at(self.now())

    def step(self):
        """One physics step; its events (contacts, a leg flown) go to ``self.events``."""
        before = len(self.drone.rec.events)
        if self.human is not None:
            hx, hy = self.human_at()
            self.drone.d.mocap_pos[self.mocap][:2] = (hx, hy)
        li = len(self.legs) - 1
        if self.ref is None:
            self.drone.step(self.hold, (0.0, 0.0), (0.0, 0.0), max(li, 0), [self.hold])
        else:
            tau = self.now() - self.t0
            self.drone.step(*self.ref.at(tau), li, self.legs[-1].waypoints)
            ended = self.ref.arrived() if isinstance(self.ref, Carrot) else \
                tau >= self.ref.duration
            if ended and self.drone.settled_at(self._target()):
                self.events.append({"event": "leg_flown", "end": list(self.legs[-1].end()),
                                    "reached": True, "t": round(self.now(), 3)})
                self._close_leg(reached=True)
        for e in self.drone.rec.events[before:]:
            self.events.append({"event": "contact", "object": e["object"], "t": e["time"]})

    def tick(self, dt):
        """Mode 2, every publishing tick: the dwell clocks and the least distance from the
        drone's centre to the human's capsule (planar: the flight height is within its
        height)."""
        if self.human is None:
            return
        p, _ = self.position()
        h = self.human_at()
        self.human_clearance = min(self.human_clearance,
                                   math.dist((p[0], p[1]), h) - episode.HUMAN_RADIUS)
        for c in self.human[1].step(self.now(), dt, (float(p[0]), float(p[1])), h):
            self.events.append({"event": "completed", **c})
        if self.human[1].all_done() and not self.all_done_said:
            self.all_done_said = True
            self.events.append({"event": "all_done", "t": round(self.now(), 3)})

    def _target(self):
        return np.array([*self.legs[-1].end(), self.height])

    def _close_leg(self, reached=False):
        if self.ref is None:
            return
        li = len(self.legs) - 1
        # A leg cut by the next one counts as reached when the drone was within the reach
        # radius of its end then (the planner moves on at its own arrive radius, 0.25 m).
        p, _ = self.position()
        near = math.dist((float(p[0]), float(p[1])), self.legs[li].end()) <= REACH_RADIUS
        at = self.now() if reached or near else None
        self.results.append(leg_result(self.drone, self.world, li, self.legs[li], self.ref,
                                       self._target(), at))
        # Between legs: hover where the reference stopped (its end, or where a new leg cut it).
        p, _, _ = self.ref.at(self.now() - self.t0)
        self.hold = (float(p[0]), float(p[1]))
        self.ref = None

    def settled(self):
        """Slow, and flying no path (a goal stream may go on re-aiming a hovering drone)."""
        return (not isinstance(self.ref, Reference)
                and np.linalg.norm(self.drone.d.qvel[:3]) < 0.3)

    def measurements(self):
        """What `report.build` takes, over the legs flown so far."""
        self._close_leg()
        return {"legs": self.results, "recorder": self.drone.rec, "flight_time": self.now(),
                "model": self.drone.m}


def _quat_z(yaw):
    return 0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)


class _Outlets:
    """The node's publishers (docs/ros2.md's topics and QoS), and what goes out each tick."""

    def __init__(self, node, mode2):
        from geometry_msgs.msg import PoseStamped
        from nav_msgs.msg import Odometry
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from rosgraph_msgs.msg import Clock
        from std_msgs.msg import String

        self.node, self.PoseStamped, self.Odometry = node, PoseStamped, Odometry
        self.Clock, self.String = Clock, String
        rel = ReliabilityPolicy.RELIABLE
        self.latched = QoSProfile(depth=1, reliability=rel,
                                  durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.events_qos = QoSProfile(depth=16, reliability=rel,
                                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
        stream = QoSProfile(depth=1, reliability=rel, durability=DurabilityPolicy.VOLATILE)
        pub = node.create_publisher
        self.pose = pub(PoseStamped, "/coplan/robot_pose", stream)
        self.odom = pub(Odometry, "/coplan/odom", QoSProfile(depth=10))
        self.status = pub(String, "/coplan/sim_status", self.events_qos)
        self.clock = pub(Clock, "/clock", stream)
        self.tf = _tf_writer()
        if mode2:
            self.human = pub(PoseStamped, "/coplan/human_pose", stream)
            self.tasks = pub(String, "/coplan/task_status", self.latched)
            self.epoch = secrets.token_hex(8)
            self.last_tasks = {"t": -math.inf, "n": -1, "seq": 0}

    def tick(self, fl):
        """The robot's pose, odometry and transforms, mode 2's human and task status, the
        clock, and the events of the tick."""
        pose = self._robot(fl)
        if fl.human is not None:
            self._human(fl)
        clock = self.Clock()
        clock.clock.sec, clock.clock.nanosec = int(fl.now()), int((fl.now() % 1.0) * 1e9)
        self.clock.publish(clock)
        self._tf(fl, pose)
        for e in fl.events:
            self.say(e)
        fl.events.clear()

    def say(self, event):
        self.status.publish(self.String(data=json.dumps(event)))

    def _pose(self, x, y, z, q):
        msg = self.PoseStamped()
        msg.header.frame_id = "map"
        msg.header.stamp = self.node.get_clock().now().to_msg()
        msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = x, y, z
        o = msg.pose.orientation
        o.x, o.y, o.z, o.w = q
        return msg

    def _robot(self, fl):
        p, v = fl.position()
        yaw = math.atan2(v[1], v[0]) if math.hypot(v[0], v[1]) > 0.05 else 0.0
        msg = self._pose(*map(float, p), _quat_z(yaw))
        self.pose.publish(msg)
        od = self.Odometry()
        od.header = msg.header
        od.child_frame_id = "base_link"
        od.pose.pose = msg.pose
        od.twist.twist.linear.x = float(math.hypot(v[0], v[1]))
        self.odom.publish(od)
        return msg

    def _human(self, fl):
        """Mode 2: the human's pose every tick; the task status on a change and every second."""
        hx, hy = fl.human_at()
        self.human.publish(self._pose(float(hx), float(hy), 0.0, (0.0, 0.0, 0.0, 1.0)))
        tasks, last = fl.human[1], self.last_tasks
        n = sum(tasks.done)
        if n != last["n"] or fl.now() - last["t"] >= 1.0:
            last.update(n=n, t=fl.now(), seq=last["seq"] + 1)
            done = [i for i, d in zip(tasks.ids, tasks.done) if d]
            self.tasks.publish(self.String(data=json.dumps(
                {"t": round(fl.now(), 3), "completed": done, "epoch": self.epoch,
                 "seq": last["seq"]})))

    def _tf(self, fl, pose):
        """``map`` -> ``base_link`` (the drone) and, in mode 2, ``map`` -> ``human``."""
        if self.tf is None:
            return
        p, o = pose.pose.position, pose.pose.orientation
        frames = [("base_link", (p.x, p.y, p.z), (o.x, o.y, o.z, o.w))]
        if fl.human is not None:
            hx, hy = fl.human_at()
            frames.append(("human", (float(hx), float(hy), 0.0), (0.0, 0.0, 0.0, 1.0)))
        self.tf.send((pose.header.stamp.sec, pose.header.stamp.nanosec), "map", frames)


def _tf_writer():
    """The ``/tf`` writer (``tf.py``), or None, said once, without Cyclone DDS's binding."""
    try:
        from .tf import TfWriter

        return TfWriter(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    except ImportError as e:
        print(f"coplan_mujoco rosnode: no /tf ({e}; pip install cyclonedds)", file=sys.stderr)
        return None


def run(world, speed=1.0, height=1.0, accel=1.0, duration=None, exit_when_done=False,
        human=None):
    """Runs the node until interrupted, `duration` seconds, or the mission's end (mode 1) or
    the last task's completion (mode 2, `human` given); returns the Flight."""
    import rclpy
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path
    from std_msgs.msg import String

    rclpy.init()
    node = rclpy.create_node("sim", namespace="/coplan")
    fl = Flight(world, speed, height, accel, human)
    out = _Outlets(node, human is not None)
    state = {"done_at": None}

    def on_path(msg):
        pts = [(p.pose.position.x, p.pose.position.y) for p in msg.poses]
        if pts and all(math.isfinite(c) for p in pts for c in p):
            fl.fly(pts, "path")

    def on_goal(msg):
        g = (msg.pose.position.x, msg.pose.position.y)
        if all(math.isfinite(c) for c in g):
            fl.heading_to(g)

    def on_status(msg):
        try:
            if json.loads(msg.data).get("event") == "mission_complete":
                state["done_at"] = state["done_at"] or time.monotonic()
        except (ValueError, AttributeError):
            pass

    node.create_subscription(Path, "/coplan/path", on_path, out.latched)
    node.create_subscription(PoseStamped, "/coplan/goal", on_goal, out.latched)
    node.create_subscription(String, "/coplan/status", on_status, out.events_qos)
    dt = float(fl.drone.m.opt.timestep)
    steps = max(1, round(1.0 / (RATE_HZ * dt)))
    start = time.monotonic()
    try:
        while rclpy.ok():
            tick = start + fl.now() + steps * dt
            for _ in range(steps):
                fl.step()
            fl.tick(steps * dt)
            out.tick(fl)
            rclpy.spin_once(node, timeout_sec=0.0)
            while (left := tick - time.monotonic()) > 0:  # paced to the wall clock
                rclpy.spin_once(node, timeout_sec=left)
            if duration is not None and fl.now() >= duration:
                break
            if human is not None and human[1].all_done() and state["done_at"] is None:
                state["done_at"] = time.monotonic()
            if exit_when_done and state["done_at"] and fl.settled() and \
                    time.monotonic() - state["done_at"] > 1.0:
                break
    except KeyboardInterrupt:
        pass
    finally:
        out.say({"event": "finished", "t": round(fl.now(), 3),
                 "contacts": len(fl.drone.rec.events)})
        time.sleep(0.5)  # let the last events reach latched subscribers
        node.destroy_node()
        rclpy.try_shutdown()
    return fl
