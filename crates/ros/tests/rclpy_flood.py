"""An rclpy node (Fast DDS) flooding one of coplan's inputs, for the flood tests of issue 32.

It publishes the text of `--message-file` as a std_msgs/String on `--topic` with rclpy's default
QoS (reliable, volatile, depth 10) every `--period` seconds. It waits until the planner has
matched the publisher, prints `flooding` (the test starts its clock then), and goes on until it
is killed or `--duration` seconds have passed; then it prints how many it sent.
ROS_DOMAIN_ID comes from the environment.
"""

import argparse
import sys
import time

import rclpy
from rclpy.node import Node
from std_msgs.msg import String


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--topic", required=True)
    ap.add_argument("--message-file", required=True)
    ap.add_argument("--period", type=float, required=True)
    ap.add_argument("--duration", type=float, default=60.0)
    args = ap.parse_args()
    text = open(args.message_file, encoding="utf-8").read()

    rclpy.init()
    node = Node("flooder", namespace="/rclpy_test")
    pub = node.create_publisher(String, args.topic, 10)
    deadline = time.time() + 30.0
    while pub.get_subscription_count() < 1 and time.time() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
    if pub.get_subscription_count() < 1:
        print("not matched", flush=True)
        return 1
    # A moment more, for the planner to match this publisher too.
    time.sleep(1.0)
    msg = String(data=text)
    print("flooding", flush=True)
    sent = 0
    end = time.time() + args.duration
    while time.time() < end:
        pub.publish(msg)
        sent += 1
        time.sleep(args.period)
    print(f"sent {sent}", flush=True)
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
