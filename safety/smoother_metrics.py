"""How well the setpoint smoother follows breathing: its lag, and how much of its motion is chatter.

The smoother sits between the controller and the arm, so its lag adds to the force loop's own (docs/reference.md §2: the
loop needs tens of rad/s of bandwidth against breathing). Planning to arrive at rest every cycle makes the axis stop
and go behind a moving target; feeding the target's speed lets it arrive moving. These numbers say how much that helps.
"""

from __future__ import annotations

import numpy as np

from .smoother import AxisLimits, SetpointSmoother

_CHATTER_HZ = 5.0


def tracking_lag(
    limits: AxisLimits,
    amplitude_m: float,
    period_s: float,
    feed_velocity: bool,
    dt_s: float = 0.002,
    periods: int = 1,
) -> tuple[float, float]:
    """(lag_s, chatter_fraction_above_5hz) of the smoother following amplitude_m·sin(2πt/period_s).

    The smoother starts at rest on the target; a quarter period of start-up transient is discarded, then `periods`
    whole periods are measured. lag_s is the delay of the output's fundamental behind the target's. chatter is the
    share of the output speed's power (mean removed) above 5 Hz, far above breathing: speed rather than position,
    because stop-and-go shows there first.
    """
    omega = 2 * np.pi / period_s
    steps_per_period = round(period_s / dt_s)
    settle = steps_per_period // 4
    t = np.arange(settle + periods * steps_per_period) * dt_s
    target_z, target_speed = amplitude_m * np.sin(omega * t), amplitude_m * omega * np.cos(omega * t)
    smoother = SetpointSmoother(dt_s, limits, -10 * amplitude_m, 10 * amplitude_m)
    smoother.reset(0.0)
    z, speed = np.empty_like(t), np.empty_like(t)
    for k in range(t.size):
        out = smoother.step(target_z[k], target_speed[k] if feed_velocity else 0.0)
        z[k], speed[k] = out.z_m, out.speed_m_per_s

    window = slice(settle, None)
    basis = np.exp(-1j * omega * t[window])
    lag_s = float(np.angle(np.sum(target_z[window] * basis) / np.sum(z[window] * basis)) / omega)

    spectrum = np.abs(np.fft.rfft(speed[window] - speed[window].mean())) ** 2
    freqs_hz = np.fft.rfftfreq(speed[window].size, dt_s)
    chatter = float(spectrum[freqs_hz > _CHATTER_HZ].sum() / spectrum.sum())
    return lag_s, chatter
