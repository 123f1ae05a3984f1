"""Vertical displacement of the chest base for N simulated patients, advanced in physics sub-steps.

The paper drives the contact surface with z(t) = α·sin(2πt/T). Real breathing is asymmetric (inhale:exhale ≈ 1:2),
varies from breath to breath (Tobin 1988: ~21 % in rate, ~33 % in tidal volume) and carries a heartbeat ripple
(docs/reference.md §4). A policy trained only on the sinusoid learns to predict a waveform no patient has, so this model
keeps the sinusoid as its exact special case and adds the rest as parameters.

Waveform: the breath alternates half-cycle segments trough → peak (inhale, inhale_fraction·T_k) and peak → trough
(exhale, (1 − inhale_fraction)·T_k). Each segment is a raised cosine from the previous extreme to the next one,
z = a + (b − a)·(1 − cos(π s))/2 for progress s ∈ [0, 1], so z is continuous and C¹ (zero slope at every extreme)
whatever levels are drawn. With inhale_fraction 0.5, levels ±α and a fixed period this is exactly α·sin(2πt/T).

Phase convention: phase 0 is the paper's t = 0 (mid-inhale, z rising through the mean), the peak is at phase
inhale_fraction/2 and the trough at 1 − inhale_fraction/2.

Randomness: at every new breath (each trough) the period T_k = T·max(1 + period_variability·N(0,1), 0.4); at every
extreme its level is ±α·max(1 + amplitude_variability·n, 0) with n ~ N(0,1) truncated to ±3, which keeps
`peak_speed_m_per_s` a true bound. The heartbeat adds heartbeat_amplitude_m·sin(2π·heartbeat_rate_hz·t + φ_h),
φ_h uniform at reset, t the time since reset. Draws after a reset come from the generator given to the latest
`reset`, so one env's stream depends on when the others breathe; the batch is deterministic given that generator.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields

import numpy as np

from auscult.sim.batch_params import finite_and, freeze_validated_arrays

MIN_PERIOD_FRACTION = 0.4
"""Shortest breath allowed, as a fraction of the nominal period: keeps a large variability draw from a 0 s breath."""

LEVEL_TRUNCATION_SIGMA = 3.0
"""Peak/trough level draws are truncated here so the chest speed has a finite bound for the safety layer."""


@dataclass(frozen=True, eq=False)
class BreathingParams:
    """Per-patient breathing parameters, each an (N,) array (read-only float copies are stored)."""

    amplitude_m: np.ndarray
    period_s: np.ndarray
    inhale_fraction: np.ndarray
    period_variability: np.ndarray
    amplitude_variability: np.ndarray
    heartbeat_amplitude_m: np.ndarray
    heartbeat_rate_hz: np.ndarray

    def __post_init__(self) -> None:
        non_negative = finite_and(lambda a: a >= 0)
        freeze_validated_arrays(self, {
            "amplitude_m": (non_negative, "finite and >= 0"),
            "period_s": (finite_and(lambda a: a > 0), "finite and > 0"),
            "inhale_fraction": (finite_and(lambda a: (a > 0) & (a < 1)), "finite and in (0, 1)"),
            "period_variability": (non_negative, "finite and >= 0"),
            "amplitude_variability": (non_negative, "finite and >= 0"),
            "heartbeat_amplitude_m": (non_negative, "finite and >= 0"),
            "heartbeat_rate_hz": (non_negative, "finite and >= 0"),
        })

    @classmethod
    def of_world_params(cls, params: Mapping[str, np.ndarray]) -> BreathingParams:
        """The breathing fields of a batch's world parameters (`AuscultationCore.params`): the core's patients and the
        fault harness's bounds are built from the same draw."""
        return cls(**{f.name: params[f.name] for f in fields(cls)})

    @classmethod
    def sinusoid(cls, n: int, amplitude_m: float | np.ndarray, period_s: float | np.ndarray) -> BreathingParams:
        """The paper's surface motion α·sin(2πt/T) for n patients (scalars or (n,) arrays): symmetric, no
        variability, no heartbeat."""
        zeros = np.zeros(n)
        return cls(amplitude_m=np.full(n, amplitude_m), period_s=np.full(n, period_s),
                   inhale_fraction=np.full(n, 0.5), period_variability=zeros, amplitude_variability=zeros,
                   heartbeat_amplitude_m=zeros, heartbeat_rate_hz=zeros)


