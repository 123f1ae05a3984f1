"""ROS 2 plumbing shared by the runtime, the watchdog and the twin: imports, QoS, polling, clocks, priority, domains.

Loops here are ticked by a monotonic clock (docs/safety.md §3) and poll their subscriptions each tick with rclpy's
`take_message` instead of spinning an executor: a missing sample is then noticed because the tick happens anyway,
and the per-message cost stays a few tens of µs. Services run on a separate node spun by a background thread.
"""

from __future__ import annotations

import fcntl
import gc
import importlib
import math
import os
import random
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from auscult.errors import ConfigError
from auscult.robots.description import RosTopic

AUSCULT_NAMESPACE = "/auscult"
HEARTBEAT_TOPIC = f"{AUSCULT_NAMESPACE}/runtime/heartbeat"
"""std_msgs/Header from the runtime every `HEARTBEAT_PERIOD_S` and on every change of state: stamp = ROS time,
frame_id = the runtime's state name."""
HEARTBEAT_PERIOD_S = 0.004
"""The runtime's heartbeat period, which is the watchdog's polling period: the watchdog reads at most one beat per
poll, and a publish to it over DDS costs the runtime's cycle ~110 µs (p50, measured on this 2-core VM with the
subscriber in its own process), so at 500 Hz beating every cycle spent half of them on beats nobody read."""
WATCHDOG_ACTIVE_TOPIC = f"{AUSCULT_NAMESPACE}/watchdog/active"
"""std_msgs/Bool, transient local: True once the watchdog has taken over the command stream."""
UNMARKED_COMMANDS_TOPIC = f"{AUSCULT_NAMESPACE}/watchdog/unmarked_commands"
"""std_msgs/String from the watchdog, at most every `UNMARKED_REPORT_PERIOD_S` while commands without the run's mark
arrive on the command topic: what it saw (docs/safety.md §14)."""
UNMARKED_REPORT_PERIOD_S = 0.1
REARM_SERVICE = f"{AUSCULT_NAMESPACE}/rearm"
"""std_srvs/Trigger on the runtime: the operator's re-arm after a latched program stop or fault."""
SHADOW_SUFFIX = "/shadow"
"""--shadow publishes the would-be commands on the command topic's name plus this suffix."""
TRUTH_TOPIC = f"{AUSCULT_NAMESPACE}/sim/truth"
"""Twin only, std_msgs/Float64MultiArray: [sim time s, true contact force N, chest base z m, flange z m]."""
TWIN_NODE = "auscult_twin"
RUNTIME_NODE = "auscult_runtime"
WATCHDOG_NODE = "auscult_watchdog"
"""The stems of the names of a run's nodes that may publish its commands: the runtime and, at a take-over, its
watchdog; each run appends its nonce (`auscult.deploy.exclusivity.RunMark`)."""
UNKNOWN_NODE_NAME = "_NODE_NAME_UNKNOWN_"
"""rclpy's name for an endpoint whose node discovery has not named yet."""
FINISHED = "FINISHED"
"""Heartbeat state of a runtime that ended cleanly: the watchdog stands down."""


def heartbeat_interval_s(rate_hz: float) -> float:
    """The runtime's beat interval at this control rate while its state does not change: the first cycle that ends a
    heartbeat period, to within half a cycle of jitter. Every cycle up to 375 Hz (4 ms at 250 Hz), every other one
    above (4 ms at 500 Hz, 5 ms at 400 Hz)."""
    return max(1, math.ceil(HEARTBEAT_PERIOD_S * rate_hz - 0.5 - 1e-9)) / rate_hz


RT_PRIORITY = {"twin": 30, "watchdog": 25, "runtime": 20}
"""SCHED_FIFO priorities where the OS allows them (root or CAP_SYS_NICE): the twin stands in for the robot."""
DOMAIN_RANGE = (1, 100)
"""Isolated dry-run domains are drawn from here (Linux's safe ROS_DOMAIN_ID range is 0–101)."""


def require_ros() -> Any:
    """Import rclpy, or raise a one-line ConfigError naming the fix."""
    try:
        import rclpy
        from rclpy import serialization as _serialization
    except ImportError as exc:
        raise ConfigError(f"ROS 2 is not installed ({exc.name or exc}): pip install -e '.[ros]' installs rclpy and "
                          "the common interfaces (ros-jazzy-rclpy[fastrtps], ros-jazzy-common-interfaces)") from None
    del _serialization  # imported only to check that the C extension loads
    return rclpy


def message_type(type_name: str) -> type:
    """The Python class of 'pkg/msg/Name' or 'pkg/srv/Name'; ConfigError if that package is not installed."""
    package, kind, name = type_name.split("/")
    try:
        return getattr(importlib.import_module(f"{package}.{kind}"), name)
    except (ImportError, AttributeError):
        raise ConfigError(f"ROS 2 interface {type_name} is not installed (package {package})") from None


