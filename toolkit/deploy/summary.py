"""What a deploy run reports: the runtime's per-cycle record, the summary built from it, the live status line and the
printed summary of `auscult deploy`.

The runtime node only records (`RunStats`); everything computed or printed from that record lives here, so the node
owns the loop and its I/O. The summary's dictionary (`RunSummary.as_dict`) is what the dry run merges into its JSON
summary, next to the twin's and the watchdog's reports; the e2e tests read its keys.
"""

from __future__ import annotations

import math
import sys
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from auscult.deploy.pipeline import Cycle
from auscult.safety.fault import Fault
from auscult.safety.limits import SafetyLimits
from auscult.safety.state import State


@dataclass
class RunStats:
    """Per-cycle records the summary is computed from."""

    t_s: list[float] = field(default_factory=list)
    state: list[int] = field(default_factory=list)
    filtered_n: list[float] = field(default_factory=list)
    true_n: list[float] = field(default_factory=list)
    compute_s: list[float] = field(default_factory=list)
    settled: list[bool] = field(default_factory=list)
    faults: int = 0
    gate_refusals: int = 0
    commands_sent: int = 0
    paused_s: float = 0.0
    events: list[str] = field(default_factory=list)
    foreign: list[dict] = field(default_factory=list)
    """Each foreign publisher found (docs/safety.md §14): what, how, when seen and latched, the state, the dashboard."""


@dataclass(frozen=True)
class ForceStats:
    """A force over the settled steps [N], against the desired force and its band."""

    mean_n: float
    std_n: float
    min_n: float
    max_n: float
    rmse_n: float
    within_band_pct: float

    @classmethod
    def of(cls, values: list[float], settled: np.ndarray, desired: float, band: float) -> ForceStats | None:
        """None when no settled step has a finite value."""
        f = np.asarray(values, dtype=float)[settled] if settled.any() else np.array([])
        f = f[np.isfinite(f)]
        if not f.size:
            return None
        return cls(float(f.mean()), float(f.std()), float(f.min()), float(f.max()),
                   float(np.sqrt(np.mean((f - desired) ** 2))), float(100.0 * np.mean(np.abs(f - desired) <= band)))


@dataclass(frozen=True)
class LoopStats:
    """The loop's achieved rate, period jitter and compute time."""

    target_hz: float
    achieved_hz: float
    period_mean_ms: float
    jitter_std_ms: float
    period_p99_ms: float
    period_max_ms: float
    overruns: int
    compute_p50_ms: float
    compute_p99_ms: float
    compute_max_ms: float
    rate_held: bool
    """Achieved within 2 % of the target."""

    @classmethod
    def of(cls, t_s: np.ndarray, compute_s: list[float], rate_hz: float) -> LoopStats:
        period = np.diff(t_s)
        compute = np.asarray(compute_s)
        achieved = float(1.0 / period.mean())
        return cls(rate_hz, achieved, float(1e3 * period.mean()), float(1e3 * period.std()),
                   float(1e3 * np.percentile(period, 99)), float(1e3 * period.max()),
                   int(np.sum(period > 1.5 / rate_hz)), float(1e3 * np.percentile(compute, 50)),
                   float(1e3 * np.percentile(compute, 99)), float(1e3 * compute.max()),
                   bool(abs(achieved - rate_hz) <= 0.02 * rate_hz))


@dataclass(frozen=True)
class RunSummary:
    """The run summary: force statistics, % of settled steps in band, states, faults and loop-rate statistics."""

    cycles: int
    commands_sent: int
    states_visited: list[str]
    faults: list[str]
    gate_refusals: int
    paused_s: float
    events: list[str]
    foreign_publishers: list[dict]
    settled_steps: int
    filtered_force: ForceStats | None
    true_force: ForceStats | None
    """From the twin's ground truth (dry runs only)."""
    true_force_max_n: float | None
    loop: LoopStats | None
    """None for runs of two cycles or fewer."""

    @classmethod
    def of(cls, stats: RunStats, limits: SafetyLimits, rate_hz: float) -> RunSummary:
        desired, band = limits.force.desired_n, limits.force.success_band_n
        t = np.asarray(stats.t_s)
        settled = np.asarray(stats.settled, dtype=bool)
        all_true = np.asarray(stats.true_n, dtype=float)
        return cls(
            cycles=int(t.size), commands_sent=stats.commands_sent,
            states_visited=sorted({State(s).name for s in stats.state}, key=lambda n: State[n].value),
            faults=[f.name for f in Fault if stats.faults & f], gate_refusals=stats.gate_refusals,
            paused_s=round(stats.paused_s, 3), events=stats.events, foreign_publishers=stats.foreign,
            settled_steps=int(settled.sum()),
            filtered_force=ForceStats.of(stats.filtered_n, settled, desired, band),
            true_force=ForceStats.of(stats.true_n, settled, desired, band),
            true_force_max_n=float(np.nanmax(all_true)) if np.isfinite(all_true).any() else None,
            loop=LoopStats.of(t, stats.compute_s, rate_hz) if t.size > 2 else None)

    def as_dict(self) -> dict[str, Any]:
        """The summary's JSON form: the optional parts are left out when absent."""
        out: dict[str, Any] = {"cycles": self.cycles, "commands_sent": self.commands_sent,
                               "states_visited": self.states_visited, "faults": self.faults,
                               "gate_refusals": self.gate_refusals, "paused_s": self.paused_s, "events": self.events,
                               "foreign_publishers": self.foreign_publishers, "settled_steps": self.settled_steps}
        for key, force in (("filtered_force", self.filtered_force), ("true_force", self.true_force)):
            if force is not None:
                out[key] = asdict(force)
        if self.true_force_max_n is not None:
            out["true_force_max_n"] = self.true_force_max_n
        if self.loop is not None:
            out["loop"] = asdict(self.loop)
        return out


