"""How late this host wakes a periodic loop with nothing else in it: the floor under every loop-rate figure.

A control loop cannot tick more punctually than the operating system wakes it. On a virtual machine the hypervisor
can take a vCPU away for milliseconds (steal time), even from a SCHED_FIFO thread, and then a sensor sample goes
stale however fast the pipeline is. Measuring a bare sleeper (no ROS, no pipeline, the runtime's priority) tells a
user whether a missed cycle is the code's or the host's, and whether this machine can run a robot at all.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass

import numpy as np

from auscult.deploy import ros_io

STAT_FILE = "/proc/stat"


@dataclass(frozen=True)
class WakeLateness:
    """Lateness of each wake-up after its deadline, in ms, and the host's steal time over the same interval."""

    rate_hz: float
    ticks: int
    realtime: bool
    p50_ms: float
    p99_ms: float
    p999_ms: float
    max_ms: float
    late_over_ms: dict[str, int]
    """Ticks later than each threshold (ms, as text: JSON keys): e.g. the sensor timeout."""
    steal_pct: float | None
    """Share of all CPUs' time the hypervisor took away while measuring (Linux /proc/stat); None elsewhere."""


def _steal_and_total_ticks() -> tuple[int, int] | None:
    try:
        with open(STAT_FILE) as stat:
            fields = [int(v) for v in stat.readline().split()[1:]]
    except (OSError, ValueError):
        return None
    if len(fields) < 8:
        return None
    return fields[7], sum(fields[:8])  # user nice system idle iowait irq softirq steal


def wake_lateness(seconds: float, rate_hz: float, thresholds_ms: tuple[float, ...]) -> WakeLateness:
    """Sleep to each deadline of a `rate_hz` loop for `seconds` at the runtime's priority, and time each wake-up.

    The calling thread's scheduling policy is restored afterwards. A wake-up later than a whole period re-anchors the
    deadlines (as the runtime does: no burst of catch-up ticks), so one stall counts once.
    """
    before = os.sched_getscheduler(0), os.sched_getparam(0)
    realtime = ros_io.set_realtime("runtime")
    stat0 = _steal_and_total_ticks()
    dt = 1.0 / rate_hz
    lateness = np.empty(max(1, int(seconds * rate_hz)))
    try:
        deadline = time.monotonic()
        for k in range(lateness.size):
            deadline += dt
            remaining = deadline - time.monotonic()
            if remaining > 0:
                time.sleep(remaining)
            late = time.monotonic() - deadline
            lateness[k] = late
            if late > dt:
                deadline += late
    finally:
        if realtime:
            os.sched_setscheduler(0, *before)
    stat1 = _steal_and_total_ticks()
    steal = None
    if stat0 is not None and stat1 is not None and stat1[1] > stat0[1]:
        steal = 100.0 * (stat1[0] - stat0[0]) / (stat1[1] - stat0[1])
    ms = 1e3 * lateness
    return WakeLateness(rate_hz, int(ms.size), realtime, float(np.percentile(ms, 50)), float(np.percentile(ms, 99)),
                        float(np.percentile(ms, 99.9)), float(ms.max()),
                        {f"{t:g}": int((ms > t).sum()) for t in thresholds_ms}, steal)
