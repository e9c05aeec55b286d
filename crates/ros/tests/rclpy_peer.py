"""A real ROS 2 node (rclpy on Fast DDS) driving coplan's bridge with rclpy's default QoS.

`mission`: the operator of the paper's first mission. It latches the instruction on a
transient-local publisher *before* the planner exists (late discovery), answers each question
from the answer table it is given, and watches status and plan until the mission is complete.
Its task-status publisher uses rclpy's default (volatile) QoS and must be matched by the planner.

`episode`: watches a mode-2 episode (goals and the simulator's status) until it finishes.

Both print one JSON line with what they saw, including the node names seen in the ROS graph, the
source timestamps of the samples and the loggers heard on /rosout. ROS_DOMAIN_ID comes from the
environment.
"""

import argparse
import json
import sys
import time

import rclpy
from nav_msgs.msg import Path
from rcl_interfaces.msg import Log
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile
from std_msgs.msg import Float64MultiArray, String
from rclpy.qos import qos_profile_sensor_data
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from diagnostic_msgs.msg import DiagnosticStatus


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("mode", choices=["mission", "episode"])
    ap.add_argument("--answers", help="JSON file: question text -> answer")
    ap.add_argument("--instruction", default="")
    ap.add_argument("--timeout", type=float, default=90.0)
    args = ap.parse_args()

    rclpy.init()
    node = Node("operator", namespace="/rclpy_test")
    seen = {"events": [], "sim_events": [], "questions": [], "unexpected": [], "legs": [],
            "rosout": set(), "stamps": [], "goals": 0, "odom": [], "clock": [], "belief": [],
            "tasks": []}

    def stamp(info):
        seen["stamps"].append(info["source_timestamp"])

    def on_status(msg, info):
        stamp(info)
        seen["events"].append(json.loads(msg.data))

    def on_sim_status(msg, info):
        stamp(info)
        seen["sim_events"].append(json.loads(msg.data))

    def on_plan(msg, info):
        stamp(info)
        seen["legs"].append([[p.pose.position.x, p.pose.position.y] for p in msg.poses])

    def on_goal(msg, info):
        stamp(info)
        seen["goals"] += 1

    def on_odom(msg):
        s = msg.header.stamp
        seen["odom"].append((s.sec + s.nanosec * 1e-9, msg.child_frame_id, msg.twist.twist.linear.x))

    def on_tasks(msg):
        seen["tasks"].append({kv.key: kv.value for kv in msg.values})

    def on_belief(msg):
        seen["belief"].append((msg.layout.dim[0].label if msg.layout.dim else "", list(msg.data)))

    def on_clock(msg):
        seen["clock"].append(msg.clock.sec + msg.clock.nanosec * 1e-9)

    def on_rosout(msg):
        seen["rosout"].add(msg.name)

    # rclpy's default QoS everywhere: reliable, volatile, depth 10.
    node.create_subscription(String, "/coplan/status", on_status, 10)
    node.create_subscription(Log, "/rosout", on_rosout, 10)
    matched = {}
    start = time.time()

    if args.mode == "mission":
        answers = json.load(open(args.answers))
        latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        instr = node.create_publisher(String, "/coplan/instruction", latched)
        answer = node.create_publisher(String, "/coplan/answer", 10)
        tasks = node.create_publisher(String, "/coplan/task_status", 10)
        instr.publish(String(data=args.instruction))

        pending = []

        def on_question(msg, info):
            stamp(info)
            seen["questions"].append(msg.data)
            if msg.data in answers:
                pending.append(answers[msg.data])
            else:
                seen["unexpected"].append(msg.data)

        node.create_subscription(String, "/coplan/question", on_question, 10)
        node.create_subscription(Path, "/coplan/plan", on_plan, 10)
        print("ready", flush=True)
        done = lambda: any(e.get("event") == "mission_complete" for e in seen["events"])
    else:
        node.create_subscription(String, "/coplan/sim_status", on_sim_status, 10)
        node.create_subscription(PoseStamped, "/coplan/goal", on_goal, 10)
        node.create_subscription(Odometry, "/coplan/odom", on_odom, 10)
        node.create_subscription(Clock, "/clock", on_clock, 10)
        # The typed task status, with rclpy's default QoS (volatile reader of a latched topic).
        node.create_subscription(DiagnosticStatus, "/coplan/tasks", on_tasks, 10)
        # The belief stream with the sensor-data profile, as for any stream (it matches our
        # reliable publisher as well as rclpy's default would).
        node.create_subscription(Float64MultiArray, "/coplan/belief", on_belief,
                                 qos_profile_sensor_data)
        print("ready", flush=True)
        done = lambda: any(e.get("event") == "finished" for e in seen["sim_events"])

    first_match = None
    # The nodes seen in the graph while the run lasts (a node that stops cleanly leaves it,
    # as the simulator does with --exit-when-done).
    nodes = set()
    next_look = 0.0

    # Each watched topic's publishers, every one seen while the run lasts (a missing sample is
    # then either a writer never discovered, or one discovered that delivered nothing). Looked
    # at throughout, not only at the end: the simulator has left the graph by then.
    publishers = {}

    def look():
        nodes.update(f"{ns.rstrip('/')}/{n}" for n, ns in node.get_node_names_and_namespaces())
        for name, _ in node.get_topic_names_and_types():
            if name.startswith("/coplan/") or name == "/clock":
                publishers.setdefault(name, set()).update(
                    f"{i.node_namespace.rstrip('/')}/{i.node_name}:{i.qos_profile.reliability.name}"
                    f",{i.qos_profile.durability.name},{i.qos_profile.depth}"
                    for i in node.get_publishers_info_by_topic(name))

    while not done() and time.time() - start < args.timeout:
        rclpy.spin_once(node, timeout_sec=0.05)
        if time.time() >= next_look:
            look()
            next_look = time.time() + 0.5
        if args.mode == "mission" and pending:
            # The answer topic is volatile: what is published before the planner has matched
            # this publisher is lost. The question is latched, so an operator can wait: until
            # the publisher is matched, and a moment more for the other side to match it too.
            if answer.get_subscription_count() >= 1 and first_match is None:
                first_match = time.time()
            if first_match is not None and time.time() - first_match > 1.5:
                answer.publish(String(data=pending.pop(0)))
    # A little longer, for the graph and /rosout to settle.
    end = time.time() + 1.0
    while time.time() < end:
        rclpy.spin_once(node, timeout_sec=0.05)
    look()
    if args.mode == "mission":
        matched = {"instruction": instr.get_subscription_count(),
                   "answer": answer.get_subscription_count(),
                   "task_status": tasks.get_subscription_count()}
    now_ns = time.time_ns()
    out = {
        "publishers": {k: sorted(v) for k, v in sorted(publishers.items())},
        "done": done(),
        "nodes": sorted(nodes),
        "matched": matched,
        "questions": seen["questions"],
        "unexpected": seen["unexpected"],
        "legs": seen["legs"],
        "events": [e.get("event") for e in seen["events"]],
        "sim_events": [e.get("event") for e in seen["sim_events"]],
        "goals": seen["goals"],
        "rosout": sorted(seen["rosout"]),
        "odom": len(seen["odom"]),
        "odom_frames": sorted({f for _, f, _ in seen["odom"]}),
        "odom_last_stamp": seen["odom"][-1][0] if seen["odom"] else None,
        "odom_max_speed": max((v for _, _, v in seen["odom"]), default=0.0),
        "clock": len(seen["clock"]),
        "tasks": len(seen["tasks"]),
        "tasks_last": seen["tasks"][-1] if seen["tasks"] else None,
        "belief": len(seen["belief"]),
        "belief_labels": sorted({l for l, _ in seen["belief"]}),
        "belief_sums_ok": all(0.0 <= sum(d) <= 1.0 + 1e-9 and all(0.0 <= x <= 1.0 for x in d)
                              for _, d in seen["belief"]),
        "clock_last": seen["clock"][-1] if seen["clock"] else None,
        "stamps": len(seen["stamps"]),
        "stamps_zero": sum(1 for s in seen["stamps"] if s == 0),
        "stamps_recent": sum(1 for s in seen["stamps"] if 0 < now_ns - s < 300e9),
    }
    print(json.dumps(out), flush=True)
    node.destroy_node()
    rclpy.shutdown()
    return 0 if out["done"] else 1


if __name__ == "__main__":
    sys.exit(main())
