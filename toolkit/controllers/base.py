"""The controller stage of the pipeline: actor observation in, Δz out, for N worlds (or one robot) at once.

Every controller — the PPO policy and each classical baseline — sees exactly what the deployed policy sees (the
actor observation of auscult.observations), so a comparison never gives one of them privileged information, and the
deploy runtime can run any of them. The supervisor, not the controller, decides whether the Δz is used.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from auscult.observations import ObservationTerm


class Controller(Protocol):
    """One pipeline stage: `act` is called once per control step with every world's observation."""

    name: str

    def reset(self, mask: np.ndarray) -> None:
        """Forget the internal state (integrators, estimators) of the masked worlds: a new episode starts."""

    def act(self, obs: np.ndarray) -> np.ndarray:
        """(N, D) actor observation → (N,) Δz for this control step [m]."""


def online_estimates(controller: Controller, world: int = 0) -> dict[str, float]:
    """One world's `online_estimates()` (name → value, the unit in the name), for a controller that identifies
    something while it runs (the identifying `pi_feedforward`); {} for one that does not."""
    report = getattr(controller, "online_estimates", None)
    return {} if report is None else {name: float(values[world]) for name, values in report().items()}


class ObservationView:
    """Named slices of the actor observation, so controllers never hard-code column numbers."""

    def __init__(self, terms: tuple[ObservationTerm, ...]):
        self._slices: dict[str, slice] = {}
        start = 0
        for term in terms:
            self._slices[term.name] = slice(start, start + term.size)
            start += term.size
        self.size = start

    @property
    def slices(self) -> dict[str, slice]:
        """Each term's columns, by name."""
        return dict(self._slices)

    def __call__(self, obs: np.ndarray, name: str) -> np.ndarray:
        """The named term: (N,) for one-column terms, (N, size) otherwise."""
        block = obs[:, self._slices[name]]
        return block[:, 0] if block.shape[1] == 1 else block
