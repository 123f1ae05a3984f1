"""Tracking metrics of one episode from the TRUE contact force, and their confidence intervals over seeds.

Pure functions of arrays: no simulator here, so every definition is tested on synthetic traces.

Sample k of a trace is the state after the (k + 1)-th control step from the hand-over to tracking. First contact is
the first sample with a positive force. The settled window starts one breathing period after first contact (the
first full breath is for settling) and ends with the episode. The controller is in charge of the samples before
`ended_step`, the step in which the supervisor took over (None: it never did).

- within_band_pct: share of the settled window within ±band of the desired force; samples after an early end count
  as out of band.
- rmse_n, max_abs_error_n, mean_force_n: over the settled samples the controller was in charge of.
- settling_time_s: from first contact to the sample after the last one outside the band (0 when never outside);
  None when the episode ended early or its last sample is outside the band.
- max_deformation_m: deepest skin indentation while the controller was in charge.
- chatter_rms_n: RMS of the force's content above `chatter_cutoff_hz` over the settled controlled samples (the
  square root of the force energy above 5 Hz per unit time).
- interventions: the supervisor's count (soft-limit restrictions, smoother clamps, fault responses).
- ended_by_supervisor, ended_at_s.
- rezero_cycles, cycle_time_s, duty_cycle_pct: the hold budget's re-zero cycles (docs/safety.md §16) started in the
  episode, the time spent in them, and the share of the episode from first contact spent on the chest by plan (not
  in a cycle). A cycle's samples, and one breathing period after each of its hand-overs (settling again), leave the
  settled window: the in-band figure is of settled tracking, and the cycles' cost is these three figures, beside it.
- offset_ceiling_pct (`offset_ceiling_pct`): the share of the settled window in which the F/T read-out's bias and
  drift alone leave the true force within the band: what a controller that held the sensed force exactly on target
  would score. Both sit in the reading it regulates; a controller scores above it only by luck (an offset of its
  own, or a tilt, that happens to cancel them). The same for every controller of an episode.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

BAND_N = 0.5
"""The paper's success band, ±0.5 N."""
CHATTER_CUTOFF_HZ = 5.0

METRICS = ("within_band_pct", "rmse_n", "max_abs_error_n", "mean_force_n", "settling_time_s", "max_deformation_m",
           "chatter_rms_n", "interventions", "ended_by_supervisor", "rezero_cycles", "cycle_time_s", "duty_cycle_pct",
           "offset_ceiling_pct")
"""The per-episode metrics aggregated over seeds, in report order."""
UNITS = {"within_band_pct": "%", "rmse_n": "N", "max_abs_error_n": "N", "mean_force_n": "N", "settling_time_s": "s",
         "max_deformation_m": "m", "chatter_rms_n": "N", "interventions": "", "ended_by_supervisor": "fraction",
         "rezero_cycles": "", "cycle_time_s": "s", "duty_cycle_pct": "%", "offset_ceiling_pct": "%"}

_T_975 = (12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145, 2.131,
          2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042)
"""Student's t 97.5 % quantiles for 1–30 degrees of freedom."""


@dataclass(frozen=True)
class EpisodeTrace:
    """One episode as recorded: per-sample arrays of equal length."""

    force_n: np.ndarray
    desired_n: float
    deformation_m: np.ndarray
    dt_s: float
    period_s: float
    ended_step: int | None = None
    interventions: int = 0
    in_cycle: np.ndarray | None = None
    """Per sample: in a re-zero cycle (None: no cycle in the episode)."""
    zeroed: np.ndarray | None = None
    """Per sample: the sensor was zeroed in this step (a re-zero cycle's zeroing; None: never)."""


def settle_start(trace: EpisodeTrace) -> int | None:
    """Index of the first settled sample: one period after first contact (None: never in contact)."""
    contact = np.flatnonzero(np.asarray(trace.force_n) > 0.0)
    if contact.size == 0:
        return None
    return int(contact[0]) + math.ceil(trace.period_s / trace.dt_s - 1e-9)


def _window_start(trace: EpisodeTrace, n: int) -> int:
    """First settled sample of an n-sample trace; n (an empty window) when it never touched or settles after it."""
    start = settle_start(trace)
    return n if start is None else min(start, n)


def _settled(trace: EpisodeTrace, n: int) -> np.ndarray:
    """(n,) mask of the settled window: from `_window_start`, less each re-zero cycle and one period after it."""
    settled = np.arange(n) >= _window_start(trace, n)
    if trace.in_cycle is not None:
        cycle = np.asarray(trace.in_cycle, dtype=bool)[:n]
        settled &= ~cycle
        resettle = math.ceil(trace.period_s / trace.dt_s - 1e-9)
        for back in np.flatnonzero(cycle[:-1] & ~cycle[1:]) + 1:
            settled[back:back + resettle] = False
    return settled


def _cycle_figures(trace: EpisodeTrace, n: int, first: int) -> tuple[int, float, float | None]:
    """(cycles started, time in them [s], % of the samples from first contact not in one)."""
    if trace.in_cycle is None:
        return 0, 0.0, 100.0 if first < n else None
    cycle = np.asarray(trace.in_cycle, dtype=bool)[:n]
    started = int(cycle[0]) + int(np.count_nonzero(~cycle[:-1] & cycle[1:]))
    duty = 100.0 * float(np.count_nonzero(~cycle[first:])) / (n - first) if first < n else None
    return started, float(np.count_nonzero(cycle)) * trace.dt_s, duty


