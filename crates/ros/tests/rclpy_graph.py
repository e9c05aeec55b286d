"""An rclpy node (Fast DDS) watching the ROS graph, for the departure test of issue 32 (6).

It prints `ready`, then `seen` once every node named on the command line (`/coplan/planner`
…) is in `get_node_names_and_namespaces()`, then `gone` once none of them is, polling every
50 ms; it gives up after `--timeout` seconds (printing `timeout`). ROS_DOMAIN_ID comes from the
environment.
"""

import argparse
import sys
import time

import rclpy
from rclpy.node import Node


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("nodes", nargs="+")
    ap.add_argument("--timeout", type=float, default=60.0)
    args = ap.parse_args()
    rclpy.init()
    node = Node("graph_watcher", namespace="/rclpy_test")
    print("ready", flush=True)
    end = time.time() + args.timeout
    want = set(args.nodes)

    def present():
        names = {f"{ns.rstrip('/')}/{n}" for n, ns in node.get_node_names_and_namespaces()}
        return want & names

    for state, done in [("seen", lambda p: p == want), ("gone", lambda p: not p)]:
        while not done(present()):
            if time.time() > end:
                print("timeout", sorted(present()), flush=True)
                return 1
            rclpy.spin_once(node, timeout_sec=0.05)
        print(state, flush=True)
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
