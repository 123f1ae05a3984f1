"""The runtime's CDR decoding of the 500 Hz sensor streams gives what rclpy's own deserializer gives."""

import numpy as np
import pytest

serialization = pytest.importorskip("rclpy.serialization")
from geometry_msgs.msg import WrenchStamped  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from auscult.deploy.cdr import JointStateDecoder, wrench_sample  # noqa: E402

# Every string length modulo the 4- and 8-byte alignments that follow it.
FRAMES = ["", "a", "tool0", "tool0_", "ft_frame", "flange_controller", "ü-frame"]


@pytest.mark.parametrize("frame_id", FRAMES)
def test_wrench_decodes_like_rclpy(frame_id):
    rng = np.random.default_rng(len(frame_id))
    msg = WrenchStamped()
    msg.header.frame_id = frame_id
    msg.header.stamp.sec, msg.header.stamp.nanosec = 1_765_000_000, 123_456_789
    values = rng.normal(0.0, 10.0, 6)
    (msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z,
     msg.wrench.torque.x, msg.wrench.torque.y, msg.wrench.torque.z) = values
    data = serialization.serialize_message(msg)
    sample = wrench_sample(data)
    assert (sample.stamp_ns, sample.frame_id) == (1_765_000_000_123_456_789, frame_id)
    np.testing.assert_array_equal(sample.wrench, values)
    assert sample.data is data


@pytest.mark.parametrize("frame_id", FRAMES[:4])
@pytest.mark.parametrize("names", [["shoulder_pan_joint", "elbow_joint", "wrist_1_joint", "a", "bb", "ccc"], []])
def test_joint_state_decodes_like_rclpy(frame_id, names):
    rng = np.random.default_rng(len(names))
    msg = JointState()
    msg.header.frame_id = frame_id
    msg.header.stamp.sec, msg.header.stamp.nanosec = 7, 5
    msg.name = names
    msg.position = rng.normal(size=len(names)).tolist()
    msg.velocity = rng.normal(size=len(names)).tolist()
    msg.effort = rng.normal(size=len(names)).tolist()
    sample = JointStateDecoder()(serialization.serialize_message(msg))
    assert (sample.stamp_ns, sample.name) == (7_000_000_005, tuple(names))
    np.testing.assert_array_equal(sample.position, msg.position)
    np.testing.assert_array_equal(sample.velocity, msg.velocity)


def test_an_encapsulation_it_does_not_read_goes_through_rclpy(monkeypatch):
    msg = WrenchStamped()
    msg.header.frame_id = "tool0"
    msg.wrench.force.z = -5.0
    data = serialization.serialize_message(msg)
    assert data[:2] == b"\x00\x01"  # what rclpy (Fast DDS) produces: plain CDR, little-endian
    calls = []
    monkeypatch.setattr("auscult.deploy.cdr._deserialize", lambda raw, *_: calls.append(raw) or msg)
    big_endian = b"\x00\x00" + data[2:]
    assert wrench_sample(big_endian).wrench[2] == -5.0 and calls == [big_endian]
    assert wrench_sample(data).wrench[2] == -5.0 and calls == [big_endian]  # read here, rclpy not asked


def test_truncated_bytes_are_never_read_as_a_sample(monkeypatch):
    msg = JointState()
    msg.name, msg.position, msg.velocity = ["a", "b"], [1.0, 2.0], [3.0, 4.0]
    data = serialization.serialize_message(msg)
    calls = []
    monkeypatch.setattr("auscult.deploy.cdr._deserialize", lambda raw, *_: calls.append(raw) or msg)
    decode = JointStateDecoder()
    for cut in (1, 9, 20, len(data) - 5):
        decode(data[:-cut])
    assert len(calls) == 4  # every truncation was refused by the decoder and left to rclpy


def test_joint_names_are_decoded_again_when_they_change():
    decode, msg = JointStateDecoder(), JointState()
    msg.position, msg.velocity = [1.0, 2.0], [3.0, 4.0]
    for names, frame_id in ((["a", "b"], "x"), (["a", "b"], "x"), (["b", "a"], "x"), (["b", "a"], "xyzw"),
                            (["bb", "a"], "xyzw")):
        msg.name, msg.header.frame_id = names, frame_id
        sample = decode(serialization.serialize_message(msg))
        assert sample.name == tuple(names)
        np.testing.assert_array_equal(sample.velocity, [3.0, 4.0])
