"""Resolves `randomize=` plus keyword overrides into one validated RandomizationConfig."""

from __future__ import annotations

from pathlib import Path

from auscult.randomization import RandomizationConfig, load_randomization

SHORT_NAMES = {
    "stiffness": "stiffness_n_per_m",
    "damping": "skin_damping_n_s_per_m",
    "period": "period_s",
    "amplitude": "amplitude_m",
    "noise": "ft_force_noise_n",
    "latency": "command_latency_s",
    "dead_time": "servo_dead_time_fraction",
    "second_order": "servo_second_order_share",
    "zeta": "servo_damping_ratio",
    "tilt": "surface_tilt_deg",
    "desired_force": "desired_force_n",
}
"""Convenience aliases for the parameters people pin most; any full field name works too."""


def resolve_randomization(randomize: str | Path | RandomizationConfig, **overrides: float) -> RandomizationConfig:
    """A preset name, YAML path or config, with the named parameters pinned (aliases in SHORT_NAMES)."""
    cfg = randomize if isinstance(randomize, RandomizationConfig) else load_randomization(randomize)
    if not overrides:
        return cfg
    return cfg.pinned(**{SHORT_NAMES.get(k, k): v for k, v in overrides.items()})
