"""The learned controller: a policy bundle run by onnxruntime, with no torch or training code."""

from __future__ import annotations

import numpy as np

from auscult.training.bundle import PolicyBundle


class PolicyController:
    """A feed-forward policy bundle as a pipeline stage; its memory is the observation's own history terms."""

    name = "ppo"

    def __init__(self, bundle: PolicyBundle):
        self.bundle = bundle

    def reset(self, mask: np.ndarray) -> None:
        """Stateless: the history lives in the observation."""

    def act(self, obs: np.ndarray) -> np.ndarray:
        return np.atleast_1d(self.bundle.act(np.atleast_2d(obs)))
