"""Adaptive variable impedance control (Duan, Gan, Chen, Dai, Robotics and Autonomous Systems 102, 2018).

Impedance with zero stiffness on the offset e = x_c − x_r of the command from a reference held at the contact-onset
height, along the outward normal (up):

    f_e − f_d = m·ë + (b + Δb)·ė,   Δb·ė = b·Φ(t),   Φ(t) = Φ(t − λ) + σ·(f_d(t − λ) − f_e(t − λ)) / b

with λ the control period and σ the update rate (docs/reference.md §2). b·Φ is integrated directly (dividing by ė spikes
near ė = 0). Each step: bΦ ← bΦ + σ·(f_d − f_e)_{k−1}; ë = (f_e − f_d − b·ė − bΦ)/m; ė ← ė + ë·dt; Δz = ė·dt.
f_e is the Kalman-filtered force. Reproductions use m = 1, b = 10…40, σ = 0.01…0.2 without a servo delay; behind the
UR's 35 ms the force loop's crossover k/b must stay below ≈ 20 rad/s, hence the larger designed damping.

Behind a spring mount m and b are scaled by k̂/k_ref (nominal over reference stiffness) so the loop gain k̂/b is the
one the tuning chose on the bare skin.
"""

from __future__ import annotations

from typing import Annotated

import numpy as np
from pydantic import Field

from auscult.controllers.config import BaselineConfig, TuneRange
from auscult.controllers.context import ControllerContext, ForceReading, bounded_dz


class AVICConfig(BaselineConfig):
    """Target impedance and adaptation rate."""

    mass_kg: Annotated[float, Field(gt=0, description=(
        "target impedance mass m [kg]; designed 1 (the reproductions' value): with b = 200 the velocity follows "
        "the force in m/b = 5 ms")), TuneRange(0.1, 10.0)] = 1.0
    damping_n_s_per_m: Annotated[float, Field(gt=0, description=(
        "target impedance damping b at the reference stiffness [N·s/m]; designed 200: force-loop crossover "
        "k/b = 3800/200 = 19 rad/s, 45° phase margin behind ≈ 43 ms")), TuneRange(40.0, 2000.0)] = 200.0
    update_rate: Annotated[float, Field(gt=0, description=(
        "σ, adaptation rate of b·Φ per control step [-]; designed 0.005: the adaptive integral's corner "
        "√(k·σ/(b·λ)) ≈ 7 rad/s, below the force-loop crossover")), TuneRange(1e-4, 0.1)] = 0.005


class AVICController:
    """Adaptive variable impedance control (see the module docstring)."""

    name = "avic"
    still_surface_rmse_n = 0.15
    """Documented error with the designed values on a still 3800 N/m surface, 0.3 N noise, 35 ms (measured ≈ 0.06 N)."""

    def __init__(self, config: AVICConfig, context: ControllerContext):
        self.config = config
        self.context = context
        self._view = context.view
        n = context.num_worlds
        scale = 1.0 / context.stiffness_ratio
        self.mass_kg = config.mass_kg * scale
        self.damping_n_s_per_m = config.damping_n_s_per_m * scale
        self._velocity_m_per_s = np.zeros(n)
        self._b_phi_n = np.zeros(n)
        self._last_shortfall_n = np.zeros(n)

    def reset(self, mask: np.ndarray) -> None:
        mask = np.asarray(mask, dtype=bool)
        self._velocity_m_per_s[mask] = 0.0
        self._b_phi_n[mask] = 0.0
        self._last_shortfall_n[mask] = 0.0

    def act(self, obs: np.ndarray) -> np.ndarray:
        dt = self.context.control_dt_s
        excess = ForceReading(self._view, obs).excess_n  # f_e − f_d
        self._b_phi_n = self._b_phi_n + self.config.update_rate * self._last_shortfall_n
        self._last_shortfall_n = -excess  # f_d − f_e, used one period later (λ)
        # An unstable parameter set (a tuning candidate, say) diverges to inf, then NaN: the action bound clips the
        # one and the supervisor refuses the other (CONTROLLER_INVALID) and retracts, the outcome to measure.
        with np.errstate(over="ignore", invalid="ignore"):
            accel = (excess - self.damping_n_s_per_m * self._velocity_m_per_s - self._b_phi_n) / self.mass_kg
            self._velocity_m_per_s = self._velocity_m_per_s + accel * dt
        return bounded_dz(self._velocity_m_per_s * dt, self.context.action_bound_m)
