"""What a classical baseline may know besides the observation: robot facts a deployment would configure.

A baseline sees the actor observation (as the policy does) plus this context, all of it known before the patient is
touched: the control period and Δz bound, the nominal contact stiffness its gains are designed for (the paper's
3800 N/m, in series with the spring mount when one is fitted — never the patient's true stiffness) and the robot's
measured command latency (the UR5e's ≈ 35 ms, docs/reference.md §7). Per-world fields are (N,) arrays so one controller
object can drive a batch of worlds with different mounts or latencies.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auscult.controllers.base import ObservationView
from auscult.env_config import EnvConfig
from auscult.observations import ObservationTerm, actor_terms
from auscult.randomization import RandomizationConfig

REFERENCE_STIFFNESS_N_PER_M = RandomizationConfig.specs()["stiffness_n_per_m"].nominal
"""The paper's training stiffness (3800 N/m): the baselines' gains in N/m-dependent units are tuned at it."""


@dataclass(frozen=True)
class ControllerContext:
    """Robot facts for N worlds; see the module docstring."""

    control_dt_s: float
    action_bound_m: float
    terms: tuple[ObservationTerm, ...]
    nominal_stiffness_n_per_m: np.ndarray
    latency_s: np.ndarray
    """(N,) [s]; where each episode is a new arm (training), the owner writes the new values in place before
    resetting those worlds, and the controllers re-read them at the reset."""

    @classmethod
    def uniform(cls, n: int, control_dt_s: float = 0.002, action_bound_m: float = 0.0002, history_len: int = 25,
                history_stride: int = 4, nominal_stiffness_n_per_m: float = REFERENCE_STIFFNESS_N_PER_M,
                latency_s: float = 0.035) -> ControllerContext:
        """The same facts for all n worlds."""
        return cls(control_dt_s, action_bound_m, actor_terms(history_len, history_stride, control_dt_s),
                   np.full(n, float(nominal_stiffness_n_per_m)), np.full(n, float(latency_s)))

    @classmethod
    def for_env(cls, env_config: EnvConfig, latency_s: np.ndarray,
                mount_stiffness_n_per_m: float | None) -> ControllerContext:
        """N worlds of one env configuration (control period, Δz bound, observation layout; the nominal stiffness in
        series with the mount's, None: no mount), each told its own latency."""
        latency_s = np.array(latency_s, dtype=float)
        nominal = series_stiffness_n_per_m(REFERENCE_STIFFNESS_N_PER_M, mount_stiffness_n_per_m)
        return cls(env_config.control_dt_s, env_config.action_bound_m, env_config.actor_terms(),
                   np.full(latency_s.shape, nominal), latency_s)

    @property
    def num_worlds(self) -> int:
        return int(self.nominal_stiffness_n_per_m.shape[0])

    @property
    def view(self) -> ObservationView:
        return ObservationView(self.terms)

    @property
    def stiffness_ratio(self) -> np.ndarray:
        """Reference over nominal stiffness (N,): 1 on the bare skin; scales force-to-position gains tuned at the
        reference so the loop gain stays the same behind a soft spring mount (gain scheduling on a known fact)."""
        return REFERENCE_STIFFNESS_N_PER_M / self.nominal_stiffness_n_per_m


def series_stiffness_n_per_m(skin_n_per_m: float, mount_n_per_m: float | None) -> float:
    """Contact stiffness seen by the flange: the skin alone, or in series with the spring mount."""
    if mount_n_per_m is None:
        return skin_n_per_m
    return skin_n_per_m * mount_n_per_m / (skin_n_per_m + mount_n_per_m)


class ForceReading:
    """Pressing-positive force, its rate and the desired force read from the observation (N,) each."""

    def __init__(self, view: ObservationView, obs: np.ndarray):
        self.force_n = -view(obs, "force_z_n")  # the observation's Fz is negative when pressing
        self.rate_n_per_s = view(obs, "force_rate_n_per_s")
        self.desired_n = view(obs, "desired_force_n")

    @property
    def excess_n(self) -> np.ndarray:
        """Force above the desired force: positive means pressing too hard, so the tool should rise."""
        return self.force_n - self.desired_n


def bounded_dz(dz_m: np.ndarray, bound_m: float) -> np.ndarray:
    """Clip a Δz to the action bound (the supervisor treats anything beyond its step limit as a fault); NaN stays.
    Two ufuncs, not np.clip, whose Python dispatch costs ~8 µs a call on one arm's (1,) array."""
    return np.minimum(np.maximum(dz_m, -bound_m), bound_m)


def residual_dz(base, obs: np.ndarray, correction_m: np.ndarray, bound_m: float) -> np.ndarray:
    """A residual policy's Δz: its base controller's plus the correction, bounded. A base that learns from what the
    arm was sent (`observe_sent`: the identifying `pi_feedforward`'s latency fit) is told the sum, not its own."""
    dz = bounded_dz(base.act(obs) + correction_m, bound_m)
    observe = getattr(base, "observe_sent", None)
    if observe is not None:
        observe(dz)
    return dz