def episode_metrics(trace: EpisodeTrace, band_n: float = BAND_N,
                    chatter_cutoff_hz: float = CHATTER_CUTOFF_HZ) -> dict[str, float | int | bool | None]:
    """Every metric of one episode (see the module docstring)."""
    force = np.asarray(trace.force_n, dtype=float)
    n = force.size
    end = n if trace.ended_step is None else min(max(int(trace.ended_step), 0), n)
    error = force - trace.desired_n
    inside = np.abs(error) <= band_n
    contact = np.flatnonzero(force > 0.0)
    first = int(contact[0]) if contact.size else n
    in_window = _settled(trace, n)
    window = int(np.count_nonzero(in_window))
    settled = in_window & (np.arange(n) < end)
    e = error[settled]
    cycles, cycle_s, duty = _cycle_figures(trace, n, first)
    out: dict[str, float | int | bool | None] = {
        "within_band_pct": 100.0 * float(np.count_nonzero(inside[settled])) / window if window > 0 else None,
        "rmse_n": float(np.sqrt(np.mean(e**2))) if e.size else None,
        "max_abs_error_n": float(np.max(np.abs(e))) if e.size else None,
        "mean_force_n": float(np.mean(force[settled])) if e.size else None,
        "settling_time_s": _settling_time_s(inside, first, end, n, trace.dt_s),
        "max_deformation_m": (float(np.max(np.asarray(trace.deformation_m, dtype=float)[first:end]))
                              if end > first else None),
        "chatter_rms_n": _segments_chatter_rms_n(force, settled, trace.dt_s, chatter_cutoff_hz),
        "interventions": int(trace.interventions),
        "rezero_cycles": cycles,
        "cycle_time_s": cycle_s,
        "duty_cycle_pct": duty,
        "ended_by_supervisor": trace.ended_step is not None,
        "ended_at_s": None if trace.ended_step is None else float(trace.ended_step) * trace.dt_s,
    }
    return out


def offset_ceiling_pct(trace: EpisodeTrace, bias_n: float, drift_n_per_s: float,
                       band_n: float = BAND_N) -> float | None:
    """% of the settled window with |bias + drift·t| ≤ band (see the module docstring); None without a window.

    t of sample k is (k + 1)·dt: the sensor model's clock starts at the hand-over and its k-th reading carries
    (k + 1) steps of drift (auscult.sim.sensor_model). A zeroing removes the offset of its step: after it the offset
    is the drift since.
    """
    n = np.asarray(trace.force_n).size
    settled = _settled(trace, n)
    if not settled.any():
        return None
    t_s = (np.arange(n) + 1) * trace.dt_s
    offset = bias_n + drift_n_per_s * t_s
    if trace.zeroed is not None:
        zeros = np.flatnonzero(np.asarray(trace.zeroed, dtype=bool)[:n])
        last = np.searchsorted(zeros, np.arange(n), side="right") - 1  # the latest zeroing at or before each sample
        offset = np.where(last >= 0, offset - offset[zeros[np.maximum(last, 0)]] if zeros.size else offset, offset)
    return 100.0 * float(np.mean(np.abs(offset[settled]) <= band_n))


def _settling_time_s(inside: np.ndarray, first: int, end: int, n: int, dt_s: float) -> float | None:
    if end < n or first >= n or not inside[n - 1]:
        return None
    outside = np.flatnonzero(~inside[first:])
    return 0.0 if outside.size == 0 else float(outside[-1] + 1) * dt_s


def _segments_chatter_rms_n(force_n: np.ndarray, mask: np.ndarray, dt_s: float, cutoff_hz: float) -> float | None:
    """`chatter_rms_n` over each contiguous run of the mask (re-zero cycles split the settled window), combined as
    energy per unit time; None with no run of two samples."""
    edges = np.flatnonzero(np.diff(np.r_[0, mask.astype(np.int8), 0]))
    runs = [(a, b) for a, b in zip(edges[::2], edges[1::2]) if b - a > 1]
    if not runs:
        return None
    energy = sum((b - a) * chatter_rms_n(force_n[a:b], dt_s, cutoff_hz) ** 2 for a, b in runs)
    return float(np.sqrt(energy / sum(b - a for a, b in runs)))


def chatter_rms_n(force_n: np.ndarray, dt_s: float, cutoff_hz: float = CHATTER_CUTOFF_HZ) -> float:
    """RMS of the part of `force_n` above `cutoff_hz` (FFT high-pass of the mean-free signal, Parseval)."""
    x = np.asarray(force_n, dtype=float)
    spectrum = np.fft.rfft(x - x.mean())
    spectrum[np.fft.rfftfreq(x.size, dt_s) <= cutoff_hz] = 0.0
    return float(np.sqrt(np.mean(np.fft.irfft(spectrum, n=x.size) ** 2)))


def t_quantile_975(dof: int) -> float:
    """Student's t 97.5 % quantile (two-sided 95 %): tabulated to 30 degrees of freedom, 1.96 + 2.4/dof beyond."""
    if dof < 1:
        return math.nan
    return _T_975[dof - 1] if dof <= len(_T_975) else 1.96 + 2.4 / dof


def summarize(values: Sequence[float | int | bool | None]) -> dict[str, float | int | None | list]:
    """Mean, 95 % confidence half-width over seeds (Student's t; None with one value), count and the values.
    None entries (a metric an episode does not have) are left out of the mean and counted in `missing`."""
    given = [float(v) for v in values if v is not None]
    k = len(given)
    mean = float(np.mean(given)) if k else None
    ci = float(t_quantile_975(k - 1) * np.std(given, ddof=1) / math.sqrt(k)) if k > 1 else None
    return {"mean": mean, "ci95": ci, "n": k, "missing": len(values) - k,
            "values": [None if v is None else float(v) for v in values]}
