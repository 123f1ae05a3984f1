"""pi_feedforward's curvature share: the extrapolation keeps `curvature_share` of the fitted polynomial's terms above
the line. On a signal the quadratic fits exactly, the prediction is the line's plus that share of the difference;
1 is the designed fit bit for bit."""

import numpy as np
import pytest

from auscult.controllers.context import ControllerContext
from auscult.controllers.pi_feedforward import PIFeedforwardConfig, PIFeedforwardController, extrapolation_weights
from auscult.env_config import EnvConfig

DT_S = EnvConfig().control_dt_s


def _weights(share: float, latency_s: float = 0.035) -> tuple[np.ndarray, PIFeedforwardController]:
    context = ControllerContext.for_env(EnvConfig(), np.array([latency_s]), None)
    ctrl = PIFeedforwardController(PIFeedforwardConfig(curvature_share=share), context)
    return ctrl._weights[0], ctrl


def test_a_share_extrapolates_that_share_of_the_curvature_of_a_parabola():
    full, ctrl = _weights(1.0)
    blended, _ = _weights(0.7)
    line, _ = _weights(0.0)
    t = -DT_S * np.arange(ctrl.window_steps)  # newest first
    x = 0.004 + 0.01 * t - 0.6 * t**2  # a breath's height near its top [m]
    h = ctrl.horizon_s[0]
    assert full @ x == pytest.approx(0.004 + 0.01 * h - 0.6 * h**2, abs=1e-12)  # the quadratic is exact
    assert line @ x != pytest.approx(full @ x, abs=1e-6)  # the parabola's curvature moves the prediction
    assert blended @ x == pytest.approx(line @ x + 0.7 * (full @ x - line @ x), abs=1e-15)
    np.testing.assert_array_equal(full, extrapolation_weights(ctrl.window_steps, DT_S, 2, ctrl.horizon_s)[0])


def test_the_share_is_kept_when_the_identified_latency_moves_the_horizon():
    _, ctrl = _weights(0.7)
    ctrl.latency_s[:] = 0.05
    ctrl._set_horizon(np.array([True]))
    line = extrapolation_weights(ctrl.window_steps, DT_S, 1, ctrl.horizon_s)[0]
    full = extrapolation_weights(ctrl.window_steps, DT_S, 2, ctrl.horizon_s)[0]
    np.testing.assert_allclose(ctrl._weights[0], line + 0.7 * (full - line), rtol=0, atol=1e-15)


def test_a_share_outside_zero_to_one_is_refused():
    with pytest.raises(ValueError, match="curvature_share"):
        PIFeedforwardConfig(curvature_share=1.5)
