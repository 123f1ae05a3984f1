"""The classical baselines by name: parameter model and controller class (the policy is loaded from a bundle)."""

from __future__ import annotations

from dataclasses import dataclass

from pydantic import ValidationError

from auscult.config_io import validation_problems
from auscult.controllers.avic import AVICConfig, AVICController
from auscult.controllers.config import BaselineConfig
from auscult.controllers.context import ControllerContext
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
