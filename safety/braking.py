"""The time-optimal jerk-limited stop of one axis, in closed form, for a batch of axes or one (`elementwise`).

A stop is a trajectory (docs/safety.md §5): from speed v and acceleration a, bring both to zero as fast as the
acceleration limit A and the jerk limit J allow. The smoother needs two things from that trajectory, for every
environment at once: how far it travels each way (so speed toward a workspace bound can be capped by the
remaining stopping distance) and where it is one control cycle later (the safe-stop command). Ruckig's velocity
interface plans the same trajectory; the tests check that they agree.

Derivation. Mirror the state so that the stop has to lower the speed (v + a|a|/2J ≥ 0: ramping a to zero at once
would still leave v ≥ 0). The time-optimal stop is then three constant-jerk segments: jerk −J taking a down to a
peak deceleration a_p ≤ 0, an optional hold at a_p = −A, and jerk +J taking a back to zero. Segment one changes
the speed by (a² − a_p²)/2J, segment three by −a_p²/2J and the hold by −A·t_hold; the sum must be −v, so without a
hold a_p² = a²/2 + vJ, and a hold is needed once that exceeds A², lasting t_hold = (a²/2 + vJ − A²)/(J·A).
From a = 0 this gives the stopping distance D(v) = v^{3/2}/√J below v = A²/J and v·(v/A + A/J)/2 above.
Speed is non-negative from its first zero crossing on, so the forward excursion is the end point; a backward
excursion exists only when the axis starts moving backwards while accelerating forwards (v < 0 < a).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .elementwise import cbrt, flat_inputs, kernel, maximum, minimum, power

Array = NDArray[np.float64]


@kernel
def _advance(x, v, a, jerk, t):
    """State after t seconds at constant jerk."""
    return x + t * (v + t * (a / 2 + t * jerk / 6)), v + t * (a + t * jerk / 2), a + jerk * t


@kernel
def _mirrored(v, a, jerk):
    """Sign s and (s·v, s·a) such that the stop lowers s·v (see the module docstring)."""
    sign = -1.0 if v + a * abs(a) / (2 * jerk) < 0 else 1.0
    return sign, sign * v, sign * a


@kernel
def _segments(v, a, accel, jerk):
    """(jerk, duration) of the three segments of the stop, for mirrored states."""
    peak_sq = maximum(a * a / 2 + v * jerk, 0.0)
    a_peak = -math.sqrt(minimum(peak_sq, accel * accel))
    hold_s = maximum((peak_sq - accel * accel) / (jerk * accel), 0.0)
    return ((-jerk, maximum((a - a_peak) / jerk, 0.0)), (0.0, hold_s), (jerk, -a_peak / jerk))


@kernel
def excursion_form(speed, accel, max_accel, jerk):
    """`stopping_excursion_m` of one axis."""
    sign, v, a = _mirrored(speed, accel, jerk)
    state = (0.0, v, a)
    for seg_jerk, seg_s in _segments(v, a, max_accel, jerk):
        state = _advance(*state, seg_jerk, seg_s)
    # Starting backwards (v < 0 < a): the lowest point is where the speed first reaches zero, early in segment one.
    crossing_s = (a - math.sqrt(maximum(a * a + 2 * v * jerk, 0.0))) / jerk if v < 0 else 0.0
    back = _advance(0.0, v, a, -jerk, crossing_s)[0]
    lowest, highest = minimum(back, 0.0), maximum(state[0], 0.0)
    return (lowest, highest) if sign > 0 else (-highest, -lowest)


@kernel
def _excursions(speed, accel, max_accel, jerk):
    lowest, highest = np.empty(speed.size), np.empty(speed.size)
    for i in range(speed.size):
        lowest[i], highest[i] = excursion_form(speed[i], accel[i], max_accel[i], jerk[i])
    return lowest, highest


def stopping_excursion_m(
    speed_m_per_s: ArrayLike, accel_m_per_s2: ArrayLike, max_accel_m_per_s2: ArrayLike, max_jerk_m_per_s3: ArrayLike
) -> tuple[Array, Array]:
    """(lowest, highest) position offset reached during the stop; lowest ≤ 0 ≤ highest."""
    shape, inputs = flat_inputs(speed_m_per_s, accel_m_per_s2, max_accel_m_per_s2, max_jerk_m_per_s3)
    return tuple(x.reshape(shape) for x in _excursions(*inputs))


@kernel
def brake_form(speed, accel, dt_s, max_accel, jerk):
    """`brake_step` of one axis."""
    sign, v, a = _mirrored(speed, accel, jerk)
    state = (0.0, v, a)
    left_s = dt_s
    for seg_jerk, seg_s in _segments(v, a, max_accel, jerk):
        step_s = minimum(left_s, seg_s)
        state = _advance(*state, seg_jerk, step_s)
        left_s = left_s - step_s
    dz, v_new, a_new = state
    if left_s > 0:  # stopped within the cycle
        return sign * dz, 0.0, 0.0
    return sign * dz, sign * v_new, sign * a_new


@kernel
def _brake_steps(speed, accel, dt_s, max_accel, jerk):
    dz, v, a = np.empty(speed.size), np.empty(speed.size), np.empty(speed.size)
    for i in range(speed.size):
        dz[i], v[i], a[i] = brake_form(speed[i], accel[i], dt_s[i], max_accel[i], jerk[i])
    return dz, v, a


def brake_step(
    speed_m_per_s: ArrayLike,
    accel_m_per_s2: ArrayLike,
    dt_s: float,
    max_accel_m_per_s2: ArrayLike,
    max_jerk_m_per_s3: ArrayLike,
) -> tuple[Array, Array, Array]:
    """(Δz, speed, accel) one cycle into the stop; exactly at rest once the stop is over."""
    shape, inputs = flat_inputs(speed_m_per_s, accel_m_per_s2, dt_s, max_accel_m_per_s2, max_jerk_m_per_s3)
    return tuple(x.reshape(shape) for x in _brake_steps(*inputs))


@kernel
def stoppable_form(distance, accel, jerk):
    """`stoppable_speed_m_per_s` of one axis."""
    d = maximum(distance, 0.0)
    if d <= power(accel, 3) / power(jerk, 2):
        return cbrt(jerk * d * d)
    return math.sqrt(power(accel, 4) / (4 * power(jerk, 2)) + 2 * d * accel) - power(accel, 2) / (2 * jerk)


@kernel
def _stoppable_speeds(distance, accel, jerk):
    speed = np.empty(distance.size)
    for i in range(distance.size):
        speed[i] = stoppable_form(distance[i], accel[i], jerk[i])
    return speed


def stoppable_speed_m_per_s(
    distance_m: ArrayLike, max_accel_m_per_s2: ArrayLike, max_jerk_m_per_s3: ArrayLike
) -> Array:
    """Highest steady speed (a = 0) whose stop fits in distance_m: the inverse of D(v) in the module docstring."""
    shape, inputs = flat_inputs(distance_m, max_accel_m_per_s2, max_jerk_m_per_s3)
    return _stoppable_speeds(*inputs).reshape(shape)
