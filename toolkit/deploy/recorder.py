"""The run log: an MCAP file of ROS 2 messages (CDR, `ros2msg` schemas) that Foxglove, PlotJuggler and `ros2 bag`
open without auscult.

Channels: the sensor streams as received (`/joint_states`, the wrench), the commands as sent, and the runtime's own
`/auscult/log/*` streams — filtered force, controller action Δz, setpoint z, measured z, supervisor state and faults —
plus the twin's ground truth in a dry run. Messages are kept in memory during the run (appending costs ~1 µs per
message inside the 2 ms cycle) and written when the run ends, on every shutdown path that lets the process run its
`finally` (a SIGKILLed runtime loses its log; the twin's report still tells what happened).

The schema of a message is its `.msg` text with every nested type's text appended after a line of 80 '=' and
`MSG: pkg/Name`, read from the message packages' `share/<pkg>/msg/` folders that the ROS 2 wheels install.
"""

from __future__ import annotations

import re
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
    """Collects (topic, type, time, message) during a run and writes them as MCAP at the end."""

    def __init__(self) -> None:
        self._entries: list[tuple[str, str, int, Any]] = []

    def add(self, topic: str, type_name: str, time_ns: int, message: Any) -> None:
        """Keep one message: a ROS message object, its CDR bytes, or a float for the std_msgs/Float64 log streams."""
        self._entries.append((topic, type_name, time_ns, message))

    def __len__(self) -> int:
        return len(self._entries)

    def write(self, path: Path) -> int:
        """Write the MCAP file; returns the number of messages written."""
        from mcap.writer import Writer
        from rclpy.serialization import serialize_message
        from std_msgs.msg import Float64

        scalar = Float64()
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("wb") as stream:
            writer = Writer(stream)
            writer.start(profile="ros2", library="auscult")
            schemas: dict[str, int] = {}
            channels: dict[str, int] = {}
            for sequence, (topic, type_name, time_ns, message) in enumerate(self._entries):
                if topic not in channels:
                    if type_name not in schemas:
                        schemas[type_name] = writer.register_schema(name=type_name, encoding="ros2msg",
                                                                    data=ros2msg_schema(type_name))
                    channels[topic] = writer.register_channel(topic=topic, message_encoding="cdr",
                                                              schema_id=schemas[type_name])
                if isinstance(message, float):
                    scalar.data = message
                    message = scalar
                data = message if isinstance(message, bytes) else serialize_message(message)
                writer.add_message(channel_id=channels[topic], log_time=time_ns, publish_time=time_ns, data=data,
                                   sequence=sequence)
            writer.finish()
        return len(self._entries)


def read_topics(path: Path) -> dict[str, int]:
    """Message count per topic of an MCAP file (for checks and the summary)."""
    from mcap.reader import make_reader

    counts: dict[str, int] = {}
    with path.open("rb") as stream:
        for _schema, channel, _message in make_reader(stream).iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
    return counts
