"""The learned controller: a policy bundle run by onnxruntime, with no torch or training code."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from auscult.action_filter import ActionFilter
from auscult.controllers.base import ObservationView
from auscult.controllers.bundle import DEFAULT_BUNDLE_DIR, BundleManifest, PolicyBundle, load_bundle
from auscult.controllers.context import ControllerContext
from auscult.controllers.registry import ResidualSum
from auscult.env_config import EnvConfig
from auscult.robots import load_robot


class PolicyController:
    """A feed-forward policy bundle as a pipeline stage; its memory is the observation's own history terms and the
    action filter it was trained with (the manifest's `action.filter_time_constant_s`). A residual bundle
    (`action.residual_on`) adds its Δz to its base controller's, which needs the robot facts a baseline is told."""

    name = "ppo"

    def __init__(self, bundle: PolicyBundle, context: ControllerContext | None = None):
        self.bundle = bundle
        action = bundle.manifest.action
        self.action_filter = ActionFilter(1.0 / bundle.manifest.control_rate_hz, action.filter_time_constant_s)
        self.residual = None
        if action.residual_on is not None:
            if context is None:
                raise ValueError(f"a policy residual on {action.residual_on.controller} needs the robot facts its "
                                 "base is told (a ControllerContext)")
            self.residual = ResidualSum(action.residual_on, context, 1.0 / bundle.manifest.control_rate_hz,
                                        action.bound_m)

    def reset(self, mask: np.ndarray) -> None:
        """The masked worlds' action filters (and base controller) start from rest."""
        self.action_filter.reset(mask)
        if self.residual is not None:
            self.residual.reset(mask)

    def act(self, obs: np.ndarray) -> np.ndarray:
        dz = self.action_filter(np.atleast_1d(self.bundle.act(np.atleast_2d(obs))))
        if self.residual is None:
            return dz
        return self.residual(np.atleast_2d(obs), dz)


class Policy:
    """One bundle driving one env (`auscult.load_policy`): `act(obs)` → the Δz [m] to pass to `env.step`, shape (1,),
    scaled, clipped and low-passed exactly as in training and deployment (by `PolicyController`).

    The action filter is state carried from step to step, so it must start from rest with each episode. `reset()`
    does that; `act` also does it by itself on an observation with no Δz in its history, which is what every
    episode's first observation shows (the env's reset empties the history), so the plain Gymnasium loop is correct
    without a `reset()` call. Mid-episode an all-zero Δz history means every Δz sent over the history's span was zero
    (barring an exact cancellation inside a window), so the filter is at rest already and the reset changes nothing.
    A bundle without a Δz history (history_len 0) needs the explicit `reset()`.

    A residual policy's base controller is told `latency_s` (default: the UR5e description's nominal latency) and
    the bare skin's nominal stiffness, as `auscult eval` tells it uncalibrated.
    """

    def __init__(self, bundle: PolicyBundle, latency_s: float | None = None):
        self.bundle = bundle
        env = EnvConfig(**bundle.manifest.fixed_env(), action_bound_m=bundle.manifest.action.bound_m)
        told_s = load_robot("ur5e").control.command_latency_s if latency_s is None else latency_s
        self.controller = PolicyController(bundle, ControllerContext.for_env(env, np.array([told_s]), None))
        self._dz_history = ObservationView(env.actor_terms()).slices.get("dz_history_m")
        self.reset()

    @property
    def manifest(self) -> BundleManifest:
        return self.bundle.manifest

    def reset(self) -> None:
        """Start the action filter from rest: call at each episode start."""
        self.controller.reset(np.ones(1, dtype=bool))

    def act(self, obs: np.ndarray) -> np.ndarray:
        """One observation (D,) → Δz (1,) [m]."""
        obs = np.asarray(obs, dtype=float)
        if obs.shape != (self.bundle.obs_size,):
            raise ValueError(f"observation shape {obs.shape}: this policy takes ({self.bundle.obs_size},); make the "
                             f"env with policy_bundle= so its observation layout is the policy's")
        history = self._dz_history
        if history is not None and history.stop > history.start and not obs[history].any():
            self.reset()
        return self.controller.act(obs)


def load_policy(bundle_dir: str | Path | None = None) -> Policy:
    """The policy bundle at `bundle_dir` (default: the shipped policy) ready for `gym.make(..., policy_bundle=)`'s
    env; a missing or corrupt bundle raises ConfigError (one line)."""
    bundle = load_bundle(DEFAULT_BUNDLE_DIR if bundle_dir is None else bundle_dir)
    bundle.require_observation_layout(str(bundle_dir or DEFAULT_BUNDLE_DIR))
    return Policy(bundle)
