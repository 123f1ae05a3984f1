"""The graph watch over real DDS in one process (docs/safety.md §14): endpoints allowed at motion's start are
ignored, a new one is found within the watch's period, and one that leaves is no longer present."""

import os
import time

import pytest

rclpy = pytest.importorskip("rclpy")

from auscult.deploy import ros_io  # noqa: E402
from auscult.deploy.exclusivity import (  # noqa: E402
    DETECTION_BOUND_S, GRAPH_CHECK_PERIOD_S, GraphCheck, GraphWatch, RunMark, publishers)


@pytest.fixture()
def context():
    lease = ros_io.DomainLease()
    saved = {k: os.environ.get(k) for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE")}
    os.environ.update({"ROS_DOMAIN_ID": str(lease.domain_id), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"})
    rclpy.init()
    try:
        yield
    finally:
        rclpy.try_shutdown()
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
        lease.release()


def _until(cond, timeout_s: float) -> float:
    start = time.monotonic()
    while not cond():
        assert time.monotonic() - start < timeout_s, "timed out"
        time.sleep(0.005)
    return time.monotonic() - start


def test_the_watch_finds_a_new_publisher_and_forgets_one_that_left(context):
    from std_msgs.msg import Float64MultiArray

    mark = RunMark.new()
    own = rclpy.create_node(mark.runtime_node)
    own.create_publisher(Float64MultiArray, "/cmd", 10)
    _until(lambda: len(publishers(own, "/cmd")) == 1, 5.0)
    check = GraphCheck(own, mark, "/cmd", ["/wrench"], joined_s=0.0)
    assert check.problems() == []
    watch = GraphWatch(rclpy, f"{mark.runtime_node}_graph", check.topics, check.allowed())
    try:
        time.sleep(3 * GRAPH_CHECK_PERIOD_S)
        assert watch.finding is None and not watch.present  # the run's own publisher is allowed
        other = rclpy.create_node(mark.runtime_node)  # the same name as the runtime's: GIDs tell them apart
        other.create_publisher(Float64MultiArray, "/cmd", 10)
        _until(lambda: watch.finding is not None, DETECTION_BOUND_S)  # the bound stated in advance
        assert watch.finding.source == "graph" and "/cmd" in watch.finding.what
        assert any(e.topic == "/cmd" for e in watch.present.values())
        other.destroy_node()
        _until(lambda: not watch.present, 2.0)  # gone: no longer contests anything
        assert watch.finding is not None  # the first finding stays on record
    finally:
        watch.stop()
        own.destroy_node()


def test_the_mark_is_a_layout_label_the_values_do_not_carry():
    from std_msgs.msg import Float64MultiArray

    mark, other = RunMark.new(), RunMark.new()
    msg = Float64MultiArray(data=[0.1] * 6)
    mark.stamp(msg)
    assert mark.marks(msg) and not other.marks(msg) and not mark.marks(Float64MultiArray(data=[0.1] * 6))
    msg.data = [0.2] * 6  # a new command: the mark stays, the values are untouched
    assert mark.marks(msg) and list(msg.data) == [0.2] * 6
    assert msg.layout.dim[0].size == 6
