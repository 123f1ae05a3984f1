"""Kalman estimate of the contact force and its rate, robust to invalid samples.

State [force_n, rate_n_per_s] with a constant-rate model: the breathing chest makes the force accelerate, and the
filter treats that acceleration as white noise. The rate is what a controller needs to lead the chest's motion; the
smoothed force is for the soft limit only (the hard limit is checked on the raw force, docs/safety.md §4).

A NaN or infinite sample is not fed to the filter: that cycle it only predicts and reports valid=False, and the next
finite sample re-initialises it at that measurement (docs/safety.md §4), since a prediction carried through a dropout is
no evidence about the force after it.

`ForceKalmanFilter` wraps filterpy for the per-robot path; `BatchForceKalmanFilter` writes the same 2x2 algebra out
for N environments at once, as one compiled loop (`elementwise`), where a Python call per env would cost too much.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from filterpy.common import Q_continuous_white_noise
from filterpy.kalman import KalmanFilter
from numpy.typing import ArrayLike, NDArray

from .elementwise import kernel, per_element, power

Array = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


@dataclass(frozen=True)
class KalmanNoise:
    """Noise model of the force filter.

    measurement_noise_n: std of the force sensor's noise, N.
    force_rate_noise_n_per_s2: √q, where q (N²/s³) is the spectral density of the white force acceleration that
        drives the rate; the process noise over dt is q·[[dt³/3, dt²/2], [dt²/2, dt]]. Numerically it is the std
        of that acceleration averaged over one second.
    initial_rate_std_n_per_s: std of the rate when the filter (re)starts at a measurement, which says nothing
        about the rate.
    """

    measurement_noise_n: float
    force_rate_noise_n_per_s2: float
    initial_rate_std_n_per_s: float

    def __post_init__(self) -> None:
        for name in ("measurement_noise_n", "force_rate_noise_n_per_s2", "initial_rate_std_n_per_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"KalmanNoise.{name} must be positive and finite, got {value!r}")

    @classmethod
    def for_breathing(
        cls, sensor_noise_n: float, stiffness_n_per_m: float, amplitude_m: float, period_s: float
    ) -> KalmanNoise:
        """Noise sized for a chest of stiffness k moving α·sin(ωt), ω = 2π/T.

        Why these numbers: on a spring surface the force follows the surface, F ≈ k·α·sin(ωt) + const, so the
        unmodelled force acceleration is a sinusoid of amplitude A = k·α·ω² and the rate peaks at k·α·ω. The filter
        must allow white acceleration noise that explains A. Treating the acceleration as a random process with
        the sinusoid's variance A²/2 and correlation time 1/ω (one radian of a breath), its low-frequency spectral
        density is 2·variance·correlation time = A²/ω, so √q = A/√ω. A smaller q makes the estimate lag the breath;
        a larger one passes more sensor noise. The rate starts unknown within its peak, k·α·ω.
        """
        omega = 2 * math.pi / period_s
        accel_n_per_s2 = stiffness_n_per_m * amplitude_m * omega**2
        return cls(
            measurement_noise_n=sensor_noise_n,
            force_rate_noise_n_per_s2=accel_n_per_s2 / math.sqrt(omega),
            initial_rate_std_n_per_s=stiffness_n_per_m * amplitude_m * omega,
        )


@dataclass(frozen=True)
class FilterOutput:
    """The estimate after one sample: floats from `ForceKalmanFilter`, (N,) arrays from the batch form.

    valid is False when the sample was NaN or infinite; the estimate is then a prediction only.
    """

    force_n: float | Array
    rate_n_per_s: float | Array
    valid: bool | BoolArray


def _require_dt(dt_s: float) -> None:
    if not (math.isfinite(dt_s) and dt_s > 0):
        raise ValueError(f"dt_s must be positive and finite, got {dt_s!r}")


def _require_finite(force_n: ArrayLike) -> None:
    if not np.all(np.isfinite(force_n)):
        raise ValueError(f"cannot reset the force filter to a non-finite force {force_n!r}")


class ForceKalmanFilter:
    """The per-robot force filter, on filterpy."""

    def __init__(self, dt_s: float, noise: KalmanNoise):
        _require_dt(dt_s)
        self._noise = noise
        self._kf = KalmanFilter(dim_x=2, dim_z=1)
        self._kf.F = np.array([[1.0, dt_s], [0.0, 1.0]])
        self._kf.H = np.array([[1.0, 0.0]])
        self._kf.R = np.array([[noise.measurement_noise_n**2]])
        self._kf.Q = Q_continuous_white_noise(dim=2, dt=dt_s, spectral_density=noise.force_rate_noise_n_per_s2**2)
        # One force measured: the innovation covariance is 1x1 and its inverse its reciprocal, bit for bit. filterpy
        # takes the inverse as a hook; np.linalg.inv's dispatch was 6 of the 22 µs of an update (measured).
        self._kf.inv = np.reciprocal
        self._initialised = False

    def reset(self, force_n: float) -> None:
        """Restart at a measured force with an unknown rate."""
        _require_finite(force_n)
        self._kf.x = np.array([[float(force_n)], [0.0]])
        self._kf.P = np.diag([self._noise.measurement_noise_n**2, self._noise.initial_rate_std_n_per_s**2])
        self._initialised = True

    def update(self, measured_force_n: float) -> FilterOutput:
        """Filter one sample; see the module docstring for NaN/inf samples."""
        valid = math.isfinite(measured_force_n)
        if not valid:
            self._kf.predict()
            self._initialised = False
        elif not self._initialised:
            self.reset(measured_force_n)
        else:
            self._kf.predict()
            self._kf.update(np.array([[float(measured_force_n)]]))
        return FilterOutput(float(self._kf.x[0, 0]), float(self._kf.x[1, 0]), valid)


class BatchForceKalmanFilter:
    """N force filters in closed form; noise may be one `KalmanNoise` or one per env."""

    def __init__(self, n: int, dt_s: float, noise: KalmanNoise | Sequence[KalmanNoise]):
        _require_dt(dt_s)
        per_env = [noise] * n if isinstance(noise, KalmanNoise) else list(noise)
        if n < 1 or len(per_env) != n:
            raise ValueError(f"need n >= 1 and one KalmanNoise or {n} of them, got n={n}, {len(per_env)}")
        self._n, self._dt_s = n, dt_s
        self._r = np.array([x.measurement_noise_n for x in per_env]) ** 2
        self._q = np.array([x.force_rate_noise_n_per_s2 for x in per_env]) ** 2
        self._p_rate0 = np.array([x.initial_rate_std_n_per_s for x in per_env]) ** 2
        self._force, self._rate = np.zeros(n), np.zeros(n)
        self._p11, self._p12, self._p22 = np.zeros(n), np.zeros(n), np.zeros(n)
        self._initialised = np.zeros(n, dtype=bool)

    def reset(self, mask: ArrayLike, force_n: ArrayLike) -> None:
        """Restart the masked envs at measured forces (broadcast to (N,), read at mask) with unknown rates."""
        mask = np.broadcast_to(np.asarray(mask, dtype=bool), (self._n,))
        force = np.broadcast_to(np.asarray(force_n, dtype=float), (self._n,))[mask]
        _require_finite(force)
        self._force[mask], self._rate[mask] = force, 0.0
        self._p11[mask], self._p12[mask], self._p22[mask] = self._r[mask], 0.0, self._p_rate0[mask]
        self._initialised[mask] = True

    def update(self, measured_force_n: ArrayLike) -> FilterOutput:
        """Filter one sample per env; NaN/inf entries predict only and re-initialise at their next finite sample."""
        z = per_element(measured_force_n, self._n)
        state, valid = _kalman_step(z, self._force, self._rate, self._p11, self._p12, self._p22, self._initialised,
                                    self._r, self._q, self._p_rate0, self._dt_s)
        self._force, self._rate, self._p11, self._p12, self._p22 = state
        self._initialised = valid
        return FilterOutput(self._force.copy(), self._rate.copy(), valid.copy())


@kernel
def _kalman_step(z, force, rate, p11, p12, p22, initialised, r, q, p_rate0, dt):
    """One predict + update of each env's 2x2 filter in closed form: the new state and covariance, and whether its
    sample was finite."""
    n = z.size
    new = np.empty((5, n))
    valid = np.empty(n, dtype=np.bool_)
    for i in range(n):
        valid[i] = abs(z[i]) < math.inf  # False for NaN and ±inf
        # Predict: x ← F x, P ← F P Fᵀ + Q.
        f = force[i] + dt * rate[i]
        s11 = p11[i] + dt * (2 * p12[i] + dt * p22[i]) + q[i] * power(dt, 3) / 3
        s12 = p12[i] + dt * p22[i] + q[i] * power(dt, 2) / 2
        s22 = p22[i] + q[i] * dt
        if valid[i] and initialised[i]:
            # Update with H = [1, 0]: S = p11 + R, K = [p11, p12] / S, P ← (I − K H) P.
            s = s11 + r[i]
            k1, k2 = s11 / s, s12 / s
            innovation = z[i] - f
            new[:, i] = f + k1 * innovation, rate[i] + k2 * innovation, k1 * r[i], k2 * r[i], s22 - k2 * s12
        elif valid[i]:  # the first finite sample since a (re)start: the filter starts at it
            new[:, i] = z[i], 0.0, r[i], 0.0, p_rate0[i]
        else:
            new[:, i] = f, rate[i], s11, s12, s22
    return new, valid
