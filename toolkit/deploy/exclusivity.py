"""Who else is at the controls (docs/safety.md §14): the run's mark, the check before motion and the watch during it.

The UR driver's forward position controller takes joint commands from any publisher on the domain and uses only
their `data` (its `layout` is ignored: ros2_controllers' forward_command_controller copies `data` after a size check),
and the supervisor trusts whatever publishes the joint states and the wrench. So:

- every run has a **mark**: a random nonce in its node names and in the `layout` label of each command it (or its
  watchdog) sends; a command on the topic without it is someone else's (the watchdog, which subscribes to the topic,
  reports them) and the watchdog plans a retract only from marked commands;
- **before motion**, once DDS discovery has settled, no publisher of the command topic but this run's two nodes, and
  one publisher (the driver's) of each topic the supervisor trusts;
- **during the run**, a thread of its own lists the same topics' publishers (one topic per step, so one graph query of
  ~0.1 ms at a time, in the control loop's sleep) against the endpoints allowed when motion began; a new endpoint is a
  `FOREIGN_PUBLISHER` fault, found within `DETECTION_BOUND_S` of its creation.

rclpy gives no publisher id per message, and a node name can be duplicated, so the watch compares endpoint GIDs and
the mark is what tells this run's messages apart; neither is a permission (SROS2 access control is, see the rules).
"""

from __future__ import annotations

import secrets
import threading
import time
from dataclasses import dataclass
from typing import Any

from auscult.deploy import ros_io

MARK_PREFIX = "auscult_run_"
DISCOVERY_SETTLE_S = 2.0
"""Time in the domain before the check before motion: Fast DDS's initial participant announcements (5 × 100 ms by
default) with a loaded host's margin (at 1 s, one dry run in 20 here missed a node already publishing; at 2 s none
of 22, 6 of them beside two busy loops). It is also the discovery allowance of the watch's stated bound."""
GRAPH_STABLE_S = 0.5
"""The publishers seen must not have changed for this long before the check before motion."""
GRAPH_CHECK_PERIOD_S = 0.1
"""Every watched topic's publishers are listed once per this period during the run."""
DETECTION_BOUND_S = GRAPH_CHECK_PERIOD_S + DISCOVERY_SETTLE_S
"""Stated in advance: a publisher created on a watched topic while the arm moves is a fault within this time (the
watch's period plus the discovery allowance). Unmarked commands the watchdog sees are reported within its poll."""


@dataclass(frozen=True)
class RunMark:
    """One run's identity on the domain: its nodes' names and the label its commands carry."""

    nonce: str

    @classmethod
    def new(cls) -> RunMark:
        return cls(secrets.token_hex(4))

    @property
    def label(self) -> str:
        return MARK_PREFIX + self.nonce

    @property
    def runtime_node(self) -> str:
        return f"{ros_io.RUNTIME_NODE}_{self.nonce}"

    @property
    def watchdog_node(self) -> str:
        return f"{ros_io.WATCHDOG_NODE}_{self.nonce}"

    def stamp(self, msg: Any) -> None:
        """Put the mark in a Float64MultiArray's layout (one dimension: the joints, labelled with the mark)."""
        from std_msgs.msg import MultiArrayDimension

        msg.layout.dim = [MultiArrayDimension(label=self.label, size=len(msg.data), stride=len(msg.data))]

    def marks(self, msg: Any) -> bool:
        return len(msg.layout.dim) == 1 and msg.layout.dim[0].label == self.label


@dataclass(frozen=True)
class Endpoint:
    topic: str
    node: str
    """Fully qualified node name ('/name'), or rclpy's placeholder while discovery has not named it."""
    gid: bytes


def publishers(node: Any, topic: str) -> list[Endpoint]:
    return [Endpoint(topic, f"{info.node_namespace.rstrip('/')}/{info.node_name}", bytes(info.endpoint_gid))
            for info in node.get_publishers_info_by_topic(topic)]


