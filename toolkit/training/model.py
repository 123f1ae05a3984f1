"""The policy and value networks: rsl-rl's MLPModel with the changes the force task needs.

- A configurable normaliser epsilon. rsl-rl normalises x as (x − mean) / (std + 0.01). The observation is in SI
  units, so Pz, Vz and the Δz history have spreads of 1e-5–1e-3 (m, m/s): with 0.01 added they reach the network at
  ~1 % of their spread, and PPO did not learn from them in short runs.
- A near-zero initial action mean (`_shrink_mean_head`).
"""

from __future__ import annotations

import torch
from rsl_rl.models import MLPModel
from rsl_rl.modules import EmpiricalNormalization
from torch import nn


class NormEpsMLPModel(MLPModel):
    """`MLPModel` with the normaliser epsilon in the observation's units and a near-zero initial action mean."""

    def __init__(self, *args, obs_normalization_eps: float = 1e-2, output_init_gain: float | None = None, **kwargs):
        super().__init__(*args, **kwargs)
        if self.obs_normalization:
            self.obs_normalizer = EmpiricalNormalization(self.obs_dim, eps=obs_normalization_eps)
        if output_init_gain is not None:
            self._shrink_mean_head(output_init_gain)

    def _shrink_mean_head(self, gain: float) -> None:
        """Start the policy mean near zero (Andrychowicz et al. 2021): a default-initialised last layer outputs
        ±0.5 of the Δz bound, a 50 mm/s drift that leaves the 0.5 N band within a few steps."""
        last = last_linear(self.mlp)
        rows = self.distribution.output_dim if self.distribution is not None else last.out_features
        with torch.no_grad():
            last.weight[:rows] *= gain
            last.bias[:rows] = 0.0


def last_linear(module: nn.Module) -> nn.Linear:
    """The last linear layer of `module`: an MLP's action-mean head."""
    return [m for m in module.modules() if isinstance(m, nn.Linear)][-1]
