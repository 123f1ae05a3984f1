"""The policy's action filter: an exact first-order low-pass, per world, applied the same way in training and by the
bundle's controller."""

import math

import numpy as np
import pytest

from auscult.action_filter import ActionFilter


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
