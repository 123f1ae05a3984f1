"""Typed parameters of the classical baselines, with the range each one is tuned over.

Every parameter is a field with its unit in its name and a `TuneRange` in its metadata: the range the fair tuning
(`auscult tune-baselines`, auscult.evaluation.tuning) draws candidates from. Defaults are the designed values, each
derived in its field's description; the tuned values live in evaluation/configs/baselines.yaml with how they were
obtained.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
from pydantic import BaseModel, ConfigDict


@dataclass(frozen=True)
class TuneRange:
    """Closed range a tuned parameter's candidates are drawn from (log-uniform, or uniform when log is False)."""

    low: float
    high: float
    log: bool = True

    def __post_init__(self) -> None:
        if not (self.low < self.high and (not self.log or self.low > 0)):
            raise ValueError(f"TuneRange: need low < high (and low > 0 when log), got {self}")

    def from_unit(self, u: float) -> float:
        """Map u in [0, 1] onto the range."""
        if self.log:
            return float(math.exp(math.log(self.low) + u * (math.log(self.high) - math.log(self.low))))
        return float(self.low + u * (self.high - self.low))

    def to_unit(self, value: float) -> float:
        """Inverse of `from_unit`, clipped to [0, 1]."""
        if self.log:
            u = (math.log(max(value, self.low)) - math.log(self.low)) / (math.log(self.high) - math.log(self.low))
        else:
            u = (value - self.low) / (self.high - self.low)
        return float(np.clip(u, 0.0, 1.0))


class BaselineConfig(BaseModel):
    """Base of the baselines' parameter models: strict, frozen, finite, unknown keys refused."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    @classmethod
    @functools.cache
    def search_space(cls) -> Mapping[str, TuneRange]:
        """The tuned fields and their ranges, in declaration order."""
        space = {name: next((m for m in field.metadata if isinstance(m, TuneRange)), None)
                 for name, field in cls.model_fields.items()}
        return MappingProxyType({name: r for name, r in space.items() if r is not None})
