"""Explicit force control with compensation terms (Zhang, Xiao, Zou et al., IJPEM 2020).

    e_k = f_e − f_d,   Δ_k = k_p·e_k + k_d·ė_k + δ·sgn(ė_k) + ς·sgn(e_k),   Δy_k = Δy_{k−1} + Δ_k

along the outward normal (docs/reference.md §2), so Δ_k is this step's Δz. f_e is the Kalman-filtered force and ė_k its
filtered rate (both from the observation).

How the compensation is set — honestly: in the original paper δ_k and ς_k are learned online by reinforcement
learning. Here they are constants, tuned with the same budget and on the same scenarios as every other baseline
(`auscult tune-baselines`); the values and how they were chosen are in evaluation/configs/baselines.yaml. This is a
stand-in for, not a reproduction of, the learned compensation.

Behind a spring mount every term is scaled by k_ref/k̂ so its effect on the force is the one tuned on the bare skin.
"""

from __future__ import annotations

from typing import Annotated

import numpy as np
from pydantic import Field

from auscult.controllers.config import BaselineConfig, TuneRange
from auscult.controllers.context import ControllerContext, ForceReading, bounded_dz


class ExplicitForceConfig(BaselineConfig):
    """Gains and (constant) compensation terms, per control step."""

    kp_m_per_n: Annotated[float, Field(ge=0, description=(
        "k_p, Δz per N of force error per step [m/N]; designed 9.5e-6: integral force loop k·k_p/dt = 18 rad/s "
        "at 3800 N/m (45° phase margin behind ≈ 43 ms)")), TuneRange(1e-6, 4e-5)] = 9.5e-6
    kd_m_s_per_n: Annotated[float, Field(ge=0, description=(
        "k_d, Δz per N/s of force rate per step [m·s/N]; designed 1.6e-8: proportional force gain k·k_d/dt = "
        "0.03, the PI baseline's share")), TuneRange(1e-9, 1e-6)] = 1.6e-8
    rate_compensation_m: Annotated[float, Field(ge=0, description=(
        "δ, Δz per step along sgn(ė) [m]; designed 2e-7 (0.1 mm/s): a small push against the force's trend")),
        TuneRange(0.0, 3e-6, log=False)] = 2e-7
    error_compensation_m: Annotated[float, Field(ge=0, description=(
        "ς, Δz per step along sgn(e) [m]; designed 2e-7 (0.1 mm/s): a small constant-speed correction")),
        TuneRange(0.0, 3e-6, log=False)] = 2e-7


class ExplicitForceController:
    """Explicit force control with constant compensation (see the module docstring)."""

    name = "explicit_force"
    still_surface_rmse_n = 0.3
    """Documented error with the designed values on a still 3800 N/m surface, 0.3 N noise, 35 ms (measured ≈ 0.14 N)."""

    def __init__(self, config: ExplicitForceConfig, context: ControllerContext):
        self.config = config
        self.context = context
        self._view = context.view
        self._scale = context.stiffness_ratio

    def reset(self, mask: np.ndarray) -> None:
        """Stateless: the accumulated Δy is the setpoint the supervisor holds."""

    def act(self, obs: np.ndarray) -> np.ndarray:
        c = self.config
        reading = ForceReading(self._view, obs)
        e, de = reading.excess_n, reading.rate_n_per_s
        dz = (c.kp_m_per_n * e + c.kd_m_s_per_n * de + c.rate_compensation_m * np.sign(de)
              + c.error_compensation_m * np.sign(e))
        return bounded_dz(dz * self._scale, self.context.action_bound_m)
