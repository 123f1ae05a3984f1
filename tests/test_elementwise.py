"""The float path of `auscult.safety.elementwise` gives numpy's results, so the robot (N = 1) and the batched env
run the same closed forms with the same answers, edge cases included."""

import numpy as np
import pytest

from auscult.safety.braking import brake_step, stoppable_speed_m_per_s, stopping_excursion_m
from auscult.safety.elementwise import FloatOps, evaluate

SPECIAL = [0.0, -0.0, 1.0, -1.0, 1e-12, -3.5e-3, 0.2, np.nan, np.inf, -np.inf]


def _states(rng, count=400):
    """Speeds and accelerations across the smoother's range, with NaN, inf and signed zeros mixed in."""
    speed = np.concatenate([rng.uniform(-0.3, 0.3, count), SPECIAL])
    accel = np.concatenate([rng.uniform(-4.0, 4.0, count), rng.permutation(SPECIAL)])
    return speed, accel


def _same(batch, single):
    """Each element of the batch result equals the one-element call's result, NaN where NaN."""
    for b, s in zip(batch, single):
        np.testing.assert_allclose(s, b, rtol=1e-15, atol=0.0, equal_nan=True)


@pytest.mark.parametrize("accel_limit, jerk_limit", [(1.0, 50.0), (0.3, 5.0), (4.0, 400.0)])
def test_one_robot_stop_matches_the_batch_form_element_by_element(accel_limit, jerk_limit):
    speed, accel = _states(np.random.default_rng(7))
    with np.errstate(all="ignore"):
        lo, hi = stopping_excursion_m(speed, accel, accel_limit, jerk_limit)
        step = brake_step(speed, accel, 0.002, accel_limit, jerk_limit)
        reach = stoppable_speed_m_per_s(np.abs(speed), accel_limit, jerk_limit)
        for i in range(speed.size):
            one = (np.array([speed[i]]), np.array([accel[i]]))
            _same((lo[i:i + 1], hi[i:i + 1]), stopping_excursion_m(*one, accel_limit, jerk_limit))
            _same([x[i:i + 1] for x in step], brake_step(*one, 0.002, accel_limit, jerk_limit))
            _same([reach[i:i + 1]], [stoppable_speed_m_per_s(np.abs(one[0]), accel_limit, jerk_limit)])


def test_float_ops_propagate_nan_like_numpy():
    for a in SPECIAL:
        for b in SPECIAL:
            for name in ("maximum", "minimum"):
                want = getattr(np, name)(a, b)
                got = getattr(FloatOps, name)(a, b)
                assert (np.isnan(want) and np.isnan(got)) or (got == want and np.signbit(got) == np.signbit(want))


def test_arithmetic_that_raises_on_floats_falls_back_to_numpy():
    def ratio(ops, x, y):
        return ops.sqrt(x) / y

    with np.errstate(all="ignore"):
        assert evaluate(ratio, np.array([4.0]), np.array([0.0]))[0] == np.inf  # ZeroDivisionError on floats
        assert np.isnan(evaluate(ratio, -1.0, 2.0))  # math.sqrt raises ValueError
    np.testing.assert_array_equal(evaluate(ratio, np.array([4.0, 9.0]), 2.0), [1.0, 1.5])


def test_result_shapes_follow_numpy_broadcasting():
    def add(ops, x, y):
        return x + y, ops.maximum(x, y)

    assert [r.shape for r in evaluate(add, 1.0, 2.0)] == [(), ()]
    assert [r.shape for r in evaluate(add, np.array([1.0]), 2.0)] == [(1,), (1,)]
    assert [r.shape for r in evaluate(add, np.array([1.0, 2.0]), 2.0)] == [(2,), (2,)]
