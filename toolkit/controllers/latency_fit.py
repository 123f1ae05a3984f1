"""The command path's total latency, identified online from a controller's own setpoints and the measured flange.

Why: a controller told the robot description's nominal latency on an arm nobody measured predicts the chest over the
wrong horizon (the `servo` grid's uncalibrated 20 ms cells, told 35 ms: PI + FF 80.6–86.9 %). The latency is in
what the robot reports while it tracks: the flange follows the setpoints after the command path's dead time and
smoothing, and for motion as slow as a breath both act as one delay, the total latency (a ramp through a first-order
lag of τ lags by τ; the second-order loop of `auscult.sim.servo_stream` lags a ramp by its τ too). So the delay L
that best aligns the setpoint history with the measured heights over a window of breaths (least squares, offset
removed) is the round trip: the command latency plus the measured height's own delay (none in the simulator; the
joint state's on an arm). The estimate is that less `offset_s`. Sub-step resolution comes from a parabola through
the cost's three lowest lags.

It needs the breath's motion in the window (`min_motion_m` RMS of the measured height); with less it says NaN, and
a controller keeps what it was told. It aligns the commands the arm was sent: a residual policy tells its base the
sum (`amend_newest`, through `PIFeedforwardController.observe_sent`); a supervisor clamping in between is not seen
(the alignment is then with something the arm was not sent, for as long as it clamps).
"""

from __future__ import annotations

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view


class LatencyFit:
    """Per world: the last `window_s` + `max_lag_s` of setpoints and measured heights, and the latency they show."""

    def __init__(self, n: int, dt_s: float, window_s: float, max_lag_s: float, offset_s: float,
                 min_motion_m: float):
        self.dt_s, self.offset_s, self.min_motion_m = dt_s, offset_s, min_motion_m
        self.window = max(round(window_s / dt_s), 3)
        self.max_lag = max(round(max_lag_s / dt_s), 2)
        self.length = self.window + self.max_lag
        self._setpoint_m = np.zeros((n, self.length))
        self._measured_m = np.zeros((n, self.length))
        self._count = np.zeros(n, dtype=np.int64)
        self._head = 0

    def reset(self, mask: np.ndarray) -> None:
        self._count[np.asarray(mask, dtype=bool)] = 0

    def push(self, setpoint_m: np.ndarray, measured_m: np.ndarray) -> None:
        """One control step: the setpoint just commanded and the height measured at the same step."""
        self._head = (self._head + 1) % self.length
        self._setpoint_m[:, self._head] = setpoint_m
        self._measured_m[:, self._head] = measured_m
        self._count += 1

    def amend_newest(self, setpoint_m: np.ndarray) -> None:
        """Replace the newest step's setpoint (the command turned out other than the one pushed)."""
        self._setpoint_m[:, self._head] = setpoint_m

    def estimate_s(self) -> np.ndarray:
        """(N,) identified command latency [s]; NaN where the window is not full or shows too little motion."""
        oldest_first = (self._head + 1 + np.arange(self.length)) % self.length
        setpoint, measured = self._setpoint_m[:, oldest_first], self._measured_m[:, oldest_first]
        newest = measured[:, self.max_lag:]  # (N, window): the heights aligned against each lag
        centred = newest - newest.mean(axis=1, keepdims=True)
        # Lag L aligns the setpoint window ending L samples before the newest: index max_lag - L of the views.
        windows = sliding_window_view(setpoint, self.window, axis=1)[:, ::-1]  # (N, max_lag + 1, window), a view
        sums = np.concatenate([np.zeros((len(setpoint), 1)), np.cumsum(setpoint, axis=1)], axis=1)
        squares = np.concatenate([np.zeros((len(setpoint), 1)), np.cumsum(setpoint * setpoint, axis=1)], axis=1)
        ends = self.length - np.arange(self.max_lag + 1)  # exclusive end of each lag's window
        mean = (sums[:, ends] - sums[:, ends - self.window]) / self.window
        var = (squares[:, ends] - squares[:, ends - self.window]) / self.window - mean * mean
        cov = np.einsum("nlw,nw->nl", windows, centred) / self.window
        height_var = centred.var(axis=1, keepdims=True)
        cost = height_var + var - 2.0 * cov  # var(height - setpoint), offset removed
        lag = np.argmin(cost, axis=1)
        inner = np.clip(lag, 1, self.max_lag - 1)
        rows = np.arange(len(lag))
        left, mid, right = cost[rows, inner - 1], cost[rows, inner], cost[rows, inner + 1]
        curvature = left - 2 * mid + right
        shift = np.where(curvature > 0, 0.5 * (left - right) / np.where(curvature > 0, curvature, 1.0), 0.0)
        refined = np.where(lag == inner, inner + np.clip(shift, -0.5, 0.5), lag)
        valid = (self._count >= self.length) & (height_var[:, 0] >= self.min_motion_m**2)
        return np.where(valid, refined * self.dt_s - self.offset_s, np.nan)
