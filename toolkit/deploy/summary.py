"""What a deploy run reports: the runtime's per-cycle record, the summary built from it, the live status line and the
printed summary of `auscult deploy`.

The runtime node only records (`RunStats`, in bounded memory); everything computed or printed from that record lives here, so the node
owns the loop and its I/O. The summary's dictionary (`RunSummary.as_dict`) is what the dry run merges into its JSON
summary, next to the twin's and the watchdog's reports; the e2e tests read its keys.
"""

from __future__ import annotations

import math
import sys
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any

from auscult.safety.fault import Fault
from auscult.safety.limits import SafetyLimits
from auscult.safety.state import State

if TYPE_CHECKING:  # the type only: the pipeline's imports load after the dry run's children start
    from auscult.deploy.pipeline import Cycle


HISTOGRAM_BIN_S = 1e-5
"""Loop periods and compute times are kept as counts in 10 µs bins (percentiles to that resolution)."""
HISTOGRAM_TOP_S = 0.2
"""Longer ones share the last bin; the exact maximum is kept beside."""


class Histogram:
    """Fixed-bin counts of durations, with exact count, sum, sum of squares and maximum: a run of any length holds a
    fixed 160 kB (20 000 bins)."""

    def __init__(self) -> None:
        self.counts = [0] * round(HISTOGRAM_TOP_S / HISTOGRAM_BIN_S)
        self.n, self.total, self.total_sq, self.max = 0, 0.0, 0.0, -math.inf

    def add(self, x: float) -> None:
        counts = self.counts
        counts[min(max(int(x / HISTOGRAM_BIN_S), 0), len(counts) - 1)] += 1
        self.n += 1
        self.total += x
        self.total_sq += x * x
        if x > self.max:
            self.max = x

    def quantile(self, q: float) -> float:
        """The q-quantile, as the middle of its bin (the maximum if it falls in the last)."""
        rank, seen = q * self.n, 0
        for i, c in enumerate(self.counts):
            seen += c
            if seen >= rank and c:
                return self.max if i == len(self.counts) - 1 else min((i + 0.5) * HISTOGRAM_BIN_S, self.max)
        return self.max

    @property
    def mean(self) -> float:
        return self.total / self.n

    @property
    def std(self) -> float:
        return math.sqrt(max(self.total_sq / self.n - self.mean ** 2, 0.0))


class LoopMeter:
    """The loop's every tick (paused ones too): periods between ticks, compute per tick, over periods."""

    def __init__(self, rate_hz: float) -> None:
        self.rate_hz = rate_hz
        self.period, self.compute = Histogram(), Histogram()
        self.overruns, self.ticks = 0, 0
        self.first_s = self.last_s = math.nan

    def tick(self, now_s: float, compute_s: float) -> None:
        if self.ticks:
            period = now_s - self.last_s
            self.period.add(period)
            self.overruns += period > 1.5 / self.rate_hz
        else:
            self.first_s = now_s
        self.ticks += 1
        self.last_s = now_s
        self.compute.add(compute_s)


class ForceAccumulator:
    """A force over the settled steps, against the desired force and its band, as running sums."""

    def __init__(self, desired_n: float, band_n: float) -> None:
        self.desired_n, self.band_n = desired_n, band_n
        self.n = self.in_band = 0
        self.total = self.total_sq = self.error_sq = 0.0
        self.min, self.max = math.inf, -math.inf

    def add(self, f: float) -> None:
        if not math.isfinite(f):
            return
        self.n += 1
        self.total += f
        self.total_sq += f * f
        self.error_sq += (f - self.desired_n) ** 2
        self.in_band += abs(f - self.desired_n) <= self.band_n
        self.min, self.max = min(self.min, f), max(self.max, f)


