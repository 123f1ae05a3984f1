"""The sensor's and the patient's numbers from a calibration session's recording.

Sensor (at rest, out of contact, just zeroed): per axis the noise (std about a straight line) and the line's slope,
the short-term drift rate, with its standard error. A bias cannot be identified without a reference load, so none is
claimed; minutes-long thermal drift needs a longer hold than the default.

Patient (in contact under pi_feedforward with the probing sinusoid): the probe moves the flange by z_p at f_p, where
breathing has no content, and the force answers F_p = −k·z_p − c·ż_p (skin stiffness k, damping c): least squares on
both band-passed at f_p. The chest's height is then the flange's plus F/k (up to a constant: the tool's length and the
indentation at rest), low-passed below the probe; its upward crossings of its mean split the breaths, whose periods
and half peak-to-peak amplitudes give the mean and the spread. The joint heights are shifted back by the
description's state latency, so the force and the motion compare at the same instant.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from scipy import signal

GRID_S = 0.002
AXES = ("fx", "fy", "fz", "tx", "ty", "tz")
PROBE_BAND = (0.7, 1.3)
"""The probe's pass band, as multiples of its frequency."""
BREATH_CUTOFF_HZ = 1.0
"""The chest's motion is low-passed here: above the fastest breath's fundamental (30/min), below the probe."""
MIN_BREATHS = 2
SETTLE_S = 1.5
"""Skipped after contact: the probe's ramp-in and the hand-over's transient."""


@dataclass(frozen=True)
class SensorEstimate:
    seconds: float
    samples: int
    noise_std: dict[str, float]
    """Per axis: N for forces, N·m for torques."""
    drift_n_per_s: dict[str, float]
    """Per axis: the slope of a line through the hold [N/s, N·m/s]."""
    normal_drift_n_per_s: float
    """The pressing force's (−Fz) slope [N/s], and its standard error."""
    normal_drift_std_n_per_s: float

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class PatientEstimate:
    stiffness_n_per_m: float
    stiffness_std_n_per_m: float
    damping_n_s_per_m: float
    period_s: float
    period_spread_s: float
    amplitude_m: float
    amplitude_spread_m: float
    breaths: int
    seconds: float
    probe_force_amplitude_n: float

    def as_dict(self) -> dict:
        return asdict(self)


class EstimateError(ValueError):
    """The recording cannot give the estimate (one line, said to the user)."""


def estimate_sensor(t_s: np.ndarray, wrench: np.ndarray) -> SensorEstimate:
    t_s, wrench = np.asarray(t_s, dtype=float), np.asarray(wrench, dtype=float).reshape(-1, 6)
    if len(t_s) < 100 or t_s[-1] - t_s[0] < 1.0:
        raise EstimateError(f"the sensor's hold has {len(t_s)} samples over "
                            f"{t_s[-1] - t_s[0] if len(t_s) else 0.0:.2f} s: too few to estimate its noise")
    if not np.all(np.isfinite(wrench)):
        raise EstimateError("the sensor sent non-finite readings during its hold")
    design = np.column_stack([t_s - t_s[0], np.ones_like(t_s)])
    coef, *_ = np.linalg.lstsq(design, wrench, rcond=None)
    residual = wrench - design @ coef
    std = residual.std(axis=0, ddof=2)
    if np.any(std[:3] == 0.0):
        raise EstimateError("a force axis read exactly the same value throughout the hold: a saturated or frozen "
                            "sensor")
    slope_std = std[2] / math.sqrt(np.sum((t_s - t_s.mean()) ** 2))
    return SensorEstimate(float(t_s[-1] - t_s[0]), len(t_s), dict(zip(AXES, map(float, std), strict=True)),
                          dict(zip(AXES, map(float, coef[0]), strict=True)), float(-coef[0][2]), float(slope_std))


def _band(x: np.ndarray, low_hz: float, high_hz: float | None) -> np.ndarray:
    nyquist = 0.5 / GRID_S
    if high_hz is None:
        sos = signal.butter(2, low_hz / nyquist, btype="lowpass", output="sos")
    else:
        sos = signal.butter(2, [low_hz / nyquist, high_hz / nyquist], btype="bandpass", output="sos")
    return signal.sosfiltfilt(sos, x)


def estimate_patient(t_joint_s: np.ndarray, z_joint_m: np.ndarray, t_wrench_s: np.ndarray, force_n: np.ndarray,
                     window_s: tuple[float, float], state_latency_s: float, probe_hz: float) -> PatientEstimate:
    """force_n: the pressing force (−Fz) at t_wrench_s; window_s: the tracking phase on the same clock."""
    begin, end = window_s[0] + SETTLE_S, window_s[1]
    if end - begin < 4.0:
        raise EstimateError(f"the patient phase held contact {end - window_s[0]:.1f} s: too short to estimate")
    grid = np.arange(begin, end, GRID_S)
    z = np.interp(grid, np.asarray(t_joint_s) - state_latency_s, z_joint_m)
    force = np.interp(grid, t_wrench_s, force_n)
    zb = _band(z, PROBE_BAND[0] * probe_hz, PROBE_BAND[1] * probe_hz)
    fb = _band(force, PROBE_BAND[0] * probe_hz, PROBE_BAND[1] * probe_hz)
    vb = np.gradient(zb, GRID_S)
    trim = slice(int(1.0 / GRID_S), len(grid) - int(1.0 / GRID_S))  # the filters' edges
    design = np.column_stack([-zb[trim], -vb[trim]])
    (k, c), *_ = np.linalg.lstsq(design, fb[trim], rcond=None)
    residual = fb[trim] - design @ np.array([k, c])
    k_std = float(residual.std() / math.sqrt(np.sum(zb[trim] ** 2)))
    if not (k > 0 and np.std(zb[trim]) > 1e-6):
        raise EstimateError(f"the probe's motion ({1e3 * np.std(zb[trim]):.3f} mm RMS) drew no stiffness from the "
                            f"force (k = {k:.0f} N/m): was the head in contact?")
    chest = _band(z + force / k, BREATH_CUTOFF_HZ, None)[trim]
    t = grid[trim]
    centred = chest - chest.mean()
    ups = t[1:][(centred[:-1] < 0) & (centred[1:] >= 0)]
    periods = np.diff(ups)
    periods = periods[periods > 1.0]  # a crossing's noise, not a breath
    if len(periods) < MIN_BREATHS:
        raise EstimateError(f"the chest's motion showed {len(periods)} whole breaths in {t[-1] - t[0]:.1f} s: "
                            "hold contact longer (--patient-seconds)")
    amplitudes = [0.5 * np.ptp(chest[(t >= a) & (t < b)]) for a, b in zip(ups[:-1], ups[1:], strict=True)
                  if b - a > 1.0]
    return PatientEstimate(float(k), k_std, float(c), float(periods.mean()), float(periods.std()),
                           float(np.mean(amplitudes)), float(np.std(amplitudes)), len(periods), float(end - begin),
                           float(np.sqrt(2) * np.std(fb[trim])))
