"""A node that is not the run's, publishing on a topic the run owns: the twin's `foreign_command` and `foreign_wrench`
faults start one in its own process (docs/safety.md §14).

- `command`: a teleop or motion planner left running that keeps sending "stay where you are": the latest measured
  joints, at a teleop's rate, without the run's mark. It never pushes the arm anywhere new, but each of its commands
  replaces the runtime's at the driver, so it drags every motion the runtime commands, the retract included.
- `wrench`: a replayed bag of an idle sensor: zero force and torque in the sensor's frame, at the driver's rate,
  mixed into the real stream.

The twin starts it with the run (its node joins the domain then, publishing nothing) and sends SIGUSR1 at the
fault's time: only then is the publisher created, and it publishes for the fault's duration. At exit it writes when
its publisher was created and how many messages it sent (the detection latency is measured from that time).
"""

from __future__ import annotations

import json
import os
import signal
import time
from pathlib import Path

from auscult.deploy import ros_io

FOREIGN_NODE = "auscult_foreign_publisher"
KINDS = ("command", "wrench")


def run_foreign_publisher(kind: str, topic: str, rate_hz: float, seconds: float, joint_names: list[str],
                          joint_states_topic: str, frame_id: str, report: Path | None) -> int:
    """Wait for SIGUSR1, then publish until `seconds` pass or SIGTERM/SIGINT; returns the messages sent."""
    from geometry_msgs.msg import WrenchStamped
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray

    rclpy = ros_io.require_ros()
    rclpy.init()
    node = rclpy.create_node(f"{FOREIGN_NODE}_{kind}")
    stop, go = [], []
    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, lambda *_: stop.append(True))
    signal.signal(signal.SIGUSR1, lambda *_: go.append(True))
    joints = (ros_io.poll_subscription(node, joint_states_topic, JointState, ros_io.qos()) if kind == "command"
              else None)
    since_unix_s, sent = None, 0
    try:
        parent = os.getppid()
        while not (go or stop):
            if os.getppid() != parent:  # the twin is gone: nothing to inject into
                return 0
            time.sleep(0.005)
        # Read before the endpoint exists: discovery can announce it to the runtime before create_publisher
        # returns (a CI run saw the latch 0.7 ms before a time read after it).
        since_unix_s = time.time()
        if kind == "command":
            joints.take(ros_io.RosClock())  # what arrived while waiting is old
            pub, msg = node.create_publisher(Float64MultiArray, topic, 10), Float64MultiArray()
        else:
            pub, msg = node.create_publisher(WrenchStamped, topic, 10), WrenchStamped()
            msg.header.frame_id = frame_id
        clock = ros_io.RosClock()
        next_tick = clock.now()
        while not stop and clock.now() < seconds:
            next_tick += 1.0 / rate_hz
            ros_io.sleep_until(clock, next_tick)
            if kind == "command":
                taken = joints.take(clock)
                if taken:
                    latest = taken[-1][0]
                    by_name = dict(zip(latest.name, latest.position, strict=True))
                    msg.data = [float(by_name[name]) for name in joint_names]
                if not msg.data:
                    continue
            else:
                ros_io.stamp_now(msg.header.stamp)
            pub.publish(msg)
            sent += 1
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
        if report is not None:
            report.write_text(json.dumps({"node": f"/{FOREIGN_NODE}_{kind}", "topic": topic,
                                          "publishing_since_unix_s": since_unix_s, "messages": sent}) + "\n",
                              encoding="utf-8")
    return sent