def status_line(cycle: Cycle, limits: SafetyLimits, true_force_n: float) -> str:
    """The live status of one cycle (the e2e tests parse it)."""
    band = limits.force.success_band_n
    desired = limits.force.desired_n
    f = cycle.filtered_force_n
    inside = "in band" if abs(f - desired) <= band else "out of band"
    truth = f", true {true_force_n:5.2f} N" if math.isfinite(true_force_n) else ""
    return (f"{cycle.now_s:7.2f} s  {State(cycle.state).name:<8} force {f:5.2f} N ({inside}, "
            f"{desired:g} ± {band:g} N){truth}  z {cycle.setpoint_z_m:.4f} m")


def print_status(text: str) -> None:
    """Live status on stderr: one rewritten line on a terminal, plain lines otherwise."""
    if sys.stderr.isatty():
        sys.stderr.write("\r\033[K" + text)
    else:
        sys.stderr.write(text + "\n")
    sys.stderr.flush()


def format_summary(summary: dict[str, Any]) -> str:
    """The human-readable summary `auscult deploy` prints: the run's (`RunSummary.as_dict`) merged with the dry
    run's own keys (mode, controller, rate, record, logs)."""
    lines = [(f"{summary['mode']} on ROS_DOMAIN_ID={summary.get('ros_domain_id')}: {summary['controller']} at "
              f"{summary['rate_hz']:g} Hz, realtime scheduling {'on' if summary.get('realtime') else 'off'}")]
    lines.append(f"states visited: {' → '.join(summary.get('states_visited', []))}; faults: "
                 f"{', '.join(summary.get('faults', [])) or 'none'}")
    if summary.get("watchdog_took_over"):
        # Otherwise a run cut short by a host stall reads like a quiet one: the states end where the runtime stopped.
        lines.append("the watchdog took over the arm (this runtime's heartbeat was late): it retracted and stopped "
                     "the program; see its log")
    for key, label in (("filtered_force", "filtered force"), ("true_force", "true force (twin)")):
        f = summary.get(key)
        if f:
            lines.append(f"{label} over {summary['settled_steps']} settled steps: mean {f['mean_n']:.2f} N, std "
                         f"{f['std_n']:.2f} N, range [{f['min_n']:.2f}, {f['max_n']:.2f}] N, RMSE {f['rmse_n']:.2f} N, "
                         f"{f['within_band_pct']:.1f} % within band")
    if "true_force_max_n" in summary:
        lines.append(f"largest true force: {summary['true_force_max_n']:.2f} N")
    loop = summary.get("loop")
    if loop:
        lines.append(f"loop: {loop['achieved_hz']:.1f} Hz achieved of {loop['target_hz']:g} Hz (jitter std "
                     f"{loop['jitter_std_ms']:.3f} ms, p99 period {loop['period_p99_ms']:.2f} ms, max "
                     f"{loop['period_max_ms']:.2f} ms, {loop['overruns']} overruns); compute p50 "
                     f"{loop['compute_p50_ms']:.3f} ms, p99 {loop['compute_p99_ms']:.3f} ms, max "
                     f"{loop['compute_max_ms']:.3f} ms")
        if not loop["rate_held"]:
            lines.append("warning: the control rate was not held within 2 %")
    if summary.get("record"):
        lines.append(f"log: {summary['record']['path']} ({summary['record']['messages']} messages)")
    lines.append(f"twin and watchdog logs: {summary['log_dir']}")
    return "\n".join(lines)
