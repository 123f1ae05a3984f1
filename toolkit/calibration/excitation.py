"""The calibration's excitation: the target height over time for the servo's identification, out of contact.

One path, fixed before it starts from the measured height and the limits: hold while the supervisor lifts the arm
to the excitation's floor (if it starts below), move to the middle of the band [floor, top], then four smooth steps
(±a, raised-cosine ramps as fast as the limits allow) and a chirp 0.5 → 12 Hz whose amplitude follows the speed and
acceleration caps, then still. Every segment stays within 70 % of the calibration's speed and acceleration limits
and of the largest Δz per cycle, so the supervisor's smoother passes it unchanged (the fit uses the commands actually
sent anyway). The still end is the sensor's hold.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

LIMIT_SHARE = 0.7
"""The share of each limit (speed, acceleration, Δz per cycle) the excitation uses."""
LIFT_MARGIN_S = 0.5
"""Held beyond the supervisor's rise to the floor at the full speed and acceleration limits (its jerk ramps)."""
MIN_MOVE_S = 1.0
DWELL_S = 0.4
CHIRP_S = 5.0
CHIRP_HZ = (0.5, 12.0)
"""Up to ~1/(2π·25 ms): past the corner of the family's smoothing, where the dead time shows in the phase."""
TAPER_S = 0.3
MARGIN_M = 0.003
"""Kept from the band's edges [m]: the family's most underdamped member (ζ 0.5) overshoots a step by 16 %."""


@dataclass(frozen=True)
class ExcitationPath:
    """z(t) for t seconds after the excitation began [m]; `servo_window_s` and `still_from_s` split it."""

    start_m: float
    lift_s: float
    """Held at the start while the supervisor rises from below the floor [s]."""
    move_s: float
    """The raised-cosine move from the floor (or start) to the centre [s]."""
    centre_m: float
    step_m: float
    ramp_s: float
    speed_cap_m_per_s: float
    accel_cap_m_per_s2: float
    chirp_amplitude_m: float

    @classmethod
    def plan(cls, start_m: float, floor_m: float, top_m: float, max_speed_m_per_s: float, max_accel_m_per_s2: float,
             max_step_m: float, rate_hz: float) -> ExcitationPath:
        if not top_m - floor_m > 4 * MARGIN_M:
            raise ValueError(f"the excitation's band [{floor_m:.4f}, {top_m:.4f}] m is too narrow to excite in")
        speed = LIMIT_SHARE * min(max_speed_m_per_s, max_step_m * rate_hz)
        accel = LIMIT_SHARE * max_accel_m_per_s2
        half = 0.5 * (top_m - floor_m) - MARGIN_M
        step = 0.5 * half
        rise_m = max(floor_m - start_m, 0.0)
        lift = _lift_s(rise_m, max_speed_m_per_s, max_accel_m_per_s2) if rise_m else 0.0
        begin, centre = max(start_m, floor_m), 0.5 * (top_m + floor_m)
        move = max(MIN_MOVE_S, _ramp_s(abs(centre - begin), speed, accel))
        return cls(begin, lift, move, centre, step, _ramp_s(2 * step, speed, accel), speed, accel, half)

    @classmethod
    def longest_s(cls, floor_m: float, top_m: float, *limits: float) -> float:
        """An upper bound on any path's `still_from_s` within the workspace [floor_m, top_m] under `limits` (as
        `plan`'s): its band at the widest, after a rise across the whole workspace."""
        return cls.plan(floor_m, floor_m, top_m, *limits).still_from_s + _lift_s(top_m - floor_m, *limits[:2])

    @property
    def _steps_s(self) -> float:
        return 4 * (self.ramp_s + DWELL_S)

    @property
    def servo_window_s(self) -> tuple[float, float]:
        """When the servo's excitation (steps, chirp) runs, from the path's start [s]."""
        begin = self.lift_s + self.move_s + DWELL_S
        return begin, begin + self._steps_s + CHIRP_S + DWELL_S

    @property
    def still_from_s(self) -> float:
        return self.servo_window_s[1]

    def z_m(self, t_s: float) -> float:
        if t_s < self.lift_s:
            return self.start_m
        t = t_s - self.lift_s
        if t < self.move_s:
            return _ramp(self.start_m, self.centre_m, t / self.move_s)
        t -= self.move_s + DWELL_S
        if t < 0:
            return self.centre_m
        if t < self._steps_s:
            levels = [self.centre_m, self.centre_m + self.step_m, self.centre_m - self.step_m,
                      self.centre_m + self.step_m, self.centre_m]
            k, s = divmod(t, self.ramp_s + DWELL_S)
            return _ramp(levels[int(k)], levels[int(k) + 1], min(s / self.ramp_s, 1.0))
        t -= self._steps_s
        if t < CHIRP_S:
            return self.centre_m + self._chirp(t)
        return self.centre_m

    def _chirp(self, t_s: float) -> float:
        f0, f1 = CHIRP_HZ
        f = f0 + (f1 - f0) * t_s / CHIRP_S
        w = 2 * math.pi * f
        # A smooth minimum of the three caps (a plain min kinks the amplitude where the binding cap changes, a spike
        # of acceleration): at most the smallest, 0.84 of it where two are equal.
        caps = np.array([self.chirp_amplitude_m, self.speed_cap_m_per_s / w, self.accel_cap_m_per_s2 / w**2])
        amplitude = float(np.sum(caps**-4.0) ** -0.25)
        taper = min(1.0, t_s / TAPER_S, (CHIRP_S - t_s) / TAPER_S)
        phase = 2 * math.pi * (f0 * t_s + 0.5 * (f1 - f0) * t_s**2 / CHIRP_S)
        return amplitude * 0.5 * (1 - math.cos(math.pi * max(taper, 0.0))) * math.sin(phase)

    def sample(self, t_s: np.ndarray) -> np.ndarray:
        return np.array([self.z_m(float(t)) for t in t_s])


def _lift_s(rise_m: float, speed_m_per_s: float, accel_m_per_s2: float) -> float:
    """The supervisor's rise over rise_m at the full limits, and a margin for its jerk ramps."""
    return rise_m / speed_m_per_s + speed_m_per_s / accel_m_per_s2 + LIFT_MARGIN_S


def _ramp_s(distance_m: float, speed_m_per_s: float, accel_m_per_s2: float) -> float:
    """The shortest raised cosine over distance D within both caps: it peaks at πD/(2T) m/s and π²D/(2T²) m/s²."""
    return max(math.pi * distance_m / (2 * speed_m_per_s), math.sqrt(math.pi**2 * distance_m / (2 * accel_m_per_s2)))


def _ramp(a: float, b: float, s: float) -> float:
    return a + (b - a) * 0.5 * (1 - math.cos(math.pi * s))
