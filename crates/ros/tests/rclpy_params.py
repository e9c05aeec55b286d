"""A ROS 2 user's `ros2 param` against our nodes, from rclpy (Fast DDS): for each node named
on the command line, list, get, get_types, describe and set its parameters through rclpy's
AsyncParameterClient, the client `ros2 param` is built on, and watch /parameter_events and
/coplan/status. Prints `ready` once its subscriptions exist, then one JSON report."""

import json
import sys
import time

import rclpy
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import DurabilityPolicy, QoSProfile
from rcl_interfaces.msg import ParameterEvent, ParameterType
from std_msgs.msg import String


def call(node, future, timeout=5.0):
    rclpy.spin_until_future_complete(node, future, timeout_sec=timeout)
    if not future.done():
        raise TimeoutError("no reply")
    return future.result()


def value(v):
    """A ParameterValue as plain JSON: [type, value]."""
    return [v.type, {
        ParameterType.PARAMETER_NOT_SET: None,
        ParameterType.PARAMETER_BOOL: v.bool_value,
        ParameterType.PARAMETER_INTEGER: v.integer_value,
        ParameterType.PARAMETER_DOUBLE: v.double_value,
        ParameterType.PARAMETER_STRING: v.string_value,
    }.get(v.type)]


def probe(node, target, live, live_value, ready_timeout):
    client = AsyncParameterClient(node, target)
    t0 = time.monotonic()
    if not client.wait_for_services(timeout_sec=ready_timeout):
        return {"error": "services not found"}
    out = {"discovery_s": round(time.monotonic() - t0, 2)}
    # The services are "available" once *our* endpoints have matched theirs; their reply
    # writer may not have matched our reader yet, and a volatile reply sent then is lost. So
    # the first request (a list, which changes nothing) is made again if unanswered, as
    # `ros2 param list` run twice would; once it is answered both directions are matched.
    for attempt in range(3):
        try:
            names = call(node, client.list_parameters(), timeout=3.0).result.names
            break
        except TimeoutError:
            if attempt == 2:
                raise
    out["list_attempts"] = attempt + 1
    out["list"] = list(names)
    # `ros2 param dump`: every parameter in one request (a reply of several kB), and a
    # describe of every one.
    for key, request in (("dump", client.get_parameters), ("describe_all", client.describe_parameters)):
        try:
            reply = call(node, request(list(names)), timeout=2.0)
            out[key] = len(reply.values if key == "dump" else reply.descriptors)
        except TimeoutError as e:
            out[key] = str(e)
    got = call(node, client.get_parameters(["frame", live, "no_such"])).values
    out["get"] = [value(v) for v in got]
    out["types"] = list(call(node, client.get_parameter_types(["frame", live])).types)
    d = call(node, client.describe_parameters(["frame", live])).descriptors
    out["describe"] = [{"name": x.name, "type": x.type, "read_only": x.read_only,
                        "description": x.description} for x in d]
    sets = [Parameter(live, value=live_value), Parameter("frame", value="odom"),
            Parameter(live, value=-1.0)]
    out["set"] = []
    for p in sets:
        r = call(node, client.set_parameters([p])).results[0]
        out["set"].append({"name": p.name, "successful": r.successful, "reason": r.reason})
    after = call(node, client.get_parameters([live, "frame"])).values
    out["after"] = [value(v) for v in after]
    r = call(node, client.set_parameters_atomically(
        [Parameter(live, value=live_value), Parameter("frame", value="odom")])).result
    out["atomic"] = {"successful": r.successful, "reason": r.reason}
    return out


def main():
    args = sys.argv[1:]
    ready_timeout = float(args.pop(0))
    targets = [a.split("=") for a in args]  # node=live_parameter=value
    rclpy.init()
    node = rclpy.create_node("coplan_param_probe")
    events, status = [], []
    node.create_subscription(ParameterEvent, "/parameter_events", events.append, 1000)
    latched = QoSProfile(depth=16, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    node.create_subscription(String, "/coplan/status", lambda m: status.append(m.data), latched)
    print("ready", flush=True)
    report = {}
    for target, live, v in targets:
        report[target] = probe(node, target, live, float(v), ready_timeout)
    end = time.monotonic() + 1.0
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.05)
    report["events"] = [{
        "node": e.node,
        "new": len(e.new_parameters),
        "changed": {p.name: value(p.value) for p in e.changed_parameters},
    } for e in events]
    report["status"] = [json.loads(s) for s in status
                        if json.loads(s).get("event") == "parameters"]
    node.destroy_node()
    rclpy.shutdown()
    print(json.dumps(report), flush=True)


if __name__ == "__main__":
    main()
