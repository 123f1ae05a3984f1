"""Command clamps: bounded, flagged, and never NaN."""

import numpy as np
import pytest

from auscult.safety.clamps import clamp_step, clamp_to_workspace


def test_clamp_step_limits_and_flags_vectorised():
    dz = np.array([0.0005, -0.003, 0.003, -0.0005, 0.001])
    clamped, flagged = clamp_step(dz, 0.001)
    np.testing.assert_array_equal(clamped, [0.0005, -0.001, 0.001, -0.0005, 0.001])
    np.testing.assert_array_equal(flagged, [False, True, True, False, False])


def test_clamp_step_non_finite_becomes_zero_step():
    clamped, flagged = clamp_step(np.array([np.nan, np.inf, -np.inf]), 0.001)
    np.testing.assert_array_equal(clamped, [0.0, 0.0, 0.0])
    assert flagged.all()


def test_clamp_step_per_env_limits_and_scalars():
    clamped, flagged = clamp_step(np.array([0.002, 0.002]), np.array([0.001, 0.003]))
    np.testing.assert_array_equal(clamped, [0.001, 0.002])
    np.testing.assert_array_equal(flagged, [True, False])
    value, flag = clamp_step(float("nan"), 0.001)
    assert np.ndim(value) == 0 and value == 0.0 and flag


def test_clamp_step_rejects_bad_limit():
    with pytest.raises(ValueError):
        clamp_step(0.0, -0.001)
    with pytest.raises(ValueError):
        clamp_step(0.0, np.nan)


def test_clamp_to_workspace_bounds_and_non_finite():
    z = np.array([0.05, 0.25, -0.1, np.inf, -np.inf, np.nan])
    clamped, flagged = clamp_to_workspace(z, 0.0, 0.2)
    np.testing.assert_array_equal(clamped, [0.05, 0.2, 0.0, 0.2, 0.0, 0.2])
    np.testing.assert_array_equal(flagged, [False, True, True, True, True, True])
    assert np.all(np.isfinite(clamped))


def test_clamp_to_workspace_per_env_bounds_and_scalar():
    clamped, flagged = clamp_to_workspace(np.array([0.1, 0.1]), np.array([0.0, 0.15]), np.array([0.2, 0.3]))
    np.testing.assert_array_equal(clamped, [0.1, 0.15])
    np.testing.assert_array_equal(flagged, [False, True])
    value, flag = clamp_to_workspace(0.1, 0.0, 0.2)
    assert value == 0.1 and not flag
    with pytest.raises(ValueError):
        clamp_to_workspace(0.1, 0.3, 0.2)
