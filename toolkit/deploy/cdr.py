"""The 500 Hz sensor streams decoded straight from their CDR bytes.

rclpy turns every sample into a tree of Python message objects. In the runtime's loop on a 2-core machine that cost
~125 µs per geometry_msgs/WrenchStamped (measured; taking the bytes alone, 28 µs) and tens of µs per
sensor_msgs/JointState, every 2 ms cycle, for the handful of fields the runtime reads. So the runtime takes these two
topics serialized and reads the fields with `struct`. Only plain little-endian CDR (the encapsulation Fast DDS and
Cyclone DDS use for these types on x86 and ARM) is read here; any other encapsulation, or bytes that do not parse,
go through rclpy's own deserializer, which the tests compare this module with. The serialized bytes are kept for the
MCAP log, which stores CDR as it is. The driver's I/O states (ur_msgs/IOStates, ~40 nested messages a sample, also
every cycle) are read the same way for the one input the runtime watches, the spring mount's end-of-travel switch.
"""

from __future__ import annotations

import importlib
import struct
from dataclasses import dataclass
from typing import Any

import numpy as np

_CDR_LE = b"\x00\x01"
"""Encapsulation identifier of plain CDR, little-endian (the first 2 of the 4 header bytes)."""
_PAYLOAD_START = 4
"""CDR aligns each primitive to its size, counted from the end of the encapsulation header."""
_HEADER = struct.Struct("<iII")  # stamp.sec, stamp.nanosec, frame_id length (with its NUL)
_WRENCH = struct.Struct("<6d")
_U32 = struct.Struct("<I")


@dataclass(frozen=True)
class WrenchSample:
    """What the runtime reads of a geometry_msgs/WrenchStamped."""

    stamp_ns: int
    frame_id: str
    wrench: np.ndarray
    """(6,) force x, y, z [N] then torque x, y, z [N·m], in frame_id."""
    data: bytes
    """The sample as serialized (CDR)."""


@dataclass(frozen=True)
class JointSample:
    """What the runtime reads of a sensor_msgs/JointState (same field names as the message)."""

    stamp_ns: int
    name: tuple[str, ...]
    position: np.ndarray
    velocity: np.ndarray
    data: bytes


@dataclass(frozen=True)
class DigitalInputs:
    """What the runtime reads of a ur_msgs/IOStates: the level of each digital input, by pin."""

    levels: dict[int, bool]
    data: bytes
    """The sample as serialized (CDR)."""


class _Reader:
    """Sequential little-endian CDR reads with CDR's alignment rule."""

    __slots__ = ("data", "pos")

    def __init__(self, data: bytes):
        self.data, self.pos = data, _PAYLOAD_START

    def align(self, size: int) -> None:
        self.pos += -(self.pos - _PAYLOAD_START) % size

    def header(self) -> tuple[int, str]:
        sec, nanosec, length = _HEADER.unpack_from(self.data, self.pos)
        self.pos += _HEADER.size
        return sec * 1_000_000_000 + nanosec, self._chars(length)

    def u32(self) -> int:
        self.align(4)
        (value,) = _U32.unpack_from(self.data, self.pos)
        self.pos += 4
        return value

    def string(self) -> str:
        return self._chars(self.u32())

    def doubles(self, count: int) -> np.ndarray:
        self.align(8)
        end = self.pos + 8 * count
        if end > len(self.data):
            raise ValueError("truncated CDR sequence")
        values = np.frombuffer(self.data, dtype="<f8", count=count, offset=self.pos).astype(float)
        self.pos = end
        return values

    def _chars(self, length: int) -> str:
        end = self.pos + length
        if length < 1 or end > len(self.data) or self.data[end - 1] != 0:
            raise ValueError("malformed CDR string")
        text = self.data[self.pos:end - 1].decode("utf-8")
        self.pos = end
        return text


def wrench_sample(data: bytes) -> WrenchSample:
    """Decode a serialized geometry_msgs/WrenchStamped."""
    if data[:2] == _CDR_LE:
        try:
            reader = _Reader(data)
            stamp_ns, frame_id = reader.header()
            reader.align(8)
            wrench = np.array(_WRENCH.unpack_from(data, reader.pos))
            return WrenchSample(stamp_ns, frame_id, wrench, data)
        except (struct.error, ValueError, UnicodeDecodeError):
            pass
    msg = _deserialize(data, "geometry_msgs.msg", "WrenchStamped")
    f, t = msg.wrench.force, msg.wrench.torque
    return WrenchSample(_stamp_ns(msg), msg.header.frame_id, np.array([f.x, f.y, f.z, t.x, t.y, t.z]), data)


def digital_inputs(data: bytes) -> DigitalInputs:
    """Decode the digital inputs of a serialized ur_msgs/IOStates (its first field: a sequence of (uint8 pin,
    bool state)); the other fields are not read."""
    if data[:2] == _CDR_LE:
        try:
            reader = _Reader(data)
            count = reader.u32()
            pairs = data[reader.pos:reader.pos + 2 * count]
            if len(pairs) != 2 * count or any(b > 1 for b in pairs[1::2]):
                raise ValueError("malformed CDR sequence of ur_msgs/Digital")
            return DigitalInputs(dict(zip(pairs[0::2], (b == 1 for b in pairs[1::2]), strict=True)), data)
        except (struct.error, ValueError):
            pass
    msg = _deserialize(data, "ur_msgs.msg", "IOStates")
    return DigitalInputs({d.pin: bool(d.state) for d in msg.digital_in_states}, data)


class JointStateDecoder:
    """Decodes serialized sensor_msgs/JointState samples of one topic (effort is checked, not kept).

    A driver sends the same joint names in every sample, and decoding six strings was most of the cost (measured),
    so the names are decoded again only when their bytes, at their offset, differ from the previous sample's.
    """

    def __init__(self) -> None:
        self._names: tuple[int, bytes, tuple[str, ...]] | None = None  # (offset, bytes, decoded)

    def __call__(self, data: bytes) -> JointSample:
        if data[:2] == _CDR_LE:
            try:
                reader = _Reader(data)
                stamp_ns, _frame = reader.header()
                name = self._read_names(reader)
                position = reader.doubles(reader.u32())
                velocity = reader.doubles(reader.u32())
                reader.doubles(reader.u32())  # effort: not used, but the sample must be whole
                return JointSample(stamp_ns, name, position, velocity, data)
            except (struct.error, ValueError, UnicodeDecodeError):
                pass
        msg = _deserialize(data, "sensor_msgs.msg", "JointState")
        return JointSample(_stamp_ns(msg), tuple(msg.name), np.array(msg.position, dtype=float),
                           np.array(msg.velocity, dtype=float), data)

    def _read_names(self, reader: _Reader) -> tuple[str, ...]:
        start = reader.pos
        if self._names is not None:
            offset, block, names = self._names
            end = offset + len(block)
            if offset == start and reader.data[start:end] == block:
                reader.pos = end
                return names
        names = tuple(reader.string() for _ in range(reader.u32()))
        self._names = (start, reader.data[start:reader.pos], names)
        return names


def _deserialize(data: bytes, module: str, name: str) -> Any:
    from rclpy.serialization import deserialize_message  # only on the fallback path

    return deserialize_message(data, getattr(importlib.import_module(module), name))


def _stamp_ns(msg: Any) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
