"""The learned controller: a policy bundle run by onnxruntime, with no torch or training code."""

from __future__ import annotations

import numpy as np

from auscult.action_filter import ActionFilter
from auscult.controllers.bundle import PolicyBundle


class PolicyController:
    """A feed-forward policy bundle as a pipeline stage; its memory is the observation's own history terms and the
    action filter it was trained with (the manifest's `action.filter_time_constant_s`)."""

    name = "ppo"

    def __init__(self, bundle: PolicyBundle):
        self.bundle = bundle
        manifest = bundle.manifest
        self.action_filter = ActionFilter(1.0 / manifest.control_rate_hz, manifest.action.filter_time_constant_s)

    def reset(self, mask: np.ndarray) -> None:
        """The masked worlds' action filters start from rest."""
        self.action_filter.reset(mask)

    def act(self, obs: np.ndarray) -> np.ndarray:
        return self.action_filter(np.atleast_1d(self.bundle.act(np.atleast_2d(obs))))
