"""The classical baselines by name: parameter model and controller class (the policy is loaded from a bundle)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydantic import ValidationError

from auscult.action_filter import CorrectionLeak

from auscult.config_io import validation_problems
from auscult.controllers.avic import AVICConfig, AVICController
from auscult.controllers.config import BaselineConfig
from auscult.controllers.context import ControllerContext, residual_dz
from auscult.controllers.explicit_force import ExplicitForceConfig, ExplicitForceController
from auscult.controllers.pi import PIConfig, PIController
from auscult.controllers.pi_feedforward import PIFeedforwardConfig, PIFeedforwardController
from auscult.env_config import ResidualConfig
from auscult.errors import ConfigError


@dataclass(frozen=True)
class Baseline:
    """One baseline: its parameter model, its controller class and a line for reports."""

    name: str
    config_cls: type[BaselineConfig]
    controller_cls: type
    summary: str

    def build(self, config: BaselineConfig, context: ControllerContext):
        return self.controller_cls(config, context)


BASELINES: dict[str, Baseline] = {b.name: b for b in (
    Baseline("pi_feedforward", PIFeedforwardConfig, PIFeedforwardController,
             "PI + predictive feed-forward of the surface over the latency"),
    Baseline("pi", PIConfig, PIController, "PI force control, gains from the nominal stiffness (docs/reference.md §2)"),
    Baseline("avic", AVICConfig, AVICController, "adaptive variable impedance control (Duan et al. 2018)"),
    Baseline("explicit_force", ExplicitForceConfig, ExplicitForceController,
             "explicit force control, constant tuned compensation (stand-in for Zhang et al. 2020's learned terms)"),
)}


def build_residual_base(residual: ResidualConfig, context: ControllerContext):
    """The base controller of a residual policy, its parameters validated (ConfigError, one line)."""
    baseline = BASELINES[residual.controller]
    try:
        config = baseline.config_cls(**residual.params)
    except ValidationError as exc:
        raise ConfigError("; ".join(validation_problems(exc, f"residual base {residual.controller}",
                                                        baseline.config_cls))) from None
    return baseline.build(config, context)


class ResidualSum:
    """A residual policy's Δz from its correction: the base controller's plus the correction through its leak,
    bounded. Training's env and the bundle's controller each hold one, so the base and the leak are built, reset and
    summed the same way in both."""

    def __init__(self, residual: ResidualConfig, context: ControllerContext, dt_s: float, bound_m: float):
        self.base = build_residual_base(residual, context)
        self.leak = CorrectionLeak(dt_s, residual.leak_s)
        self.bound_m = bound_m

    def reset(self, mask: np.ndarray) -> None:
        """The masked worlds' base starts afresh and holds none of the correction's displacement."""
        self.base.reset(mask)
        self.leak.reset(mask)

    def __call__(self, obs: np.ndarray, correction_m: np.ndarray) -> np.ndarray:
        return residual_dz(self.base, obs, self.leak(correction_m), self.bound_m)
