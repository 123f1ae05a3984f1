"""Per-step reward terms, returned separately so every term can be logged (Gymnasium's per-term info habit)."""

from __future__ import annotations

import numpy as np

from auscult.env_config import RewardConfig

PAPER_SUCCESS_BONUS = 20.0
"""μ in Zhang et al. 2023: reward per step inside the success band."""
PAPER_RANGE_PENALTY = 100.0
"""ν in Zhang et al. 2023: penalty (and episode end) when the agent leaves the allowed range."""


def compute_rewards(cfg: RewardConfig, force_n: np.ndarray, last_force_n: np.ndarray,
                    desired_force_n: np.ndarray) -> dict[str, np.ndarray]:
    """Reward terms from the true contact force; `total` excludes the termination penalty (applied on ends)."""
    error = force_n - desired_force_n
    success = (np.abs(error) <= cfg.success_band_n).astype(float)
    rate = np.abs(force_n - last_force_n)
    n = force_n.shape[0]
    if cfg.kind == "paper":
        terms = {
            "success": PAPER_SUCCESS_BONUS * success,
            "force": 1.0 - np.abs(error) - 0.1 * rate,
            "termination_penalty": np.full(n, PAPER_RANGE_PENALTY),
        }
        terms["total"] = terms["success"] + terms["force"]
        return terms
    force = np.exp(-((error / cfg.fine_scale_n) ** 2)) + cfg.coarse_weight * np.exp(-((error / cfg.coarse_scale_n) ** 2))
    smooth = -cfg.force_rate_weight_per_n * rate
    terms = {
        "success": cfg.success_bonus * success,
        "force": force,
        "smoothness": smooth,
        "termination_penalty": np.full(n, cfg.termination_penalty),
    }
    # Clipped at zero so that no step is worth less than ending the episode.
    terms["total"] = np.maximum(terms["success"] + force + smooth, 0.0)
    return terms