def qos(topic: RosTopic | None = None, depth: int = 10, transient_local: bool = False) -> Any:
    """Reliable QoS with the topic's durability (the UR driver's publishers are reliable)."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    latched = transient_local or (topic is not None and topic.durability == "transient_local")
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1 if latched else depth,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


@dataclass
class Polled:
    """A subscription read by polling: `take()` returns every message waiting, oldest first, with receive times.

    With `decode`, messages are taken serialized and returned as decode(bytes) (`auscult.deploy.cdr`).
    """

    subscription: Any
    msg_type: type
    decode: Callable[[bytes], Any] | None = None

    def take(self, clock: RosClock) -> list[tuple[Any, float]]:
        return [(msg, rx) for msg, rx, _seq in self.take_numbered(clock)]

    def take_numbered(self, clock: RosClock) -> list[tuple[Any, float, int | None]]:
        """As `take`, with each message's publication sequence number (per publisher; None where the middleware
        does not give one): a gap in it is a message lost on the way."""
        out = []
        decode = self.decode
        while True:
            got = self.subscription.handle.take_message(self.msg_type, decode is not None)
            if got is None:
                return out
            msg, info = got
            out.append((msg if decode is None else decode(msg), clock.monotonic_of(info.get("received_timestamp", 0)),
                        info.get("publication_sequence_number")))


def poll_subscription(node: Any, topic_name: str, msg_type: type, profile: Any,
                      decode: Callable[[bytes], Any] | None = None) -> Polled:
    """A subscription that is never spun (its callback never runs): read it with `Polled.take`."""
    return Polled(node.create_subscription(msg_type, topic_name, lambda _msg: None, profile), msg_type, decode)


class RosClock:
    """Maps the middleware's system-clock receive stamps onto the monotonic clock that ticks the loop."""

    def __init__(self, origin_s: float | None = None):
        self.origin_s = time.monotonic() if origin_s is None else origin_s
        self._offset_s = time.time() - time.monotonic()

    def now(self) -> float:
        """Seconds on the loop's clock (monotonic, from the origin)."""
        return time.monotonic() - self.origin_s

    def monotonic_of(self, system_ns: int) -> float:
        """A system-clock stamp [ns] on the loop's clock, never later than now (0: unknown → now)."""
        now = self.now()
        if not system_ns:
            return now
        return min(system_ns * 1e-9 - self._offset_s - self.origin_s, now)


def stamp_now(msg_stamp: Any) -> None:
    """Write the system time into a builtin_interfaces/Time (what the UR driver stamps with)."""
    ns = time.time_ns()
    msg_stamp.sec, msg_stamp.nanosec = ns // 1_000_000_000, ns % 1_000_000_000


def set_realtime(role: str) -> bool:
    """Give this process SCHED_FIFO at the role's priority before rclpy starts its threads (they inherit it)."""
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(RT_PRIORITY[role]))
    except (OSError, AttributeError):
        return False
    return True


def normal_priority() -> None:
    """Back to the ordinary scheduling class (a child of a real-time process, or the runtime after its loop)."""
    try:
        os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
    except (OSError, AttributeError):
        pass


def freeze_heap() -> None:
    """Collect once, then exempt everything alive from later collections, before a loop starts ticking.

    A full collection of a twin's heap (rclpy, MuJoCo, numpy: ~100 000 objects) took 33-73 ms on a 2-core machine
    (measured), many cycles of silence at 500 Hz, which the runtime rightly reads as a stale sensor; after the freeze
    a collection scans only what the loop allocated since (µs).
    """
    gc.collect()
    gc.freeze()


def sleep_until(clock: RosClock, deadline_s: float) -> None:
    """Sleep to a deadline on the loop's clock (no busy wait: the machine has 2 cores)."""
    remaining = deadline_s - clock.now()
    if remaining > 0:
        time.sleep(remaining)


def localhost_only_env(domain_id: int) -> dict[str, str]:
    """Environment of a process confined to `domain_id` and this host's loopback discovery."""
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(domain_id)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env.pop("ROS_STATIC_PEERS", None)
    return env


class DomainLease:
    """An isolated ROS domain for one dry run, held through a lock file so concurrent runs never share one."""

    def __init__(self, lock_dir: Path = Path("/tmp")):
        ids = list(range(DOMAIN_RANGE[0], DOMAIN_RANGE[1] + 1))
        random.shuffle(ids)
        for domain in ids:
            handle = open(lock_dir / f"auscult-ros-domain-{domain}.lock", "w")  # noqa: SIM115 (held while leased)
            try:
                fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                handle.close()
                continue
            self.domain_id, self._handle = domain, handle
            return
        raise ConfigError(f"no free ROS domain in {DOMAIN_RANGE}: too many dry runs at once")

    def release(self) -> None:
        self._handle.close()


class ServiceThread:
    """Spins one node (services, latched topics) in a background thread until `stop()`."""

    def __init__(self, rclpy: Any, node: Any):
        from rclpy.executors import SingleThreadedExecutor

        self._executor = SingleThreadedExecutor()
        self._executor.add_node(node)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._rclpy = rclpy
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.is_set() and self._rclpy.ok():
            try:
                self._executor.spin_once(timeout_sec=0.05)
            except Exception:  # noqa: BLE001 — a shutting-down context; the control loop reports its own errors
                return

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=1.0)
        self._executor.shutdown(timeout_sec=0.5)


def call_trigger(node: Any, name: str, timeout_s: float, spin: Callable[[float], None] | None = None) -> bool | None:
    """Call a std_srvs/Trigger service once: True/False as it answers, None when no such service answers in time."""
    from std_srvs.srv import Trigger

    client = node.create_client(Trigger, name)
    try:
        if not client.wait_for_service(timeout_sec=timeout_s):
            return None
        future = client.call_async(Trigger.Request())
        deadline = time.monotonic() + timeout_s
        while not future.done() and time.monotonic() < deadline:
            if spin is not None:
                spin(0.01)
            else:
                time.sleep(0.005)
        result = future.result() if future.done() else None
        return None if result is None else bool(result.success)
    finally:
        node.destroy_client(client)
