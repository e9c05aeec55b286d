"""A scripted operator over ROS 2 (rclpy): gives ``coplan ros planner`` an instruction and
answers its questions from a table, as a person at a terminal would.

The instruction goes out latched (transient-local), so a planner that starts later still gets
it. Each question on ``/coplan/question`` is answered from the table (question text → answer);
a question the table does not have is answered "I don't know" (the planner then treats what it
asked about as blocked: the robot never acts on what the operator did not say). Answers go out
only once the planner has matched the answer publisher (the topic is volatile: an answer sent
before would be lost). It returns when ``/coplan/status`` says ``mission_complete``, or reports
an error after the session started and before a plan (the dialogue failed), or at the
time-out.
"""

import json
import time


def run(instruction, table, timeout=120.0):
    """Runs the operator; returns {"questions", "answers", "events", "done"}. With `table`
    None the operator is the person at the terminal: each question is printed and the answer
    read from standard input (no time-out then)."""
    import rclpy
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import String

    rclpy.init()
    node = rclpy.create_node("operator", namespace="/coplan_mujoco")
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    status_qos = QoSProfile(depth=16, reliability=ReliabilityPolicy.RELIABLE,
                            durability=DurabilityPolicy.TRANSIENT_LOCAL)
    instr = node.create_publisher(String, "/coplan/instruction", latched)
    answer = node.create_publisher(String, "/coplan/answer", 10)
    seen = {"questions": [], "answers": [], "events": []}
    pending = []

    def on_question(msg):
        seen["questions"].append(msg.data)
        if table is None:
            print(f"robot: {msg.data}", flush=True)
            try:
                pending.append(input("you: "))
            except EOFError:
                pending.append("I don't know.")
        else:
            pending.append(table.get(msg.data, "I don't know."))

    def on_status(msg):
        try:
            seen["events"].append(json.loads(msg.data).get("event"))
        except (ValueError, AttributeError):
            pass

    node.create_subscription(String, "/coplan/question", on_question, latched)
    node.create_subscription(String, "/coplan/status", on_status, status_qos)
    instr.publish(String(data=instruction))
    matched_at = None
    end = time.monotonic() + (timeout if table is not None else 24 * 3600.0)
    def over():
        ev = seen["events"]
        if "mission_complete" in ev:
            return True
        started = ev.index("session") if "session" in ev else None
        return started is not None and "plan" not in ev and "error" in ev[started:]

    try:
        while time.monotonic() < end and not over():
            rclpy.spin_once(node, timeout_sec=0.05)
            if answer.get_subscription_count() >= 1 and matched_at is None:
                matched_at = time.monotonic()
            if pending and matched_at is not None and time.monotonic() - matched_at > 1.5:
                a = pending.pop(0)
                seen["answers"].append(a)
                answer.publish(String(data=a))
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    seen["done"] = "mission_complete" in seen["events"]
    return seen
