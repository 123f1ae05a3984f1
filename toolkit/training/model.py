"""rsl-rl's MLPModel with a configurable observation-normaliser epsilon.

rsl-rl normalises x as (x − mean) / (std + 0.01). The observation is in SI units, so Pz, Vz and the Δz history have
spreads of 1e-5–1e-3 (m, m/s): with 0.01 added they reach the network at ~1 % of their spread, and PPO did not learn
from them in short runs (a 150-iteration default run stayed at ~1 % of steps in band; with 1e-6 it reached ~13 %).
"""

from __future__ import annotations

from rsl_rl.models import MLPModel
from rsl_rl.modules import EmpiricalNormalization


class NormEpsMLPModel(MLPModel):
    """`MLPModel` whose normaliser adds `obs_normalization_eps` (in the observation's units) to the running std."""

    def __init__(self, *args, obs_normalization_eps: float = 1e-2, **kwargs):
        super().__init__(*args, **kwargs)
        if self.obs_normalization:
            self.obs_normalizer = EmpiricalNormalization(self.obs_dim, eps=obs_normalization_eps)
