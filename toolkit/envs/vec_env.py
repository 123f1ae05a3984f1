"""The batched auscultation env behind rsl-rl's `VecEnv` interface: N MuJoCo worlds stepped on all cores.

rsl-rl contract (docs/reference.md §5): the env resets itself at construction and after every done; observations are a
TensorDict of groups (`policy` for the actor, `critic` with privileged simulation truth); rewards and dones are (N,);
`extras["time_outs"]` marks truncations so PPO bootstraps them. Actions arrive unclipped, in units of the Δz bound
(1.0 = `action_bound_m`): they are clipped to ±1 here, as the exported policy bundle clips its output, so the
Gaussian exploration tail is not mistaken by the supervisor for an out-of-range controller, and then smoothed by the
policy's action filter (`auscult.action_filter`), which the bundle applies too. A residual policy
(`EnvConfig.residual_on`) adds that Δz to its base controller's, as `PolicyController` does.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from auscult.action_filter import ActionFilter
from auscult.controllers.context import ControllerContext
from auscult.controllers.registry import ResidualSum
from auscult.sim.core import AuscultationCore
from auscult.env_config import EnvConfig
from auscult.envs.gym_env import load_env_config
from auscult.envs.overrides import resolve_randomization
from auscult.randomization import RandomizationConfig
from auscult.robots import load_robot


class AuscultationVecEnv(VecEnv):
    """rsl-rl VecEnv over `AuscultationCore`."""

    def __init__(self, num_envs: int, randomize: str | Path | RandomizationConfig = "wide",
                 config: EnvConfig | str | Path | None = None, seed: int = 0, device: str = "cpu",
                 robot: str = "ur5e", num_threads: int | None = None, **overrides: float):
        self.env_config = load_env_config(config)
        self.randomization = resolve_randomization(randomize, **overrides)
        self.core = AuscultationCore(load_robot(robot), self.randomization, self.env_config, num_worlds=num_envs,
                                     seed=seed, num_threads=num_threads)
        self.num_envs = num_envs
        self.num_actions = 1
        self.max_episode_length = self.core.max_episode_steps
        self.device = torch.device(device)
        self.cfg = {"env": self.env_config.model_dump(), "randomization": self.randomization.model_dump()}
        self.action_bound_m = self.env_config.action_bound_m
        self.action_scale_m = self.env_config.action_scale_m
        self.action_filter = ActionFilter(self.env_config.control_dt_s, self.env_config.action_filter_time_constant_s)
        everyone = np.ones(num_envs, dtype=bool)
        self.action_filter.reset(everyone)
        self.residual = None
        if self.env_config.residual is not None:  # told each world's drawn latency, as the latency input is
            self._base_context = ControllerContext.for_env(self.env_config, self.core.params["command_latency_s"],
                                                           self.core.nominal_mount_stiffness_n_per_m)
            self.residual = ResidualSum(self.env_config.residual, self._base_context, self.env_config.control_dt_s,
                                        self.action_bound_m)
            self.residual.reset(everyone)
        self._actor_obs = self.core.actor_observation()

    @property
    def episode_length_buf(self) -> torch.Tensor:
        return torch.as_tensor(self.core.episode_step, device=self.device)

    @episode_length_buf.setter
    def episode_length_buf(self, value: torch.Tensor) -> None:
        steps = value.detach().cpu().numpy().astype(np.int64)
        self.core.episode_step[:] = np.minimum(steps, self.max_episode_length - 1)

    def get_observations(self) -> TensorDict:
        self._actor_obs = self.core.actor_observation()
        return TensorDict({
            "policy": torch.as_tensor(self._actor_obs, dtype=torch.float32, device=self.device),
            "critic": torch.as_tensor(self.core.critic_observation(), dtype=torch.float32, device=self.device),
        }, batch_size=[self.num_envs], device=self.device)

    def step(self, actions: torch.Tensor):
        started_s = time.perf_counter()
        units = actions.detach().to("cpu", torch.float64).numpy().reshape(self.num_envs)
        dz = self.action_filter(np.clip(units, -1.0, 1.0) * self.action_scale_m)
        if self.residual is not None:
            dz = self.residual(self._actor_obs, dz)
        result = self.core.step(dz)
        done = result.terminated | result.truncated
        error = np.abs(result.info["force_error_n"])
        log = {
            "force/abs_error_n": float(error.mean()),
            "force/within_band": float((error <= self.env_config.reward.success_band_n).mean()),
            "episode/terminated": float(result.terminated.mean()),
            "episode/in_rezero_cycle": float(result.info["in_cycle"].mean()),
        }
        # A re-zero cycle's hand-over starts the controller afresh, as an episode's start does.
        fresh = done | result.info["handed_over"]
        if done.any():
            self.core.reset(done)
            if self.residual is not None:
                self._base_context.latency_s[done] = self.core.params["command_latency_s"][done]
        if fresh.any():
            self.action_filter.reset(fresh)
            if self.residual is not None:
                self.residual.reset(fresh)
        observations = self.get_observations()
        # The env's share of an iteration's collection (the rest is the policy's inference and the rollout storage).
        log["time/env_step_s"] = time.perf_counter() - started_s
        extras = {"time_outs": torch.as_tensor(result.truncated, device=self.device), "log": log}
        return (observations, torch.as_tensor(result.reward, dtype=torch.float32, device=self.device),
                torch.as_tensor(done, device=self.device), extras)
