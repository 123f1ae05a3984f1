"""A first-order low-pass on the policy's Δz: part of the policy's output processing, trained with and deployed with.

A policy's Δz changes from one 2 ms step to the next with its inputs, and the stiff servo passes that step-to-step
jitter into the chest as 10–250 Hz force ripple: with the first shipped policy (no filter) 76 % of the true force
error's power lay above 10 Hz, with the F/T noise on or off. A few milliseconds of smoothing removes most of it for
a few milliseconds of lag, which the policy learns around because the filter is inside the training loop (the
Δz history in the observation is what left the filter).
"""

from __future__ import annotations

import math

import numpy as np


class ActionFilter:
    """y_k = y_{k−1} + α·(u_k − y_{k−1}) per world, α = 1 − exp(−dt/τ) (the exact first-order hold); τ = 0 passes u."""

    def __init__(self, dt_s: float, time_constant_s: float):
        if not (math.isfinite(dt_s) and dt_s > 0 and math.isfinite(time_constant_s) and time_constant_s >= 0):
            raise ValueError(f"need dt_s > 0 and time_constant_s >= 0, got {dt_s!r}, {time_constant_s!r}")
        self.alpha = 1.0 if time_constant_s == 0 else -math.expm1(-dt_s / time_constant_s)
        self._y: np.ndarray | None = None

    def reset(self, mask: np.ndarray) -> None:
        """The masked worlds start from rest (no Δz in flight); the first reset or call sizes the filter."""
        mask = np.asarray(mask, dtype=bool)
        if self._y is None or self._y.shape != mask.shape:
            self._y = np.zeros(mask.shape)
        self._y[mask] = 0.0

    def __call__(self, dz_m: np.ndarray) -> np.ndarray:
        """(N,) Δz in → (N,) smoothed Δz out [m]."""
        dz = np.asarray(dz_m, dtype=float)
        if self._y is None:
            self._y = np.zeros(dz.shape)
        if self._y.shape != dz.shape:
            raise ValueError(f"the filter holds {self._y.shape} worlds, got Δz of shape {dz.shape}")
        if self.alpha == 1.0:
            self._y[...] = dz  # exactly u: y + (u − y) can differ from u in the last bit
        else:
            self._y += self.alpha * (dz - self._y)
        return self._y.copy()


class CorrectionLeak:
    """A residual correction's Δz u_k = c_k − (1 − a)·D_{k−1}, D_k = D_{k−1} + u_k, a = exp(−dt/T), per world: the
    displacement D the correction has put into the arm decays back over T (T = 0 passes c).

    Why: the base's PI answers a correction that keeps a small mean (a velocity the base must chase) only with a
    steady force error, since its integral is what moves its setpoint. 0.7 µm a step, 1.4 % of the correction's
    reach, holds a 0.26 N offset at 3800 N/m; one recipe-J run learned exactly that (docs/training.md). With the
    leak a steady c is a bounded displacement, which the base's integral removes: the correction shapes the response
    within T and cannot move the force it settles at.
    """

    def __init__(self, dt_s: float, time_constant_s: float):
        if not (math.isfinite(dt_s) and dt_s > 0 and math.isfinite(time_constant_s) and time_constant_s >= 0):
            raise ValueError(f"need dt_s > 0 and time_constant_s >= 0, got {dt_s!r}, {time_constant_s!r}")
        self.pull = 0.0 if time_constant_s == 0 else -math.expm1(-dt_s / time_constant_s)
        self._displacement_m: np.ndarray | None = None

    def reset(self, mask: np.ndarray) -> None:
        """The masked worlds start with none of the correction's displacement in the arm."""
        mask = np.asarray(mask, dtype=bool)
        if self._displacement_m is None or self._displacement_m.shape != mask.shape:
            self._displacement_m = np.zeros(mask.shape)
        self._displacement_m[mask] = 0.0

    def __call__(self, correction_m: np.ndarray) -> np.ndarray:
        """(N,) correction Δz in → (N,) Δz to add to the base's [m]."""
        c = np.asarray(correction_m, dtype=float)
        if self.pull == 0.0:
            return c.copy()
        if self._displacement_m is None:
            self._displacement_m = np.zeros(c.shape)
        if self._displacement_m.shape != c.shape:
            raise ValueError(f"the leak holds {self._displacement_m.shape} worlds, got Δz of shape {c.shape}")
        u = c - self.pull * self._displacement_m
        self._displacement_m += u
        return u
