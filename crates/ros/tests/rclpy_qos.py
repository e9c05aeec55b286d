"""rclpy subscribers (Fast DDS) of coplan's output topics with the three QoS a ROS user reaches
for, to check the QoS table of docs/ros2.md (issue 32, part 3).

`match TOPIC=PKG/msg/TYPE ...`: for each topic three subscriptions: rclpy's default (reliable,
volatile, depth 10), `qos_profile_sensor_data` (best effort, volatile, depth 5) and a latched one
(reliable, transient-local, depth 10). It prints `ready` once they exist, and after
`--duration` seconds more one JSON line:
{topic: {profile: {"matched": publishers matched, "incompatible": QoS incompatibilities,
"received": samples}}}. It prints it sooner once every subscription has matched a publisher
or been told its QoS is incompatible (each then has its answer: neither changes after).

`late TOPIC=PKG/msg/TYPE --depth N`: one latched subscription (reliable, transient-local,
depth N), made when the script starts (the test starts it late); prints {"received": n} after
`--duration` seconds, or 1.5 s after the N-th sample (time enough for any sample over the
depth to arrive too).

ROS_DOMAIN_ID comes from the environment.
"""

import argparse
import importlib
import json
import sys
import time

import rclpy
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, qos_profile_sensor_data


def msg_type(name):
    pkg, _, typ = name.split("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), typ)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("mode", choices=["match", "late"])
    ap.add_argument("topics", nargs="+")
    ap.add_argument("--duration", type=float, default=8.0)
    ap.add_argument("--depth", type=int, default=10)
    args = ap.parse_args()
    rclpy.init()
    node = Node("qos_probe", namespace="/rclpy_test")
    profiles = {
        "default": QoSProfile(depth=10),
        "sensor_data": qos_profile_sensor_data,
        "transient_local": QoSProfile(depth=args.depth, durability=DurabilityPolicy.TRANSIENT_LOCAL),
    }
    if args.mode == "late":
        profiles = {"transient_local": profiles["transient_local"]}
    seen = {}
    subs = []
    for spec in args.topics:
        topic, typ = spec.split("=")
        seen[topic] = {}
        for pname, qos in profiles.items():
            rec = {"matched": 0, "incompatible": 0, "received": 0}
            seen[topic][pname] = rec

            def on_matched(info, rec=rec):
                rec["matched"] = max(rec["matched"], info.current_count)

            def on_incompatible(info, rec=rec):
                rec["incompatible"] += 1

            def on_msg(msg, rec=rec):
                rec["received"] += 1

            cbs = SubscriptionEventCallbacks(matched=on_matched, incompatible_qos=on_incompatible)
            subs.append(node.create_subscription(msg_type(typ), topic, on_msg, qos,
                                                 event_callbacks=cbs))
    print("ready", flush=True)
    recs = [rec for per_topic in seen.values() for rec in per_topic.values()]
    end = time.time() + args.duration
    while time.time() < end:
        rclpy.spin_once(node, timeout_sec=0.05)
        if args.mode == "match" and all(r["matched"] or r["incompatible"] for r in recs):
            break
        if args.mode == "late" and recs[0]["received"] >= args.depth:
            end = min(end, time.time() + 1.5)
    if args.mode == "late":
        print(json.dumps({"received": next(iter(seen.values()))["transient_local"]["received"]}))
    else:
        print(json.dumps(seen), flush=True)
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
