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


def _io_states(levels: dict[int, bool]):
    from ur_msgs.msg import Analog, Digital, IOStates

    msg = IOStates()
    msg.digital_in_states = [Digital(pin=pin, state=state) for pin, state in levels.items()]
    msg.digital_out_states = [Digital(pin=i, state=True) for i in range(18)]
    msg.analog_in_states = [Analog(pin=i, domain=Analog.VOLTAGE, state=1.5 * i) for i in range(2)]
    return msg


@pytest.mark.parametrize("count", [0, 1, 3, 18])
def test_digital_inputs_decode_like_rclpy(count):
    from auscult.deploy.cdr import digital_inputs

    rng = np.random.default_rng(count)
    levels = {int(pin): bool(rng.integers(2)) for pin in rng.permutation(18)[:count]}
    msg = _io_states(levels)
    sample = digital_inputs(serialization.serialize_message(msg))
    assert sample.levels == {d.pin: d.state for d in msg.digital_in_states} == levels


def test_malformed_io_states_go_through_rclpy(monkeypatch):
    from auscult.deploy.cdr import digital_inputs

    msg = _io_states({16: True})
    data = serialization.serialize_message(msg)
    calls = []
    monkeypatch.setattr("auscult.deploy.cdr._deserialize", lambda raw, *_: calls.append(raw) or msg)
    bad_bool = data[:9] + b"\x02" + data[10:]  # pin 16's state byte is neither 0 nor 1
    for raw in (data[:8], bad_bool, b"\x00\x00" + data[2:]):
        assert digital_inputs(raw).levels == {16: True}
    assert calls == [data[:8], bad_bool, b"\x00\x00" + data[2:]]


def test_the_built_io_states_have_universal_robots_type_hashes():
    """The project's ur_msgs build (robots/ur5e/ur_msgs) must be the driver's interface on the wire: DDS matches the
    type and ROS 2 Jazzy compares these RIHS01 hashes, taken from Universal Robots' generated ur_msgs."""
    import json
    from pathlib import Path

    import ur_msgs

    share = Path(ur_msgs.__file__).resolve().parents[4] / "share" / "ur_msgs" / "msg"
    hashes = {entry["type_name"]: entry["hash_string"]
              for entry in json.loads((share / "IOStates.json").read_text())["type_hashes"]}
    assert hashes == {
        "ur_msgs/msg/IOStates": "RIHS01_7a62606d52c4b2aaa3fd3c5bc565cfda9c6fe8c2d69bbc7e3eadccde4cfc2a32",
        "ur_msgs/msg/Analog": "RIHS01_cae35bd4fedeab3746fa5ba49fbbdc8d7fa25f84e95526c5403d507a26b2a085",
        "ur_msgs/msg/Digital": "RIHS01_a8355a0e120cf808ea94b00d12acd8c31f4e3b377a8549372e147b2065518d85",
    }
