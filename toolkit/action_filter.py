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


class _FirstOrderPerWorld:
    """One state per world, advanced by a first-order step of share 1 − exp(−dt/τ) each control step (τ = 0: all
    of it): the one shape both of the policy's output stages share."""

    def __init__(self, dt_s: float, time_constant_s: float):
        if not (math.isfinite(dt_s) and dt_s > 0 and math.isfinite(time_constant_s) and time_constant_s >= 0):
            raise ValueError(f"need dt_s > 0 and time_constant_s >= 0, got {dt_s!r}, {time_constant_s!r}")
        self.share = 1.0 if time_constant_s == 0 else -math.expm1(-dt_s / time_constant_s)
        self._state: np.ndarray | None = None

    def reset(self, mask: np.ndarray) -> None:
        """The masked worlds start from rest; the first reset or call sizes the state."""
        mask = np.asarray(mask, dtype=bool)
        if self._state is None or self._state.shape != mask.shape:
            self._state = np.zeros(mask.shape)
        self._state[mask] = 0.0

    def _held(self, dz_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(the input as float, the state sized to it), refusing another number of worlds."""
        dz = np.asarray(dz_m, dtype=float)
        if self._state is None:
            self._state = np.zeros(dz.shape)
        if self._state.shape != dz.shape:
            raise ValueError(f"the filter holds {self._state.shape} worlds, got Δz of shape {dz.shape}")
        return dz, self._state


class ActionFilter(_FirstOrderPerWorld):
    """y_k = y_{k−1} + α·(u_k − y_{k−1}) per world, α = 1 − exp(−dt/τ) (the exact first-order hold); τ = 0 passes u.
    The state is y, the Δz in flight."""

    def __call__(self, dz_m: np.ndarray) -> np.ndarray:
        """(N,) Δz in → (N,) smoothed Δz out [m]."""
        dz, y = self._held(dz_m)
        if self.share == 1.0:
            y[...] = dz  # exactly u: y + (u − y) can differ from u in the last bit
        else:
            y += self.share * (dz - y)
        return y.copy()


class CorrectionLeak(_FirstOrderPerWorld):
    """A residual correction's Δz u_k = c_k − p·D_{k−1}, D_k = D_{k−1} + u_k, p = 1 − exp(−dt/T), per world: the
    displacement D the correction has put into the arm decays back over T (T = 0 passes c). The state is D.

    Why: the base's PI answers a correction that keeps a small mean (a velocity the base must chase) only with a
    steady force error, since its integral is what moves its setpoint. 0.7 µm a step, 1.4 % of the correction's
    reach, holds a 0.26 N offset at 3800 N/m; one recipe-J run learned exactly that (docs/training.md). With the
    leak a steady c is a bounded displacement, which the base's integral removes: the correction shapes the response
    within T and cannot move the force it settles at.
    """

    def __init__(self, dt_s: float, time_constant_s: float):
        super().__init__(dt_s, time_constant_s)
        if time_constant_s == 0:
            self.share = 0.0  # no leak: nothing is pulled back

    def __call__(self, correction_m: np.ndarray) -> np.ndarray:
        """(N,) correction Δz in → (N,) Δz to add to the base's [m]."""
        c, displacement = self._held(correction_m)
        if self.share == 0.0:
            return c.copy()
        u = c - self.share * displacement
        displacement += u
        return u
