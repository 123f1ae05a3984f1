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

from types import ModuleType

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .elementwise import FloatOps, evaluate

Array = NDArray[np.float64]
Ops = type[FloatOps] | ModuleType  # numpy, or its float twin (`auscult.safety.elementwise`)


def _advance(x, v, a, jerk, t):
    """State after t seconds at constant jerk."""
    return x + t * (v + t * (a / 2 + t * jerk / 6)), v + t * (a + t * jerk / 2), a + jerk * t


def _mirrored(ops: Ops, v, a, jerk):
    """Sign s and (s·v, s·a) such that the stop lowers s·v (see the module docstring)."""
    sign = ops.where(v + a * ops.abs(a) / (2 * jerk) < 0, -1.0, 1.0)
    return sign, sign * v, sign * a


def _segments(ops: Ops, v, a, accel, jerk):
    """(jerk, duration) of the three segments of the stop, for mirrored states."""
    peak_sq = ops.maximum(a * a / 2 + v * jerk, 0.0)
    a_peak = -ops.sqrt(ops.minimum(peak_sq, accel * accel))
    hold_s = ops.maximum((peak_sq - accel * accel) / (jerk * accel), 0.0)
    return ((-jerk, ops.maximum((a - a_peak) / jerk, 0.0)), (0.0, hold_s), (jerk, -a_peak / jerk))


def excursion_form(ops: Ops, speed, accel, max_accel, jerk):
    """`stopping_excursion_m` as a closed form for `elementwise.evaluate`."""
    sign, v, a = _mirrored(ops, speed, accel, jerk)
    state = (0.0, v, a)
    for seg_jerk, seg_s in _segments(ops, v, a, max_accel, jerk):
        state = _advance(*state, seg_jerk, seg_s)
    # Starting backwards (v < 0 < a): the lowest point is where the speed first reaches zero, early in segment one.
    crossing_s = ops.where(v < 0, (a - ops.sqrt(ops.maximum(a * a + 2 * v * jerk, 0.0))) / jerk, 0.0)
    back = _advance(0.0, v, a, -jerk, crossing_s)[0]
    lowest, highest = ops.minimum(back, 0.0), ops.maximum(state[0], 0.0)
    return ops.where(sign > 0, lowest, -highest), ops.where(sign > 0, highest, -lowest)


def stopping_excursion_m(
    speed_m_per_s: ArrayLike, accel_m_per_s2: ArrayLike, max_accel_m_per_s2: ArrayLike, max_jerk_m_per_s3: ArrayLike
) -> tuple[Array, Array]:
    """(lowest, highest) position offset reached during the stop; lowest ≤ 0 ≤ highest."""
    return evaluate(excursion_form, speed_m_per_s, accel_m_per_s2, max_accel_m_per_s2, max_jerk_m_per_s3)


def brake_form(ops: Ops, speed, accel, dt_s, max_accel, jerk):
    """`brake_step` as a closed form."""
    sign, v, a = _mirrored(ops, speed, accel, jerk)
    state = (0.0, v, a)
    left_s = dt_s
    for seg_jerk, seg_s in _segments(ops, v, a, max_accel, jerk):
        step_s = ops.minimum(left_s, seg_s)
        state = _advance(*state, seg_jerk, step_s)
        left_s = left_s - step_s
    stopped = left_s > 0
    dz, v_new, a_new = state
    return sign * dz, ops.where(stopped, 0.0, sign * v_new), ops.where(stopped, 0.0, sign * a_new)


def brake_step(
    speed_m_per_s: ArrayLike,
    accel_m_per_s2: ArrayLike,
    dt_s: float,
    max_accel_m_per_s2: ArrayLike,
    max_jerk_m_per_s3: ArrayLike,
) -> tuple[Array, Array, Array]:
    """(Δz, speed, accel) one cycle into the stop; exactly at rest once the stop is over."""
    return evaluate(brake_form, speed_m_per_s, accel_m_per_s2, dt_s, max_accel_m_per_s2, max_jerk_m_per_s3)


def stoppable_form(ops: Ops, distance, accel, jerk):
    """`stoppable_speed_m_per_s` as a closed form."""
    d = ops.maximum(distance, 0.0)
    short = ops.cbrt(jerk * d * d)
    long = ops.sqrt(accel**4 / (4 * jerk**2) + 2 * d * accel) - accel**2 / (2 * jerk)
    return ops.where(d <= accel**3 / jerk**2, short, long)


def stoppable_speed_m_per_s(
    distance_m: ArrayLike, max_accel_m_per_s2: ArrayLike, max_jerk_m_per_s3: ArrayLike
) -> Array:
    """Highest steady speed (a = 0) whose stop fits in distance_m: the inverse of D(v) in the module docstring."""
    return evaluate(stoppable_form, distance_m, max_accel_m_per_s2, max_jerk_m_per_s3)
