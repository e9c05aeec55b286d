"""A Cyclone DDS receiver (Cyclone's Python binding) for the padding test: it reads
std_msgs/String samples on a reliable topic and prints which of the expected ones arrived.

It prints `matched` once a writer is matched (the test starts sending then), then one JSON line
when all `--expect` samples (data "<index>:<filler>") have arrived or at `--timeout`:
{"received": n, "missing": [indices]}. Exit 0 either way: the test judges.
"""

import argparse
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from cyclonedds.core import Policy, Qos  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402

from ros2_types import String  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("--domain", type=int, required=True)
ap.add_argument("--topic", default="rt/coplan/status")
ap.add_argument("--expect", type=int, required=True)
ap.add_argument("--timeout", type=float, default=40.0)
args = ap.parse_args()

dp = DomainParticipant(args.domain)
qos = Qos(Policy.Reliability.Reliable(1_000_000_000), Policy.Durability.Volatile,
          Policy.History.KeepLast(10_000))
reader = DataReader(dp, Topic(dp, args.topic, String), qos=qos)

deadline = time.time() + args.timeout
while time.time() < deadline and not reader.get_matched_publications():
    time.sleep(0.05)
print("matched", flush=True)

seen = set()
while time.time() < deadline and len(seen) < args.expect:
    for s in reader.take(N=1000):
        head = s.data.split(":", 1)[0]
        if head.isdigit():
            seen.add(int(head))
    time.sleep(0.01)
missing = [k for k in range(args.expect) if k not in seen]
print(json.dumps({"received": len(seen), "missing": missing}), flush=True)
