"""What a real wrist F/T sensor does to the true wrench, for N environments at the control rate.

The UR5e's built-in sensor has noise and bias of the order of the 5 N target (docs/reference.md §7), reads through a
filter and arrives late; a policy trained on the true wrench meets none of that until the real arm. Input is the true
wrench already in the tool frame and tool-weight compensated (Fx, Fy, Fz in N, Tx, Ty, Tz in N·m), i.e. what a zeroed
ideal sensor would read.

Model, in this order for each control step of dt_s:
1. first-order low-pass, y ← y + α·(x − y) with the exact discretisation α = 1 − exp(−2π·bandwidth_hz·dt_s),
   computed as y ← x + exp(−2π·bandwidth_hz·dt_s)·(y − x) so that bandwidth_hz = inf passes x through bit-exactly;
2. delay by latency_s rounded to whole control steps (halves up), through a ring buffer shared by the batch with a
   per-environment read offset;
3. add bias_n + drift_n_per_s·t on the tool-z force, t the time since reset of the sample returned by the k-th step
   after reset being k·dt_s, then white Gaussian noise (force_noise_n on forces, torque_noise_nm on torques).
Bias and drift are added after the delay because they belong to the read-out, not to the measured physics.
NaN in the true wrench passes through (until the next reset) so the environment's own check sees it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auscult.sim.batch_params import finite_and, freeze_validated_arrays
from auscult.compiled import kernel
from auscult.errors import ConfigError

FORCE_Z = 2
"""Index of the tool-z force in a (Fx, Fy, Fz, Tx, Ty, Tz) wrench: the contact-normal axis that bias and drift hit."""


@dataclass(frozen=True, eq=False)
class SensorParams:
    """Per-environment sensor imperfections, each an (N,) array (read-only float copies are stored)."""

    force_noise_n: np.ndarray
    torque_noise_nm: np.ndarray
    bias_n: np.ndarray
    drift_n_per_s: np.ndarray
    bandwidth_hz: np.ndarray
    latency_s: np.ndarray

    def __post_init__(self) -> None:
        non_negative = finite_and(lambda a: a >= 0)
        freeze_validated_arrays(self, {
            "force_noise_n": (non_negative, "finite and >= 0"),
            "torque_noise_nm": (non_negative, "finite and >= 0"),
            "bias_n": (np.isfinite, "finite"),
            "drift_n_per_s": (np.isfinite, "finite"),
            "bandwidth_hz": (lambda a: a > 0, "> 0 (inf for no filter)"),
            "latency_s": (non_negative, "finite and >= 0"),
        })

    @classmethod
    def ideal(cls, n: int) -> SensorParams:
        """A perfect sensor: no noise, bias, drift, filtering or latency (the paper's simulated sensor)."""
        zeros = np.zeros(n)
        return cls(force_noise_n=zeros, torque_noise_nm=zeros, bias_n=zeros, drift_n_per_s=zeros,
                   bandwidth_hz=np.full(n, np.inf), latency_s=zeros)


def _whole_steps(duration_s: np.ndarray | float, dt_s: float) -> np.ndarray:
    """Round a duration to whole control steps, halves up (np.rint would round 2.5 steps down)."""
    return np.floor(np.asarray(duration_s, dtype=float) / dt_s + 0.5).astype(int)


class BatchSensorModel:
    """Measured wrench for n environments stepped every dt_s; an ideal sensor until the first reset."""

    def __init__(self, n: int, dt_s: float, max_latency_s: float = 0.02):
        if not (dt_s > 0 and max_latency_s >= 0):
            raise ValueError(f"BatchSensorModel: need dt_s > 0 and max_latency_s >= 0, got {dt_s}, {max_latency_s}")
        self.n = n
        self.dt_s = dt_s
        self.max_latency_steps = int(_whole_steps(max_latency_s, dt_s))
        self._buffer = np.zeros((self.max_latency_steps + 1, n, 6))  # slot-major: each write is contiguous
        self._head = 0  # slot of the newest filtered sample, shared by all environments
        self._filtered = np.zeros((n, 6))
        self._decay = np.zeros(n)  # 1 − α
        self._latency_steps = np.zeros(n, dtype=int)
        self._noise_std = np.zeros((n, 6))
        self._bias_n = np.zeros(n)
        self._drift_n_per_s = np.zeros(n)
        self._time_s = np.zeros(n)
        self.clean = np.zeros((n, 6))
        """The last step's reading without its noise: what a zeroing that averages many samples would take."""

    @property
    def latency_steps(self) -> np.ndarray:
        """Observation delay per environment (N,), in control steps."""
        return self._latency_steps.copy()

    def reset(self, mask: np.ndarray, params: SensorParams, initial_wrench: np.ndarray) -> None:
        """Re-arm the masked environments with new params; filter and delay line start full of initial_wrench.

        params and initial_wrench (N, 6) are full-batch; only masked rows are read, the others are untouched.
        """
        mask = np.asarray(mask, dtype=bool)
        initial_wrench = np.asarray(initial_wrench, dtype=float)
        if mask.shape != (self.n,) or params.bias_n.shape != (self.n,) or initial_wrench.shape != (self.n, 6):
            raise ValueError(f"reset: need mask ({self.n},), params ({self.n},), initial_wrench ({self.n}, 6); got "
                             f"{mask.shape}, {params.bias_n.shape}, {initial_wrench.shape}")
        m = np.flatnonzero(mask)
        steps = _whole_steps(params.latency_s[m], self.dt_s)
        if np.any(steps > self.max_latency_steps):
            raise ConfigError(f"SensorParams.latency_s: {params.latency_s[m].max()} s exceeds this model's "
                              f"max_latency_s ({self.max_latency_steps} steps of {self.dt_s} s); build the "
                              f"BatchSensorModel with a larger max_latency_s")
        self._latency_steps[m] = steps
        self._decay[m] = np.exp(-2.0 * np.pi * params.bandwidth_hz[m] * self.dt_s)
        self._noise_std[m, :3] = params.force_noise_n[m, None]
        self._noise_std[m, 3:] = params.torque_noise_nm[m, None]
        self._bias_n[m] = params.bias_n[m]
        self._drift_n_per_s[m] = params.drift_n_per_s[m]
        self._filtered[m] = initial_wrench[m]
        self._buffer[:, m] = initial_wrench[m]
        self._time_s[m] = 0.0

    def step(self, true_wrench: np.ndarray, unit_noise: np.ndarray) -> np.ndarray:
        """One control step: true wrench (N, 6) in, measured (N, 6) out (low-pass → delay → bias, drift, noise)."""
        if true_wrench.shape != (self.n, 6) or np.shape(unit_noise) != (self.n, 6):
            raise ValueError(f"step: true_wrench and unit_noise must have shape ({self.n}, 6), got "
                             f"{true_wrench.shape} and {np.shape(unit_noise)}")
        self._head = (self._head + 1) % self._buffer.shape[0]
        measured = np.empty((self.n, 6))
        _step(self._head, self.dt_s, np.ascontiguousarray(true_wrench, dtype=float),
              np.ascontiguousarray(unit_noise, dtype=float), self._filtered, self._decay, self._buffer,
              self._latency_steps, self._noise_std, self._bias_n, self._drift_n_per_s, self._time_s, self.clean,
              measured)
        return measured


@kernel
def _step(head, dt_s, true_wrench, unit_noise, filtered, decay, buffer, latency_steps, noise_std, bias_n,
          drift_n_per_s, time_s, clean, measured):
    """`BatchSensorModel.step` for every environment, into `measured` (and `clean`, the same without noise)."""
    slots = buffer.shape[0]
    for i in range(true_wrench.shape[0]):
        for k in range(6):
            filtered[i, k] = (filtered[i, k] - true_wrench[i, k]) * decay[i] + true_wrench[i, k]
            buffer[head, i, k] = filtered[i, k]
        time_s[i] += dt_s
        delayed = buffer[(head - latency_steps[i]) % slots, i]
        for k in range(6):
            clean[i, k] = delayed[k]
        clean[i, FORCE_Z] += bias_n[i] + drift_n_per_s[i] * time_s[i]
        for k in range(6):
            measured[i, k] = clean[i, k] + noise_std[i, k] * unit_noise[i, k]