def peak_speed_m_per_s(params: BreathingParams) -> np.ndarray:
    """Upper bound of |dz/dt| per patient (N,): the safety layer must be able to follow the chest this fast.

    A raised-cosine segment spanning Δz in d seconds peaks at π·Δz/(2d); the worst case is the largest trough-to-peak
    span (both levels at their truncation bound) over the shortest allowed half-cycle, plus the heartbeat's 2π·f·a.
    """
    level_max = 1.0 + LEVEL_TRUNCATION_SIGMA * params.amplitude_variability
    period_min_s = params.period_s * np.where(params.period_variability > 0, MIN_PERIOD_FRACTION, 1.0)
    half_min_s = np.minimum(params.inhale_fraction, 1.0 - params.inhale_fraction) * period_min_s
    breathing = np.pi * params.amplitude_m * level_max / half_min_s
    return breathing + 2.0 * np.pi * params.heartbeat_rate_hz * params.heartbeat_amplitude_m


def _wrap_unit(x: np.ndarray) -> np.ndarray:
    """x mod 1 in [0, 1): a tiny negative x would otherwise round to exactly 1.0."""
    y = x - np.floor(x)
    return np.where(y >= 1.0, 0.0, y)


class BatchBreathing:
    """Chest-base displacement z_m for n environments; state is per environment, resettable by mask."""

    def __init__(self, n: int):
        self.n = n
        self._rows = np.arange(n)
        self._amplitude_m = np.zeros(n)
        self._period_nominal_s = np.ones(n)
        self._inhale_fraction = np.full(n, 0.5)
        self._period_variability = np.zeros(n)
        self._amplitude_variability = np.zeros(n)
        self._heartbeat_amplitude_m = np.zeros(n)
        self._heartbeat_rate_hz = np.zeros(n)
        self._heartbeat_phase_rad = np.zeros(n)
        # Current half-cycle: raised cosine from _level_from_m to _level_to_m over _segment_s, _tau_s seconds in,
        # the inhale or exhale of a breath lasting _breath_period_s.
        self._level_from_m = np.zeros(n)
        self._level_to_m = np.zeros(n)
        self._segment_s = np.full(n, 0.5)
        self._tau_s = np.zeros(n)
        self._inhaling = np.ones(n, dtype=bool)
        self._breath_period_s = np.ones(n)
        self._time_s = np.zeros(n)
        self._rngs: Sequence[np.random.Generator] | None = None

    @property
    def phase(self) -> np.ndarray:
        """Breathing phase (N,) in [0, 1); 0 is mid-inhale (the paper's t = 0)."""
        s = self._tau_s / self._segment_s
        f = self._inhale_fraction
        return np.where(self._inhaling, _wrap_unit(f * s - 0.5 * f), 0.5 * f + (1.0 - f) * s)

    @property
    def time_s(self) -> np.ndarray:
        """Seconds since each environment's last reset (N,)."""
        return self._time_s.copy()

    @property
    def displacement_m(self) -> np.ndarray:
        """Displacement (N,) at the current time, without advancing."""
        a, b = self._level_from_m, self._level_to_m
        z = a + (b - a) * 0.5 * (1.0 - np.cos(np.pi * self._tau_s / self._segment_s))
        return z + self._heartbeat_amplitude_m * np.sin(
            2.0 * np.pi * self._heartbeat_rate_hz * self._time_s + self._heartbeat_phase_rad)

    def reset(self, mask: np.ndarray, params: BreathingParams, rngs: Sequence[np.random.Generator],
              phase: np.ndarray | float | None = None) -> None:
        """Start new patients in the masked environments; the others are untouched.

        params holds full (N,) arrays of which only masked rows are read; phase (N,) or scalar in [0, 1), None draws
        it uniformly. rng is kept for the breath-to-breath draws made by `advance`.
        """
        mask = np.asarray(mask, dtype=bool)
        if mask.shape != (self.n,) or params.amplitude_m.shape != (self.n,):
            raise ValueError(f"reset: mask and params must have shape ({self.n},), got {mask.shape} and "
                             f"{params.amplitude_m.shape}")
        m = np.flatnonzero(mask)
        k = m.size
        if len(rngs) != self.n:
            raise ValueError(f"reset: need one generator per environment ({self.n}), got {len(rngs)}")
        if phase is None:
            p = np.array([rngs[i].random() for i in m])
        else:
            p = np.broadcast_to(np.asarray(phase, dtype=float), (self.n,))[m]
            if not np.all((p >= 0.0) & (p < 1.0)):
                raise ValueError(f"reset: phase must lie in [0, 1), got {p[~((p >= 0) & (p < 1))][:3].tolist()}")
        draws = np.array([rngs[i].standard_normal(3) for i in m]).reshape(k, 3)
        self._heartbeat_phase_rad[m] = [rngs[i].uniform(0.0, 2.0 * np.pi) for i in m]

        self._amplitude_m[m] = params.amplitude_m[m]
        self._period_nominal_s[m] = params.period_s[m]
        f = params.inhale_fraction[m]
        self._inhale_fraction[m] = f
        self._period_variability[m] = params.period_variability[m]
        self._amplitude_variability[m] = params.amplitude_variability[m]
        self._heartbeat_amplitude_m[m] = params.heartbeat_amplitude_m[m]
        self._heartbeat_rate_hz[m] = params.heartbeat_rate_hz[m]

        period_s = self._draw_period_s(m, draws[:, 0])
        level_from = self._draw_level_m(m, draws[:, 1])
        level_to = self._draw_level_m(m, draws[:, 2])
        inhaling = (p < 0.5 * f) | (p >= 1.0 - 0.5 * f)
        sign = np.where(inhaling, 1.0, -1.0)  # inhale goes from a trough (−) to a peak (+)
        progress = np.where(inhaling, _wrap_unit(p + 0.5 * f) / f, (p - 0.5 * f) / (1.0 - f))
        segment_s = np.where(inhaling, f, 1.0 - f) * period_s

        self._breath_period_s[m] = period_s
        self._inhaling[m] = inhaling
        self._level_from_m[m] = -sign * level_from
        self._level_to_m[m] = sign * level_to
        self._segment_s[m] = segment_s
        self._tau_s[m] = progress * segment_s
        self._time_s[m] = 0.0
        self._rngs = rngs

    def advance(self, dt_s: float, n_sub: int) -> np.ndarray:
        """Advance dt_s and return z_m (N, n_sub): the displacement at the end of each of n_sub equal sub-steps."""
        if self._rngs is None:
            raise RuntimeError("BatchBreathing.advance: call reset() first")
        if not (dt_s > 0 and n_sub >= 1):
            raise ValueError(f"advance: need dt_s > 0 and n_sub >= 1, got dt_s={dt_s}, n_sub={n_sub}")
        offsets_s = (dt_s / n_sub) * np.arange(1, n_sub + 1)
        t_seg = self._tau_s[:, None] + offsets_s  # time since the current segment began, per sub-step
        z = self._segment_z(self._rows, t_seg)
        rows = np.flatnonzero(t_seg[:, -1] >= self._segment_s)
        while rows.size:  # envs whose segment ended during this step; rarely more than one pass
            t_seg[rows] -= self._segment_s[rows, None]
            self._next_segment(rows)
            t = t_seg[rows]
            z[rows] = np.where(t >= 0.0, self._segment_z(rows, t), z[rows])  # t < 0: the earlier segment's
            rows = rows[t[:, -1] >= self._segment_s[rows]]
        self._tau_s = t_seg[:, -1].copy()

        t_abs = self._time_s[:, None] + offsets_s
        self._time_s = t_abs[:, -1].copy()
        t_abs *= 2.0 * np.pi * self._heartbeat_rate_hz[:, None]
        t_abs += self._heartbeat_phase_rad[:, None]
        z += self._heartbeat_amplitude_m[:, None] * np.sin(t_abs, out=t_abs)
        return z

    def _segment_z(self, rows: np.ndarray, t_s: np.ndarray) -> np.ndarray:
        """Raised cosine a → b of the rows' current segments at times t_s (rows, n_sub) since it began."""
        a = self._level_from_m[rows, None]
        b = self._level_to_m[rows, None]
        cos = np.cos(t_s * (np.pi / self._segment_s[rows, None]))
        cos *= 0.5 * (a - b)
        cos += 0.5 * (a + b)
        return cos

    def _next_segment(self, rows: np.ndarray) -> None:
        """Start the half-cycle after the one that just ended: exhale of the same breath, or a new breath."""
        draws = np.array([self._rngs[i].standard_normal(2) for i in rows]).reshape(rows.size, 2)
        was_inhaling = self._inhaling[rows]
        f = self._inhale_fraction[rows]
        period_s = np.where(was_inhaling, self._breath_period_s[rows], self._draw_period_s(rows, draws[:, 0]))
        sign = np.where(was_inhaling, -1.0, 1.0)
        self._breath_period_s[rows] = period_s
        self._inhaling[rows] = ~was_inhaling
        self._level_from_m[rows] = self._level_to_m[rows]
        self._level_to_m[rows] = sign * self._draw_level_m(rows, draws[:, 1])
        self._segment_s[rows] = np.where(was_inhaling, 1.0 - f, f) * period_s

    def _draw_period_s(self, rows: np.ndarray, normal: np.ndarray) -> np.ndarray:
        scale = np.maximum(1.0 + self._period_variability[rows] * normal, MIN_PERIOD_FRACTION)
        return self._period_nominal_s[rows] * scale

    def _draw_level_m(self, rows: np.ndarray, normal: np.ndarray) -> np.ndarray:
        truncated = np.clip(normal, -LEVEL_TRUNCATION_SIGMA, LEVEL_TRUNCATION_SIGMA)
        return self._amplitude_m[rows] * np.maximum(1.0 + self._amplitude_variability[rows] * truncated, 0.0)
