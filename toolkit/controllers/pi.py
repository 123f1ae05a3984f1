"""PI force control with gains designed from the nominal contact stiffness (docs/reference.md §2).

On a spring surface f = k_e·(x_e − x) a position command x_cmd = x_0 + K_p·e + K_i·∫e (e = f − f_d, positive when
pressing too hard, so the tool rises) closes a force loop whose pole is k_e·K_i / (1 + k_e·K_p). The design picks that
pole and the dimensionless proportional share k̂·K_p, and solves for the gains with the nominal stiffness k̂:

    K_p = kp_stiffness_ratio / k̂,   K_i = force_pole_rad_per_s · (1 + kp_stiffness_ratio) / k̂.

Run in velocity form, Δz_k = K_p·(e_k − e_{k−1}) + K_i·dt·e_k, so a Δz clipped to the action bound never winds up
an integrator. e is the Kalman-filtered force from the observation. With feedback only the peak error against the
breathing is ≈ k_e·α·ω_b/√(ω_f² + ω_b²) (docs/reference.md §2): ±0.5 N at 3800 N/m, ±1 cm, T = 4 s would need
ω_f ≈ 120 rad/s, far beyond what a loop with ≈ 45 ms of delay keeps stable. This is the feedback-only reference.
"""

from __future__ import annotations

from typing import Annotated

import numpy as np
from pydantic import Field

from auscult.controllers.config import BaselineConfig, TuneRange
from auscult.controllers.context import ControllerContext, ForceReading, bounded_dz


class PIConfig(BaselineConfig):
    """Closed-loop design of the PI force loop."""

    force_pole_rad_per_s: Annotated[float, Field(gt=0, description=(
        "closed-loop force pole k̂·K_i/(1 + k̂·K_p) [rad/s]; designed 18: 45° phase margin of an integral loop "
        "behind ≈ 43 ms (35 ms servo + sensing, filter and smoothing), ω = (π/4)/0.043 s")), TuneRange(3.0, 60.0)] = 18.0
    kp_stiffness_ratio: Annotated[float, Field(ge=0, description=(
        "k̂·K_p, the proportional share of the loop [-]; designed 0.03: a small lead (0.1 already rings the "
        "arm–contact mode near 40 Hz in this model)")), TuneRange(0.002, 0.3)] = 0.03


class PIController:
    """PI force control on the filtered force (see the module docstring)."""

    name = "pi"
    still_surface_rmse_n = 0.3
    """Documented error: RMSE of the true force with the designed gains on a still 3800 N/m surface, 0.3 N F/T noise,
    35 ms latency (measured ≈ 0.17 N; tests/test_eval_baselines.py)."""

    def __init__(self, config: PIConfig, context: ControllerContext):
        self.config = config
        self.context = context
        self._view = context.view
        k = context.nominal_stiffness_n_per_m
        self.kp_m_per_n = config.kp_stiffness_ratio / k
        self.ki_m_per_n_s = config.force_pole_rad_per_s * (1.0 + config.kp_stiffness_ratio) / k
        self._last_error_n = np.full(context.num_worlds, np.nan)

    def reset(self, mask: np.ndarray) -> None:
        self._last_error_n[np.asarray(mask, dtype=bool)] = np.nan

    def act(self, obs: np.ndarray) -> np.ndarray:
        e = ForceReading(self._view, obs).excess_n
        last = np.where(np.isnan(self._last_error_n), e, self._last_error_n)
        self._last_error_n = e
        dz = self.kp_m_per_n * (e - last) + self.ki_m_per_n_s * self.context.control_dt_s * e
        return bounded_dz(dz, self.context.action_bound_m)