class GraphCheck:
    """The check before motion, and the endpoints it allows for the run."""

    def __init__(self, node: Any, mark: RunMark, command_topic: str | None, trusted_topics: list[str],
                 joined_s: float):
        """command_topic: None when the run commands nothing on the driver's topic (a shadow run)."""
        self.node, self.mark = node, mark
        self.command_topic, self.trusted_topics = command_topic, trusted_topics
        self._joined_s, self._since_s, self._seen = joined_s, joined_s, ()

    @property
    def topics(self) -> list[str]:
        return ([self.command_topic] if self.command_topic else []) + self.trusted_topics

    def settled(self, now_s: float) -> bool:
        """Discovery has had DISCOVERY_SETTLE_S since the node joined, the publishers have not changed for
        GRAPH_STABLE_S, and every one's node is named (an endpoint is often seen before its node's name)."""
        seen = tuple(e for topic in self.topics for e in publishers(self.node, topic))
        if seen != self._seen:
            self._seen, self._since_s = seen, now_s
        return (now_s - self._joined_s >= DISCOVERY_SETTLE_S and now_s - self._since_s >= GRAPH_STABLE_S
                and all(not e.node.endswith(ros_io.UNKNOWN_NODE_NAME) for e in seen))

    def problems(self) -> list[str]:
        """One line per topic that someone else publishes: empty when the run may move."""
        out = []
        own = {f"/{self.mark.runtime_node}", f"/{self.mark.watchdog_node}"}
        if self.command_topic:
            others = sorted({e.node for e in publishers(self.node, self.command_topic)} - own)
            if others:
                out.append(f"another publisher on {self.command_topic} (node {', '.join(others)}) would fight "
                           "this run's commands: stop it before motion")
        for topic in self.trusted_topics:
            nodes = sorted(e.node for e in publishers(self.node, topic))
            if len(nodes) > 1:
                out.append(f"{len(nodes)} publishers on {topic} (nodes {', '.join(nodes)}): only the driver may "
                           "publish it; stop the others before motion")
        return out

    def allowed(self) -> frozenset[bytes]:
        """The endpoints present now (after `problems()` found none): the run's own and the driver's."""
        return frozenset(e.gid for topic in self.topics for e in publishers(self.node, topic))


@dataclass(frozen=True)
class Finding:
    """A foreign publisher seen during the run."""

    what: str
    at_unix_s: float
    source: str
    """'graph' (a new endpoint) or 'unmarked commands' (the watchdog saw them)."""


class GraphWatch:
    """Lists the watched topics' publishers from a thread until stopped; the first foreign endpoint is `finding`,
    and `present` says whether any is still there (a publisher that stays contests the retract)."""

    def __init__(self, rclpy: Any, node_name: str, topics: list[str], allowed: frozenset[bytes]):
        self._node = rclpy.create_node(node_name)
        self._topics, self._allowed = topics, allowed
        self.finding: Finding | None = None
        self.present: dict[str, Endpoint] = {}
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True, name="auscult-graph-watch")
        self._thread.start()

    def _run(self) -> None:
        step_s = GRAPH_CHECK_PERIOD_S / len(self._topics)
        k = 0
        while not self._stop.wait(step_s):
            topic = self._topics[k % len(self._topics)]
            k += 1
            try:
                foreign = [e for e in publishers(self._node, topic) if e.gid not in self._allowed]
            except Exception:  # noqa: BLE001 — a context shutting down at the end of the run
                return
            present = {key: e for key, e in self.present.items() if e.topic != topic}
            present.update((e.gid.hex(), e) for e in foreign)
            self.present = present  # one assignment: the control loop reads a complete dict
            if foreign and self.finding is None:
                e = foreign[0]
                self.finding = Finding(f"node {e.node} started publishing {topic}", time.time(), "graph")

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=1.0)
        self._node.destroy_node()
