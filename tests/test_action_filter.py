"""The policy's action filter: an exact first-order low-pass, per world, applied the same way in training and by the
bundle's controller."""

import math

import numpy as np
import pytest

from auscult.action_filter import ActionFilter, CorrectionLeak


def test_step_response_is_the_continuous_first_order_lag_at_every_sample():
    dt, tau = 0.002, 0.005
    f = ActionFilter(dt, tau)
    f.reset(np.ones(3, dtype=bool))
    u = np.array([1e-4, -2e-4, 0.0])
    for k in range(1, 20):
        np.testing.assert_allclose(f(u), u * (1 - math.exp(-k * dt / tau)), rtol=1e-12, atol=1e-18)


def test_zero_time_constant_passes_the_action_through():
    f = ActionFilter(0.002, 0.0)
    rng = np.random.default_rng(0)
    for u in rng.uniform(-2e-4, 2e-4, (200, 64)):  # bit for bit, after any history: a PPO run is chaotic, and a
        np.testing.assert_array_equal(f(u), u)      # last-bit change is a different run (auscult train reproduces)


def test_reset_restarts_only_the_masked_worlds_from_rest():
    f = ActionFilter(0.002, 0.005)
    f.reset(np.ones(2, dtype=bool))
    f(np.array([1.0, 1.0]))
    f.reset(np.array([True, False]))
    out = f(np.zeros(2))
    assert out[0] == 0.0 and out[1] > 0.0


def test_the_filter_refuses_a_different_number_of_worlds_and_bad_settings():
    f = ActionFilter(0.002, 0.005)
    f(np.zeros(4))
    with pytest.raises(ValueError, match="holds"):
        f(np.zeros(3))
    for dt, tau in ((0.0, 0.005), (0.002, -1.0), (0.002, math.nan)):
        with pytest.raises(ValueError):
            ActionFilter(dt, tau)


def test_a_steady_correction_leaves_a_bounded_displacement_with_the_leak():
    """c each step puts D_k = c·(1 − (1−p)^k)/p into the arm, p = 1 − exp(−dt/T): bounded by c/p, where without the
    leak it grows as k·c (a velocity the base can only chase with a steady force error)."""
    dt, leak_s, c = 0.002, 1.0, 1e-6
    leak = CorrectionLeak(dt, leak_s)
    leak.reset(np.ones(2, dtype=bool))
    p = -math.expm1(-dt / leak_s)
    displacement = np.zeros(2)
    for k in range(1, 5001):
        displacement += leak(np.array([c, -c]))
    assert displacement == pytest.approx([c * (1 - (1 - p) ** 5000) / p, -c * (1 - (1 - p) ** 5000) / p], rel=1e-9)
    assert abs(displacement[0]) < c / p < 5000 * c


def test_no_leak_passes_the_correction_and_a_reset_forgets_the_displacement():
    passing = CorrectionLeak(0.002, 0.0)
    u = np.array([3e-6, -2e-6])
    assert np.array_equal(passing(u), u)
    leak = CorrectionLeak(0.002, 0.5)
    leak.reset(np.ones(2, dtype=bool))
    for _ in range(100):
        leak(np.array([1e-5, 1e-5]))
    leak.reset(np.array([True, False]))
    out = leak(np.zeros(2))
    assert out[0] == 0.0 and out[1] < 0.0  # the reset world holds nothing to give back; the other pulls back
    with pytest.raises(ValueError, match="time_constant_s >= 0"):
        CorrectionLeak(0.002, -1.0)