class RunStats:
    """What the runtime records per cycle, in bounded memory (running sums and fixed histograms; one loop meter per
    minute besides the whole run's), so an hour's run holds what a minute's does."""

    def __init__(self, limits: SafetyLimits, rate_hz: float) -> None:
        desired, band = limits.force.desired_n, limits.force.success_band_n
        self.rate_hz = rate_hz
        self.cycles = self.settled_steps = 0
        self.rezeros = self.rezero_cycles_ticks = 0
        """Re-zero cycles whose zeroing was done; supervised cycles spent in one (docs/safety.md §16)."""
        self.state_cycles: dict[int, int] = {}
        self.filtered, self.true = ForceAccumulator(desired, band), ForceAccumulator(desired, band)
        self.true_max_n = -math.inf
        self.loop = LoopMeter(rate_hz)
        self.minutes: list[LoopMeter] = []
        self.faults = self.gate_refusals = self.commands_sent = 0
        self.paused_s = 0.0
        self.events: list[str] = []
        self.responses: list[dict] = []
        """Each latch of faults (a new one after every re-arm) and each program stop: when, what, the response."""
        self.foreign: list[dict] = []
        """Each foreign publisher found (docs/safety.md §14): what, how, when seen and latched, the state, the
        dashboard's answer."""

    def tick(self, now_s: float, compute_s: float) -> None:
        """Every loop tick, paused or not."""
        self.loop.tick(now_s, compute_s)
        minute = int((now_s - self.loop.first_s) // 60.0)
        while len(self.minutes) <= minute:
            self.minutes.append(LoopMeter(self.rate_hz))
        self.minutes[minute].tick(now_s, compute_s)

    def record(self, state: int, filtered_n: float, true_n: float, settled: bool, in_cycle: bool = False) -> None:
        """A supervised cycle's outcome (not a paused tick's)."""
        self.cycles += 1
        self.rezero_cycles_ticks += in_cycle
        self.state_cycles[state] = self.state_cycles.get(state, 0) + 1
        if math.isfinite(true_n) and true_n > self.true_max_n:
            self.true_max_n = true_n
        if settled:
            self.settled_steps += 1
            self.filtered.add(filtered_n)
            self.true.add(true_n)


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
    def of(cls, acc: ForceAccumulator) -> ForceStats | None:
        """None when no settled step had a finite value."""
        if not acc.n:
            return None
        mean = acc.total / acc.n
        return cls(mean, math.sqrt(max(acc.total_sq / acc.n - mean ** 2, 0.0)), acc.min, acc.max,
                   math.sqrt(acc.error_sq / acc.n), 100.0 * acc.in_band / acc.n)


@dataclass(frozen=True)
class LoopStats:
    """The loop's achieved rate, period jitter and compute time (percentiles to HISTOGRAM_BIN_S)."""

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
    def of(cls, meter: LoopMeter) -> LoopStats | None:
        """None for two ticks or fewer."""
        if meter.ticks <= 2:
            return None
        period, compute, rate = meter.period, meter.compute, meter.rate_hz
        achieved = 1.0 / period.mean
        return cls(rate, achieved, 1e3 * period.mean, 1e3 * period.std, 1e3 * period.quantile(0.99),
                   1e3 * period.max, meter.overruns, 1e3 * compute.quantile(0.5), 1e3 * compute.quantile(0.99),
                   1e3 * compute.max, bool(abs(achieved - rate) <= 0.02 * rate))


@dataclass(frozen=True)
class RunSummary:
    """The run summary: force statistics, % of settled steps in band, states, faults and loop-rate statistics."""

    cycles: int
    commands_sent: int
    states_visited: list[str]
    time_in_state_s: dict[str, float]
    """Supervised cycles per state × the control period (paused time is `paused_s`)."""
    faults: list[str]
    responses: list[dict]
    gate_refusals: int
    paused_s: float
    events: list[str]
    foreign_publishers: list[dict]
    settled_steps: int
    rezero_cycles: int
    """Re-zero cycles whose zeroing was done (docs/safety.md §16)."""
    time_in_rezero_cycles_s: float
    duty_cycle_pct: float | None
    """Time tracking over time tracking or in re-zero cycles: the share of the session on the chest by plan (None
    before any tracking)."""
    filtered_force: ForceStats | None
    true_force: ForceStats | None
    """From the twin's ground truth (dry runs only)."""
    true_force_max_n: float | None
    loop: LoopStats | None
    """Every tick's, paused ones too; None for runs of two ticks or fewer."""
    loop_per_minute: list[LoopStats]
    """The same, minute by minute (the last one partial)."""

    @classmethod
    def of(cls, stats: RunStats) -> RunSummary:
        return cls(
            cycles=stats.cycles, commands_sent=stats.commands_sent,
            states_visited=[s.name for s in State if s.value in stats.state_cycles],
            time_in_state_s={s.name: round(stats.state_cycles[s.value] / stats.rate_hz, 3) for s in State
                             if s.value in stats.state_cycles},
            faults=[f.name for f in Fault if stats.faults & f], responses=stats.responses, gate_refusals=stats.gate_refusals,
            paused_s=round(stats.paused_s, 3), events=stats.events, foreign_publishers=stats.foreign,
            settled_steps=stats.settled_steps, rezero_cycles=stats.rezeros,
            time_in_rezero_cycles_s=round(stats.rezero_cycles_ticks / stats.rate_hz, 3),
            duty_cycle_pct=_duty_cycle_pct(stats.state_cycles.get(State.TRACK.value, 0), stats.rezero_cycles_ticks),
            filtered_force=ForceStats.of(stats.filtered),
            true_force=ForceStats.of(stats.true),
            true_force_max_n=stats.true_max_n if math.isfinite(stats.true_max_n) else None,
            loop=LoopStats.of(stats.loop),
            loop_per_minute=[m for m in (LoopStats.of(meter) for meter in stats.minutes) if m is not None])

    def as_dict(self) -> dict[str, Any]:
        """The summary's JSON form: the optional parts are left out when absent."""
        out: dict[str, Any] = {"cycles": self.cycles, "commands_sent": self.commands_sent,
                               "states_visited": self.states_visited, "time_in_state_s": self.time_in_state_s,
                               "faults": self.faults, "responses": self.responses,
                               "gate_refusals": self.gate_refusals, "paused_s": self.paused_s, "events": self.events,
                               "foreign_publishers": self.foreign_publishers, "settled_steps": self.settled_steps,
                               "rezero_cycles": self.rezero_cycles, "time_in_rezero_cycles_s":
                                   self.time_in_rezero_cycles_s, "duty_cycle_pct": self.duty_cycle_pct}
        for key, force in (("filtered_force", self.filtered_force), ("true_force", self.true_force)):
            if force is not None:
                out[key] = asdict(force)
        if self.true_force_max_n is not None:
            out["true_force_max_n"] = self.true_force_max_n
        if self.loop is not None:
            out["loop"] = asdict(self.loop)
            out["loop_per_minute"] = [asdict(m) for m in self.loop_per_minute]
        return out


def _duty_cycle_pct(tracking_ticks: int, cycle_ticks: int) -> float | None:
    total = tracking_ticks + cycle_ticks
    return round(100.0 * tracking_ticks / total, 2) if total else None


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
    for found in summary.get("foreign_publishers", []):
        lines.append(f"foreign publisher: {found['what']} ({found['source']}), latched in {found['state']}; "
                     f"dashboard: {found['dashboard_stop'] or 'not needed'}")
    for key, label in (("filtered_force", "filtered force"), ("true_force", "true force (twin)")):
        f = summary.get(key)
        if f:
            lines.append(f"{label} over {summary['settled_steps']} settled steps: mean {f['mean_n']:.2f} N, std "
                         f"{f['std_n']:.2f} N, range [{f['min_n']:.2f}, {f['max_n']:.2f}] N, RMSE {f['rmse_n']:.2f} N, "
                         f"{f['within_band_pct']:.1f} % within band")
    estimates = summary.get("controller_estimates") or {}
    if "latency_used_s" in estimates:
        lines.append(f"latency identified while tracking: {1e3 * estimates['latency_used_s']:.1f} ms, told "
                     f"{1e3 * estimates['latency_told_s']:.1f} ms (the robot description's control.command_latency_s; "
                     "docs/deployment.md says how to use the figure)")
    if "surface_stiffness_n_per_m" in estimates:
        lines.append(f"surface stiffness fitted while tracking: {estimates['surface_stiffness_n_per_m']:.0f} N/m")
    if "true_force_max_n" in summary:
        lines.append(f"largest true force: {summary['true_force_max_n']:.2f} N")
    if summary.get("rezero_cycles"):
        lines.append(f"re-zero cycles: {summary['rezero_cycles']} ({summary['time_in_rezero_cycles_s']:.1f} s in them; "
                     f"on the chest {summary['duty_cycle_pct']:.1f} % of tracking and cycle time; the in-band figures "
                     "above are of settled tracking outside them)")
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
