"""The run log: an MCAP file of ROS 2 messages (CDR, `ros2msg` schemas) that Foxglove, PlotJuggler and `ros2 bag`
open without auscult.

Channels: the sensor streams as received (`/joint_states`, the wrench), the commands as sent, and the runtime's own
`/auscult/log/*` streams — filtered force, controller action Δz, setpoint z, measured z, supervisor state and faults —
plus the twin's ground truth in a dry run. Messages are streamed to the file as they come, in uncompressed 128 kB
chunks (~5 µs per message inside the cycle, measured; a chunk is written when full, without per-message indexes), so memory stays flat over a
session of any length; the summary section and the footer that index the file are written when the run ends, on
every shutdown path that lets the process run its `finally`. A SIGKILLed runtime leaves the chunks written so far
without their index (`mcap recover` restores them; the twin's report still tells what happened).

The schema of a message is its `.msg` text with every nested type's text appended after a line of 80 '=' and
`MSG: pkg/Name`, read from the message packages' `share/<pkg>/msg/` folders that the ROS 2 wheels install.
"""

from __future__ import annotations

import re
import struct
import sys
from pathlib import Path
from typing import Any

from auscult.errors import ConfigError

_PRIMITIVES = {"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32", "uint32",
               "int64", "uint64", "string", "wstring"}


def _msg_path(type_name: str) -> Path:
    package, _, name = type_name.split("/")
    for prefix in (sys.prefix, *sys.path):
        for base in (Path(prefix) / "share", Path(prefix).parent.parent.parent / "share"):
            path = base / package / "msg" / f"{name}.msg"
            if path.is_file():
                return path
    raise ConfigError(f"{type_name}: its .msg definition is not installed (needed for the MCAP schema)")


def _dependencies(package: str, text: str) -> list[str]:
    found = []
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        field_type = re.split(r"[\[<]", line.split()[0], maxsplit=1)[0]
        if "=" in line or field_type in _PRIMITIVES:  # constants are primitives too
            continue
        if "/" in field_type:
            pkg, name = field_type.split("/")[0], field_type.split("/")[-1]
        elif field_type == "Header":
            pkg, name = "std_msgs", "Header"
        else:
            pkg, name = package, field_type
        found.append(f"{pkg}/msg/{name}")
    return found


def ros2msg_schema(type_name: str) -> bytes:
    """The `ros2msg` schema text of a message type 'pkg/msg/Name'."""
    root = _msg_path(type_name).read_text(encoding="utf-8")
    parts, seen = [root], {type_name}
    stack = list(reversed(_dependencies(type_name.split("/")[0], root)))
    while stack:
        dep = stack.pop()
        if dep in seen:
            continue
        seen.add(dep)
        text = _msg_path(dep).read_text(encoding="utf-8")
        package, _, name = dep.split("/")
        parts.append("=" * 80 + f"\nMSG: {package}/{name}\n" + text)
        stack.extend(reversed(_dependencies(package, text)))
    return "\n".join(parts).encode("utf-8")


class RunLog:
    """Streams (topic, type, time, message) to an MCAP file from the first message to `close()`."""

    CHUNK_BYTES = 128 * 1024

    def __init__(self, path: Path) -> None:
        from mcap.writer import CompressionType, IndexType, Writer

        self.path = path
        path.parent.mkdir(parents=True, exist_ok=True)
        self._stream = path.open("wb")
        # No per-chunk message indexes: writing them when a chunk closes cost the cycle up to ~5 ms (measured); the
        # chunk index still lets readers seek by time.
        self._writer = Writer(self._stream, chunk_size=self.CHUNK_BYTES, compression=CompressionType.NONE,
                              index_types=IndexType.ALL & ~IndexType.MESSAGE)
        self._writer.start(profile="ros2", library="auscult")
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._count = 0
        self._closed = False

    def add(self, topic: str, type_name: str, time_ns: int, message: Any) -> None:
        """Write one message: a ROS message object, its CDR bytes, or a float for the std_msgs/Float64 log streams."""
        channel = self._channels.get(topic)
        if channel is None:
            channel = self._channel(topic, type_name)
        if isinstance(message, float):
            data = _FLOAT64_CDR_HEADER + _DOUBLE.pack(message)
        elif isinstance(message, bytes):
            data = message
        else:
            from rclpy.serialization import serialize_message

            data = serialize_message(message)
        self._writer.add_message(channel_id=channel, log_time=time_ns, publish_time=time_ns, data=data,
                                 sequence=self._count)
        self._count += 1

    def _channel(self, topic: str, type_name: str) -> int:
        if type_name not in self._schemas:
            self._schemas[type_name] = self._writer.register_schema(name=type_name, encoding="ros2msg",
                                                                    data=ros2msg_schema(type_name))
        self._channels[topic] = self._writer.register_channel(topic=topic, message_encoding="cdr",
                                                              schema_id=self._schemas[type_name])
        return self._channels[topic]

    def __len__(self) -> int:
        return self._count

    def close(self) -> int:
        """Write the index and the footer (once); returns the number of messages written."""
        if not self._closed:
            self._closed = True
            try:
                self._writer.finish()
            finally:
                self._stream.close()
        return self._count


_FLOAT64_CDR_HEADER = b"\x00\x01\x00\x00"
"""CDR little-endian encapsulation; a std_msgs/Float64 is then its 8-byte double (what serialize_message writes)."""
_DOUBLE = struct.Struct("<d")


def read_topics(path: Path) -> dict[str, int]:
    """Message count per topic of an MCAP file (for checks and the summary)."""
    from mcap.reader import make_reader

    counts: dict[str, int] = {}
    with path.open("rb") as stream:
        for _schema, channel, _message in make_reader(stream).iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
    return counts
