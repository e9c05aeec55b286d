"""An rclpy node (Fast DDS) publishing scenes of given sizes to coplan's planner, for the scene
size test of issue 32 (failure 7).

`rclpy_scenes.py SCENE.json SIZE,SIZE,...`: waits until the planner has matched its publisher
(rclpy's default QoS), then for each size publishes the scene JSON padded with spaces to that
many bytes (still valid JSON), prints `sent SIZE`, and waits for a line on standard input (the
test's word that it has seen the planner's answer, or given up on it) before the next size.
ROS_DOMAIN_ID comes from the environment.
"""

import sys
import time

import rclpy
from rclpy.node import Node
from std_msgs.msg import String


def main():
    base = open(sys.argv[1], encoding="utf-8").read()
    sizes = [int(x) for x in sys.argv[2].split(",")]
    rclpy.init()
    node = Node("scenes", namespace="/rclpy_test")
    pub = node.create_publisher(String, "/coplan/scene", 10)
    end = time.time() + 30
    while pub.get_subscription_count() < 1 and time.time() < end:
        rclpy.spin_once(node, timeout_sec=0.05)
    # A moment more, for the planner to match this publisher too.
    time.sleep(1.5)
    for size in sizes:
        pub.publish(String(data=base + " " * max(0, size - len(base))))
        print("sent", size, flush=True)
        # Fast DDS repairs fragments from its own threads; nothing here needs spinning.
        if not sys.stdin.readline():
            break
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
