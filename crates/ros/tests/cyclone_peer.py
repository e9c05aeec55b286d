"""A non-Rust ROS 2 peer on Cyclone DDS: plays the robot and the operator to `coplan ros
planner --scene ...`, with ROS 2 topic and type names (rt/..., pkg::msg::dds_::Type_).

It publishes the robot's geometry_msgs/PoseStamped at a point of its choosing, sends "Go to the
person", answers every question "No.", and waits for the first nav_msgs/Path leg. It prints one
JSON line: the pose it sent, the first pose of the path (equal when the planner received our
pose and planned from it), the number of poses and the frame. Exit 1 on time-out.
"""

import argparse
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from cyclonedds.core import Policy, Qos  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402

from ros2_types import Header, Path, Point, Pose, PoseStamped, Quaternion, String, Time  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("--domain", type=int, required=True)
ap.add_argument("--timeout", type=float, default=60.0)
args = ap.parse_args()

dp = DomainParticipant(args.domain)
latched = Qos(Policy.Reliability.Reliable(1_000_000_000), Policy.Durability.TransientLocal,
              Policy.History.KeepLast(32))
volatile = Qos(Policy.Reliability.Reliable(1_000_000_000), Policy.Durability.Volatile,
               Policy.History.KeepLast(10))
best_effort = Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(1))

plan = DataReader(dp, Topic(dp, "rt/coplan/plan", Path), qos=latched)
questions = DataReader(dp, Topic(dp, "rt/coplan/question", String), qos=latched)
status = DataReader(dp, Topic(dp, "rt/coplan/status", String), qos=latched)
robot = DataWriter(dp, Topic(dp, "rt/coplan/robot_pose", PoseStamped), qos=best_effort)
instruction = DataWriter(dp, Topic(dp, "rt/coplan/instruction", String), qos=volatile)
answer = DataWriter(dp, Topic(dp, "rt/coplan/answer", String), qos=volatile)

SENT = (3.5, -2.0)


def pose():
    now = time.time()
    return PoseStamped(
        header=Header(stamp=Time(sec=int(now), nanosec=int((now % 1) * 1e9)), frame_id="map"),
        pose=Pose(position=Point(x=SENT[0], y=SENT[1], z=1.0), orientation=Quaternion(w=1.0)),
    )


def matched(writer):
    try:
        return len(writer.get_matched_subscriptions()) > 0
    except Exception:  # older bindings: fall back on time
        return True


start = time.time()
events = []
ready_since = None
last_instruction = 0.0
while True:
    if time.time() - start > args.timeout:
        print(json.dumps({"error": "timed out", "events": events}))
        sys.exit(1)
    robot.write(pose())
    for s in status.take(N=64):
        events.append(json.loads(s.data))
    session = [e for e in events if e.get("event") == "session"]
    if not session:
        if matched(robot) and matched(instruction):
            ready_since = ready_since or time.time()
        # Poses first (so the planner plans from ours), then the instruction, repeated
        # until a session starts (the topic is volatile).
        if ready_since and time.time() - ready_since > 1.0 and time.time() - last_instruction > 1.0:
            instruction.write(String(data="Go to the person"))
            last_instruction = time.time()
    for q in questions.take(N=16):
        answer.write(String(data="No."))
    legs = plan.take(N=32)
    if legs:
        p = legs[0]
        first = p.poses[0].pose.position
        print(json.dumps({
            "sent_pose": list(SENT),
            "first_pose": [first.x, first.y],
            "poses": len(p.poses),
            "frame_id": p.header.frame_id,
            "type_ok": type(p).__name__ == "Path",
            "session": session[0] if session else None,
        }))
        sys.exit(0)
    time.sleep(0.05)
